"""One module per figure.  Each draws on a :class:`matplotlib.figure.Figure` of its own (the
object API, never pyplot), so importing one leaves the user's backend and open figures alone."""

from matplotlib.figure import Figure


def subplots(nrows: int = 1, ncols: int = 1, *, figsize, constrained_layout: bool = True, **kw):
    """``(figure, axes)`` as ``pyplot.subplots`` returns them, without pyplot's global state."""
    fig = Figure(figsize=figsize, constrained_layout=constrained_layout)
    return fig, fig.subplots(nrows, ncols, **kw)
