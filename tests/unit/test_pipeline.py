"""Each scene gets only the stages and terms it needs."""
import numpy as np
import pytest

from parsph.case import build_case
from parsph.stages import Pipeline

from ..helpers import make_sim


def test_single_phase_runs_no_surface_terms():
    p = Pipeline(build_case({"scene": "taylor_green", "resolution": {"L_over_h": 16}}))
    assert not p.surface_tension and not p.interface and p.viscous
    assert "colour" not in p.describe() and "CSF" not in p.describe()


def test_epsilon_zero_drops_interface_and_zero_viscosity_drops_viscous():
    base = {"scene": "drop", "resolution": {"L_over_h": 16}}
    p = Pipeline(build_case({**base, "flow": {"epsilon": 0.0, "mu_l": 0.0}}))
    assert p.surface_tension and not p.interface and not p.viscous
    assert "2.20" not in p.describe() and "2.10" not in p.describe()
    p = Pipeline(build_case({**base, "flow": {"epsilon": 0.5}}))
    assert p.interface and "2.20" in p.describe()


@pytest.mark.parametrize("dim, L_over_h", [(2, 32), (3, 24)])
def test_one_phase_loop_gives_the_general_loops_accelerations(dim, L_over_h):
    """The acceleration pass's loop for particles with one phase in their list
    against the general loop, which an ``n_liquid`` that matches no list forces
    on every particle (pairloops.make_accelerations)."""
    case, sim = make_sim({"scene": "rayleigh_plateau", "dim": dim,
                          "resolution": {"L_over_h": L_over_h}, "flow": {"epsilon": 0.5}})
    sim.forces()
    p, n = sim.parts, sim.parts.n_owned
    fast = p.acc[:n].copy()
    one_phase = (p.n_liquid[:n] == 0) | (p.n_liquid[:n] == np.diff(sim.nbr[0][:n + 1]))
    assert 0.2 < one_phase.mean() < 0.95, one_phase.mean()       # both loops ran
    general = sim.pipeline._accel

    def every_particle_general(*args):
        args = list(args)
        args[10] = np.full_like(args[10], -1)                     # n_liquid
        return general(*args)

    sim.pipeline._accel = every_particle_general
    sim.forces()
    # the two loops reassociate their vectorised sums differently, so the
    # rows agree at round-off (3e-14 in 2D, 3e-13 in 3D of the largest |a|,
    # whose pressure terms cancel); a missing or wrong term is orders larger
    scale = np.abs(fast).max()
    assert np.abs(p.acc[:n] - fast).max() <= 1e-11 * scale
