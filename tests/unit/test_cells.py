"""Cell-linked-list neighbour search against brute force."""
import numba
import numpy as np
import pytest

from parsph.kernels.cells import brute_force_neighbours, build_neighbour_list


@pytest.mark.parametrize("dim,periodic", [(2, (True, True)), (3, (True, True, True)),
                                          (2, (False, True)), (3, (False, True, True))])
def test_neighbours_match_brute_force(dim, periodic):
    rng = np.random.default_rng(7 + dim)
    n = 1500 if dim == 2 else 2500
    length = np.array([1.3] + [1.0] * (dim - 1))
    x = rng.random((n, dim)) * length
    n_owned = n - 200            # the last 200 play ghosts: neighbours, no list
    support = 0.09
    off, nbr = build_neighbour_list(x, n_owned, np.zeros(dim), length, periodic, support)
    ref = brute_force_neighbours(x, n_owned, length, periodic, support)
    assert off[-1] == sum(len(r) for r in ref)
    for a in range(n_owned):
        got = nbr[off[a]:off[a + 1]]
        assert np.array_equal(got, ref[a])       # sorted, self included


def test_too_few_cells_is_an_error():
    x = np.random.default_rng(1).random((10, 2))
    with pytest.raises(ValueError, match="at least 5"):
        build_neighbour_list(x, 10, np.zeros(2), np.ones(2), (True, True), 0.45)


def test_balancer_does_not_churn_when_the_best_reachable_imbalance_is_met():
    from parsph.decomposition.balance import should_rebalance
    assert should_rebalance(0.15, 0.10, reached=0.0)
    # the last rebalance could only reach 12 % (lattice planes): no new attempt at 12-16 %
    assert not should_rebalance(0.12, 0.10, reached=0.12)
    assert not should_rebalance(0.16, 0.10, reached=0.12)
    assert should_rebalance(0.18, 0.10, reached=0.12)
    assert not should_rebalance(0.08, 0.10, reached=0.0)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_lists_do_not_depend_on_the_thread_count():
    """Threads take the cells that hold owned particles; the lists (order by id
    included) are the same on 1 and on 2 threads, so runs are too."""
    rng = np.random.default_rng(3)
    x = rng.random((3000, 2)) * np.array([0.5, 1.0])
    # owned in the middle of the slab, ghost-only layers at both faces
    owned = (x[:, 0] > 0.1) & (x[:, 0] < 0.4)
    x = np.concatenate([x[owned], x[~owned]])
    ids = rng.permutation(len(x))
    args = (x, int(owned.sum()), np.zeros(2), np.array([0.5, 1.0]), (False, True), 0.05)
    lists = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        lists.append(build_neighbour_list(*args, ids=ids))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert all(np.array_equal(a, b) for a, b in zip(*lists))


@pytest.mark.parametrize("dim", [2, 3])
def test_cell_culling_keeps_pairs_of_particles_clamped_into_the_grid(dim):
    """Particles a little outside the search box along its non-periodic axis
    are binned into the edge cells; the skipped-cell test must stay conservative
    for them (and for pairs at nearly the support distance)."""
    rng = np.random.default_rng(11 + dim)
    n = 1200 if dim == 2 else 2500
    length = np.array([0.6] + [1.0] * (dim - 1))
    periodic = (False,) + (True,) * (dim - 1)
    support = 0.11
    x = rng.random((n, dim)) * length
    x[:60, 0] = -0.03 * rng.random(60)                 # below the box
    x[60:120, 0] = length[0] + 0.03 * rng.random(60)   # above it
    # pairs at the support distance to within rounding
    x[120:140] = x[140:160] + np.eye(dim)[0] * support * (1 - 1e-12)
    off, nbr = build_neighbour_list(x, n, np.zeros(dim), length, periodic, support)
    ref = brute_force_neighbours(x, n, length, periodic, support)
    for a in range(n):
        assert np.array_equal(nbr[off[a]:off[a + 1]], ref[a]), a


@pytest.mark.parametrize("dim", [2, 3])
def test_lists_in_a_box_of_five_cells_along_the_column_axis(dim):
    """The fill slides a window of five cell layers down each column of cells
    along the last axis; with only five cells there the window wraps around the
    periodic axis at every step. Ids in random order."""
    rng = np.random.default_rng(5 + dim)
    n = 1500 if dim == 2 else 3000
    support = 0.2
    length = np.array([1.1] * (dim - 1) + [5 * support / 2 * 1.02])   # five cells along the last axis
    periodic = (False,) + (True,) * (dim - 1)
    x = rng.random((n, dim)) * length
    ids = rng.permutation(n)
    n_owned = n - 150
    off, nbr = build_neighbour_list(x, n_owned, np.zeros(dim), length, periodic, support, ids=ids)
    ref = brute_force_neighbours(x, n_owned, length, periodic, support)
    for a in range(n_owned):
        want = ref[a][np.argsort(ids[ref[a]], kind="stable")]
        assert np.array_equal(nbr[off[a]:off[a + 1]], want), a


@pytest.mark.parametrize("dim", [2, 3])
def test_particles_outside_the_box_along_a_periodic_axis(dim):
    """Between builds, and at a restart's first build (which does not wrap),
    particles may lie a little outside the box along a periodic axis; their
    lists must still hold every candidate within the search radius."""
    rng = np.random.default_rng(17 + dim)
    n = 1500 if dim == 2 else 3000
    support = 0.12
    length = np.array([1.0] * dim)
    periodic = (True,) * dim
    x = rng.random((n, dim)) * length
    k = n // 10
    x[:k, -1] = -0.4 * support * rng.random(k)                  # below the box
    x[k:2 * k, 0] = length[0] + 0.4 * support * rng.random(k)   # above it
    ids = rng.permutation(n)
    off, nbr = build_neighbour_list(x, n, np.zeros(dim), length, periodic, support, ids=ids)
    ref = brute_force_neighbours(x, n, length, periodic, support)
    for a in range(n):
        want = ref[a][np.argsort(ids[ref[a]], kind="stable")]
        assert np.array_equal(nbr[off[a]:off[a + 1]], want), a
