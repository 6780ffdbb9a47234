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

Density-weighted delta (``flow.surface_tension_form: density_weighted``). Eq.
2.19 divides one force density by rho_a, so at rho_l / rho_g = 1000 a gas
particle in the band gets 1000 times the acceleration of its liquid neighbour,
the source of the gas's spurious currents. Brackbill et al. (1992) scale the
force density with rho / <rho> so that the heavy side carries it; Adami, Hu &
Adams (2010) weigh the colour gradient with rho_b / (rho_a + rho_b) to the same
end. Here the paper's force of each masked gas particle b, F_b = sigma kappa_b
n_b / theta_b, is handed to the liquid particles a beside it in proportion to
W_ab / theta_a:

    F_{b->a} = F_b W_ab / (theta_a c~_b),    sum over liquid a of W_ab / theta_a = c~_b (eq. 2.17),

so the whole of F_b arrives, at most 2h from where the paper puts it, and the
gas particle keeps no CSF acceleration. A masked gas particle with no liquid
within 2h (c~_b = 0, the outer tail of the band: about 0.5 % of the total force
on the static drop, at up to 5 % of the largest gas acceleration of the
paper's form) keeps its own force, so the total force is the paper's exactly.
The geometry (n, the mask and each particle's kappa, eqs. 2.16-2.18) is the
paper's; only the carrier changes, from a gas particle (1/rho_g) to liquid
(1/rho_l). What it gives and costs (gas currents 4.5x lower in the 2D column;
the static drop's Laplace jump 16 % low, as the liquid's edge row draws back
from the gas with nothing pulling the gas after it) is in docs/validation.md.

Two simpler weightings were tried on the static drop (L/h = 24) and rejected:
Adami's pairwise form with the raw colour lost 20 % of the force within
1.5 t_c as the liquid's edge row drew back from the gas; one band density for
every particle (a = sigma kappa n / rho*, rho* = sum m|n| / sum V|n|) moved the
force to the liquid side, where kappa is larger, and over-stated the Laplace
jump by 11 % (the paper's form 4 %).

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


@njit(inline="always", cache=True)
def transfer_weight(w_ab, color_b):
    """Share of a gas particle's CSF force that liquid neighbour a receives, per
    unit 1/theta_a: W_ab / c~_b (density-weighted form)."""
    return w_ab / color_b
