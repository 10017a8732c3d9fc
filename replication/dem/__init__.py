"""DEM of the bar wheel (Figs. 6-8): engine-neutral scene specs, tiers, the YADE runner and
dataset assembly.  The scenes themselves live in ``yade_scripts/``."""
