"""Fig. 8 of the paper: the skipping pair in DEM (small red, big blue).

Reads ``data/dem_skipping_<tier>.nc`` only.  Reproduce: ``python -m replication figure 8 --tier quick``.
"""
from __future__ import annotations

from replication.context import Section
from replication.figures.dem_pair_figure import mode_slopes, section


def plot(ctx) -> Section:
    """Draw ``fig8.png`` and return its report section (with the slopes across the modes)."""
    sec = section(ctx, "skipping", "8")
    return Section(sec.title, sec.markdown + "\n\n" + mode_slopes(ctx), sec.figures)
