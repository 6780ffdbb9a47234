"""Transport velocity: the background pressure acts on the advection velocity only
(Adami, Hu & Adams 2013, J. Comput. Phys. 241, 292-307, eqs. 10-13).

The particles move with the transport velocity

    v~_a = v_a + (dt/2) a~_a,     dr_a/dt = v~_a,

    a~_a = -(p_b / rho_ref) theta0 sum_b (1/theta_a^2 + 1/theta_b^2) grad_a W_ab,

while the momentum equation (paper eq. 2.9) keeps the pressure of eq. 2.12
without a background term. The sum is the Hu & Adams form of grad p / rho for
a constant pressure p_b: it vanishes to leading order for any smooth number
density (sum_b V_b f_b grad_a W_ab -> grad f, and V^2 grad theta + grad V = 0),
so only the particle-scale disorder moves a particle, towards a uniform number
density; the pressures the flow itself needs are left alone.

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


@njit(inline="always", cache=True)
def transport_pair(inv_theta_a2, inv_theta_b2, f_ab):
    """Scalar multiplying r_ab in a~_a per unit of p_b theta0 / rho_ref:
    -(1/theta_a^2 + 1/theta_b^2) F(r_ab), with grad_a W_ab = F r_ab."""
    return -(inv_theta_a2 + inv_theta_b2) * f_ab


# Adami et al. take p_b = rho c^2 at an acoustic number of 0.25 (PySPH's
# transport-velocity Taylor-Green: c0 = 10 U, p_b = p0 = rho0 c0^2); the shift of a
# step, (dt^2 / 2) a~, is the same at parsph's acoustic number 1 with rho c^2 / 16.
# Measured around it (docs/validation.md, "The transport velocity"): the 2D column
# at L/h = 32 keeps its density target and breaks within 0.05 t+ from rho c^2 / 64
# to rho c^2 / 4, and at rho c^2 its density errors reach 7-14 %
TRANSPORT_SHIFT = 1.0 / 16.0


def transport_background_pressure(rho_ref, s_max):
    """The default p_b of the transport velocity: rho_ref s_max^2 / 16, the
    per-step shift of Adami et al.'s p_b = rho c^2 at their acoustic number 0.25
    when parsph steps at its default 1, for the fastest sound speed s_max (which
    sets the acoustic time step, so the shift of a step is a fixed share of the
    arrangement's disorder)."""
    return rho_ref * s_max ** 2 * TRANSPORT_SHIFT
