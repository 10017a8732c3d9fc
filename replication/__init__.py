"""Replication of Slonaker et al., "General scaling relations for locomotion in granular media",
Phys. Rev. E 95, 052901 (2017), doi:10.1103/PhysRevE.95.052901.

Subpackages and modules: ``tables`` (the paper's numbers, SI), ``scaling`` (dimensionless groups,
scaled twins), ``datasets`` (netCDF with provenance), ``pipeline`` and ``cli`` (figures, report),
``runs`` (what produces each dataset), ``figures`` (what draws each figure), ``dem`` (YADE runs).
"""

# the distribution's one version (pyproject.toml reads it there too)
from rft_model import __version__

__all__ = ["__version__"]
