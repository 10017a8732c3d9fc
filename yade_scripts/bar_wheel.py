"""The bar wheel driven across a settled bed: the DEM run behind Figs. 6-8.

Usage (inside YADE): ``yade -n -x bar_wheel.py RUN.json OUT_DIR``

RUN.json is the host's run spec (SI units, see ``replication.dem.specs``) plus ``bed_file``
(the settled bed's ``bed.yade.gz``).  Scene: the bed as saved by ``build_bed.py``; a bar of
``n_spheres`` touching spheres of radius ``sphere_radius`` along x (the paper's "fully rough
bar", length L = 2 n r), one rigid body (YADE clump) of mass M, rotations blocked and its
angular velocity imposed as +omega about +y (drives toward +x), x and z free, gravity g on
grains and wheel.

Initial state (the same in units of L for both tests of a pair): at rest, bar horizontal
(angle 0), centre at x = ``start_x_L`` L, hub at ``hub_height_L`` L above the local bed
surface, the local surface being the highest grain top (z + r) among the grains under the bar
(|x - x_hub| <= L/2 + r).

Records every ``sample_interval_t_tilde`` sqrt(L/g) seconds: t [s], hub x, z [m], rotation
angle [rad] (from the body's orientation, unwrapped), V = hub x-velocity [m/s] (instantaneous
and averaged over the interval), T_y [N m] (clump torque read after NewtonIntegrator, averaged
over every step of the interval) and P = -omega T_y [W]; snapshots of grain and wheel
positions at ``snapshot_t_tilde``.  Grains above ``exit_height_L`` L or outside the walls are
erased and counted.  Progress: one JSON line per event on stdout.  Checkpoints every
``checkpoint_wall_s`` seconds (``checkpoint.yade.gz`` + ``checkpoint.npz``); a rerun with the
same OUT_DIR resumes from them.  Result: ``OUT_DIR/result.npz`` (temp name, then rename).

Cost: about 1.7e6 particle-steps/s per core (measured in ``replication.dem.tiers``).
"""
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from yade import O, utils  # noqa: E402
from yade.wrapper import PyRunner  # noqa: E402

import __main__  # noqa: E402


def log(obj):
    print(json.dumps(obj), flush=True)


def grains():
    """(ids, x, z, r) of the bed's grains (dynamic spheres that are not clump members)."""
    out = []
    for b in O.bodies:
        if b is None or b.isClumpMember or b.isClump or not b.dynamic:
            continue
        if not isinstance(b.shape, utils.Sphere):
            continue
        out.append((b.id, b.state.pos[0], b.state.pos[2], b.shape.radius))
    a = np.array(out)
    return a[:, 0].astype(int), a[:, 1], a[:, 2], a[:, 3]


def local_surface(x_hub, L):
    """Highest grain top z + r [m] among grains under the bar."""
    _, x, z, r = grains()
    sel = np.abs(x - x_hub) <= 0.5 * L + r
    if not sel.any():
        raise RuntimeError(f"no grain under the bar at x = {x_hub:.4g} m")
    return float((z + r)[sel].max())


def bar_angle(ori):
    """Rotation angle about +y [rad] of the bar's x axis (z' = -sin(angle))."""
    ex = ori * utils.Vector3(1, 0, 0)
    return math.atan2(-ex[2], ex[0])


class Conveyor:
    """A moving window of bed: fresh settled segments ahead, grains far behind erased.

    The segment is the bed's first ``segment_L`` L (grains that settled against the rear wall,
    so its rear face is flat like the front face that settled against the front wall): when the
    hub comes within ``ahead_L`` L of the front wall, a copy (at rest, contacts rebuilt from the
    same overlaps, shear history reset) is placed against the front wall and the wall moves
    forward by ``segment_L`` L; grains more than ``behind_L`` L behind the hub are erased and the
    rear wall follows.  Cost then depends on the window, not on the distance travelled.
    """

    def __init__(self, run, out_dir, fixer):
        c = run["conveyor"]
        L = run["L"]
        self.seg = c["segment_L"] * L
        self.ahead = c["ahead_L"] * L
        self.behind = c["behind_L"] * L
        self.fixer = fixer
        path = os.path.join(out_dir, "segment.npy")
        if not os.path.exists(path):  # first start: take the segment from the settled bed
            rows = []
            for b in O.bodies:
                if b is None or b.isClumpMember or b.isClump or not b.dynamic:
                    continue
                if b.state.pos[0] - b.shape.radius < self.seg:
                    rows.append((b.state.pos[0], b.state.pos[2], b.shape.radius, b.material.id))
            tmp = os.path.join(out_dir, "segment.tmp.npy")
            np.save(tmp, np.array(rows))
            os.replace(tmp, path)
        self.rows = np.load(path)
        side = sorted((b.state.pos[0], b.id) for b in O.bodies
                      if b is not None and isinstance(b.shape, utils.Wall) and b.shape.axis == 0)
        if len(side) != 2:
            raise RuntimeError(f"expected a rear and a front wall, found {len(side)} x-walls")
        self.walls = {"rear": side[0][1], "front": side[1][1]}

    @property
    def front(self):
        return O.bodies[self.walls["front"]].state.pos[0]

    @property
    def rear(self):
        return O.bodies[self.walls["rear"]].state.pos[0]

    def update(self, hub_x):
        changed = False
        while hub_x + self.ahead > self.front:
            x0 = self.front
            for x, z, r, mid in self.rows:
                b = utils.sphere((x0 + x, 0.0, z), r, material=O.materials[int(mid)])
                b.state.blockedDOFs = "yXZ"
                O.bodies.append(b)
            O.bodies[self.walls["front"]].state.pos = (x0 + self.seg, 0, 0)
            changed = True
        cut = hub_x - self.behind
        if cut > self.rear + 0.25 * self.seg:
            for b in O.bodies:
                if b is None or b.isClumpMember or b.isClump or not b.dynamic:
                    continue
                if b.state.pos[0] - b.shape.radius < cut:
                    O.bodies.erase(b.id)
            O.bodies[self.walls["rear"]].state.pos = (cut, 0, 0)
            changed = True
        if changed:
            self.fixer.refresh_masses()


class Recorder:
    """Per-step accumulation and fixed-interval samples; checkpoints and grain removal."""

    def __init__(self, run, out_dir, cid, members, time0, iter0):
        self.time0 = time0  # [s] scene time at t = 0
        self.it0 = iter0  # scene iteration at t = 0
        self.run = run
        self.out_dir = out_dir
        self.cid = cid
        self.members = members
        self.t_scale = math.sqrt(run["L"] / run["g"])  # [s] per unit t_tilde
        self.every = max(1, int(round(run["sample_interval_t_tilde"] * self.t_scale / O.dt)))
        n = int(math.ceil(run["duration_t_tilde"] * self.t_scale / O.dt))
        self.n_total = int(math.ceil(n / self.every)) * self.every  # ends on a sample
        self.series = {k: [] for k in run["series"]}  # the host's result schema
        self.acc_T = 0.0
        self.acc_V = 0.0
        self.acc_n = 0
        self.last_angle = None
        self.turns = 0.0
        self.removed = 0
        self.snap_t = list(run.get("snapshot_t_tilde", []))
        self.snaps = {}
        self.stop_reason = None
        self.iter0 = O.iter
        self.wall0 = time.time()
        self.last_ckpt = time.time()
        self.last_log = 0.0
        self.wall_before = 0.0
        self.skip_iter = -1
        self.length = run["bed_length_L"] * run["L"]
        self.rear = 0.0
        self.conveyor = None
        self.top = run["exit_height_L"] * run["L"]
        self.floor = -run["bed_depth_L"] * run["L"]

    # state that must survive a checkpoint
    def state(self):
        d = {f"series_{k}": np.array(v) for k, v in self.series.items()}
        d.update({f"snap_{k}": v for k, v in self.snaps.items()})
        d["scalars"] = np.array([self.acc_T, self.acc_V, self.acc_n, self.turns,
                                 np.nan if self.last_angle is None else self.last_angle,
                                 self.removed, O.iter, self.wall_before + time.time() - self.wall0])
        return d

    def restore(self, d):
        for k in self.series:
            self.series[k] = list(d[f"series_{k}"])
        for key in d.files:
            if key.startswith("snap_"):
                self.snaps[key[5:]] = d[key]
        s = d["scalars"]
        self.acc_T, self.acc_V, self.acc_n, self.turns = float(s[0]), float(s[1]), int(s[2]), float(s[3])
        self.last_angle = None if np.isnan(s[4]) else float(s[4])
        self.removed = int(s[5])
        if int(s[6]) != O.iter:
            raise RuntimeError(f"checkpoint mismatch: npz at iteration {int(s[6])}, scene at {O.iter}")
        self.wall_before = float(s[7])
        # the checkpoint was written inside step s[6], before YADE advanced its counter, so the
        # resumed scene repeats that step's label: its sample is already recorded
        self.skip_iter = int(s[6])

    def __call__(self):
        if O.iter == self.skip_iter:
            self.acc_T = self.acc_V = 0.0
            self.acc_n = 0
            return
        clump = O.bodies[self.cid]
        T = O.forces.t(self.cid, sync=True)
        self.acc_T += T[1]
        self.acc_V += clump.state.vel[0]
        self.acc_n += 1
        if (O.iter - self.it0) % self.every:
            return
        self.sample(clump, T)

    def sample(self, clump, T):
        run = self.run
        a = bar_angle(clump.state.ori)
        if self.last_angle is not None:
            d = a - self.last_angle
            self.turns += d - 2 * math.pi * round(d / (2 * math.pi))
        else:  # first sample: angle counted from the run's initial angle
            self.turns = run["initial_angle"]
        self.last_angle = a
        T_mean = self.acc_T / max(self.acc_n, 1)
        V_mean = self.acc_V / max(self.acc_n, 1)
        check = 0.0
        if run.get("check_torque"):
            c = clump.state.pos
            tot = utils.Vector3(0, 0, 0)
            for m in self.members:
                f = O.forces.f(m, sync=True)
                tot += (O.bodies[m].state.pos - c).cross(f) + O.forces.t(m, sync=True)
            check = abs(tot[1] - T[1]) / max(abs(T[1]), 1e-30)
        vals = {"t": O.time - self.time0, "x": clump.state.pos[0], "z": clump.state.pos[2],
                "angle": self.turns, "V": clump.state.vel[0], "V_mean": V_mean, "T_y": T_mean,
                "P": -run["omega"] * T_mean, "omega_y": clump.state.angVel[1],
                "torque_check": check}
        for k, values in self.series.items():
            values.append(float(vals[k]))
        self.acc_T = self.acc_V = 0.0
        self.acc_n = 0
        self.remove_escaped()
        t_tilde = (O.time - self.time0) / self.t_scale
        for ts in self.snap_t:
            key = f"{ts:g}"
            if key not in self.snaps and t_tilde >= ts:
                self.snapshot(key)
        if self.conveyor is not None:
            self.conveyor.update(clump.state.pos[0])
            self.rear, self.length = self.conveyor.rear, self.conveyor.front
        elif clump.state.pos[0] > self.length - run["stop_before_wall_L"] * run["L"]:
            self.stop_reason = "reached_end_of_bed"
        if not np.isfinite(clump.state.pos[0]) or not np.isfinite(T[1]):
            self.stop_reason = "non_finite"
        if O.iter - self.it0 >= self.n_total:
            self.stop_reason = "duration"
        now = time.time()
        if self.stop_reason or now - self.last_log > run.get("progress_wall_s", 5.0):
            self.last_log = now
            rate = (O.iter - self.iter0) / max(now - self.wall0, 1e-9)
            log({"event": "progress", "iter": O.iter - self.it0, "n_total": self.n_total,
                 "t_tilde": t_tilde, "duration_t_tilde": run["duration_t_tilde"],
                 "steps_per_s": rate, "eta_s": (self.n_total - O.iter + self.it0) / max(rate, 1e-9),
                 "x_L": clump.state.pos[0] / run["L"], "removed": self.removed})
        if now - self.last_ckpt > run["checkpoint_wall_s"] and not self.stop_reason:
            self.checkpoint()
        if self.stop_reason:
            O.pause()

    def remove_escaped(self):
        ids, x, z, r = grains()
        bad = (z > self.top) | (x < self.rear) | (x > self.length) | (z < self.floor - r)
        for i in ids[bad]:
            O.bodies.erase(int(i))
        self.removed += int(bad.sum())

    def snapshot(self, key):
        _, x, z, r = grains()
        wx = [O.bodies[m].state.pos[0] for m in self.members]
        wz = [O.bodies[m].state.pos[2] for m in self.members]
        self.snaps[key] = np.concatenate([[O.time - self.time0, len(x), len(wx)], x, z, r, wx, wz])

    def checkpoint(self):
        tmp_npz = os.path.join(self.out_dir, "checkpoint.tmp.npz")
        tmp_scene = os.path.join(self.out_dir, "checkpoint.tmp.yade.gz")
        np.savez(tmp_npz, **self.state())
        O.save(tmp_scene)
        os.replace(tmp_npz, os.path.join(self.out_dir, "checkpoint.npz"))
        os.replace(tmp_scene, os.path.join(self.out_dir, "checkpoint.yade.gz"))
        self.last_ckpt = time.time()
        log({"event": "checkpoint", "iter": O.iter})


def place_wheel(run, mats):
    L = run["L"]
    n = int(run["n_spheres"])
    rs = run["sphere_radius"]
    if abs(2 * n * rs - L) > 1e-9:
        raise ValueError(f"n_spheres * 2 * sphere_radius = {2 * n * rs} m must equal L = {L} m")
    x0 = run["start_x_L"] * L
    z0 = local_surface(x0, L) + run["hub_height_L"] * L
    if run["hub_height_L"] * L <= rs:
        raise ValueError(f"hub_height_L = {run['hub_height_L']} puts the bar into the bed; "
                         f"need hub_height_L * L > sphere_radius = {rs} m")
    th = run["initial_angle"]
    spheres = []
    for k in range(n):
        s = (k - 0.5 * (n - 1)) * 2 * rs
        spheres.append(utils.sphere((x0 + s * math.cos(th), 0.0, z0 - s * math.sin(th)), rs,
                                    material=mats.other))
    cid, members = O.bodies.appendClumped(spheres)
    clump = O.bodies[cid]
    clump.state.mass = run["M"]
    clump.state.blockedDOFs = "yXYZ"
    clump.state.vel = (0, 0, 0)
    clump.state.angVel = (0, run["omega"], 0)
    for m in members:
        O.bodies[m].state.mass = run["M"]  # YADE's placeholder m_eff sees the rigid body's mass
    return cid, list(members), z0


def main(run_path, out_dir):
    with open(run_path) as fh:
        run = json.load(fh)
    os.makedirs(out_dir, exist_ok=True)
    m = run["material"]
    law = contact_law.law_of(run)
    ckpt = os.path.join(out_dir, "checkpoint.yade.gz")
    resumed = os.path.exists(ckpt) and os.path.exists(os.path.join(out_dir, "checkpoint.npz"))
    O.load(ckpt if resumed else run["bed_file"])
    if abs(O.dt - run["dt"]) > 1e-12 * run["dt"]:
        log({"event": "warning", "message": f"bed saved with dt={O.dt}, run uses {run['dt']}"})
    if resumed:
        info = json.load(open(os.path.join(out_dir, "wheel.json")))
        cid, members = info["cid"], info["members"]
    else:
        mats = contact_law.Materials.from_scene(law, m["r_min"], m["r_max"], run["n_size_classes"])
        cid, members, z0 = place_wheel(run, mats)
        # the bed's clock keeps running (YADE's O.time cannot be reset): t = 0 is now
        info = {"cid": cid, "members": members, "z0": z0, "time0": O.time, "iter0": O.iter}
        with open(os.path.join(out_dir, "wheel.json"), "w") as fh:
            json.dump(info, fh)
    __main__.WHEEL_MEMBERS = members
    rec = Recorder(run, out_dir, cid, members, info["time0"], info["iter0"])
    __main__.RECORDER = rec
    fixer = contact_law.install(law, gravity=run["g"], dt=run["dt"],
                                fixer_period=run["fixer_period"],
                        runners_after=[PyRunner(command="RECORDER()", iterPeriod=1,
                                                label="recorder")])
    if run.get("conveyor"):
        rec.conveyor = Conveyor(run, out_dir, fixer)
        rec.rear, rec.length = rec.conveyor.rear, rec.conveyor.front
    if resumed:
        rec.restore(np.load(os.path.join(out_dir, "checkpoint.npz")))
    log({"event": "start", "resumed": resumed, "iter": O.iter - rec.it0, "n_total": rec.n_total,
         "n_bodies": len(O.bodies), "dt": O.dt, "sample_every": rec.every})
    O.run(rec.n_total - (O.iter - rec.it0) + 1, True)
    wall = rec.wall_before + time.time() - rec.wall0
    rec.stop_reason = rec.stop_reason or "duration"
    d = rec.state()
    d["meta_json"] = np.array(json.dumps({
        "stop_reason": rec.stop_reason, "removed_grains": rec.removed, "iterations": O.iter,
        "wall_time_s": wall, "dt": O.dt, "z0": info.get("z0"), "resumed": resumed,
        "n_grains_end": int(len(grains()[0])), "yade_version": str(getattr(__import__("yade.config", fromlist=["version"]), "version", "?")),
    }))
    tmp = os.path.join(out_dir, "result.tmp.npz")
    np.savez(tmp, **d)
    os.replace(tmp, os.path.join(out_dir, "result.npz"))
    for f in ("checkpoint.yade.gz", "checkpoint.npz"):
        if os.path.exists(os.path.join(out_dir, f)):
            os.remove(os.path.join(out_dir, f))
    log({"event": "done", "stop_reason": rec.stop_reason, "wall_time_s": wall, "iter": O.iter})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
