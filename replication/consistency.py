"""How exactly the paper's rounded numbers satisfy its own scaling (``check-tables``).

For every Table I row the big wheel should be the (q = 1, r, s) twin of the small one
(Eq. 2: L' = r L, M' = s M, D' = s r^-2 D, omega' = r^-1/2 omega), so the mass ratio should equal
the width-implied s = (D_b/D_s) r^2 and the speed ratio r^-1/2. Each DEM pair should be the
(4, 4/3, 16/9) twin with omega' = sqrt(3) omega, and reproduce the quoted rho~ and g~. The Fig. 5
claim, a dimensional power ratio of 2.45 for Pair C, is q^3/2 r^1/2 s with Pair C's factors.
"""

from __future__ import annotations

from dataclasses import dataclass

from .resources import ResourceMissing, tables_path
from .scaling import Locomotor, check_pair, g_tilde, power_ratio, rho_tilde
from .tables import PaperTables


@dataclass(frozen=True)
class Row:
    """One line of the report: what is compared, the tabulated value, the required one."""

    item: str
    tabulated: float
    required: float
    note: str = ""

    @property
    def rel_diff(self) -> float:
        """(tabulated - required) / required."""
        return self.tabulated / self.required - 1.0


def table1_rows(tables: PaperTables) -> list[Row]:
    """Mass and speed ratios of every Table I row against what its L and D ratios require."""
    rows = []
    for key, pair in tables.experiments.items():
        r = pair.L_big / pair.L_small
        s_width = (pair.D_big / pair.D_small) * r**2
        for i, (m_b, m_s) in enumerate(pair.masses):
            rows.append(Row(f"Pair {key} M_b/M_s [{i + 1}]", m_b / m_s, s_width,
                            f"s = (D_b/D_s) r^2, r = {r:.4f}"))
        for j, (w_b, w_s) in enumerate(pair.omegas):
            rows.append(Row(f"Pair {key} omega_b/omega_s [{j + 1}]", w_b / w_s, r**-0.5,
                            "r^-1/2"))
    return rows


def table1_worst_group_diff(tables: PaperTables) -> dict[str, float]:
    """The largest relative difference of any dimensionless input over each row's 12 combinations."""
    worst = {}
    for key, pair in tables.experiments.items():
        diffs = []
        for _, _, m_b, m_s, w_b, w_s in pair.driving_combinations():
            small = Locomotor(g=pair.g, L=pair.L_small, M=m_s, D=pair.D_small, omega=w_s)
            big = Locomotor(g=pair.g, L=pair.L_big, M=m_b, D=pair.D_big, omega=w_b)
            diffs.append(check_pair(small, big).worst_group_rel_diff)
        worst[key] = max(diffs)
    return worst


def dem_rows(tables: PaperTables) -> list[Row]:
    """DEM pair factors and the quoted rho~, g~ against the tabulated inputs (Figs. 6-8)."""
    rows = []
    rho, D = tables.dem.material.density, tables.dem.material.D
    f = tables.dem.pair_factors
    for mode, pair in tables.dem.pairs.items():
        s, b = pair.small, pair.big
        for name, expr, required in zip(("g", "L", "M", "omega"), f.expressions,
                                        (f.g, f.L, f.M, f.omega), strict=True):
            rows.append(Row(f"{mode} {name}_b/{name}_s", getattr(b, name) / getattr(s, name),
                            required, expr))
        for size, inputs in (("small", s), ("big", b)):
            rows.append(Row(f"{mode} rho~ ({size})", rho_tilde(rho, D, inputs.L, inputs.M),
                            pair.rho_tilde_quoted, "rho D L^2 / M, quoted"))
            rows.append(Row(f"{mode} g~ ({size})", g_tilde(inputs.g, inputs.L, inputs.omega),
                            pair.g_tilde_quoted, "g / (L omega^2), quoted"))
    return rows


def fig5_rows(tables: PaperTables) -> list[Row]:
    """The Fig. 5 dimensional power ratio q^3/2 r^1/2 s for each of the Pair's mass pairs."""
    key = tables.claims.fig5_pair
    pair = tables.experiments[key]
    q, r = 1.0, pair.L_big / pair.L_small
    rows = [Row(f"Pair {key} <P_b>/<P_s>, s = (D_b/D_s) r^2",
                power_ratio(q, r, (pair.D_big / pair.D_small) * r**2),
                tables.claims.fig5_power_ratio, "q^3/2 r^1/2 s against the quoted 2.45")]
    for i, (m_b, m_s) in enumerate(pair.masses):
        rows.append(Row(f"Pair {key} <P_b>/<P_s>, s = M_b/M_s [{i + 1}]",
                        power_ratio(q, r, m_b / m_s), tables.claims.fig5_power_ratio,
                        "q^3/2 r^1/2 s against the quoted 2.45"))
    return rows


def _table(rows: list[Row]) -> list[str]:
    lines = ["| quantity | tabulated | required | difference | rule |", "|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row.item} | {row.tabulated:.4f} | {row.required:.4f} | "
                     f"{100 * row.rel_diff:+.2f} % | {row.note} |")
    return lines


def report_markdown(tables: PaperTables) -> str:
    """The full consistency report as markdown (printed by ``check-tables``, kept in REPORT.md)."""
    try:
        shown = tables.path.resolve().relative_to(tables_path().parent)
    except (ValueError, ResourceMissing):  # a file of the user's own: show it as given
        shown = tables.path
    lines = [f"Tables: `{shown}`", "", "### Table I: big wheel against the scaled small wheel", ""]
    lines += _table(table1_rows(tables))
    lines += ["", "Largest relative difference of any dimensionless input (g~, D L^2/M) over the "
              "12 driving combinations of each row:", ""]
    for key, worst in table1_worst_group_diff(tables).items():
        lines.append(f"- Pair {key}: {100 * worst:.2f} %")
    lines += ["", "### DEM pairs (Figs. 6-8)", ""]
    lines += _table(dem_rows(tables))
    lines += ["", "### Fig. 5: the dimensional power ratio of Pair C", ""]
    lines += _table(fig5_rows(tables))
    return "\n".join(lines) + "\n"
