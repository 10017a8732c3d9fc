"""Find YADE (Debian's ``yade``); a missing YADE is one line naming the command that installs it.

The DEM scenes need YADE 2023.02a or later (Debian package ``yade``).
"""
from __future__ import annotations

import functools
import shutil
import subprocess

INSTALL_COMMAND = "sudo apt-get update && sudo apt-get install -y yade"


class YadeMissing(RuntimeError):
    """YADE is not installed and cannot be installed from here."""


def find_yade(log=None) -> str:
    """Path of the ``yade`` executable (nothing is installed here: nox and CI do that).

    Raises
    ------
    YadeMissing
        With the exact command to run, when YADE is absent.
    """
    exe = shutil.which("yade")
    if exe:
        return exe
    raise YadeMissing(f"yade: not found on PATH; install it with: {INSTALL_COMMAND}")


@functools.cache
def yade_version(exe: str) -> str:
    """``YADE <version>`` as reported by ``yade --version``."""
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=120)
    for line in out.stdout.splitlines():
        if line.lower().startswith("yade version"):
            return "YADE " + line.split(":", 1)[1].strip()
    return "YADE (version unknown)"
