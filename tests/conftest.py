"""Shared test helpers."""
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from replication.datasets import is_current, read_dataset, spec_of
from replication.dem import lammps_env, runner, tiers
from replication.runs import dem_pairs
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"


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
def committed_variant_beds():
    """A function: the committed quick-tier variant pair of ``mode`` (``seed=``,
    ``stiffness_factor=``, ``duration_t_tilde=`` ...) of the base pair ``base`` (the study's
    ``tiers.run_specs`` keywords other than the tier's; ``{}``: the tier's own pair) must be
    current and equal to the base pair outside the bed and the run fields named in
    ``outside``; returns {size: (the base's bed spec, the variant's bed spec)} as dicts, or
    skips if the dataset was not produced (``figure`` names the step that makes it)."""

    def check(tables, mode, figure, outside=(), base=None, **variant):
        base = base or {}
        path = dem_pairs.dataset_path(DATA, mode, "quick", **base, **variant)
        if not path.is_file():
            pytest.skip(f"{path.name} not produced (python -m replication figure {figure})")
        spec = tiers.pair_spec(tiers.run_specs(tables, mode, "quick", **base, **variant))
        assert is_current(path, spec), path.name
        own = tiers.pair_spec(tiers.run_specs(tables, mode, "quick", **base))
        got = spec_of(read_dataset(path))
        out = {}
        for size in tiers.SIZES:
            a, b = dict(own["runs"][size]), dict(got["runs"][size])
            out[size] = (dict(a.pop("bed")), dict(b.pop("bed")))
            for key in outside:
                assert a.pop(key) != b.pop(key), key
            assert a == b
        return out

    return check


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
