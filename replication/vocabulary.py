"""The package's words for what it runs, each defined once.

- ``MODES``: the paper's three locomotion modes of the DEM bar wheel (Figs. 6-8), in the
  paper's order.
- ``SIZES``: the two tests of a pair, the small (lab) one first, then its scaled big twin.
- ``TIERS``: the numerical tiers of ``paper_tables.yaml`` (``modelling.dem_tiers``), cheapest
  first.
- ``ENGINES``: the DEM engines a tier may name.
- ``PAPER_TIER``: the tier at the paper's contact stiffness in the paper's engine, whose pairs
  are the replication of Figs. 6-8 wherever they are committed.
- ``PAPER_STIFFNESS``: the paper's contacts as a stiffness factor f = k used / k paper [-].
"""
MODES = ("walking", "trudging", "skipping")
SIZES = ("small", "big")
TIERS = ("smoke", "quick", "paper", "paper_yade")
ENGINES = ("yade", "lammps")
PAPER_TIER = "paper"
PAPER_STIFFNESS = 1.0
