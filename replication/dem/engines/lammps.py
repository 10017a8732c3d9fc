"""LAMMPS (Debian's ``lammps`` with its Python module): the paper's engine, ``lammps_scripts/``.

A scene runs as ``[mpirun -np N] python3 SCRIPT INPUT.json OUT_DIR`` in a Python that imports
``lammps``.  Its beds are engine-neutral ``bed.npz`` files, settled at their own contacts and
held at rest in the same scene (``build_bed.py``).
"""
from __future__ import annotations

from pathlib import Path

from .. import lammps_env
from .base import Engine

_L = "lammps_scripts/"
_BED = (_L + "lmp_common.py", _L + "build_bed.py")


class Lammps(Engine):
    """LAMMPS: its Python found by ``lammps_env``, optionally on several MPI ranks."""

    def find(self, log=None) -> tuple[str, str]:
        return lammps_env.find_lammps()

    def command(self, exe, script, input_path, folder, ranks=1):
        prefix = [*lammps_env.mpirun(), "-np", str(ranks)] if ranks > 1 else []
        return [*prefix, exe, str(self.script(script)), str(input_path), str(folder)]

    def errors(self, folder: Path) -> list[str]:
        """The last ERROR lines of the scene's ``lammps.log`` (this build stops the process on
        an error instead of raising, so the reason is only there)."""
        try:
            lines = (Path(folder) / "lammps.log").read_text(errors="replace").splitlines()
        except OSError:
            return []
        return [line for line in lines if line.startswith("ERROR")][-3:]


LAMMPS = Lammps(name="lammps", label="LAMMPS", folder="lammps_scripts",
                kinds={"lammps_beds": _BED,
                       "lammps_runs": _BED + (_L + "bar_wheel.py",),
                       "lammps_xi": _BED + (_L + "xi_plate.py",),
                       # another test's bed rescaled into a twin's units, and a run on it
                       "lammps_scaled_beds": _BED + (_L + "scale_bed.py",),
                       "lammps_scaled_runs": _BED + (_L + "scale_bed.py", _L + "bar_wheel.py")},
                default_release=None, throughput=5.0e6, mpi=True)
