"""How exactly the paper's rounded numbers satisfy its own scaling (``check-tables``).

For every Table I row the big wheel should be the (q = 1, r, s) twin of the small one
(Eq. 2: L' = r L, M' = s M, D' = s r^-2 D, omega' = r^-1/2 omega), so the mass ratio should equal
the width-implied s = (D_b/D_s) r^2 and the speed ratio r^-1/2. Each DEM pair should be the
(4, 4/3, 16/9) twin with omega' = sqrt(3) omega, and reproduce the quoted rho~ and g~. The Fig. 5
claim, a dimensional power ratio of 2.45 for Pair C, is q^3/2 r^1/2 s with Pair C's factors.

:func:`check_scaling` refuses a table any of whose rows departs from its rule by more than
``SCALING_RTOL``, the rounding of the paper's printed numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..resources import ResourceMissing, tables_path
from ..scaling import Locomotor, check_pair, g_tilde, power_ratio, rho_tilde
from .fields import TablesError
from .records import PaperTables

#: [-] the largest relative departure of a row from its scaling rule: the paper prints its
#: inputs to three significant figures, each then within half a unit of its third figure, at
#: most 0.5 % of it (at 100), so a ratio of two is within 1 %.  The committed table departs by
#: at most 0.67 % in Table I and 0.90 % in the DEM pairs (the big bar's rho~), from that rounding.
SCALING_RTOL = 0.01


@dataclass(frozen=True)
class Row:
    """One line of the report: what is compared, the tabulated value, the required one."""

    item: str
    tabulated: float
    required: float
    note: str = ""
    field: str = ""  # the YAML path of the value the row tests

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
                            f"s = (D_b/D_s) r^2, r = {r:.4f}", f"experiments.{key}.masses[{i}]"))
        for j, (w_b, w_s) in enumerate(pair.omegas):
            rows.append(Row(f"Pair {key} omega_b/omega_s [{j + 1}]", w_b / w_s, r**-0.5,
                            "r^-1/2", f"experiments.{key}.omegas[{j}]"))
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
                            required, expr,
                            f"dem.pairs.{mode}.big.{name} or dem.pair_factors.{name}"))
        for size, inputs in (("small", s), ("big", b)):
            rows.append(Row(f"{mode} rho~ ({size})", rho_tilde(rho, D, inputs.L, inputs.M),
                            pair.rho_tilde_quoted, "rho D L^2 / M, quoted",
                            f"dem.pairs.{mode}.{size}.M or dem.pairs.{mode}.rho_tilde"))
            rows.append(Row(f"{mode} g~ ({size})", g_tilde(inputs.g, inputs.L, inputs.omega),
                            pair.g_tilde_quoted, "g / (L omega^2), quoted",
                            f"dem.pairs.{mode}.{size}.omega or dem.pairs.{mode}.g_tilde"))
    return rows


def fig5_rows(tables: PaperTables) -> list[Row]:
    """The Fig. 5 dimensional power ratio q^3/2 r^1/2 s for each of the Pair's mass pairs."""
    key = tables.claims.fig5_pair
    pair = tables.experiments[key]
    q, r = 1.0, pair.L_big / pair.L_small
    rows = [Row(f"Pair {key} <P_b>/<P_s>, s = (D_b/D_s) r^2",
                power_ratio(q, r, (pair.D_big / pair.D_small) * r**2),
                tables.claims.fig5_power_ratio, "q^3/2 r^1/2 s against the quoted 2.45",
                "claims.fig5_power_ratio.value")]
    for i, (m_b, m_s) in enumerate(pair.masses):
        rows.append(Row(f"Pair {key} <P_b>/<P_s>, s = M_b/M_s [{i + 1}]",
                        power_ratio(q, r, m_b / m_s), tables.claims.fig5_power_ratio,
                        "q^3/2 r^1/2 s against the quoted 2.45", f"experiments.{key}.masses[{i}]"))
    return rows


def scaling_rows(tables: PaperTables) -> list[Row]:
    """Every row of the report: Table I, the DEM pairs and the Fig. 5 ratio."""
    return table1_rows(tables) + dem_rows(tables) + fig5_rows(tables)


def check_scaling(tables: PaperTables) -> PaperTables:
    """``tables``, when every row departs from its rule by at most ``SCALING_RTOL``.

    Raises
    ------
    TablesError
        Naming the YAML path of the row that departs most, its value, the required one and
        the departure.
    """
    worst = max(scaling_rows(tables), key=lambda row: abs(row.rel_diff))
    if abs(worst.rel_diff) > SCALING_RTOL:
        raise TablesError(
            f"{worst.field}: {worst.item} is {worst.tabulated:.4g}, the scaling requires "
            f"{worst.required:.4g} ({worst.note}): {100 * worst.rel_diff:+.3g} %, beyond the "
            f"{100 * SCALING_RTOL:g} % of the paper's three-figure rounding; check the value "
            "and its unit")
    return tables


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
