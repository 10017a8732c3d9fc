"""The report tables of the DEM studies across pairs: the overview, the seeds' phase partings,
the extreme cases and the two engines (the pulled pair's: ``study_tables.drawbar``).

Each function takes the rows a reduction of ``replication.dem`` gave (or the dataset it read)
and formats their cells; :func:`replication.report.markdown.table` lays them out.  What the
columns mean: ``docs/reading_the_report.md``.
"""
from __future__ import annotations

import math

from replication.dem import pair_summary, phase_fold

from .dem_pair import gap_text
from .markdown import table


def overview_table(rows: list[dict]) -> list[str]:
    """Every pair in a row (``pair_summary.summary`` with ``mode``, ``tier`` and ``dataset``)."""
    cells = [(r["mode"], r["tier"], f"`{r['dataset']}`", f"{r['f']:g}", f"{r['depth_L']:g}",
              "held" if r["held"] else "as built", r["seed"], f"{r['duration']:g}",
              f"{r['pull']:g}", r["half_turns"], f"{r['P']['ratio']:.3f}",
              f"{r['P']['mean_diff_over_rms']:+.3f}", f"{r['V']['ratio']:.3f}",
              f"{r['V']['mean_diff_over_rms']:+.3f}", gap_text(*r["hub_gap"])) for r in rows]
    return table(("mode", "tier", "dataset", "f", "bed depth [L]", "beds", "seed", "run t~",
                  "pull F~", "half turns", "P~ big/small", "(<P~>_b - <P~>_s) / RMS_s",
                  "V~ big/small", "(<V~>_b - <V~>_s) / RMS_s", "hub gap"), cells)


def inside_line(rows: list[dict], band: float) -> str:
    """The rows within ``band`` of 1 in both ratios, by their labels."""
    inside = [r["label"] for r in pair_summary.within_band(rows, band)]
    return "Within the band in both power and velocity: " + ("; ".join(inside) or "none") + "."


def parting_table(panels: dict) -> list[str]:
    """Per (tier, mode) of ``panels`` ({(tier, mode): ``phase_fold.fold``}), the widest
    parting of P~ and V~ and how many blocks part beyond ``phase_fold.PARTING``."""
    rows = []
    for (tier, mode), f in panels.items():
        cells = []
        for q in ("P_tilde", "V_tilde"):
            p, phase, n = phase_fold.widest_parting(f["mean"], q)
            cells += (["none (no seed spread)", "-"] if math.isnan(p)
                      else [f"{p:+.2f} ({phase:.2f})", f"{n} of {phase_fold.PARTS}"])
        rows.append((tier, mode, f["seeds"], f["half_turns"], *cells))
    beyond = f"{phase_fold.PARTING:g}"
    return table(("tier", "mode", "seeds", "half turns", "P~: widest parting (phase)",
                  f"P~: blocks beyond {beyond}", "V~: widest parting (phase)",
                  f"V~: blocks beyond {beyond}"), rows)


def extremes_table(ds) -> list[str]:
    """One row per case of ``dem_extremes.nc``: inputs, how the run ended, whether it stayed
    finite, the energy excess over the motor's work, the grains removed and the wall time."""
    rows = []
    for c in ds["case"].values:
        s = ds.sel(case=c)
        w = float(s["motor_work"])
        rows.append((c, f"{float(s['stiffness_factor']):g}", f"{float(s['g']):g}",
                     f"{float(s['M']):.3g}", f"{float(s['omega']):.3g}", f"{float(s['dt']):.3g}",
                     str(s["stop_reason"].values), "yes" if int(s["finite"]) else "NO",
                     f"{w:.3g}", f"{float(s['energy_excess']) / w:+.3f}",
                     int(s["removed_grains"]), f"{float(s['run_wall_time']) / 60:.1f}"))
    return table(("case", "f", "g [m/s^2]", "M [kg]", "omega [rad/s]", "dt [s]", "ended by",
                  "finite", "motor work [J]", "excess / work", "removed grains", "wall [min]"),
                 rows)


def _measures(m) -> tuple[str, str, str]:
    if m is None:
        return ("n/a",) * 3
    return (f"{100 * m['mean_rel']:+.1f} %", f"{m['mean_over_rms']:+.3f}",
            f"{m['curve_rms']:.3f}")


def engines_table(rows: list[dict]) -> list[str]:
    """The engine difference beside the seed noise (``engine_compare.differences``)."""
    cells = [(r["case"], r["size"], r["q"].replace("_tilde", "~"), *_measures(r["engine"]),
              *_measures(r["noise"])) for r in rows]
    return table(("case", "size", "quantity", "engine: mean", "engine: mean / RMS",
                  "engine: curve", "noise: mean", "noise: mean / RMS", "noise: curve"), cells)


def speeds_table(rows: list[dict]) -> list[str]:
    """Each engine's particle-steps per second and their ratio (``engine_compare.speeds``)."""
    cells = [(r["case"], r["size"], f"{r['lammps']:.3g}", f"{r['yade']:.3g}",
              f"{r['lammps'] / r['yade']:.1f}") for r in rows]
    return table(("case", "size", "LAMMPS", "YADE", "ratio"), cells)
