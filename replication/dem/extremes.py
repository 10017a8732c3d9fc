"""Stiff and extreme DEM cases: each must finish, stay finite and create no energy.

A case is one row of ``CASES``: a name, a mode and knob values (``replication.dem.knobs``),
run as the small test of that mode at the numerics of a tier, on a fixed bed (``FIXED_BED``: no
moving window, so the grains at the end are the grains at the start less those removed):

- ``stiff_x10``: the small walking test at 10 times the paper's stiffness (f = 10), on the
  soft bed of the numerics tier stiffened to f = 10;
- ``moon_twin``: the scaled twin of the small walking test at Moon gravity, 1.62 m/s^2, with
  the same grains and bar (q = 1.62 / 9.8, r = s = 1: omega' = sqrt(q) omega,
  ``replication.scaling.scaled_twin``);
- ``heavy_trudging``: the small trudging test with 10 times its mass;
- ``fast_skipping``: the small skipping test at 3 times its omega.

The step is the spec's rule (dt = dt_factor sqrt(m_min / k_used), refused beyond the stability
limit), so a stiffer contact gets a smaller step without being told.  Grains that leave the
domain (above ``exit_height_L`` L, behind or ahead of the walls, under the floor) are removed and
counted by the scene.  Each run is checked by ``replication.dem.energy.energy_balance``.
"""
from __future__ import annotations

from dataclasses import dataclass

from .specs import WheelRunSpec
from .variants import Variant

#: Smoke-sized fixed bed for the extreme cases [units of L].
BED_LENGTH_L = 4.0
BED_DEPTH_L = 0.3
#: The knobs every case shares: the fixed bed, snapshots at the first sample and the end.
FIXED_BED = {"bed_length_L": BED_LENGTH_L, "bed_depth_L": BED_DEPTH_L, "window": "fixed",
             "snapshots": (0.0, 1.0)}
MOON_G = 1.62  # [m/s^2]
#: Stiffness factor of the stiff case [-] (k used / k paper).
STIFF_FACTOR = 10.0
#: [-] the smoke tier's stiffness factor, at which the stiff case's bed settles before it is
#: stiffened: ``build_bed.py`` does not settle a bed at f = 10 within its budget
#: (``yade_scripts/stiffen_bed.py`` stiffens it x2 per stage).
SOFT_FACTOR = 0.01


@dataclass(frozen=True)
class Case:
    """One extreme case: the small test of ``variant``'s mode with its knobs and ``FIXED_BED``."""

    name: str
    variant: Variant

    def spec(self, tables, duration_t_tilde: float = 0.5,
             numerics_tier: str = "smoke") -> WheelRunSpec:
        """Its run spec, ``duration_t_tilde`` units of sqrt(L/g) long at the numerics of
        ``numerics_tier`` unless the case sets them."""
        v = Variant.of(self.variant.mode, **self.variant.kw, **FIXED_BED,
                       duration_t_tilde=float(duration_t_tilde))
        return v.specs(tables, numerics_tier)["small"]


CASES: dict[str, Case] = {c.name: c for c in (
    Case("stiff_x10", Variant.of("walking", stiffness_factor=STIFF_FACTOR,
                                 stiffened_from=SOFT_FACTOR)),
    Case("moon_twin", Variant.of("walking", gravity=MOON_G)),
    Case("heavy_trudging", Variant.of("trudging", mass_factor=10.0)),
    Case("fast_skipping", Variant.of("skipping", omega_factor=3.0)),
)}
#: Cases the test suite runs.  The Moon twin settles a bed of its own at 1.62 m/s^2, several
#: times the others' cost, so the suite checks it in the committed dataset only.
CHEAP = ("heavy_trudging", "fast_skipping")
#: Cases in ``data/dem_extremes.nc``: all.
DATASET_CASES = tuple(CASES)


def case_spec(tables, case: str, duration_t_tilde: float = 0.5,
              numerics_tier: str = "smoke") -> WheelRunSpec:
    """The run spec of the case named ``case`` (one of ``CASES``; see :meth:`Case.spec`)."""
    if case not in CASES:
        raise ValueError(f"case: {case!r} is not one of {list(CASES)}")
    return CASES[case].spec(tables, duration_t_tilde, numerics_tier)
