"""The paper's supplemental videos: a DEM pair's big and small tests side by side.

``figure movie_<mode> --tier paper`` draws both tests at common t_tilde, grains and bar in units
of L about the hub (as panel (a) of Figs. 6-8), from the movie frames the paper tier's LAMMPS
runs record beside their results (``frames.npz``, every ``frame_interval_t_tilde``; kept in the
run cache, not committed).  It writes ``figures/movie_<mode>.gif``, and an MP4 beside it where
ffmpeg is available.  When the pair matches in the geometry of L, the two panels look alike.
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib import animation
from matplotlib.collections import EllipseCollection

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import runner, tiers
from replication.dem.knobs import dataset_path
from replication.dem.pair_summary import stored_runs
from replication.figures import subplots

COLOURS = {"small": "tab:red", "big": "tab:blue"}
#: the view about the hub, in units of L: x range, z range
VIEW_L = ((-1.5, 2.0), (-1.05, 0.8))
#: GIF frame rate [frames per second] and size (inches at ``DPI``), chosen so that a 30 t~
#: movie at every 0.2 t~ stays a few MB
FPS, FIGSIZE, DPI = 10, (8.0, 2.6), 60
#: draw every ``STRIDE``-th recorded frame
STRIDE = 2


class FramesMissing(DatasetError):
    """A run of the pair recorded no movie frames (not run, or a tier without frames); the
    CLI reports it as a missing dataset."""


def load_frames(run, data_dir, tier: str) -> dict:
    """A run's movie frames in units of L: ``t_tilde``, and per frame the grains' (x, z, d)
    and the bar spheres' (x, z) about the hub.

    Raises
    ------
    FramesMissing
        The tier records no frames, or the run's ``frames.npz`` is not in the cache.
    """
    if run.frame_interval_t_tilde is None:
        raise FramesMissing(f"{run.mode} {run.size}: tier {tier!r} records no movie frames "
                            "(run.frame_interval_t_tilde; the paper tier does)")
    path = runner.wheel_scene(run, data_dir).folder / "frames.npz"
    if not path.is_file():
        raise FramesMissing(f"{run.mode} {run.size}: no frames at {path.name} in its run folder "
                            f"({path.parent}); run it with `replication launch --tier {tier} "
                            f"--modes {run.mode}`")
    L = run.bed.L
    with np.load(path) as fr:
        t, raw, bar = fr["t"], fr["grains"], fr["bar"]
    hub = np.nanmean(bar[:, 0, :], axis=1)  # [m] per frame
    grains = []
    for g, h in zip(raw, hub, strict=True):
        ok = np.isfinite(g[0])  # frames are NaN-padded to the largest grain count
        grains.append(((g[0][ok] - h) / L, g[1][ok] / L, 2 * g[2][ok] / L))
    return {"t_tilde": t / run.t_scale, "grains": grains,
            "bar": [((b[0] - h) / L, b[1] / L) for b, h in zip(bar, hub, strict=True)],
            "bar_d": run.sphere_diameter / L}


def _draw(ax, frame, bar, bar_d, colour):
    gx, gz, gd = frame
    ax.add_collection(EllipseCollection(gd, gd, 0.0, units="xy", offsets=np.c_[gx, gz],
                                        offset_transform=ax.transData, facecolor="0.75",
                                        edgecolor="0.45", linewidths=0.2))
    bd = np.full(len(bar[0]), bar_d)
    ax.add_collection(EllipseCollection(bd, bd, 0.0, units="xy", offsets=np.c_[bar[0], bar[1]],
                                        offset_transform=ax.transData, facecolor=colour,
                                        edgecolor="k", linewidths=0.2))


def render(frames: dict, runs: dict, out_stem, mode: str) -> list:
    """Write ``<out_stem>.gif`` (and ``.mp4`` with ffmpeg) of ``frames`` ({size: load_frames})
    at common t_tilde; return the files written."""
    n = min(len(f["t_tilde"]) for f in frames.values())
    fig, axes = subplots(1, 2, figsize=FIGSIZE)

    def update(k):
        for ax, size in zip(axes, ("small", "big"), strict=True):
            ax.clear()
            f = frames[size]
            _draw(ax, f["grains"][k], f["bar"][k], f["bar_d"], COLOURS[size])
            ax.set_xlim(*VIEW_L[0])
            ax.set_ylim(*VIEW_L[1])
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            r = runs[size]
            ax.set_title(f"{size}: L = {1e3 * r.bed.L:.1f} mm, g = {r.bed.g:g} m/s$^2$, "
                         f"$\\tilde t$ = {f['t_tilde'][k]:.1f}", fontsize=8)
        fig.suptitle(f"{mode} pair, in units of L about the hub", fontsize=9)

    anim = animation.FuncAnimation(fig, update, frames=range(0, n, STRIDE))
    written = [out_stem.with_suffix(".gif")]
    anim.save(written[0], writer=animation.PillowWriter(fps=FPS), dpi=DPI)
    if animation.writers.is_available("ffmpeg"):
        written.append(out_stem.with_suffix(".mp4"))
        anim.save(written[1], writer=animation.FFMpegWriter(fps=FPS), dpi=2 * DPI)
    return written


def pair_runs(ctx, mode: str) -> dict:
    """{size: WheelRunSpec} of the tier's pair of ``mode`` whose frames the movie draws: the runs
    its dataset ``dem_<mode>_<tier>.nc`` stores (``pair_summary.stored_runs``; their hashes name
    the run folders holding ``frames.npz``).  Only where that dataset is missing or unreadable
    (frames in the cache of a pair not yet assembled) the runs today's tables make."""
    try:
        return stored_runs(read_dataset(dataset_path(ctx.data_dir, mode, ctx.tier)))
    except DatasetError:
        return tiers.run_specs(ctx.tables, mode, ctx.tier)


def plot(ctx, mode: str) -> Section:
    """Render ``movie_<mode>`` from the tier's pair's frames (the runs of :func:`pair_runs`);
    its report section.

    Raises
    ------
    FramesMissing
        A run of the pair has no frames (the CLI exits 3 with the reason).
    """
    title = f"Movie: the {mode} pair"
    runs = pair_runs(ctx, mode)
    command = f"python -m replication figure movie_{mode} --tier {ctx.tier}"
    frames = {size: load_frames(r, ctx.data_dir, ctx.tier) for size, r in runs.items()}
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    written = render(frames, runs, ctx.fig_dir / f"movie_{mode}", mode)
    for path in written:
        ctx.log(f"wrote {path}")
    n = min(len(f["t_tilde"]) for f in frames.values())
    t_end = min(float(f["t_tilde"][n - 1]) for f in frames.values())
    step = STRIDE * runs["small"].frame_interval_t_tilde
    md = (f"{', '.join(f'`{p.name}`' for p in written)}: small (left) and big (right) at common "
          f"t~ from 0 to {t_end:.1f}, every {step:g} t~ ({math.ceil(n / STRIDE)} frames), grains "
          f"and bar in units of L about the hub; from the runs' `frames.npz` (tier "
          f"`{ctx.tier}`). Reproduce: `{command}`.")
    return Section(title, md, tuple(written))
