"""Binary head-on collisions in LAMMPS against the analytic restitution of the paper's law.

Usage: ``python3 collision.py SPEC.json OUT_DIR`` (Debian's Python with ``python3-lammps``)

SPEC.json is the one ``yade_scripts/collision.py`` reads: ``material`` (density, r_min,
r_max in SI), ``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt`` [s] and ``pairs`` (``name``,
``kind`` "grain" | "bar", ``r1``, ``r2`` or ``bar_mass``, ``bar_spheres``, ``sphere_radius``);
optional ``gap_fraction`` (initial gap over the smaller radius, default 1e-3) and
``approach_speed`` [m/s] (default 0.1).  Writes ``OUT_DIR/collision.json`` with, per pair, the
measured and analytic restitution and contact time.

The law is linear spring-dashpot, never clipped, so the analytic values are exact
(``../shared/reference/dem.md``): w0^2 = k_n / m_eff, t_c = pi / sqrt(w0^2 - gamma_n^2 / 4),
e_n = exp(-gamma_n t_c / 2), with m_eff the whole bar's mass for a grain hitting the bar.
A bar is one rigid body (``fix rigid``), as in the runs; integration is velocity Verlet
(``fix nve/sphere``), so the error against the step is the engine's own.
"""
import json
import math
import os
import sys

import lmp_common as lc
import numpy as np

#: Relative approach speed [m/s].
APPROACH_SPEED = 0.1


def analytic(k_n, gamma_n, m_eff):
    """(t_c [s], e_n [-]) of the unclipped linear spring-dashpot."""
    w2 = k_n / m_eff - 0.25 * gamma_n**2
    t_c = math.pi / math.sqrt(w2)
    return t_c, math.exp(-0.5 * gamma_n * t_c)


def run_pair(pair, spec):
    m, law = spec["material"], spec["law"]
    k_n, gamma_n = law["k_n"], law["gamma_n"]
    v0 = spec.get("approach_speed", APPROACH_SPEED)
    r1 = pair["r1"]
    if pair["kind"] == "grain":
        r2 = pair["r2"]
        gap = spec.get("gap_fraction", 1e-3) * min(r1, r2)
        x = np.array([0.0, r1 + r2 + gap])
        z = np.zeros(2)
        r = np.array([r1, r2])
        vx, vz = np.array([0.5 * v0, -0.5 * v0]), np.zeros(2)
        axis, r_other = 0, r2
    else:
        rs, n = pair["sphere_radius"], pair["bar_spheres"]
        gap = spec.get("gap_fraction", 1e-3) * min(r1, rs)
        xc = ((n - 1) // 2 - 0.5 * (n - 1)) * 2 * rs
        x = np.array([xc])
        z = np.array([rs + r1 + gap])
        r = np.array([r1])
        vx, vz = np.zeros(1), np.array([-0.5 * v0])
        axis, r_other = 1, rs
    span = 4.0 * max(m["r_max"], r1) + (0 if pair["kind"] == "grain" else pair["bar_spheres"]
                                        * pair["sphere_radius"])
    lmp = lc.new_lammps((-span, span, -span, span), max(m["r_max"], r1), m["r_min"], spec["dt"])
    lc.set_law(lmp, law)
    lc.write_data("pair.data", x, z, r, m["density"], vx, vz)
    lc.add_atoms(lmp, "pair.data", "grains")
    lc.check_masses(lmp, "grains", float(lc.grain_mass(r, m["density"]).sum()))
    lmp.command("fix move grains nve/sphere")
    m_a = float(lc.grain_mass(r1, m["density"]))
    if pair["kind"] == "grain":
        m_b = float(lc.grain_mass(pair["r2"], m["density"]))
        ids = (1, 2)
    else:
        bx = (np.arange(n) - 0.5 * (n - 1)) * 2 * rs
        lc.write_data("bar.data", bx, np.zeros(n), np.full(n, rs), m["density"],
                      atom_type=lc.BAR, vz=np.full(n, 0.5 * v0))
        lc.add_atoms(lmp, "bar.data", "bar")
        m_b = pair["bar_mass"]
        lmp.command(f"set type 2 mass {m_b / n}")
        lmp.command("fix bar_body bar rigid single force * on on off torque * off off off")
        ids = (1, 2 + (n - 1) // 2)
    lmp.command("fix flat all enforce2d")
    comp = "vx" if axis == 0 else "vy"
    for k, i in enumerate(ids):
        lmp.command(f"variable v{k} equal {comp}[{i}]")
    lmp.command(f"variable gap equal sqrt((x[{ids[1]}]-x[{ids[0]}])^2+(y[{ids[1]}]-y[{ids[0]}])^2)"
                f"-{r1 + r_other}")

    def rel():
        va, vb = lmp.extract_variable("v0"), lmp.extract_variable("v1")
        return (va - vb) if axis == 0 else (vb - va)

    v_before = rel()
    m_eff = m_a * m_b / (m_a + m_b)
    t_an, e_an = analytic(k_n, gamma_n, m_eff)
    dt = spec["dt"]
    lmp.command("run 0")
    started = ended = None
    for step in range(int(50 * t_an / dt) + 1000):
        lmp.command("run 1 pre no post no")
        touching = lmp.extract_variable("gap") < 0.0
        if started is None and touching:
            started = step * dt
        if started is not None and not touching:
            ended = (step + 1) * dt
            break
    if ended is None:
        raise RuntimeError(f"pair {pair['name']}: the contact did not end")
    e = -rel() / v_before
    lmp.close()
    return {"name": pair["name"], "m_eff_kg": m_eff, "e_measured": e, "e_analytic": e_an,
            "e_relative_error": e / e_an - 1.0, "t_contact_measured_s": ended - started,
            "t_contact_analytic_s": t_an, "dt_s": dt, "steps_per_contact": t_an / dt}


def main(spec_path, out_dir):
    with open(spec_path) as fh:
        spec = json.load(fh)
    os.makedirs(out_dir, exist_ok=True)
    os.chdir(out_dir)
    results = [run_pair(p, spec) for p in spec["pairs"]]
    tmp = "collision.json.tmp"
    with open(tmp, "w") as fh:
        json.dump({"engine": "lammps", "results": results}, fh, indent=1)
    os.replace(tmp, "collision.json")
    for r in results:
        print(json.dumps(r), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
