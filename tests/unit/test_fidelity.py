"""The paper's physics by default: the divergence-free start, the derived sound
speed, the column's width, the density-error target and the time-step limits."""
import math

import numpy as np
import pytest
from scipy.special import i0, i1

from parsph.case import build_case
from parsph.integrator import TimeStep, effective_viscosity
from parsph.scenes import build_particles
from parsph.scenes.rayleigh_plateau import initial_velocity, liquid_mask

RP = {"scene": "rayleigh_plateau"}
K = 2 * math.pi
R0 = 0.1


def _field(dim, x, mode="projected"):
    liquid = liquid_mask(x, dim, 1.0, R0)
    return initial_velocity(x, liquid, dim, 1.0, R0, 1.0, mode), liquid


def _divergence(dim, x, eps=1e-6):
    div = np.zeros(len(x))
    for d in range(dim):
        e = np.zeros(dim)
        e[d] = eps
        div += (_field(dim, x + e)[0][:, d] - _field(dim, x - e)[0][:, d]) / (2 * eps)
    return div


@pytest.mark.parametrize("dim", [2, 3])
def test_projected_start_is_divergence_free_and_continuous(dim):
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 1.0, (4000, dim))
    r = np.abs(x[:, 1] - 0.5) if dim == 2 else np.hypot(x[:, 1] - 0.5, x[:, 2] - 0.5)
    x = x[np.abs(r - R0) > 1e-4]          # away from the interface itself
    div = _divergence(dim, x)
    assert np.abs(div).max() < 1e-5 * K      # eq. 3.2's divergence is K u0
    # the literal start is not solenoidal: div u = k u0 cos(kx) in the liquid
    eps = 1e-6
    v_p = lambda y: _field(dim, y, "paper")[0][:, 0]
    e = np.zeros(dim)
    e[0] = eps
    liq = liquid_mask(x, dim, 1.0, R0)
    div_p = (v_p(x + e) - v_p(x - e))[liq] / (2 * eps)
    assert np.allclose(div_p, K * np.cos(K * x[liq, 0]), atol=1e-5)
    # the normal velocity is continuous across the interface (gas matched)
    s = np.linspace(0.01, 0.99, 50)
    if dim == 2:
        inner = np.stack([s, np.full_like(s, 0.5 + R0 - 1e-9)], axis=1)
        outer = np.stack([s, np.full_like(s, 0.5 + R0 + 1e-9)], axis=1)
        vi, vo = _field(dim, inner)[0][:, 1], _field(dim, outer)[0][:, 1]
    else:
        inner = np.stack([s, np.full_like(s, 0.5), np.full_like(s, 0.5 + R0 - 1e-9)], axis=1)
        outer = inner + np.array([0, 0, 2e-9])
        vi, vo = _field(dim, inner)[0][:, 2], _field(dim, outer)[0][:, 2]
    assert np.allclose(vi, vo, atol=1e-6)


@pytest.mark.parametrize("dim,expected", [(2, math.tanh(K * R0) / (K * R0)),
                                          (3, 2 * i1(K * R0) / (K * R0 * i0(K * R0)))])
def test_projected_liquid_kinetic_energy_ratio(dim, expected):
    """The projection keeps tanh(kr0)/(kr0) = 0.886 (2D) and 2 I1/(kr0 I0) = 0.954 (3D)
    of eq. 3.2's liquid kinetic energy (midpoint quadrature over the column, to 1e-4)."""
    assert expected == pytest.approx(0.886 if dim == 2 else 0.954, abs=1e-3)
    n = 200
    xs = (np.arange(n) + 0.5) / n
    rs = (np.arange(n) + 0.5) / n * R0
    if dim == 2:
        X, Y = np.meshgrid(xs, 0.5 + np.concatenate([-rs[::-1], rs]), indexing="ij")
        pts, w = np.stack([X.ravel(), Y.ravel()], axis=1), np.ones(X.size)
    else:
        th = (np.arange(64) + 0.5) / 64 * 2 * math.pi
        X, Rr, T = np.meshgrid(xs, rs, th, indexing="ij")
        pts = np.stack([X.ravel(), 0.5 + (Rr * np.cos(T)).ravel(), 0.5 + (Rr * np.sin(T)).ravel()], axis=1)
        w = Rr.ravel()
    vp, liq = _field(dim, pts)
    v3, _ = _field(dim, pts, "paper")
    assert liq.all()
    ratio = (w * (vp ** 2).sum(axis=1)).sum() / (w * (v3 ** 2).sum(axis=1)).sum()
    assert ratio == pytest.approx(expected, rel=1e-4)


def test_shipped_start_and_its_velocity():
    case = build_case({**RP, "dim": 2, "resolution": {"L_over_h": 32}})
    assert case.params["initial_velocity"] == "projected"
    p = build_particles(case)
    v, liq = _field(2, p["x"])
    assert np.array_equal(p["v"], v) and np.array_equal(p["phase"] == 1, liq)
    paper = build_case({**RP, "dim": 2, "resolution": {"L_over_h": 32},
                        "rayleigh_plateau": {"initial_velocity": "paper"}})
    v = build_particles(paper)["v"]
    assert np.all(v[:, 1] == 0) and np.all(v[p["phase"] == 0] == 0)


def test_velocity_noise_is_a_function_of_the_id_alone():
    """``velocity_noise``: the same perturbation for one slab or two, bounded by the
    amplitude, centred, and nothing at the default 0."""
    from parsph.scenes import rayleigh_plateau as rp
    amp = 1e-3
    case = build_case({**RP, "dim": 3, "resolution": {"L_over_h": 20, "h_over_dr": 1.5},
                       "rayleigh_plateau": {"velocity_noise": amp}})
    whole = rp.build(case, 0.0, 1.0)
    halves = [rp.build(case, 0.0, 0.5), rp.build(case, 0.5, 1.0)]
    ids = np.concatenate([p["id"] for p in halves])
    v = np.concatenate([p["v"] for p in halves])
    order, o2 = np.argsort(whole["id"]), np.argsort(ids)
    assert np.array_equal(whole["id"][order], ids[o2])
    assert np.array_equal(whole["v"][order], v[o2])
    plain = rp.build(build_case({**RP, "dim": 3, "resolution": {"L_over_h": 20, "h_over_dr": 1.5}}),
                     0.0, 1.0)
    dv = whole["v"] - plain["v"]
    assert np.abs(dv).max() <= amp and np.abs(dv).max() > 0.99 * amp
    assert abs(dv.mean()) < 0.05 * amp and dv.std() == pytest.approx(amp / math.sqrt(3), rel=0.05)


def test_sound_speed_rule_terms_and_override():
    """Each term of physics/eos.py at 2D L/h = 64 (sigma = 1/14, 2h = 1/32)."""
    d = build_case({**RP, "dim": 2}).derived
    p_neck = (0.1 / 1.4) / (2 / 64)
    t = d.sound_speed_terms
    assert t["mach"] == pytest.approx(10.0)
    assert t["capillary"] == pytest.approx(math.sqrt(p_neck / 0.01))
    assert t["gas_band"] == pytest.approx(math.sqrt(5 * p_neck / 0.01))
    assert "transient" not in t
    assert d.sound_speed_rule == "gas_band" and d.sound_speed_l == pytest.approx(t["gas_band"])
    # the literal start adds its transient, k u0 r0 / target
    d = build_case({**RP, "dim": 2, "rayleigh_plateau": {"initial_velocity": "paper"}}).derived
    assert d.sound_speed_rule == "transient"
    assert d.sound_speed_l == pytest.approx(K * 0.1 / 0.01)
    # its tensile floor is the flow's, not the transient's: the same p_b as the projected start
    d = build_case({**RP, "dim": 2, "flow": MOM,
                    "rayleigh_plateau": {"initial_velocity": "paper"}}).derived
    projected = build_case({**RP, "dim": 2, "flow": MOM}).derived
    assert d.background_pressure == pytest.approx(projected.background_pressure, rel=1e-14)
    assert d.background_pressure == pytest.approx(
        t["gas_band"] ** 2 / 7 * (1 - 0.99 ** 7), rel=1e-12)
    # the interface correction (eq. 2.20) adds its pressure step to the gas band's
    from parsph.physics.eos import INTERFACE_STEP
    d = build_case({**RP, "dim": 2, "flow": {"epsilon": 0.5}}).derived
    assert d.sound_speed_terms["interface"] == pytest.approx(
        math.sqrt(5 * (p_neck + INTERFACE_STEP * 0.5) / 0.01))
    assert d.sound_speed_rule == "interface" and d.sound_speed_l > t["gas_band"]
    assert d.sound_speed_terms["gas_band"] == pytest.approx(t["gas_band"])
    # a gas of its own stiffness: the liquid's share of the step only
    d = build_case({**RP, "dim": 2, "flow": {"epsilon": 0.5, "sound_speed_g": 500}}).derived
    assert "gas_band" not in d.sound_speed_terms
    assert d.sound_speed_terms["interface"] == pytest.approx(
        math.sqrt((p_neck + INTERFACE_STEP * 0.5) / 0.01))
    # a looser target lowers it as 1 / sqrt(target); an override wins
    d5 = build_case({**RP, "dim": 2, "flow": {"density_error_target": 0.04}}).derived
    assert d5.sound_speed_l == pytest.approx(t["gas_band"] / 2)
    d = build_case({**RP, "dim": 2, "flow": {"sound_speed_l": 60}}).derived
    assert d.sound_speed_l == 60 and d.sound_speed_rule == "flow.sound_speed_l"


def test_bad_target_and_start_name_the_key():
    from parsph.case import CaseError
    with pytest.raises(CaseError, match="flow.density_error_target.*0.5.*0.2"):
        build_case({**RP, "flow": {"density_error_target": 0.5}})
    with pytest.raises(CaseError, match="rayleigh_plateau.initial_velocity.*projected, paper"):
        build_case({**RP, "rayleigh_plateau": {"initial_velocity": "solenoidal"}})


@pytest.mark.parametrize("L_over_h", [32, 48, 64, 96, 128])
def test_strip_holds_its_nominal_width_within_half_a_row(L_over_h):
    case = build_case({**RP, "dim": 2, "resolution": {"L_over_h": L_over_h}})
    d = case.derived
    p = build_particles(case)
    liquid = p["phase"] == 1
    rows = liquid.sum() / d.n_side
    assert abs(rows * d.dr - 2 * R0) <= 0.5 * d.dr
    assert d.liquid_volume == pytest.approx(liquid.sum() * d.dr ** 2)


@pytest.mark.parametrize("L_over_h,hdr", [(32, 1.5625), (24, 1.5), (64, 1.5625)])
def test_column_cross_section_within_half_a_row(L_over_h, hdr):
    case = build_case({**RP, "dim": 3, "resolution": {"L_over_h": L_over_h, "h_over_dr": hdr}})
    d = case.derived
    area = d.liquid_volume / d.L
    # half a row: a ring dr/2 wide at r0
    assert abs(area - math.pi * R0 ** 2) <= 0.5 * math.pi * R0 * d.dr


def test_viscous_limit_uses_the_harmonic_mean_at_the_interface():
    d = build_case({**RP, "dim": 2}).derived
    nu = effective_viscosity(d.mu_l, d.rho_l, d.mu_g, d.rho_g, True)
    assert nu == pytest.approx(2 * d.mu_l * d.mu_g / (d.mu_l + d.mu_g) / d.rho_g)
    assert nu > d.mu_g / d.rho_g > d.mu_l / d.rho_l


def test_capillary_limit_uses_the_gas_density():
    case = build_case({**RP, "dim": 2})
    d = case.derived
    ts = TimeStep(case)
    c_cap = case.time.capillary_number
    assert ts.dt_capillary == pytest.approx(c_cap * math.sqrt(d.rho_g * d.h ** 3 / (2 * math.pi * d.sigma)))


def test_a_gas_of_its_own_stiffness():
    """flow.sound_speed_g: the gas gets B_g = s_g^2 rho_g / gamma_g and the gas_band
    term no longer bounds s_l; null keeps one B for both phases (the paper's)."""
    from parsph.stages import Pipeline

    base = {"scene": "rayleigh_plateau", "resolution": {"L_over_h": 32}}
    one = build_case(base)
    assert one.derived.B_g == one.derived.B and "gas_band" in one.derived.sound_speed_terms
    own = build_case({**base, "flow": {"sound_speed_g": 40.0}})
    d = own.derived
    assert d.sound_speed_g == 40.0
    assert d.B_g == pytest.approx(40.0 ** 2 * d.rho_g / own.flow.gamma_g, rel=1e-15)
    assert "gas_band" not in d.sound_speed_terms
    assert d.sound_speed_l == pytest.approx(max(d.sound_speed_terms.values()))
    assert d.sound_speed_l < one.derived.sound_speed_l
    assert list(Pipeline(own).b_coeff) == [d.B_g, d.B]


def test_a_changed_rule_is_caught_by_the_stored_derived_values():
    """A run's case.yaml records what was derived; a later rule that derives
    something else from the same input is reported, key by key."""
    import yaml

    from parsph.case import derived_changes
    case = build_case({**RP, "dim": 2})
    stored = yaml.safe_load(case.to_yaml())
    assert derived_changes(stored, case) == []
    stored["derived"]["sound_speed_l"] = 23.9
    stored["derived"]["sound_speed_rule"] = "capillary"
    changed = derived_changes(stored, case)
    assert len(changed) == 2 and changed[0].startswith("sound_speed_l: 23.9 -> 33.8")


# the background pressure in eq. 2.12, where the tensile floor is its rule
MOM = {"background_pressure_acts": "momentum"}


def test_tensile_floor_keeps_the_pressure_non_negative_within_the_target():
    """flow.background_pressure = null with flow.background_pressure_acts = momentum: with two phases p_b =
    max_k B_k [1 - (1 - target)^gamma_k] (physics/eos.py), so eq. 2.12 at rho =
    (1 - target) rho0 is zero for the binding phase (the liquid, gamma 7) and
    positive for the gas (gamma 1.4); a single phase gets 0."""
    from parsph.physics.eos import pressure
    from parsph.stages import Pipeline

    case = build_case({**RP, "dim": 2, "flow": {**MOM, "epsilon": 0.5}})
    assert case.flow.background_pressure is None
    d, f = case.derived, case.flow
    p_b = d.background_pressure
    assert p_b == pytest.approx(d.B * (1 - 0.99 ** 7), rel=1e-14)
    low = 1 - d.density_error_target
    assert pressure(low * d.rho_l, d.rho_l, d.B, f.gamma_l, p_b) == pytest.approx(0.0, abs=1e-12 * p_b)
    assert pressure(low * d.rho_g, d.rho_g, d.B_g, f.gamma_g, p_b) > 0.5 * p_b
    assert Pipeline(case).p_back == p_b
    # a gas of its own, stiffer B can bind instead; a given value is kept
    stiff = build_case({**RP, "dim": 2, "flow": {**MOM, "background_pressure": None,
                                                  "sound_speed_g": 5000.0}}).derived
    assert stiff.background_pressure == pytest.approx(stiff.B_g * (1 - 0.99 ** 1.4), rel=1e-14)
    # an explicit, stiffer liquid keeps the floor of the rule's sound speed
    faster = build_case({**RP, "dim": 2,
                         "flow": {**MOM, "epsilon": 0.5, "sound_speed_l": 2 * d.sound_speed_l}})
    assert faster.derived.B == pytest.approx(4 * d.B, rel=1e-14)
    assert faster.derived.background_pressure == pytest.approx(p_b, rel=1e-14)
    # a softer one keeps the floor of its own B
    softer = build_case({**RP, "dim": 2,
                         "flow": {**MOM, "epsilon": 0.5, "sound_speed_l": 0.5 * d.sound_speed_l}})
    assert softer.derived.background_pressure == pytest.approx(softer.derived.B * (1 - 0.99 ** 7), rel=1e-14)
    assert build_case({**RP, "flow": {"background_pressure": 2.5}}).derived.background_pressure == 2.5
    assert build_case({"scene": "taylor_green", "flow": MOM}).derived.background_pressure == 0.0
    from parsph.case import CaseError
    with pytest.raises(CaseError, match="flow.background_pressure.*-1.*null: 4 rho_l U s_max.*tensile floor"):
        build_case({**RP, "flow": {"background_pressure": -1}})
    # a run directory written before p_b was derived ran with flow.background_pressure
    import yaml

    from parsph.case import derived_changes
    stored = yaml.safe_load(case.to_yaml())
    del stored["derived"]["background_pressure"]
    stored["flow"]["background_pressure"] = 0.0
    assert derived_changes(stored, case) == [f"background_pressure: 0.0 -> {p_b!r}"]
    stored["flow"]["background_pressure"] = p_b
    assert derived_changes(stored, case) == []
