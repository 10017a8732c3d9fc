"""DEM throughput for ``nox -s bench``: the naive baseline, each saving as a ratio, tier costs.

Everything is measured in this invocation, side by side, on the smoke tier's small settled bed
(built once and cached):

- step rates with the exact-damping fix every step (the baseline: nothing skipped), every 5
  steps (the runs' default) and off;
- one two-thread YADE run against two single-thread runs side by side (throughput on 2 cores);
- the naive baseline (a fixed bed long enough for the whole run, every grain
  dynamic, the paper's stiffness, the conservative step) projected for each of the six paper
  runs: grains x steps / the measured baseline rate.  The travel that sizes the naive bed is
  the committed quick-tier DEM's mean speed (``x/L`` at the end over ``t~`` at the end);
- the savings of the quick tier against it, as factors: stiffness (steps, from the step rule),
  moving window (grains), damping-fix period (measured rate), and their product.

The cost of a step per grain barely depends on the stiffness (the contact count of a settled
bed does not), so rates measured on a soft bed serve the stiff one; per-grain rates fall about
20 % from 5,000 to 20,000 grains (``../shared/reference/dem.md``), so the projection of a large
naive bed is if anything optimistic, and the savings quoted are lower bounds.
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from replication.datasets import DatasetError, read_dataset
from replication.dem import engines, runner, tiers
from replication.dem.yade_env import find_yade
from replication.resources import default_data_dir
from replication.tables import load_tables

from .knobs import dataset_path

#: The naive bed's depth [units of L]: the paper tier's.
NAIVE_DEPTH_L = 2.0
#: Bed kept ahead of the hub at the end of a naive run [units of L].
NAIVE_MARGIN_L = 1.5


def _bench(bed: Path, gamma_n: float, steps: int, threads: int, tmp: Path) -> subprocess.Popen:
    tmp.mkdir(parents=True, exist_ok=True)
    inp = tmp / "in.json"
    inp.write_text(json.dumps({"bed_file": str(bed), "steps": steps, "gamma_n": gamma_n}))
    return subprocess.Popen([find_yade(), "-n", f"-j{threads}", "-x",
                             str(engines.YADE.scripts / "bench_step_rate.py"), str(inp), str(tmp)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _result(proc: subprocess.Popen, tmp: Path) -> dict:
    if proc.wait(timeout=1800) != 0:
        raise RuntimeError(f"bench_step_rate.py failed in {tmp}")
    return json.loads((tmp / "bench.json").read_text())


def _mean_speed(data_dir: Path, mode: str) -> float | None:
    """Mean x-speed in L per unit t~ of the committed quick-tier pair (both sizes), or None."""
    try:
        ds = read_dataset(dataset_path(data_dir, mode, "quick"))
    except DatasetError:
        return None
    out = []
    for s in ("small", "big"):
        x = ds["x_over_L"].sel(size=s).values
        t = ds["t_tilde"].sel(size=s).values
        ok = np.isfinite(x) & np.isfinite(t)
        out.append((x[ok][-1] - x[ok][0]) / (t[ok][-1] - t[ok][0]))
    return max(out)


def naive_run(run, speed_L_per_t: float):
    """The naive baseline of a paper-tier run: a fixed bed long enough for its whole travel."""
    travel = speed_L_per_t * run.duration_t_tilde
    bed = dataclasses.replace(run.bed, length_L=run.start_x_L + travel + NAIVE_MARGIN_L,
                              depth_L=NAIVE_DEPTH_L)
    return dataclasses.replace(run, bed=bed, window=None)


def run(steps: int = 2000, data_dir: Path | None = None):
    """Yield report lines (beds are cached under ``data_dir``, default ``./data``)."""
    data_dir = default_data_dir() if data_dir is None else Path(data_dir)
    tables = load_tables()
    spec = tiers.run_specs(tables, "walking", "smoke")["small"]
    bed = runner.build_bed(spec.bed, data_dir, log=lambda m: None, progress=False)
    c = spec.bed.contact
    gamma = c.gamma_n * c.stiffness_factor**0.5
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        res = _result(_bench(bed, gamma, steps, 1, tmp / "one"), tmp / "one")
        two = _result(_bench(bed, gamma, steps, 2, tmp / "two"), tmp / "two")
        pair = [_bench(bed, gamma, steps, 1, tmp / f"side{k}") for k in (0, 1)]
        side = [_result(p, tmp / f"side{k}") for k, p in enumerate(pair)]
    yield f"bed: {res['grains']} grains, {res['contacts']} contacts, {steps} steps per variant"
    base = res["variants"]["fix every step"]["particle_steps_per_s"]
    for name, v in res["variants"].items():
        yield (f"{name:>18}: {v['steps_per_s']:8.0f} steps/s, {v['particle_steps_per_s']:.3g} "
               f"particle-steps/s ({v['particle_steps_per_s'] / base:.2f}x fix every step)")
    key = "fix every 5 steps"
    one_two = two["variants"][key]["particle_steps_per_s"]
    side_sum = sum(s["variants"][key]["particle_steps_per_s"] for s in side)
    yield (f"two cores: one run with 2 threads {one_two:.3g} particle-steps/s, two 1-thread runs "
           f"side by side {side_sum:.3g} in all ({side_sum / one_two:.2f}x the 2-thread run)")
    rate = res["variants"][key]["particle_steps_per_s"]
    for tier in ("smoke", "quick", "paper_yade"):
        total = 0.0
        for mode in tiers.MODES:
            for r in tiers.run_specs(tables, mode, tier).values():
                total += tiers.cost_estimate(r, rate)["wall_s"]
        yield (f"tier {tier}: six runs {total / 3600:.2f} h of one core at this rate "
               f"({total / 7200:.2f} h on two cores, two runs at a time)")
    yield ("naive baseline (fixed bed for the whole travel, 2 L deep, every grain dynamic, "
           "f = 1, dt_factor 0.025, fix every step) against the quick tier:")
    for mode in tiers.MODES:
        speed = _mean_speed(data_dir, mode)
        if speed is None:
            yield f"  {mode}: no quick-tier dataset to size the naive bed; skipped"
            continue
        for size, r in tiers.run_specs(tables, mode, "paper_yade").items():
            naive = naive_run(r, max(speed, 0.0))
            nc = tiers.cost_estimate(naive, base)
            q = tiers.run_specs(tables, mode, "quick")[size]
            qc = tiers.cost_estimate(q, rate)
            stiff = (nc["steps"] / naive.duration_t_tilde) / (qc["steps"] / q.duration_t_tilde)
            window = nc["grains"] / qc["grains"]
            fix = rate / base
            per_t = (nc["wall_s"] / naive.duration_t_tilde) / (qc["wall_s"] / q.duration_t_tilde)
            yield (f"  {mode} {size}: naive {nc['grains']:.0f} grains x {nc['steps']:.3g} steps = "
                   f"{nc['wall_s'] / 3600:.0f} h of one core for {naive.duration_t_tilde:g} t~; "
                   f"quick {qc['wall_s'] / 60:.0f} min for {q.duration_t_tilde:g} t~; per unit t~ "
                   f"the quick tier is {per_t:.0f}x cheaper = stiffness {stiff:.1f}x * window "
                   f"{window:.1f}x * fix period {fix:.2f}x")
