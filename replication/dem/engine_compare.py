"""LAMMPS against YADE from one bed, beside the seed noise: reductions of the cross-engine runs.

The dataset of :mod:`replication.runs.dem_cross_engine` holds, per case and size, three runs of
one pair: ``lammps`` (the reference: LAMMPS on a LAMMPS bed), ``yade`` (YADE on the same bed,
read from its engine-neutral ``bed.npz``) and ``lammps_seed2`` (LAMMPS on the next seed's bed).
The engine difference is ``yade`` against ``lammps``, the seed noise ``lammps_seed2`` against
``lammps``, each in the measures of :func:`replication.dem.fidelity_error.compare_series`; an
engine difference below the noise is not resolved by these runs.
"""
from __future__ import annotations

import numpy as np

from .fidelity_error import QUANTITIES, compare_series

#: The reference run and the runs compared with it, by the name of the comparison.
REFERENCE = "lammps"
COMPARED = (("engine", "yade"), ("noise", "lammps_seed2"))
#: The runs whose speed is compared (particle-steps per second of one process).
ENGINES = ("lammps", "yade")


def curve(ds, case, run, size, quantity) -> tuple[np.ndarray, np.ndarray]:
    """``(t_tilde, values)`` of one run's ``quantity``, its finite samples only."""
    sel = dict(case=case, run=run, size=size)
    t, y = ds["t_tilde"].sel(**sel).values, ds[quantity].sel(**sel).values
    ok = np.isfinite(t) & np.isfinite(y)
    return t[ok], y[ok]


def differences(ds) -> list[dict]:
    """One row per (case, size, quantity) whose reference run has two samples or more.

    Returns
    -------
    list of dict
        ``case``, ``size``, ``q`` (the quantity's variable name), and per comparison of
        :data:`COMPARED` (``engine``, ``noise``) the ``compare_series`` measures, or ``None``
        where the compared run has fewer than two samples.
    """
    rows = []
    for case in ds["case"].values:
        for size in ds["size"].values:
            for q in QUANTITIES:
                ref = curve(ds, case, REFERENCE, size, q)
                if len(ref[0]) < 2:
                    continue
                row = {"case": str(case), "size": str(size), "q": q}
                for name, other in COMPARED:
                    t, y = curve(ds, case, other, size, q)
                    row[name] = (compare_series(t, y, *ref, what=f"{case} {size} {other}")
                                 if len(t) >= 2 else None)
                rows.append(row)
    return rows


def speeds(ds) -> list[dict]:
    """Per (case, size), each engine's particle-steps per second [1/s] as the runs ran (the
    cores were shared, so only ``nox -s bench`` gives a side-by-side ratio).

    Returns
    -------
    list of dict
        ``case``, ``size`` and one rate per engine of :data:`ENGINES`, keyed by its run name.
    """
    out = []
    for case in ds["case"].values:
        for size in ds["size"].values:
            row = {"case": str(case), "size": str(size)}
            for run in ENGINES:
                s = ds.sel(case=case, run=run, size=size)
                row[run] = float(s["n_grains"] * s["n_steps"] / s["run_wall_time"])
            out.append(row)
    return out
