"""The DEM runner's face: every public name of running scenes, in one import.

``from replication.dem import runner`` and then ``runner.run_all(...)``, ``runner.Scene``,
``runner.result_problem``: the names live by concern in

- :mod:`replication.dem.cache`: the cache folders, their keys, and whether a result is usable;
- :mod:`replication.dem.lock`: the folder lock, one process per scene;
- :mod:`replication.dem.progress`: progress bars and plain progress lines;
- :mod:`replication.dem.process`: one scene in one engine process;
- :mod:`replication.dem.sweep`: the scenes of specs, run together, and their status.

Cost: importing it imports those five modules, nothing else is run.  A name patched in a test
is patched in the module that looks it up (e.g. ``process.find_yade``), not here.
"""
from .cache import (
    CHECKPOINTS,
    COMPANIONS,
    NOT_SETTLED_EXIT,
    RESULT_KEYS,
    SCENE_CODE,
    adopt_legacy_folder,
    cache_dir,
    code_of,
    engine_of,
    keyed_spec,
    result_problem,
    scene_code,
)
from .process import EngineMismatch, Scene, SceneFailed, execute, scene_task
from .progress import PROGRESS_LINE_S, SweepProgress
from .sweep import (
    bed_scene,
    bed_scenes,
    build_bed,
    run_all,
    run_scenes,
    run_wheel,
    scene_reusable,
    scene_status,
    sweep_scenes,
    wheel_scene,
)

__all__ = [
    "CHECKPOINTS", "COMPANIONS", "NOT_SETTLED_EXIT", "PROGRESS_LINE_S", "RESULT_KEYS",
    "SCENE_CODE", "EngineMismatch", "Scene", "SceneFailed",
    "SweepProgress", "adopt_legacy_folder", "bed_scene", "bed_scenes", "build_bed", "cache_dir",
    "code_of", "engine_of", "execute", "keyed_spec", "result_problem", "run_all",
    "run_scenes", "run_wheel", "scene_code", "scene_reusable", "scene_status", "scene_task",
    "sweep_scenes", "wheel_scene",
]
