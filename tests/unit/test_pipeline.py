"""Each scene gets only the stages and terms it needs."""
from parsph.case import build_case
from parsph.stages import Pipeline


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
