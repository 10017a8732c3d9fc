"""Which spec each dataset of a data folder must have now, and whether it has it.

A dataset is current when it reads intact (its ``data_sha256`` present and matching,
``replication.datasets.read_dataset``) and its ``spec_hash`` is that of the spec from which
the pipeline, at some tier, would produce a file of that name from today's tables and code
(the rule of the pipeline's reuse, ``replication.datasets.dataset_problem``, read only).

The specs come from the producers themselves: every step of ``replication.pipeline.STEPS`` is
run at every tier inside ``replication.datasets.collecting_specs``, where each reuse check
records the spec it was given and answers "reuse", so nothing is computed, read or written;
runs handed to the executor are refused (:class:`_NoRuns`).  The producers that reach an
engine before any reuse check (the xi ladder, and the xi measurement and RFT cross-check
that go through it at a LAMMPS tier) are given by their spec functions instead
(:func:`_by_spec_function`).  A ``.nc`` file that no step produces is an error.

``report``, ``figure all`` and ``provenance`` check a data folder with :func:`dataset_problems`
before they write anything; ``tests/test_committed_current.py`` checks ``data/`` at HEAD.
"""
from __future__ import annotations

import functools
import json
from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from .context import RunContext
from .datasets import (
    DatasetError,
    collecting_specs,
    legacy_spec,
    read_dataset,
    spec_hash,
)
from .dem.specs import SpecError
from .excerpt import excerpt
from .vocabulary import TIERS

#: The tier named first in a fix (the command line's default); the others follow.
DEFAULT_TIER = "quick"
#: How many differing spec fields a message names.
MAX_DIFFERENCES = 2


class NotCurrent(ValueError):
    """A dataset that is not what the tables and code give now: one line naming the file, the
    mismatch and the fix."""


class UnknownDataset(NotCurrent):
    """A ``.nc`` file of the data folder that no step of the pipeline produces."""


@dataclass(frozen=True)
class Expected:
    """What one dataset must be produced from now.

    Attributes
    ----------
    name : str
        Its file name.
    step : str
        The first step of ``replication.pipeline.STEPS`` that produces it.
    tier : str
        The first tier (:data:`DEFAULT_TIER` first) at which that step produces it.
    specs : tuple of dict
        Every spec a tier's pipeline would produce it from (usually one).
    unavailable : str or None
        Why no spec can be given (an input dataset it is computed from is missing), else None.
    """

    name: str
    step: str
    tier: str
    specs: tuple = ()
    unavailable: str | None = None

    def fix(self) -> str:
        """The commands that make the file current again."""
        return (f"rerun `replication figure {self.step} --tier {self.tier}`, or restore the "
                f"committed file (`git checkout -- {self.name}` in its folder)")


class _NoRuns(Executor):
    """An executor that refuses every run: collecting specs must start no engine."""

    def submit(self, fn, /, *args, **kwargs):
        raise RuntimeError(f"collecting dataset specs: a producer tried to run "
                           f"{getattr(fn, '__name__', fn)}; it must reuse-check first")


def _context(tables, tier: str, data_dir: Path) -> RunContext:
    return RunContext(tier=tier, force=False, data_dir=Path(data_dir), fig_dir=Path(data_dir),
                      tables=tables, executor=_NoRuns(), log=lambda msg: None)


def _collected(produce: Callable, ctx: RunContext, **kwargs) -> dict:
    """``{file name: spec}`` of the producer ``produce`` run within ``collecting_specs``."""
    with collecting_specs() as found:
        try:
            produce(ctx, **kwargs)
        except DatasetError:
            pass  # a read after the reuse checks (Fig. 4's): the specs are gathered by then
    return dict(found)


def _xi_ladder(ctx: RunContext, **_) -> dict:
    """The xi ladder's spec: ``xi_ladder.dataset_spec`` of today's runs its dataset holds."""
    from .runs import xi_calibration, xi_ladder

    try:
        xi_ladder.check_tier(ctx.tables, ctx.tier)
    except SpecError:
        return {}
    path = xi_ladder.dataset_path(ctx.data_dir, ctx.tier)
    try:
        held = set(read_dataset(path)["run_spec_hash"].values)
    except (DatasetError, KeyError):
        held = set()
    specs = [s for s in (xi_calibration.run_spec(ctx.tables, ctx.tier, c)
                         for c in xi_ladder.cases(ctx.tables, ctx.tier)) if spec_hash(s) in held]
    return {path.name: xi_ladder.dataset_spec(ctx.tables, ctx.tier, specs)}


def _xi_measurement(ctx: RunContext, **kwargs) -> dict:
    """The tier's xi dataset: the ladder's at a LAMMPS tier, else the calibration's."""
    from .runs import xi_calibration, xi_measurement

    if xi_measurement.by_ladder(ctx.tables, ctx.tier):
        return _xi_ladder(ctx)
    return _collected(xi_calibration.produce, ctx, **kwargs)


def _rft_dem_pairs(ctx: RunContext, **_) -> dict:
    """The RFT cross-check's spec, which holds the xi it reads from the tier's xi dataset."""
    from .runs import rft_dem_pairs, xi_ladder, xi_measurement

    name = rft_dem_pairs.dataset_path(ctx.data_dir, ctx.tier).name
    out = _xi_measurement(ctx)
    if xi_measurement.by_ladder(ctx.tables, ctx.tier):
        with collecting_specs():
            done = xi_ladder.groups_done(ctx.data_dir, ctx.tier, ctx.tables)
        if rft_dem_pairs.PAPER_RUNG not in done:
            ladder = xi_ladder.dataset_path(ctx.data_dir, ctx.tier).name
            return {**out, name: f"its xi, {ladder} at {rft_dem_pairs.PAPER_RUNG}, is not there"}
    with collecting_specs() as found:
        try:
            rft_dem_pairs.produce(ctx)
        except DatasetError as exc:
            return {**out, name: f"its xi dataset is not there ({exc.reason})"}
    return {**out, **found}


@functools.cache
def _by_spec_function() -> dict[Callable, Callable[..., dict]]:
    """``{producer: its spec function}`` of the producers that reach an engine before a reuse
    check (imported here, not with this module: the command line imports it for every command)."""
    from .runs import rft_dem_pairs, xi_ladder, xi_measurement

    return {xi_ladder.produce: _xi_ladder, xi_measurement.produce: _xi_measurement,
            rft_dem_pairs.produce: _rft_dem_pairs}


def _tiers() -> list[str]:
    return sorted(TIERS, key=lambda t: t != DEFAULT_TIER)


def _step_specs(key: str, step, ctx: RunContext) -> dict:
    """``{file name: spec or reason}`` that one step produces at ``ctx.tier`` (none at a tier
    whose specs it refuses)."""
    by_function = _by_spec_function().get(step.produce)
    try:
        if by_function is not None:
            return by_function(ctx, **step.produce_kwargs)
        return _collected(step.produce, ctx, **step.produce_kwargs)
    except SpecError:
        return {}


def _add(found: dict, name: str, key: str, tier: str, spec) -> None:
    """Merge one step's answer for ``name`` into ``found`` (the first step and tier kept)."""
    old = found.get(name) or Expected(name, key, tier)
    if isinstance(spec, str):
        found[name] = old if old.specs else Expected(name, old.step, old.tier, (), spec)
        return
    hashes = {spec_hash(s) for s in old.specs}
    specs = old.specs if spec_hash(spec) in hashes else (*old.specs, spec)
    found[name] = Expected(name, old.step, old.tier, specs, None)


def produced_datasets(tables, data_dir: Path | str) -> dict[str, Expected]:
    """Every dataset the pipeline produces at any tier, with the specs it produces it from.

    Parameters
    ----------
    tables : PaperTables
        The paper tables (``replication.tables.load_tables``).
    data_dir : path-like
        The data folder: a few specs hold what the datasets they are computed from hold
        (the RFT cross-check's xi, the xi ladder's finished plates).
    """
    from .pipeline import STEPS

    found: dict[str, Expected] = {}
    for tier in _tiers():
        ctx = _context(tables, tier, Path(data_dir))
        for key, step in STEPS.items():
            for name, spec in _step_specs(key, step, ctx).items():
                _add(found, name, key, tier, spec)
    return found


def expected_specs(tables, data_dir: Path | str) -> dict[str, Expected]:
    """For every ``*.nc`` of ``data_dir``, what the pipeline would produce it from now.

    Raises
    ------
    UnknownDataset
        A ``.nc`` file that no step of the pipeline produces.
    """
    known = produced_datasets(tables, data_dir)
    names = sorted(p.name for p in Path(data_dir).glob("*.nc"))
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UnknownDataset(_unknown_line(Path(data_dir), unknown))
    return {n: known[n] for n in names}


def _unknown_line(data_dir: Path, names: list[str]) -> str:
    return (f"{data_dir / names[0]}: no step of the pipeline produces a dataset of this name"
            + (f" (nor {', '.join(names[1:4])}{' ...' if len(names) > 4 else ''})"
               if len(names) > 1 else "")
            + "; move it out of the data folder")


def _differences(stored, now, where: str = "") -> list[str]:
    """``field: stored -> now`` of the leaves where two specs differ, in sorted key order."""
    if isinstance(stored, Mapping) and isinstance(now, Mapping):
        out = []
        for k in sorted(set(stored) | set(now)):
            out += _differences(stored.get(k), now.get(k), f"{where}.{k}" if where else str(k))
        return out
    if stored == now:
        return []
    if isinstance(stored, list) and isinstance(now, list) and len(stored) == len(now):
        out = []
        for i, (a, b) in enumerate(zip(stored, now, strict=True)):
            out += _differences(a, b, f"{where}[{i}]")
        return out
    return [f"{where or 'spec'}: {excerpt(stored)} here, {excerpt(now)} now"]


def _mismatch(stored: dict, specs: tuple) -> str:
    """The fields where the stored spec differs from the closest of ``specs``."""
    now = json.loads(json.dumps(min(specs, key=lambda s: len(_differences(stored, s))),
                                default=str))
    diff = _differences(stored, now)
    more = f" and {len(diff) - MAX_DIFFERENCES} more" if len(diff) > MAX_DIFFERENCES else ""
    return "; ".join(diff[:MAX_DIFFERENCES]) + more


def problem(path: Path | str, expected: Expected) -> str | None:
    """Why the dataset at ``path`` is not current (``None`` when it is); reads only.

    Damaged (unreadable, without its checksum, or its contents altered), produced from another
    spec (the fields that differ named), or written before the identity change and not yet
    carried across; each with the fix.
    """
    path = Path(path)
    fix = expected.fix()
    try:
        ds = read_dataset(path)
    except DatasetError as exc:
        return f"{path}: {exc.reason}; or {fix}"
    if expected.unavailable is not None:
        return f"{path}: cannot be checked: {expected.unavailable}; {fix}"
    stored = str(ds.attrs.get("spec_hash"))
    if stored in {spec_hash(s) for s in expected.specs}:
        return None
    if stored in {spec_hash(legacy_spec(s)) for s in expected.specs}:
        return (f"{path}: written before the identity change and not carried across; "
                f"`replication figure {expected.step} --tier {expected.tier}` carries it")
    return (f"{path}: produced from another spec than the tables and code give now "
            f"(spec_hash {stored[:12]}: {_mismatch(json.loads(ds.attrs['spec_json']), expected.specs)}); "
            f"{fix}")


def dataset_problems(tables, data_dir: Path | str) -> dict[str, str]:
    """``{file name: why}`` for each ``*.nc`` of ``data_dir`` that is not current (a file no
    step produces included); empty when every one is."""
    known = produced_datasets(tables, data_dir)
    out = {}
    paths = sorted(Path(data_dir).glob("*.nc")) if Path(data_dir).is_dir() else []
    for path in paths:
        if path.name not in known:
            out[path.name] = _unknown_line(Path(data_dir), [path.name])
        elif (why := problem(path, known[path.name])) is not None:
            out[path.name] = why
    return out


def check_current(tables, data_dir: Path | str) -> None:
    """Refuse a data folder holding a dataset that is not current, in one line.

    Raises
    ------
    NotCurrent
        Naming the first such file, its mismatch and the fix, then how many others there are.
    """
    problems = dataset_problems(tables, data_dir)
    if problems:
        first, *rest = problems
        others = (f" (and {len(rest)} more not current: {', '.join(rest[:3])}"
                  f"{' ...' if len(rest) > 3 else ''})" if rest else "")
        raise NotCurrent(problems[first] + others)
