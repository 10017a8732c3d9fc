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

from replication.datasets import reuse_costly, write_dataset
from replication.dem import engines, runner, tiers
from replication.dem.assemble import assemble

#: What a pair may take other than its tier (``tiers.run_specs`` keywords), in the order their
#: tags enter a dataset's name: (keyword, the name's tag, the title's words) of a value.
VARIANT_TAGS = (
    ("seed", lambda v: f"_seed{v}", lambda v: f"bed seed {v}"),
    ("stiffness_factor", lambda v: f"_f{v:g}", lambda v: f"stiffness factor {v:g}"),
    ("bed_depth_L", lambda v: f"_d{v:g}", lambda v: f"beds {v:g} L deep"),
    ("rest_hold", lambda v: f"_hold{v:g}" if v else "_asbuilt",
     lambda v: f"beds held at rest for {v:g} sqrt(2 r_min / g)" if v else "beds as built"),
    ("duration_t_tilde", lambda v: f"_t{v:g}", lambda v: f"{v:g} t_tilde long"),
)


def _set_fields(variant: dict) -> list[tuple]:
    """[(value, tag, words)] of the variant's fields that are set, in ``VARIANT_TAGS`` order."""
    unknown = sorted(set(variant) - {name for name, _, _ in VARIANT_TAGS})
    if unknown:
        raise ValueError(f"variant: {unknown} not among {[n for n, _, _ in VARIANT_TAGS]}; "
                         "name a field that tiers.run_specs replaces")
    return [(variant[name], tag, words) for name, tag, words in VARIANT_TAGS
            if variant.get(name) is not None]


def variant_words(variant: dict) -> str:
    """The fields of ``variant`` other than the tier's, in words ("" for none), e.g.
    "stiffness factor 0.02, beds 1 L deep"."""
    return ", ".join(words(v) for v, _, words in _set_fields(variant))


def study_base(bases: dict, tier: str, mode: str) -> dict:
    """The ``tiers.run_specs`` keywords of the pair that a study of ``mode`` varies at ``tier``:
    ``bases[tier][mode]``, or ``{}`` for the tier's own pair.

    A study (seeds, run lengths, pulls) measures one field against a base pair; naming that
    base keeps a study's runs valid when the tier's own choices move on."""
    return dict(bases.get(tier, {}).get(mode, {}))


def dataset_path(data_dir: Path, mode: str, tier: str, drawbar_ratio: float = 0.0,
                 **variant) -> Path:
    """``dem_<mode>_<tier>.nc``; ``dem_<mode>_pull<F_d/(M g)>_<tier>.nc`` for a pulled pair;
    for each field of ``variant`` other than the tier's (not None), its tag before the tier:
    ``_seed<n>`` (bed seed), ``_f<k factor>`` (stiffness), ``_d<depth>`` (bed depth in L),
    ``_hold<h>`` or ``_asbuilt`` (rest hold, 0: beds as built), ``_t<duration>`` (run length
    in t_tilde), in that order."""
    pull = f"_pull{drawbar_ratio:g}" if drawbar_ratio else ""
    other = "".join(tag(v) for v, tag, _ in _set_fields(variant))
    return Path(data_dir) / f"dem_{mode}{pull}{other}_{tier}.nc"


def write_pair(data_dir, mode, tier, runs, results, log=print, **variant) -> Path:
    """Assemble one mode's dataset from finished run results and write it (``variant``: the
    ``tiers.run_specs`` fields the runs take other than the tier's, None for the tier's)."""
    ds, wall = assemble(mode, tier, runs, results)
    ratio = runs["small"].drawbar_ratio
    path = dataset_path(data_dir, mode, tier, ratio, **variant)
    pulled = f", pulled back by F_d = {ratio:g} M g" if ratio else ""
    other = variant_words(variant)
    pulled += f", {other}" if other else ""
    write_dataset(ds, path, title=f"DEM bar wheel, {mode} pair (small, big){pulled}, tier {tier}",
                  source=engines.source(runs["small"], log=log),
                  spec=tiers.pair_spec(runs), wall_time_s=wall)
    log(f"computed {path}")
    return path


def produce(ctx, mode: str, drawbar_ratios=(0.0,), **variant) -> list[Path]:
    """Run (or reuse) both tests of ``mode`` at ``ctx.tier`` for each pull of
    ``drawbar_ratios`` (F_d / (M g), Eq. 9; default: no pull); return the dataset paths.

    ``variant``: the ``tiers.run_specs`` fields other than the tier's (``VARIANT_TAGS``), e.g.
    ``seed=2`` for a replicate on other beds (the run-to-run noise), ``stiffness_factor``
    (k / k_paper, both tests and their beds) or ``duration_t_tilde``; each tags the dataset's
    name (``dataset_path``).  The runs of every pair not yet current go in one sweep, so the
    workers stay busy.
    """
    pairs = {r: tiers.run_specs(ctx.tables, mode, ctx.tier, drawbar_ratio=r, **variant)
             for r in drawbar_ratios}
    paths = {r: dataset_path(ctx.data_dir, mode, ctx.tier, r, **variant) for r in drawbar_ratios}
    todo = [r for r in drawbar_ratios if not reuse_costly(
        paths[r], tiers.pair_spec(pairs[r]), force=ctx.force, log=ctx.log)]
    if todo:
        runs = [pairs[r][s] for r in todo for s in tiers.SIZES]
        results = runner.run_all(runs, ctx.data_dir, executor=ctx.executor, force=ctx.force,
                                 log=ctx.log, progress=ctx.progress)
        for i, r in enumerate(todo):
            write_pair(ctx.data_dir, mode, ctx.tier, pairs[r],
                       {"small": results[2 * i], "big": results[2 * i + 1]}, log=ctx.log,
                       **variant)
    return [paths[r] for r in drawbar_ratios]
