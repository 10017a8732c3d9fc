"""A report, its figures and ``provenance`` read only datasets that are current.

Each test reproduces a way a dataset that is not what the tables and code give now got past
them: copied over another, a tier's number edited in the tables, its checksum deleted, a bit
flipped, a truncated file, a data folder that is not there.  All work on copies of ``data/``.
"""
import shutil
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from replication import cli
from replication.datasets import CHECKSUM_ATTR, DatasetError, read_dataset

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"


def run(capsys, *argv):
    """(exit status, stdout, stderr) of ``python -m replication ARGV`` run in this process."""
    status = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def data(tmp_path):
    """A copy of the committed datasets."""
    return Path(shutil.copytree(DATA, tmp_path / "data", ignore=shutil.ignore_patterns("cache")))


def refused_report(capsys, tmp_path, data, *extra):
    """The one error line of a refused ``report``; asserts nothing was written."""
    figs = tmp_path / "figs"
    status, _, err = run(capsys, "report", "--data-dir", data, "--fig-dir", figs, *extra)
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    assert not figs.exists() or not any(figs.iterdir()), list(figs.iterdir())
    return lines[0]


def test_a_dataset_copied_over_another_is_refused(capsys, tmp_path, data):
    """seed 2's pair copied over the tier's own: the report published it as the tier's pair."""
    shutil.copyfile(data / "dem_walking_seed2_quick.nc", data / "dem_walking_quick.nc")
    line = refused_report(capsys, tmp_path, data)
    assert f"{data / 'dem_walking_quick.nc'}: produced from another spec" in line
    assert "bed.seed: 2 here, 1 now" in line
    assert "replication figure 6 --tier quick" in line and "git checkout --" in line


def test_a_tier_number_edited_in_the_tables_is_refused(capsys, tmp_path, data):
    """The quick walking pair's stiffness edited: the old run was shown under the new value."""
    text = (REPO / "paper_tables.yaml").read_text()
    old = "walking: {stiffness_factor: 0.02, rest_hold: 5.0}"
    assert text.count(old) == 1
    tables = tmp_path / "tables.yaml"
    tables.write_text(text.replace(old, "walking: {stiffness_factor: 0.05, rest_hold: 5.0}"))
    line = refused_report(capsys, tmp_path, data, "--tables", tables)
    assert ": produced from another spec" in line     # the first of the walking pairs
    assert "stiffness_factor: 0.02 here, 0.05 now" in line
    assert "dem_walking_quick.nc" in line             # named among the others


def test_a_dataset_without_its_checksum_is_refused(capsys, tmp_path, data):
    """P_tilde times 5 and data_sha256 deleted: the report published it unchecked."""
    path = data / "dem_walking_quick.nc"
    with netCDF4.Dataset(path, "r+") as nc:
        var = nc.variables["P_tilde"]
        var[...] = 5 * var[...]
        nc.delncattr(CHECKSUM_ATTR)
    with pytest.raises(DatasetError, match=f"no {CHECKSUM_ATTR}"):
        read_dataset(path)
    line = refused_report(capsys, tmp_path, data)
    assert f"{path}: no {CHECKSUM_ATTR}" in line


def _flip_a_bit(path: Path) -> None:
    """Change one value of P_tilde in the file's bytes, so that it still opens."""
    with netCDF4.Dataset(path) as nc:
        value = np.asarray(nc.variables["P_tilde"][...]).ravel()
    old = np.float64(value[np.isfinite(value)][10]).tobytes()
    raw = path.read_bytes()
    assert raw.count(old) >= 1
    at = raw.index(old)
    path.write_bytes(raw[:at] + bytes([raw[at] ^ 1]) + raw[at + 1:])


def test_provenance_strict_verifies_contents(capsys, tmp_path, data):
    """A bit flipped was listed clean and a truncated file dropped from the count, exit 0."""
    n = len(list(data.glob("*.nc")))
    _flip_a_bit(data / "dem_walking_quick.nc")
    (data / "dem_trudging_quick.nc").write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    status, out, err = run(capsys, "provenance", "--strict", "--data-dir", data)
    assert status == 1, (out, err)
    rows = {line.split()[0]: line for line in out.splitlines()[:-1]}
    assert len(rows) == n
    assert "NOT CURRENT: corrupted" in rows["dem_walking_quick.nc"]
    assert "NOT CURRENT: unreadable" in rows["dem_trudging_quick.nc"]
    assert out.splitlines()[-1].startswith(f"{n} datasets in {data}")
    assert "2 damaged or not current" in out.splitlines()[-1]


def test_provenance_strict_passes_a_clean_copy(capsys, tmp_path, data):
    status, out, _ = run(capsys, "provenance", "--data-dir", data)
    assert status == 0 and "NOT CURRENT" not in out, out
    assert out.splitlines()[-1].endswith("0 damaged or not current")


@pytest.mark.parametrize("where", ["missing", "file"])
def test_provenance_refuses_a_data_dir_that_is_not_a_folder(capsys, tmp_path, where):
    """It said "0 datasets", exit 0."""
    folder = tmp_path / "nowhere"
    if where == "file":
        folder.write_text("not a folder")
    status, out, err = run(capsys, "provenance", "--strict", "--data-dir", folder)
    assert status == 2 and not out, (out, err)
    assert err.startswith(f"error: --data-dir {folder}: ") and len(err.splitlines()) == 1


def test_a_smoke_report_leaves_the_quick_figures_alone(capsys, tmp_path):
    """``report --tier smoke`` raised in the claims table after overwriting dem_overview.png
    and dem_phase.png, the quick tier's."""
    data = tmp_path / "data"
    data.mkdir()
    for path in DATA.glob("dem_*_smoke.nc"):
        shutil.copyfile(path, data / path.name)
    figs = tmp_path / "figs"
    figs.mkdir()
    for name in ("dem_overview.png", "dem_phase.png"):
        (figs / name).write_bytes(b"the quick tier's")
    status, _, err = run(capsys, "report", "--tier", "smoke", "--data-dir", data,
                         "--fig-dir", figs)
    assert "Traceback" not in err and status == 3, err  # 3: the RFT figures are not there
    for name in ("dem_overview.png", "dem_phase.png"):
        assert (figs / name).read_bytes() == b"the quick tier's"
    assert (figs / "dem_overview_smoke.png").is_file()
    report = (figs / "REPORT.md").read_text()
    # one half turn of one seed a mode: the slopes across the modes are unbounded, not an error
    assert "claims table at tier smoke: not built" not in report
    assert "slopes across the three modes" in report and "unbounded" in report
