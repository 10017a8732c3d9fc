"""``launch`` goes through the pairs' one producer: a current dataset is reused, not rerun.

Before, ``launch`` ran (or took from the run cache) every run of the sweep and then checked
the datasets, so on a fresh clone, whose run cache is empty, it reran hours of DEM behind
datasets that were current.  Now it reuses them as ``figure`` does.
"""
import shutil
from pathlib import Path

from replication import cli
from replication.dem import engines

DATA = Path(__file__).resolve().parents[1] / "data"


def test_launch_reuses_current_datasets_without_an_engine(tmp_path, monkeypatch, capsys):
    for path in DATA.glob("dem_*_smoke.nc"):
        shutil.copyfile(path, tmp_path / path.name)

    def no_engine(self, log=None):
        raise AssertionError("launch started an engine for a current dataset")

    monkeypatch.setattr(type(engines.YADE), "find", no_engine)
    status = cli.main(["launch", "--tier", "smoke", "--modes", "walking", "skipping",
                       "--data-dir", str(tmp_path), "--no-progress"])
    out = capsys.readouterr()
    assert status == 0, out.err
    assert not (tmp_path / "cache").exists()
    for mode in ("walking", "skipping"):
        assert f"reused {tmp_path / f'dem_{mode}_smoke.nc'}" in out.out + out.err
