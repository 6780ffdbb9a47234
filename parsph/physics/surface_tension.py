"""CSF surface tension (paper eqs. 2.13-2.19; Brackbill et al. 1992, Morris 2000).

Colour c = 1 in the liquid, 0 in the gas (``phase``).

* Smoothed colour, eq. 2.17:  c~_a = sum_b c_b W_ab / theta_b   (Omega_b = 1/theta_b).
* Normal, eq. 2.16:  n_a = sum_b (c~_b - c~_a) grad_a W_ab / theta_b.
  (We read the prefactor of eq. 2.16 as 1, the Morris (2000) form, so that
  delta_s = |n| = |grad c| has the dimension 1/length required by eq. 2.13.)
* Mask (Morris 2000): N_a = |n_a| > 0.01/h; masked particles take no part.
* Curvature, eq. 2.18 with Morris' correction for missing neighbours:
  kappa_a = - sum_b N_b (n^_b - n^_a) . grad_a W_ab / theta_b
              / sum_b N_b W_ab / theta_b,       for N_a, else 0.
  n points into the liquid, so a circular drop of radius R has kappa = 1/R.
* Force, eq. 2.19:  a_a = sigma kappa_a n_a / rho_a for unmasked particles.

Momentum. Unlike the pair terms (2.9, 2.10, 2.20), eq. 2.19 is not a sum of
antisymmetric pair forces, so its discrete net force sum_a m_a a_a is not
exactly zero (in the continuum the integral of sigma kappa n over a closed
interface vanishes). With ``flow.csf_zero_net_force`` (default true) that
discretisation residue is removed each step as a uniform acceleration
-F_net / M of all particles (a Galilean correction that leaves relative
motion unchanged), so total momentum is conserved to round-off; the residue
|F_net| / sum_a |m_a a_a| is reported in stats.csv (``csf_net_force``).

A pairwise momentum-conserving variant, sigma kappa_ab (c~_a/theta_a^2 +
c~_b/theta_b^2) grad W, was tried and rejected: where kappa varies across the
masked band it is not a gradient of c~, and it gave 40 % of the Laplace force
on a static drop.
"""
from numba import njit


def normal_threshold(h):
    """|n| below which a particle is excluded from surface tension (Morris 2000)."""
    return 0.01 / h


@njit(inline="always", cache=True)
def csf_acceleration(sigma, kappa_a, rho_a):
    """Scalar multiplying n_a in du_a/dt (eq. 2.19)."""
    return sigma * kappa_a / rho_a
