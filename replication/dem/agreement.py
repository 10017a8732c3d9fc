"""Agreement of a DEM pair: steady means, their ratios and a time-resolved discrepancy.

Steady window (the same in t_tilde for both tests, which share g_tilde and so the bar's period):
the bar is symmetric, so the motion repeats every half turn, T_half = pi / omega, i.e.
pi sqrt(g_tilde) in t_tilde.  The window is the last k whole half turns of the shorter run,
k = max(1, floor((t_end - t_transient) / T_half)), with t_transient = 5 for walking and
trudging (the drop and the first contact; the paper sees no slow acceleration in these modes) and 15 for skipping (the paper: skipping accelerates
from t_tilde = 0 to about 15).  Means over whole periods do not depend on the phase.

When a mean is small against the curve's own spread (the walking bar's power changes sign
within a half turn), the ratio of means is ill-conditioned; the difference of the means over the
RMS of the small curve is reported beside it.

Where the curves part (``phase_means``): the steady window cut into equal parts of the half
turn (folded over its half turns), with the means of P_tilde, V_tilde and the hub height z/L
of each test per part; the difference of the P_tilde means over the small curve's steady RMS
says which part of the cycle carries the steady means' difference.

Time-resolved discrepancy: the big test's curve is interpolated onto the small test's samples
inside the window; reported are the RMS of the difference over the RMS of the small curve and
the same for curves smoothed over one half turn (a running mean), which removes the impulsive
contact noise that no two granular beds share.
"""
from __future__ import annotations

import math

import numpy as np

TRANSIENT_T_TILDE = {"walking": 5.0, "trudging": 5.0, "skipping": 15.0}

#: [-] the pairs' claim: big/small ratios of the steady means within 3 % of 1 (the target
#: for walking and trudging, after the paper's Table I slopes, ``claims.slope_tolerance``)
CLAIM_TOLERANCE = 0.03


def steady_window(ds) -> tuple[float, float, int, float]:
    """(start, end, k half turns, T_half) of the steady window, in t_tilde."""
    g_t = float(ds["g_tilde"].sel(size="small"))
    T_half = math.pi * math.sqrt(g_t)
    t_end = float(min(np.nanmax(ds["t_tilde"].sel(size=s).values) for s in ("small", "big")))
    t0 = TRANSIENT_T_TILDE.get(ds.attrs.get("mode", ""), 0.0)
    k = max(1, int(math.floor((t_end - t0) / T_half)))
    start = max(0.0, t_end - k * T_half)
    return start, t_end, k, T_half


def _series(ds, name, size):
    t = ds["t_tilde"].sel(size=size).values
    y = ds[name].sel(size=size).values
    ok = np.isfinite(t) & np.isfinite(y)
    return t[ok], y[ok]


def _running_mean(t, y, width):
    if len(t) < 2:
        return y
    n = min(len(y), max(1, int(round(width / np.median(np.diff(t))))))
    kernel = np.ones(n) / n
    return np.convolve(y, kernel, mode="same")


def agreement(ds) -> dict:
    """Steady means per size, big/small ratios and discrepancies for P_tilde and V_tilde."""
    start, end, k, T_half = steady_window(ds)
    out = {"window": (start, end), "half_turns": k, "T_half": T_half}
    for name in ("P_tilde", "V_tilde"):
        ts, ys = _series(ds, name, "small")
        tb, yb = _series(ds, name, "big")
        sel_s = (ts > start) & (ts <= end)
        sel_b = (tb > start) & (tb <= end)
        ms, mb = float(ys[sel_s].mean()), float(yb[sel_b].mean())
        yb_on_s = np.interp(ts, tb, yb)
        diff = (yb_on_s - ys)[sel_s]
        rms_rel = float(np.sqrt(np.mean(diff**2)) / np.sqrt(np.mean(ys[sel_s] ** 2)))
        sm_s = _running_mean(ts, ys, T_half)
        sm_b = _running_mean(ts, yb_on_s, T_half)
        inner = sel_s & (ts > start + 0.5 * T_half) & (ts < end - 0.5 * T_half)
        if inner.sum() < 3:
            inner = sel_s
        sm_rel = float(np.sqrt(np.mean((sm_b - sm_s)[inner] ** 2))
                       / np.sqrt(np.mean(sm_s[inner] ** 2)))
        rms_s = float(np.sqrt(np.mean(ys[sel_s] ** 2)))
        out[name] = {"small": ms, "big": mb, "ratio": mb / ms if ms != 0 else float("nan"),
                     "mean_diff_over_rms": (mb - ms) / rms_s if rms_s > 0 else float("nan"),
                     "rms_rel": rms_rel, "smoothed_rms_rel": sm_rel}
    return out


def _mean_where(y, selected) -> float:
    """Mean of ``y`` over the samples ``selected`` (a boolean mask); NaN if there are none."""
    return float(y[selected].mean()) if selected.any() else float("nan")


def phase_means(ds, parts: int = 6) -> list[dict]:
    """Means of P_tilde, V_tilde and z/L per size in each ``parts``-th of the half turn, over
    the steady window (its k half turns folded onto one).

    Each row: ``phase`` (j / parts, the block's start as a fraction of the half turn), ``start``
    and ``end`` [t_tilde] of its first block, and per quantity ``q`` in P_tilde, V_tilde,
    z_over_L and size ``s``, ``"<q>_<s>"``; ``dP_over_rms`` is (<P~>_b - <P~>_s) / RMS_s with
    RMS_s the small P~'s RMS over the window, so that the rows average to
    ``agreement(ds)["P_tilde"]["mean_diff_over_rms"]`` (to the unevenness of the sampling).
    """
    if not (isinstance(parts, int) and parts >= 1):
        raise ValueError(f"parts: {parts!r}; give a whole number of blocks per half turn >= 1")
    start, end, k, T_half = steady_window(ds)
    ts, ps = _series(ds, "P_tilde", "small")
    rms_s = float(np.sqrt(np.mean(ps[(ts > start) & (ts <= end)] ** 2)))
    width = T_half / parts
    rows = []
    for j in range(parts):
        row = {"phase": j / parts, "start": start + j * width, "end": start + (j + 1) * width}
        for name in ("P_tilde", "V_tilde", "z_over_L"):
            for size in ("small", "big"):
                t, y = _series(ds, name, size)
                phase = np.floor((t - start) / width).astype(int) % parts
                row[f"{name}_{size}"] = _mean_where(y, (t > start) & (t <= end) & (phase == j))
        row["dP_over_rms"] = (row["P_tilde_big"] - row["P_tilde_small"]) / rms_s
        rows.append(row)
    return rows


def half_turn_means(ds) -> list[dict]:
    """The steady means of each half turn of the steady window, per size, and their ratios.

    Each row: ``start`` and ``end`` [t_tilde] of the half turn and, for q in P_tilde and
    V_tilde, ``"<q>_small"``, ``"<q>_big"`` and ``"<q>_ratio"`` (big / small).  With k half
    turns in the window, the spread of the k ratios is the scatter of a one-half-turn mean
    on one bed, which ``agreement`` averages down by k.
    """
    start, end, k, T_half = steady_window(ds)
    rows = []
    for j in range(k):
        a, b = start + j * T_half, start + (j + 1) * T_half
        row = {"start": a, "end": b}
        for name in ("P_tilde", "V_tilde"):
            for size in ("small", "big"):
                t, y = _series(ds, name, size)
                row[f"{name}_{size}"] = _mean_where(y, (t > a) & (t <= b))
            small = row[f"{name}_small"]
            row[f"{name}_ratio"] = row[f"{name}_big"] / small if small != 0 else float("nan")
        rows.append(row)
    return rows


def half_turns_needed(ratios, tolerance: float = CLAIM_TOLERANCE) -> dict:
    """How many half turns a steady mean needs for its big/small ratio to be known to
    ``tolerance``, from the scatter of the one-half-turn ratios of one long pair.

    Treats the half turns as independent draws: with sample s.d. ``sd`` (ddof 1) of the k
    ratios, the mean of k has standard error sd / sqrt(k), and a standard error of
    ``tolerance`` takes n = ceil((sd / tolerance)^2) half turns.  Neighbouring half turns on one
    bed may be correlated, so n is a lower bound on what a claim "within tolerance" costs.

    Returns ``{"k", "sd", "standard_error", "needed"}``; raises ValueError for fewer than two
    finite ratios (no scatter to measure) or a tolerance that is not positive.
    """
    r = np.asarray(ratios, float)
    r = r[np.isfinite(r)]
    if r.size < 2:
        raise ValueError(f"ratios: {r.size} finite half-turn ratio(s); the scatter needs at "
                         "least two (run the pair over a longer window)")
    if not tolerance > 0:
        raise ValueError(f"tolerance: {tolerance!r}; give a positive standard error to reach")
    sd = float(np.std(r, ddof=1))
    return {"k": int(r.size), "sd": sd, "standard_error": sd / math.sqrt(r.size),
            "needed": max(1, math.ceil((sd / tolerance) ** 2))}


def slope_through_origin(small, big) -> float:
    """Least-squares slope of big = a * small through the origin."""
    s = np.asarray(small, float)
    b = np.asarray(big, float)
    return float((s * b).sum() / (s * s).sum())


def departure(short, long, size: str, name: str = "P_tilde") -> tuple[float, float]:
    """(largest |long - short| over the RMS of ``short``, the first t_tilde where it exceeds
    1e-6 of that RMS, or nan) for one size's ``name`` over the samples both runs hold."""
    ts = short["t_tilde"].sel(size=size).values
    ys = short[name].sel(size=size).values
    tl = long["t_tilde"].sel(size=size).values
    yl = long[name].sel(size=size).values
    ok_s, ok_l = np.isfinite(ts) & np.isfinite(ys), np.isfinite(tl) & np.isfinite(yl)
    n = min(ok_s.sum(), ok_l.sum())
    ts, ys, tl, yl = ts[ok_s][:n], ys[ok_s][:n], tl[ok_l][:n], yl[ok_l][:n]
    if n == 0 or not np.allclose(ts, tl, rtol=0.0, atol=1e-9 * max(1.0, float(ts[-1]))):
        return float("nan"), float("nan")
    rms = float(np.sqrt(np.mean(ys**2)))
    gap = np.abs(yl - ys) / rms
    over = np.flatnonzero(gap > 1e-6)
    return float(gap.max()), float(ts[over[0]]) if over.size else float("nan")
