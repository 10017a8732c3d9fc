"""The report's template, its claims table and its one Markdown-table writer."""
from pathlib import Path

import pytest

from replication.context import Section
from replication.report import claims, template
from replication.report.markdown import table
from replication.tables import load_tables

REPO = Path(__file__).resolve().parents[1]


def test_table_lays_out_cells_and_escapes_pipes():
    assert table(("a", "b"), [(1, "x|y")]) == ["| a | b |", "|---|---|", "| 1 | x\\|y |"]


def test_table_refuses_a_row_of_the_wrong_length():
    with pytest.raises(ValueError, match="row 0: 1 cells for 2 columns"):
        table(("a", "b"), [("only",)])


@pytest.mark.parametrize(("m", "se", "word"), [
    (1.01, 0.005, "holds"), (1.5, 0.1, "misses"), (1.02, 0.02, "not resolved"),
    (0.9, None, "not resolved"), (float("nan"), 0.1, "not resolved")])
def test_verdict(m, se, word):
    assert claims.verdict(m, se) == word


def test_every_claim_says_which_dataset_is_missing(tmp_path):
    src = claims.Sources(tmp_path, load_tables(), "quick")
    rows = claims.rows(src)
    assert len(rows) == len(claims.CLAIMS)
    needing = [r for r in rows if "check-tables" not in r.command]
    assert needing and all(r.verdict == "not measured" for r in needing)
    assert all("missing; produce it with" in r.measured for r in needing)


def test_a_new_claim_is_one_registered_builder(tmp_path):
    before = len(claims.CLAIMS)

    @claims.claim("a synthetic claim", "nowhere", "python -m replication figure x --tier {tier}")
    def _synthetic(src):
        src.read("synthetic.nc")

    try:
        row = claims.rows(claims.Sources(tmp_path, load_tables(), "smoke"))[-1]
        assert len(claims.CLAIMS) == before + 1
        assert row.command == "`python -m replication figure x --tier smoke`"
        assert row.verdict == "not measured" and "`synthetic.nc` missing" in row.measured
    finally:
        claims.CLAIMS.pop()


PAPER_TIER = "at the paper's contact stiffness"


def test_the_committed_datasets_measure_every_claim_of_the_tier():
    src = claims.Sources(REPO / "data", load_tables(), "quick")
    rows = [r for r in claims.rows(src) if PAPER_TIER not in r.claim]
    assert rows and all(r.verdict != "not measured" for r in rows)


@pytest.mark.xfail(strict=True, reason="the paper tier's pairs are not computed yet "
                   "(replication launch --tier paper; docs/paper_tier.md)")
def test_the_committed_datasets_measure_the_paper_tier_claims():
    src = claims.Sources(REPO / "data", load_tables(), "quick")
    rows = [r for r in claims.rows(src) if PAPER_TIER in r.claim]
    assert len(rows) == 4
    assert all(r.verdict != "not measured" for r in rows)


def test_template_orders_by_the_paper_and_keeps_unknown_steps(tmp_path):
    sections = [Section("S", "study body", key="dem_seeds"), Section("Four", "fig4 body", key="4"),
                Section("New step", "new body", key="new_step")]
    text = template.render(tier="quick", claims=["CLAIMS"], sections=sections, missing=["x"],
                           fig_dir=tmp_path)
    order = [text.index(s) for s in ("CLAIMS", "Not produced", "fig4 body", "Appendix B",
                                     "study body", "# Other sections", "## New step")]
    assert order == sorted(order)
    assert "Appendix A" not in text  # a part with no section is left out


def test_the_report_wraps_prose_and_keeps_tables_whole():
    """Prose lines longer than the width are wrapped at spaces (the same Markdown paragraph);
    table rows, headings and images are never cut."""
    from replication.report.template import WIDTH, wrapped

    row = "| " + " | ".join(["x" * 40] * 5) + " |"
    prose = " ".join(["word"] * 60)
    item = "- " + " ".join(["item"] * 40)
    out = wrapped([row, "## " + "h" * 150, prose, item, "![alt](" + "p" * 120 + ")"])
    assert out[0] == row and out[1].startswith("## ") and out[-1].startswith("![alt]")
    body = out[2:-1]
    assert all(len(line) <= WIDTH for line in body)
    assert " ".join(line.strip() for line in body) == prose + " " + item
    assert all(line.startswith("  ") for line in body[body.index(next(
        line for line in body if line.startswith("- "))) + 1:])
