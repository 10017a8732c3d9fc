"""nox sessions of the replication package.

    nox -s figures            # every figure, dataset and figures/REPORT.md (quick tier)
    nox -s figures -- --scheduler tcp://HOST:8786 --data-dir /shared/data   # on a Dask cluster
    nox -s tests              # replication checks and unit tests (DEM at the smoke tier)
    nox -s fig4 ... fig8      # one figure; extra arguments go to `python -m replication figure`
    nox -s bench              # speed benchmarks, ratios measured side by side
    nox -s lint               # ruff

Sessions that run DEM need the `yade` executable (Debian package `yade`): when it is missing and
this user is root (or has sudo) on a machine with apt-get, the session installs it and says so;
otherwise it stops with the exact command to run.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import nox

nox.options.reuse_existing_virtualenvs = True
nox.options.sessions = ["tests"]

HERE = Path(__file__).resolve().parent


def _yade_env():
    """``replication/dem/yade_env.py`` (stdlib only), loaded without installing the package."""
    spec = importlib.util.spec_from_file_location("yade_env", HERE / "replication/dem/yade_env.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _ensure_yade(session: nox.Session) -> None:
    """Make sure the `yade` executable exists, installing Debian's package if we can."""
    yade_env = _yade_env()
    try:
        session.log(f"YADE: {yade_env.find_yade(log=session.log)}")
    except yade_env.YadeMissing as exc:
        session.error(str(exc))


def _install(session: nox.Session, *extras: str) -> None:
    spec = f".[{','.join(extras)}]" if extras else "."
    session.install("-e", spec)


@nox.session
def tests(session: nox.Session) -> None:
    """Unit tests and the replication checks (pytest); DEM tests run at the smoke tier."""
    _ensure_yade(session)
    _install(session, "test")
    session.run("python", "-m", "pytest", *(session.posargs or ["-q"]))


@nox.session
def figures(session: nox.Session) -> None:
    """Regenerate every figure, its datasets and figures/REPORT.md.

    Arguments after ``--`` go to ``python -m replication figure all``, e.g. ``--tier paper``,
    ``--force``, ``--scheduler tcp://HOST:PORT`` (see README, "Running on a cluster").
    """
    _ensure_yade(session)
    _install(session)
    session.run("python", "-m", "replication", "figure", "all", *session.posargs)


def _figure_session(number: str, needs_yade: bool):
    def run(session: nox.Session) -> None:
        if needs_yade:
            _ensure_yade(session)
        _install(session)
        session.run("python", "-m", "replication", "figure", number, *session.posargs)

    run.__doc__ = f"Produce and draw Fig. {number} only."
    return run


for _number, _needs_yade in (("4", False), ("5", False), ("6", True), ("7", True), ("8", True)):
    nox.session(name=f"fig{_number}")(_figure_session(_number, _needs_yade))


@nox.session
def dem(session: nox.Session) -> None:
    """The three DEM pairs (Figs. 6-8) only; pass e.g. `-- --tier paper`."""
    _ensure_yade(session)
    _install(session)
    for number in ("6", "7", "8"):
        session.run("python", "-m", "replication", "figure", number, *session.posargs)


@nox.session
def bench(session: nox.Session) -> None:
    """Speed benchmarks: every speed-up is a ratio measured side by side in this run."""
    _ensure_yade(session)
    _install(session)
    session.run("python", "-m", "replication", "bench", *session.posargs)


@nox.session
def lint(session: nox.Session) -> None:
    """ruff over the package, the YADE scripts and the tests."""
    session.install("ruff")
    session.run("ruff", "check", "replication", "rft_model", "yade_scripts", "tests", "noxfile.py")
