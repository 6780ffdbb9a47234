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

* acoustic  dt <= C_cfl h / max_k (s_k + |u|_max)          (C_cfl = 1; Morris 1997: 0.25)
* viscous   dt <= C_visc h^2 / nu_max                       (C_visc = 0.125, Morris 1997)
            nu_max: the largest kinematic viscosity a particle sees. Eq. 2.10
            uses the harmonic mean mu_ab = 2 mu_a mu_b / (mu_a + mu_b) between
            phases, so a gas particle beside liquid has mu_ab / rho_g (about
            2 nu_g at a viscosity ratio of 100), larger than nu_g itself.
* capillary dt <= C_cap sqrt(rho_cap h^3 / (2 pi sigma))     (C_cap = 0.5; Brackbill et al. 1992: 0.25)
            Brackbill's rho is the mean of the two sides because his force
            density is shared by both; eq. 2.19 divides the force density by
            each particle's own density, so the gas particles of the band get
            sigma kappa n / rho_g and their capillary waves are the fastest:
            rho_cap = rho_g in two-phase runs (min over the phases).
* force     dt <= C_f sqrt(h / |a|_max)                    (C_f = 0.25)

dt is the global minimum over ranks (the caller reduces it).
"""
import math

import numpy as np
from numba import njit, prange

LIMITS = ("acoustic", "viscous", "capillary", "force")


class TimeStep:
    """The fixed parts of the four limits; ``limits`` adds the flow state."""

    def __init__(self, case):
        d, t = case.derived, case.time
        self.h = d.h
        self.cfl = t.cfl
        self.s_max = max(d.sound_speed_l, d.sound_speed_g)
        self.nu_max = effective_viscosity(d.mu_l, d.rho_l, d.mu_g, d.rho_g, d.two_phase)
        self.dt_viscous = t.viscous_number * d.h ** 2 / self.nu_max if self.nu_max > 0 else math.inf
        if d.two_phase and d.sigma > 0:
            rho_cap = min(d.rho_l, d.rho_g)
            self.dt_capillary = t.capillary_number * math.sqrt(rho_cap * d.h ** 3 / (2 * math.pi * d.sigma))
        else:
            self.dt_capillary = math.inf
        self.force_number = t.force_number

    def local_limits(self, v, acc):
        """The four limits from this rank's owned particles (array of 4)."""
        return self._limits(max_norm(v), max_norm(acc))

    def _limits(self, vmax, amax):
        acoustic = self.cfl * self.h / (self.s_max + vmax)
        force = self.force_number * math.sqrt(self.h / amax) if amax > 0 else math.inf
        return np.array([acoustic, self.dt_viscous, self.dt_capillary, force])

    def local_state(self, x, v, acc, rho, phase, rho0, box):
        """The four limits and the health of this rank's owned particles, as one
        array for one global minimum: the 4 limits, then negated: the density
        error of the gas and of the liquid, the count of non-finite values, the
        count of particles outside the box, the speed of the gas and of the
        liquid (see :func:`step_health`).
        """
        h = step_health(x, v, acc, rho, phase, rho0, box)
        vmax = max(h[0], h[1])
        return np.concatenate([self._limits(vmax, h[2]), -np.asarray(h[3:] + h[:2])])


@njit(parallel=True, cache=True)
def step_health(x, v, acc, rho, phase, rho0, box):
    """One pass over the owned particles for the time step and the per-step checks.

    Returns (max |v| of phase 0, max |v| of phase 1, max |a|, max density error
    of phase 0 and of phase 1, number of particles with a non-finite value,
    number of particles further than one box length ``box`` outside [0, box)
    in any direction: periodic wrapping would fold them back silently).
    Particles with non-finite values are left out of the maxima. Threaded:
    maxima and counts do not depend on the order of the reduction.
    """
    v0 = 0.0
    v1 = 0.0
    am = 0.0
    e0 = 0.0
    e1 = 0.0
    bad = 0
    out = 0
    for a in prange(v.shape[0]):
        sv = 0.0
        sa = 0.0
        outside = 0
        for d in range(v.shape[1]):
            sv += v[a, d] * v[a, d]
            sa += acc[a, d] * acc[a, d]
            if x[a, d] < -box or x[a, d] >= 2.0 * box:
                outside = 1
        e = abs(rho[a] / rho0[phase[a]] - 1.0)
        if not (math.isfinite(sv) and math.isfinite(sa) and math.isfinite(e)):
            bad += 1
            continue
        out += outside
        am = max(am, sa)
        if phase[a] == 1:
            e1 = max(e1, e)
            v1 = max(v1, sv)
        else:
            e0 = max(e0, e)
            v0 = max(v0, sv)
    return math.sqrt(v0), math.sqrt(v1), math.sqrt(am), e0, e1, float(bad), float(out)


def effective_viscosity(mu_l, rho_l, mu_g, rho_g, two_phase):
    """The largest kinematic viscosity of eq. 2.10 any particle sees (module doc)."""
    if not two_phase:
        return mu_l / rho_l
    mu_lg = 2.0 * mu_l * mu_g / (mu_l + mu_g) if mu_l + mu_g > 0 else 0.0
    return max(mu_l / rho_l, mu_g / rho_g, mu_lg / min(rho_l, rho_g))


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


@njit(parallel=True, cache=True)
def kick(v, acc, half_dt):
    """v += half_dt acc, threaded (the same roundings as numpy's two operations)."""
    for a in prange(v.shape[0]):
        for d in range(v.shape[1]):
            v[a, d] += half_dt * acc[a, d]


@njit(parallel=True, cache=True)
def drift(x, v, dt):
    """x += dt v (eq. 2.8), threaded."""
    for a in prange(x.shape[0]):
        for d in range(x.shape[1]):
            x[a, d] += dt * v[a, d]


@njit(parallel=True, cache=True)
def drift_transport(x, v, acc_tv, dt):
    """x += dt (v + dt/2 a~): the drift with the transport velocity v~ of
    :mod:`parsph.physics.transport` (Adami et al. 2013; v is v^{n+1/2} here,
    a~ that of the last force evaluation), threaded."""
    half = 0.5 * dt
    for a in prange(x.shape[0]):
        for d in range(x.shape[1]):
            x[a, d] += dt * (v[a, d] + half * acc_tv[a, d])
