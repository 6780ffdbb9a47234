"""The density-weighted CSF form (flow.surface_tension_form) against the paper's eq. 2.19.

The weighted form keeps the paper's geometry (n, the mask, kappa) and hands the
CSF force of each masked gas particle to the liquid beside it in proportion to
W_ab / theta_a, normalised by the gas particle's smoothed colour (eq. 2.17), so
that all of it arrives. Checked on the first force evaluation of the static drop.
"""
import numpy as np
import pytest

from parsph.case import CaseError, build_case

from ..helpers import make_sim

DROP = {"scene": "drop", "resolution": {"L_over_h": 24}}


def _forces(form):
    case, sim = make_sim({**DROP, "flow": {"surface_tension_form": form}})
    sim.forces()
    return case, sim


def test_paper_form_is_the_default_and_the_log_names_the_form():
    case = build_case(DROP)
    assert case.flow.surface_tension_form == "paper"
    _, sim = _forces("density_weighted")
    assert "gas force carried by liquid" in sim.pipeline.describe()


def test_bad_form_names_the_key_and_the_choices():
    with pytest.raises(CaseError, match="surface_tension_form.*paper, density_weighted"):
        build_case({**DROP, "flow": {"surface_tension_form": "adami"}})


def test_weighted_form_moves_the_whole_gas_force_to_the_liquid():
    case, paper = _forces("paper")
    _, wtd = _forces("density_weighted")
    p, w = paper.parts, wtd.parts
    n = p.n_owned
    assert np.array_equal(p.mask[:n], w.mask[:n]) and np.array_equal(p.kappa[:n], w.kappa[:n])
    m = paper.pipeline.mass[p.phase[:n]][:, None]
    gas = p.phase[:n] == 0
    f_paper, f_wtd = m * p.acc_st[:n], m * w.acc_st[:n]
    # gas with liquid within 2h keeps no CSF force; the band's outer tail (c~ = 0)
    # keeps the paper's, and the largest gas acceleration falls more than tenfold
    near = gas & (p.color[:n] > 0)
    assert not np.any(f_wtd[near])
    tail = gas & ~near
    assert np.array_equal(f_wtd[tail], f_paper[tail])
    a_p = np.sqrt((p.acc[:n][gas] ** 2).sum(axis=1)).max()
    a_w = np.sqrt((w.acc[:n][gas] ** 2).sum(axis=1)).max()
    print(f"max gas acceleration: paper {a_p:.3g}, weighted {a_w:.3g}")
    assert a_w < 0.1 * a_p
    # every newton arrives: the same total force vector, and the liquid receives
    # the gas's share (the sums are over the same particles, in another order)
    scale = np.abs(f_paper).sum()
    assert np.allclose(f_wtd.sum(axis=0), f_paper.sum(axis=0), rtol=0, atol=1e-12 * scale)
    gained = np.abs(f_wtd[~gas]).sum() - np.abs(f_paper[~gas]).sum()
    assert gained > 0.3 * np.abs(f_paper[gas]).sum()
    assert abs(np.linalg.norm(f_wtd.sum(axis=0)) - np.linalg.norm(f_paper.sum(axis=0))) < 1e-12 * scale
    assert (f_wtd[~gas] * f_paper[~gas]).sum() > 0


def test_weighted_form_keeps_the_inward_force_of_the_drop():
    """The inward force of the band per unit length of interface against sigma / R
    (the Laplace jump it must hold): both forms within 2 % on the first step."""
    out = {}
    for form in ("paper", "density_weighted"):
        case, sim = _forces(form)
        p, n = sim.parts, sim.parts.n_owned
        rel = p.x[:n] - 0.5 * case.derived.L
        r = np.sqrt((rel ** 2).sum(axis=1))
        m = sim.pipeline.mass[p.phase[:n]]
        f_in = -(m[:, None] * p.acc_st[:n] * rel / r[:, None]).sum()
        R = case.params["radius"]
        out[form] = f_in / (2 * np.pi * R) / (case.derived.sigma / R)
    print(out)
    assert abs(out["paper"] - 1) < 0.02
    assert abs(out["density_weighted"] - 1) < 0.02
