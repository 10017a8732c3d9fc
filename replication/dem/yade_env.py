"""Find YADE; install Debian's ``yade`` when it is missing and root or sudo and apt-get exist.

The DEM scenes need YADE 2023.02a or later (Debian package ``yade``).
"""
from __future__ import annotations

import os
import shutil
import subprocess

INSTALL_COMMAND = "sudo apt-get update && sudo apt-get install -y yade"


class YadeMissing(RuntimeError):
    """YADE is not installed and cannot be installed from here."""


def find_yade(install: bool = True, log=print) -> str:
    """Path of the ``yade`` executable.

    Parameters
    ----------
    install : bool
        When YADE is missing and root or passwordless sudo plus apt-get are available, install
        Debian's ``yade`` package (and say so through ``log``).

    Raises
    ------
    YadeMissing
        With the exact command to run, when YADE is absent and cannot be installed.
    """
    exe = shutil.which("yade")
    if exe:
        return exe
    apt = shutil.which("apt-get")
    if install and apt:
        if os.geteuid() == 0:
            prefix = []
        elif shutil.which("sudo") and subprocess.run(["sudo", "-n", "true"],
                                                     capture_output=True).returncode == 0:
            prefix = ["sudo", "-n"]
        else:
            prefix = None
        if prefix is not None:
            log("YADE is missing: installing Debian's yade package (apt-get install -y yade)")
            env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
            subprocess.run(prefix + [apt, "update"], check=True, env=env)
            subprocess.run(prefix + [apt, "install", "-y", "yade"], check=True, env=env)
            exe = shutil.which("yade")
            if exe:
                return exe
    raise YadeMissing(f"yade: not found on PATH; install it with: {INSTALL_COMMAND}")


def yade_version(exe: str) -> str:
    """``YADE <version>`` as reported by ``yade --version``."""
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=120)
    for line in out.stdout.splitlines():
        if line.lower().startswith("yade version"):
            return "YADE " + line.split(":", 1)[1].strip()
    return "YADE (version unknown)"
