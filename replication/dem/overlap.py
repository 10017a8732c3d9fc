"""Contact overlaps the stiffness knob allows, estimated from the scene's inputs.

Softer contacts let grains overlap more; the granular physics of the paper is the rigid-grain
limit, so a softened run is faithful only while overlaps stay a small fraction of the grain
diameter d = 2 r_mean.  Three linear-spring estimates (delta = F / k_n, k_n the stiffness used):

- ``bed``: the floor grain of a hexagonal column of depth h carries the weight of the
  h / (sqrt(3) r_mean) grains above it, shared by its two supporting contacts at 30 deg from the
  vertical: F = n m_mean g / sqrt(3);
- ``bar_static``: the bar's weight on two contacts (resting on its two tips, or on one tip and
  its hub side): F = M g / 2;
- ``impact``: the bar's tip, moving at omega L / 2, hitting a resting grain of r_max; the
  undamped head-on maximum delta = v sqrt(m_eff / k_n), m_eff of the grain and the bar.

They scale differently between the two tests of a pair (the big test has 4 g, 4/3 L and 16/9 M
of the small one and the same grains, so bed: x 16/3, bar_static: x 64/9, impact: x 2.3), so a
stiffness that keeps the small test rigid can leave the big one soft.
"""
from __future__ import annotations

import math

from .specs import WheelRunSpec


def estimates(run: WheelRunSpec) -> dict:
    """Overlap / d of the three estimates of the module docstring, for one run spec."""
    c = run.bed.contact
    k = c.k_n_used
    r_mean = 0.5 * (c.r_min + c.r_max)
    r3_mean = (c.r_max**4 - c.r_min**4) / (4.0 * (c.r_max - c.r_min))  # <r^3>, uniform radii
    m_mean = c.density * 4.0 / 3.0 * math.pi * r3_mean  # [kg]
    d = 2.0 * r_mean  # [m]
    g = run.bed.g
    n_above = run.bed.depth_L * run.bed.L / (math.sqrt(3.0) * r_mean)
    bed = n_above * m_mean * g / math.sqrt(3.0) / k
    bar = run.M * g / 2.0 / k
    m_grain = c.density * 4.0 / 3.0 * math.pi * c.r_max**3
    m_eff = m_grain * run.M / (m_grain + run.M)
    impact = 0.5 * run.omega * run.bed.L * math.sqrt(m_eff / k)
    return {"bed": bed / d, "bar_static": bar / d, "impact": impact / d}
