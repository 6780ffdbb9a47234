"""Taylor-Green vortices: kinetic energy decays as exp(-4 nu k^2 t) (reference.json)."""
import math
import os

import numpy as np

from parsph.case import load_case

from ..conftest import CASES
from ..helpers import make_sim


def test_kinetic_energy_decay_rate_within_5_percent():
    case = load_case(os.path.join(CASES, "taylor_green2d.yaml"))
    _, sim = make_sim(case.raw)
    d = case.derived
    nu = d.mu_l / d.rho_l
    k = 2 * math.pi * case.params["wavenumber"]
    expected = 4 * nu * k * k
    t_end = case.time.end * d.t_c
    sim.forces()
    ts, kes = [], []
    while sim.t < t_end:
        st = sim.stats()
        ts.append(st["t"])
        kes.append(st["kinetic_energy"])
        dt, _ = sim.global_dt()
        sim.advance(min(dt, t_end - sim.t + 1e-15))
    rate = -np.polyfit(ts, np.log(kes), 1)[0]
    err = abs(rate - expected) / expected
    print(f"TG decay rate {rate:.4f} vs exact {expected:.4f}: error {100 * err:.2f} %")
    assert err < 0.05
