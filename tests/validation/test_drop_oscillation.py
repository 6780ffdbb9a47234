"""Oscillating 2D drop (density ratio 1000): the mode-2 frequency against Lamb's.

A liquid cylinder of radius R in a light gas, its surface r = R (1 + a cos 2 theta),
oscillates at omega_n^2 = n (n^2 - 1) sigma / ((rho_l + rho_g) R^3) (Lamb 1932,
Hydrodynamics, art. 275, in 2D); viscosity damps it at about 2 n (n - 1) nu / R^2
and lowers the frequency to sqrt(omega_n^2 - damping^2). The half-periods are read
from the zero crossings of <x^2> - <y^2> of the liquid. This is the check that
the background pressure (the transport velocity's, physics/transport.py, its
U the mode's surface speed) adds no stiffness of its own to a capillary flow:
one that did would raise the frequency.
"""
import math
import os

import numpy as np
import pytest

from parsph.case import load_case

from ..conftest import CASES
from ..helpers import make_sim

OVERRIDES = ["drop.mode=2", "drop.amplitude=0.05", "flow.mu_l=0.02", "time.end=3.0"]
# the frequency converges from below with the drop's resolution (docs/validation.md,
# "Lamb's mode 2"): the shipped L/h 32 (R = 6.4 h) just misses, L/h 48 (R = 9.6 h) holds
SHORT_AT_32 = pytest.mark.xfail(strict=False, reason="-2.07 % at the shipped L/h 32 (p_b 775; "
                                "p_b = 0: -3.18 %); -1.76 % at L/h 48 (docs/validation.md)")


def _frequency(case):
    _, sim = make_sim(case.raw)
    t_end = case.time.end * case.derived.t_c
    sim.forces()
    ts, qs = [], []
    while sim.t < t_end:
        if sim.step % 10 == 0:
            n = sim.parts.n_owned
            xl = sim.parts.x[:n][sim.parts.phase[:n] == 1]
            xl = xl - xl.mean(axis=0)
            ts.append(sim.t)
            qs.append((xl[:, 0] ** 2).mean() - (xl[:, 1] ** 2).mean())
        dt, _ = sim.global_dt()
        sim.advance(dt)
    ts, qs = np.array(ts), np.array(qs)
    i = np.where(np.sign(qs[:-1]) * np.sign(qs[1:]) < 0)[0]
    crossings = ts[i] - qs[i] * (ts[i + 1] - ts[i]) / (qs[i + 1] - qs[i])
    return math.pi / np.diff(crossings).mean(), len(crossings)


# about 2 and 10 minutes: make test-slow runs them
@pytest.mark.slow
@pytest.mark.parametrize("l_over_h", [pytest.param(32, marks=SHORT_AT_32), 48])
def test_mode_2_frequency_within_2_percent_of_lamb(l_over_h):
    """At the transport-velocity defaults (p_b from the mode's surface speed):
    within 2 % of Lamb's frequency."""
    case = load_case(os.path.join(CASES, "drop2d.yaml"), OVERRIDES + [f"resolution.L_over_h={l_over_h}"])
    d, R = case.derived, case.params["radius"]
    omega, n_cross = _frequency(case)
    omega_n = math.sqrt(6 * d.sigma / ((d.rho_l + d.rho_g) * R ** 3))
    damping = 2 * 2 * (2 - 1) * (d.mu_l / d.rho_l) / R ** 2
    exact = math.sqrt(omega_n ** 2 - damping ** 2)
    print(f"p_b {d.background_pressure:.4g}: mode-2 omega {omega:.3f} vs Lamb {exact:.3f} "
          f"({100 * (omega / exact - 1):+.2f} %) from {n_cross} zero crossings")
    assert d.background_pressure > 0 and n_cross >= 5
    assert abs(omega / exact - 1) < 0.02
