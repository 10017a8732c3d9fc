"""Build a settled, effectively-2D polydisperse bed in LAMMPS and save it engine-neutrally.

Usage: ``[mpirun -np N] python3 build_bed.py SPEC.json OUT_DIR``

SPEC.json is the bed spec ``yade_scripts/build_bed.py`` reads (``material``,
``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt``, ``settle_dt`` [s], ``g`` [m/s^2], ``L`` [m], ``length_L``,
``depth_L``, ``seed``, ``settle_speed_factor``, ``max_settle_steps``) plus ``hold``: the time
the bed must then stay at rest undamped, in units of sqrt(2 r_min / g) (``null``: none).

The same phases as the YADE builder: a loose lattice of radii uniform in [r_min, r_max] (the
same random draws for a seed) falls under gravity with a settling damping; grains above z = 0
are deleted; it settles again; then runs undamped at the run's step, deleting at most 1 % of
grains that still roll on the surface, until the largest grain speed is below
``settle_speed_factor * sqrt(g 2 r_min)`` and the kinetic energy per grain below
1e-6 m_mean g 2 r_mean.  With ``hold``, every check of the next ``hold`` units must pass too;
at a failed check the bed settles again with damping and the hold starts over
(``yade_scripts/rest_bed.py``'s rule, here in the same scene).  The settling damping is a
viscous drag of rate ``SETTLE_DAMPING_RATE`` sqrt(g / 2 r_min) per unit mass (``fix
viscous``), for settling only.

Output: ``OUT_DIR/bed.npz`` (the engine-neutral bed: grain x, z, r, velocities and spins in the
package's frame, walls in ``meta``) and ``OUT_DIR/bed.json`` (grain count, the criterion's
values, phases, wall time); exit 3 if a phase ran out of steps (the bed is written all the same).
"""
import json
import math
import os
import sys
import time

import lmp_common as lc
import numpy as np

#: Settled 2D random packing fraction of discs assumed for the fill height [-].
PACKING_GUESS = 0.80
#: Extra fill above the cut [-], fraction of the bed depth.
OVERFILL = 0.25
#: Steps between checks of the settling criterion.
CHECK_EVERY = 1000
#: Viscous settling damping per unit mass, in units of sqrt(g / (2 r_min)) [-].
SETTLE_DAMPING_RATE = 0.2
#: Exit status of a bed written without meeting its settling criterion.
NOT_SETTLED_EXIT = 3


def criterion(spec):
    """(speed threshold [m/s], kinetic energy per grain threshold [J])."""
    m = spec["material"]
    r_mean = 0.5 * (m["r_min"] + m["r_max"])
    m_mean = float(lc.grain_mass(r_mean, m["density"]))
    v_tol = spec["settle_speed_factor"] * math.sqrt(spec["g"] * 2 * m["r_min"])
    return v_tol, 1e-6 * m_mean * spec["g"] * 2 * r_mean


def fill(spec, rng):
    """Grain centres (x, z) and radii [m] of the loose lattice (``build_bed.py``'s draws)."""
    m = spec["material"]
    length, depth = spec["length_L"] * spec["L"], spec["depth_L"] * spec["L"]
    spacing = 2.0 * m["r_max"] * 1.02
    mean_area = math.pi * (m["r_min"] ** 2 + m["r_min"] * m["r_max"] + m["r_max"] ** 2) / 3
    n_target = PACKING_GUESS * length * depth * (1 + OVERFILL) / mean_area
    nx = int(length / spacing)
    nz = int(math.ceil(n_target / nx))
    x, z, r, vx = [], [], [], []
    for kz in range(nz):
        for kx in range(nx):
            ri = rng.uniform(m["r_min"], m["r_max"])
            xi = (kx + 0.5) * spacing + (0.25 * spacing if kz % 2 else 0.0)
            if xi > length - m["r_max"]:
                continue
            x.append(xi)
            z.append(-depth + (kz + 0.5) * spacing)
            r.append(ri)
            vx.append(rng.normal(0, 0.01))
    return np.array(x), np.array(z), np.array(r), np.array(vx)


class Bed:
    """The LAMMPS bed being settled, and its checks."""

    def __init__(self, spec, rank, lmp):
        self.spec, self.rank, self.lmp = spec, rank, lmp
        self.v_tol, self.ke_tol = criterion(spec)
        m = spec["material"]
        self.damping = SETTLE_DAMPING_RATE * math.sqrt(spec["g"] / (2 * m["r_min"]))
        lmp.command("variable speed2 atom vx*vx+vy*vy")
        lmp.command("compute vmax2 grains reduce max v_speed2")
        lmp.command("compute ke grains ke")
        lmp.command("variable n_grains equal count(grains)")
        lmp.command(f"variable fast atom v_speed2>{self.v_tol ** 2}")
        lmp.command("compute n_fast grains reduce sum v_fast")

    def damp(self, on):
        lmp = self.lmp
        lc.unfix(lmp, "settle_damping")
        if on:
            # fix viscous's gamma is a force per velocity: scaled by the mean grain mass
            m = self.spec["material"]
            m_mean = float(lc.grain_mass(0.5 * (m["r_min"] + m["r_max"]), m["density"]))
            lmp.command(f"fix settle_damping grains viscous {self.damping * m_mean}")

    def check(self):
        """Run ``CHECK_EVERY`` steps; (v_max [m/s], ke per grain [J], number of fast grains)."""
        lmp = self.lmp
        lmp.command(f"run {CHECK_EVERY} post no")
        v_max = math.sqrt(max(lmp.extract_compute("vmax2", 0, 0), 0.0))
        n = lmp.extract_variable("n_grains")
        ke = lmp.extract_compute("ke", 0, 0) / max(n, 1)
        n_fast = int(round(lmp.extract_compute("n_fast", 0, 0)))
        return v_max, ke, n_fast, int(n)

    def settle(self, damped, dt, remove_movers=False, event="settle"):
        """Run until the criterion holds or the phase's step budget is spent; its stats."""
        self.lmp.command(f"timestep {dt}")
        self.damp(damped)
        done = removed = 0
        budget = int(self.spec.get("max_settle_steps", 100000))
        while True:
            v_max, ke, n_fast, n = self.check()
            done += CHECK_EVERY
            lc.log(self.rank, {"event": event, "damping": int(damped), "steps": done,
                               "v_max": v_max, "ke_per_grain": ke, "v_tol": self.v_tol,
                               "ke_tol": self.ke_tol, "n_fast": n_fast})
            if v_max < self.v_tol and ke < self.ke_tol:
                return {"v_max": v_max, "ke_per_grain": ke, "steps": done,
                        "movers_removed": removed}
            if remove_movers and 0 < n_fast <= 0.01 * n and done >= 2 * CHECK_EVERY:
                self.lmp.command("group movers variable fast")
                self.lmp.command("delete_atoms group movers compress no")
                self.lmp.command("group movers delete")
                removed += n_fast
            if done >= budget:
                return {"v_max": v_max, "ke_per_grain": ke, "steps": done,
                        "movers_removed": removed, "not_settled": True}

    def hold(self, units):
        """Stay at rest undamped for ``units`` sqrt(2 r_min / g), settling again at a failed
        check; the stats of the hold that passed (or of the last attempt)."""
        spec = self.spec
        need = max(1, math.ceil(units * math.sqrt(2 * spec["material"]["r_min"] / spec["g"])
                                / (CHECK_EVERY * spec["dt"])))
        attempts, total = [], 0
        budget = int(spec.get("max_settle_steps", 100000))
        while True:
            self.lmp.command(f"timestep {spec['dt']}")
            self.damp(False)
            held = 0
            while held < need:
                v_max, ke, n_fast, _ = self.check()
                total += CHECK_EVERY
                ok = v_max < self.v_tol and ke < self.ke_tol
                held = held + 1 if ok else 0
                lc.log(self.rank, {"event": "hold", "steps": total, "held": held, "need": need,
                                   "v_max": v_max, "v_tol": self.v_tol, "n_fast": n_fast})
                if not ok:
                    break
            attempts.append({"held": held, "need": need, "steps": total})
            if held >= need:
                return {"attempts": attempts, "steps": total}
            if total >= 10 * budget:
                return {"attempts": attempts, "steps": total, "not_settled": True}
            again = self.settle(True, spec["settle_dt"], event="hold_settle")
            total += again["steps"]


def main(spec_path, out_dir):
    t0 = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    os.makedirs(out_dir, exist_ok=True)
    os.chdir(out_dir)
    m = spec["material"]
    L = spec["L"]
    length, depth = spec["length_L"] * L, spec["depth_L"] * L
    x, z, r, vx = fill(spec, np.random.default_rng(spec["seed"]))
    top = float(z.max()) + 2 * m["r_max"]
    lmp = lc.new_lammps((-m["r_max"], length + m["r_max"], -depth - m["r_max"], top),
                        m["r_max"], m["r_min"], spec["settle_dt"])
    rank = lc.Rank(lmp)
    lc.set_law(lmp, spec["law"])
    if rank.root:  # rank 0 writes it and reads it for every rank
        lc.write_data("fill.data", x, z, r, m["density"], vx=vx)
    lc.add_atoms(lmp, "fill.data", "grains")
    lc.check_masses(lmp, "grains", float(lc.grain_mass(r, m["density"]).sum()))
    lc.set_walls(lmp, spec["law"], 0.0, length, -depth)
    lmp.command("fix move grains nve/sphere")
    lmp.command(f"fix gravity grains gravity {spec['g']} vector 0 -1 0")
    lmp.command("fix flat all enforce2d")
    bed = Bed(spec, rank, lmp)
    lc.log(rank, {"event": "start", "n_grains": len(x), "dt": spec["settle_dt"],
                  "ranks": rank.size})
    s1 = bed.settle(True, spec["settle_dt"])
    lmp.command("region above block INF INF 0 INF INF INF")
    lmp.command("delete_atoms region above compress no")
    s2 = bed.settle(True, spec["settle_dt"])
    s3 = bed.settle(False, spec["dt"], remove_movers=True)
    phases = {"settle_damped": s1, "settle_after_cut": s2, "settle_final_undamped": s3}
    if spec.get("hold"):
        phases["hold"] = bed.hold(spec["hold"])
    _, gx, gz, gr, gvx, gvz, gspin = lc.grain_arrays(lmp)
    settled = not any(p.get("not_settled") for p in phases.values())
    v_tol, ke_tol = criterion(spec)
    meta = {"engine": "lammps", "lammps_version": lmp.version(), "ranks": rank.size,
            "walls": {"rear": 0.0, "front": length, "floor": -depth},
            "g": spec["g"], "L": L, "law": spec["law"],
            "settled": settled}
    lc.write_bed(rank, "bed.npz", gx, gz, gr, gvx, gvz, gspin, meta)
    info = {"spec": spec, "n_grains": int(len(gx)), **phases, "settled": settled,
            "criterion": {"v_tol": v_tol, "ke_tol": ke_tol},
            "max_speed_m_s": float(np.hypot(gvx, gvz).max()),
            "wall_time_s": time.time() - t0, "engine": "lammps", "ranks": rank.size}
    lc.save_atomic(rank, "bed.json", lambda tmp: open(tmp, "w").write(json.dumps(info, indent=1)))
    lc.log(rank, {"event": "done", "n_grains": info["n_grains"], "settled": settled,
                  "wall_time_s": info["wall_time_s"]})
    lmp.close()
    if not settled:
        sys.exit(NOT_SETTLED_EXIT)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
