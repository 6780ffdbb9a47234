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
* Force, eq. 2.19:  a_a = sigma kappa_a n_a / rho_a  ("point" form, the paper's).
  The "pairwise" form (default) writes the same force density sigma kappa grad c~
  with the momentum-conserving Hu & Adams gradient,
  a_a = (sigma/m_a) sum_b kappa_ab (c~_a/theta_a^2 + c~_b/theta_b^2) grad_a W_ab,
  kappa_ab the mean of the unmasked kappa of a and b, so that total momentum
  is conserved to round-off; the point form is not exactly conservative.
"""
from numba import njit


def normal_threshold(h):
    """|n| below which a particle is excluded from surface tension (Morris 2000)."""
    return 0.01 / h


@njit(inline="always", cache=True)
def pair_curvature(kappa_a, kappa_b, mask_a, mask_b):
    """kappa_ab for the pairwise CSF form: mean over the unmasked of a, b."""
    if mask_a and mask_b:
        return 0.5 * (kappa_a + kappa_b)
    if mask_a:
        return kappa_a
    if mask_b:
        return kappa_b
    return 0.0


@njit(inline="always", cache=True)
def csf_pair(sigma, kappa_ab, c_a, c_b, inv_theta_a2, inv_theta_b2, f_ab):
    """Scalar multiplying r_ab in m_a du_a/dt (pairwise CSF, eq. 2.19)."""
    return sigma * kappa_ab * (c_a * inv_theta_a2 + c_b * inv_theta_b2) * f_ab
