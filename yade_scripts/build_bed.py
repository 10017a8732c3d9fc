"""Build a settled, effectively-2D polydisperse bed and save it for the bar-wheel runs.

Usage (inside YADE): ``yade -n -x build_bed.py SPEC.json OUT_DIR``

SPEC.json (engine-neutral bed spec, SI units): ``material`` (density, r_min, r_max),
``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt`` [s], ``g`` [m/s^2], ``L`` [m] (the wheel's length
that sets the bed size), ``length_L``, ``depth_L`` (bed size in units of L), ``seed``,
``settle_speed_factor`` (criterion below), ``n_size_classes``, ``settle_dt`` [s] (a larger,
stable step for the damped settling phases).

Geometry: grain centres at y = 0 (translation along y and rotations about x and z blocked),
radii uniform ("linearly distributed", the paper) in [r_min, r_max]; rigid frictional walls at
x = 0, x = length_L L and the floor z = -depth_L L; the settled free surface is cut at z = 0.

Settling criterion (documented, tested): after a damped fall (NewtonIntegrator damping 0.5,
non-physical, settling only), grains above z = 0 are erased, the bed relaxes with damping 0
(loose surface grains still moving faster than the threshold after two checks, at most 1 % of
the bed, are erased and counted: without damping nothing stops a rolling sphere), and it is
accepted when, with damping 0, the largest grain speed is below
``settle_speed_factor * sqrt(g * 2 r_min)`` and the kinetic energy per grain below
1e-6 * m_mean g (2 r_mean).  Output: ``OUT_DIR/bed.yade.gz`` (``O.save``: bodies, contacts with
their shear history, engines) and ``OUT_DIR/bed.json`` (grain count, surface profile, the
criterion's values, wall time); both written to temporary names, then renamed.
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

#: Settled 2D random packing fraction of discs assumed for the fill height [-].
PACKING_GUESS = 0.80
#: Extra fill above the cut [-], fraction of the bed depth.
OVERFILL = 0.25
#: Steps between checks of the settling criterion.
CHECK_EVERY = 1000


def grain_state():
    """Arrays of grain ids, positions [m], velocities [m/s], radii [m], masses [kg]."""
    ids, pos, vel, rad, mass = [], [], [], [], []
    for b in O.bodies:
        if b is None or not isinstance(b.shape, utils.Sphere) or not b.dynamic:
            continue
        ids.append(b.id)
        pos.append(tuple(b.state.pos))
        vel.append(tuple(b.state.vel))
        rad.append(b.shape.radius)
        mass.append(b.state.mass)
    return (np.array(ids), np.array(pos), np.array(vel), np.array(rad), np.array(mass))


def max_abs_spin_xz(ids):
    """Largest |omega_x|, |omega_z| [rad/s] over the grains (0 exactly in a 2D bed)."""
    return float(max(max(abs(O.bodies[int(i)].state.angVel[0]), abs(O.bodies[int(i)].state.angVel[2]))
                     for i in ids))


def surface_profile(pos, rad, x_edges):
    """Highest grain top z + r [m] in each x bin (nan for an empty bin)."""
    top = pos[:, 2] + rad
    out = np.full(len(x_edges) - 1, np.nan)
    k = np.digitize(pos[:, 0], x_edges) - 1
    for j in range(len(out)):
        sel = k == j
        if sel.any():
            out[j] = top[sel].max()
    return out


def criterion(spec):
    """(speed threshold [m/s], kinetic energy per grain threshold [J])."""
    m = spec["material"]
    r_mean = 0.5 * (m["r_min"] + m["r_max"])
    m_mean = contact_law.grain_mass(r_mean, m["density"])
    v_tol = spec["settle_speed_factor"] * math.sqrt(spec["g"] * 2 * m["r_min"])
    ke_tol = 1e-6 * m_mean * spec["g"] * 2 * r_mean
    return v_tol, ke_tol


def settle(spec, fixer, newton, damping, max_steps, log, remove_movers=False):
    """Run until the criterion holds (checked every CHECK_EVERY steps); return stats.

    With ``remove_movers`` (the final, undamped phase), grains still faster than the speed
    threshold at a check, if they are at most 1 % of the bed (loose grains rolling on the
    surface, which nothing stops without damping), are erased and counted.
    """
    v_tol, ke_tol = criterion(spec)
    newton.damping = damping
    done = 0
    removed = 0
    while True:
        O.run(CHECK_EVERY, True)
        done += CHECK_EVERY
        ids, _, vel, _, mass = grain_state()
        speed = np.sqrt((vel**2).sum(axis=1))
        ke = 0.5 * (mass * speed**2).sum() / len(mass)
        fast = speed > v_tol
        log({"event": "settle", "damping": damping, "steps": done, "v_max": float(speed.max()),
             "ke_per_grain": float(ke), "v_tol": v_tol, "ke_tol": ke_tol, "n_fast": int(fast.sum())})
        if speed.max() < v_tol and ke < ke_tol:
            return {"v_max": float(speed.max()), "ke_per_grain": float(ke), "steps": done,
                    "movers_removed": removed}
        if remove_movers and 0 < fast.sum() <= 0.01 * len(ids) and done >= 2 * CHECK_EVERY:
            for i in ids[fast]:
                O.bodies.erase(int(i))
            removed += int(fast.sum())
            fixer.refresh_masses()
        if done >= max_steps:
            return {"v_max": float(speed.max()), "ke_per_grain": float(ke), "steps": done,
                    "movers_removed": removed, "not_settled": True}


def log(obj):
    print(json.dumps(obj), flush=True)


def main(spec_path, out_dir):
    t0 = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    m = spec["material"]
    law = contact_law.law_of(spec)
    length = spec["length_L"] * spec["L"]  # [m]
    depth = spec["depth_L"] * spec["L"]  # [m]
    rng = np.random.default_rng(spec["seed"])
    mats = contact_law.Materials(law, m["r_min"], m["r_max"], spec["n_size_classes"])
    for pos, axis in (((0, 0, -depth), 2), ((0, 0, 0), 0), ((length, 0, 0), 0)):
        O.bodies.append(utils.wall(pos, axis=axis, material=mats.other))
    spacing = 2.0 * m["r_max"] * 1.02  # [m] loose lattice
    mean_area = math.pi * (m["r_min"] ** 2 + m["r_min"] * m["r_max"] + m["r_max"] ** 2) / 3
    n_target = PACKING_GUESS * length * depth * (1 + OVERFILL) / mean_area
    nx = int(length / spacing)
    nz = int(math.ceil(n_target / nx))
    for kz in range(nz):
        for kx in range(nx):
            r = rng.uniform(m["r_min"], m["r_max"])
            x = (kx + 0.5) * spacing + (0.25 * spacing if kz % 2 else 0.0)
            if x > length - m["r_max"]:
                continue
            z = -depth + (kz + 0.5) * spacing
            b = utils.sphere((x, 0.0, z), r, material=mats.for_radius(r))
            b.state.blockedDOFs = "yXZ"
            b.state.vel = (rng.normal(0, 0.01), 0, 0)
            O.bodies.append(b)
    # settling: a larger (stable) step and a sparse damping fix; the final phase uses the run's
    fixer = contact_law.install(law, gravity=spec["g"], dt=spec["settle_dt"], newton_damping=0.5,
                                fixer_period=50)
    newton = [e for e in O.engines if e.label == "newton"][0]
    log({"event": "start", "n_grains": len(O.bodies) - 3, "dt": O.dt})
    max_steps = int(spec.get("max_settle_steps", 100000))
    s1 = settle(spec, fixer, newton, 0.5, max_steps, log)
    ids, pos, _, rad, _ = grain_state()
    for i, z in zip(ids, pos[:, 2], strict=True):
        if z > 0.0:
            O.bodies.erase(int(i))
    fixer.refresh_masses()
    s2 = settle(spec, fixer, newton, 0.5, max_steps, log)
    O.dt = spec["dt"]
    [e for e in O.engines if e.label == "damping_fixer"][0].iterPeriod = 1
    s3 = settle(spec, fixer, newton, 0.0, max_steps, log, remove_movers=True)
    ids, pos, vel, rad, _ = grain_state()
    x_edges = np.linspace(0.0, length, int(length / (4 * m["r_max"])) + 1)
    info = {
        "spec": spec,
        "n_grains": int(len(ids)),
        "surface_x_edges_m": x_edges.tolist(),
        "surface_z_m": surface_profile(pos, rad, x_edges).tolist(),
        "max_abs_y_m": float(np.abs(pos[:, 1]).max()),
        "max_abs_vy_m_s": float(np.abs(vel[:, 1]).max()),
        "max_abs_omega_x_z_rad_s": max_abs_spin_xz(ids),
        "max_speed_m_s": float(np.sqrt((vel**2).sum(axis=1)).max()),
        "settle_damped": s1,
        "settle_after_cut": s2,
        "settle_final_undamped": s3,
        "criterion": dict(zip(("v_tol", "ke_tol"), criterion(spec), strict=True)),
        "settled": not any(s.get("not_settled") for s in (s1, s2, s3)),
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
    log({"event": "done", "n_grains": info["n_grains"], "settled": info["settled"],
         "wall_time_s": info["wall_time_s"]})
    if not info["settled"]:
        sys.exit(3)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
