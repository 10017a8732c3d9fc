"""What a DEM run costs: its grains, steps and wall time at its engine's measured throughput."""
from __future__ import annotations

import math

from . import engines
from .specs import WheelRunSpec

#: [particle-steps/s] the throughput of one run with two runs side by side on two otherwise
#: idle cores, per engine: YADE with the package's Python dashpot fix, LAMMPS's bar wheel at
#: the paper tier (docs/costs.md)
THROUGHPUT = {name: e.throughput for name, e in engines.ENGINES.items()}


def cost_estimate(run: WheelRunSpec, particle_steps_per_s: float | None = None) -> dict:
    """Expected grains, steps and wall time [s] of a run at a measured throughput (default:
    its engine's, ``THROUGHPUT``); ``rate`` is the throughput used."""
    c = run.bed.contact
    mean_area = math.pi * (c.r_min**2 + c.r_min * c.r_max + c.r_max**2) / 3.0  # [m^2]
    grains = 0.80 * run.bed.length_L * run.bed.depth_L * run.bed.L**2 / mean_area
    steps = run.n_steps
    rate = (engines.engine(run.engine).throughput if particle_steps_per_s is None
            else particle_steps_per_s)
    return {"grains": grains, "steps": steps, "dt_s": c.dt, "rate": rate,
            "wall_s": grains * steps / rate}
