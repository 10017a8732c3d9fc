"""A lightweight resistive-force-theory (RFT) model of driven wheels in granular media.

Standalone: SI units in, :class:`xarray.Dataset` out; depends on numpy and xarray only.

>>> from rft_model import Wheel, simulate
>>> ds = simulate(Wheel.lug(L=0.1125, D=0.14), mass=29.3, gravity=1.31, omega=0.2443,
...               xi=2.02e6, periods=6)                                     # doctest: +SKIP
>>> ds.attrs["P_tilde_mean"], ds.attrs["V_tilde_mean"]                      # doctest: +SKIP
"""

from .shapes import Wheel
from .simulate import RFTValidityWarning, run_dataset, simulate, simulate_batch

__all__ = ["Wheel", "simulate", "simulate_batch", "run_dataset", "RFTValidityWarning"]
__version__ = "0.1.0"
