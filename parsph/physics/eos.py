"""Equation of state per phase (paper eq. 2.12) and the sound-speed rule.

    p = B [ (rho / rho0)^gamma - 1 ] + p_b,   B = s^2 rho0 / gamma,

gamma = 7 for the liquid and 1.4 for the gas (paper section 2.2). ``p_b`` is
an optional background pressure (0 in the paper).

Sound-speed rule (DESIGN.md): both phases share the same B, so that a
pressure balance across the interface implies the same relative density
change on both sides:  s_g = s_l sqrt(gamma_g rho_l / (gamma_l rho_g)).
The liquid's s_l is chosen for <= 1 % density fluctuation: with
delta rho / rho ~ (U/s)^2 for flow and ~ p_cap / (rho s^2) for a capillary
pressure p_cap, requiring both <= 1 % gives

    s_l = 10 max(U, sqrt(p_cap / rho_l)),

with U the velocity scale of the scene and p_cap its capillary pressure
(sigma / r0 for the 2D column, sigma / R for a 2D drop, 2 sigma / R for a
sphere). ``flow.sound_speed_l`` overrides it.
"""
import math

from numba import njit


def sound_speed_rule(velocity_scale, capillary_pressure, rho_l):
    """Liquid sound speed for <= 1 % density fluctuation (see module doc)."""
    return 10.0 * max(velocity_scale, math.sqrt(max(capillary_pressure, 0.0) / rho_l))


def gas_sound_speed(s_l, rho_l, rho_g, gamma_l, gamma_g):
    """Gas sound speed giving the same B = s^2 rho0 / gamma as the liquid."""
    return s_l * math.sqrt(gamma_g * rho_l / (gamma_l * rho_g))


@njit(inline="always", cache=True)
def pressure(rho, rho0, b_coeff, gamma, p_back):
    """Tait-type EOS, eq. 2.12."""
    return b_coeff * ((rho / rho0) ** gamma - 1.0) + p_back
