"""The README's results table is what the committed datasets give, and the README stays short."""
from pathlib import Path

from replication.report import claims, readme
from replication.tables import load_tables

REPO = Path(__file__).resolve().parents[1]


def test_readme_results_are_generated_from_the_committed_datasets():
    text = (REPO / "README.md").read_text()
    expected = readme.block(claims.Sources(REPO / "data", load_tables(), "quick"))
    assert readme.current(text) == expected, (
        "README.md's results block is not what data/ gives; rewrite it with "
        "python -c \"from replication.report import readme; readme.update()\"")


def test_readme_is_a_users_page():
    assert len((REPO / "README.md").read_text().splitlines()) <= 160
