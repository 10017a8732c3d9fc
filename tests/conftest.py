"""Shared test helpers."""
import math
import shutil

import numpy as np
import pytest
import xarray as xr

from replication.dem import lammps_env, runner
from replication.runs import dem_pairs
from replication.tables import load_tables


@pytest.fixture(scope="session")
def lammps():
    """(the Python that runs LAMMPS scenes, its LAMMPS release); skips when it is missing."""
    try:
        return lammps_env.find_lammps()
    except lammps_env.LammpsMissing as exc:
        pytest.skip(str(exc))


@pytest.fixture(scope="session")
def smoke_walking(tmp_path_factory):
    """(context, [dataset path]): the walking smoke pair run in YADE (two beds, two runs) into a
    temporary data folder, once per test session; skips without YADE."""
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    from replication.context import RunContext

    data = tmp_path_factory.mktemp("data")
    ctx = RunContext(tier="smoke", force=False, data_dir=data, fig_dir=data / "fig",
                     tables=load_tables(), log=lambda m: None)
    return ctx, dem_pairs.produce(ctx, "walking")


@pytest.fixture(scope="session")
def smoke_bed(smoke_walking):
    """A function: copy the session's settled smoke bed of ``run`` (a smoke-tier run on the
    walking pair's beds) into ``data_dir``'s cache, where the runner reuses it, so a test whose
    subject is not the bed does not settle one of its own."""
    ctx, _ = smoke_walking

    def copy(run, data_dir):
        src = runner.bed_scene(run.bed, ctx.data_dir).folder
        if not src.is_dir():
            raise LookupError(f"{run.mode} {run.size}: its bed is not one of the smoke pair's")
        shutil.copytree(src, runner.bed_scene(run.bed, data_dir).folder)
        return data_dir

    return copy


@pytest.fixture
def synthetic_pair():
    """A function: (P~ factor, V~ factor, f, seed, held) -> (dataset, spec) of a synthetic
    walking pair whose big/small ratios of the steady means are the two factors.

    The pair has g_tilde = 1 (half turn pi) and a run of 5 + 2 pi: its steady window is two
    whole half turns, over which the small test's P~ = 0.5 + sin(2 t) averages 0.5; the big
    test's curves are the small one's times a factor.
    """
    t_end = 5.0 + 2.0 * math.pi

    def pair(p_factor, v_factor, f=0.02, seed=1, held=True):
        t = np.linspace(0.0, t_end, 4001)
        small = 0.5 + np.sin(2.0 * (t - 5.0))
        z = 0.2 + 0.1 * np.cos(2.0 * (t - 5.0))
        two = lambda a, b: (("size", "sample"), np.stack([a, b]), {"units": "1"})  # noqa: E731
        ds = xr.Dataset(
            {"P_tilde": two(small, p_factor * small), "V_tilde": two(small, v_factor * small),
             "z_over_L": two(z, z - 0.01), "g_tilde": (("size",), np.ones(2), {"units": "1"})},
            coords={"size": ("size", ["small", "big"], {"units": "1"}),
                    "t_tilde": (("size", "sample"), np.stack([t, t]), {"units": "1"})},
            attrs={"mode": "walking"})
        bed = {"contact": {"stiffness_factor": f}, "depth_L": 1.0, "seed": seed}
        if held:
            bed["rest_hold"] = 5.0
        run = {"bed": bed, "duration_t_tilde": t_end}
        return ds, {"kind": "test_pair", "runs": {"small": run, "big": run}}

    return pair
