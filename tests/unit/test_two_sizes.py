"""Particles of two sizes: the two-size start lattice and the case keys (scenes/lattice.py)."""
import numpy as np
import pytest

from parsph.case import CaseError, build_case
from parsph.scenes import build_particles
from parsph.scenes.lattice import in_zone, zoned_lattice

from ..helpers import make_sim

TG = {"scene": "taylor_green", "dim": 2,
      "resolution": {"L_over_h": 16, "h_over_dr": 2.0, "coarse_factor": 2, "fine_zone": "slab",
                     "fine_radius": 0.25}}


@pytest.mark.parametrize("dim,zone,k", [(2, "slab", 2), (2, "cylinder", 2), (2, "sphere", 4),
                                        (3, "cylinder", 2), (3, "sphere", 2)])
def test_two_size_lattice_tiles_the_box(dim, zone, k):
    """Every particle's lattice cell (dr^D or (k dr)^D) tiles the box: the volumes add
    up to L^D to round-off, no two particles share a place, ids are unique, and a
    split of the box into slabs gives the same particles as the whole."""
    n_side, dr = 24, 1.0 / 24
    x, ids, level = zoned_lattice(dim, n_side, dr, 0.0, 1.0, 0.0, k, zone, 0.3)
    vol = np.where(level == 0, dr ** dim, (k * dr) ** dim).sum()
    assert vol == pytest.approx(1.0, rel=1e-12)
    assert len(np.unique(ids)) == len(ids)
    assert len(np.unique(np.round(x / (0.5 * dr)).astype(np.int64), axis=0)) == len(x)
    # fine particles inside the zone's coarse cells, coarse ones outside
    assert (level == 1).any() and (level == 0).any()
    assert not in_zone(x[level == 1], zone, 0.3).any()
    parts = [zoned_lattice(dim, n_side, dr, lo, hi, 0.0, k, zone, 0.3)
             for lo, hi in ((0.0, 0.37), (0.37, 0.81), (0.81, 1.0))]
    ids_split = np.sort(np.concatenate([p[1] for p in parts]))
    assert np.array_equal(ids_split, np.sort(ids))


def test_two_size_case_counts_and_sizes():
    case = build_case(TG)
    d = case.derived
    p = build_particles(case)
    assert d.coarse_factor == 2 and d.h_max == 2 * d.h
    n_fine = int((p["level"] == 0).sum())
    n_coarse = int((p["level"] == 1).sum())
    # the fine slab |x - 1/2| <= 1/4 holds half the box at dr, the rest at 2 dr
    assert n_fine == 32 * 16 and n_coarse == 8 * 16
    assert len(p["id"]) == d.n_particles


def test_two_size_keys_are_checked():
    with pytest.raises(CaseError, match="resolution.coarse_factor.*does not divide"):
        build_case({**TG, "resolution": {**TG["resolution"], "coarse_factor": 3}})
    with pytest.raises(CaseError, match="resolution.fine_zone"):
        build_case({**TG, "resolution": {**TG["resolution"], "fine_zone": "cube"}})
    with pytest.raises(CaseError, match="flow.surface_tension_form.*coarse_factor = 2"):
        build_case({"scene": "drop", "dim": 2, "flow": {"surface_tension_form": "density_weighted"},
                    "resolution": {"L_over_h": 16, "coarse_factor": 2, "fine_zone": "sphere"}})


RP3D = {"scene": "rayleigh_plateau", "dim": 3,
        "resolution": {"L_over_h": 16, "h_over_dr": 1.5, "coarse_factor": 2, "fine_zone": "cylinder",
                       "fine_radius": 0.3},
        "rayleigh_plateau": {"r0": 0.15}}


@pytest.mark.parametrize("raw", [TG, RP3D], ids=["2d", "3d"])
def test_a_settled_two_size_start_is_at_rho0(raw):
    """The two tiled lattices meet with the pair-kernel density 9-11 % off rho0
    (docs/method.md, "Two sizes in a run"); the start's settling moves the
    particles beside the size boundary until every particle is within the
    density target, and gives the scene's velocities back to their particles."""
    case, sim = make_sim(raw)
    dim = case.dim
    init = build_particles(case)
    iterations, before, after = sim.settle
    p, n = sim.parts, sim.parts.n_owned
    err = np.abs(p.rho[:n] / sim.pipeline.rho0[p.phase[:n]] - 1).max()
    print(f"{dim}D: {iterations} iterations, boundary density error {100 * before:.2f} % -> "
          f"{100 * after:.2f} %, anywhere {100 * err:.2f} %")
    assert before > 0.05
    assert err <= case.derived.density_error_target
    order = np.argsort(init["id"])
    rows = order[np.searchsorted(init["id"], p.id[:n], sorter=order)]     # init's row of each particle
    assert np.array_equal(p.v[:n], init["v"][rows])
    moved = (np.sqrt(((p.x[:n] - init["x"][rows]) ** 2).sum(axis=1))
             / (case.derived.dr * 2.0 ** p.level[:n]))
    print(f"largest move: fine {moved[p.level[:n] == 0].max():.3f} dr, coarse "
          f"{moved[p.level[:n] == 1].max():.3f} of the coarse dr")
    assert moved.max() < 1.0        # an arrangement within the particle's own spacing, not a flow


def test_the_kernel_warm_up_does_not_settle_a_two_size_start():
    """The warm-up before a run (tools/warmup.py) compiles on a small copy of the
    case; its two-size start settles for WARMUP_SETTLE evaluations, not the run's
    SETTLE_MAX_ITERATIONS (the small copy of the 3D band case ran all 1000, ten
    minutes of a start, logged as compilation)."""
    from parsph.simulation import SETTLE_MAX_ITERATIONS
    from parsph.tools.warmup import WARMUP_SETTLE, warm_simulation
    sim = warm_simulation(build_case(RP3D))
    assert sim.settle is not None and sim.settle[0] <= WARMUP_SETTLE < SETTLE_MAX_ITERATIONS
    assert sim.step == 1
