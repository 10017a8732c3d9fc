"""Run a saved bed undamped for many checks: does it stay at rest?

Usage (inside YADE): ``yade -n -x rest_check.py SPEC.json OUT_DIR``

Why: ``build_bed.settle`` accepts a bed at the first check whose largest grain speed and
kinetic energy are below the criterion, and the undamped phases of ``build_bed.py`` and
``stiffen_bed.py`` usually pass at their first check (1000 steps).  A bed that is not in
equilibrium (a velocity minimum of a ringing bed, or a packing that collapses slowly) can pass
such a check and then move.  This scene loads the bed in a fresh scene with the contact law of
its final stiffness, NewtonIntegrator damping 0 (or ``newton_damping``) and the run's step, and
records every check.  It is the independent test of ``rest_bed.py``, which holds a bed at
rest before it is accepted (``BedSpec.rest_hold``).

SPEC.json (SI units): ``bed_file``, ``material``, ``law`` (k_n, k_t, gamma_n, mu, scaled by the host),
``dt``, ``g``, ``settle_speed_factor`` (the bed's criterion), ``checks``, ``check_every``
(steps per check), ``newton_damping`` (0 for the runs' dynamics; the builders settle at
0.5).  Output: ``OUT_DIR/rest.json`` with the criterion's ``v_tol`` and ``ke_tol`` and per
check ``steps`` and ``rest_bed.check_state``'s ``v_max`` [m/s], ``ke_per_grain`` [J],
``n_fast`` (grains faster than v_tol), ``n_above_tenth`` (faster than v_tol / 10) and
``max_abs_y_m``; written to a temporary name, then renamed.  Progress: one JSON line per check on stdout.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import build_bed  # noqa: E402
import contact_law  # noqa: E402
import rest_bed  # noqa: E402
from scene_io import log  # noqa: E402
from yade import O  # noqa: E402


def main(spec_path, out_dir):
    with open(spec_path) as fh:
        spec = json.load(fh)
    for key in ("checks", "check_every"):
        if not (isinstance(spec.get(key), int) and spec[key] >= 1):
            raise SystemExit(f"{spec_path}: {key} = {spec.get(key)!r}; give a whole number >= 1")
    O.load(spec["bed_file"])
    law = contact_law.law_of(spec)
    damping = float(spec.get("newton_damping", 0.0))
    if not 0.0 <= damping < 1.0:
        raise SystemExit(f"{spec_path}: newton_damping = {damping!r}; give a value in [0, 1)")
    fixer = contact_law.install(law, gravity=spec["g"], dt=spec["dt"], newton_damping=damping,
                                fixer_period=1)
    fixer()
    v_tol, ke_tol = build_bed.criterion(spec)
    records = []
    for k in range(spec["checks"]):
        O.run(spec["check_every"], True)
        state = rest_bed.check_state(v_tol)
        n_grains = state.pop("n_grains")
        records.append({"steps": (k + 1) * spec["check_every"], **state})
        log({"event": "check", **records[-1]})
    out = {"spec": spec, "v_tol": v_tol, "ke_tol": ke_tol, "n_grains": n_grains,
           "checks": records}
    os.makedirs(out_dir, exist_ok=True)
    tmp = os.path.join(out_dir, "rest.json.tmp")
    with open(tmp, "w") as fh:
        json.dump(out, fh, indent=1)
    os.replace(tmp, os.path.join(out_dir, "rest.json"))
    log({"event": "done", "checks": len(records)})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
