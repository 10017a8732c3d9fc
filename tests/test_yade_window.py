"""YADE's moving window: a segment fed ahead of the bar should land at rest, as LAMMPS's does
(``test_lammps_engine.test_a_segment_fed_ahead_of_the_bar_lands_at_rest``).

The window copies the bed's first segment ahead of the front wall as soon as the bar moves
(2 L ahead of a bar started 1 L into a 3 L bed).  A block copied whole and at rest throws no
grain, so none should leave the domain in the smoke run's half t~.  YADE's ``Conveyor`` still
copies the grains that straddle the segment's far edge, which the moved front wall then
pushes off (docs/known_problems.md): the smoke run loses 5 grains.  Fixing it moves every YADE
run's fingerprint, so it waits for the rerun of the quick tier; the strict xfail fails the day
the rule is fixed, so that this test is then made a plain one.
"""
import dataclasses

import pytest

from replication.datasets import read_dataset
from replication.dem import runner, tiers
from replication.dem.assemble import load_result
from replication.dem.specs import BedWindow
from replication.tables import load_tables


def test_a_segment_fed_ahead_of_the_bar_throws_no_grain(smoke_walking, smoke_bed, tmp_path,
                                                       request):
    run = tiers.run_specs(load_tables(), "walking", "smoke")["small"]
    run = dataclasses.replace(run, window=BedWindow(behind_L=1.0, ahead_L=2.0, segment_L=0.5))
    (path,) = runner.run_all([run], smoke_bed(run, tmp_path), progress=False,
                             log=lambda m: None)
    meta = load_result(path)["meta"]
    unfed = read_dataset(smoke_walking[1][0]).sel(size="small")  # the same run, no feed
    grains = int(unfed["n_grains"]) + int(unfed["removed_grains"])
    assert meta["n_grains_end"] + meta["removed_grains"] > grains  # a block was fed
    request.applymarker(pytest.mark.xfail(
        strict=True, reason="YADE's window copies the grains straddling the segment's far "
        "edge; the smoke feed loses 5 grains (docs/known_problems.md)"))
    assert meta["removed_grains"] == 0, f"{meta['removed_grains']} grains left the domain"
