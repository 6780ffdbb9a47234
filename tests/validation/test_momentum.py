"""Total momentum is conserved to round-off (two phases, CSF and eq. 2.20 on)."""
import numpy as np

from ..helpers import make_sim


def test_momentum_conserved_over_100_steps():
    case, sim = make_sim({"scene": "rayleigh_plateau", "dim": 2,
                          "resolution": {"L_over_h": 16, "h_over_dr": 2.0},
                          "flow": {"epsilon": 0.5}})
    p = sim.pipeline
    assert p.surface_tension and p.interface and p.st_form == "pairwise"
    sim.forces()
    mass = p.mass[sim.parts.phase]

    def momentum():
        v = sim.parts.v[:sim.parts.n_owned]
        return (mass[:, None] * v).sum(axis=0), (mass * np.sqrt((v * v).sum(axis=1))).sum()

    p0, scale = momentum()
    for _ in range(100):
        dt, _ = sim.global_dt()
        sim.advance(dt)
    p1, _ = momentum()
    drift = np.abs(p1 - p0).max() / scale
    print(f"relative momentum drift after 100 steps: {drift:.2e}")
    assert drift < 1e-12
    # the flow did move: the test is not vacuous
    assert np.abs(sim.parts.acc[:, 1]).max() > 0
