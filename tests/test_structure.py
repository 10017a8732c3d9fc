"""The package's structure, checked over its files and its graph of imports.

The graph is that of module-level imports, read with ``ast`` (nothing is imported): every
``import`` and ``from ... import`` of a module outside a function body, those under a
module-level ``if`` or ``try`` and in class bodies included, relative forms (``from . import
x``, ``from ..dem import specs``) resolved against the importing module.  An arrow goes to the
module imported (``from pkg import name`` to ``pkg.name`` when that is a module, else to
``pkg``) and to the packages above it, whose ``__init__`` runs first, but not to the
importer's own packages, which are always being imported already.  Imports inside a function
body are left out: they run when the function is called, not when its module is imported, so
they cannot make an import cycle, and a module may defer one that way on purpose.  Imports by
name at run time (``importlib.import_module``: the pipeline's steps, the CLI's commands) are
not seen at all.
"""
from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "replication"

#: The layers of the package, bottom first: each a group of its top-level modules and
#: subpackages (a subpackage with every module in it; ``__init__`` is the package's own).
#: A module-level import goes to its own layer or one below, never up.  Read off the graph:
#: the order in which the graph of these groups has no cycle, with the orchestration on top.
LAYERS: tuple[tuple[str, ...], ...] = (
    # leaves: names, files, error excerpts, shipped resources, logging, options, executors
    ("__init__", "vocabulary", "files", "excerpt", "resources", "logs", "options",
     "executor"),
    ("scaling",),          # the paper's dimensionless groups and scaled twins
    ("planner",),          # a locomotor's lab twin, on the scaling
    ("tables",),           # paper_tables.yaml, validated, in SI
    ("datasets",),         # netCDF with provenance, identity, reuse
    ("context",),          # what a step runs with (tier, folders, tables)
    ("dem",),              # DEM specs, cache, runner, engines behind their seam
    ("runs",),             # what produces each dataset
    ("report",),           # the claims table and report text (drawn figures use its tables)
    ("figures",),          # what draws each figure
    ("current", "pipeline"),  # whether every dataset is current; the steps of `figure`
    ("cli_parser", "cli_dem", "cli", "__main__"),  # the command line
)

#: The longest a module may be, in lines.
MAX_LINES = 450
#: The producers plus the figure modules may number fewer than this (``__init__`` aside).
MAX_RUN_AND_FIGURE_MODULES = 35


def _name(path: Path) -> str:
    """The dotted name of the module at ``path`` (a package by its ``__init__``)."""
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def _modules() -> dict[str, Path]:
    return {_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _module_level_imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    """The import statements outside any function body."""
    found = []

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                continue
            if isinstance(child, ast.Import | ast.ImportFrom):
                found.append(child)
            visit(child)

    visit(tree)
    return found


def _ancestors(name: str) -> list[str]:
    """``name`` and the packages above it, innermost first."""
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(len(parts), 0, -1)]


def _targets(name: str, node: ast.Import | ast.ImportFrom) -> set[str]:
    """The package's modules one import statement of module ``name`` imports directly."""
    modules = _modules()
    is_package = _modules()[name].name == "__init__.py"
    if isinstance(node, ast.Import):
        wanted = {alias.name for alias in node.names}
    else:
        if node.level:
            base = name.split(".") if is_package else name.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            module = ".".join(base + ([node.module] if node.module else []))
        else:
            module = node.module or ""
        subs = {f"{module}.{alias.name}" for alias in node.names}
        wanted = {s for s in subs if s in modules}
        if len(wanted) < len(subs):  # some names are the module's own, not submodules
            wanted.add(module)
    out = set()
    for target in wanted:
        while target and target not in modules:  # ``import a.b.name``: the nearest module
            target = target.rpartition(".")[0]
        out.update(t for t in _ancestors(target) if t in modules)
    return out - set(_ancestors(name))


@cache
def import_graph() -> dict[str, frozenset[str]]:
    """Each module of the package, with the package's modules it imports at module level."""
    return {name: frozenset(t for node in _module_level_imports(ast.parse(path.read_text()))
                            for t in _targets(name, node))
            for name, path in _modules().items()}


def _group(module: str) -> str:
    """The layer group of a module: its top-level module or subpackage under the package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _layer_of() -> dict[str, int]:
    return {group: k for k, groups in enumerate(LAYERS) for group in groups}


def test_the_graph_is_read():
    """The graph holds arrows of each form: absolute, relative, and ``from . import name``."""
    graph = import_graph()
    assert "replication.tables" in graph["replication.dem.engines.base"]  # absolute
    assert "replication.dem.specs" in graph["replication.dem.tiers"]  # from .specs import
    assert "replication.dem.engines" in graph["replication.dem.tiers"]  # from . import engines
    assert "replication.cli_dem" in graph["replication.cli"]  # from . import cli_dem
    assert "replication.report" in graph["replication.figures.fig4"]  # its package, too
    assert "replication.dem" not in graph["replication.dem.tiers"]  # not its own package


def test_no_circular_imports():
    """No module imports, at module level and through any chain, a module that imports it."""
    graph, cycles = import_graph(), []
    state: dict[str, int] = {}  # 1: on the current path; 2: done
    path: list[str] = []

    def visit(module):
        state[module] = 1
        path.append(module)
        for target in sorted(graph[module]):
            if state.get(target) == 1:
                cycles.append(" -> ".join(path[path.index(target):] + [target]))
            elif target not in state:
                visit(target)
        path.pop()
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module)
    assert not cycles, cycles


def test_every_module_has_a_layer():
    """A new top-level module or subpackage is given its place in ``LAYERS``."""
    layer = _layer_of()
    assert sum(len(g) for g in LAYERS) == len(layer), "a group is in two layers"
    assert not sorted({_group(m) for m in import_graph()} - set(layer))
    assert not sorted(set(layer) - {_group(m) for m in import_graph()}), "a layer names no module"


def test_no_import_runs_back_up_the_layers():
    """Every module-level import goes to a module of the same layer or a lower one."""
    layer = _layer_of()
    up = [f"{module} (layer {layer[_group(module)]}) imports {target} "
          f"(layer {layer[_group(target)]})"
          for module, targets in sorted(import_graph().items()) for target in sorted(targets)
          if layer.get(_group(target), -1) > layer.get(_group(module), -1)]
    assert not up, up


def test_no_module_is_over_the_line_limit():
    long = {str(p.relative_to(PACKAGE.parent)): n for p in _modules().values()
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"over {MAX_LINES} lines: {long}"


def test_the_producers_and_figures_are_few():
    """``replication/runs/`` and ``replication/figures/`` together hold fewer than
    ``MAX_RUN_AND_FIGURE_MODULES`` modules (their ``__init__`` aside)."""
    modules = sorted(str(p.relative_to(PACKAGE)) for sub in ("runs", "figures")
                     for p in (PACKAGE / sub).glob("*.py") if p.name != "__init__.py")
    assert len(modules) < MAX_RUN_AND_FIGURE_MODULES, (len(modules), modules)
