"""Fig. 7 of the paper: the trudging pair in DEM (small red, big blue).

Reads ``data/dem_trudging_<tier>.nc`` only.  Reproduce: ``python -m replication figure 7 --tier quick``.
"""
from __future__ import annotations

from replication.context import Section
from replication.figures.dem_pair_figure import section


def plot(ctx) -> Section:
    """Draw ``fig7.png`` and return its report section."""
    return section(ctx, "trudging", "7")
