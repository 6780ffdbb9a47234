"""Transport velocity: the background pressure acts on the advection velocity only
(Adami, Hu & Adams 2013, J. Comput. Phys. 241, 292-307, eqs. 10-13).

The particles move with the transport velocity

    v~_a = v_a + (dt/2) a~_a,     dr_a/dt = v~_a,

    a~_a = -(p_b / rho_ref) theta0 sum_b (1/theta_a^2 + 1/theta_b^2)
                 [1 + R (W_ab / W(dr))^4] grad_a W_ab,

while the momentum equation (paper eq. 2.9) keeps the pressure of eq. 2.12
without a background term. The sum is the Hu & Adams form of grad p / rho for
a constant pressure p_b: it vanishes to leading order for any smooth number
density (sum_b V_b f_b grad_a W_ab -> grad f, and V^2 grad theta + grad V = 0),
so only the particle-scale disorder moves a particle, towards a uniform number
density; the pressures the flow itself needs are left alone. The bracket,
R = 0.2, is delta+-SPH's anti-clumping term (Sun, Colagrossi, Marrone & Zhang
2017): 1 at the kernel's edge, 1.2 at one lattice spacing, more for a pair
drawn closer.

Where parsph departs from Adami et al.: for two phases the factor of a~ is
p_b theta0 / rho_ref (rho_ref = rho_l) for every particle, the 1/m_a of the
one-phase form with the liquid's mass, so the same arrangement gives the same
shift in either phase (with 1/m_a the gas, rho_l/rho_g = 1000 times lighter,
would be shifted 1000 times as far); SPHinXsys' transport-velocity correction
is likewise a function of the arrangement alone. The momentum equation keeps
the paper's p_a/theta_a^2 + p_b/theta_b^2 (eq. 2.9), not Adami's
density-weighted inter-particle pressure.
"""
from numba import njit

# delta+-SPH's anti-clumping term (Sun et al. 2017, after Monaghan 2000's
# artificial stress): pairs closer than the lattice spacing are pushed apart
# harder by 1 + R (W_ab / W(dr))^n; on a regular lattice it cancels by symmetry
CLUMP_R = 0.2
CLUMP_N = 4


@njit(inline="always", cache=True)
def transport_pair(inv_theta_a2, inv_theta_b2, f_ab, w_ab, inv_w_dr):
    """Scalar multiplying r_ab in a~_a per unit of p_b theta0 / rho_ref:
    -(1/theta_a^2 + 1/theta_b^2) F(r_ab) [1 + R (W_ab / W(dr))^4], with
    grad_a W_ab = F r_ab and ``inv_w_dr`` = 1 / W(dr)."""
    q = w_ab * inv_w_dr
    q2 = q * q
    return -(inv_theta_a2 + inv_theta_b2) * f_ab * (1.0 + CLUMP_R * q2 * q2)


# The shift of a step, (dt^2 / 2) a~ ~ (dt^2 p_b / rho) sum_b V_b grad W, is that of
# the delta+-SPH particle shifting (Sun, Colagrossi, Marrone & Zhang 2017,
# Comput. Methods Appl. Mech. Engrg. 315, 25-49: dr = -CFL Ma (2h)^2 sum_b grad W V_b,
# i.e. 4 h U dt sum_b grad W V_b) when p_b = 4 rho U h / dt = 4 rho U s_max at
# the acoustic number 1: a shift of a step proportional to the flow speed U, so a
# slow flow is regularised as little as it disorders the particles
TRANSPORT_SHIFT = 4.0


def transport_background_pressure(rho_ref, s_max, velocity_scale):
    """The default p_b of the transport velocity, TRANSPORT_SHIFT rho_ref U s_max
    (the comment above): U the scene's velocity scale, s_max the fastest sound
    speed, which sets the acoustic time step."""
    return TRANSPORT_SHIFT * rho_ref * velocity_scale * s_max
