"""Time stepping: kick-drift-kick leapfrog with a global adaptive time step.

One step of size dt (Verlet / KDK, one force evaluation per step):

    v^{n+1/2} = v^n + dt/2 a^n
    x^{n+1}   = x^n + dt v^{n+1/2}                              (eq. 2.8)
    a^{n+1}   = a(x^{n+1}, v^{n+1/2})
    v^{n+1}   = v^{n+1/2} + dt/2 a^{n+1}

It is second order, time-reversible for the conservative terms, and keeps
total momentum exactly as far as the forces are pairwise antisymmetric. The
viscous force is evaluated with v^{n+1/2}, the usual choice for SPH leapfrog.

Time-step limits (the smallest binds; each is logged by name):

* acoustic  dt <= C_cfl h / max_k (s_k + |u|_max)          (C_cfl = 0.25)
* viscous   dt <= C_visc h^2 / nu_max, nu_max = max(mu_k / rho_k): the gas's
            kinematic viscosity in the paper's cases       (C_visc = 0.125)
* capillary dt <= C_cap sqrt(rho_mean h^3 / (2 pi sigma)), rho_mean = (rho_l + rho_g)/2
            (Brackbill et al. 1992)                        (C_cap = 0.25)
* force     dt <= C_f sqrt(h / |a|_max)                    (C_f = 0.25)

dt is the global minimum over ranks (the caller reduces it).
"""
import math

import numpy as np
from numba import njit

LIMITS = ("acoustic", "viscous", "capillary", "force")


class TimeStep:
    """The fixed parts of the four limits; ``limits`` adds the flow state."""

    def __init__(self, case):
        d, t = case.derived, case.time
        self.h = d.h
        self.cfl = t.cfl
        self.s_max = max(d.sound_speed_l, d.sound_speed_g)
        nu = [d.mu_l / d.rho_l] + ([d.mu_g / d.rho_g] if d.two_phase else [])
        nu_max = max(nu)
        self.dt_viscous = t.viscous_number * d.h ** 2 / nu_max if nu_max > 0 else math.inf
        if d.two_phase and d.sigma > 0:
            rho_mean = 0.5 * (d.rho_l + d.rho_g)
            self.dt_capillary = t.capillary_number * math.sqrt(rho_mean * d.h ** 3 / (2 * math.pi * d.sigma))
        else:
            self.dt_capillary = math.inf
        self.force_number = t.force_number

    def local_limits(self, v, acc):
        """The four limits from this rank's owned particles (array of 4)."""
        vmax = max_norm(v)
        amax = max_norm(acc)
        acoustic = self.cfl * self.h / (self.s_max + vmax)
        force = self.force_number * math.sqrt(self.h / amax) if amax > 0 else math.inf
        return np.array([acoustic, self.dt_viscous, self.dt_capillary, force])


def choose(limits):
    """(dt, name of the binding limit) from the globally reduced limits."""
    k = int(np.argmin(limits))
    return float(limits[k]), LIMITS[k]


@njit(cache=True)
def max_norm(u):
    """max_a |u_a| of an (n, dim) array (0 if empty), without temporaries."""
    m = 0.0
    for a in range(u.shape[0]):
        s = 0.0
        for d in range(u.shape[1]):
            s += u[a, d] * u[a, d]
        if s > m:
            m = s
    return math.sqrt(m)


@njit(cache=True)
def two_largest_displacements(x, x0):
    """The two largest |x_a - x0_a| (0 where fewer particles): the Verlet-list
    travel since the last build. A pair's separation has changed by at most the
    sum of its two displacements, so the list holds while the sum of the two
    largest is below the skin."""
    m1 = 0.0
    m2 = 0.0
    for a in range(x.shape[0]):
        s = 0.0
        for d in range(x.shape[1]):
            dd = x[a, d] - x0[a, d]
            s += dd * dd
        if s > m1:
            m2 = m1
            m1 = s
        elif s > m2:
            m2 = s
    return math.sqrt(m1), math.sqrt(m2)


def kick(v, acc, half_dt):
    v += half_dt * acc


def drift(x, v, dt):
    x += dt * v
