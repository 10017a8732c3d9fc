"""The committed report says what the committed datasets say.

Every number of ``figures/REPORT.md`` comes from a dataset in ``data/``: redrawing the report from
them (``python -m replication report``, which runs nothing) must give the committed text exactly,
so that no number in it is left over from a run that is no longer there or was never committed.
"""
from pathlib import Path

from replication import cli

REPO = Path(__file__).resolve().parents[1]


def test_committed_report_is_redrawn_from_the_committed_datasets(tmp_path):
    assert cli.main(["report", "--tier", "quick", "--data-dir", str(REPO / "data"),
                     "--fig-dir", str(tmp_path)]) == 0
    text = (tmp_path / "REPORT.md").read_text()
    for folder in (REPO, tmp_path):
        assert str(folder) not in text, f"REPORT.md names {folder}: it must not depend on the checkout"
    redrawn = text.splitlines()
    committed = (REPO / "figures" / "REPORT.md").read_text().splitlines()
    changed = [f"line {i + 1}: {a!r} != {b!r}"
               for i, (a, b) in enumerate(zip(committed, redrawn, strict=False)) if a != b]
    assert len(redrawn) == len(committed) and not changed, (
        "figures/REPORT.md is not what the committed datasets give; redraw it with "
        "`python -m replication report --tier quick`: " + "; ".join(changed[:3]))
