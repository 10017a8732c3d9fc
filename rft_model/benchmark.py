"""Speed benchmark: many driven-wheel runs in one vectorised batch against a per-run loop.

``run()`` integrates the same runs twice on one core, once through :func:`simulate_batch` (all
runs in one call, vectorised over runs) and once as a plain loop of :func:`simulate` calls, and
prints both wall times and their ratio, measured side by side in the same process. Printed by
``nox -s bench`` (``python -m replication bench``).

By default the runs are a fixed set of 72 lug and cylinder runs spanning the dimensionless range
of the paper's Table I (rho_tilde = xi D L^2/(M g) from 25 to 100, g_tilde = g/(L omega^2) from
70 to 500), with the Table I numerical settings; pass ``runs`` (dicts with keys shape, L, D, M,
g, omega) to time another set, e.g. Table I itself from ``replication.runs.table1_rft``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from .shapes import Wheel
from .simulate import simulate, simulate_batch

# Parameters: the Table I numerical settings (see replication/runs/table1_rft.py)
SETTINGS = {"lug": {"periods": 12, "discard_periods": 6, "steps_per_period": 100},
            "cylinder": {"periods": 3, "discard_periods": 1, "steps_per_period": 50}}
XI = 2.02e6  # N/m^3
V_REG_FRACTION = 1e-3


def table1_like_runs(n: int = 72, seed: int = 2017) -> list[dict]:
    """``n`` runs (a third cylinders) spanning Table I's rho_tilde and g_tilde ranges."""
    rng = np.random.default_rng(seed)
    runs = []
    for k in range(n):
        shape = "cylinder" if k < n // 3 else "lug"
        L = rng.uniform(0.075, 0.125)  # m
        D = rng.uniform(0.10, 0.15)  # m
        g = 3.71 if shape == "cylinder" else 1.31  # m/s^2
        rho_tilde = 10 ** rng.uniform(math.log10(25), 2)
        g_tilde = 10 ** rng.uniform(math.log10(70), math.log10(500))
        runs.append({"shape": shape, "L": L, "D": D, "g": g,
                     "M": XI * D * L**2 / (rho_tilde * g),
                     "omega": math.sqrt(g / (L * g_tilde))})
    return runs


def _wheel(r):
    return getattr(Wheel, r["shape"])(L=r["L"], D=r["D"])


def run(runs: Sequence[dict] | None = None, *, loop: bool = True) -> list[str]:
    """Time the batch and (optionally) the per-run loop; return printable lines."""
    runs = list(table1_like_runs() if runs is None else runs)
    cols = {k: [SETTINGS[r["shape"]][k] for r in runs] for k in SETTINGS["lug"]}
    t0, c0 = time.perf_counter(), time.process_time()
    batch = simulate_batch([_wheel(r) for r in runs], mass=[r["M"] for r in runs],
                           gravity=[r["g"] for r in runs], omega=[r["omega"] for r in runs],
                           xi=XI, v_reg_fraction=V_REG_FRACTION, **cols)
    t_batch, c_batch = time.perf_counter() - t0, time.process_time() - c0
    lines = [f"{len(runs)} RFT runs (Table I settings: lug 12 x 100 steps, cylinder 3 x 50 "
             f"steps), one core; wall (CPU) time",
             f"  batched (simulate_batch, one call): {t_batch:8.2f} s ({c_batch:.2f} s)"]
    if loop:
        t0, c0 = time.perf_counter(), time.process_time()
        loop_P = []
        for r in runs:
            s = SETTINGS[r["shape"]]
            ds = simulate(_wheel(r), mass=r["M"], gravity=r["g"], omega=r["omega"], xi=XI,
                          v_reg_fraction=V_REG_FRACTION, **s)
            loop_P.append(ds.attrs["P_tilde_mean"])
        t_loop, c_loop = time.perf_counter() - t0, time.process_time() - c0
        diff = np.max(np.abs(np.array(loop_P) / batch["P_tilde_mean"].values - 1.0))
        lines += [f"  per-run loop (simulate, {len(runs)} calls): {t_loop:8.2f} s ({c_loop:.2f} s)",
                  f"  speed-up: {t_loop / t_batch:.1f}x wall, {c_loop / c_batch:.1f}x CPU; "
                  f"largest difference of <P~>: {diff:.1e}"]
    return lines


if __name__ == "__main__":
    for line in run():
        print(line)
