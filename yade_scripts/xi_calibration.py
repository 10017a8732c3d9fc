"""Vertical penetration of a horizontal bar-plate into a settled 2D bed: the RFT constant xi.

Usage (inside YADE): ``yade -n -j1 -x xi_calibration.py SPEC.json OUT_DIR``

Physics
-------
Granular resistive force theory (Li, Zhang & Goldman, Science 339:1408, 2013) gives the stress
on a horizontal plate pushed straight down as sigma_z = xi * alpha_z(0, pi/2) * depth with
alpha_z(0, pi/2) = 1 exactly (``../shared/reference/rft.md``), so xi [N/m^3] is the slope of
F_z / (L D) against depth.  The paper (Slonaker et al., Phys. Rev. E 95, 052901, 2017, Eq. 7)
argues xi = rho g xi_hat(mu, mu_w).

Scene
-----
The bed saved by ``build_bed.py`` (walls at x = 0, x = bed length, floor at z = -bed depth,
free surface cut at z = 0, same contact law and stiffness tier as the bar-wheel runs through
``contact_law``).  The plate is built like the bar wheel (``bar_wheel.place_wheel``): a line of
``n_spheres`` touching spheres of radius ``sphere_radius`` along x, one YADE clump, centred at
x = ``x_centre_L`` L; here every degree of freedom is blocked (``blockedDOFs = 'xyzXYZ'``) and the
clump keeps the imposed velocity (0, 0, -``speed``): a kinematic plate, no rotation, no
response to its load.  Its effective mass in the contact law is ``contact_law.WALL_MASS`` (a
body of imposed motion is an infinitely heavy partner), so every plate-grain dashpot is
m_grain gamma_n, as for a wall.

The plate starts at rest-free height: its lowest point ``start_gap_r`` sphere radii above the
highest grain top under it, and moves down at constant speed until its bottom is
``max_depth_L`` L below the mean surface under it.

Surface and depth
-----------------
Surface z_s [m]: the mean over x bins of width 4 r_max (|x - x_c| <= L/2) of the highest grain
top z + r in each bin, measured once before the plate moves.  Depth = z_s - (z_plate - r_s),
the plate's bottom below that surface (positive in the bed).  xi, a slope, does not depend on
this reference.

Record
------
Every ``sample_every`` steps: time [s], plate centre z [m], depth [m], and the contact forces
on the plate summed over its spheres and averaged over every step of the interval, F_z, F_x [N]
(read in a PyRunner after NewtonIntegrator; gravity is not in ``O.forces``, so these are the
grains' forces alone).  One JSON progress line on stdout every ``progress_wall_s`` seconds.
Result: ``OUT_DIR/result.npz`` (written to a temporary name, then renamed) with arrays ``t``,
``z_plate``, ``depth``, ``F_z``, ``F_x`` and ``meta_json``.

Cost: about (grains x steps) / 1.2e6 s on one core; steps = max travel / (speed dt).
"""
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from scene_io import grains, log  # noqa: E402
from yade import O, utils  # noqa: E402
from yade.wrapper import PyRunner  # noqa: E402

import __main__  # noqa: E402

#: Mass given to each plate sphere [kg]; only YADE's placeholder dashpot of a new contact
#: sees it, for one step, before ``contact_law.DampingFixer`` sets the exact m_grain gamma_n.
PLATE_MEMBER_MASS = 1.0e-3
#: Fields SPEC.json must hold (SI units).
REQUIRED = ("bed_file", "material", "law", "series", "dt", "n_size_classes", "fixer_period",
            "g", "L", "n_spheres", "sphere_radius", "speed", "max_depth_L", "x_centre_L",
            "start_gap_r", "sample_every")


def surface_under(x_c, L, r_max):
    """(mean, max) of the highest grain top [m] per x bin of width 4 r_max under the plate."""
    _, x, z, r = grains()
    edges = np.linspace(x_c - 0.5 * L, x_c + 0.5 * L, max(1, int(L / (4 * r_max))) + 1)
    tops = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = (x >= a) & (x < b)
        if sel.any():
            tops.append(float((z + r)[sel].max()))
    if not tops:
        raise RuntimeError(f"no grain under the plate at x = {x_c:.4g} m")
    return float(np.mean(tops)), float(np.max(tops)), len(x)


class Recorder:
    """Per-step force accumulation on the plate; samples every ``sample_every`` steps."""

    def __init__(self, spec, cid, members, z_surface):
        self.spec = spec
        self.cid = cid
        self.members = members
        self.rs = spec["sphere_radius"]
        self.z_s = z_surface
        self.every = int(spec["sample_every"])
        self.max_depth = spec["max_depth_L"] * spec["L"]
        self.acc = np.zeros(2)
        self.n = 0
        self.series = {k: [] for k in spec["series"]}  # the host's result schema
        self.t0 = O.time
        self.it0 = O.iter
        self.wall0 = time.time()
        self.last_log = 0.0
        self.done = False

    def depth(self):
        return self.z_s - (O.bodies[self.cid].state.pos[2] - self.rs)

    def __call__(self):
        fx = fz = 0.0
        for m in self.members:
            f = O.forces.f(m, sync=True)
            fx += f[0]
            fz += f[2]
        self.acc += (fz, fx)
        self.n += 1
        if (O.iter - self.it0) % self.every:
            return
        fz_m, fx_m = self.acc / self.n
        self.acc[:] = 0.0
        self.n = 0
        d = self.depth()
        vals = {"t": O.time - self.t0, "z_plate": O.bodies[self.cid].state.pos[2], "depth": d,
                "F_z": fz_m, "F_x": fx_m}
        for k, values in self.series.items():
            values.append(float(vals[k]))
        now = time.time()
        if d >= self.max_depth:
            self.done = True
        if self.done or now - self.last_log > self.spec.get("progress_wall_s", 5.0):
            self.last_log = now
            rate = (O.iter - self.it0) / max(now - self.wall0, 1e-9)
            log({"event": "progress", "iter": O.iter - self.it0, "n_total": self.spec["n_total"],
                 "depth_L": d / self.spec["L"], "F_z": fz_m, "steps_per_s": rate})
        if self.done:
            O.pause()


def place_plate(spec, mats):
    """Clump of ``n_spheres`` spheres along x, bottom ``start_gap_r`` r above the highest top."""
    L, n, rs = spec["L"], int(spec["n_spheres"]), spec["sphere_radius"]
    if abs(2 * n * rs - L) > 1e-9 * L:
        raise ValueError(f"n_spheres * 2 * sphere_radius = {2 * n * rs} m must equal L = {L} m")
    x_c = spec["x_centre_L"] * L
    z_mean, z_max, n_grains = surface_under(x_c, L, spec["material"]["r_max"])
    z0 = z_max + rs * (1.0 + spec["start_gap_r"])
    spheres = [utils.sphere((x_c + (k - 0.5 * (n - 1)) * 2 * rs, 0.0, z0), rs, material=mats.other)
               for k in range(n)]
    cid, members = O.bodies.appendClumped(spheres)
    clump = O.bodies[cid]
    clump.state.mass = contact_law.WALL_MASS
    clump.state.blockedDOFs = "xyzXYZ"
    clump.state.vel = (0.0, 0.0, -spec["speed"])
    clump.state.angVel = (0.0, 0.0, 0.0)
    for m in members:
        O.bodies[m].state.mass = PLATE_MEMBER_MASS
    return cid, list(members), z_mean, z_max, n_grains


def main(spec_path, out_dir):
    t_wall = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    missing = [k for k in REQUIRED if k not in spec]
    if missing:
        raise SystemExit(f"{spec_path}: missing field(s) {missing}; see the module docstring")
    for k in ("speed", "dt", "g", "L", "max_depth_L"):
        if not spec[k] > 0:
            raise SystemExit(f"{spec_path}: {k} = {spec[k]!r} must be > 0")
    os.makedirs(out_dir, exist_ok=True)
    m = spec["material"]
    law = contact_law.law_of(spec)
    O.load(spec["bed_file"])
    mats = contact_law.Materials.from_scene(law, m["r_min"], m["r_max"], spec["n_size_classes"])
    cid, members, z_mean, z_max, n_grains = place_plate(spec, mats)
    travel = z_max + spec["sphere_radius"] * spec["start_gap_r"] - z_mean \
        + spec["max_depth_L"] * spec["L"]  # [m] from start to the deepest point
    spec["n_total"] = int(math.ceil(travel / (spec["speed"] * spec["dt"])))
    __main__.WHEEL_MEMBERS = members
    rec = Recorder(spec, cid, members, z_mean)
    __main__.XI_RECORDER = rec
    contact_law.install(law, gravity=spec["g"], dt=spec["dt"], fixer_period=spec["fixer_period"],
                        runners_after=[PyRunner(command="XI_RECORDER()", iterPeriod=1,
                                                label="xi_recorder")])
    log({"event": "start", "n_grains": n_grains, "n_total": spec["n_total"], "dt": O.dt,
         "z_surface_mean": z_mean, "z_surface_max": z_max, "speed": spec["speed"]})
    O.run(spec["n_total"] + 10 * rec.every, True)
    wall = time.time() - t_wall
    meta = {"z_surface_mean": z_mean, "z_surface_max": z_max, "n_grains": n_grains,
            "iterations": O.iter - rec.it0, "reached_max_depth": rec.done, "wall_time_s": wall,
            "dt": O.dt, "plate_area_per_D_m": spec["L"],
            "yade_version": str(getattr(__import__("yade.config", fromlist=["version"]),
                                        "version", "?"))}
    d = {k: np.array(v) for k, v in rec.series.items()}
    d["meta_json"] = np.array(json.dumps(meta))
    tmp = os.path.join(out_dir, "result.tmp.npz")
    np.savez(tmp, **d)
    os.replace(tmp, os.path.join(out_dir, "result.npz"))
    log({"event": "done", "wall_time_s": wall, "reached_max_depth": rec.done,
         "samples": len(rec.series["t"])})
    if not rec.done:
        sys.exit(3)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
