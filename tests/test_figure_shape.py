"""The figure modules load, draw and save: every Markdown table of theirs goes through the one
writer (``replication.report.markdown.table``), and every pointer the report makes into
``docs/`` names a page and a heading that are there."""
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FIGURES = sorted((REPO / "replication" / "figures").glob("*.py"))
#: A Markdown table's rule written by hand.
RULE = "|---|"


@pytest.mark.parametrize("path", FIGURES, ids=[p.name for p in FIGURES])
def test_a_figure_module_writes_no_table_rule_by_hand(path):
    hits = [i for i, line in enumerate(path.read_text().splitlines(), 1) if RULE in line]
    assert not hits, (f"{path.name}, line(s) {hits}: a hand-built Markdown table; build it with "
                      "replication.report.markdown.table in a module outside figures/")


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    return {_anchor(m) for m in re.findall(r"(?m)^#+ (.+)$", page.read_text())}


POINTERS = sorted(set(re.findall(r"docs/([\w.]+\.md)#([\w-]+)",
                                 (REPO / "figures" / "REPORT.md").read_text())))


def test_the_report_points_into_the_docs():
    assert POINTERS


@pytest.mark.parametrize("page,anchor", POINTERS, ids=[f"{p}#{a}" for p, a in POINTERS])
def test_a_pointer_of_the_report_names_a_heading_of_its_page(page, anchor):
    path = REPO / "docs" / page
    assert path.is_file(), f"figures/REPORT.md points to docs/{page}, which is not there"
    assert anchor in _anchors(path), f"docs/{page} has no heading whose anchor is #{anchor}"
