"""Is a settled bed at rest? Run it undamped for many checks (``yade_scripts/rest_check.py``).

Usage::

    replication rest-check data/cache/dem/stiff_beds/<key> [--checks 40]
    replication rest-check --tier quick --mode walking --size small
    replication rest-check --rung "f=1 (paper)" --mode walking --size small

A bed folder of the cache (``beds/`` from ``build_bed.py``, ``stiff_beds/`` from
``stiffen_bed.py``) holds the builder's ``input.json`` and the settled ``bed.yade.gz``.  The
check loads the bed with the contact law of its final stiffness and the run's step, runs it
with no numerical damping (as the bar-wheel runs do), and prints per check the largest grain
speed against the bed's own settling threshold v_tol (``build_bed.criterion``).  The builders
accept a bed at the first check below the threshold; a bed that then moves was at a velocity
minimum, not at rest.  ``--damping 0.5`` runs it with the builders' settling damping instead; ``--dt-scale 0.5``
with half the step (motion that is the same at the same times is the model's physics).
Output: ``<bed folder>/rest_check/rest.json`` (``rest_check_damping<d>_dt<s>/`` otherwise);
nothing in the bed folder changes otherwise.
"""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

from replication.dem import engines, runner
from replication.dem.yade_env import find_yade

#: Steps per check (``build_bed.CHECK_EVERY``, the builders' own).
CHECK_EVERY = 1000


def rest_input(bed_folder: Path, checks: int, check_every: int = CHECK_EVERY,
               newton_damping: float = 0.0, dt_scale: float = 1.0) -> dict:
    """The scene input that checks the bed in ``bed_folder`` over ``checks`` checks, with
    NewtonIntegrator damping ``newton_damping`` (0: the runs' dynamics; 0.5: the builders'
    settling) and the run's step times ``dt_scale`` (a smaller step over the same physical
    time: ``checks / dt_scale`` checks; motion that does not change with the step is the
    model's, not the integration's).

    The final stiffness and step are the soft builder's (``stiffness_factor``, ``dt``) or the
    last stiffening stage's.
    """
    for name, value in (("checks", checks), ("check_every", check_every)):
        if not (isinstance(value, int) and value >= 1):
            raise ValueError(f"{name}: {value!r}; give a whole number >= 1")
    if not (isinstance(newton_damping, (int, float)) and 0.0 <= newton_damping < 1.0):
        raise ValueError(f"newton_damping: {newton_damping!r}; give a value in [0, 1)")
    if not (isinstance(dt_scale, (int, float)) and 0.0 < dt_scale <= 1.0):
        raise ValueError(f"dt_scale: {dt_scale!r}; give a factor in (0, 1] (the run's step is "
                         "the stability rule's; a larger one is refused)")
    folder = Path(bed_folder)
    try:
        built = json.loads((folder / "input.json").read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"bed folder: {folder} has no readable input.json ({exc}); give a "
                         "folder of data/cache/dem/beds or stiff_beds") from None
    problem = runner.result_problem(folder / "bed.yade.gz")
    if problem is not None:
        raise ValueError(f"bed folder: {folder}: bed.yade.gz is {problem}; build the bed first")
    final = built["stages"][-1] if "stages" in built else built
    return {"bed_file": str((folder / "bed.yade.gz").resolve()), "material": built["material"],
            "law": final["law"], "dt": final["dt"] * dt_scale,
            "g": built["g"],
            "settle_speed_factor": built["settle_speed_factor"], "checks": checks,
            "check_every": check_every, "newton_damping": float(newton_damping)}


def run(bed_folder: Path, checks: int, exe: str | None = None,
        newton_damping: float = 0.0, dt_scale: float = 1.0) -> dict:
    """Run the check and return ``rest.json``'s content."""
    spec = rest_input(bed_folder, checks, newton_damping=newton_damping, dt_scale=dt_scale)
    name = "rest_check"
    name += f"_damping{newton_damping:g}" if newton_damping != 0.0 else ""
    name += f"_dt{dt_scale:g}" if dt_scale != 1.0 else ""
    out = Path(bed_folder) / name
    out.mkdir(exist_ok=True)
    (out / "input.json").write_text(json.dumps(spec, indent=1))
    script = engines.YADE.scripts / "rest_check.py"
    exe = exe or find_yade()
    proc = subprocess.run([exe, "-n", "-j1", "-x", str(script), str(out / "input.json"), str(out)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"rest check of {bed_folder} failed (exit {proc.returncode}):\n"
                           + proc.stderr[-2000:])
    return json.loads((out / "rest.json").read_text())


def summary(result: dict) -> str:
    """One line: the first check, the largest speed over all, and the most fast grains."""
    c = result["checks"]
    worst = max(c, key=lambda r: r["v_max"])
    return (f"v_tol {result['v_tol']:.3g} m/s; first check v_max {c[0]['v_max']:.3g} "
            f"({c[0]['n_fast']} fast); over {c[-1]['steps']} steps: largest v_max "
            f"{worst['v_max']:.3g} at step {worst['steps']}, at most "
            f"{max(r['n_fast'] for r in c)} of {result['n_grains']} grains above v_tol")


def bed_folder_of(data_dir: Path, mode: str, size: str, tier: str | None = None,
                  rung: str | None = None) -> Path:
    """Cache folder of the bed a tier's run (``tier``) or a fidelity rung's run (``rung``) of
    ``mode`` and ``size`` starts from."""
    from replication.dem import fidelity, tiers
    from replication.tables import load_tables

    tables = load_tables()
    if size not in tiers.SIZES:
        raise ValueError(f"size: {size!r} is not one of {list(tiers.SIZES)}")
    if (tier is None) == (rung is None):
        raise ValueError("give either --tier or --rung (or a bed folder)")
    specs = (tiers.run_specs(tables, mode, tier) if rung is None
             else fidelity.rung_specs(tables, mode, fidelity.rung(rung)))
    return runner.bed_scene(specs[size].bed, data_dir).folder
