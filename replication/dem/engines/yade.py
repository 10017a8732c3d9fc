"""YADE (Debian's ``yade``): the package's first engine, its scenes in ``yade_scripts/``.

A scene runs as ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR``: no GUI, one thread, exiting when
done.  Its beds are saved YADE scenes (``bed.yade.gz``), settled at their own contacts, or
stiffened from softer ones, or held at rest, or read from a LAMMPS bed (``import_bed.py``).
"""
from __future__ import annotations

from dataclasses import replace

from ..errors import SpecError
from ..yade_env import find_yade, yade_version
from .base import Engine, kind_on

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
        for run, own in _RUNS.items():
            out[kind_on(bed, run)] = files + own
        out[kind_on(bed, "xi")] = tuple(dict.fromkeys(files + (_Y + "scene_io.py",
                                                          _Y + "xi_calibration.py")))
    out["imported_beds"] = _LAMMPS_BED + _IMPORTED
    out["imported_runs"] = _LAMMPS_BED + _IMPORTED + (_Y + "bar_wheel.py",)
    out["imported_xi"] = _LAMMPS_BED + _IMPORTED + (_Y + "xi_calibration.py",)
    return out


class Yade(Engine):
    """YADE: found on PATH, run with one thread; its beds settled from a fill, stiffened from a
    softer bed, held at rest, or read from a LAMMPS bed."""

    def options_json(self, options) -> dict:
        """Its name and release, and its own options that change results."""
        return {"name": self.name, "version": options.release,
                "n_size_classes": options.n_size_classes, "fixer_period": options.fixer_period}

    def check_bed(self, bed) -> None:
        if bed.imported_from is not None and not (
                bed.imported_from.name == "lammps" and bed.stiffened_from is None):
            raise SpecError(f"bed.imported_from: {bed.imported_from.name!r}; a YADE bed can be "
                            "imported from a LAMMPS bed of the same fields only")
        if bed.scaled_from is not None:
            raise SpecError("bed.scaled_from: an engine-neutral LAMMPS bed is rescaled; got "
                            f"{bed.engine.name!r} from {bed.scaled_from.engine.name!r}")

    def bed_parent(self, bed):
        """The bed it was read from (imported), the same bed before its rest hold, or the soft
        bed a stiffened bed starts from; ``None`` for a bed settled from its fill."""
        if bed.imported_from is not None:
            return replace(bed, engine=bed.imported_from, imported_from=None)
        if bed.rest_hold is not None:
            return replace(bed, rest_hold=None)
        return None if bed.stiffened_from is None else bed.settled_at(bed.stiffened_from)

    def bed_builder(self, bed) -> str:
        if bed.imported_from is not None:
            return "import_bed.py"
        if bed.rest_hold is not None:
            return "rest_bed.py"
        return "build_bed.py" if bed.stiffened_from is None else "stiffen_bed.py"

    def bed_result(self, bed) -> str:
        return "bed.yade.gz"

    def bed_kind(self, bed) -> str:
        """``beds`` or ``stiff_beds``, with ``rest_`` before it for a bed held at rest;
        ``imported_beds`` for a bed read from a LAMMPS bed."""
        if bed.imported_from is not None:
            return "imported_beds"
        kind = "beds" if bed.stiffened_from is None else "stiff_beds"
        return kind if bed.rest_hold is None else "rest_" + kind

    def bed_input(self, bed, parent_file):
        c, opts = bed.contact, bed.engine
        need = {"imported_from": "an imported bed needs its bed.npz",
                "rest_hold": "a bed held at rest needs its settled bed's file",
                "stiffened_from": "a stiffened bed needs its soft bed's file"}
        for name, why in need.items():  # in the order the branches below take them
            if getattr(bed, name) is not None:
                if parent_file is None:
                    raise SpecError(f"bed.{name}: {why}")
                break
        if bed.imported_from is not None:
            return {"bed_file": parent_file, "material": c.material_json(), "law": c.law,
                    "dt": c.dt, "g": bed.g, "n_size_classes": opts.n_size_classes}
        if bed.rest_hold is not None:
            return {"bed_file": parent_file, "material": c.material_json(), "law": c.law,
                    "dt": c.dt, "settle_dt": bed.settle_dt, "g": bed.g, "L": bed.L,
                    "length_L": bed.length_L, "settle_speed_factor": bed.settle_speed_factor,
                    "hold": bed.rest_hold, "max_settle_steps": bed.max_settle_steps,
                    "fixer_period": opts.fixer_period}
        if bed.stiffened_from is not None:
            return {"bed_file": parent_file, "material": c.material_json(),
                    "stages": bed.stages(), "g": bed.g, "L": bed.L, "length_L": bed.length_L,
                    "depth_L": bed.depth_L, "settle_speed_factor": bed.settle_speed_factor,
                    "n_size_classes": opts.n_size_classes,
                    "max_settle_steps": bed.max_settle_steps}
        return {"material": c.material_json(), "law": c.law, "dt": c.dt,
                "settle_dt": bed.settle_dt, "g": bed.g, "L": bed.L, "length_L": bed.length_L,
                "depth_L": bed.depth_L, "seed": bed.seed,
                "settle_speed_factor": bed.settle_speed_factor,
                "n_size_classes": opts.n_size_classes, "max_settle_steps": bed.max_settle_steps}

    def run_kind(self, run) -> str:
        if run.bed.imported_from is not None:
            return "imported_runs"
        return kind_on(self.bed_kind(run.bed), "drawbar_runs" if run.drawbar_force else "runs")

    def run_script(self, run) -> str:
        """A pull needs ``drawbar_wheel.py`` (the same scene plus the pull)."""
        return "drawbar_wheel.py" if run.drawbar_force else "bar_wheel.py"

    def find(self, log=None) -> tuple[str, str]:
        exe = find_yade(log=log)
        return exe, yade_version(exe).removeprefix("YADE ")

    def command(self, exe, script, input_path, folder, ranks=1):
        return [exe, "-n", "-j1", "-x", str(self.script(script)), str(input_path), str(folder)]


YADE = Yade(name="yade", label="YADE", folder="yade_scripts", kinds=_kinds(),
            default_release="2023.02a", throughput=1.2e6, mpi=False,
            plate_script="xi_calibration.py")
