"""The DEM variant studies as one table: a study is a named list of variants of the pairs.

A :class:`Variant` is a base pair (a mode, at the tier a study runs at) plus named knob values
(``replication.dem.knobs.KNOBS``: seed, stiffness, depth, hold, duration, pull, ...).  A
:class:`Study` is a named list of variants, the knob its figure compares, and the tiers it runs
at; its figure sets each variant beside the tier's own pair of that mode.  One producer
(``replication.runs.dem_pairs.produce_study``) runs every study, one figure
(``replication.figures.dem_study``) draws each from what ``replication.report.studies`` says
of it (title, labels, table; its prose is ``docs/studies/<name>.md``), and the overview
(``replication.figures.dem_overview``) takes its rows from this table.  A new study is one row
of ``STUDIES``, one entry of ``replication.report.studies.REPORTS`` and its notes file; a new
knob is one row of ``KNOBS``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..vocabulary import MODES, PAPER_TIER
from . import knobs as _knobs
from . import tiers


@dataclass(frozen=True)
class Variant:
    """A pair of one mode with some knobs set (``knobs``: ((name, value), ...) in ``KNOBS``
    order; none: the tier's own pair).  Build it with :meth:`of`."""

    mode: str
    knobs: tuple = ()

    @classmethod
    def of(cls, mode: str, **values) -> Variant:
        if mode not in MODES:
            raise ValueError(f"mode: {mode!r} is not one of {list(MODES)}")
        return cls(mode, tuple((k.name, v) for k, v in _knobs.set_knobs(values)))

    @property
    def kw(self) -> dict:
        """The knobs as keywords of ``tiers.run_specs``."""
        return dict(self.knobs)

    def get(self, name: str, default=None):
        return self.kw.get(name, default)

    def base(self) -> Variant:
        """The tier's own pair of the mode."""
        return Variant(self.mode)

    def specs(self, tables, tier: str) -> dict:
        """``{"small": WheelRunSpec, "big": WheelRunSpec}`` at ``tier``."""
        return tiers.run_specs(tables, self.mode, tier, **self.kw)

    def path(self, data_dir: Path | str, tier: str) -> Path:
        """Its dataset, ``dem_<mode><tags>_<tier>.nc``."""
        return _knobs.dataset_path(data_dir, self.mode, tier, **self.kw)

    def words(self) -> str:
        """Its knobs in words ("" for the tier's own pair)."""
        return _knobs.words(self.kw)


V = Variant.of


@dataclass(frozen=True)
class Study:
    """A named list of variants and the knob its figure compares.

    Attributes
    ----------
    name : str
        The study's key (its pipeline step is ``dem_<name>`` unless ``own_step`` names it).
    compares : str
        The knob its figure sets against the tier's own pair.
    variants : tuple of Variant
    tiers : tuple of str or None
        The tiers it runs at (None: every tier).
    drawn_from : str or None
        The tier whose datasets its figure shows at a tier where it does not run (None: it
        shows nothing there).
    own_step : str or None
        Its pipeline step where that is not ``dem_<name>`` (None: ``dem_<name>``).
    """

    name: str
    compares: str
    variants: tuple
    tiers: tuple | None = None
    drawn_from: str | None = None
    own_step: str | None = None

    @property
    def step(self) -> str:
        """Its pipeline step (``replication.pipeline.STEPS``)."""
        return self.own_step or f"dem_{self.name}"

    def at(self, tier: str) -> tuple:
        """Its variants at ``tier`` (none where it does not run)."""
        return self.variants if self.tiers is None or tier in self.tiers else ()

    def shown_at(self, tier: str) -> str:
        """The tier whose datasets its figure shows in a report at ``tier``."""
        return tier if self.at(tier) or self.drawn_from is None else self.drawn_from

    def by_mode(self, tier: str) -> dict:
        """``{mode: [Variant, ...]}`` at ``tier``, in the table's order."""
        out: dict = {}
        for v in self.at(tier):
            out.setdefault(v.mode, []).append(v)
        return out

    def values(self, tier: str, mode: str) -> tuple:
        """The compared knob's values of ``mode``'s variants at ``tier``."""
        return tuple(v.get(self.compares) for v in self.by_mode(tier).get(mode, ()))

    def modes(self, tier: str) -> tuple:
        return tuple(self.by_mode(tier))

    def pairs(self, tier: str) -> list:
        """Every pair the study makes at ``tier``: each mode's own pair, then its variants."""
        out = []
        for mode, vs in self.by_mode(tier).items():
            out += [Variant(mode)] + vs
        return out


#: The studies, in the overview's order.  Why each value:
#:
#: - seeds: the 3 % target names walking and trudging; a replicate on beds of another
#:   seed gives the run-to-run noise that target is judged against.
#: - stiffness (quick): walking at its former f = 0.002, at 0.1 and at 0.05 on 0.7 L beds;
#:   trudging at 0.1 (the fidelity ladder's stiffest full rung) and at 0.05 on beds held at
#:   rest (the two f = 0.05 pairs share their beds: the candidates for a stiffer tier);
#:   skipping at walking's and trudging's f = 0.02.
#: - duration (quick): 30 t_tilde, so walking's steady window holds two half turns (5 + 2 x
#:   12.1 < 30) and skipping's, after its transient of 15, twelve.
#: - drawbar: the trudging pair pulled back by F~ = 0.1 and 0.3, inside the range where RFT
#:   with the calibrated xi has the bar still moving (it stalls near 0.6); its step is
#:   ``drawbar_dem``, beside the RFT step ``drawbar``.
#: - depth (paper): the trudging pair on the 1 L beds of the tier's other modes, half its own
#:   2 L, on which the bar reaches the floor (``replication.dem.clearance``).
#: - twin (paper): what parts the paper's pairs (docs/dem_twin.md): the exact twin of every
#:   mode's small test (the harness's check; skipping's on seeds 1 and 2, its parting being
#:   too small for one twin to bound its share), and the law-similar pair of walking and
#:   trudging on seeds 1 and 2 and of skipping on seed 1 (the grains' size against the law's
#:   groups).
STUDIES: dict[str, Study] = {s.name: s for s in (
    Study("seeds", "seed", (V("walking", seed=2), V("trudging", seed=2))),
    Study("stiffness", "stiffness_factor", (
        V("walking", stiffness_factor=0.002), V("walking", stiffness_factor=0.1),
        V("walking", stiffness_factor=0.05, bed_depth_L=0.7),
        V("trudging", stiffness_factor=0.1), V("trudging", stiffness_factor=0.05, rest_hold=5.0),
        V("skipping", stiffness_factor=0.02)), tiers=("quick",)),
    Study("duration", "duration_t_tilde", (
        V("walking", duration_t_tilde=30.0), V("skipping", duration_t_tilde=30.0)),
        tiers=("quick",)),
    Study("drawbar", "drawbar_ratio", (
        V("trudging", drawbar_ratio=0.1), V("trudging", drawbar_ratio=0.3)),
        own_step="drawbar_dem"),
    Study("depth", "bed_depth_L", (V("trudging", bed_depth_L=1.0),), tiers=(PAPER_TIER,),
          drawn_from=PAPER_TIER),
    Study("twin", "twin", (
        *(V(m, twin="exact") for m in MODES), V("skipping", seed=2, twin="exact"),
        V("walking", twin="law-similar"), V("walking", seed=2, twin="law-similar"),
        V("trudging", twin="law-similar"), V("trudging", seed=2, twin="law-similar"),
        V("skipping", twin="law-similar")), tiers=(PAPER_TIER,), drawn_from=PAPER_TIER),
)}


def overview(tier: str) -> list:
    """Every pair the pipeline makes at ``tier``, each once: per mode its own pair, then the
    variants of each study in ``STUDIES`` order."""
    rows = []
    for mode in MODES:
        rows.append(Variant(mode))
        for study in STUDIES.values():
            rows += study.by_mode(tier).get(mode, [])
    seen, out = set(), []
    for v in rows:
        name = v.path("", tier).name
        if name not in seen:
            seen.add(name)
            out.append(v)
    return out
