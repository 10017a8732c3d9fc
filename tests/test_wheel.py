"""The package works from a non-editable wheel, run outside the checkout.

Builds the wheel from a copy of the sources (``pip wheel --no-build-isolation``: no download),
installs it without dependencies into a fresh venv whose only other packages are this
interpreter's (numpy, xarray, ...), and runs, from an empty folder: ``replication --version``,
``replication check-tables`` (the shipped tables), the engine scripts' lookup, one small RFT
run, and ``replication report`` (its output goes to the working directory, never into
site-packages).  Skipped at once when pip or setuptools is missing (``pip install -e '.[test]'``
brings setuptools); a build or install that fails is a failure.
"""

import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

import pytest

pytestmark = pytest.mark.wheel

REPO = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE", "CITATION.cff",
           "paper_tables.yaml", "replication", "rft_model", "docs/studies")


def _copy_sources(target: Path) -> Path:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "_shipped")
    target.mkdir(parents=True)
    for name in [*SOURCES, *(p.name for p in REPO.glob("*_scripts") if p.is_dir())]:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, target / name, ignore=ignore)
        else:
            shutil.copy2(source, target / name)
    return target


def _release(version: str) -> tuple[int, ...]:
    return tuple(int(part) for part in version.split(".")[:2] if part.isdigit())


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    for module in ("pip", "setuptools"):
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not installed here: cannot build the wheel")
    setuptools = metadata.version("setuptools")  # not imported here: it patches distutils
    if _release(setuptools) < (70, 1) and importlib.util.find_spec("wheel") is None:
        pytest.skip(f"setuptools {setuptools} builds wheels only with the `wheel` package; "
                    "pip install 'setuptools>=70.1'")
    tmp = tmp_path_factory.mktemp("wheel")
    src = _copy_sources(tmp / "src")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "--no-index", "-q", "-w", str(tmp / "dist"), str(src)],
                   check=True, capture_output=True, text=True, timeout=600)
    (wheel,) = (tmp / "dist").glob("granular_scaling_replication-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120)
    python = venv / "bin" / "python"
    site = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          check=True, capture_output=True, text=True).stdout.strip()
    # the dependencies come from this interpreter's site-packages (not its .pth files, so an
    # editable install of the checkout there stays out of sight)
    deps = dict.fromkeys([sysconfig.get_path("purelib"), sysconfig.get_path("platlib")])
    Path(site, "_deps.pth").write_text("\n".join(deps) + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q",
                    "--no-deps", "--no-index", str(wheel)],
                   check=True, capture_output=True, text=True, timeout=600)
    work = tmp / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "REPLICATION_DATA_DIR", "REPLICATION_FIG_DIR")}
    return venv, Path(site), work, env


def _run(installed, program, *argv, ok=(0,)):
    """Run ``program`` of the venv (``python``, ``replication``) from the empty folder."""
    venv, _, work, env = installed
    cmd = [str(venv / "bin" / program), *argv]
    done = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode in ok, f"{cmd}: exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    return done


def test_the_wheel_holds_the_tables_and_scripts_and_runs_from_site_packages(installed):
    venv, site, work, _ = installed
    where = _run(installed, "python", "-c",
                 "import replication, rft_model\n"
                 "from replication import resources\n"
                 "from replication.dem import engines\n"
                 "print(replication.__file__, rft_model.__file__, resources.tables_path(),\n"
                 "      engines.YADE.scripts, resources.shipped_file('docs/studies/seeds.md'),\n"
                 "      resources.default_data_dir(), resources.checkout())")
    package, rft, tables, scripts, notes, data, checkout = where.stdout.split()
    for path in (package, rft, tables, scripts, notes):
        assert Path(path).is_relative_to(site), path
    assert (Path(scripts) / "bar_wheel.py").is_file()
    assert Path(data) == work / "data" and checkout == "None"
    assert _run(installed, "replication", "--version").stdout.split() == [
        "replication", _version()]


def _version():
    sys.path.insert(0, str(REPO))
    try:
        from rft_model import __version__
    finally:
        sys.path.pop(0)
    return __version__


def test_check_tables_runs_outside_the_checkout(installed):
    _, site, _, _ = installed
    out = _run(installed, "replication", "check-tables").stdout
    assert out.rstrip().endswith(": valid")
    assert Path(out.rstrip().splitlines()[-1].rsplit(":", 1)[0]).is_relative_to(site)


def test_an_rft_run_and_the_report_write_into_the_working_directory(installed):
    _, site, work, _ = installed
    run = _run(installed, "python", "-m", "rft_model", "simulate", "--shape", "cylinder",
               "--L", "0.1125", "--D", "0.14", "--mass", "29.3", "--gravity", "1.31",
               "--omega", "0.2443", "--periods", "2", "--discard-periods", "1",
               "--steps-per-period", "40", "--out", "run.nc")
    assert "<P~> =" in run.stdout and (work / "run.nc").is_file()
    report = _run(installed, "replication", "report", ok=(0, 3))  # no datasets here: exit 3
    assert (work / "figures" / "REPORT.md").is_file(), report.stderr
    assert not list(site.rglob("REPORT.md")) and not (site / "data").exists()
