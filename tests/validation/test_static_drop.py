"""Static drop (2D, density ratio 1000) at the defaults: Laplace jump sigma/R within 2 %,
both phases within the density-error target."""
import os

import numpy as np

from parsph.case import load_case

from ..conftest import CASES
from ..helpers import make_sim


def laplace_jump(sim, case):
    """Mean pressure inside (r < R - 2h) minus outside (r > R + 2h, within 0.45 L)."""
    p = sim.parts
    n = p.n_owned
    d = case.derived
    r = np.sqrt(((p.x[:n] - 0.5 * d.L) ** 2).sum(axis=1))
    R = case.params["radius"]
    inside = r < R - 2 * d.h
    outside = (r > R + 2 * d.h) & (r < 0.45 * d.L)
    return p.p[:n][inside].mean() - p.p[:n][outside].mean()


def test_laplace_pressure_jump_2d():
    case = load_case(os.path.join(CASES, "drop2d.yaml"))
    _, sim = make_sim(case.raw)
    d = case.derived
    t_end = case.time.end * d.t_c
    sim.forces()
    jumps = []
    while sim.t < t_end:
        dt, _ = sim.global_dt()
        sim.advance(dt)
        if sim.t > 0.5 * t_end and sim.step % 20 == 0:
            jumps.append(laplace_jump(sim, case))
    jump = float(np.mean(jumps))
    exact = d.sigma / case.params["radius"]
    n = sim.parts.n_owned
    v, gas = sim.parts.v[:n], sim.parts.phase[:n] == 0
    ca_gas = d.mu_g * np.sqrt((v[gas] ** 2).sum(axis=1)).max() / d.sigma
    err_g, err_l = sim.max_density_error
    print(f"sound speed {d.sound_speed_l:.3g} ({d.sound_speed_rule}); Laplace jump {jump:.4f} vs "
          f"sigma/R = {exact:.4f} ({100 * (jump / exact - 1):+.2f} %); density error liquid "
          f"{100 * err_l:.2f} %, gas {100 * err_g:.2f} %; spurious capillary number of the gas "
          f"mu_g |u_g|max / sigma = {ca_gas:.2e}")
    assert abs(jump / exact - 1) < 0.02
    assert err_l <= d.density_error_target and err_g <= d.density_error_target
    # spurious currents of the paper's CSF form (4.8e-4 measured at the defaults)
    assert ca_gas < 1e-3
