"""The command line's DEM commands: launch, status, fidelity, collision-check and
rest-check (``replication.cli`` dispatches to them)."""

from __future__ import annotations

import os
import sys

from .cli_parser import (
    EXIT_MISSING,
    MAX_CHECKPOINT_S,
    MAX_LADDER_FACTOR,
    MAX_REST_CHECKS,
    MIN_CHECKPOINT_S,
    MIN_LADDER_FACTOR,
    OptionError,
    _folder,
)
from .context import RunContext
from .datasets import (
    check_output_dir,
)
from .dem.specs import SpecError
from .options import refuse_unless
from .resources import default_fig_dir
from .tables import load_tables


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


def cmd_launch(args) -> int:
    from .dem.variants import Variant
    from .executor import check_workers, make_executor
    from .runs import dem_launch, dem_pairs

    args.data_dir = _folder(args.data_dir, "--data-dir")  # workers run in their own folders
    checkpoint = _checkpoint(args)
    if args.scheduler is None:
        check_workers(args.workers)
    variant, specs = _sweep(args)
    ranks = _ranks(args, specs)
    check_output_dir(args.data_dir, "--data-dir")
    for line in dem_launch.cost_lines(specs, args.data_dir):
        _log(line)
    if args.assemble_only:
        try:
            dem_launch.assemble_only(specs, args.tier, variant, args.data_dir, log=_log)
        except dem_launch.NothingDone as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_MISSING
        return 0
    executor = make_executor(args.workers, args.scheduler)
    ctx = RunContext(tier=args.tier, force=False, data_dir=args.data_dir,
                     fig_dir=default_fig_dir(), tables=load_tables(), executor=executor,
                     log=_log, progress=not args.no_progress)
    try:
        dem_pairs.produce_variants(ctx, [Variant.of(m, **variant) for m in specs],
                                   checkpoint_wall_s=checkpoint, ranks=ranks)
    finally:
        executor.shutdown()
    return 0


def cmd_status(args) -> int:
    from .runs import dem_launch, xi_ladder

    refuse_unless(args, ("modes", "knobs"), not args.xi_ladder, "the xi ladder's beds and "
                  "plates have no modes or knobs; drop it, or drop --xi-ladder", OptionError)
    if args.xi_ladder:
        for line in xi_ladder.status_lines(load_tables(), args.tier, args.data_dir):
            _log(line)
        return 0
    _, specs = _sweep(args)
    for line in dem_launch.cost_lines(specs, args.data_dir):
        _log(line)
    dem_launch.status(specs, args.data_dir.resolve(), _checkpoint(args), log=_log)
    return 0


def cmd_fidelity(args) -> int:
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


def cmd_collision_check(args) -> int:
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


def cmd_rest_check(args) -> int:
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
