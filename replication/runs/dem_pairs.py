"""The DEM pairs: run both tests of a variant in YADE and assemble its dataset.

``produce(ctx, mode)`` makes the pair of Figs. 6-8; ``produce_study(ctx, study)`` every pair of
a study of ``replication.dem.variants.STUDIES`` and the tier's own pairs it compares them with.
Both go through ``produce_variants``: it builds the settled beds (once, shared by every pair
with the same g, L, tier and seed), runs the runs of every pair not yet current in one sweep
through ``ctx.executor`` (two local processes by default, or a Dask cluster: ``--scheduler``),
and writes ``data/dem_<mode><tags>_<tier>.nc``
(tags: ``replication.dem.knobs``; layout: ``replication.dem.assemble``).  A dataset whose spec
hash matches is reused; so are finished beds and runs in ``data/cache/dem/`` (an interrupted run
resumes from its checkpoint) and the tests other committed datasets hold
(``replication.dem.committed_runs``).

Reproduce: ``replication figure 6 --tier quick`` (7: trudging, 8: skipping; ``dem_<study>``
and ``drawbar_dem``: the studies), or the runs alone in the background:
``replication launch --tier quick [--set NAME=VALUE ...]``.
Cost: see ``replication.dem.tiers`` and ``paper_tables.yaml`` (modelling.dem_tiers).
"""
from __future__ import annotations

from pathlib import Path

from replication.datasets import reuse_costly, write_dataset
from replication.dem import committed_runs, engines, knobs, runner, tiers
from replication.dem.assemble import assemble
from replication.dem.variants import STUDIES, Variant
from replication.vocabulary import SIZES


def dataset_path(data_dir: Path, mode: str, tier: str, drawbar_ratio: float = 0.0,
                 **variant) -> Path:
    """``dem_<mode><tags>_<tier>.nc`` (``replication.dem.knobs.dataset_path``)."""
    return knobs.dataset_path(data_dir, mode, tier, drawbar_ratio=drawbar_ratio, **variant)


#: The ``history`` line of a pair's dataset assembled again from its own tests.
AGAIN_NOTE = "assembled again from its own tests by this commit's assembler (same runs)"


def write_pair(data_dir, mode, tier, runs, results, log=print, again=None, **variant) -> Path:
    """Assemble one pair's dataset from finished run results and write it (``variant``: the
    knobs the runs take other than the tier's, None for the tier's).

    ``again``: the dataset this one replaces when it is assembled again from that dataset's own
    tests (``replication.runs.dem_launch.assemble_again``): its history and the sources it names
    for its tests (``<size>_taken_from``) are kept."""
    ds, wall = assemble(mode, tier, runs, results)
    ratio = runs["small"].drawbar_ratio
    path = dataset_path(data_dir, mode, tier, ratio, **variant)
    other = knobs.words({**variant, "drawbar_ratio": ratio})
    other = f", {other}" if other else ""
    if again is not None:
        for size in SIZES:
            ds.attrs.pop(f"{size}_taken_from", None)
            if f"{size}_taken_from" in again.attrs:
                ds.attrs[f"{size}_taken_from"] = again.attrs[f"{size}_taken_from"]
        ds.attrs["history"] = again.attrs.get("history", "")
        wall = float(again.attrs.get("wall_time_s", wall))
    write_dataset(ds, path, title=f"DEM bar wheel, {mode} pair (small, big){other}, tier {tier}",
                  source=engines.source(runs["small"]),
                  spec=tiers.pair_spec(runs), wall_time_s=wall,
                  note=None if again is None else AGAIN_NOTE)
    committed_runs.drop_tests(runs.values(), data_dir)
    log(f"computed {path}")
    return path


def _keeper(ctx, runs):
    """``on_done`` of a sweep: keep each finished test as its own dataset until its pair is
    written (``committed_runs.write_test``), so a session that ends between a pair's two tests
    keeps the first one even when the run cache is lost."""
    data_dir = Path(ctx.data_dir).resolve()
    by_folder = {runner.wheel_scene(r, data_dir).folder: r for r in runs}

    def keep(scene, result_path):
        run = by_folder.get(Path(scene.folder))
        if run is not None:
            committed_runs.write_test(run, result_path, ctx.tier, ctx.data_dir, log=ctx.log)

    return keep


def produce_variants(ctx, variants, *, checkpoint_wall_s: float = 300.0,
                     ranks: int = 1) -> list[Path]:
    """Run (or reuse) every pair of ``variants`` at ``ctx.tier``; return their dataset paths,
    in order: the one producer of the DEM pairs' datasets (``figure`` and ``launch``).

    A pair whose dataset is current is reused (``reuse_costly``: a damaged one is refused, not
    rebuilt unasked); a test a committed dataset already holds is taken from it
    (``replication.dem.committed_runs``; not with ``ctx.force``); the other runs of every
    other pair go in one sweep, so the workers stay busy, each kept as its own dataset as
    soon as it finishes until its pair's dataset is written,
    each checkpointed every ``checkpoint_wall_s`` wall seconds, a LAMMPS scene on ``ranks``
    MPI ranks (neither is part of a spec)."""
    pairs = [v.specs(ctx.tables, ctx.tier) for v in variants]
    paths = [v.path(ctx.data_dir, ctx.tier) for v in variants]
    todo = [i for i, (p, runs) in enumerate(zip(paths, pairs, strict=True))
            if not reuse_costly(p, tiers.pair_spec(runs), force=ctx.force, log=ctx.log)]
    if todo:
        runs = [pairs[i][s] for i in todo for s in SIZES]
        taken = {} if ctx.force else committed_runs.take_all(runs, ctx.data_dir, log=ctx.log)
        to_run = [r for k, r in enumerate(runs) if k not in taken]
        ran = iter(runner.run_all(to_run, ctx.data_dir, executor=ctx.executor, force=ctx.force,
                                  log=ctx.log, progress=ctx.progress,
                                  checkpoint_wall_s=checkpoint_wall_s, ranks=ranks,
                                  on_done=_keeper(ctx, to_run)))
        results = [taken[k] if k in taken else next(ran) for k in range(len(runs))]
        for j, i in enumerate(todo):
            kw = variants[i].kw
            kw.pop("drawbar_ratio", None)
            write_pair(ctx.data_dir, variants[i].mode, ctx.tier, pairs[i],
                       {"small": results[2 * j], "big": results[2 * j + 1]}, log=ctx.log, **kw)
    return paths


def produce(ctx, mode: str, **values) -> list[Path]:
    """Run (or reuse) both tests of ``mode`` at ``ctx.tier`` with the knobs of ``values``;
    return their datasets' paths.

    With no ``values``: the tier's own pair (Figs. 6-8) on each of the tier's bed seeds, its
    first seed's dataset first (the others are ``dem_<mode>_seed<k>_<tier>.nc``)."""
    if values:
        return produce_variants(ctx, [Variant.of(mode, **values)])
    seeds = ctx.tables.modelling.dem_tiers[ctx.tier].seeds
    return produce_variants(ctx, [Variant.of(mode)] + [Variant.of(mode, seed=s)
                                                        for s in seeds[1:]])


def produce_first_seed(ctx, mode: str) -> list[Path]:
    """Run (or reuse) the tier's own pair of ``mode`` on its first bed seed only (what a movie
    draws); return its dataset's path."""
    return produce_variants(ctx, [Variant.of(mode)])


def produce_study(ctx, study: str) -> list[Path]:
    """Run (or reuse) every pair of the study ``study`` at ``ctx.tier``, and the tier's own
    pairs it compares them with; return the study's own datasets, in the table's order."""
    s = STUDIES[study]
    pairs = s.pairs(ctx.tier)
    paths = produce_variants(ctx, pairs)
    return [p for p, v in zip(paths, pairs, strict=True) if v.knobs]
