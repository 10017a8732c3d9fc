"""One module per figure.  Each draws on a :class:`matplotlib.figure.Figure` of its own (the
object API, never pyplot), so importing one leaves the user's backend and open figures alone."""

from pathlib import Path

from matplotlib.figure import Figure

#: The tier whose figures carry no tier in their names (the one ``figures/REPORT.md`` shows).
UNTAGGED_TIER = "quick"


def subplots(nrows: int = 1, ncols: int = 1, *, figsize, constrained_layout: bool = True, **kw):
    """``(figure, axes)`` as ``pyplot.subplots`` returns them, without pyplot's global state."""
    fig = Figure(figsize=figsize, constrained_layout=constrained_layout)
    return fig, fig.subplots(nrows, ncols, **kw)


def tier_figure(fig_dir: Path, stem: str, tier: str) -> Path:
    """``<stem>.png`` of a figure drawn at :data:`UNTAGGED_TIER`, else ``<stem>_<tier>.png``:
    a figure whose content depends on the tier, so that a report at another tier does not
    replace the committed one."""
    return Path(fig_dir) / (f"{stem}.png" if tier == UNTAGGED_TIER else f"{stem}_{tier}.png")
