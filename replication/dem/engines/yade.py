"""YADE (Debian's ``yade``): the package's first engine, its scenes in ``yade_scripts/``.

A scene runs as ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR``: no GUI, one thread, exiting when
done.  Its beds are saved YADE scenes (``bed.yade.gz``), settled at their own contacts, or
stiffened from softer ones, or held at rest, or read from a LAMMPS bed (``import_bed.py``).
"""
from __future__ import annotations

from ..yade_env import find_yade, yade_version
from .base import Engine

_Y = "yade_scripts/"
#: What made each kind of YADE bed: settled from a fill, or stiffened from a soft bed.
_SETTLED = {"beds": (_Y + "contact_law.py", _Y + "build_bed.py"),
            "stiff_beds": (_Y + "contact_law.py", _Y + "build_bed.py", _Y + "scene_io.py",
                           _Y + "stiffen_bed.py")}
#: The same, and the same beds held at rest (``BedSpec.rest_hold``).
_BEDS = {**_SETTLED,
         **{"rest_" + kind: tuple(dict.fromkeys(files + (_Y + "scene_io.py", _Y + "rest_bed.py")))
            for kind, files in _SETTLED.items()}}
#: A run's own scripts: the bar wheel, and the bar wheel pulled back by a drawbar.
_RUNS = {"runs": (_Y + "bar_wheel.py",),
         "drawbar_runs": (_Y + "bar_wheel.py", _Y + "drawbar_wheel.py")}
#: A LAMMPS bed that a YADE bed is read from (``BedSpec.imported_from``).
_LAMMPS_BED = ("lammps_scripts/lmp_common.py", "lammps_scripts/build_bed.py")
_IMPORTED = (_Y + "contact_law.py", _Y + "scene_io.py", _Y + "import_bed.py")


def _kinds() -> dict[str, tuple[str, ...]]:
    """Every YADE scene kind: the beds; a run or an xi plate on each bed kind, named by the
    bed kind's prefix ("runs" on "beds", "stiff_runs" on "stiff_beds", "rest_xi" on
    "rest_beds", ...); and the kinds on a bed imported from LAMMPS."""
    out = dict(_BEDS)
    for bed, files in _BEDS.items():
        prefix = bed[: -len("beds")]
        for run, own in _RUNS.items():
            out[prefix + run] = files + own
        out[prefix + "xi"] = tuple(dict.fromkeys(files + (_Y + "scene_io.py",
                                                          _Y + "xi_calibration.py")))
    out["imported_beds"] = _LAMMPS_BED + _IMPORTED
    out["imported_runs"] = _LAMMPS_BED + _IMPORTED + (_Y + "bar_wheel.py",)
    out["imported_xi"] = _LAMMPS_BED + _IMPORTED + (_Y + "xi_calibration.py",)
    return out


class Yade(Engine):
    """YADE: found on PATH, run with one thread."""

    def find(self, log=None) -> tuple[str, str]:
        exe = find_yade(log=log)
        return exe, yade_version(exe).removeprefix("YADE ")

    def command(self, exe, script, input_path, folder, ranks=1):
        return [exe, "-n", "-j1", "-x", str(self.script(script)), str(input_path), str(folder)]


YADE = Yade(name="yade", label="YADE", folder="yade_scripts", kinds=_kinds(),
            default_release="2023.02a", throughput=1.2e6, mpi=False)
