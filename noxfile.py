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
import os
import shutil
import subprocess
from pathlib import Path

import nox

nox.options.reuse_existing_virtualenvs = True
nox.options.sessions = ["tests"]

HERE = Path(__file__).resolve().parent


def _stdlib_module(name: str):
    """``replication/dem/<name>.py`` (stdlib only), loaded without installing the package."""
    spec = importlib.util.spec_from_file_location(name, HERE / f"replication/dem/{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _apt_install(session: nox.Session, packages, missing: str) -> bool:
    """Install Debian ``packages`` when this user is root (or has sudo) and apt-get exists."""
    apt = shutil.which("apt-get")
    if apt is None:
        return False
    if os.geteuid() == 0:
        prefix = []
    elif shutil.which("sudo") and subprocess.run(["sudo", "-n", "true"],
                                                 capture_output=True).returncode == 0:
        prefix = ["sudo", "-n"]
    else:
        return False
    session.log(f"{missing} is missing: installing Debian's {' '.join(packages)}")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run([*prefix, apt, "update", "-qq"], check=True, env=env)
    subprocess.run([*prefix, apt, "install", "-y", "-qq", *packages], check=True, env=env)
    return True


def _ensure_engines(session: nox.Session, *, lammps: bool = True) -> None:
    """Make sure YADE (and LAMMPS with its Python module) exist, installing Debian's packages
    if we can; otherwise stop with the one command that does."""
    yade_env = _stdlib_module("yade_env")
    try:
        session.log(f"YADE: {yade_env.find_yade()}")
    except yade_env.YadeMissing as exc:
        if not _apt_install(session, ["yade"], "YADE"):
            session.error(str(exc))
    if not lammps:
        return
    lammps_env = _stdlib_module("lammps_env")
    try:
        python, version = lammps_env.find_lammps()
    except lammps_env.LammpsMissing as exc:
        if not _apt_install(session, lammps_env.PACKAGES, "LAMMPS"):
            session.error(str(exc))
        lammps_env._probe.cache_clear()
        python, version = lammps_env.find_lammps()
    session.log(f"LAMMPS {version}: {python}")


def _install(session: nox.Session, *extras: str) -> None:
    """The package (editable) with ``extras``, at the versions of ``constraints.txt``."""
    spec = f".[{','.join(extras)}]" if extras else "."
    session.install("-c", str(HERE / "constraints.txt"), "-e", spec)


#: pyproject.toml's dependency floors, installed exactly by ``nox -s minimum``.
MINIMUM = ["numpy==2.0.0", "xarray==2024.6.0", "netCDF4==1.7.1", "matplotlib==3.9.0",
           "pyyaml==6.0", "scipy==1.13.0", "tqdm==4.60.0"]


@nox.session
def tests(session: nox.Session) -> None:
    """Unit tests and the replication checks (pytest); DEM tests run at the smoke tier."""
    _ensure_engines(session)
    _install(session, "test", "cluster")
    session.run("python", "-m", "pytest", *(session.posargs or ["-q"]))


@nox.session
def figures(session: nox.Session) -> None:
    """Regenerate every figure, its datasets and figures/REPORT.md.

    Arguments after ``--`` go to ``python -m replication figure all``, e.g. ``--tier paper``,
    ``--force``, ``--scheduler tcp://HOST:PORT`` (see README, "Running on a cluster").
    """
    _ensure_engines(session)
    _install(session)
    session.run("python", "-m", "replication", "figure", "all", *session.posargs)


def _figure_session(number: str, needs_yade: bool):
    def run(session: nox.Session) -> None:
        if needs_yade:
            _ensure_engines(session)
        _install(session)
        session.run("python", "-m", "replication", "figure", number, *session.posargs)

    run.__doc__ = f"Produce and draw Fig. {number} only."
    return run


for _number, _needs_yade in (("4", False), ("5", False), ("6", True), ("7", True), ("8", True)):
    nox.session(name=f"fig{_number}")(_figure_session(_number, _needs_yade))


@nox.session
def dem(session: nox.Session) -> None:
    """The three DEM pairs (Figs. 6-8) only; pass e.g. `-- --tier paper`."""
    _ensure_engines(session)
    _install(session)
    for number in ("6", "7", "8"):
        session.run("python", "-m", "replication", "figure", number, *session.posargs)


@nox.session
def bench(session: nox.Session) -> None:
    """Speed benchmarks: every speed-up is a ratio measured side by side in this run."""
    _ensure_engines(session)
    _install(session)
    session.run("python", "-m", "replication", "bench", *session.posargs)


@nox.session
def minimum(session: nox.Session) -> None:
    """Unit tests at the declared minimum versions (no DEM engine, no wheel build)."""
    session.install(*MINIMUM, "pytest>=7", "cf-xarray>=0.9", "pint>=0.24")
    session.install("--no-deps", "-e", ".")
    session.run("python", "-m", "pytest", "-q", "-m", "not yade and not lammps and not wheel",
                *session.posargs)


@nox.session(python=False)
def archive(session: nox.Session) -> None:
    """A tarball for an archive (e.g. Zenodo): the commit's tree with its datasets and figures;
    ``-- --with-cache`` adds ``data/cache`` (raw runs and beds, large) as a second tarball."""
    dist = HERE / "dist"
    dist.mkdir(exist_ok=True)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, check=True,
                          capture_output=True, text=True).stdout.strip()
    out = dist / f"granular-scaling-replication-{head}.tar.gz"
    session.run("git", "archive", "--format=tar.gz", f"--prefix=replication-{head}/",
                "-o", str(out), "HEAD", external=True)
    session.log(f"wrote {out}")
    if "--with-cache" in session.posargs and (HERE / "data" / "cache").is_dir():
        cache = dist / f"granular-scaling-replication-{head}-cache.tar.gz"
        session.run("tar", "-czf", str(cache), "-C", str(HERE / "data"), "cache", external=True)
        session.log(f"wrote {cache}")


@nox.session
def lint(session: nox.Session) -> None:
    """ruff over the package, the YADE scripts and the tests."""
    session.install("ruff")
    session.run("ruff", "check", "replication", "rft_model", "yade_scripts", "lammps_scripts",
                "tests", "noxfile.py")
