"""The 72 runs of Table I in the RFT model (Fig. 4), the xi study and the numerical convergence.

Each of the 36 Table I driving combinations (3 pairs x 3 mass pairs x 4 speed pairs) is run for
its big and its small wheel with :func:`rft_model.simulate_batch`, in the effective gravity of the
pair (Eq. 6) and with one medium constant ``xi`` for both wheels (the grains feel Earth gravity in
the lab, so q = 1 within a pair). Outputs, all under ``ctx.data_dir``:

* ``fig4_table1_rft.nc``: dims (pair, mass_pair, omega_pair, size), dimensional and dimensionless
  steady means, inputs and groups; the six slopes of <X_b> against <X_s> (least squares through
  the origin), the same for the big inputs recomputed to be exactly scaled from the small ones
  (``*_exact``), the wall time of the 72-run batch.
* ``rft_xi_sensitivity.nc``: the six slopes at xi/2, xi, 2 xi.
* ``rft_convergence.nc``: the change of every run's means when the step and the element count
  are halved, and an error-against-run-time table (step and element count against wall time and
  the error against a refined reference).
* ``rft_stability.nc``: lug and cylinder wheels over four decades of rho_tilde and g_tilde
  (finite results, energy balance, validity flags and the warnings raised).

Reproduce: ``python -m replication figure 4`` (or ``nox -s fig4``); add ``--force`` to
recompute. Cost on one core: about 10 s per 72-run batch at the defaults, about 3 min in all.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import xarray as xr

import rft_model
from replication.datasets import code_fingerprint, ensure_dataset, read_dataset
from replication.executor import map_runs
from replication.scaling import scaled_twin

# Parameters: numerical settings of the Table I runs (justified in data/rft_convergence.nc)
LUG = {"periods": 12, "discard_periods": 6, "steps_per_period": 100}  # quarter turns
CYLINDER = {"periods": 3, "discard_periods": 1, "steps_per_period": 50}  # whole turns
ELEMENTS_PER_L = 48  # surface elements per length L (24 -> 48 moved a lug mean by 0.19 %)
V_REG_FRACTION = 1e-3  # regularisation velocity / (omega L)
XI_FACTORS = (0.5, 1.0, 2.0)  # xi study
# error-against-run-time table: (steps-per-period factor, elements-per-L) against the default
GRID_STEP_FACTORS = (0.25, 0.5, 1.0, 2.0)
GRID_ELEMENTS = (12, 24, 48, 96)
REFERENCE = {"step_factor": 8.0, "elements_per_L": 192}
STABILITY_RHO = (1e4, 1e3, 1e2, 1e1, 1.0)  # rho_tilde of the stability sweep
STABILITY_G = (1e3, 1e2, 1e1, 1.0, 1e-1)  # g_tilde of the stability sweep

PAIRS = ("A", "B", "C")
SIZES = ("big", "small")
SOURCE = f"rft_model {rft_model.__version__}"


def slope_through_origin(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of y = k x through the origin: sum(x y) / sum(x^2)."""
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    return float((x * y).sum() / (x * x).sum())


def table1_inputs(tables, *, exact: bool = False) -> list[dict]:
    """The 72 runs in (pair, mass_pair, omega_pair, size) order, SI units.

    With ``exact``, each big run is recomputed from its small one with
    :func:`replication.scaling.scaled_twin` (q = 1, r = L_b/L_s, s = D_b r^2 / D_s, so the big
    wheel keeps its L and D and gets M_b = s M_s and omega_b = r^-1/2 omega_s); this removes the
    rounding of Table I's printed masses and speeds.
    """
    runs = []
    for key in PAIRS:
        p = tables.experiments[key]
        for i, j, m_b, m_s, w_b, w_s in p.driving_combinations():
            if exact:
                r = p.L_big / p.L_small
                s = p.D_big * r**2 / p.D_small
                twin = scaled_twin(p.g, p.L_small, m_s, p.D_small, w_s, q=1.0, r=r, s=s)
                m_b, w_b = twin.M, twin.omega
            for size, L, D, M, w in (("big", p.L_big, p.D_big, m_b, w_b),
                                     ("small", p.L_small, p.D_small, m_s, w_s)):
                run = {"pair": key, "mass_pair": i + 1, "omega_pair": j + 1, "size": size,
                       "shape": p.shape, "L": L, "D": D, "M": M, "g": p.g, "omega": w}
                if p.shape == "lug":
                    run["bend_angle"] = tables.modelling.lug_elbow_angle  # [rad], pi/6
                runs.append(run)
    return runs


def settings_for(shape: str, step_factor: float = 1.0) -> dict:
    """Periods, discarded periods and steps per period of one shape."""
    base = dict(LUG if shape == "lug" else CYLINDER)
    base["steps_per_period"] = int(round(base["steps_per_period"] * step_factor))
    return base


def run_batch(runs: list[dict], xi: float, *, step_factor: float = 1.0,
              elements_per_L: int = ELEMENTS_PER_L, bend: str = "leading") -> xr.Dataset:
    """Integrate ``runs`` in one :func:`rft_model.simulate_batch` call."""
    wheels, cols = [], {k: [] for k in ("periods", "discard_periods", "steps_per_period")}
    for r in runs:
        if r["shape"] == "lug":
            wheels.append(rft_model.Wheel.lug(L=r["L"], D=r["D"], elements_per_L=elements_per_L,
                                              bend=bend, bend_angle=r["bend_angle"]))
        else:
            wheels.append(rft_model.Wheel.cylinder(L=r["L"], D=r["D"],
                                                   elements_per_L=elements_per_L))
        for k, v in settings_for(r["shape"], step_factor).items():
            cols[k].append(v)
    return rft_model.simulate_batch(
        wheels, mass=[r["M"] for r in runs], gravity=[r["g"] for r in runs],
        omega=[r["omega"] for r in runs], xi=xi, v_reg_fraction=V_REG_FRACTION, **cols)


def _grid(values: np.ndarray) -> np.ndarray:
    return np.asarray(values).reshape(len(PAIRS), 3, 4, len(SIZES))


def _six_slopes(P: np.ndarray, V: np.ndarray) -> np.ndarray:
    """(pair, quantity) slopes of big against small; quantity = (P_tilde, V_tilde)."""
    out = np.zeros((len(PAIRS), 2))
    for k in range(len(PAIRS)):
        out[k, 0] = slope_through_origin(P[k, ..., 1], P[k, ..., 0])
        out[k, 1] = slope_through_origin(V[k, ..., 1], V[k, ..., 0])
    return out


def _coords() -> dict:
    return {"pair": ("pair", list(PAIRS), {"units": "1", "long_name": "Table I wheel pair"}),
            "mass_pair": ("mass_pair", [1, 2, 3], {"units": "1"}),
            "omega_pair": ("omega_pair", [1, 2, 3, 4], {"units": "1"}),
            "size": ("size", list(SIZES), {"units": "1"}),
            "quantity": ("quantity", ["P_tilde", "V_tilde"], {"units": "1"})}


def fig4_dataset(batch: xr.Dataset, exact: xr.Dataset, wall: float, naive_wall: float | None,
                 xi: float) -> xr.Dataset:
    """The Fig. 4 dataset from the default and the exactly scaled 72-run batches."""
    dims = ("pair", "mass_pair", "omega_pair", "size")
    data = {}
    for name in ("L", "D", "M", "g", "omega", "rho_tilde", "g_tilde", "P_mean", "V_mean",
                 "P_tilde_mean", "V_tilde_mean", "P_tilde_drift", "V_tilde_drift", "z_min",
                 "energy_balance_error", "valid"):
        data[name] = (dims, _grid(batch[name].values), dict(batch[name].attrs))
    for name in ("M", "omega", "P_tilde_mean", "V_tilde_mean"):
        attrs = dict(exact[name].attrs)
        attrs["long_name"] = attrs.get("long_name", name) + ", big inputs exactly scaled"
        data[f"{name}_exact"] = (dims, _grid(exact[name].values), attrs)
    slopes = _six_slopes(_grid(batch["P_tilde_mean"].values), _grid(batch["V_tilde_mean"].values))
    slopes_x = _six_slopes(_grid(exact["P_tilde_mean"].values),
                           _grid(exact["V_tilde_mean"].values))
    data["slope"] = (("pair", "quantity"), slopes,
                     {"units": "1", "long_name": "least-squares slope of <X_b> on <X_s> "
                      "through the origin, Table I inputs"})
    data["slope_exact"] = (("pair", "quantity"), slopes_x,
                           {"units": "1", "long_name": "the same, big inputs exactly scaled"})
    ds = xr.Dataset(data, coords=_coords())
    ds.attrs.update({"xi": xi, "xi_units": "N m-3", "batch_wall_time_s": wall,
                     "naive_loop_wall_time_s": -1.0 if naive_wall is None else naive_wall,
                     "settings_lug": str(LUG), "settings_cylinder": str(CYLINDER),
                     "elements_per_L": ELEMENTS_PER_L, "v_reg_fraction": V_REG_FRACTION,
                     "lug_bend": "leading", "lug_L": "plate length from the hub centre"})
    return ds


def _spec(tables, what: str, **extra) -> dict:
    return {"what": what, "engine": SOURCE, "code": code_fingerprint("rft_model", __file__),
            "lug": LUG, "cylinder": CYLINDER,
            "elements_per_L": ELEMENTS_PER_L, "v_reg_fraction": V_REG_FRACTION,
            "xi": tables.modelling.rft_xi,
            "runs": table1_inputs(tables), **extra}


def _produce_fig4(ctx, path: Path) -> Path:
    spec = _spec(ctx.tables, "fig4")

    def compute():
        xi = ctx.tables.modelling.rft_xi
        t0, c0 = time.perf_counter(), time.process_time()
        batch = run_batch(table1_inputs(ctx.tables), xi)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        exact = run_batch(table1_inputs(ctx.tables, exact=True), xi)
        ds = fig4_dataset(batch, exact, wall, None, xi)
        ds.attrs["batch_cpu_time_s"] = cpu
        return ds, "Table I in the RFT model: steady means of the 72 runs (Fig. 4)", SOURCE

    return ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)


def _produce_xi(ctx, path: Path) -> Path:
    spec = _spec(ctx.tables, "xi_sensitivity", xi_factors=list(XI_FACTORS))

    def compute():
        xi = ctx.tables.modelling.rft_xi
        runs = table1_inputs(ctx.tables)
        P, V, S = [], [], []
        # independent batches: through the executor seam (one after another without one)
        batches = map_runs(ctx.executor, run_batch, [runs] * len(XI_FACTORS),
                           [f * xi for f in XI_FACTORS])
        for b in batches:
            P.append(_grid(b["P_tilde_mean"].values))
            V.append(_grid(b["V_tilde_mean"].values))
            S.append(_six_slopes(P[-1], V[-1]))
        dims = ("xi_factor", "pair", "mass_pair", "omega_pair", "size")
        ds = xr.Dataset(
            {"P_tilde_mean": (dims, np.array(P), {"units": "1"}),
             "V_tilde_mean": (dims, np.array(V), {"units": "1"}),
             "slope": (("xi_factor", "pair", "quantity"), np.array(S),
                       {"units": "1", "long_name": "slope of <X_b> on <X_s> through the origin"})},
            coords={**_coords(), "xi_factor": ("xi_factor", list(XI_FACTORS), {"units": "1"}),
                    "xi": ("xi_factor", [f * xi for f in XI_FACTORS], {"units": "N m-3"})})
        return ds, "Table I slopes in the RFT model for xi halved and doubled", SOURCE

    return ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)


def _produce_convergence(ctx, path: Path) -> Path:
    smoke = ctx.tier == "smoke"
    spec = _spec(ctx.tables, "convergence", grid_steps=list(GRID_STEP_FACTORS),
                 grid_elements=list(GRID_ELEMENTS), reference=REFERENCE, smoke=smoke)

    def compute():
        xi = ctx.tables.modelling.rft_xi
        runs = table1_inputs(ctx.tables)
        if smoke:  # the first driving combination of every pair, both sizes
            runs = [r for r in runs if r["mass_pair"] == 1 and r["omega_pair"] == 1]

        def means(b):
            return np.stack([b["P_tilde_mean"].values, b["V_tilde_mean"].values], axis=-1)

        timed = {}

        def timed_batch(step_factor, elements):
            key = (step_factor, elements)
            if key not in timed:
                t, c = time.perf_counter(), time.process_time()
                b = run_batch(runs, xi, step_factor=step_factor, elements_per_L=elements)
                timed[key] = (means(b), time.perf_counter() - t, time.process_time() - c)
            return timed[key]

        base = timed_batch(1.0, ELEMENTS_PER_L)[0]
        half_dt = timed_batch(2.0, ELEMENTS_PER_L)[0]
        more_el = timed_batch(1.0, 2 * ELEMENTS_PER_L)[0]
        ref, ref_wall, ref_cpu = timed_batch(REFERENCE["step_factor"], REFERENCE["elements_per_L"])
        grid = [(f, ELEMENTS_PER_L) for f in GRID_STEP_FACTORS] + [
            (1.0, e) for e in GRID_ELEMENTS if e != ELEMENTS_PER_L]
        err, wall, cpu = [], [], []
        for f, e in grid:
            m, w, c = timed_batch(f, e)
            err.append(np.abs(m / ref - 1.0).max(axis=0))
            wall.append(w)
            cpu.append(c)
        run_label = [f"{r['pair']}{r['mass_pair']}{r['omega_pair']}{r['size'][0]}" for r in runs]
        ds = xr.Dataset(
            {"delta_dt": (("run", "quantity"), np.abs(half_dt / base - 1.0),
                          {"units": "1", "long_name": "|relative change| of the mean when the "
                           "step is halved"}),
             "delta_elements": (("run", "quantity"), np.abs(more_el / base - 1.0),
                                {"units": "1", "long_name": "|relative change| of the mean when the "
                                 "element length is halved"}),
             "error_vs_reference": (("setting", "quantity"), np.array(err),
                                    {"units": "1", "long_name": "largest |relative error| over the "
                                     "runs against the refined reference"}),
             "wall_time": (("setting",), np.array(wall),
                           {"units": "s", "long_name": "wall time of the batch (one core)"}),
             "cpu_time": (("setting",), np.array(cpu),
                          {"units": "s", "long_name": "CPU time of the batch (one core)"}),
             "steps_per_period_lug": (("setting",), [int(LUG["steps_per_period"] * f)
                                                     for f, _ in grid], {"units": "1"}),
             "steps_per_period_cylinder": (("setting",), [int(CYLINDER["steps_per_period"] * f)
                                                          for f, _ in grid], {"units": "1"}),
             "elements_per_L": (("setting",), [e for _, e in grid], {"units": "1"})},
            coords={"run": ("run", run_label, {"units": "1"}),
                    "quantity": ("quantity", ["P_tilde", "V_tilde"], {"units": "1"}),
                    "setting": ("setting", np.arange(len(grid)), {"units": "1"})})
        ds.attrs.update({"reference_step_factor": REFERENCE["step_factor"],
                         "reference_elements_per_L": REFERENCE["elements_per_L"],
                         "reference_wall_time_s": ref_wall, "reference_cpu_time_s": ref_cpu,
                         "n_runs": len(runs),
                         "default_elements_per_L": ELEMENTS_PER_L})
        return ds, "RFT Table I runs: convergence and error against run time", SOURCE

    return ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)


def stability_sweep() -> xr.Dataset:
    """Lug and cylinder wheels over four decades of rho_tilde and of g_tilde, SI in, groups out.

    L = 0.1 m, D = 0.1 m, g = 9.81 m/s^2, xi = 2.02e6 N/m^3; M and omega are set from the
    groups. Four periods, the last two averaged, 100 steps per period (more where the
    integrator resolves an underdamped bobbing or halves the step after a failed solve).
    """
    import warnings

    L, D, g, xi = 0.1, 0.1, 9.81, 2.02e6
    cases = [(shape, rho, gt) for shape in ("lug", "cylinder") for rho in STABILITY_RHO
             for gt in STABILITY_G]
    wheels = [getattr(rft_model.Wheel, sh)(L=L, D=D) for sh, _, _ in cases]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        b = rft_model.simulate_batch(
            wheels, mass=[xi * D * L**2 / (rho * g) for _, rho, _ in cases], gravity=g,
            omega=[np.sqrt(g / (L * gt)) for _, _, gt in cases], xi=xi, periods=4,
            discard_periods=2, steps_per_period=100, v_reg_fraction=V_REG_FRACTION)
    shape = (2, len(STABILITY_RHO), len(STABILITY_G))
    dims = ("shape", "rho_tilde", "g_tilde")
    out = {}
    for name in ("P_tilde_mean", "V_tilde_mean", "z_min", "energy_balance_error",
                 "sand_dissipation", "motor_work", "mechanical_energy_gain", "valid",
                 "newton_failures", "step_refinements", "steps_per_period"):
        out[name] = (dims, b[name].values.reshape(shape), dict(b[name].attrs))
    n = b["n_steps"].values
    inside = b["step"].values[None, :] <= n[:, None]
    finite = (np.isfinite(b["P"].values) | ~inside).all(axis=1)
    out["finite"] = (dims, finite.reshape(shape).astype(np.int8), {"units": "1"})
    i0 = (b["discard_periods"] * b["steps_per_period"]).values
    window = inside & (b["step"].values[None, :] >= i0[:, None])
    airborne = ((b["submerged_area"].values == 0) & window).sum(axis=1) / window.sum(axis=1)
    out["airborne_fraction"] = (dims, airborne.reshape(shape),
                                {"units": "1", "long_name": "fraction of the averaging window "
                                 "with no element in the sand"})
    ds = xr.Dataset(out, coords={
        "shape": ("shape", ["lug", "cylinder"], {"units": "1"}),
        "rho_tilde": ("rho_tilde", list(STABILITY_RHO), {"units": "1"}),
        "g_tilde": ("g_tilde", list(STABILITY_G), {"units": "1"})})
    ds.attrs["warnings"] = " | ".join(sorted({str(w.message)[:160] for w in caught}))
    return ds


def _produce_stability(ctx, path: Path) -> Path:
    spec = {"what": "stability", "engine": SOURCE,
            "code": code_fingerprint("rft_model", __file__), "rho": list(STABILITY_RHO),
            "g_tilde": list(STABILITY_G), "v_reg_fraction": V_REG_FRACTION}

    def compute():
        return stability_sweep(), "RFT stability sweep over rho_tilde and g_tilde", SOURCE

    return ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)


def produce(ctx) -> list[Path]:
    """Produce (or reuse) the Fig. 4, xi, convergence and stability datasets."""
    paths = [_produce_fig4(ctx, ctx.data_dir / "fig4_table1_rft.nc"),
             _produce_xi(ctx, ctx.data_dir / "rft_xi_sensitivity.nc"),
             _produce_convergence(ctx, ctx.data_dir / "rft_convergence.nc"),
             _produce_stability(ctx, ctx.data_dir / "rft_stability.nc")]
    read_dataset(paths[0])  # fail here, not in the figure, if the file is unreadable
    return paths
