"""The DEM half of the paper's claim, on the committed datasets: the slopes of big against
small through the origin across walking, trudging and skipping are within 3 % of 1.

Each slope comes with its 95 % interval over every seed's half turns
(``replication.dem.statistics``).  Where the interval resolves 3 % (half width at most 3 %),
the slope must lie within 3 % of 1.  Where it does not, or the tier's datasets are not
committed, the data cannot decide: the test is a strict xfail that states the interval, so
that it fails the day the data resolve the claim without the test being revisited.
"""
from pathlib import Path

import pytest

from replication.dem.agreement import CLAIM_TOLERANCE
from replication.report import claims
from replication.tables import load_tables

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("quantity", ["P_tilde", "V_tilde"])
@pytest.mark.parametrize("tier", ["quick", "paper"])
def test_mode_level_slope_is_within_3_percent_of_one(tier, quantity, request):
    src = claims.Sources(REPO / "data", load_tables(), tier)
    try:
        iv = claims.mode_slopes(src)[quantity]
    except claims.Missing as exc:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"not measured: {exc}"))
        raise AssertionError(f"tier {tier}: {exc}") from None
    if not iv.resolves(CLAIM_TOLERANCE):
        request.applymarker(pytest.mark.xfail(
            strict=True, reason=f"tier {tier}, {quantity}: slope {iv.text()} (95 %) does not "
            f"resolve {100 * CLAIM_TOLERANCE:g} %"))
    assert iv.resolves(CLAIM_TOLERANCE), iv.text()
    assert abs(iv.value - 1) <= CLAIM_TOLERANCE, iv.text()
