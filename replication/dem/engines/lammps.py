"""LAMMPS (Debian's ``lammps`` with its Python module): the paper's engine, ``lammps_scripts/``.

A scene runs as ``[mpirun -np N] python3 SCRIPT INPUT.json OUT_DIR`` in a Python that imports
``lammps``.  Its beds are engine-neutral ``bed.npz`` files, settled at their own contacts and
held at rest in the same scene (``build_bed.py``).
"""
from __future__ import annotations

from pathlib import Path

from .. import lammps_env
from ..errors import SpecError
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

    def check_bed(self, bed) -> None:
        if bed.stiffened_from is not None:
            raise SpecError(f"bed.stiffened_from: {bed.stiffened_from!r}; a LAMMPS bed settles at "
                            "its own contacts, drop stiffened_from (settle_stiffness_factor of "
                            "its tier)")
        if bed.imported_from is not None:
            raise SpecError(f"bed.imported_from: {bed.imported_from.name!r}; a YADE bed can be "
                            "imported from a LAMMPS bed of the same fields only")
        if bed.scaled_from is not None:
            _check_scaled(bed)

    def bed_parent(self, bed):
        """The bed a scaled bed is of; ``None`` otherwise (the builder holds it at rest)."""
        return bed.scaled_from

    def bed_builder(self, bed) -> str:
        return "build_bed.py" if bed.scaled_from is None else "scale_bed.py"

    def bed_result(self, bed) -> str:
        return "bed.npz"

    def bed_kind(self, bed) -> str:
        return "lammps_beds" if bed.scaled_from is None else "lammps_scaled_beds"

    def bed_input(self, bed, parent_file):
        c = bed.contact
        if bed.scaled_from is not None:
            if parent_file is None:
                raise SpecError("bed.scaled_from: a scaled bed needs the other bed's bed.npz")
            return {"bed_file": parent_file, "length_scale": bed.L / bed.scaled_from.L,
                    "gravity_scale": bed.g / bed.scaled_from.g,
                    "material": c.material_json(), "law": c.law, "g": bed.g, "L": bed.L}
        return {"material": c.material_json(), "law": c.law, "dt": c.dt,
                "settle_dt": bed.settle_dt, "g": bed.g, "L": bed.L, "length_L": bed.length_L,
                "depth_L": bed.depth_L, "seed": bed.seed,
                "settle_speed_factor": bed.settle_speed_factor, "hold": bed.rest_hold,
                "max_settle_steps": bed.max_settle_steps}

    def run_kind(self, run) -> str:
        return "lammps_runs" if run.bed.scaled_from is None else "lammps_scaled_runs"

    def errors(self, folder: Path) -> list[str]:
        """The last ERROR lines of the scene's ``lammps.log`` (this build stops the process on
        an error instead of raising, so the reason is only there)."""
        try:
            lines = (Path(folder) / "lammps.log").read_text(errors="replace").splitlines()
        except OSError:
            return []
        return [line for line in lines if line.startswith("ERROR")][-3:]


def _check_scaled(bed) -> None:
    """A scaled bed is its parent's in other units: a LAMMPS bed of the same shape and seed,
    its contacts exactly ``ContactSpec.scaled``, built by nothing else."""
    p = bed.scaled_from
    q, r = bed.g / p.g, bed.L / p.L
    if p.engine != bed.engine:
        raise SpecError(f"bed.scaled_from: an engine-neutral LAMMPS bed is rescaled; got "
                        f"{bed.engine.name!r} from {p.engine.name!r}")
    if bed.contact != p.contact.scaled(q, r):
        raise SpecError("bed.scaled_from: its contacts must be the other bed's scaled by "
                        f"q = {q:g}, r = {r:g}; build it with BedSpec.scaled_to")
    same = ("length_L", "depth_L", "seed", "settle_speed_factor")
    if any(getattr(bed, k) != getattr(p, k) for k in same) or any(
            getattr(bed, k) is not None for k in ("rest_hold", "settle_step_factor")):
        raise SpecError(f"bed.scaled_from: it keeps the other bed's {', '.join(same)} and is "
                        "not stiffened, held or imported itself; build it with "
                        "BedSpec.scaled_to")


LAMMPS = Lammps(name="lammps", label="LAMMPS", folder="lammps_scripts",
                kinds={"lammps_beds": _BED,
                       "lammps_runs": _BED + (_L + "bar_wheel.py",),
                       "lammps_xi": _BED + (_L + "xi_plate.py",),
                       # another test's bed rescaled into a twin's units, and a run on it
                       "lammps_scaled_beds": _BED + (_L + "scale_bed.py",),
                       "lammps_scaled_runs": _BED + (_L + "scale_bed.py", _L + "bar_wheel.py")},
                default_release=None,
                release_hint='e.g. "20210929" (lmp -h prints it)', throughput=5.0e6, mpi=True, records_frames=True,
                plate_script="xi_plate.py")
