"""Command line: ``python -m replication COMMAND``.

Commands
--------
check-tables [FILE]
    Validate ``paper_tables.yaml`` (or FILE) and print how exactly its numbers satisfy the scaling.
figure N|all [--tier T] [--force] [--workers N] [--scheduler tcp://HOST:PORT]
    Produce the datasets of figure N (4-8) or of all of them, draw them, and (for ``all``) write
    ``figures/REPORT.md``.  Independent runs go to N local processes (default 2) or to the
    workers of a Dask cluster, which must share the data folder (README, "Running on a cluster").
report [--tier T]
    Redraw every figure whose datasets exist and rewrite ``figures/REPORT.md`` (runs no engine).
    First every dataset of the data folder must be current (``replication.current``): intact,
    with its checksum, and produced from the spec the tables and code give now; else nothing
    is written.  ``figure all`` checks the same after producing, before drawing.
plan --g G --L L --M M --D D --omega W [--F-d F] --lab-g G_LAB --fix NAME=VALUE ... [--out FILE]
    Plan the scaled lab twin of a target locomotor (q, r, s and every lab input, SI units).
predict (--plan FILE | the plan options) [--P P_LAB] [--V V_LAB]
    Turn the lab's measured <P> [W] and <V> [m/s] into the target's.
launch [--tier T] [--modes M ...] [--set NAME=VALUE ...] [--assemble-only] [--checkpoint S]
       [--ranks N] [--workers N] [--scheduler tcp://HOST:PORT] [--no-progress]
    Run every DEM pair of a tier (its modes with the knobs of ``--set``, e.g. ``--set seed=2``,
    ``--set stiffness=0.1``; the names: ``replication.dem.knobs.KNOBS``) and write their
    datasets; a relaunch reuses finished beds and runs and resumes interrupted ones.
    ``--assemble-only`` writes the datasets of the modes whose runs are done, running nothing
    (exit 3 when there is none).
status [--tier T] [--modes M ...] [--set NAME=VALUE ...] [--xi-ladder]
    Say how far each bed and run of that sweep has got (runs nothing); ``--xi-ladder``: each
    bed and plate of the xi ladder (``figure xi_ladder --tier paper``) instead.
fidelity plan|run|assemble [--rungs NAME ...]
    The DEM fidelity ladder: list its runs and their cost, run (or reuse) them, or write
    ``data/dem_fidelity.nc`` from the finished runs alone.
collision-check [--tier T] [--engine E] [--ladder DT_FACTOR ...]
    The binary-collision check of the contact law at a tier's step (exit 1 beyond 2 %).
rest-check [BED_FOLDER] [--tier T | --rung NAME] [--mode M] [--size S] [--checks N]
    Run a settled bed undamped and say whether it stays at rest.
bench
    Print the package's speed benchmarks, each ratio measured side by side in one run.
provenance [--data-dir DIR] [--strict]
    List the datasets in the data folder with the commit and software versions they name,
    each read in full against its checksum and checked to be current (``NOT CURRENT: why``
    where it is not); ``--strict`` exits 1 when one was written from a dirty tree or is not
    current.

Options mean the same in every command: ``--tier`` (default quick), ``--data-dir``,
``--workers`` (local processes, default 2), ``--scheduler``, ``--checkpoint`` (wall seconds
between a run's checkpoints, default 300), ``--no-progress``.

Options of every command: ``-v`` (debug records) and ``-q`` (warnings only); log lines go to
stderr with a timestamp.  Datasets go to ``--data-dir`` (default ``$REPLICATION_DATA_DIR``, else
``data/`` of the working directory), figures to ``--fig-dir`` (``$REPLICATION_FIG_DIR``, else
``figures/``).

Exit status: 0 on success, 2 on bad input (one line on stderr naming the field and the fix: a
malformed table, spec, plan or executor option, a missing engine, an output path that cannot
take the file, a dataset of the data folder that is damaged or not current when a report is to
be written, a missing ``--data-dir`` for ``provenance``; a full or read-only filesystem, a name
too long or a symlink loop), 3 when a requested figure could not be
produced, or the claims table could not be built, 4 when a run failed (its error on
stderr, no traceback), 130 on Ctrl-C, 141 (quietly) when stdout is a pipe closed early.  Any
other exception is a bug and shows its traceback.

Every single-valued option may be given once, numbers are plain decimals (``9_81`` is refused),
and an option that does not apply to the rest of the command line is refused, not ignored
(``replication.options``).
"""

from __future__ import annotations

import argparse
import dataclasses
import errno
import importlib
import os
import sys
from pathlib import Path

from rft_model.inputs import number_from_text

from . import __version__, logs
from .context import RunContext
from .current import NotCurrent, check_current
from .datasets import (
    DatasetError,
    OutputError,
    check_links,
    check_output_dir,
    write_text_atomic,
)
from .dem.bounds import MIN_DT_FACTOR
from .dem.runner import SceneFailed
from .dem.specs import STABILITY_SAFETY, SpecError
from .dem.yade_env import YadeMissing
from .excerpt import excerpt
from .executor import ExecutorError
from .files import not_regular, read_regular
from .options import Parser, real, refuse_unless, whole
from .pipeline import STEPS, claims_table, tables_section, write_report
from .planner import PlanError
from .resources import ResourceMissing, default_data_dir, default_fig_dir
from .scaling import ScalingError
from .tables import TablesError, load_tables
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


#: The project's own validation errors: each is one line naming the field, value and fix.
INPUT_ERRORS = (TablesError, SpecError, PlanError, ScalingError, ExecutorError, YadeMissing,
                ResourceMissing, OutputError, OptionError, NotCurrent)


def _parser() -> argparse.ArgumentParser:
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

    def add_run_options(p):
        p.add_argument("--tier", choices=TIERS, default="quick",
                       help="numerical tier of the DEM runs (default: quick)")
        p.add_argument("--tables", type=Path, default=None, help="paper tables YAML")
        p.add_argument("--data-dir", type=Path, default=default_data_dir(),
                       help="datasets and the run cache (default: $REPLICATION_DATA_DIR, else "
                            "./data)")
        p.add_argument("--fig-dir", type=Path, default=default_fig_dir(),
                       help="figures and REPORT.md (default: $REPLICATION_FIG_DIR, else "
                            "./figures)")
        p.add_argument("--workers", type=whole, default=None,
                       help="local worker processes for independent runs (default 2)")
        p.add_argument("--scheduler", default=None,
                       help="Dask scheduler address tcp://HOST:PORT: runs go to its workers, "
                            "which must see --data-dir at the same path (shared filesystem)")

    fig = command("figure", help="produce and draw a figure (4-8) or all of them")
    fig.add_argument("which", choices=[*STEPS, "all"])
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

    def add_data_dir(p):
        p.add_argument("--data-dir", type=Path, default=default_data_dir(),
                       help="datasets and the run cache (default: $REPLICATION_DATA_DIR, else "
                            "./data)")

    def add_executor(p):
        p.add_argument("--workers", type=whole, default=None,
                       help="local worker processes for independent runs (default 2)")
        p.add_argument("--scheduler", default=None,
                       help="Dask scheduler address tcp://HOST:PORT (workers share --data-dir)")
        p.add_argument("--checkpoint", type=real, default=300.0,
                       help=f"wall seconds between a run's checkpoints ({MIN_CHECKPOINT_S:g} to "
                            f"{MAX_CHECKPOINT_S:g}; default 300)")
        p.add_argument("--no-progress", action="store_true", help="no progress bars or lines")

    def add_sweep(p):
        p.add_argument("--tier", choices=TIERS, default="quick")
        p.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
        p.add_argument("--set", dest="knobs", action="append", default=[],
                       metavar="NAME=VALUE",
                       help="a knob other than the tier's, for every pair: e.g. seed=2, "
                            "stiffness=0.1, depth=0.7, hold=0 (beds as built), duration=30, "
                            "pull=0.1 (replication.dem.knobs)")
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
    coll.add_argument("--tier", choices=TIERS, default="quick")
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
    prov.add_argument("--data-dir", type=Path, default=default_data_dir())
    prov.add_argument("--tables", type=Path, default=None,
                      help="paper tables YAML the datasets are checked against")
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


def _context(args, force: bool, executor=None, produce: bool = True) -> RunContext:
    # fail before computing anything: the folders written must take files (DEM runs take hours);
    # report only reads --data-dir, which may then be read-only
    data_dir = _folder(args.data_dir, "--data-dir")
    if produce:
        check_output_dir(data_dir, "--data-dir")
    elif data_dir.exists() and not data_dir.is_dir():  # absent: nothing produced yet
        raise OutputError(f"--data-dir {data_dir}: not a folder; give the folder of the datasets")
    tables = load_tables(args.tables)
    if not produce:  # a report of what is there: refused before anything is written
        check_current(tables, data_dir)
    fig_dir = check_output_dir(_folder(args.fig_dir, "--fig-dir"), "--fig-dir")
    return RunContext(
        tier=args.tier,
        force=force,
        data_dir=data_dir,  # engines run in their own folders: no relative paths
        fig_dir=fig_dir,
        tables=tables,
        executor=executor,
        progress=True,  # bars on a terminal, plain lines in the log otherwise
    )


def _cmd_check_tables(args) -> int:
    from .consistency import report_markdown

    tables = load_tables(args.file)
    print(report_markdown(tables))
    print(f"{tables.path}: valid")
    return 0


def _cmd_figures(args, *, produce: bool) -> int:
    from .executor import make_executor

    ctx = _context(args, force=getattr(args, "force", False), produce=produce)
    executor = make_executor(args.workers, args.scheduler) if produce else None
    ctx = dataclasses.replace(ctx, executor=executor)
    try:
        which = ([k for k, s in STEPS.items() if s.in_all]
                 if getattr(args, "which", "all") == "all" else [args.which])
        sections, missing, failed = [tables_section(ctx)], [], set()

        def attempt(key, action):
            try:
                return action(STEPS[key])
            except DatasetError as exc:
                missing.append(f"figure {key}: {exc}")
                ctx.log(f"figure {key}: {exc}")
            failed.add(key)
            return None

        # every dataset first, then every figure: a figure may read another step's dataset
        # (Figs. 6-8 draw the RFT cross-check's curves)
        if produce:
            for key in which:
                for path in attempt(key, lambda step: step.run_produce(ctx)) or ():
                    ctx.log(f"dataset {path}")
        report = len(which) > 1 or not produce
        claims = _claims_first(ctx, missing, check=produce) if report else []
        for key in which:
            if key not in failed:
                section = attempt(key, lambda step: step.run_plot(ctx))
                if section is not None:
                    sections.append(section)
        if report:
            ctx.log(f"wrote {write_report(ctx, sections, missing, claims)}")
    finally:
        if executor is not None:
            executor.shutdown()
    return EXIT_MISSING if missing else 0


def _claims_first(ctx, missing: list, check: bool) -> list[str]:
    """The claims table, built before any figure is drawn; with ``check``, every dataset of the
    data folder checked to be current first.  A table that cannot be built goes to
    ``missing``, with its reason, and the report says so."""
    if check:
        check_current(ctx.tables, ctx.data_dir)
    lines, problem = claims_table(ctx)
    if problem is not None:
        missing.append(problem)
        ctx.log(problem)
    return lines


#: The largest plan file ``predict --plan`` reads (a plan is about 600 bytes).
MAX_PLAN_BYTES = 2**16
_PLAN_OPTIONS = ("g", "L", "M", "D", "omega", "lab_g")


def _plan(args):
    from .planner import PlanError, plan_from_json, plan_lab_test
    from .scaling import Locomotor

    if getattr(args, "plan", None) is not None:
        beside = [f"--{n.replace('_', '-')}" for n in _PLAN_OPTIONS if getattr(args, n) is not None]
        beside += ["--F-d"] * (args.F_d != 0.0) + ["--fix"] * bool(args.fix)
        if beside:
            raise PlanError(f"--plan {args.plan}: given with {', '.join(beside)}, which it would "
                            "ignore; give either --plan FILE or the target and --fix options")
        try:
            data = read_regular(args.plan, MAX_PLAN_BYTES)
        except OSError as exc:
            raise PlanError(f"--plan {args.plan}: cannot be read ({exc.strerror}); give the file "
                            "`plan --out` wrote") from None
        if len(data) > MAX_PLAN_BYTES:
            raise PlanError(f"--plan {args.plan}: larger than {MAX_PLAN_BYTES} bytes, so not a plan "
                            "written by `plan --out`")
        try:
            return plan_from_json(data.decode("utf-8"))
        except UnicodeDecodeError as exc:
            raise PlanError(f"--plan {args.plan}: not UTF-8 text (byte {exc.start}); give the file "
                            "`plan --out` wrote") from None
        except PlanError as exc:
            raise PlanError(f"--plan {args.plan}: {exc}") from None
    missing = [f"--{n}" for n in ("g", "L", "M", "D", "omega") if getattr(args, n) is None]
    if args.lab_g is None:
        missing.append("--lab-g")
    if missing:
        raise PlanError(f"missing {', '.join(missing)}: give the target and lab gravity, or --plan FILE")
    fixed = []
    for item in args.fix:
        name, sep, value = item.partition("=")
        try:
            fixed.append((name.strip(), number_from_text(value)))
        except ValueError:
            sep = ""
        if not sep:
            raise PlanError(f"--fix {excerpt(item)}: write NAME=VALUE, e.g. --fix L=0.1 (SI units)")
    target = Locomotor(g=args.g, L=args.L, M=args.M, D=args.D, omega=args.omega, F_d=args.F_d)
    return plan_lab_test(target, args.lab_g, fixed)


def _cmd_plan(args) -> int:
    plan = _plan(args)
    print(plan.describe())
    if args.out is not None:
        print(f"wrote {write_text_atomic(args.out, plan.to_json(), make_folder=False)}")
    return 0


def _cmd_predict(args) -> int:
    from .planner import PlanError

    if args.P_lab is None and args.V_lab is None:
        raise PlanError("give the lab's measured --P [W] and/or --V [m/s]")
    plan = _plan(args)
    predicted = plan.predict(args.P_lab, args.V_lab)
    for name, unit, factor, lab in (("P", "W", plan.power_factor, args.P_lab),
                                    ("V", "m/s", plan.velocity_factor, args.V_lab)):
        if name in predicted:
            print(f"target <{name}> = {predicted[name]:.6g} {unit}   "
                  f"(= {factor:.6g} x lab {lab:.6g} {unit})")
    return 0


def _rft_bench_kwargs() -> dict:
    from .runs.table1_rft import table1_inputs

    return {"runs": table1_inputs(load_tables())}  # the 72 runs of Table I themselves


def _cmd_bench(args) -> int:
    benches = (
        ("RFT: the 72 Table I runs, batched against the per-run loop", "rft_model.benchmark",
         _rft_bench_kwargs),
        ("DEM (YADE)", "replication.dem.benchmark", dict),
        ("DEM engines: LAMMPS against YADE on one bed", "replication.dem.engine_bench", dict),
    )
    for title, module_name, kwargs in benches:
        print(f"== {title} ==", flush=True)
        module = importlib.import_module(module_name)
        for line in module.run(**kwargs()):
            print(line, flush=True)
    return 0


def _cmd_provenance(args) -> int:
    from .current import dataset_problems
    from .datasets import provenance_rows

    data_dir = _folder(args.data_dir, "--data-dir")
    odd = [f"{p.name} ({kind})" for p in sorted(data_dir.glob("*.nc"))
           if (kind := not_regular(p)) is not None]
    if odd:  # opening a named pipe would wait for ever
        raise OptionError(f"--data-dir {data_dir}: {', '.join(odd)} not a regular file; remove "
                          "what is not a dataset")
    try:
        rows = provenance_rows(data_dir)
    except OSError as exc:
        raise OptionError(f"--data-dir {exc}; give the folder of the datasets") from None
    problems = dataset_problems(load_tables(args.tables), data_dir)
    rows = [r if r.problem is not None or r.name not in problems
            else dataclasses.replace(r, problem=problems[r.name]) for r in rows]
    for row in rows:
        print(row.line())
    dirty = [r for r in rows if r.dirty]
    bad = [r for r in rows if r.problem is not None]
    print(f"{len(rows)} datasets in {args.data_dir}; {len(dirty)} written from a dirty tree, "
          f"{sum(not r.versions for r in rows)} without software versions, {len(bad)} damaged "
          "or not current")
    return 1 if args.strict and (dirty or bad) else 0


def _checkpoint(args) -> float:
    s = args.checkpoint
    if not (s == s and MIN_CHECKPOINT_S <= s <= MAX_CHECKPOINT_S):
        raise OptionError(f"--checkpoint: must be {MIN_CHECKPOINT_S:g} to {MAX_CHECKPOINT_S:g} "
                          f"wall seconds, got {s!r} (a killed run resumes from its last "
                          "checkpoint)")
    return s


def _sweep(args) -> tuple[dict, dict]:
    """(the knobs of ``--set``, {mode: {size: WheelRunSpec}}) of a launch or status."""
    from .dem.knobs import parse_settings
    from .runs.dem_launch import pair_specs

    try:
        variant = parse_settings(args.knobs)
        return variant, pair_specs(load_tables(), args.tier, args.modes, variant)
    except SpecError:
        raise
    except ValueError as exc:
        raise OptionError(f"--set: {exc}") from None


def _log(msg: str) -> None:
    print(msg, flush=True)


def _ranks(args, specs: dict) -> int:
    """``--ranks``, when it applies to the sweep's engine and lies within its bound."""
    from .dem.bounds import check_ranks

    names = {run.engine for runs in specs.values() for run in runs.values()}
    mpi = all(run.bed.engine.engine.mpi for runs in specs.values() for run in runs.values())
    refuse_unless(args, ("ranks",), mpi, f"applies to LAMMPS runs only, and --tier {args.tier} "
                  f"runs {sorted(names)}; drop --ranks", OptionError)
    try:
        return check_ranks(1 if args.ranks is None else args.ranks,
                           os.cpu_count() if args.scheduler is None else None)
    except ValueError as exc:
        raise OptionError(str(exc)) from None


def _cmd_launch(args) -> int:
    from .executor import check_workers, make_executor
    from .runs import dem_launch

    args.data_dir = _folder(args.data_dir, "--data-dir")  # workers run in their own folders
    checkpoint = _checkpoint(args)
    if args.scheduler is None:
        check_workers(args.workers)
    variant, specs = _sweep(args)
    ranks = _ranks(args, specs)
    check_output_dir(args.data_dir, "--data-dir")
    for line in dem_launch.cost_lines(specs):
        _log(line)
    if args.assemble_only:
        try:
            dem_launch.assemble_only(specs, args.tier, variant, args.data_dir, log=_log)
        except dem_launch.NothingDone as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_MISSING
        return 0
    executor = make_executor(args.workers, args.scheduler)
    try:
        dem_launch.launch(specs, args.tier, variant, args.data_dir, executor, log=_log,
                          progress=not args.no_progress, checkpoint_wall_s=checkpoint,
                          ranks=ranks)
    finally:
        executor.shutdown()
    return 0


def _cmd_status(args) -> int:
    from .runs import dem_launch, xi_ladder

    refuse_unless(args, ("modes", "knobs"), not args.xi_ladder, "the xi ladder's beds and "
                  "plates have no modes or knobs; drop it, or drop --xi-ladder", OptionError)
    if args.xi_ladder:
        for line in xi_ladder.status_lines(load_tables(), args.tier, args.data_dir):
            _log(line)
        return 0
    _, specs = _sweep(args)
    for line in dem_launch.cost_lines(specs):
        _log(line)
    dem_launch.status(specs, args.data_dir.resolve(), _checkpoint(args), log=_log)
    return 0


def _cmd_fidelity(args) -> int:
    from .dem import fidelity
    from .executor import check_workers, make_executor
    from .runs import dem_fidelity

    try:
        rungs = (fidelity.LADDER if args.rungs is None
                 else tuple(fidelity.rung(n) for n in args.rungs))
    except ValueError as exc:
        raise OptionError(f"--{str(exc).replace('rung:', 'rungs:', 1)}") from None
    checkpoint = _checkpoint(args)
    if args.scheduler is None:
        check_workers(args.workers)
    tables = load_tables()
    if args.action == "plan":
        for line in dem_fidelity.plan_lines(tables, rungs):
            _log(line)
        return 0
    data_dir = check_output_dir(args.data_dir.resolve(), "--data-dir")
    if args.action == "assemble":
        dem_fidelity.write_finished(tables, data_dir, log=_log)
        return 0
    for line in dem_fidelity.plan_lines(tables, rungs):
        _log(line)
    executor = make_executor(args.workers, args.scheduler)
    try:
        dem_fidelity.run_rungs(tables, data_dir, rungs, executor=executor, log=_log,
                               progress=not args.no_progress, checkpoint_wall_s=checkpoint)
    finally:
        executor.shutdown()
    return 0


def _cmd_collision_check(args) -> int:
    import math

    from .dem import collision_check as cc

    refuse_unless(args, ("ladder",), all(_ladder_factor_ok(f) for f in args.ladder or ()),
                  f"each DT_FACTOR must be from {MIN_LADDER_FACTOR:g} to the stability limit "
                  f"{MAX_LADDER_FACTOR:.3g}", OptionError)
    if args.ladder:
        rows = cc.ladder(args.tier, args.ladder, args.engine)
        print("| dt_factor | worst |error| over pairs and phases | worst pair |")
        print("|---|---|---|")
        for f in sorted({r["dt_factor"] for r in rows}):
            sel = [r for r in rows if r["dt_factor"] == f]
            w = max(sel, key=lambda r: abs(r["e_relative_error"]))
            print(f"| {f:g} | {100 * abs(w['e_relative_error']):.2f} % | {w['name']} |")
        best = cc.largest_passing(rows)
        print(f"largest dt_factor within 2 %: {best}")
        return 0 if best is not None else 1
    res = cc.check(args.tier, args.engine)
    print(f"tier {args.tier}: dt = {res[0]['dt_s']:.3e} s")
    print("| pair | m_eff [kg] | e measured | e analytic | error | steps per contact |")
    print("|---|---|---|---|---|---|")
    worst = 0.0
    for r in res:
        worst = max(worst, abs(r["e_relative_error"]))
        print(f"| {r['name']} | {r['m_eff_kg']:.4g} | {r['e_measured']:.4f} | "
              f"{r['e_analytic']:.4f} | {100 * r['e_relative_error']:+.2f} % | "
              f"{r['steps_per_contact']:.0f} |")
    print(f"worst |error| = {100 * worst:.2f} % (criterion: 2 %)")
    return 0 if worst <= 0.02 and all(math.isfinite(r["e_measured"]) for r in res) else 1


def _ladder_factor_ok(factor: float) -> bool:
    return MIN_LADDER_FACTOR <= factor <= MAX_LADDER_FACTOR


def _cmd_rest_check(args) -> int:
    from .dem import rest_check

    refuse_unless(args, ("tier", "rung", "mode", "size"), args.bed_folder is None,
                  "names a bed, and BED_FOLDER is given; give one of them", OptionError)
    if not (args.checks >= 1 and 0 < args.dt_scale <= 1
            and args.checks / args.dt_scale <= MAX_REST_CHECKS):
        raise OptionError(f"--checks {args.checks} over --dt-scale {args.dt_scale:g}: must be "
                          f"1 to {MAX_REST_CHECKS} checks of 1000 steps, with --dt-scale in (0, 1]")
    try:
        folder = args.bed_folder or rest_check.bed_folder_of(args.data_dir, args.mode,
                                                             args.size, args.tier, args.rung)
        _log(f"bed {folder}")
        result = rest_check.run(folder, args.checks, newton_damping=args.damping,
                                dt_scale=args.dt_scale)
    except SpecError:
        raise
    except ValueError as exc:
        raise OptionError(str(exc)) from None
    dt = result["spec"]["dt"]
    for r in result["checks"]:
        print(f"{r['steps']:>8} steps ({1e3 * r['steps'] * dt:7.3f} ms): v_max {r['v_max']:.3e} "
              f"m/s, {r['n_fast']:>5} grains above v_tol, {r['n_above_tenth']:>5} above "
              "v_tol / 10")
    print(rest_check.summary(result))
    return 0


#: The longest error line printed; the messages quote excerpts, this is the backstop.
MAX_ERROR_CHARS = 600


def one_line(exc: BaseException) -> str:
    """An error's message on one line of at most :data:`MAX_ERROR_CHARS` characters."""
    text = " ".join(str(exc).split())
    return text if len(text) <= MAX_ERROR_CHARS else text[:MAX_ERROR_CHARS] + " [...]"


#: Errors of the machine or the paths given rather than of this package: a name too long, a
#: full or read-only filesystem, a symlink loop, a denied permission, an output device's error.
ENVIRONMENT_ERRNOS = frozenset({errno.ENAMETOOLONG, errno.ENOSPC, errno.EDQUOT, errno.ELOOP,
                                errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG, errno.EIO,
                                errno.ENOTDIR, errno.ENXIO})


def _quiet_stdout() -> None:
    """Send what is left of stdout to /dev/null, so that Python's flush at exit cannot fail
    again (a closed pipe, a full device) with a traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout is not a file (captured)
        pass


def _environment_line(exc: OSError) -> str:
    """One line for an ``OSError`` of the environment, naming the path when it has one."""
    if exc.filename is None:
        _quiet_stdout()
        return (f"writing the output: {exc.strerror or exc}; send it to a file or terminal that "
                "takes it")
    return f"{exc.filename}: {exc.strerror or exc}; give a path that this machine can write"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Bad input exits 2 with one line on stderr (as do a full or read-only filesystem, a name too
    long, a symlink loop, an output device that fails); Ctrl-C exits 130; a closed pipe on
    stdout (``| head``) ends quietly with 141.
    """
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already on stderr
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    logs.configure(args.verbosity)
    commands = {
        "check-tables": _cmd_check_tables,
        "figure": lambda a: _cmd_figures(a, produce=True),
        "report": lambda a: _cmd_figures(a, produce=False),
        "plan": _cmd_plan, "predict": _cmd_predict, "bench": _cmd_bench,
        "provenance": _cmd_provenance, "launch": _cmd_launch, "status": _cmd_status,
        "fidelity": _cmd_fidelity, "collision-check": _cmd_collision_check,
        "rest-check": _cmd_rest_check,
    }
    try:
        status = commands[args.command](args)
        sys.stdout.flush()
        return status
    except INPUT_ERRORS as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SceneFailed as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("interrupted: nothing half-written was left; rerun the command to go on",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        if exc.errno not in ENVIRONMENT_ERRNOS:
            raise
        print(f"error: {one_line(_environment_line(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
