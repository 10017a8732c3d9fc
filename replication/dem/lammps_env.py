"""Find the LAMMPS the DEM scenes run with: Debian's ``lammps`` and its Python module.

The LAMMPS scenes (``lammps_scripts/``) run in a Python that imports ``lammps`` (Debian
``python3-lammps``, which needs ``liblammps-dev`` for its ``liblammps.so``), under ``mpirun``
(Debian ``openmpi-bin``, with ``python3-mpi4py``) for more than one rank.  Nothing here installs
anything: nox and CI do.
"""
from __future__ import annotations

import functools
import os
import shutil
import subprocess

#: Debian packages of the LAMMPS engine.
PACKAGES = ("lammps", "python3-lammps", "liblammps-dev", "openmpi-bin", "python3-mpi4py")
INSTALL_COMMAND = "sudo apt-get update && sudo apt-get install -y " + " ".join(PACKAGES)
#: The Python that runs the scenes (Debian's, where ``python3-lammps`` installs the module);
#: ``LAMMPS_PYTHON`` overrides it.
DEFAULT_PYTHON = "/usr/bin/python3"


class LammpsMissing(RuntimeError):
    """LAMMPS or its Python module is not installed; the message names the command."""


@functools.cache
def _probe(python: str) -> str | None:
    """The LAMMPS release ``python`` imports (e.g. ``"20210929"``), or None."""
    code = ("import lammps; l = lammps.lammps(cmdargs=['-screen', 'none', '-log', 'none']); "
            "print(l.version()); l.close()")
    try:
        out = subprocess.run([python, "-c", code], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return None
    lines = out.stdout.split()
    return lines[-1] if out.returncode == 0 and lines else None


def find_lammps() -> tuple[str, str]:
    """(the Python that runs LAMMPS scenes, the LAMMPS release it imports).

    Raises
    ------
    LammpsMissing
        With the one command that installs it.
    """
    python = os.environ.get("LAMMPS_PYTHON", DEFAULT_PYTHON)
    version = _probe(python) if shutil.which(python) or os.path.isfile(python) else None
    if version is None:
        raise LammpsMissing(f"lammps: {python} cannot import the LAMMPS Python module; "
                            f"install it with: {INSTALL_COMMAND}")
    return python, version


def mpirun() -> list[str]:
    """The ``mpirun`` prefix of a run on several ranks (root needs OpenMPI's consent)."""
    exe = shutil.which("mpirun")
    if exe is None:
        raise LammpsMissing(f"mpirun: not found; install it with: {INSTALL_COMMAND}")
    root = ["--allow-run-as-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else []
    return [exe, *root, "--bind-to", "none"]
