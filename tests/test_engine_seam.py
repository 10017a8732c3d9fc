"""The engine seam: a third engine is one module (here, this test's stub) and nothing else.

The stub runs nothing and says so: its "scripts" write a bed with no grains and a run whose
series are zeros, in the result schema the host sends (``engines.schema``).  Registered beside
YADE and LAMMPS, it takes the smoke walking pair through the specs, the cache, the runner and
the pair's assembly into a dataset, with no change to the package.  Also here: the structural
facts of the seam (no engine name tested outside ``dem/engines/``; the graph of imports).
"""
import ast
import dataclasses
import json
import sys
from pathlib import Path

import pytest

from replication.datasets import read_dataset
from replication.dem import engines, runner, tiers
from replication.dem.engines.base import Engine
from replication.dem.engines.schema import WHEEL_META
from replication.dem.specs import EngineOptions
from replication.runs.dem_pairs import write_pair
from replication.tables import TablesError, load_tables

REPO = Path(__file__).resolve().parents[1]

#: The stub's one "script": what a builder and a bar wheel write, with nothing computed.
STUB = r"""
import json, sys, os
import numpy as np
script, spec_path, out = sys.argv[1:4]
spec = json.load(open(spec_path))
os.makedirs(out, exist_ok=True)
if script == "build.py":
    np.savez(os.path.join(out, "bed.npz"), x=np.zeros(0), z=np.zeros(0), r=np.zeros(0),
             meta_json=np.array(json.dumps({"engine": "stub"})))
    json.dump({"spec": spec, "n_grains": 0, "settled": True}, open(os.path.join(out, "bed.json"), "w"))
else:
    n = 4
    series = {f"series_{k}": np.arange(n, dtype=float) if k == "t" else np.zeros(n)
              for k in spec["series"]}
    meta = {k: 0 for k in json.loads(sys.argv[4])} | {"stop_reason": "duration", "resumed": False,
                                                      "dt": spec["dt"]}
    np.savez(os.path.join(out, "result.npz"), meta_json=np.array(json.dumps(meta)), **series)
print(json.dumps({"event": "done", "message": "stub engine: ran nothing"}), flush=True)
"""


class Stub(Engine):
    """An engine that runs nothing: it writes empty beds and zero series, and says so."""

    def find(self, log=None):
        return sys.executable, "0.0"

    def command(self, exe, script, input_path, folder, ranks=1):
        return [exe, "-c", STUB, script, str(input_path), str(folder), json.dumps(WHEEL_META)]

    def code_files(self, kind):
        return [Path(__file__)]

    def bed_parent(self, bed):
        return None

    def bed_builder(self, bed):
        return "build.py"

    def bed_result(self, bed):
        return "bed.npz"

    def bed_kind(self, bed):
        return "stub_beds"

    def bed_input(self, bed, parent_file):
        return {"g": bed.g, "L": bed.L}

    def run_kind(self, run):
        return "stub_runs"


STUB_ENGINE = Stub(name="stub", label="Stub", folder="stub_scripts",
                   kinds={"stub_beds": (), "stub_runs": ()})


def test_a_third_engine_is_one_module(tmp_path, monkeypatch):
    monkeypatch.setitem(engines.ENGINES, "stub", STUB_ENGINE)
    runs = {size: dataclasses.replace(r, bed=dataclasses.replace(
                r.bed, engine=EngineOptions(name="stub", version="0.0")))
            for size, r in tiers.run_specs(load_tables(), "walking", "smoke").items()}
    assert {r.scene_kind for r in runs.values()} == {"stub_runs"}
    paths = runner.run_all(list(runs.values()), tmp_path, workers=1, progress=False,
                           log=lambda m: None)
    log = (paths[0].parent / "log.jsonl").read_text()
    assert "stub engine: ran nothing" in log
    out = write_pair(tmp_path, "walking", "smoke", runs, dict(zip(runs, paths, strict=True)),
                     log=lambda m: None)
    ds = read_dataset(out)
    assert ds.attrs["source"] == "Stub 0.0 via stub_scripts/bar_wheel.py"
    assert float(abs(ds["P_tilde"]).max()) == 0.0  # nothing was computed


def _engine_name_tests(path: Path) -> list[str]:
    """``==``/``!=``/``in`` comparisons of a string that names an engine, in ``path``."""
    names = set(engines.ENGINES)
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Compare):
            for side in (node.left, *node.comparators):
                if isinstance(side, ast.Constant) and side.value in names:
                    found.append(f"{path.relative_to(REPO)}:{node.lineno}")
    return found


def _outside_engines() -> list[Path]:
    return [p for p in sorted((REPO / "replication").rglob("*.py"))
            if "engines" not in p.relative_to(REPO / "replication").parts]


def test_the_dem_core_tests_no_engine_name():
    """The specs, cache, runner and sweep ask the engine objects, never a name."""
    core = ["specs.py", "cache.py", "process.py", "sweep.py", "runner.py", "tiers.py",
            "cost.py", "contact.py", "assemble.py", "bounds.py", "knobs.py"]
    found = [hit for name in core for hit in _engine_name_tests(REPO / "replication/dem" / name)]
    assert not found


def test_no_engine_name_is_tested_outside_the_engines():
    found = [hit for p in _outside_engines() for hit in _engine_name_tests(p)]
    assert not found, found


def test_a_tier_of_an_engine_that_pins_no_release_must_name_one():
    """The tables sit below the engines, so the engine says whether a tier must name its
    release (``Engine.check_tier``): a tier's specs and ``check-tables`` refuse one that names
    none, in one line naming the field and the fix."""
    tables = load_tables()
    paper = tables.modelling.dem_tiers["paper"]
    assert engines.engine(paper.engine).needs_release and paper.engine_version is not None
    tiers.check_engines(tables)  # the committed tables pass
    bare = dataclasses.replace(tables, modelling=dataclasses.replace(
        tables.modelling, dem_tiers={**tables.modelling.dem_tiers,
                                     "paper": dataclasses.replace(paper, engine_version=None)}))
    line = ("modelling.dem_tiers.paper.engine_version: missing; name the LAMMPS release its "
            'runs are made with, e.g. "20210929" (lmp -h prints it)')
    for refuse in (lambda: tiers.check_engines(bare),
                   lambda: tiers.run_specs(bare, "walking", "paper")):
        with pytest.raises(TablesError) as exc:
            refuse()
        assert str(exc.value) == line
    tiers.run_specs(bare, "walking", "quick")  # a YADE tier names none: its default


def test_the_legacy_engine_block_is_yades_alone():
    """The legacy identity map recognises an old YADE engine block by its fields alone
    (``identity.LEGACY_ENGINE_BLOCK``): they must be YADE's options and no other engine's."""
    from replication.datasets import identity

    blocks = {name: set(EngineOptions(name=name, version="1").to_json())
              for name in engines.ENGINES}
    assert [n for n, b in blocks.items() if b == identity.LEGACY_ENGINE_BLOCK] == ["yade"]
