"""Total momentum is conserved to round-off (two phases, CSF and eq. 2.20 on)."""
import numpy as np

from ..helpers import make_sim


def test_momentum_conserved_over_100_steps():
    case, sim = make_sim({"scene": "rayleigh_plateau", "dim": 2,
                          "resolution": {"L_over_h": 24, "h_over_dr": 2.0},
                          "flow": {"epsilon": 0.5}})
    p = sim.pipeline
    assert p.surface_tension and p.interface and p.viscous and p.zero_net_force
    assert p.transport               # the transport velocity moves particles, not momentum
    sim.forces()

    def momentum():
        # masses from the current phases: a rebuild re-sorts the particles by cell
        n = sim.parts.n_owned
        mass, v = p.mass[sim.parts.phase[:n]], sim.parts.v[:n]
        return (mass[:, None] * v).sum(axis=0), (mass * np.sqrt((v * v).sum(axis=1))).sum()

    p0, scale = momentum()
    residues = []
    for _ in range(100):
        dt, _ = sim.global_dt()
        sim.advance(dt)
        residues.append(p.csf_net_force)
    p1, _ = momentum()
    drift = np.abs(p1 - p0).max() / scale
    print(f"relative momentum drift after 100 steps: {drift:.2e}")
    assert drift < 1e-12
    # the flow did move: the test is not vacuous
    assert np.abs(sim.parts.acc[:, 1]).max() > 0
    # the CSF net-force residue removed each step is a small discretisation error
    print(f"CSF net force / sum |CSF forces|: max {max(residues):.2e}")
    assert max(residues) < 0.02


def test_pair_terms_alone_conserve_momentum_without_correction():
    """Pressure, viscous and interface terms (no surface tension) need no correction.
    (The sound speed is the Mach bound alone, so the particles travel the skin
    and the lists are rebuilt within the 100 steps.)"""
    case, sim = make_sim({"scene": "drop", "dim": 2, "resolution": {"L_over_h": 24},
                          "flow": {"sigma": 1e-12, "epsilon": 0.5, "csf_zero_net_force": False,
                                   "sound_speed_l": 3.2},
                          "drop": {"radius": 0.2, "velocity": [0.3, 0.1]}})
    sim.forces()

    def momentum():
        # masses from the current phases: a rebuild re-sorts the particles by cell
        n = sim.parts.n_owned
        mass = sim.pipeline.mass[sim.parts.phase[:n]]
        return (mass[:, None] * sim.parts.v[:n]).sum(axis=0)

    p0 = momentum()
    builds0 = sim.n_builds
    for _ in range(100):
        dt, _ = sim.global_dt()
        sim.advance(dt)
    p1 = momentum()
    assert sim.n_builds > builds0          # the re-sorting rebuilds happened
    assert np.abs(p1 - p0).max() / np.abs(p0).max() < 1e-12
