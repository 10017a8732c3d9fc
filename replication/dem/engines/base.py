"""What every DEM engine says about itself: the seam between the host and an engine's scripts.

An engine is one object: its scripts folder, the command that runs a scene, how it finds and
names its release, the scene kinds it runs with the script files whose fingerprint keys each
(``replication.dem.cache``), and how it turns a spec into its scripts' input.  Everything the
host asks of an engine goes through these; no other module tests an engine's name.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from replication.resources import scripts_dir
from replication.tables import TablesError


def kind_on(bed_kind: str, scene: str) -> str:
    """Cache kind of a ``scene`` ("runs", "drawbar_runs", "xi") on a bed of kind ``bed_kind``:
    the bed kind's prefix before it ("" on "beds", "stiff_" on "stiff_beds", "lammps_" on
    "lammps_beds", ...), so its key fingerprints the scripts that made the bed."""
    return bed_kind[: -len("beds")] + scene


@dataclass(frozen=True)
class Engine:
    """One DEM engine.

    Attributes
    ----------
    name : str
        Its name in the tables and specs (``engine.name``).
    label : str
        Its name in prose and dataset sources ("YADE", "LAMMPS").
    folder : str
        Its top-level scripts folder (``replication.resources.scripts_dir``).
    kinds : mapping of str to tuple of str
        Each scene kind it runs, with the script files whose fingerprint keys a scene of that
        kind, as ``"<scripts folder>/<file>"``: the scene's own script, what it imports and what
        made the bed it runs on.
    default_release : str or None
        The release its specs name when they name none; ``None``: a spec must name one.
    release_hint : str
        How to name a release when one is needed (an example and where to read it), for the
        error that refuses a tier naming none (:meth:`check_tier`).
    throughput : float
        [particle-steps/s] one run's throughput with two runs side by side on two otherwise
        idle cores (``replication.dem.tiers.cost_estimate``; docs/costs.md).
    mpi : bool
        Whether a scene may be split over MPI ranks.
    records_frames : bool
        Whether its bar-wheel scene records movie frames (``frame_interval_t_tilde``).
    plate_script : str or None
        Its xi plate's scene script (``replication.runs.xi_calibration``).
    """

    name: str
    label: str
    folder: str
    kinds: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    default_release: str | None = None
    release_hint: str = ""
    throughput: float = 1.0e6
    mpi: bool = False
    records_frames: bool = False
    plate_script: str | None = None

    @property
    def scripts(self) -> Path:
        """Its scripts folder."""
        return scripts_dir(self.folder)

    def script(self, name: str) -> Path:
        """The path of one of its scene scripts."""
        return self.scripts / name

    def code_files(self, kind: str) -> list[Path]:
        """The script files whose fingerprint keys a scene of ``kind``."""
        return [scripts_dir(folder) / name
                for folder, name in (entry.split("/") for entry in self.kinds[kind])]

    def ranks(self, ranks: int) -> int:
        """The MPI ranks a scene of this engine runs on when ``ranks`` are asked for."""
        return ranks if self.mpi else 1

    def find(self, log=None) -> tuple[str, str]:
        """``(executable, release)`` of the installed engine; raises when it is missing."""
        raise NotImplementedError

    def command(self, exe: str, script: str, input_path: Path, folder: Path,
                ranks: int = 1) -> list[str]:
        """The command line that runs ``script`` on ``input_path``, writing into ``folder``."""
        raise NotImplementedError

    def errors(self, folder: Path) -> list[str]:
        """The engine's own error lines a failed scene left in ``folder`` (none by default)."""
        return []

    # ------------------------------------------------ what a spec asks of its engine
    #: Whether a spec must name the release it runs with (no ``default_release``).
    @property
    def needs_release(self) -> bool:
        return self.default_release is None

    def check_tier(self, tier, path: str) -> None:
        """Raise ``TablesError`` for a ``DemTier`` (at YAML ``path``) whose options this engine
        cannot run: one line naming the field, the value and the fix.  An engine that pins no
        release refuses a tier that names none (``engine_version``)."""
        if self.needs_release and tier.engine_version is None:
            raise TablesError(f"{path}.engine_version: missing; name the {self.label} release "
                              f"its runs are made with, {self.release_hint}".rstrip(", "))

    def options_json(self, options) -> dict:
        """The hashed fields of an ``EngineOptions`` of this engine: its name and release."""
        return {"name": self.name, "version": options.version}

    def check_bed(self, bed) -> None:
        """Raise ``SpecError`` for a ``BedSpec`` this engine cannot build (none by default)."""

    def bed_parent(self, bed):
        """The ``BedSpec`` its builder starts from, or ``None`` for one settled from a fill."""
        raise NotImplementedError

    def bed_builder(self, bed) -> str:
        """The script in its folder that makes ``bed``."""
        raise NotImplementedError

    def bed_result(self, bed) -> str:
        """The file that script writes."""
        raise NotImplementedError

    def bed_kind(self, bed) -> str:
        """The scene kind of ``bed`` (one of :attr:`kinds`)."""
        raise NotImplementedError

    def bed_input(self, bed, parent_file: str | None) -> dict:
        """The JSON its builder reads (``parent_file``: its parent's result)."""
        raise NotImplementedError

    def run_kind(self, run) -> str:
        """The scene kind of a ``WheelRunSpec`` on a bed of this engine."""
        raise NotImplementedError

    def plate_kind(self, bed) -> str:
        """The scene kind of an xi plate on ``bed``: ``xi`` after the bed kind's prefix."""
        return kind_on(self.bed_kind(bed), "xi")

    def run_script(self, run) -> str:
        """The bar-wheel script in its folder that runs ``run``."""
        return "bar_wheel.py"

    def source(self, script: str, release: str | None = None) -> str:
        """A dataset's ``source``: ``"<label> <release> via <folder>/<script>"``; ``release``
        ``None``: the installed one's."""
        release = self.find()[1] if release is None else release
        return f"{self.label} {release} via {self.folder}/{script}"
