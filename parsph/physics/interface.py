"""Interface correction (paper eq. 2.20; Szewc et al. 2013, 2015).

    Xi_a = (epsilon/m_a) sum_{b: c_b != c_a} (1/theta_a^2 + 1/theta_b^2) grad_a W_ab

The paper calls it a small *repulsive* interaction between the phases; as
grad_a W_ab points from a towards b, the repulsion is the term with the sign
of a pressure, -(epsilon/m_a) (...) grad_a W_ab, which is what we apply.
epsilon has the units of pressure (here rho_l u0^2). epsilon = 0 removes it.
"""
from numba import njit


@njit(inline="always", cache=True)
def interface_pair(epsilon, inv_theta_a2, inv_theta_b2, f_ab):
    """Scalar multiplying r_ab in m_a du_a/dt (eq. 2.20, repulsive)."""
    return -epsilon * (inv_theta_a2 + inv_theta_b2) * f_ab
