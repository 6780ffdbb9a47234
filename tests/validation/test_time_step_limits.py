"""Each time-step limit binds in a case built for it, and the run stays stable there."""
import collections

import pytest

from ..helpers import make_sim

CASES = {
    # the paper's column: the gas's sound speed sets dt
    "acoustic": ({"scene": "rayleigh_plateau", "dim": 2, "resolution": {"L_over_h": 24}}, 300),
    # creeping flow, Re = 0.1: h^2 / nu is the shortest time
    "viscous": ({"scene": "taylor_green", "resolution": {"L_over_h": 16}, "flow": {"Re": 0.1}}, 300),
    # a drop with a soft liquid (10 % target): capillary waves of the gas band are fastest
    "capillary": ({"scene": "drop", "dim": 2, "resolution": {"L_over_h": 16},
                   "flow": {"density_ratio": 10, "density_error_target": 0.1}}, 300),
    # Re = 0.5 with the viscous number past its limit (0.5): the force limit on the
    # viscous accelerations binds and keeps the run stable
    "force": ({"scene": "taylor_green", "resolution": {"L_over_h": 16}, "flow": {"Re": 0.5},
               "time": {"viscous_number": 0.5}}, 600),
}


@pytest.mark.parametrize("limit", list(CASES))
def test_limit_binds_and_the_run_stays_stable(limit):
    raw, steps = CASES[limit]
    case, sim = make_sim(raw)
    sim.forces()
    seen = collections.Counter()
    ke0 = sim.stats()["kinetic_energy"]
    for _ in range(steps):
        dt, name = sim.global_dt()        # raises RunFailed on any failed check
        seen[name] += 1
        sim.advance(dt)
    st = sim.stats()
    print(f"{limit}: binding limits {dict(seen)}, density error liquid "
          f"{100 * st['max_density_error_liquid']:.2f} %, gas {100 * st['max_density_error_gas']:.2f} %")
    assert seen[limit] >= 0.5 * steps
    # stable: bounded density errors, no energy from nowhere (these start at rest or decay)
    assert st["max_density_error_liquid"] < 0.1 and st["max_density_error_gas"] < 0.2
    # kinetic energy bounded by the initial one plus all the surface energy there is
    length = {"rayleigh_plateau": 2.0, "drop": 2 * 3.14159 * 0.2, "taylor_green": 0.0}[case.scene]
    assert st["kinetic_energy"] <= 1.01 * ke0 + case.derived.sigma * length
