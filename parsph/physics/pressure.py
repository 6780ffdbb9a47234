"""Pressure term of the momentum equation (paper eq. 2.9, Hu & Adams 2006).

    <grad p / rho>_a = (1/m_a) sum_b (p_a/theta_a^2 + p_b/theta_b^2) grad_a W_ab

With grad_a W_ab = F(r) r_ab the acceleration contribution is
-(1/m_a) (p_a/theta_a^2 + p_b/theta_b^2) F r_ab: antisymmetric in (a, b),
so the term conserves momentum exactly.
"""
from numba import njit


@njit(inline="always", cache=True)
def pressure_pair(pt_a, pt_b, f_ab):
    """Scalar multiplying r_ab in m_a du_a/dt (eq. 2.9, with the minus sign);
    p_over_theta2 = p / theta^2 per particle (stage 1)."""
    return -(pt_a + pt_b) * f_ab
