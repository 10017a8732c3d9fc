"""DEM throughput for ``nox -s bench``: particle-steps per second and each tier's expected cost.

Measures, on the smoke tier's small settled bed (built once and cached), the step rate with the
exact-damping fix every step, every 5 steps (the runs' default) and off, and prints the wall
time per run of each tier at the measured rate.  The rate depends on what else runs on the
machine; the figure printed is this invocation's.
"""
from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

from replication.dem import runner, tiers
from replication.dem.yade_env import find_yade
from replication.tables import load_tables

REPO = Path(__file__).resolve().parents[2]


def run(steps: int = 2000, data_dir: Path = REPO / "data"):
    """Yield report lines."""
    tables = load_tables()
    spec = tiers.run_specs(tables, "walking", "smoke")["small"]
    bed = runner.build_bed(spec.bed, data_dir, log=lambda m: None, progress=False)
    c = spec.bed.contact
    with tempfile.TemporaryDirectory() as tmp:
        inp = Path(tmp) / "in.json"
        inp.write_text(json.dumps({"bed_file": str(bed), "steps": steps,
                                   "gamma_n": c.gamma_n * c.stiffness_factor**0.5}))
        subprocess.run([find_yade(), "-n", "-j1", "-x",
                        str(runner.SCRIPTS / "bench_step_rate.py"), str(inp), tmp],
                       check=True, capture_output=True, timeout=1800)
        res = json.loads((Path(tmp) / "bench.json").read_text())
    yield f"bed: {res['grains']} grains, {res['contacts']} contacts, {steps} steps per variant"
    base = res["variants"]["fix every step"]["particle_steps_per_s"]
    for name, v in res["variants"].items():
        yield (f"{name:>18}: {v['steps_per_s']:8.0f} steps/s, {v['particle_steps_per_s']:.3g} "
               f"particle-steps/s ({v['particle_steps_per_s'] / base:.2f}x fix every step)")
    rate = res["variants"]["fix every 5 steps"]["particle_steps_per_s"]
    for tier in ("smoke", "quick", "paper"):
        total = 0.0
        for mode in tiers.MODES:
            for r in tiers.run_specs(tables, mode, tier).values():
                total += tiers.cost_estimate(r, rate)["wall_s"]
        yield (f"tier {tier}: six runs {total / 3600:.2f} h of one core at this rate "
               f"({total / 7200:.2f} h on two cores, two runs at a time)")
