"""Binary head-on collisions: the contact law against the analytic LAMMPS restitution.

Usage (inside YADE): ``yade -n -x collision.py SPEC.json OUT_DIR``

SPEC.json holds ``material`` (density, r_min, r_max in SI),
``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt`` [s], ``n_size_classes``, ``fixer_period`` (as in the runs) and ``pairs``: a list of ``{"name", "kind": "grain" | "bar", "r1", "r2",
"bar_mass", "bar_spheres", "sphere_radius"}`` (``r2``/bar fields per kind).  Optional ``gap_fraction`` (initial gap over the smaller radius, default 1e-3; varying it
varies the phase of the contact's start within a step) and
``undamped`` (true: gamma_n = 0 and mu = 0, for the energy check).  Writes
``OUT_DIR/collision.json`` with, per pair, the measured and analytic restitution and contact
time, and the relative kinetic-energy change.

Each pair collides head-on without gravity at a relative speed of 0.1 m/s [m/s] from a gap
of 1e-3 of the smaller radius.  Restitution = relative normal speed after / before.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir (yade sets argv[0])

import contact_law  # noqa: E402
from yade import (
    O,  # noqa: E402
    utils,  # noqa: E402
)
from yade.wrapper import Body, Sphere, State  # noqa: E402,F401

#: Relative approach speed [m/s].
APPROACH_SPEED = 0.1


def _grain(center, radius, mats):
    b = utils.sphere(center, radius, material=mats.for_radius(radius))
    b.state.blockedDOFs = "yXZ"
    return O.bodies.append(b)


def run_pair(pair, law, dt, spec):
    """Collide one pair; return a dict of measured quantities."""
    O.reset()
    import __main__

    m = spec["material"]
    mat = contact_law.Materials(law, m["r_min"], m["r_max"], spec["n_size_classes"])
    r1 = pair["r1"]
    if pair["kind"] == "grain":
        r2 = pair["r2"]
        gap = spec.get("gap_fraction", 1e-3) * min(r1, r2)
        a = _grain((0.0, 0.0, 0.0), r1, mat)
        b = _grain((r1 + r2 + gap, 0.0, 0.0), r2, mat)
        v0 = spec.get("approach_speed", APPROACH_SPEED)
        O.bodies[a].state.vel = (0.5 * v0, 0, 0)
        O.bodies[b].state.vel = (-0.5 * v0, 0, 0)
        axis = 0
        m_a = O.bodies[a].state.mass
        m_b = O.bodies[b].state.mass
        ids = (a, b)
        __main__.WHEEL_MEMBERS = []
    else:
        rs = pair["sphere_radius"]
        n = pair["bar_spheres"]
        spheres = [
            utils.sphere(((k - 0.5 * (n - 1)) * 2 * rs, 0.0, 0.0), rs, material=mat.other)
            for k in range(n)
        ]
        cid, _members = O.bodies.appendClumped(spheres)
        clump = O.bodies[cid]
        clump.state.mass = pair["bar_mass"]
        clump.state.blockedDOFs = "yXYZ"
        clump.state.angVel = (0, 0, 0)
        for mid in _members:
            O.bodies[mid].state.mass = pair["bar_mass"]  # placeholder m_eff as LAMMPS' rigid body
        __main__.WHEEL_MEMBERS = list(_members)
        gap = spec.get("gap_fraction", 1e-3) * min(r1, rs)
        # grain above the central member sphere (n odd) or above the one left of centre
        xc = ((n - 1) // 2 - 0.5 * (n - 1)) * 2 * rs
        a = _grain((xc, 0.0, rs + r1 + gap), r1, mat)
        v0 = spec.get("approach_speed", APPROACH_SPEED)
        O.bodies[a].state.vel = (0, 0, -0.5 * v0)
        clump.state.vel = (0, 0, 0.5 * v0)
        axis = 2
        m_a = O.bodies[a].state.mass
        m_b = clump.state.mass
        ids = (a, cid)
    contact_law.install(law, gravity=0.0, dt=dt, fixer_period=spec["fixer_period"])

    def rel():
        va = O.bodies[ids[0]].state.vel[axis]
        vb = O.bodies[ids[1]].state.vel[axis]
        return (va - vb) if axis == 0 else (vb - va)

    def kinetic():
        return sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in ids)

    v_before = rel()
    ke_before = kinetic()
    started = None
    ended = None
    max_steps = int(50 * math.pi * math.sqrt(m_a * m_b / (m_a + m_b) / law["k_n"]) / dt) + 1000
    for _ in range(max_steps):
        O.step()
        n_real = O.interactions.countReal()
        if started is None and n_real > 0:
            started = O.time - dt
        if started is not None and n_real == 0:
            ended = O.time
            break
    if ended is None:
        raise RuntimeError(f"pair {pair['name']}: contact did not end in {max_steps} steps")
    v_after = -rel()
    m_eff = m_a * m_b / (m_a + m_b)
    t_an, e_an = contact_law.analytic_collision(law["k_n"], law["gamma_n"], m_eff) if law[
        "gamma_n"
    ] > 0 else (math.pi * math.sqrt(m_eff / law["k_n"]), 1.0)
    e = v_after / v_before
    return {
        "name": pair["name"],
        "m_eff_kg": m_eff,
        "e_measured": e,
        "e_analytic": e_an,
        "e_relative_error": e / e_an - 1.0,
        "t_contact_measured_s": ended - started,
        "t_contact_analytic_s": t_an,
        "kinetic_energy_relative_change": kinetic() / ke_before - 1.0,
        "dt_s": dt,
        "steps_per_contact": t_an / dt,
    }


def main(spec_path, out_dir):
    with open(spec_path) as fh:
        spec = json.load(fh)
    law = dict(spec["law"])
    if spec.get("undamped"):
        law["gamma_n"] = 0.0
        law["mu"] = 0.0
    law = contact_law.law_of(spec, law)
    results = [run_pair(p, law, spec["dt"], spec) for p in spec["pairs"]]
    os.makedirs(out_dir, exist_ok=True)
    tmp = os.path.join(out_dir, "collision.json.tmp")
    with open(tmp, "w") as fh:
        json.dump({"law": law, "results": results}, fh, indent=1)
    os.replace(tmp, os.path.join(out_dir, "collision.json"))
    for r in results:
        print(json.dumps(r), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
