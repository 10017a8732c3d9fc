"""The DEM engines behind one seam: one object per engine (:class:`~.base.Engine`).

``ENGINES`` names them; :func:`engine` gives one by name and :func:`owner` the one that runs a
scene kind.  A new engine is one module here (an :class:`~.base.Engine` with its scene kinds,
command and release check) and one scripts folder; the rest of the package asks it, never its
name.  The scripts write the result schema of :mod:`.schema` and apply the law the host sends
(``replication.dem.specs.ContactSpec.law``).
"""
from __future__ import annotations

from .base import Engine
from .lammps import LAMMPS
from .yade import YADE

#: Every engine, by name.
ENGINES: dict[str, Engine] = {e.name: e for e in (YADE, LAMMPS)}
#: The engine a spec runs on when it names none (logs name the others).
DEFAULT = YADE


def engine(name: str) -> Engine:
    """The engine called ``name``; an unknown name is one line listing the known ones."""
    try:
        return ENGINES[name]
    except KeyError:
        raise ValueError(f"engine.name: {name!r} is not one of {sorted(ENGINES)}") from None


def owner(kind: str) -> Engine:
    """The engine that runs scenes of ``kind``."""
    for e in ENGINES.values():
        if kind in e.kinds:
            return e
    known = sorted(k for e in ENGINES.values() for k in e.kinds)
    raise ValueError(f"kind: {kind!r} is not one of {known}")


def source(run) -> str:
    """A DEM dataset's ``source``: the engine, release and script of a ``WheelRunSpec``
    (LAMMPS's release is the spec's, which the runner insists on; YADE's the installed one's)."""
    return engine(run.engine).source(run.script, run.bed.engine.version)


def scene_kinds() -> dict[str, tuple[str, ...]]:
    """Every scene kind of every engine, with the files that key it."""
    return {k: files for e in ENGINES.values() for k, files in e.kinds.items()}


__all__ = ["DEFAULT", "ENGINES", "LAMMPS", "YADE", "Engine", "engine", "owner", "scene_kinds", "source"]
