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

import dataclasses
import errno
import os
import sys

from rft_model.inputs import number_from_text

from . import cli_dem, logs
from .cli_parser import (  # noqa: F401 - the exit statuses, named by tests
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_MISSING,
    OptionError,
    _folder,
    build_parser,
)
from .cli_parser import build_parser as _parser  # noqa: F401 - named by tests
from .context import RunContext
from .current import NotCurrent, check_current
from .datasets import (
    DatasetError,
    OutputError,
    check_output_dir,
    write_text_atomic,
)
from .dem.runner import SceneFailed
from .dem.specs import SpecError
from .dem.tiers import check_engines
from .dem.yade_env import YadeMissing
from .excerpt import excerpt
from .executor import ExecutorError
from .files import not_regular, read_regular
from .planner import PlanError
from .resources import ResourceMissing
from .scaling import ScalingError
from .tables import PaperTables, TablesError, load_tables

#: The project's own validation errors: each is one line naming the field, value and fix.
INPUT_ERRORS = (TablesError, SpecError, PlanError, ScalingError, ExecutorError, YadeMissing,
                ResourceMissing, OutputError, OptionError, NotCurrent)


def _load_tables(path) -> PaperTables:
    """The tables at ``path`` (``None``: the shipped ones), validated, and every tier's
    options checked by its engine (``replication.dem.tiers.check_engines``)."""
    tables = load_tables(path)
    check_engines(tables)
    return tables


def _context(args, force: bool, executor=None, produce: bool = True) -> RunContext:
    # fail before computing anything: the folders written must take files (DEM runs take hours);
    # report only reads --data-dir, which may then be read-only
    data_dir = _folder(args.data_dir, "--data-dir")
    if produce:
        check_output_dir(data_dir, "--data-dir")
    elif data_dir.exists() and not data_dir.is_dir():  # absent: nothing produced yet
        raise OutputError(f"--data-dir {data_dir}: not a folder; give the folder of the datasets")
    tables = _load_tables(args.tables)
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
    from .tables.consistency import report_markdown

    tables = _load_tables(args.file)
    print(report_markdown(tables))
    print(f"{tables.path}: valid")
    return 0


def _cmd_figures(args, *, produce: bool) -> int:
    from .executor import make_executor
    from .pipeline import STEPS, tables_section, write_report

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
    from .pipeline import claims_table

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
    from rft_model import benchmark as rft_benchmark

    from .dem import benchmark, engine_bench

    benches = (
        ("RFT: the 72 Table I runs, batched against the per-run loop", rft_benchmark,
         _rft_bench_kwargs),
        ("DEM (YADE)", benchmark, dict),
        ("DEM engines: LAMMPS against YADE on one bed", engine_bench, dict),
    )
    for title, module, kwargs in benches:
        print(f"== {title} ==", flush=True)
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
    problems = dataset_problems(_load_tables(args.tables), data_dir)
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
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already on stderr
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    logs.configure(args.verbosity)
    commands = {
        "check-tables": _cmd_check_tables,
        "figure": lambda a: _cmd_figures(a, produce=True),
        "report": lambda a: _cmd_figures(a, produce=False),
        "plan": _cmd_plan, "predict": _cmd_predict, "bench": _cmd_bench,
        "provenance": _cmd_provenance, "launch": cli_dem.cmd_launch, "status": cli_dem.cmd_status,
        "fidelity": cli_dem.cmd_fidelity, "collision-check": cli_dem.cmd_collision_check,
        "rest-check": cli_dem.cmd_rest_check,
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
