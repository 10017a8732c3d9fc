"""Turn the raw arrays of a pair's two YADE runs into one dataset ``data/dem_<mode>_<tier>.nc``.

Layout: dimensions ``size`` ("small", "big") and ``sample`` (the fixed-interval samples; the two
runs have the same interval in t_tilde, so sample k is at nearly the same t_tilde in both; the
shorter run is padded with NaN).  ``time`` [s] and ``t_tilde`` [-] are 2D coordinates
(size, sample) because the two tests run on different clocks.  Dimensional series: hub ``x``,
``z`` [m], ``angle`` [rad], ``V`` (instantaneous) and ``V_mean`` (mean over the interval ending at
the sample) [m/s], ``T_y`` (interval mean) [N m], ``P`` = -omega T_y [W]; dimensionless:
``P_tilde`` = P / (M g sqrt(L g)), ``V_tilde`` = V_mean / sqrt(L g), ``x_over_L``, ``z_over_L``.
Inputs per size: ``g``, ``L``, ``M``, ``omega``, ``rho_tilde``, ``g_tilde``, ``drawbar_force``
(0 unless the pair is pulled; attribute ``drawbar_ratio`` = F_d / (M g), Eq. 9).  Snapshots for panel
(a): grain and wheel positions (size, snapshot, grain | member), NaN-padded.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from replication.dem.engines.schema import WHEEL_SERIES
from replication.scaling import P_tilde, V_tilde, g_tilde, rho_tilde, t_tilde
from replication.vocabulary import SIZES

#: The dimensional series a pair's dataset keeps, with their units (the result schema's).
SERIES_UNITS = {k: WHEEL_SERIES[k] for k in ("x", "z", "angle", "V", "V_mean", "T_y", "P")}


def load_result(path: Path) -> dict:
    """The arrays and metadata of one ``result.npz``."""
    with np.load(path) as d:
        out = {k[len("series_"):]: d[k] for k in d.files if k.startswith("series_")}
        out["snaps"] = {k[len("snap_"):]: d[k] for k in d.files if k.startswith("snap_")}
        out["meta"] = json.loads(str(d["meta_json"]))
    return out


def run_trace(result_path: Path, meta: dict) -> tuple[int, int]:
    """Whether a run was resumed, and in how many segments it ran: ``(resumed, segments)``.

    ``segments`` counts the process starts in the ``log.jsonl`` beside ``result_path`` since
    the last fresh start (1: uninterrupted; each resume from a checkpoint adds one), 0 when the
    log is not there. ``resumed`` is 1 when the result says so or there was more than one
    segment. The result's ``wall_time_s`` already adds the segments' wall times up to each
    one's last checkpoint. A test taken from a committed dataset
    (``replication.dem.committed_runs``) has no log; its ``segments`` are in its metadata.
    """
    segments = 0
    try:
        lines = (Path(result_path).parent / "log.jsonl").read_text(errors="replace").splitlines()
    except OSError:
        lines = []
    for line in lines:
        if '"start"' not in line:
            continue
        try:
            event = json.loads(line)
        except ValueError:  # a line cut by a kill
            continue
        if isinstance(event, dict) and event.get("event") == "start":
            segments = segments + 1 if event.get("resumed") else 1
    if not lines:
        segments = int(meta.get("segments", 0))
    return int(bool(meta.get("resumed")) or segments > 1), segments


def unpack_snapshot(v: np.ndarray) -> dict:
    """One snapshot of ``bar_wheel.py``, packed as [t, n, m, x(n), z(n), r(n), wx(m), wz(m)].

    Returns
    -------
    dict
        ``t`` [s]; grain ``x``, ``z``, ``r`` and bar-sphere ``wx``, ``wz`` [m].
    """
    n, m = int(v[1]), int(v[2])
    body = v[3:]
    return {"t": float(v[0]), "x": body[:n], "z": body[n: 2 * n], "r": body[2 * n: 3 * n],
            "wx": body[3 * n: 3 * n + m], "wz": body[3 * n + m: 3 * n + 2 * m]}


def dimensionless_series(result: dict, g: float, L: float, M: float) -> dict:
    """``t_tilde``, ``P_tilde`` and ``V_tilde`` of one run's ``load_result`` (Eqs. 1, 4)."""
    return {"t_tilde": t_tilde(result["t"], g, L), "P_tilde": P_tilde(result["P"], M, g, L),
            "V_tilde": V_tilde(result["V_mean"], g, L)}


def _pad(arrays, fill=np.nan):
    n = max(len(a) for a in arrays)
    out = np.full((len(arrays), n), fill, dtype=float)
    for i, a in enumerate(arrays):
        out[i, : len(a)] = a
    return out


def _snapshots(results, keys):
    """Grain/wheel positions (size, snapshot, item) from the packed snapshot vectors."""
    grains = {"x": [], "z": [], "r": []}
    wheel = {"x": [], "z": []}
    times = []
    for res in results:
        per = {k: [] for k in ("gx", "gz", "gr", "wx", "wz", "t")}
        for key in keys:
            v = res["snaps"].get(key)
            if v is None:
                for k in per:
                    per[k].append(np.array([np.nan]))
                continue
            snap = unpack_snapshot(v)
            per["t"].append(np.array([snap["t"]]))
            for key, name in (("gx", "x"), ("gz", "z"), ("gr", "r"), ("wx", "wx"), ("wz", "wz")):
                per[key].append(snap[name])
        grains["x"].append(per["gx"])
        grains["z"].append(per["gz"])
        grains["r"].append(per["gr"])
        wheel["x"].append(per["wx"])
        wheel["z"].append(per["wz"])
        times.append([a[0] for a in per["t"]])

    def cube(lists):
        n = max(len(a) for sub in lists for a in sub)
        out = np.full((len(lists), len(keys), n), np.nan)
        for i, sub in enumerate(lists):
            for j, a in enumerate(sub):
                out[i, j, : len(a)] = a
        return out

    return grains, wheel, np.array(times), cube


def assemble(mode: str, tier: str, runs: dict, result_paths: dict) -> tuple[xr.Dataset, float]:
    """Dataset of one pair and the total wall time [s] of its runs.

    Parameters
    ----------
    runs : dict
        ``{"small": WheelRunSpec, "big": WheelRunSpec}``; or one of the two, for a test
        finished before its pair (``replication.dem.committed_runs.write_test``).
    result_paths : dict
        ``{"small": Path, "big": Path}`` of the runs' ``result.npz`` (the same sizes).
    """
    sizes = [s for s in SIZES if s in runs]
    results = [load_result(Path(result_paths[s])) for s in sizes]
    specs = [runs[s] for s in sizes]
    coords = {"size": ("size", sizes, {"units": "1", "long_name": "test of the pair"})}
    time = _pad([r["t"] for r in results])
    coords["time"] = (("size", "sample"), time, {"units": "s", "long_name": "time since release"})
    g = np.array([s.bed.g for s in specs])
    L = np.array([s.bed.L for s in specs])
    M = np.array([s.M for s in specs])
    om = np.array([s.omega for s in specs])
    coords["t_tilde"] = (("size", "sample"), t_tilde(time, g[:, None], L[:, None]),
                         {"units": "1", "long_name": "t sqrt(g/L)"})
    data = {}
    for k, u in SERIES_UNITS.items():
        data[k] = (("size", "sample"), _pad([r[k] for r in results]), {"units": u})
    data["x"][2]["long_name"] = "hub x"
    data["z"][2]["long_name"] = "hub z (free surface at 0)"
    data["T_y"][2]["long_name"] = "torque on the bar about +y, mean over the sample interval"
    data["P"][2]["long_name"] = "motor power -omega T_y, mean over the sample interval"
    data["V_mean"][2]["long_name"] = "hub x-velocity, mean over the sample interval"
    P = data["P"][1]
    Vm = data["V_mean"][1]
    data["P_tilde"] = (("size", "sample"), P_tilde(P, M[:, None], g[:, None], L[:, None]),
                       {"units": "1", "long_name": "P / (M g sqrt(L g))"})
    data["V_tilde"] = (("size", "sample"), V_tilde(Vm, g[:, None], L[:, None]),
                       {"units": "1", "long_name": "V_mean / sqrt(L g)"})
    data["x_over_L"] = (("size", "sample"), data["x"][1] / L[:, None], {"units": "1"})
    data["z_over_L"] = (("size", "sample"), data["z"][1] / L[:, None], {"units": "1"})
    for name, v, u in (("g", g, "m s-2"), ("L", L, "m"), ("M", M, "kg"), ("omega", om, "rad s-1")):
        data[name] = ("size", v, {"units": u})
    D = np.array([s.sphere_diameter for s in specs])  # the exact twin's big bar has D x r
    rho = np.array([s.bed.contact.density for s in specs])
    data["rho_tilde"] = ("size", rho_tilde(rho, D, L, M), {"units": "1", "long_name": "rho D L^2 / M"})
    data["drawbar_force"] = ("size", np.array([s.drawbar_force for s in specs]),
                             {"units": "N", "long_name": "constant backward pull on the hub (Eq. 9)"})
    data["g_tilde"] = ("size", g_tilde(g, L, om), {"units": "1", "long_name": "g / (L omega^2)"})
    meta = [r["meta"] for r in results]
    data["removed_grains"] = ("size", np.array([m["removed_grains"] for m in meta]), {"units": "1"})
    data["n_grains"] = ("size", np.array([m["n_grains_end"] for m in meta]), {"units": "1"})
    data["run_wall_time"] = ("size", np.array([m["wall_time_s"] for m in meta]), {
        "units": "s", "long_name": "wall time of the run, summed over its segments"})
    trace = [run_trace(Path(result_paths[s]), m) for s, m in zip(sizes, meta, strict=True)]
    data["resumed"] = ("size", np.array([t[0] for t in trace], dtype=np.int8), {
        "units": "1", "long_name": "1 if the run was resumed from a checkpoint after a stop"})
    data["run_segments"] = ("size", np.array([t[1] for t in trace], dtype=np.int32), {
        "units": "1", "long_name": "process starts of the run (1: uninterrupted; 0: no log kept)"})
    data["dt"] = ("size", np.array([m["dt"] for m in meta]), {"units": "s"})
    keys = [f"{t:g}" for t in specs[0].snapshot_t_tilde]
    grains, wheel, times, cube = _snapshots(results, keys)
    coords["snapshot"] = ("snapshot", np.array(specs[0].snapshot_t_tilde),
                          {"units": "1", "long_name": "requested t_tilde of the snapshot"})
    data["snapshot_time"] = (("size", "snapshot"), times, {"units": "s"})
    for k in ("x", "z", "r"):
        data[f"snap_grain_{k}"] = (("size", "snapshot", "grain"), cube(grains[k]), {"units": "m"})
    for k in ("x", "z"):
        data[f"snap_wheel_{k}"] = (("size", "snapshot", "member"), cube(wheel[k]), {"units": "m"})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({"mode": mode, "tier": tier, "drawbar_ratio": specs[0].drawbar_ratio})
    for size, spec, m in zip(sizes, specs, meta, strict=True):
        ds.attrs[f"stop_reason_{size}"] = str(m["stop_reason"])
        ds.attrs[f"run_spec_hash_{size}"] = spec.hash
    for size, m in zip(sizes, meta, strict=True):
        if "taken_from" in m:  # replication.dem.committed_runs
            ds.attrs[f"{size}_taken_from"] = str(m["taken_from"])
    return ds, float(sum(m["wall_time_s"] for m in meta))
