"""Errors of the fidelity ladder's rungs against the reference rung.

For one mode and size, a rung's curve X(t_tilde) (X = P_tilde or V_tilde) is compared with the
reference rung's over the study window (every sample, t_tilde in (0, duration]), sample by
sample (every rung samples at the same t_tilde, to within ``SAMPLE_TOLERANCE`` of the interval):

- ``mean_rel``: (<X> - <X>_ref) / |<X>_ref|, the relative error of the window mean;
- ``mean_over_rms``: (<X> - <X>_ref) / RMS(X_ref), the same in units of the reference curve's
  size, well conditioned when the mean is small against the curve's swings (the walking bar's
  power changes sign);
- ``curve_rms``: RMS(X - X_ref) / RMS(X_ref), the time-resolved discrepancy.

Run-to-run noise: the same measures between the seed-2 and seed-1 runs of one stiffness; an
error below the noise is not resolved by these runs.  Cost: the wall time of the run on one
core, and its particle-steps.
"""
from __future__ import annotations

import numpy as np

QUANTITIES = ("P_tilde", "V_tilde")
#: Largest drift between two rungs' sample times, as a fraction of the sample interval [-].
SAMPLE_TOLERANCE = 0.05


def _finite(t, y):
    """The samples where both the time and the value are finite (a run pads with NaN)."""
    ok = np.isfinite(t) & np.isfinite(y)
    return t[ok], y[ok]


def _curves(ds, rung, mode, size, name):
    return _finite(ds["t_tilde"].sel(rung=rung, mode=mode, size=size).values,
                   ds[name].sel(rung=rung, mode=mode, size=size).values)


def compare(ds, rung, other, mode, size, name, t_max: float | None = None) -> dict:
    """The error measures of ``rung`` against ``other`` for one curve (see module docstring),
    over the shorter run's length, or over t_tilde <= ``t_max`` if given."""
    t, y = _curves(ds, rung, mode, size, name)
    t0, y0 = _curves(ds, other, mode, size, name)
    return compare_series(t, y, t0, y0, t_max, what=f"rung {rung!r} against {other!r} "
                                                    f"({mode} {size})")


def compare_run(pair, ds, other, size, name, t_max: float | None = None) -> dict:
    """The error measures of one test of a DEM pair dataset (``dem_<mode>_<tier>.nc``: its
    ``t_tilde`` and ``name`` along ``sample``) against rung ``other`` of the ladder ``ds``, over
    the shorter run's length or t_tilde <= ``t_max``: a tier's own run read as a rung."""
    t, y = _finite(pair["t_tilde"].sel(size=size).values, pair[name].sel(size=size).values)
    mode = pair.attrs["mode"]
    t0, y0 = _curves(ds, other, mode, size, name)
    return compare_series(t, y, t0, y0, t_max,
                          what=f"the {pair.attrs.get('tier', '?')} {mode} {size} run against "
                               f"rung {other!r}")


def compare_series(t, y, t0, y0, t_max: float | None = None, what: str = "curve") -> dict:
    """The error measures of the curve ``y(t)`` against the reference ``y0(t0)``, sample by
    sample over the shorter of the two or t_tilde <= ``t_max`` (``what`` names them in errors)."""
    n = min(len(t), len(t0))
    if n < 2:
        raise ValueError(f"{what}: fewer than 2 samples")
    # rungs with other steps round the sample interval to whole steps differently: their samples
    # may drift by a few steps, which must stay small against the interval
    drift_allowed = SAMPLE_TOLERANCE * float(np.median(np.diff(t0[:n])))
    if np.max(np.abs(t[:n] - t0[:n])) > drift_allowed:
        raise ValueError(f"{what}: the two sample at different t_tilde; the study needs a "
                         "common sample interval")
    y, y0 = y[:n], y0[:n]
    if t_max is not None:  # a sample that rounds past t_max by a few steps is still inside
        keep = t0[:n] <= t_max + drift_allowed
        if keep.sum() < 2:
            raise ValueError(f"t_max: {t_max!r} leaves fewer than 2 samples of {what}; give "
                             "a t_max beyond the second sample")
        y, y0 = y[keep], y0[keep]
    mean, mean0 = float(y.mean()), float(y0.mean())
    rms0 = float(np.sqrt(np.mean(y0**2)))
    return {"mean": mean, "mean_ref": mean0,
            "mean_rel": (mean - mean0) / abs(mean0) if mean0 != 0 else float("nan"),
            "mean_over_rms": (mean - mean0) / rms0 if rms0 > 0 else float("nan"),
            "curve_rms": float(np.sqrt(np.mean((y - y0) ** 2))) / rms0 if rms0 > 0 else float("nan")}


def has_run(ds, rung, mode, size) -> bool:
    """The dataset holds the run (a run whose bed did not settle is all NaN; a rung the
    dataset predates is not there)."""
    if rung not in ds["rung"].values:
        return False
    return bool(np.isfinite(ds["P_tilde"].sel(rung=rung, mode=mode, size=size).values).sum() >= 2)


def table(ds, ref: str | None = None) -> list[dict]:
    """One row per (rung, mode, size) present: cost and the errors of P_tilde and V_tilde
    against ``ref`` (default: the dataset's ``reference_rung``) over the shorter run's length."""
    ref = ds.attrs["reference_rung"] if ref is None else ref
    rows = []
    for rung in ds["rung"].values:
        for mode in ds["mode"].values:
            for size in ds["size"].values:
                if not (has_run(ds, rung, mode, size) and has_run(ds, ref, mode, size)):
                    continue
                sel = dict(rung=rung, mode=mode, size=size)
                row = {"rung": str(rung), "mode": str(mode), "size": str(size),
                       "group": str(ds["group"].sel(rung=rung).values),
                       "stiffness_factor": float(ds["stiffness_factor"].sel(rung=rung)),
                       "wall_s": float(ds["run_wall_time"].sel(**sel)),
                       "grains": float(ds["n_grains"].sel(**sel)),
                       "particle_steps": float(ds["n_grains"].sel(**sel) * ds["n_steps"].sel(**sel))}
                for q in QUANTITIES:
                    row[q] = compare(ds, rung, ref, mode, size, q)
                rows.append(row)
    return rows


def seed_noise(ds, mode, size, stiffness_factor, t_max: float | None = None) -> dict | None:
    """Seed-2 against seed-1 at one stiffness, per quantity (over t_tilde <= ``t_max`` if
    given); None if the ladder lacks the pair."""
    f = ds["stiffness_factor"].values
    seed = ds["seed"].values
    group = ds["group"].values
    base = [r for r, ff, s, g in zip(ds["rung"].values, f, seed, group, strict=True)
            if ff == stiffness_factor and s == 1 and g == "stiffness"]
    other = [r for r, ff, s in zip(ds["rung"].values, f, seed, strict=True)
             if ff == stiffness_factor and s == 2]
    if not base or not other:
        return None
    if not (has_run(ds, base[0], mode, size) and has_run(ds, other[0], mode, size)):
        return None
    return {q: compare(ds, other[0], base[0], mode, size, q, t_max) for q in QUANTITIES}


def pair_ratio(ds, rung, mode) -> dict:
    """Big over small window means of P_tilde and V_tilde on one rung (the paper's claim: 1)."""
    out = {}
    if not (has_run(ds, rung, mode, "small") and has_run(ds, rung, mode, "big")):
        return {q: float("nan") for q in QUANTITIES}
    for q in QUANTITIES:
        _, ys = _curves(ds, rung, mode, "small", q)
        _, yb = _curves(ds, rung, mode, "big", q)
        n = min(len(ys), len(yb))
        out[q] = float(yb[:n].mean() / ys[:n].mean())
    return out
