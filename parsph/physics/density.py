"""Hu & Adams density from the particle distribution (paper eq. 2.11).

    theta_a = sum_b W_ab  (self included),   rho_a = m_a theta_a.

theta is the inverse particle volume; density depends only on positions,
not on the neighbours' masses, which keeps the density of particles near the
interface unaffected by the other phase (Hu & Adams 2006).
"""
from numba import njit


@njit(inline="always", cache=True)
def number_density_pair(w):
    """Contribution of one neighbour to theta_a: W_ab."""
    return w
