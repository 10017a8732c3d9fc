"""Command line: ``python -m rft_model simulate ... --out run.nc`` runs one wheel.

Example (Pair C big wheel of Table I, SI units)::

    python -m rft_model simulate --shape lug --L 0.1125 --D 0.14 --mass 29.3 --gravity 1.31 \\
        --omega 0.2443 --xi 2.02e6 --periods 6 --out run.nc

Prints the steady means; writes the time series as netCDF. Exit status 2 on bad input (one
line naming the field and the fix).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import warnings
from pathlib import Path

from . import Wheel, simulate
from .inputs import number_from_text


def _typed(integer: bool):
    """An argparse ``type``: a plain decimal number (``9_81`` is refused, not read as 981)."""
    def parse(text: str):
        try:
            return number_from_text(text, integer=integer)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    return parse


_REAL, _WHOLE = _typed(False), _typed(True)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m rft_model", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="run one driven wheel and write its time series")
    s.add_argument("--shape", choices=("cylinder", "lug", "bar"), required=True)
    s.add_argument("--L", type=_REAL, required=True, help="characteristic length [m]")
    s.add_argument("--D", type=_REAL, required=True, help="width [m]")
    s.add_argument("--mass", type=_REAL, required=True, help="hub mass [kg]")
    s.add_argument("--gravity", type=_REAL, required=True, help="gravity [m/s^2]")
    s.add_argument("--omega", type=_REAL, required=True, help="spin rate [rad/s]")
    s.add_argument("--xi", type=_REAL, default=2.02e6, help="RFT constant [N/m^3]")
    s.add_argument("--periods", type=_WHOLE, default=6, help="periods of the shape")
    s.add_argument("--discard-periods", type=_WHOLE, default=None)
    s.add_argument("--drawbar", type=_REAL, default=0.0, help="backward force F_d [N]")
    s.add_argument("--steps-per-period", type=_WHOLE, default=None)
    s.add_argument("--bend", choices=("leading", "trailing"), default=None,
                   help="lug elbow bend direction (a lug wheel only; default leading)")
    s.add_argument("--out", required=True, help="netCDF file to write")
    return p


def _out_problem(out: Path) -> str | None:
    """Why ``out`` cannot take the netCDF file, or ``None`` (checked before the run)."""
    if out.exists() and not out.is_file():
        return f"--out {out}: is not a regular file; name a .nc file"
    if not out.parent.is_dir():
        return f"--out {out}: its folder {out.parent} does not exist; create it first"
    if not os.access(out.parent, os.W_OK):
        return f"--out {out}: its folder {out.parent} is not writable; name another"
    return None


def _write(ds, out: Path) -> None:
    """Write ``ds`` to ``out`` through a temporary file beside it, so a failed write leaves
    ``out`` as it was."""
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    out_path = Path(args.out)
    problem = _out_problem(out_path)
    if args.bend is not None and args.shape != "lug":
        problem = (f"--bend {args.bend!r}: applies to a lug wheel only, and --shape is "
                   f"{args.shape}; drop --bend")
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    try:
        extra = {"bend": args.bend or "leading"} if args.shape == "lug" else {}
        wheel = getattr(Wheel, args.shape)(L=args.L, D=args.D, **extra)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ds = simulate(wheel, mass=args.mass, gravity=args.gravity, omega=args.omega,
                          xi=args.xi, periods=args.periods, drawbar=args.drawbar,
                          discard_periods=args.discard_periods,
                          steps_per_period=args.steps_per_period)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    out = ds.copy()
    out.attrs = {k: (str(v) if isinstance(v, bool) else v) for k, v in ds.attrs.items()}
    _write(out, out_path)
    a = ds.attrs
    print(f"<P> = {a['P_mean']:.6g} W, <V> = {a['V_mean']:.6g} m/s, "
          f"<P~> = {a['P_tilde_mean']:.6g}, <V~> = {a['V_tilde_mean']:.6g} "
          f"(rho~ = {a['rho_tilde']:.4g}, g~ = {a['g_tilde']:.4g}); wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
