"""The README's short results table, generated from the committed datasets.

``README.md`` holds the block between :data:`BEGIN` and :data:`END`; ``tests/test_readme.py``
checks that it is what the datasets give, and :func:`update` rewrites it::

    python -c "from replication.report import readme; readme.update()"
"""
from __future__ import annotations

from pathlib import Path

from replication.datasets import engine_of
from replication.dem.knobs import dataset_path
from replication.report import claims
from replication.report.markdown import table

BEGIN = "<!-- results: generated from data/ by replication.report.readme; do not edit -->"
END = "<!-- end of results -->"
MODES = ("walking", "trudging", "skipping")


def _costs(src: claims.Sources) -> list[str]:
    rows, total = [], 0.0
    for mode in MODES:
        try:
            ds = src.read(dataset_path(src.data_dir, mode, src.tier).name)
        except claims.Missing as exc:
            rows.append((mode, f"{exc}", ""))
            continue
        s, b = (float(ds["run_wall_time"].sel(size=k)) / 60 for k in ("small", "big"))
        total += s + b
        rows.append((mode, f"{s:.1f} / {b:.1f}", engine_of(ds, "")))
    lines = [f"Wall time of the `{src.tier}` tier's six DEM runs as their datasets record it "
             "(one thread per run; the machine's load varies, so read these as an order of "
             f"magnitude): {total:.0f} core-min in all.", ""]
    return lines + table(("mode", "small / big [min]", "engine"), rows)


def block(src: claims.Sources) -> list[str]:
    """The generated lines: the claims in short, then what the tier's DEM runs cost."""
    lines = [BEGIN, ""]
    lines += table(("where in the paper", "verdict", "measured here"),
                   [(c.where.split(";")[0], c.verdict, c.measured) for c in claims.rows(src)])
    lines += [""] + _costs(src) + ["", END]
    return lines


def current(text: str) -> list[str]:
    """The block as it stands in a README's text (empty if the markers are absent)."""
    lines = text.splitlines()
    try:
        a, b = lines.index(BEGIN), lines.index(END)
    except ValueError:
        return []
    return lines[a:b + 1]


def update(readme: Path | None = None, data_dir: Path | None = None, tier: str = "quick") -> Path:
    """Rewrite the block of ``readme`` (the checkout's README.md) from ``data_dir``."""
    from replication.tables import load_tables

    root = Path(__file__).resolve().parents[2]
    readme = Path(readme or root / "README.md")
    src = claims.Sources(Path(data_dir or root / "data"), load_tables(), tier)
    lines = readme.read_text().splitlines()
    a, b = lines.index(BEGIN), lines.index(END)
    readme.write_text("\n".join(lines[:a] + block(src) + lines[b + 1:]) + "\n")
    return readme
