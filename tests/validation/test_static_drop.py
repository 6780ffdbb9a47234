"""Static drop (2D, density ratio 1000): Laplace jump sigma/R within 5 %."""
import math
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
    v = sim.parts.v[:sim.parts.n_owned]
    ca = d.mu_l * np.sqrt((v * v).sum(axis=1)).max() / d.sigma
    print(f"Laplace jump {jump:.4f} vs sigma/R = {exact:.4f} "
          f"({100 * (jump / exact - 1):+.2f} %); spurious-current capillary number {ca:.2e}")
    assert abs(jump / exact - 1) < 0.05
    assert math.isfinite(ca)
