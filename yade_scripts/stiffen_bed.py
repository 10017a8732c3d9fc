"""Stiffen a settled bed: from the soft contacts it settled with to stiffer ones, at rest again.

Usage (inside YADE): ``yade -n -x stiffen_bed.py SPEC.json OUT_DIR``

Why: a bed settled from a loose fill at stiff contacts (the paper's, f = 1) needs a time step
sqrt(f) times smaller for the same fall, and ``build_bed.py`` does not bring it to rest within
any affordable budget (measured at f = 1 and 10: grains still at 0.02-0.04 m/s after 3e5-1.1e6
steps).  A bed settled at a soft f_0 is already packed; only its contacts must stiffen, which
shrinks every overlap by f_0 / f (the weight it carries does not change).

SPEC.json (SI units): ``bed_file`` (the soft bed's ``bed.yade.gz``), ``material`` (density, k_n,
k_t, gamma_n, mu, r_min, r_max: the paper's values), ``stages``: a list of {``stiffness_factor``,
``dt``, ``settle_dt``} ending at the target f, ``g``, ``L``, ``length_L``, ``depth_L``,
``settle_speed_factor``, ``n_size_classes``, ``max_settle_steps``.

Each stage sets the contact law of its f on the scene: the materials' placeholder dashpots and
the Ip2 functor (new contacts), and on every existing contact k_n, k_t and the exact LAMMPS
dashpot m_eff gamma_n (re-fixed by ``contact_law.DampingFixer``); the normal force follows at
once (it is k_n times the overlap), so the bed is over-pressed by the stage's factor (about 2)
and relaxes.  The relaxation runs with NewtonIntegrator damping 0.5 at the stage's settling step
until ``build_bed.settle``'s criterion holds.  Then, at the final f and the run's step, the bed
must pass the same criterion undamped.  Every ``ESCAPE_PERIOD`` steps (``Escapes``), a grain
that left the box (through the floor or a side wall, or launched far above it) is erased and
counted, and so is a persistent fast rattler, a grain faster than the settling threshold with
at most one contact at ``RATTLER_CHECKS`` checks in a row: in the 0.2 -> 0.4 stage of a
39.2 m/s^2 bed a rattler with a single contact rolled on its neighbour and sped up steadily
(0.045 m/s and 162 rad/s after 1.4e4 steps, still growing), which no damping brings to rest.  A
rattler carries no load, so its cage stands without it; erasing every slow-to-settle grain
instead (``build_bed.settle``'s ``remove_movers``) opened holes in the loaded packing and set off
a cascade of falling grains.  More than one grain and more than ``MAX_ESCAPED_FRACTION`` of them
erased marks the bed not settled.  Output as ``build_bed.py``'s: ``OUT_DIR/bed.yade.gz`` and
``OUT_DIR/bed.json`` (with ``stages``: per stage its f, steps, the mean overlap of grain-grain
contacts and the k_n seen on the contacts), written to temporary names, then renamed; exit 3 if
the bed did not settle.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import build_bed  # noqa: E402
import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from scene_io import log  # noqa: E402
from yade import O, utils  # noqa: E402
from yade.wrapper import PyRunner  # noqa: E402

#: Steps between checks for escaped grains.
ESCAPE_PERIOD = 1000
#: Largest fraction of the grains that may be erased (escaped or persistent fast rattlers) in a
#: settled bed [-] (one grain always may): 1 %, the bound of ``build_bed.settle``'s movers.
MAX_ESCAPED_FRACTION = 0.01
#: Height above the floor beyond which a grain has been launched out of the bed [bed depths].
ESCAPE_HEIGHT_DEPTHS = 3.0


#: Checks in a row a rattler must be found fast to be erased: 10 x ``ESCAPE_PERIOD`` steps,
#: far longer than a grain bouncing on the relaxing surface stays fast (measured: erasing fast
#: one-contact grains at once took 17 surface grains from a 2,581-grain bed in 3e4 steps).
RATTLER_CHECKS = 10


class Escapes:
    """Erase and count grains outside the box (x < 0, x > length, below the floor, or higher
    than ``ESCAPE_HEIGHT_DEPTHS`` bed depths above it) and persistent fast rattlers (speed
    above ``v_tol`` [m/s] with at most one contact at ``RATTLER_CHECKS`` checks in a row);
    called by a PyRunner."""

    def __init__(self, length, depth, v_tol):
        self.length, self.floor, self.v_tol = length, -depth, v_tol
        self.top = self.floor + ESCAPE_HEIGHT_DEPTHS * depth
        self.escaped = 0
        self.rattlers = 0
        self.fast_checks = {}  # grain id -> checks in a row found a fast rattler

    @property
    def count(self):
        """Grains erased so far."""
        return self.escaped + self.rattlers

    def __call__(self):
        ids, pos, vel, rad, _ = build_bed.grain_state()
        x, z = pos[:, 0], pos[:, 2]
        out = (x < 0.0) | (x > self.length) | (z < self.floor - rad) | (z > self.top)
        fast = np.sqrt((vel**2).sum(axis=1)) > self.v_tol
        rattler = np.zeros_like(fast)
        seen = {}
        for k in np.where(fast & ~out)[0]:
            gid = int(ids[k])
            if sum(1 for i in O.interactions.withBody(gid) if i.isReal) <= 1:
                seen[gid] = self.fast_checks.get(gid, 0) + 1
                rattler[k] = seen[gid] >= RATTLER_CHECKS
        self.fast_checks = seen
        for i in ids[out | rattler]:
            O.bodies.erase(int(i))
        if out.any() or rattler.any():
            self.escaped += int(out.sum())
            self.rattlers += int(rattler.sum())
            log({"event": "erased", "iter": O.iter, "escaped": int(out.sum()),
                 "rattlers": int(rattler.sum()), "total": self.count})


def contact_stats():
    """(mean grain-grain overlap [m], min k_n, max k_n [N/m], contacts) of the real contacts.

    The overlap r_1 + r_2 - |x_1 - x_2| is computed from the positions (a loaded scene's
    contact geometry is only updated by its next step).
    """
    overlaps, kn = [], []
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        kn.append(i.phys.kn)
        if isinstance(b1.shape, utils.Sphere) and isinstance(b2.shape, utils.Sphere):
            gap = (b1.state.pos - b2.state.pos).norm()
            overlaps.append(b1.shape.radius + b2.shape.radius - gap)
    if not kn:
        raise RuntimeError("the bed has no contacts; is it a settled bed?")
    return float(np.mean(overlaps)), float(min(kn)), float(max(kn)), len(kn)


def set_law(law, spec):
    """Give the scene the contact law ``law``: materials, existing contacts (k_n, k_t; their
    dashpots are re-fixed by the fixer once the engines run)."""
    m = spec["material"]
    mats = contact_law.Materials.from_scene(law, m["r_min"], m["r_max"], spec["n_size_classes"])
    for k, mid in enumerate(mats.ids):
        r_k = m["r_min"] + (k + 0.5) * (m["r_max"] - m["r_min"]) / mats.n
        O.materials[mid].betan = contact_law.placeholder_beta(
            law, contact_law.grain_mass(r_k, law["density"]))
    r_mid = 0.5 * (m["r_min"] + m["r_max"])
    O.materials[mats.other].betan = contact_law.placeholder_beta(
        law, contact_law.grain_mass(r_mid, law["density"]))
    for i in O.interactions:
        if not i.isReal:
            continue
        i.phys.kn = law["k_n"]
        i.phys.ks = law["k_t"]
        i.phys.cn_crit = 0.0  # not yet fixed: the fixer sets cn = m_eff gamma_n of this law


def main(spec_path, out_dir):
    t0 = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    stages = spec["stages"]
    if not stages:
        raise SystemExit(f"{spec_path}: stages is empty; give at least the target stiffness")
    O.load(spec["bed_file"])
    overlap0, *_ = contact_stats()
    n_start = len(build_bed.grain_state()[0])
    import __main__

    escapes = Escapes(spec["length_L"] * spec["L"], spec["depth_L"] * spec["L"],
                      build_bed.criterion(spec)[0])
    __main__.ESCAPES = escapes
    records = []
    for st in stages:
        law = contact_law.scaled_law(spec["material"], st["stiffness_factor"])
        set_law(law, spec)
        fixer = contact_law.install(
            law, gravity=spec["g"], dt=st["settle_dt"], newton_damping=0.5, fixer_period=1,
            runners_after=[PyRunner(command="ESCAPES()", iterPeriod=ESCAPE_PERIOD)])
        fixer()  # the exact dashpot on every existing contact before the first step
        newton = [e for e in O.engines if e.label == "newton"][0]
        s = build_bed.settle(spec, fixer, newton, 0.5, int(spec["max_settle_steps"]), log)
        overlap, kn_min, kn_max, n_contacts = contact_stats()
        records.append({"stiffness_factor": st["stiffness_factor"], "settle": s,
                        "mean_overlap_m": overlap, "kn_min": kn_min, "kn_max": kn_max,
                        "contacts": n_contacts, "escaped_so_far": escapes.count})
        log({"event": "stage", **records[-1]})
    final = stages[-1]
    O.dt = final["dt"]
    s_final = build_bed.settle(spec, fixer, newton, 0.0, int(spec["max_settle_steps"]), log)
    ids, pos, vel, rad, _ = build_bed.grain_state()
    length = spec["length_L"] * spec["L"]
    x_edges = np.linspace(0.0, length, int(length / (4 * spec["material"]["r_max"])) + 1)
    settled = not any(r["settle"].get("not_settled") for r in records) \
        and not s_final.get("not_settled") \
        and escapes.count <= max(1.0, MAX_ESCAPED_FRACTION * n_start)
    info = {
        "spec": spec,
        "n_grains": int(len(ids)),
        "surface_x_edges_m": x_edges.tolist(),
        "surface_z_m": build_bed.surface_profile(pos, rad, x_edges).tolist(),
        "max_abs_y_m": float(np.abs(pos[:, 1]).max()),
        "max_abs_vy_m_s": float(np.abs(vel[:, 1]).max()),
        "max_abs_omega_x_z_rad_s": build_bed.max_abs_spin_xz(ids),
        "max_speed_m_s": float(np.sqrt((vel**2).sum(axis=1)).max()),
        "mean_overlap_soft_m": overlap0,
        "escaped_grains": escapes.escaped,
        "fast_rattlers_erased": escapes.rattlers,
        "max_escaped_fraction": MAX_ESCAPED_FRACTION,
        "stages": records,
        "settle_final_undamped": s_final,
        "criterion": dict(zip(("v_tol", "ke_tol"), build_bed.criterion(spec), strict=True)),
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
         "wall_time_s": info["wall_time_s"]})
    if not settled:
        sys.exit(3)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
