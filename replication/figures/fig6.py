"""Fig. 6 of the paper: the walking pair in DEM (small red, big blue).

Reads ``data/dem_walking_<tier>.nc`` only.  Reproduce: ``python -m replication figure 6 --tier quick``.
"""
from __future__ import annotations

from replication.context import Section
from replication.figures.dem_pair_figure import section


def plot(ctx) -> Section:
    """Draw ``fig6.png`` and return its report section."""
    return section(ctx, "walking", "6")
