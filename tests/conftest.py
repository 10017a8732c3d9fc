"""Shared test helpers."""
from pathlib import Path

import pytest

from replication.datasets import is_current, read_dataset, spec_of
from replication.dem import lammps_env, tiers
from replication.runs import dem_pairs

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="session")
def lammps():
    """(the Python that runs LAMMPS scenes, its LAMMPS release); skips when it is missing."""
    try:
        return lammps_env.find_lammps()
    except lammps_env.LammpsMissing as exc:
        pytest.skip(str(exc))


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
