"""The command line's options and its parser (``replication.cli``).

An option means the same in every command that takes it; the bounds of the options
that take a number are here, each with where it comes from.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import __version__
from .datasets import (
    OutputError,
    check_links,
)
from .dem.bounds import MIN_DT_FACTOR
from .dem.specs import STABILITY_SAFETY
from .options import Parser, real, whole
from .resources import default_data_dir, default_fig_dir
from .vocabulary import ENGINES, MODES, SIZES, TIERS

EXIT_BAD_INPUT = 2
EXIT_MISSING = 3
EXIT_FAILED = 4
#: 128 + the signal's number, as a shell reports a command that SIGINT or SIGPIPE ended.
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141
#: Checkpoint periods a run accepts [wall s]: more often rewrites the state more than it runs;
#: less often (a day) loses a day's work to a kill.
MIN_CHECKPOINT_S, MAX_CHECKPOINT_S = 1.0, 86400.0


#: The step factors ``collision-check --ladder`` takes: from the finest that resolves anything
#: more (``replication.dem.bounds.MIN_DT_FACTOR``) to the stability rule of every run spec,
#: dt <= STABILITY_SAFETY sqrt(2 m_min / k).
MIN_LADDER_FACTOR, MAX_LADDER_FACTOR = MIN_DT_FACTOR, STABILITY_SAFETY * 2**0.5
#: The most checks of 1000 steps ``rest-check`` makes (``--checks / --dt-scale``): 1e8 steps,
#: five times the steps of the longest run any tier makes (paper_yade's big bar, 2e7).
MAX_REST_CHECKS = 100_000


class OptionError(ValueError):
    """A command-line option that cannot run: one line naming it and the fix."""


class _Figures:
    """The choices of ``figure``: the pipeline's steps and ``all``, read from
    ``replication.pipeline.STEPS`` when a figure is named (importing the pipeline imports
    every figure module, which commands that draw nothing need not pay for)."""

    def _names(self) -> list[str]:
        from .pipeline import STEPS

        return [*STEPS, "all"]

    def __contains__(self, name) -> bool:
        return name in self._names()

    def __iter__(self):
        return iter(self._names())


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command (``replication --help``)."""
    parser = Parser(
        prog="replication",
        description="Replication of Slonaker et al., Phys. Rev. E 95, 052901 (2017).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    verbosity = Parser(add_help=False)
    loud = verbosity.add_mutually_exclusive_group()
    loud.add_argument("-v", "--verbose", dest="verbosity", action="store_const", const=1,
                      default=0, help="also log debug records")
    loud.add_argument("-q", "--quiet", dest="verbosity", action="store_const", const=-1,
                      help="log warnings only (no reused/computed or progress lines)")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name, **kw):
        return sub.add_parser(name, parents=[verbosity], **kw)

    check = command("check-tables", help="validate the tables and print the scaling report")
    check.add_argument("file", nargs="?", type=Path, default=None,
                       help="YAML file (default: the shipped paper_tables.yaml)")

    def add_tier(p):
        p.add_argument("--tier", choices=TIERS, default="quick",
                       help="numerical tier of the DEM runs (default: quick)")

    def add_tables(p, help="paper tables YAML"):
        p.add_argument("--tables", type=Path, default=None, help=help)

    def add_data_dir(p):
        p.add_argument("--data-dir", type=Path, default=default_data_dir(),
                       help="datasets and the run cache (default: $REPLICATION_DATA_DIR, else "
                            "./data)")

    def add_workers(p):
        p.add_argument("--workers", type=whole, default=None,
                       help="local worker processes for independent runs (default 2)")
        p.add_argument("--scheduler", default=None,
                       help="Dask scheduler address tcp://HOST:PORT: runs go to its workers, "
                            "which must see --data-dir at the same path (shared filesystem)")

    def add_run_options(p):
        add_tier(p)
        add_tables(p)
        add_data_dir(p)
        p.add_argument("--fig-dir", type=Path, default=default_fig_dir(),
                       help="figures and REPORT.md (default: $REPLICATION_FIG_DIR, else "
                            "./figures)")
        add_workers(p)

    fig = command("figure", help="produce and draw a figure (4-8) or all of them")
    fig.add_argument("which", choices=_Figures(), metavar="FIGURE",
                     help="one of: %(choices)s")
    fig.add_argument("--force", action="store_true", help="recompute even if datasets are current")
    add_run_options(fig)

    rep = command("report", help="redraw figures from existing datasets and write REPORT.md")
    add_run_options(rep)

    def add_plan_options(p, required):
        target = p.add_argument_group("target locomotor (SI units)")
        for flag, unit in (("--g", "m/s^2"), ("--L", "m"), ("--M", "kg"), ("--D", "m"),
                           ("--omega", "rad/s")):
            target.add_argument(flag, type=real, required=required, help=f"target {flag[2:]} [{unit}]")
        target.add_argument("--F-d", dest="F_d", type=real, default=0.0,
                            help="target backward drawbar force [N] (default 0)")
        p.add_argument("--lab-g", type=real, required=required, help="lab gravity [m/s^2]")
        p.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                       help="a lab quantity to hold: L, M, D, omega, F_d (SI) or r, s; give two")

    plan = command("plan", help="plan the scaled lab twin of a target locomotor")
    add_plan_options(plan, required=True)
    plan.add_argument("--out", type=Path, default=None, help="also write the plan as JSON")

    pred = command("predict", help="predict the target's <P>, <V> from lab measurements")
    pred.add_argument("--plan", type=Path, default=None, help="a plan JSON written by `plan --out`")
    add_plan_options(pred, required=False)
    pred.add_argument("--P", dest="P_lab", type=real, default=None, help="lab <P> [W]")
    pred.add_argument("--V", dest="V_lab", type=real, default=None, help="lab <V> [m/s]")

    def add_executor(p):
        add_workers(p)
        p.add_argument("--checkpoint", type=real, default=300.0,
                       help=f"wall seconds between a run's checkpoints ({MIN_CHECKPOINT_S:g} to "
                            f"{MAX_CHECKPOINT_S:g}; default 300)")
        p.add_argument("--no-progress", action="store_true", help="no progress bars or lines")

    def add_sweep(p):
        add_tier(p)
        p.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
        p.add_argument("--set", dest="knobs", action="append", default=[],
                       metavar="NAME=VALUE",
                       help="a knob other than the tier's, for every pair: e.g. seed=2, "
                            "stiffness=0.1, depth=0.7, hold=0 (beds as built), duration=30, "
                            "pull=0.1, grains=0.75, twin=exact (replication.dem.knobs)")
        add_data_dir(p)

    launch = command("launch", help="run every DEM pair of a tier and write their datasets")
    add_sweep(launch)
    add_executor(launch)
    launch.add_argument("--ranks", type=whole, default=None,
                        help="MPI ranks of each LAMMPS scene, 1 to the cores of this machine "
                             "(a tier with engine: lammps; default 1)")
    launch.add_argument("--assemble-only", action="store_true",
                        help="run nothing; write the datasets of the modes whose runs are done")

    status = command("status", help="say how far each bed and run of a DEM sweep has got")
    add_sweep(status)
    status.add_argument("--xi-ladder", action="store_true",
                        help="the beds and plates of the xi ladder at --tier instead "
                             "(replication.runs.xi_ladder)")
    status.add_argument("--checkpoint", type=real, default=300.0, help=argparse.SUPPRESS)

    fid = command("fidelity", help="plan, run or assemble the DEM fidelity ladder")
    fid.add_argument("action", choices=["plan", "run", "assemble"],
                     help="plan: list the runs and their cost; run: run (or reuse) them; "
                          "assemble: write data/dem_fidelity.nc from the finished runs only")
    fid.add_argument("--rungs", nargs="+", default=None, help="rung names (default: all)")
    add_data_dir(fid)
    add_executor(fid)

    coll = command("collision-check", help="check the contact law's restitution at a tier's step")
    add_tier(coll)
    coll.add_argument("--engine", default=None, choices=ENGINES,
                      help="the engine to check (default: the tier's)")
    coll.add_argument("--ladder", type=real, nargs="+", default=None, metavar="DT_FACTOR",
                      help="check these dt_factors at three contact-start phases each and name "
                           "the largest that keeps every pair within 2 %%")

    rest = command("rest-check", help="run a settled bed undamped: does it stay at rest?")
    rest.add_argument("bed_folder", type=Path, nargs="?", default=None)
    rest.add_argument("--tier", choices=TIERS, default=None,
                      help="the bed of this tier's run (with --mode, --size)")
    rest.add_argument("--rung", default=None, help="the bed of this fidelity rung's run")
    rest.add_argument("--mode", choices=MODES, default="walking")
    rest.add_argument("--size", choices=SIZES, default="small")
    add_data_dir(rest)
    rest.add_argument("--checks", type=whole, default=40,
                      help=f"checks of 1000 steps (1 to {MAX_REST_CHECKS} over --dt-scale)")
    rest.add_argument("--damping", type=real, default=0.0,
                      help="NewtonIntegrator damping (0: as the runs; 0.5: as the builders settle)")
    rest.add_argument("--dt-scale", type=real, default=1.0,
                      help="the run's step times this factor in (0, 1]")

    command("bench", help="print speed benchmarks (ratios measured in one run)")

    prov = command("provenance", help="list the datasets' commits and software versions")
    add_data_dir(prov)
    add_tables(prov, help="paper tables YAML the datasets are checked against")
    prov.add_argument("--strict", action="store_true",
                      help="exit 1 if a dataset was written from a dirty tree or is not current")
    return parser


def _folder(path: Path, what: str) -> Path:
    """``path`` made absolute (engines run in their own folders), refused when it or a folder
    on its way is a dangling symlink or a loop."""
    check_links(path, what)
    try:
        return path.resolve()
    except (RuntimeError, OSError) as exc:  # a loop that appeared meanwhile
        raise OutputError(f"{what} {path}: cannot be resolved ({exc}); give a real folder") from None
