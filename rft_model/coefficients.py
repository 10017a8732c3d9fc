"""Generic RFT stress coefficients of Li, Zhang & Goldman (2013).

The fit (Science 339:1408, 2013, supplementary Table S2) is a discrete Fourier series in the
plate tilt ``beta`` and the motion direction ``gamma``::

    alpha_z = A00 + A10 cos 2b + B11 sin(2b + g) + B01 sin g + Bm11 sin(-2b + g)
    alpha_x = C11 cos(2b + g) + C01 cos g + Cm11 cos(-2b + g) + D10 sin 2b

Angles follow the project's convention (x forward, z up): ``gamma = atan2(-v_z, -v_x)`` of the
element velocity and ``beta = atan2(n_x, n_z)`` of its outward normal. The stress on the body is
``xi * depth * (alpha_x, alpha_z)`` in global axes (paper, Sec. II).

Expanding the sums of angles gives a form that is affine in the unit vector
``u = (cos gamma, sin gamma) = -v/|v|`` and needs no trigonometric call (``c2 = cos 2b =
n_z^2 - n_x^2``, ``s2 = sin 2b = 2 n_x n_z``)::

    alpha = a0(c2, s2) + C(c2, s2) @ u

which :func:`alpha_affine` returns and the force kernel uses.
"""

from __future__ import annotations

import numpy as np

# Parameters: Li et al. (2013) Table S2, dimensionless.
A00 = 0.206
A10 = 0.169
B11 = 0.212
B01 = 0.358
BM11 = 0.055
C11 = -0.124
C01 = 0.253
CM11 = 0.007
D10 = 0.088


def alpha_angles(beta, gamma):
    """Generic coefficients from the angles, written exactly as the Fourier series.

    Parameters
    ----------
    beta : array_like
        Plate tilt [rad], ``atan2(n_x, n_z)`` of the outward normal (any branch).
    gamma : array_like
        Motion direction [rad], ``atan2(-v_z, -v_x)``; ``pi/2`` is straight down.

    Returns
    -------
    alpha_x, alpha_z : numpy.ndarray
        Dimensionless stress coefficients (stress per unit depth per ``xi``).
    """
    b = np.asarray(beta, dtype=float)
    g = np.asarray(gamma, dtype=float)
    alpha_z = (A00 + A10 * np.cos(2 * b) + B11 * np.sin(2 * b + g) + B01 * np.sin(g)
               + BM11 * np.sin(-2 * b + g))
    alpha_x = (C11 * np.cos(2 * b + g) + C01 * np.cos(g) + CM11 * np.cos(-2 * b + g)
               + D10 * np.sin(2 * b))
    return alpha_x, alpha_z


def alpha_affine(c2, s2):
    """The coefficients as an affine function of the motion direction.

    Parameters
    ----------
    c2, s2 : numpy.ndarray
        ``cos 2 beta`` and ``sin 2 beta`` of each element (same shape).

    Returns
    -------
    a0 : numpy.ndarray, shape ``c2.shape + (2,)``
        Direction-independent part ``(a0_x, a0_z)``.
    C : numpy.ndarray, shape ``c2.shape + (2, 2)``
        Matrix with ``alpha = a0 + C @ (cos gamma, sin gamma)``; rows are (x, z).
    """
    a0 = np.stack([D10 * s2, A00 + A10 * c2], axis=-1)
    cxx = C11 * c2 + C01 + CM11 * c2
    cxz = (CM11 - C11) * s2
    czx = (B11 - BM11) * s2
    czz = B11 * c2 + B01 + BM11 * c2
    C = np.stack([np.stack([cxx, cxz], axis=-1), np.stack([czx, czz], axis=-1)], axis=-2)
    return a0, C


def alpha_from_vectors(normal, velocity):
    """Generic coefficients for unit normals and non-zero velocities (no trigonometry).

    Parameters
    ----------
    normal : array_like, shape (..., 2)
        Outward unit normals ``(n_x, n_z)``.
    velocity : array_like, shape (..., 2)
        Element velocities ``(v_x, v_z)`` [any unit]; only the direction matters.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        ``(alpha_x, alpha_z)``.
    """
    n = np.asarray(normal, dtype=float)
    v = np.asarray(velocity, dtype=float)
    c2 = n[..., 1] ** 2 - n[..., 0] ** 2
    s2 = 2.0 * n[..., 0] * n[..., 1]
    a0, C = alpha_affine(c2, s2)
    u = -v / np.linalg.norm(v, axis=-1, keepdims=True)
    return a0 + np.einsum("...ij,...j->...i", C, u)
