"""Fig. 5 in the RFT model: P_tilde over one 90 degree cycle for two Pair C experiment pairs.

The paper shows two Pair C experiment pairs without saying which; this module uses the lightest
and slowest combination (mass pair 1, speed pair 1: 29.3/13.4 kg, 14.0/15.6 deg/s) and the
heaviest and fastest (mass pair 3, speed pair 4: 38.6/17.6 kg, 23.0/25.7 deg/s), the two corners
of the table. Each run uses the Table I settings of :mod:`replication.runs.table1_rft`; the cycle
shown is the last quarter turn of the run (the transient is long gone), with t_tilde counted
from its start. The dimensional power ratio <P_b>/<P_s> is computed from the model's steady
means (the paper: 2.45 for each pair; the scaling law: s r^1/2 with q = 1).

Output: ``data/fig5_pairC_cycles.nc`` with dims (experiment_pair, size, sample).
Reproduce: ``python -m replication figure 5`` (``nox -s fig5``). Cost: about 2 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import code_fingerprint, ensure_dataset
from replication.runs import table1_rft
from replication.runs.table1_rft import (
    ELEMENTS_PER_L,
    LUG,
    SOURCE,
    V_REG_FRACTION,
    run_batch,
    table1_inputs,
)

# Parameters
PAIR = "C"
EXPERIMENT_PAIRS = ((1, 1), (3, 4))  # (mass pair, speed pair), 1-based as in Table I


def fig5_runs(tables) -> list[dict]:
    """The four runs: for each experiment pair, big then small."""
    runs = table1_inputs(tables)
    out = []
    for m, w in EXPERIMENT_PAIRS:
        for size in ("big", "small"):
            out += [r for r in runs if r["pair"] == PAIR and r["mass_pair"] == m
                    and r["omega_pair"] == w and r["size"] == size]
    return out


def produce(ctx) -> list[Path]:
    """Produce (or reuse) ``fig5_pairC_cycles.nc``."""
    path = ctx.data_dir / "fig5_pairC_cycles.nc"
    runs = fig5_runs(ctx.tables)
    xi = ctx.tables.modelling.rft_xi
    spec = {"what": "fig5", "engine": SOURCE, "lug": LUG,
            "code": code_fingerprint("rft_model", table1_rft.__file__, __file__), "elements_per_L": ELEMENTS_PER_L,
            "v_reg_fraction": V_REG_FRACTION, "xi": xi, "runs": runs,
            "experiment_pairs": [list(p) for p in EXPERIMENT_PAIRS]}

    def compute():
        batch = run_batch(runs, xi)
        steps = int(batch["steps_per_period"].values[0])
        n = int(batch["n_steps"].values[0])
        cycle = slice(n - steps, n + 1)
        shape = (len(EXPERIMENT_PAIRS), 2)

        def per_run(name):
            return batch[name].values.reshape(shape)

        def cyc(name):
            return batch[name].values[:, cycle].reshape(shape + (steps + 1,))

        t_tilde = cyc("t_tilde")
        t_tilde = t_tilde - t_tilde[..., :1]
        P_mean = per_run("P_mean")
        ratio = P_mean[:, 0] / P_mean[:, 1]
        L, M = per_run("L"), per_run("M")
        predicted = (M[:, 0] / M[:, 1]) * np.sqrt(L[:, 0] / L[:, 1])  # s r^1/2, q = 1
        dims = ("experiment_pair", "size", "sample")
        ds = xr.Dataset(
            {"t_tilde": (dims, t_tilde, {"units": "1", "long_name": "t sqrt(g/L) from cycle start"}),
             "P_tilde": (dims, cyc("P_tilde"), {"units": "1", "long_name": "P / (M g sqrt(g L))"}),
             "P": (dims, cyc("P"), {"units": "W", "long_name": "motor power"}),
             "V_tilde": (dims, cyc("V_tilde"), {"units": "1", "long_name": "V / sqrt(g L)"}),
             "theta": (dims, cyc("theta"), {"units": "rad", "long_name": "rotation angle"}),
             "P_mean": (dims[:2], P_mean, {"units": "W", "long_name": "steady mean power"}),
             "P_tilde_mean": (dims[:2], per_run("P_tilde_mean"), {"units": "1"}),
             "V_tilde_mean": (dims[:2], per_run("V_tilde_mean"), {"units": "1"}),
             "M": (dims[:2], M, {"units": "kg"}),
             "L": (dims[:2], L, {"units": "m"}),
             "omega": (dims[:2], per_run("omega"), {"units": "rad s-1"}),
             "power_ratio": (("experiment_pair",), ratio,
                             {"units": "1", "long_name": "<P_b> / <P_s> from the model"}),
             "power_ratio_scaling": (("experiment_pair",), predicted,
                                     {"units": "1", "long_name": "s r^1/2 of the Table I inputs"})},
            coords={"experiment_pair": ("experiment_pair",
                                        [f"M{m} x omega{w}" for m, w in EXPERIMENT_PAIRS],
                                        {"units": "1"}),
                    "size": ("size", ["big", "small"], {"units": "1"}),
                    "sample": ("sample", np.arange(steps + 1), {"units": "1"})})
        ds.attrs["paper_power_ratio"] = ctx.tables.claims.fig5_power_ratio
        return ds, "Pair C power over one 90 degree cycle in the RFT model (Fig. 5)", SOURCE

    return [ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)]
