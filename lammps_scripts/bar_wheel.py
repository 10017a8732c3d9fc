"""The bar wheel driven across a settled bed in LAMMPS: the DEM run behind Figs. 6-8.

Usage: ``[mpirun -np N] python3 bar_wheel.py RUN.json OUT_DIR``

RUN.json is the run spec ``yade_scripts/bar_wheel.py`` reads (SI units, see
``replication.dem.specs``), with ``bed_file`` an engine-neutral ``bed.npz`` and, optionally,
``frame_interval_t_tilde`` (movie frames).  The scene and its contract are those of the YADE
script: the bar is ``n_spheres`` touching spheres of radius ``sphere_radius`` along x, one rigid
body (``fix rigid``, torque off: its angular momentum, hence omega, is held exactly) of mass M,
x and z free, gravity on grains and bar; it starts at rest, horizontal, its hub
``hub_height_L`` L above the highest grain top under it, ``start_x_L`` L from the rear wall.

Every ``sample_interval_t_tilde`` sqrt(L/g) it records t [s], hub x, z [m], the bar's angle
[rad] (from its end spheres, unwrapped), V (hub x-velocity, instantaneous and averaged over
every step of the interval) [m/s], T_y [N m] (the grains' torque on the bar about its centre,
forces and contact torques on its spheres, averaged over every step; T_y = -T_z of LAMMPS's
frame) and P = -omega T_y [W]; snapshots at ``snapshot_t_tilde``; with
``frame_interval_t_tilde``, frames of every grain and bar sphere (float32, ``frames.npz``).
Grains above ``exit_height_L`` L, behind the rear wall or beyond the front, are deleted and
counted; the moving window (``conveyor``) copies the grains that lie wholly in the bed's first
``segment_L`` L ahead of the front wall (:func:`segment_of`) and deletes grains far behind.  Checkpoints every ``checkpoint_wall_s``: a folder
``checkpoint/`` (LAMMPS's restart file, the samples, the frames and the window, each stamped with
its step) written whole under another name, then renamed; a rerun with the same OUT_DIR resumes
from it.  Result: ``OUT_DIR/result.npz`` with the YADE script's schema.
"""
import json
import math
import os
import shutil
import sys
import time

import lmp_common as lc
import numpy as np

#: Margin of the LAMMPS box beyond the walls and above the exit height [in units of r_max].
BOX_MARGIN_R = 4.0


class Window:
    """The walls and LAMMPS box around the wheel, and the moving window of bed."""

    def __init__(self, run, lmp, rank, rear, front, floor, segment=None):
        self.run, self.lmp, self.rank = run, lmp, rank
        self.rear, self.front, self.floor = rear, front, floor
        m = run["material"]
        self.margin = BOX_MARGIN_R * m["r_max"]
        self.top = run["exit_height_L"] * run["L"]
        self.segment = segment  # (x - rear, z, r) of segment_of, or None
        c = run.get("conveyor")
        L = run["L"]
        self.seg = c["segment_L"] * L if c else None
        self.ahead = c["ahead_L"] * L if c else None
        self.behind = c["behind_L"] * L if c else None

    def apply(self, box=True):
        """Walls at rear/front/floor and the box around them (after any change); a resumed
        run keeps its restart file's box (LAMMPS allows no change_box before its first run)."""
        lmp, m = self.lmp, self.run["material"]
        if box:
            lmp.command(f"change_box all x final {self.rear - self.margin} {self.front + self.margin}"
                        f" y final {self.floor - self.margin} {self.top + self.margin} units box")
        lc.set_walls(lmp, self.run["law"], self.rear, self.front, self.floor)
        if lmp.has_id("region", "inside"):
            lmp.command("region inside delete")
        lmp.command(f"region inside block {self.rear} {self.front} {self.floor - m['r_max']} "
                    f"{self.top} INF INF units box")

    def update(self, hub_x):
        """Feed a segment ahead / delete grains far behind; True if anything changed."""
        if self.seg is None:
            return False
        changed = False
        while hub_x + self.ahead > self.front:
            x, z, r = self.segment
            if self.rank.root:  # rank 0 writes it and reads it for every rank
                lc.write_data("segment.data", x, z, r, self.run["material"]["density"])
            self.front += self.seg
            self.lmp.command(f"change_box all x final {self.rear - self.margin} "
                             f"{self.front + self.margin} units box")
            lc.add_atoms(self.lmp, "segment.data", "grains", dx=self.front - self.seg)
            changed = True
        cut = hub_x - self.behind
        if cut > self.rear + 0.25 * self.seg:
            m = self.run["material"]
            self.lmp.command(f"region behind block INF {cut + m['r_max']} INF INF INF INF "
                             "units box")
            self.lmp.command("group behind region behind")
            self.lmp.command("group behind intersect behind grains")
            self.lmp.command("delete_atoms group behind compress no")
            self.lmp.command("group behind delete")
            self.lmp.command("region behind delete")
            self.rear = cut
            changed = True
        if changed:
            self.apply()
        return changed


def segment_of(bed, rear, length):
    """(x - rear, z, r) [m] of the grains of ``bed`` that lie wholly within ``length`` of its
    rear wall at ``rear``: the block the window copies ahead of the front wall.

    Its rear face settled flat against the rear wall, so it meets the flat face the bed settled
    against the front wall; no grain reaches past ``length``, so the copy leaves the front wall
    (moved forward by ``length``) untouched.  A grain straddling ``length`` would overlap the
    moved wall by up to its radius, a force of order k r, about 1e6 times its weight at the
    paper's stiffness: the copy would explode.
    """
    inside = bed["x"] + bed["r"] <= rear + length
    return bed["x"][inside] - rear, bed["z"][inside], bed["r"][inside]


def place_bar(run, lmp, rank, bed):
    """Add the bar above the bed; (hub z at t = 0 [m], ids of its first and last sphere)."""
    L, n, rs = run["L"], int(run["n_spheres"]), run["sphere_radius"]
    if abs(2 * n * rs - L) > 1e-9:
        raise ValueError(f"n_spheres * 2 * sphere_radius = {2 * n * rs} m must equal L = {L} m")
    x0 = run["start_x_L"] * L
    under = np.abs(bed["x"] - x0) <= 0.5 * L + bed["r"]
    if not under.any():
        raise RuntimeError(f"no grain under the bar at x = {x0:.4g} m")
    z0 = float((bed["z"] + bed["r"])[under].max()) + run["hub_height_L"] * L
    th, om = run["initial_angle"], run["omega"]
    s = (np.arange(n) - 0.5 * (n - 1)) * 2 * rs
    bx, bz = x0 + s * math.cos(th), z0 - s * math.sin(th)
    # v = omega e_y x r about the hub; each sphere spins at omega too, so the angular momentum
    # fix rigid derives (spheres' own inertia included) gives omega exactly
    vx, vz = -om * s * math.sin(th), -om * s * math.cos(th)
    if rank.root:
        lc.write_data("bar.data", bx, bz, np.full(n, rs), run["material"]["density"], vx=vx,
                      vz=vz, spin=np.full(n, om), atom_type=lc.BAR)
    first = int(lmp.get_natoms()) + 1
    lc.add_atoms(lmp, "bar.data", "bar")
    lmp.command(f"set type {lc.BAR} mass {run['M'] / n}")
    return z0, (first, first + n - 1)


class Recorder:
    """Samples, snapshots, frames and the state a checkpoint keeps."""

    def __init__(self, run, ends):
        self.run = run
        self.ends = ends
        self.series = {k: [] for k in run["series"]}  # the host's result schema
        self.snaps, self.frames = {}, {"t": [], "grains": [], "bar": []}
        self.turns = None
        self.last_angle = None
        self.removed = 0
        self.wall_before = 0.0

    def state(self, wall_s=None):
        """The arrays of ``result.npz`` (and of a checkpoint, with the wall time ``wall_s`` [s]
        spent so far)."""
        d = {f"series_{k}": np.array(v) for k, v in self.series.items()}
        d.update({f"snap_{k}": v for k, v in self.snaps.items()})
        d["scalars"] = np.array([np.nan if self.turns is None else self.turns,
                                 np.nan if self.last_angle is None else self.last_angle,
                                 self.removed, self.wall_before if wall_s is None else wall_s])
        return d

    def restore(self, d):
        for k in self.series:
            self.series[k] = list(d[f"series_{k}"])
        for key in d.files:
            if key.startswith("snap_"):
                self.snaps[key[5:]] = d[key]
        s = d["scalars"]
        self.turns = None if np.isnan(s[0]) else float(s[0])
        self.last_angle = None if np.isnan(s[1]) else float(s[1])
        self.removed, self.wall_before = int(s[2]), float(s[3])

    def angle(self, a):
        """Unwrapped rotation angle [rad] from the bar's current angle ``a`` (the first sample
        counts from the run's initial angle, less than half a turn away)."""
        if self.last_angle is None:
            a0 = self.run["initial_angle"]
            self.turns = a0 + (a - a0) - 2 * math.pi * round((a - a0) / (2 * math.pi))
        else:
            d = a - self.last_angle
            self.turns += d - 2 * math.pi * round(d / (2 * math.pi))
        self.last_angle = a
        return self.turns


def frame(lmp):
    """(grain x, z, r; bar x, z) now, float32, package frame."""
    n = int(lmp.get_natoms())
    types = np.array(lmp.gather_atoms_concat("type", 0, 1)[:n])
    pos = np.array(lmp.gather_atoms_concat("x", 1, 3)[: 3 * n]).reshape(n, 3)
    rad = np.array(lmp.gather_atoms_concat("radius", 1, 1)[:n])
    g, b = types == lc.GRAIN, types == lc.BAR
    return pos[g, 0], pos[g, 1], rad[g], pos[b, 0], pos[b, 1]


def define_scene(run, lmp, ends):
    """Fixes and computes of the run (after atoms exist, before the first run)."""
    lmp.command(f"fix gravity all gravity {run['g']} vector 0 -1 0")
    lmp.command("fix move grains nve/sphere")
    if run.get("drawbar_force"):
        n = int(run["n_spheres"])
        lmp.command(f"fix pull bar addforce {-run['drawbar_force'] / n} 0 0")
    lmp.command("fix wheel bar rigid single force * on on off torque * off off off")
    lmp.command("fix flat all enforce2d")
    lmp.command("variable hub_x equal xcm(bar,x)")
    lmp.command("variable hub_z equal xcm(bar,y)")
    lmp.command("variable hub_vx equal vcm(bar,x)")
    lmp.command("compute bar_tq bar property/atom tqz")
    lmp.command("variable tq atom (x-v_hub_x)*fy-(y-v_hub_z)*fx+c_bar_tq")
    lmp.command("compute torque_z bar reduce sum v_tq")
    a, b = ends
    lmp.command(f"variable ex equal x[{b}]-x[{a}]")
    lmp.command(f"variable ey equal y[{b}]-y[{a}]")
    lmp.command(f"variable wz equal (v_ex*(vy[{b}]-vy[{a}])-v_ey*(vx[{b}]-vx[{a}]))"
                "/(v_ex*v_ex+v_ey*v_ey)")
    lmp.command("variable n_grains equal count(grains)")
    lmp.command("variable n_out equal count(grains)-count(grains,inside)")


def main(run_path, out_dir):
    with open(run_path) as fh:
        run = json.load(fh)
    os.makedirs(out_dir, exist_ok=True)
    bed_file = os.path.abspath(run["bed_file"])
    os.chdir(out_dir)
    m, L, g, om = run["material"], run["L"], run["g"], run["omega"]
    t_scale = math.sqrt(L / g)  # [s] per unit t_tilde
    dt = run["dt"]
    every = max(1, int(round(run["sample_interval_t_tilde"] * t_scale / dt)))
    n_total = int(math.ceil(math.ceil(run["duration_t_tilde"] * t_scale / dt) / every)) * every
    frame_every = run.get("frame_interval_t_tilde")
    resumed = recover_checkpoint()
    bed = lc.read_bed(bed_file)
    walls = bed["meta"]["walls"]
    seg_L = run["conveyor"]["segment_L"] * L if run.get("conveyor") else None
    segment = None if seg_L is None else segment_of(bed, walls["rear"], seg_L)
    if resumed:
        with open(os.path.join(CHECKPOINT, "wheel.json")) as fh:
            info = json.load(fh)
        lmp = lc.new_lammps(None, m["r_max"], m["r_min"], dt,
                            restart=os.path.join(CHECKPOINT, "state.restart"))
        lc.set_law(lmp, run["law"])
        rank = lc.Rank(lmp)
        win = Window(run, lmp, rank, info["rear"], info["front"], walls["floor"], segment)
        ends = tuple(info["ends"])
    else:
        lmp = lc.new_lammps((walls["rear"] - 1e-3, walls["front"] + 1e-3, walls["floor"] - 1e-3,
                             run["exit_height_L"] * L + 1e-3), m["r_max"], m["r_min"], dt)
        rank = lc.Rank(lmp)
        lc.set_law(lmp, run["law"])
        if rank.root:
            lc.write_data("bed.data", bed["x"], bed["z"], bed["r"], m["density"], vx=bed["vx"],
                          vz=bed["vz"], spin=bed["spin"])
        lc.add_atoms(lmp, "bed.data", "grains")
        lc.check_masses(lmp, "grains", float(lc.grain_mass(bed["r"], m["density"]).sum()))
        z0, ends = place_bar(run, lmp, rank, bed)
        info = {"z0": z0, "ends": ends}
        win = Window(run, lmp, rank, walls["rear"], walls["front"], walls["floor"], segment)
    win.apply(box=not resumed)
    define_scene(run, lmp, ends)
    lmp.command(f"fix sample all ave/time 1 {every} {every} c_torque_z v_hub_vx")
    rec = Recorder(run, ends)
    if resumed:
        restore_checkpoint(rec, info, int(lmp.extract_global("ntimestep")))
    else:
        lmp.command("reset_timestep 0")
    step0 = int(lmp.extract_global("ntimestep"))
    wall0 = time.time()
    last_ckpt = last_log = time.time()
    lc.log(rank, {"event": "start", "resumed": resumed, "iter": step0, "n_total": n_total,
                  "n_bodies": int(lmp.get_natoms()), "dt": dt, "sample_every": every,
                  "ranks": rank.size})
    top, stop_reason, pre = win.top, None, "yes"
    snap_t = [float(t) for t in run.get("snapshot_t_tilde", [])]
    step = step0
    n_atoms = int(lmp.get_natoms())
    while step < n_total:
        lmp.command(f"run {every} pre {pre} post no")
        pre = "no"
        step = int(lmp.extract_global("ntimestep"))
        rec.removed += n_atoms - int(lmp.get_natoms())  # lost through the box (none expected)
        t = step * dt
        T_z = lmp.extract_fix("sample", 0, 1, 0)
        V_mean = lmp.extract_fix("sample", 0, 1, 1)
        hub_x, hub_z = lmp.extract_variable("hub_x"), lmp.extract_variable("hub_z")
        angle = rec.angle(math.atan2(-lmp.extract_variable("ey"), lmp.extract_variable("ex")))
        T_y = -T_z
        vals = {"t": t, "x": hub_x, "z": hub_z, "angle": angle,
                "V": lmp.extract_variable("hub_vx"), "V_mean": V_mean, "T_y": T_y, "P": -om * T_y,
                "omega_y": -lmp.extract_variable("wz"), "torque_check": 0.0}
        for k, values in rec.series.items():
            values.append(float(vals[k]))
        n_out = int(round(lmp.extract_variable("n_out")))
        if n_out:
            lmp.command("group kept region inside")
            lmp.command("group out subtract grains kept")
            lmp.command("delete_atoms group out compress no")
            lmp.command("group out delete")
            lmp.command("group kept delete")
            rec.removed += n_out
            pre = "yes"
        t_tilde = t / t_scale
        for ts in snap_t:
            key = f"{ts:g}"
            if key not in rec.snaps and t_tilde >= ts - 1e-9:
                gx, gz, gr, wx, wz = frame(lmp)
                rec.snaps[key] = np.concatenate([[t, len(gx), len(wx)], gx, gz, gr, wx, wz])
        if frame_every and t_tilde + 1e-9 >= len(rec.frames["t"]) * frame_every:
            gx, gz, gr, wx, wz = frame(lmp)
            rec.frames["t"].append(t)
            rec.frames["grains"].append(np.stack([gx, gz, gr]).astype(np.float32))
            rec.frames["bar"].append(np.stack([wx, wz]).astype(np.float32))
        if win.update(hub_x):
            pre = "yes"
        elif seg_L is None and hub_x > win.front - run["stop_before_wall_L"] * L:
            stop_reason = "reached_end_of_bed"
        n_atoms = int(lmp.get_natoms())
        if not (math.isfinite(hub_x) and math.isfinite(T_z)):
            stop_reason = "non_finite"
        if hub_z > top:
            stop_reason = "left_the_bed"
        now = time.time()
        if rank.bcast(now - last_log > run.get("progress_wall_s", 5.0)) or stop_reason:
            last_log = now
            rate = (step - step0) / max(now - wall0, 1e-9)
            lc.log(rank, {"event": "progress", "iter": step, "n_total": n_total,
                          "t_tilde": t_tilde, "duration_t_tilde": run["duration_t_tilde"],
                          "steps_per_s": rate, "eta_s": (n_total - step) / max(rate, 1e-9),
                          "x_L": hub_x / L, "removed": rec.removed,
                          "n_grains": int(lmp.extract_variable("n_grains"))})
        if stop_reason:
            break
        if rank.bcast(now - last_ckpt > run["checkpoint_wall_s"]):
            checkpoint(lmp, rank, rec, win, info, wall_s=rec.wall_before + now - wall0)
            last_ckpt = time.time()
    wall = rec.wall_before + time.time() - wall0
    d = rec.state()
    d["meta_json"] = np.array(json.dumps({
        "stop_reason": stop_reason or "duration", "removed_grains": rec.removed,
        "iterations": step, "wall_time_s": wall, "dt": dt, "z0": info["z0"],
        "resumed": resumed, "n_grains_end": int(lmp.extract_variable("n_grains")),
        "engine": "lammps", "lammps_version": lmp.version(), "ranks": rank.size}))
    if frame_every:
        write_frames(rank, rec)
    lc.save_atomic(rank, "result.npz", lambda tmp: np.savez(open(tmp, "wb"), **d))
    if rank.root:
        shutil.rmtree(CHECKPOINT, ignore_errors=True)
    lc.log(rank, {"event": "done", "stop_reason": stop_reason or "duration",
                  "wall_time_s": wall, "iter": step})
    lmp.close()


def write_frames(rank, rec, path="frames.npz", step=None):
    """Movie frames (``frames.npz`` beside the run): t [s], grains (x, z, r), bar (x, z); in a
    checkpoint, stamped with its ``step``."""
    fr = rec.frames
    stamp = {} if step is None else {"step": np.array(step)}

    def writer(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, t=np.array(fr["t"]), grains=_ragged(fr["grains"]),
                     bar=np.array(fr["bar"], dtype=np.float32), **stamp)
    lc.save_atomic(rank, path, writer)


def _ragged(frames):
    """Grain frames NaN-padded to one array (frames, 3, n_max): the count changes."""
    n = max((f.shape[1] for f in frames), default=0)
    out = np.full((len(frames), 3, n), np.nan, dtype=np.float32)
    for k, f in enumerate(frames):
        out[k, :, : f.shape[1]] = f
    return out


#: The checkpoint folder, the one being written, and the one it replaces (kept until the new
#: one is in place, so that a kill between the two renames leaves one whole checkpoint).
CHECKPOINT, CHECKPOINT_NEW, CHECKPOINT_OLD = "checkpoint", "checkpoint.new", "checkpoint.old"


def checkpoint(lmp, rank, rec, win, info, wall_s):
    """Write ``checkpoint/``: ``state.restart`` (LAMMPS's state, contact histories included),
    ``samples.npz``, ``frames.npz`` and ``wheel.json``, each stamped with the step.

    All four go into ``checkpoint.new/``, which then replaces ``checkpoint/`` by two renames;
    :func:`recover_checkpoint` completes a replacement a kill interrupted.
    """
    step = int(lmp.extract_global("ntimestep"))
    if rank.root:
        shutil.rmtree(CHECKPOINT_NEW, ignore_errors=True)
        os.mkdir(CHECKPOINT_NEW)
    rank.bcast(None)  # the folder exists before any rank writes into it
    lmp.command(f"write_restart {CHECKPOINT_NEW}/state.restart")
    lc.save_atomic(rank, os.path.join(CHECKPOINT_NEW, "samples.npz"),
                   lambda tmp: np.savez(open(tmp, "wb"), step=np.array(step), **rec.state(wall_s)))
    write_frames(rank, rec, os.path.join(CHECKPOINT_NEW, "frames.npz"), step)
    lc.save_atomic(rank, os.path.join(CHECKPOINT_NEW, "wheel.json"),
                   lambda tmp: open(tmp, "w").write(json.dumps(
                       {**info, "rear": win.rear, "front": win.front, "step": step})))
    if rank.root:
        if os.path.isdir(CHECKPOINT):
            os.replace(CHECKPOINT, CHECKPOINT_OLD)
        os.replace(CHECKPOINT_NEW, CHECKPOINT)
        shutil.rmtree(CHECKPOINT_OLD, ignore_errors=True)
    rank.bcast(None)
    lc.log(rank, {"event": "checkpoint", "iter": step})


def recover_checkpoint():
    """Whether there is a checkpoint to resume, after finishing or undoing a replacement a kill
    interrupted: a half-written ``checkpoint.new/`` is dropped, and a ``checkpoint.old/`` left
    without a ``checkpoint/`` is put back.  Every rank sees the same folder."""
    shutil.rmtree(CHECKPOINT_NEW, ignore_errors=True)
    if not os.path.isdir(CHECKPOINT) and os.path.isdir(CHECKPOINT_OLD):
        try:
            os.replace(CHECKPOINT_OLD, CHECKPOINT)
        except FileNotFoundError:  # another rank did it first
            pass
    return os.path.isfile(os.path.join(CHECKPOINT, "samples.npz"))


def restore_checkpoint(rec, info, step):
    """Fill ``rec`` from ``checkpoint/``, refusing files whose step stamps disagree with the
    restart file's ``step`` (the runner restarts from zero on "checkpoint mismatch")."""
    with np.load(os.path.join(CHECKPOINT, "samples.npz")) as d:
        stamps = {"samples.npz": int(d["step"]), "wheel.json": int(info["step"])}
        rec.restore(d)
    with np.load(os.path.join(CHECKPOINT, "frames.npz")) as fr:
        stamps["frames.npz"] = int(fr["step"])
        rec.frames = {"t": list(fr["t"]), "grains": list(fr["grains"]), "bar": list(fr["bar"])}
    wrong = {f: s for f, s in stamps.items() if s != step}
    if wrong:
        raise RuntimeError(f"checkpoint mismatch: state.restart at step {step}, "
                           + ", ".join(f"{f} at {s}" for f, s in wrong.items()))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
