"""Refinement that follows the interface (parsph/adaptive.py): its searches
against brute force, its merge groups, and a run that splits and merges
keeping mass, volume, momentum and ids."""
import numpy as np
import pytest

from parsph.kernels.proximity import any_within
from parsph.physics.refinement import coarse_cells, merge_groups
from parsph.simulation import RELAX_STALL, RELAX_TOL, Simulation

from ..helpers import adaptive_drop


def _brute(xq, reach, xt, length, periodic, tq=None, tt=None):
    d = xt[None, :, :] - xq[:, None, :]
    for ax in range(xq.shape[1]):
        if periodic[ax]:
            d[..., ax] -= length[ax] * np.round(d[..., ax] / length[ax])
    r = np.sqrt((d * d).sum(axis=2))
    ok = r < np.broadcast_to(reach, (len(xq),))[:, None]
    if tq is not None:
        ok &= tq[:, None] != tt[None, :]
    return ok.any(axis=1)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("slab", [False, True])
def test_any_within_is_brute_force(dim, slab):
    rng = np.random.default_rng(dim + 10 * slab)
    length = np.ones(dim)
    periodic = np.ones(dim, bool)
    if slab:                        # a slab with its ghosts: the x axis open
        periodic[0] = False
    xt = rng.random((400, dim))
    xq = rng.random((300, dim))
    tq, tt = rng.integers(0, 2, 300), rng.integers(0, 2, 400)
    for reach in (0.03, 0.11, rng.uniform(0.02, 0.2, 300), 0.45):
        got = any_within(xq, reach, xt, np.zeros(dim), length, periodic)
        assert np.array_equal(got, _brute(xq, reach, xt, length, periodic))
        got = any_within(xq, reach, xt, np.zeros(dim), length, periodic, tag_q=tq, tag_t=tt)
        assert np.array_equal(got, _brute(xq, reach, xt, length, periodic, tq, tt))


def test_merge_groups_take_whole_groups_of_one_phase_and_cell_in_id_order():
    # 2D, cells of 0.25 from an offset: cell 0 holds 5 gas rows and 3 liquid, cell 5 holds 4 gas
    x = np.array([[0.1, 0.1]] * 8 + [[0.3, 0.4]] * 4)
    phase = np.array([0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0], np.int8)
    ids = np.array([9, 3, 7, 1, 5, 2, 4, 6, 40, 30, 20, 10])
    cell = coarse_cells(x, 1.0, 0.25, np.array([0.0, 0.0]))
    assert list(cell) == [0] * 8 + [5] * 4
    order, groups = merge_groups(cell, phase, ids, 4)
    # the gas of cell 0 gives one group of its four smallest ids, id 9 stays; the
    # liquid's three stay; cell 5's four form the second group
    assert list(ids[order]) == [1, 3, 5, 7, 10, 20, 30, 40]
    assert list(groups) == [0, 0, 0, 0, 1, 1, 1, 1]
    # the rows' order does not matter
    perm = np.random.default_rng(1).permutation(len(ids))
    o2, g2 = merge_groups(cell[perm], phase[perm], ids[perm], 4)
    assert list(ids[perm][o2]) == list(ids[order]) and list(g2) == list(groups)


def test_a_run_that_splits_and_merges_keeps_mass_volume_momentum_and_ids():
    """A moving drop whose band first narrows (fine gas merges) and then widens
    (coarse particles split), helpers.adaptive_drop: the fine-equivalent count
    n_fine + k^D n_coarse of each phase is an exact invariant, so the mass and
    the volume at rest are kept; momentum to round-off."""
    before, after, sim = adaptive_drop()
    r = sim.refinement
    print(f"split {r.n_split}, merged {r.n_merged}, relaxation evaluations {sim.relax_evaluations}; "
          f"mass {before['mass']!r} -> {after['mass']!r}")
    assert r.n_split > 0 and r.n_merged > 0
    assert after["fine_equivalent"] == before["fine_equivalent"]
    assert abs(after["mass"] - before["mass"]) <= 1e-14 * before["mass"]
    for ph in (0, 1):
        assert abs(after["volume"][ph] - before["volume"][ph]) <= 1e-14 * before["volume"][ph]
    assert np.abs(after["momentum"] - before["momentum"]).max() <= 1e-12 * before["momentum_scale"]
    ids = after["ids"]
    assert len(np.unique(ids)) == len(ids) == sim.n_global
    # every new id after the zoned start's range, none reused
    assert ids.max() < r.next_id


def test_the_throughput_counts_each_steps_own_particles():
    """Simulation.particle_steps (summary.json's particle_steps_per_second) sums the
    count each step moved: with splits and merges it is not steps x the last count."""
    from mpi4py import MPI

    from parsph.case import build_case
    from parsph.decomposition import Slabs

    from ..helpers import ADAPTIVE_DROP
    case = build_case(ADAPTIVE_DROP)
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    r = sim.refinement
    r.every = 0.0
    r.split_within, r.merge_beyond = 0.17, 0.17 + r.dr_coarse      # the band narrows: merges
    sim.forces()
    counts = []
    for _ in range(30):
        dt, _ = sim.global_dt()
        sim.advance(dt)
        counts.append(sim.n_global)
    assert len(set(counts)) > 1
    assert sim.particle_steps == sum(counts) != len(counts) * counts[-1]


def test_the_interface_zone_checks_its_keys_and_draws_the_start_band():
    from parsph.case import CaseError, build_case
    from parsph.scenes import build_particles

    from ..helpers import ADAPTIVE_DROP
    tg = {"scene": "taylor_green", "dim": 2,
          "resolution": {"L_over_h": 16, "coarse_factor": 2, "fine_zone": "interface"}}
    with pytest.raises(CaseError, match="resolution.fine_zone.*'interface' needs two phases"):
        build_case(tg)
    narrow = {**ADAPTIVE_DROP, "resolution": {**ADAPTIVE_DROP["resolution"], "fine_radius": 0.1}}
    with pytest.raises(CaseError, match=r"resolution.fine_radius.*0.1 is narrower.*>= 0.1667"):
        build_case(narrow)
    case = build_case(ADAPTIVE_DROP)
    d = case.derived
    p = build_particles(case)
    assert len(p["x"]) == d.n_particles
    # fine particles within fine_radius + 2 h of the circle (their coarse cell's
    # centre is), coarse ones beyond
    r = np.abs(np.sqrt(((p["x"] - 0.5) ** 2).sum(axis=1)) - 0.2)
    cell_half_diagonal = np.sqrt(2) * d.dr
    assert r[p["level"] == 0].max() <= 0.25 + 2 * d.h + cell_half_diagonal
    assert r[p["level"] == 1].min() > 0.25 + 2 * d.h - cell_half_diagonal
    assert (p["level"] == 1).any()


def test_the_liquid_starts_fine_and_merges_only_where_coarsen_liquid_says():
    """The liquid's interior beyond the band: fine at the default, coarse with
    resolution.coarsen_liquid; the key outside fine_zone interface is a CaseError."""
    from parsph.case import CaseError, build_case
    from parsph.scenes import build_particles

    from ..helpers import ADAPTIVE_DROP
    res = {**ADAPTIVE_DROP["resolution"], "L_over_h": 48, "fine_radius": 0.09}
    inner = 0.2 - 0.09 - 2.0 / 48                # the band's inner edge (radius 0.068)
    levels = {}
    for coarsen in (False, True):
        case = build_case({**ADAPTIVE_DROP, "resolution": {**res, "coarsen_liquid": coarsen}})
        p = build_particles(case)
        assert len(p["x"]) == case.derived.n_particles
        r = np.sqrt(((p["x"] - 0.5) ** 2).sum(axis=1))
        levels[coarsen] = p["level"][r < inner - np.sqrt(2) * case.derived.dr]
    assert (levels[False] == 0).all() and len(levels[False])
    assert (levels[True] == 1).all() and len(levels[True])
    with pytest.raises(CaseError, match=r"resolution.coarsen_liquid.*fine_zone 'interface'.*'cylinder'"):
        build_case({**ADAPTIVE_DROP, "resolution": {**res, "fine_zone": "cylinder",
                                                    "coarsen_liquid": True}})


@pytest.mark.parametrize("coarsen", [False, True])
def test_the_liquid_merges_only_with_coarsen_liquid(coarsen):
    """One adaptation with a merge distance inside the drop: the gas merges
    either way, the liquid's interior only with resolution.coarsen_liquid."""
    from ..helpers import ADAPTIVE_DROP, make_sim
    _, sim = make_sim({**ADAPTIVE_DROP, "resolution": {**ADAPTIVE_DROP["resolution"],
                                                       "coarsen_liquid": coarsen}})
    r, p = sim.refinement, sim.parts
    r.split_within, r.merge_beyond = 0.0, 0.06   # no splits; merge 0.06 from the interface
    _, n_merged = r.adapt(sim.slabs, p)
    n = p.n_owned
    coarse = p.level[:n] == 1
    new = np.isin(p.id[:n], r.new_ids)
    assert n_merged > 0 and (coarse & new & (p.phase[:n] == 0)).any()
    assert (coarse & (p.phase[:n] == 1)).any() == coarsen


def test_a_relaxation_evaluation_keeps_the_surface_tension_of_the_last_full_one():
    """Pipeline.compute(relax=True) on the list of the last full evaluation: the
    density anew, and at unchanged positions the accelerations of a full
    evaluation to round-off (the surface tension kept, not recomputed)."""
    from ..helpers import ADAPTIVE_DROP, make_sim
    _, sim = make_sim(ADAPTIVE_DROP)
    sim.forces()
    s, p, n = sim.slabs, sim.parts, sim.parts.n_owned
    full = p.acc[:n].copy()
    assert np.abs(p.acc_st[:n]).max() > 0           # surface tension acts
    lo, length, periodic = s.search_box()
    rho = p.rho[:n].copy()
    p.rho[:n] = 0.0
    p.color[:n] = -1.0                              # stage 2 would overwrite it
    sim.pipeline.compute(p, sim.nbr, (length, periodic), refresh=lambda names: s.refresh(p, names),
                         reduce_sum=s.exact_sum, relax=True)
    assert np.array_equal(p.rho[:n], rho)
    assert (p.color[:n] == -1.0).all()
    assert np.abs(p.acc[:n] - full).max() <= 1e-12 * np.abs(full).max()


def test_a_relaxation_computing_only_what_its_moves_change_is_the_full_one_to_the_bit():
    """Between builds a new-particle relaxation's evaluations compute the forces of
    the moving particles and the densities beside them only (Simulation.relax_subset,
    Pipeline.compute(moving=...)): the moving drop's run, splits and merges and
    their relaxations included, ends with the bits of the run whose relaxation
    evaluates every particle. The relaxations here go on until every particle they
    move is within half the target (``flow_bar`` off): the shipped bar, the flow's
    own error where larger, ends most of this drop's early, and the test needs
    evaluations between builds."""
    runs = [adaptive_drop(relax_subset=on, flow_bar=False)[2] for on in (True, False)]
    a, b = (r.parts for r in runs)
    n = a.n_owned
    assert runs[0].relax_evaluations == runs[1].relax_evaluations > 100
    assert n == b.n_owned
    for name in ("id", "x", "v", "rho", "acc", "acc_tv"):
        assert np.array_equal(getattr(a, name)[:n], getattr(b, name)[:n]), name


def test_a_relaxation_mends_what_its_particles_brought_not_the_flow_s_own_error(monkeypatch):
    """The relaxation after a split or merge ends once every particle it moves
    (the new ones and their neighbours) is, phase by phase, within half the
    density target or within the largest error of the particles beside them
    before its first move (Simulation._relax's ``flow_bar``), not once all are within half the target
    however far from rest the flow is: the moving drop's run, recorded at the end
    of every relaxation, leaves each one's moved particles within that bar (or it
    stalled), in fewer evaluations than the bar of half the target."""
    records = []
    relax_new = Simulation._relax_new_particles

    def errors(self, ids):
        p, n = self.parts, self.parts.n_owned
        moved = self._beside(ids)
        err = np.abs(p.rho[:n] / self.pipeline.rho0[p.phase[:n]] - 1.0)
        of = [p.phase[:n] == ph for ph in (0, 1)]
        ring = self._ring(moved)
        return ([err[moved & o].max() if (moved & o).any() else None for o in of],
                [err[ring & o].max() if (ring & o).any() else 0.0 for o in of])

    def recorded(self):
        ids = self.relax_new
        _, rest = errors(self, ids)          # before the first move
        relax_new(self)
        moved, _ = errors(self, ids)
        records.extend((self.last_relax[0], e, r) for e, r in zip(moved, rest) if e is not None)

    monkeypatch.setattr(Simulation, "_relax_new_particles", recorded)
    shipped = adaptive_drop()[2]
    tol = RELAX_TOL * shipped.case.derived.density_error_target
    assert len(records) >= 3
    for it, e_moved, e_rest in records:
        assert e_moved < max(tol, e_rest) or it >= RELAX_STALL, (it, e_moved, e_rest)
    every = adaptive_drop(flow_bar=False)[2]
    assert shipped.relax_evaluations < every.relax_evaluations


def test_the_schedule_measures_the_coarse_particles_closing_in_on_the_interface():
    """The approach the band's schedule sums at a build (Simulation.
    _coarse_interface_approach): the largest displacement of a masked particle
    plus the largest of a coarse one, by the minimum image; a fine particle
    outside the mask (a relaxation's moves at the band's edge) does not count."""
    from ..helpers import ADAPTIVE_DROP, make_sim
    _, sim = make_sim(ADAPTIVE_DROP)
    p, n, h, L = sim.parts, sim.parts.n_owned, sim.case.derived.h, sim.case.derived.L
    p.x_build = p.x[:n].copy()
    fine = np.flatnonzero(p.level[:n] == 0)
    coarse = np.flatnonzero(p.level[:n] == 1)
    p.x[coarse[0], 0] += 0.3 * h
    p.x[fine[0], 1] += 0.2 * h
    p.x[fine[1], 0] += 0.5 * h - L          # wrapped by a build: the minimum image
    every_fine = p.level[:n] == 0
    assert sim._coarse_interface_approach(every_fine) == pytest.approx(0.8 * h, rel=1e-9)
    only = np.zeros(n, bool)
    only[fine[0]] = True
    assert sim._coarse_interface_approach(only) == pytest.approx(0.5 * h, rel=1e-9)
    assert sim._coarse_interface_approach(np.zeros(n, bool)) == pytest.approx(0.3 * h, rel=1e-9)


def test_the_band_at_its_own_schedule_keeps_the_coarse_particles_out_of_the_interface_support():
    """The moving drop at the shipped schedule (not every build): it adapts,
    splits, and no coarse particle is ever found within an interface particle's
    widest support (k + 1) h at an adaptation (``n_breach``), the relaxations'
    moves not counting towards the next adaptation."""
    from ..helpers import ADAPTIVE_DROP, make_sim
    _, sim = make_sim(ADAPTIVE_DROP)
    r = sim.refinement
    assert r.every > 0
    sim.forces()
    adapted = 0
    due = r.due
    def counting(approach):
        nonlocal adapted
        out = due(approach)
        adapted += out
        return out
    r.due = counting
    for _ in range(600):
        sim.advance(sim.global_dt()[0])
    print(f"t {sim.t:.4f}, adaptations {adapted}, split {r.n_split}, merged {r.n_merged}, "
          f"breaches {r.n_breach}, relaxation evaluations {sim.relax_evaluations}")
    assert adapted >= 2 and r.n_split + r.n_merged > 0
    assert r.n_breach == 0


def test_a_coarse_particle_inside_the_interface_support_is_counted_and_split():
    """The breach counter: a coarse particle moved beside an interface particle
    (within its widest support (k + 1) h) is counted at the adaptation and split."""
    from ..helpers import ADAPTIVE_DROP, make_sim
    _, sim = make_sim(ADAPTIVE_DROP)
    sim.forces()
    r, p, n = sim.refinement, sim.parts, sim.parts.n_owned
    interface = r.interface_particles(sim.slabs, p)
    target = np.flatnonzero(interface & (p.phase[:n] == 0))[0]
    coarse = np.flatnonzero(p.level[:n] == 1)[0]
    moved_id = p.id[coarse]
    p.x[coarse] = p.x[target] + np.r_[0.5 * r.support, 0.0]
    r.adapt(sim.slabs, p)
    assert r.n_breach == 1
    assert moved_id in p.id[:p.n_owned] and p.level[:p.n_owned][p.id[:p.n_owned] == moved_id][0] == 0


def _first_children(monkeypatch, child_h):
    """The density errors of the first split's children as they start (the drop of
    helpers.adaptive_drop with the band widened at once, so that coarse particles
    split and none merge), their children starting at ``child_h`` times the fine h;
    their ids; and the Simulation, stopped at that split."""
    from mpi4py import MPI

    import parsph.adaptive as adaptive
    from parsph.case import build_case
    from parsph.decomposition.slabs import Slabs
    from parsph.simulation import Simulation

    from ..helpers import ADAPTIVE_DROP

    monkeypatch.setitem(adaptive.CHILD_H_START, 2, child_h)      # simulation.py's too
    case = build_case(ADAPTIVE_DROP)
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    r, h = sim.refinement, case.derived.h
    r.every = 0.0
    r.split_within, r.merge_beyond = 0.25 + 2 * h + r.dr_coarse, 1.0
    sim.forces()
    starts = []
    relax_new = sim._relax_new_particles

    def recorded():
        p, n = sim.parts, sim.parts.n_owned
        new = np.isin(p.id[:n], sim.relax_new) & (p.level[:n] == 0)
        starts.append((p.rho[:n][new] / sim.pipeline.rho0[p.phase[:n][new]] - 1.0, p.id[:n][new]))
        relax_new()
    sim._relax_new_particles = recorded
    while not starts:
        sim.advance(sim.global_dt()[0])
    return starts[0][0], starts[0][1], sim


def test_a_split_s_children_start_near_rest_and_shrink_to_the_fine_h(monkeypatch):
    """Children at 1.75 h start at most a fifth as far from rho0 as at the fine
    h, and within 5 % (measured here: 4.1 % against 35.5 %; the column of
    benchmarks/split_start.py 0.9-1.4 % against 16-21 %; the pair-kernel
    density beside a size jump, ``--ideal``); their h_scale falls to 1 exactly
    in CHILD_H_STEPS steps, and the pipeline's h is h_levels[level] h_scale."""
    from parsph.adaptive import CHILD_H_STEPS

    fine, _, _ = _first_children(monkeypatch, 1.0)
    shipped, ids, sim = _first_children(monkeypatch, 1.75)
    print(f"children start {100 * np.abs(shipped).max():.2f} % off rho0 at 1.75 h, "
          f"{100 * np.abs(fine).max():.2f} % at the fine h ({len(shipped)} / {len(fine)})")
    assert len(shipped) and len(fine)
    assert np.abs(fine).max() > 0.10
    assert np.abs(shipped).max() < min(0.2 * np.abs(fine).max(), 0.05)
    p = sim.parts
    np.testing.assert_array_equal(p.h_scale[np.isin(p.id, ids)], 1.75)
    for _ in range(CHILD_H_STEPS + 1):
        sim.advance(sim.global_dt()[0])
    p = sim.parts
    h, _ = sim.pipeline.sizes(p)
    np.testing.assert_array_equal(h, sim.pipeline.h_levels[p.level] * p.h_scale)
    # the first split's children have reached the fine h (none merged: merge_beyond 1)
    first = np.isin(p.id, ids)
    assert first.sum() >= len(ids)          # owned and ghost copies
    np.testing.assert_array_equal(p.h_scale[first], 1.0)
    assert p.h_scale.max() <= 1.75
