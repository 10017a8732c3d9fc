"""The DEM pairs of Figs. 6-8: run both tests of a mode in YADE and assemble their dataset.

``produce(ctx, mode)`` builds the two settled beds (once, shared by every mode with the same
g, L, tier and seed), runs the small and the big bar wheel through ``ctx.executor`` (two local
processes by default, or a Dask cluster: ``--scheduler``), and writes
``data/dem_<mode>_<tier>.nc`` (see ``replication.dem.assemble``).  A dataset whose spec hash
matches is reused; so are finished beds and runs in ``data/cache/dem/`` (an interrupted run
resumes from its checkpoint).

Reproduce: ``python -m replication figure 6 --tier quick`` (7: trudging, 8: skipping), or all
six quick runs in the background: ``python -m replication.dem.launch --tier quick``.
Cost: see ``replication.dem.tiers`` and ``paper_tables.yaml`` (modelling.dem_tiers).
"""
from __future__ import annotations

from pathlib import Path

from replication.datasets import is_current, write_dataset
from replication.dem import runner, tiers
from replication.dem.assemble import assemble
from replication.dem.yade_env import find_yade, yade_version


def dataset_path(data_dir: Path, mode: str, tier: str, drawbar_ratio: float = 0.0,
                 seed: int | None = None, stiffness_factor: float | None = None,
                 duration_t_tilde: float | None = None) -> Path:
    """``dem_<mode>_<tier>.nc``; ``dem_<mode>_pull<F_d/(M g)>_<tier>.nc`` for a pulled pair;
    ``..._seed<n>_<tier>.nc`` for a bed seed other than the tier's (``seed`` not None);
    ``..._f<k factor>_<tier>.nc`` for a stiffness other than the tier's;
    ``..._t<duration>_<tier>.nc`` for a run length [t_tilde] other than the tier's."""
    pull = f"_pull{drawbar_ratio:g}" if drawbar_ratio else ""
    other = f"_seed{seed}" if seed is not None else ""
    other += f"_f{stiffness_factor:g}" if stiffness_factor is not None else ""
    other += f"_t{duration_t_tilde:g}" if duration_t_tilde is not None else ""
    return Path(data_dir) / f"dem_{mode}{pull}{other}_{tier}.nc"


def write_pair(data_dir, mode, tier, runs, results, log=print, seed: int | None = None,
               stiffness_factor: float | None = None,
               duration_t_tilde: float | None = None) -> Path:
    """Assemble one mode's dataset from finished run results and write it (``seed``: the
    replicate's bed seed, None for the tier's own; ``stiffness_factor`` and
    ``duration_t_tilde``: None for the tier's)."""
    ds, wall = assemble(mode, tier, runs, results)
    ratio = runs["small"].drawbar_ratio
    path = dataset_path(data_dir, mode, tier, ratio, seed, stiffness_factor, duration_t_tilde)
    pulled = f", pulled back by F_d = {ratio:g} M g" if ratio else ""
    pulled += f", bed seed {seed}" if seed is not None else ""
    pulled += (f", stiffness factor {stiffness_factor:g}" if stiffness_factor is not None
               else "")
    pulled += (f", {duration_t_tilde:g} t_tilde long" if duration_t_tilde is not None else "")
    write_dataset(ds, path, title=f"DEM bar wheel, {mode} pair (small, big){pulled}, tier {tier}",
                  source=yade_version(find_yade(log=log)) + f" via yade_scripts/{runs['small'].script}",
                  spec=tiers.pair_spec(runs), wall_time_s=wall)
    log(f"computed {path}")
    return path


def produce(ctx, mode: str, drawbar_ratios=(0.0,), seed: int | None = None,
            stiffness_factor: float | None = None,
            duration_t_tilde: float | None = None) -> list[Path]:
    """Run (or reuse) both tests of ``mode`` at ``ctx.tier`` for each pull of
    ``drawbar_ratios`` (F_d / (M g), Eq. 9; default: no pull); return the dataset paths.

    ``seed``: a bed seed other than the tier's (a replicate for the run-to-run noise; its
    datasets carry ``_seed<n>``); ``stiffness_factor``: k / k_paper other than the tier's, for
    both tests and their beds (``_f<k>``); ``duration_t_tilde``: a run length other than the
    tier's (``_t<d>``).  The runs of every pair not yet current go in one sweep, so
    the workers stay busy.
    """
    pairs = {r: tiers.run_specs(ctx.tables, mode, ctx.tier, seed=seed, drawbar_ratio=r,
                                stiffness_factor=stiffness_factor,
                                duration_t_tilde=duration_t_tilde) for r in drawbar_ratios}
    paths = {r: dataset_path(ctx.data_dir, mode, ctx.tier, r, seed, stiffness_factor,
                             duration_t_tilde) for r in drawbar_ratios}
    todo = [r for r in drawbar_ratios
            if ctx.force or not is_current(paths[r], tiers.pair_spec(pairs[r]))]
    for r in drawbar_ratios:
        if r not in todo:
            ctx.log(f"reused {paths[r]}")
    if todo:
        runs = [pairs[r][s] for r in todo for s in tiers.SIZES]
        results = runner.run_all(runs, ctx.data_dir, executor=ctx.executor, force=ctx.force,
                                 log=ctx.log, progress=ctx.progress)
        for i, r in enumerate(todo):
            write_pair(ctx.data_dir, mode, ctx.tier, pairs[r],
                       {"small": results[2 * i], "big": results[2 * i + 1]}, log=ctx.log,
                       seed=seed, stiffness_factor=stiffness_factor,
                       duration_t_tilde=duration_t_tilde)
    return [paths[r] for r in drawbar_ratios]
