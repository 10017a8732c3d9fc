"""What a dataset says about the DEM engine that made it (its ``source`` attribute)."""
from __future__ import annotations

from .specs import ENGINES
from .yade_env import find_yade, yade_version


def source(run, log=None) -> str:
    """``"<engine> <release> via <scripts folder>/<script>"`` of a ``WheelRunSpec``: LAMMPS's
    release is the spec's (the runner runs no other), YADE's the installed one's."""
    where = f"{ENGINES[run.engine]}/{run.script}"
    if run.engine == "lammps":
        return f"LAMMPS {run.bed.engine.version} via {where}"
    return f"{yade_version(find_yade(log=log))} via {where}"
