"""Stiffen a settled bed: from the soft contacts it settled with to stiffer ones, at rest again.

Usage (inside YADE): ``yade -n -x stiffen_bed.py SPEC.json OUT_DIR``

Why: a bed settled from a loose fill at stiff contacts (the paper's, f = 1) needs a time step
sqrt(f) times smaller for the same fall, and ``build_bed.py`` does not bring it to rest within
any affordable budget (measured at f = 1 and 10: grains still at 0.02-0.04 m/s after 3e5-1.1e6
steps).  A bed settled at a soft f_0 is already packed; only its contacts must stiffen, which
shrinks every overlap by f_0 / f (the weight it carries does not change).

SPEC.json (SI units): ``bed_file`` (the soft bed's ``bed.yade.gz``), ``material`` (density,
r_min, r_max), ``stages``: a list of {``stiffness_factor``, ``law`` (its f's, scaled by the host),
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
counted; more than one grain and more than ``MAX_ESCAPED_FRACTION`` of them erased marks the bed
not settled.

The engines are installed once, for the first stage; later stages retune them in place
(``retune``).  Installing a new engine list in the running scene for each stage (the first
version of this script) broke contact detection: in the 0.002 -> 0.004 stage of the seed-2
9.8 m/s^2 xi bed, 252 grains had no interaction at all 3,500 steps in and fell through their
neighbours and the floor (the bed "fell as a whole at g/2"), while the same stage with the
engines retuned in place, or after a save and reload of the scene, lost none (putting the old
collider into the new list did not help).  Every stage ends with ``missed_contacts``: two grains
that overlap with no interaction between them; a sound scene has none.

No grain is erased for being slow to settle.  An earlier rule erased one-contact grains still
fast after 10 checks, for a rattler that "rolled on its neighbour and sped up" in a second stage
of the per-stage engine list above, i.e. most likely a grain whose contacts were lost.  With the
engines kept, that rule did harm: in the 0.2 -> 0.4 stage of the 9.8 m/s^2 fidelity bed it
erased 45 grains, each erasure letting more fall, and the bed had not settled after 1.6e5 steps;
without it the same stage settles in 3.5e4 steps with nothing erased (the fast grains are
rattlers falling through their cages, up to 0.04 m/s, and come to rest).

Output as ``build_bed.py``'s: ``OUT_DIR/bed.yade.gz`` and ``OUT_DIR/bed.json`` (with ``stages``:
per stage its f, steps, the mean overlap of grain-grain contacts, the k_n seen on the contacts
and the missed contacts), written to temporary names, then renamed; exit 3 if the bed did not
settle.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import build_bed  # noqa: E402
import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from scene_io import grains, log  # noqa: E402
from yade import O, utils  # noqa: E402
from yade.wrapper import InteractionLoop, MatchMaker, PyRunner  # noqa: E402

#: Steps between checks for escaped grains.
ESCAPE_PERIOD = 1000
#: Largest fraction of the grains that may escape a settled bed [-] (one grain always may):
#: 1 %, the bound of ``build_bed.settle``'s movers.
MAX_ESCAPED_FRACTION = 0.01
#: Height above the floor beyond which a grain has been launched out of the bed [bed depths].
ESCAPE_HEIGHT_DEPTHS = 3.0


class Escapes:
    """Erase and count grains outside the box (x < 0, x > length, below the floor, or higher
    than ``ESCAPE_HEIGHT_DEPTHS`` bed depths above it); called by a PyRunner."""

    def __init__(self, length, depth):
        self.length, self.floor = length, -depth
        self.top = self.floor + ESCAPE_HEIGHT_DEPTHS * depth
        self.count = 0

    def __call__(self):
        ids, pos, _, rad, _ = build_bed.grain_state()
        x, z = pos[:, 0], pos[:, 2]
        out = (x < 0.0) | (x > self.length) | (z < self.floor - rad) | (z > self.top)
        for i in ids[out]:
            O.bodies.erase(int(i))
        if out.any():
            self.count += int(out.sum())
            log({"event": "erased", "iter": O.iter, "escaped": int(out.sum()),
                 "total": self.count})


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


def retune(law, fixer):
    """Put ``law`` on the installed engines in place: the Ip2 functor's k_n and k_t / k_n (new
    contacts) and the fixer's gamma_n (``set_law`` has the materials and existing contacts)."""
    loop = [e for e in O.engines if isinstance(e, InteractionLoop)][0]
    ip2 = loop.physDispatcher.functors[0]
    ip2.kn = MatchMaker(algo="val", val=law["k_n"])
    ip2.kRatio = MatchMaker(algo="val", val=law["k_t"] / law["k_n"])
    fixer.gamma_n = float(law["gamma_n"])


def missed_contacts():
    """Pairs of grains that overlap (from their positions) with no interaction between them.

    A sound scene has none: the collider registers every pair whose bounds overlap.  (A pair
    that came into contact in the last step's position update is already an interaction, not
    yet a real one: the contact law sees it at the next step.)  Sweep along x over the grains
    sorted by x, each against those within two radii ahead.
    """
    ids, x, z, r = grains()
    order = np.argsort(x)
    ids, x, z, r = ids[order], x[order], z[order], r[order]
    reach = 2.0 * r.max()
    ends = np.searchsorted(x, x + reach, side="right")
    missed = 0
    for k in range(len(ids)):
        j = np.arange(k + 1, ends[k])
        gap = np.hypot(x[j] - x[k], z[j] - z[k]) - r[j] - r[k]
        for m in j[gap < 0.0]:
            if not O.interactions.has(int(ids[k]), int(ids[m])):
                missed += 1
    return missed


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

    escapes = Escapes(spec["length_L"] * spec["L"], spec["depth_L"] * spec["L"])
    __main__.ESCAPES = escapes
    records = []
    fixer = None
    for st in stages:
        law = contact_law.law_of(spec, st["law"])
        set_law(law, spec)
        if fixer is None:
            fixer = contact_law.install(
                law, gravity=spec["g"], dt=st["settle_dt"], newton_damping=0.5, fixer_period=1,
                runners_after=[PyRunner(command="ESCAPES()", iterPeriod=ESCAPE_PERIOD)])
            newton = [e for e in O.engines if e.label == "newton"][0]
        else:
            retune(law, fixer)
            O.dt = st["settle_dt"]
        fixer.refresh_masses()  # grains erased in the last stage
        fixer()  # the exact dashpot on every existing contact before the first step
        s = build_bed.settle(spec, fixer, newton, 0.5, int(spec["max_settle_steps"]), log)
        overlap, kn_min, kn_max, n_contacts = contact_stats()
        records.append({"stiffness_factor": st["stiffness_factor"], "settle": s,
                        "mean_overlap_m": overlap, "kn_min": kn_min, "kn_max": kn_max,
                        "contacts": n_contacts, "escaped_so_far": escapes.count,
                        "missed_contacts": missed_contacts()})
        log({"event": "stage", **records[-1]})
    final = stages[-1]
    O.dt = final["dt"]
    s_final = build_bed.settle(spec, fixer, newton, 0.0, int(spec["max_settle_steps"]), log)
    ids, pos, vel, rad, _ = build_bed.grain_state()
    length = spec["length_L"] * spec["L"]
    x_edges = np.linspace(0.0, length, int(length / (4 * spec["material"]["r_max"])) + 1)
    missed_final = missed_contacts()
    settled = not any(r["settle"].get("not_settled") or r["missed_contacts"] for r in records) \
        and not s_final.get("not_settled") and missed_final == 0 \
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
        "escaped_grains": escapes.count,
        "max_escaped_fraction": MAX_ESCAPED_FRACTION,
        "stages": records,
        "settle_final_undamped": s_final,
        "missed_contacts_final": missed_final,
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
