"""Hold a settled bed at rest: accept it only once it stays still, undamped, for a set time.

Usage (inside YADE): ``yade -n -x rest_bed.py SPEC.json OUT_DIR``

Why: ``build_bed.settle`` (and ``stiffen_bed.py``, which uses it) accepts a bed at the first
check whose largest grain speed and kinetic energy are below the criterion.  Some beds pass at a
lull and then collapse by themselves: the quick walking small bed, run undamped, sped up to
22 mm/s with 767 of its 2098 grains above v_tol within 40,000 steps (``rest_check.py``), and at
half the step it sped up the same at the same times, so the collapse is the model's (frictional
discs, no rolling resistance), not the integration's.  Settling must last until the collapse is
over, measured in physical time.

Criterion (``build_bed.criterion``, checked every ``build_bed.CHECK_EVERY`` steps): largest
grain speed below v_tol = ``settle_speed_factor * sqrt(g 2 r_min)`` and kinetic energy per grain
below 1e-6 m_mean g (2 r_mean).  The bed is accepted when the criterion holds at every check for
``hold`` time units sqrt(2 r_min / g) [s] running with NewtonIntegrator damping 0 at the run's
step and damping-fix period (the runs' dynamics).  When a check fails, the bed settles again with damping 0.5 at the
settling step until the criterion holds at every check for the same time, and the undamped hold
starts over.  Nothing is erased.  Exit 3 (not settled) after ``max_settle_steps`` steps in
all.

SPEC.json (SI units): ``bed_file`` (the bed's ``bed.yade.gz``), ``material`` (the paper's
values), ``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt`` (the run's step), ``settle_dt``, ``g``, ``L``,
``length_L``, ``settle_speed_factor``, ``hold`` [-], ``max_settle_steps``, ``fixer_period``
(steps between exact-damping fixes of grain-grain contacts in the undamped hold: the runs').

Output as ``build_bed.py``'s: ``OUT_DIR/bed.yade.gz`` and ``OUT_DIR/bed.json`` (with ``holds``:
per attempt its damping, steps and whether it held), written to temporary names, then renamed.
"""
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import build_bed  # noqa: E402
import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from scene_io import log  # noqa: E402
from yade import O  # noqa: E402

#: NewtonIntegrator damping of the re-settling phases [-] (``build_bed.py``'s).
SETTLE_DAMPING = 0.5
#: Steps between exact-damping fixes while re-settling (``build_bed.py``'s damped phases).
SETTLE_FIXER_PERIOD = 50


def check_state(v_tol):
    """Grain speeds at this step: ``v_max`` [m/s], ``ke_per_grain`` [J], ``n_fast`` (above
    ``v_tol``), ``n_above_tenth`` (above v_tol / 10), ``max_abs_y_m``, ``n_grains``."""
    _, pos, vel, _, mass = build_bed.grain_state()
    speed = np.sqrt((vel**2).sum(axis=1))
    return {"v_max": float(speed.max()),
            "ke_per_grain": float(0.5 * (mass * speed**2).sum() / len(mass)),
            "n_fast": int((speed > v_tol).sum()),
            "n_above_tenth": int((speed > 0.1 * v_tol).sum()),
            "max_abs_y_m": float(np.abs(pos[:, 1]).max()), "n_grains": int(len(mass))}


def hold_steps(spec, dt):
    """Checks of ``build_bed.CHECK_EVERY`` steps at step ``dt`` [s] that cover the hold time."""
    t_hold = spec["hold"] * math.sqrt(2.0 * spec["material"]["r_min"] / spec["g"])  # [s]
    return max(1, math.ceil(t_hold / (dt * build_bed.CHECK_EVERY)))


def hold(spec, fixer_runner, newton, damping, dt, fixer_period, budget, stop_at_failure):
    """Run checks at ``damping``, step ``dt`` and damping-fix period ``fixer_period`` until the
    criterion has held at every check for the hold time; with ``stop_at_failure``, stop at the
    first check where it fails.  At most ``budget`` steps.  Returns (held, steps run)."""
    v_tol, ke_tol = build_bed.criterion(spec)
    newton.damping, O.dt, fixer_runner.iterPeriod = damping, dt, fixer_period
    need, held, done = hold_steps(spec, dt), 0, 0
    while held < need and done < budget:
        O.run(build_bed.CHECK_EVERY, True)
        done += build_bed.CHECK_EVERY
        st = check_state(v_tol)
        ok = st["v_max"] < v_tol and st["ke_per_grain"] < ke_tol
        held = held + 1 if ok else 0
        log({"event": "hold", "damping": damping, "steps": done, "held": held, "need": need,
             **st})
        if not ok and stop_at_failure:
            return False, done
    return held >= need, done


def main(spec_path, out_dir):
    t0 = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    if not (isinstance(spec.get("hold"), (int, float)) and spec["hold"] > 0):
        raise SystemExit(f"{spec_path}: hold = {spec.get('hold')!r}; give the time a bed must "
                         "stay at rest, in units of sqrt(2 r_min / g), as a number > 0")
    O.load(spec["bed_file"])
    law = contact_law.law_of(spec)
    fixer = contact_law.install(law, gravity=spec["g"], dt=spec["dt"], newton_damping=0.0,
                                fixer_period=spec["fixer_period"])
    fixer()  # the exact dashpot on every existing contact before the first step
    fixer_runner = [e for e in O.engines if e.label == "damping_fixer"][0]
    newton = [e for e in O.engines if e.label == "newton"][0]
    budget, attempts, settled = int(spec["max_settle_steps"]), [], False
    while budget > 0:
        settled, steps = hold(spec, fixer_runner, newton, 0.0, spec["dt"], spec["fixer_period"],
                              budget, stop_at_failure=True)
        budget -= steps
        attempts.append({"damping": 0.0, "steps": steps, "held": settled})
        if settled or budget <= 0:
            break
        calm, steps = hold(spec, fixer_runner, newton, SETTLE_DAMPING, spec["settle_dt"],
                           SETTLE_FIXER_PERIOD, budget, stop_at_failure=False)
        budget -= steps
        attempts.append({"damping": SETTLE_DAMPING, "steps": steps, "held": calm})
    newton.damping, O.dt = 0.0, spec["dt"]
    v_tol, ke_tol = build_bed.criterion(spec)
    ids, pos, vel, rad, _ = build_bed.grain_state()
    length = spec["length_L"] * spec["L"]
    x_edges = np.linspace(0.0, length, int(length / (4 * spec["material"]["r_max"])) + 1)
    info = {
        "spec": spec,
        "n_grains": int(len(ids)),
        "surface_x_edges_m": x_edges.tolist(),
        "surface_z_m": build_bed.surface_profile(pos, rad, x_edges).tolist(),
        "max_abs_y_m": float(np.abs(pos[:, 1]).max()),
        "max_abs_vy_m_s": float(np.abs(vel[:, 1]).max()),
        "max_abs_omega_x_z_rad_s": build_bed.max_abs_spin_xz(ids),
        "max_speed_m_s": float(np.sqrt((vel**2).sum(axis=1)).max()),
        "hold_checks_undamped": hold_steps(spec, spec["dt"]),
        "holds": attempts,
        "criterion": {"v_tol": v_tol, "ke_tol": ke_tol},
        "settled": settled,
        "wall_time_s": time.time() - t0,
        "iterations": O.iter,
    }
    os.makedirs(out_dir, exist_ok=True)
    tmp = os.path.join(out_dir, "bed.tmp.yade.gz")
    O.save(tmp)
    os.replace(tmp, os.path.join(out_dir, "bed.yade.gz"))
    with open(os.path.join(out_dir, "bed.json.tmp"), "w") as fh:
        json.dump(info, fh, indent=1)
    os.replace(os.path.join(out_dir, "bed.json.tmp"), os.path.join(out_dir, "bed.json"))
    log({"event": "done", "n_grains": info["n_grains"], "settled": settled,
         "attempts": len(attempts), "wall_time_s": info["wall_time_s"]})
    if not settled:
        sys.exit(3)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
