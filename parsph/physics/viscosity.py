"""Viscous term (paper eq. 2.10, Hu & Adams 2006).

    <mu/rho lap u>_a = (1/m_a) sum_b 2 mu_a mu_b/(mu_a + mu_b)
                       (1/theta_a^2 + 1/theta_b^2)
                       r_ab . grad_a W_ab / (r_ab^2 + 0.01 h^2)  u_ab

The harmonic-mean viscosity keeps the shear stress continuous across the
interface. r_ab . grad_a W_ab = F(r) r^2.
"""
import numpy as np
from numba import njit


def harmonic_viscosity(mu):
    """Table mu_ab = 2 mu_a mu_b / (mu_a + mu_b) over the phases (eq. 2.10)."""
    mu = np.asarray(mu, np.float64)
    out = np.empty((len(mu), len(mu)))
    for i, a in enumerate(mu):
        for j, b in enumerate(mu):
            out[i, j] = 2.0 * a * b / (a + b) if a + b > 0 else 0.0
    return out


@njit(inline="always", cache=True)
def viscous_pair(mu_ab, inv_theta_a2, inv_theta_b2, f_ab, r2, eta2):
    """Scalar multiplying u_ab in m_a du_a/dt (eq. 2.10); mu_ab from
    :func:`harmonic_viscosity`."""
    return mu_ab * (inv_theta_a2 + inv_theta_b2) * f_ab * r2 / (r2 + eta2)
