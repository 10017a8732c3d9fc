"""Vertical penetration of a horizontal bar-plate into a settled 2D bed in LAMMPS: the RFT xi.

Usage: ``[mpirun -np N] python3 xi_plate.py SPEC.json OUT_DIR``

The LAMMPS twin of ``yade_scripts/xi_calibration.py``: the same plate, depth window, speed,
sampling and ``result.npz`` schema.  SPEC.json is what that script reads (SI units), with
``bed_file`` an engine-neutral ``bed.npz`` (``build_bed.py``) and no YADE options.

Physics
-------
RFT (Li, Zhang & Goldman, Science 339:1408, 2013) gives the stress on a horizontal plate pushed
straight down as sigma_z = xi alpha_z(0, pi/2) depth with alpha_z(0, pi/2) = 1, so xi [N/m^3] is
the slope of F_z / (L D) against depth; Slonaker et al. (Phys. Rev. E 95, 052901, 2017, Eq. 7)
argue xi = rho g xi_hat(mu, mu_w).

Scene
-----
The bed's grains and walls (``lmp_common.set_walls``) with the paper's ``gran/hooke/history``
of the host's ``law``.  The plate is ``n_spheres`` touching spheres of radius
``sphere_radius`` along x, centred at x = ``x_centre_L`` L, moved by ``fix move linear`` at
(0, -``speed``): position and velocity are set, never integrated, so the speed is imposed
exactly and the plate does not respond to its load.  Each plate sphere weighs
``PLATE_SPHERE_MASS``, so the law's m_eff = m_i m_j / (m_i + m_j) of a plate contact is the
grain's mass, as for a wall (YADE's plate: ``contact_law.WALL_MASS``).  Plate-plate pairs are
excluded (``lmp_common.new_lammps``); gravity and the walls act on the grains only.

The plate starts with its lowest point ``start_gap_r`` sphere radii above the highest grain top
under it and moves down until its bottom is ``max_depth_L`` L below the mean surface under it.

Surface and depth
-----------------
Surface z_s [m]: the mean over x bins of width 4 r_max (|x - x_c| <= L/2) of the highest grain
top z + r in each bin, from the bed file before the plate moves.  Depth = z_s - (z_plate - r_s).

Record
------
Every ``sample_every`` steps, at t = k ``sample_every`` dt (k >= 1): t [s], the plate's z [m]
(its centre of mass, read back), depth [m], and the grains' contact forces on the plate summed
over its spheres and averaged over every step of the interval, F_z, F_x [N] (``fix ave/time 1
N N`` of a ``compute reduce``; no other force acts on the plate's atoms).  One JSON progress
line on stdout every ``progress_wall_s`` seconds; LAMMPS's own log, errors included, in
``OUT_DIR/lammps.log``.  Result: ``OUT_DIR/result.npz`` (temporary name, then renamed) with
``t``, ``z_plate``, ``depth``, ``F_z``, ``F_x`` and ``meta_json``; exit 3 if the plate did not
reach ``max_depth_L``.

Cost: (grains x steps) / the engine's particle-steps per second (about 8e6 on a free core);
steps = travel / (speed dt).
"""
import json
import math
import os
import sys
import time

import lmp_common as lc
import numpy as np

#: Mass of each plate sphere [kg]: m_eff(grain, plate) = m_grain to 1e-27 relative.
PLATE_SPHERE_MASS = 1.0e20
#: Margin of the LAMMPS box beyond the walls and the floor [in units of r_max].
BOX_MARGIN_R = 4.0
#: Height of the LAMMPS box above the plate's start [L], so that grains thrown up beside the
#: plate stay in it (their speed scales as the plate's, ~ sqrt(g L): their rise v^2 / 2 g is a
#: fixed fraction of L).
BOX_TOP_L = 1.0
#: Extra samples past the expected travel before the run gives up [-].
EXTRA_SAMPLES = 10
#: Exit status of a plate that stopped short of ``max_depth_L``.
SHORT_EXIT = 3
#: Fields SPEC.json must hold (SI units).
REQUIRED = ("bed_file", "material", "law", "series", "dt", "g", "L", "n_spheres",
            "sphere_radius", "speed", "max_depth_L", "x_centre_L", "start_gap_r", "sample_every")


def read_spec(path):
    """The spec, or one line naming the missing or non-positive field and where it comes from."""
    with open(path) as fh:
        spec = json.load(fh)
    missing = [k for k in REQUIRED if k not in spec]
    if missing:
        raise SystemExit(f"{path}: missing field(s) {missing}; "
                         "replication.runs.xi_calibration.plate_input writes them")
    for k in ("speed", "dt", "g", "L", "max_depth_L", "sample_every"):
        if not spec[k] > 0:
            raise SystemExit(f"{path}: {k} = {spec[k]!r}; it must be > 0")
    L, n, rs = spec["L"], int(spec["n_spheres"]), spec["sphere_radius"]
    if abs(2 * n * rs - L) > 1e-9 * L:
        raise SystemExit(f"{path}: n_spheres * 2 * sphere_radius = {2 * n * rs} m; it must "
                         f"equal L = {L} m")
    return spec


def surface_under(bed, x_c, L, r_max):
    """(mean, max) [m] over x bins of width 4 r_max under the plate of each bin's highest grain
    top."""
    edges = np.linspace(x_c - 0.5 * L, x_c + 0.5 * L, max(1, int(L / (4 * r_max))) + 1)
    x, top = bed["x"], bed["z"] + bed["r"]
    k = np.searchsorted(edges, x, side="right") - 1
    inside = (k >= 0) & (k < len(edges) - 1)
    tops = np.full(len(edges) - 1, -np.inf)
    np.maximum.at(tops, k[inside], top[inside])
    tops = tops[np.isfinite(tops)]
    if not len(tops):
        raise RuntimeError(f"no grain under the plate at x = {x_c:.4g} m")
    return float(tops.mean()), float(tops.max())


def place_plate(spec, lmp, rank, z_max):
    """Add the plate's spheres, its bottom ``start_gap_r`` radii above ``z_max``; its centre z."""
    L, n, rs = spec["L"], int(spec["n_spheres"]), spec["sphere_radius"]
    x_c = spec["x_centre_L"] * L
    z0 = z_max + rs * (1.0 + spec["start_gap_r"])
    x = x_c + (np.arange(n) - 0.5 * (n - 1)) * 2 * rs
    if rank.root:
        lc.write_data("plate.data", x, np.full(n, z0), np.full(n, rs),
                      spec["material"]["density"], vz=np.full(n, -spec["speed"]),
                      atom_type=lc.BAR)
    lc.add_atoms(lmp, "plate.data", "bar")
    lmp.command(f"set type {lc.BAR} mass {PLATE_SPHERE_MASS}")
    return z0


def define_scene(spec, lmp):
    """Fixes and computes (after the atoms exist): integration, gravity, the plate's motion and
    the interval means of the grains' force on it."""
    every = int(spec["sample_every"])
    lmp.command(f"fix gravity grains gravity {spec['g']} vector 0 -1 0")
    lmp.command("fix integrate grains nve/sphere")
    lmp.command(f"fix plate bar move linear 0.0 {-spec['speed']} 0.0")
    lmp.command("fix flat all enforce2d")
    lmp.command("compute plate_f bar reduce sum fx fy")
    lmp.command(f"fix sample all ave/time 1 {every} {every} c_plate_f[1] c_plate_f[2]")
    lmp.command("variable plate_z equal xcm(bar,y)")
    lmp.command("variable n_grains equal count(grains)")


def main(spec_path, out_dir):
    t_wall = time.time()
    spec = read_spec(spec_path)
    os.makedirs(out_dir, exist_ok=True)
    bed_file = os.path.abspath(spec["bed_file"])
    os.chdir(out_dir)
    m, L, rs, dt = spec["material"], spec["L"], spec["sphere_radius"], spec["dt"]
    bed = lc.read_bed(bed_file)
    walls = bed["meta"]["walls"]
    z_mean, z_max = surface_under(bed, spec["x_centre_L"] * L, L, m["r_max"])
    margin = BOX_MARGIN_R * m["r_max"]
    top = z_max + rs * (1.0 + spec["start_gap_r"]) + BOX_TOP_L * L
    lmp = lc.new_lammps((walls["rear"] - margin, walls["front"] + margin,
                         walls["floor"] - margin, top), m["r_max"], m["r_min"], dt)
    rank = lc.Rank(lmp)
    lc.set_law(lmp, spec["law"])
    if rank.root:
        lc.write_data("bed.data", bed["x"], bed["z"], bed["r"], m["density"], vx=bed["vx"],
                      vz=bed["vz"], spin=bed["spin"])
    lc.add_atoms(lmp, "bed.data", "grains")
    lc.check_masses(lmp, "grains", float(lc.grain_mass(bed["r"], m["density"]).sum()))
    lc.set_walls(lmp, spec["law"], walls["rear"], walls["front"],
                 walls["floor"])
    z0 = place_plate(spec, lmp, rank, z_max)
    define_scene(spec, lmp)
    lmp.command("reset_timestep 0")
    every = int(spec["sample_every"])
    max_depth = spec["max_depth_L"] * L
    travel = z0 - rs - z_mean + max_depth  # [m] from the start to the deepest point
    n_total = int(math.ceil(travel / (spec["speed"] * dt)))
    n_max = n_total + EXTRA_SAMPLES * every
    n_atoms = n0 = int(lmp.get_natoms())
    lc.log(rank, {"event": "start", "n_grains": len(bed["x"]), "n_total": n_total, "dt": dt,
                  "z_surface_mean": z_mean, "z_surface_max": z_max, "speed": spec["speed"],
                  "sample_every": every, "ranks": rank.size})
    series = {k: [] for k in spec["series"]}  # the host's result schema
    step, pre, done, last_log, wall0 = 0, "yes", False, 0.0, time.time()
    while step < n_max and not done:
        lmp.command(f"run {every} pre {pre} post no")
        pre = "no"
        step = int(lmp.extract_global("ntimestep"))
        n_atoms = int(lmp.get_natoms())
        z_plate = lmp.extract_variable("plate_z")
        depth = z_mean - (z_plate - rs)
        f_x, f_z = (lmp.extract_fix("sample", 0, 1, i) for i in (0, 1))
        vals = {"t": step * dt, "z_plate": z_plate, "depth": depth, "F_z": f_z, "F_x": f_x}
        for k, values in series.items():
            values.append(float(vals[k]))
        done = depth >= max_depth
        if not (math.isfinite(f_z) and math.isfinite(f_x)):
            break
        now = time.time()
        if rank.bcast(now - last_log > spec.get("progress_wall_s", 5.0)) or done:
            last_log = now
            lc.log(rank, {"event": "progress", "iter": step, "n_total": n_total,
                          "depth_L": depth / L, "F_z": f_z,
                          "steps_per_s": step / max(now - wall0, 1e-9)})
    wall = time.time() - t_wall
    meta = {"z_surface_mean": z_mean, "z_surface_max": z_max, "z0": z0,
            "n_grains": len(bed["x"]), "lost_grains": n0 - n_atoms, "iterations": step,
            "reached_max_depth": bool(done), "wall_time_s": wall, "dt": dt,
            "plate_area_per_D_m": L, "engine": "lammps", "lammps_version": lmp.version(),
            "ranks": rank.size}
    d = {k: np.array(v) for k, v in series.items()}
    d["meta_json"] = np.array(json.dumps(meta))
    lc.save_atomic(rank, "result.npz", lambda tmp: np.savez(open(tmp, "wb"), **d))
    lc.log(rank, {"event": "done", "wall_time_s": wall, "reached_max_depth": bool(done),
                  "samples": len(series["t"]), "iter": step})
    lmp.close()
    if not done:
        sys.exit(SHORT_EXIT)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
