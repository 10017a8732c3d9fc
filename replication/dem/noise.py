"""Run-to-run noise of the DEM means: the same test on beds of two seeds.

Usage::

    python -m replication.dem.noise --tier quick --modes walking trudging --seeds 1 2

For each mode and size, the steady means <P~> and <V~> (the window of
``replication.dem.agreement``) of the runs on the two beds, their ratio and their difference
over the RMS of the curve.  This is the yardstick for the big/small agreement: a big/small
difference within the seed-to-seed difference is not resolved by the runs.  Reads the runs'
``result.npz`` in ``data/cache/dem/runs/`` (run them first with
``python -m replication.dem.launch --tier quick --seed 2 --modes walking trudging``).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from replication.dem import runner, tiers
from replication.dem.agreement import agreement
from replication.dem.assemble import assemble
from replication.resources import default_data_dir
from replication.tables import load_tables


def seed_pair_dataset(tables, data_dir, mode, tier, seed_a, seed_b, size):
    """A two-'size' dataset whose entries are the same size on two seeds (for agreement())."""
    ra = tiers.run_specs(tables, mode, tier, seed=seed_a)[size]
    rb = tiers.run_specs(tables, mode, tier, seed=seed_b)[size]
    paths = {"small": runner.cache_dir(data_dir, "runs", ra.to_json()) / "result.npz",
             "big": runner.cache_dir(data_dir, "runs", rb.to_json()) / "result.npz"}
    for p in paths.values():
        if not p.is_file():
            raise FileNotFoundError(f"{p}: run not finished; launch it first (see module doc)")
    ds, _ = assemble(mode, tier, {"small": ra, "big": rb}, paths)
    return ds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tier", default="quick")
    ap.add_argument("--modes", nargs="+", default=["walking", "trudging"])
    ap.add_argument("--seeds", nargs=2, type=int, default=[1, 2])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    args = ap.parse_args(argv)
    a, b = args.seeds
    if a == b:
        print(f"error: --seeds: {a} and {b} are the same bed, so the noise would be 0; give two "
              "different seeds", file=sys.stderr)
        return 2
    tables = load_tables()
    print(f"| mode | size | quantity | seed {a} | seed {b} | ratio {b}/{a} | "
          f"(diff of means) / RMS |")
    print("|---|---|---|---|---|---|---|")
    for mode in args.modes:
        for size in tiers.SIZES:
            ds = seed_pair_dataset(tables, args.data_dir, mode, args.tier, a, b, size)
            agr = agreement(ds)
            for q in ("P_tilde", "V_tilde"):
                r = agr[q]
                print(f"| {mode} | {size} | {q} | {r['small']:.4g} | {r['big']:.4g} | "
                      f"{r['ratio']:.3f} | {r['mean_diff_over_rms']:+.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
