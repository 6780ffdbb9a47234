"""Split one particle into k^D, merge k^D into one (issue 31; docs/method.md,
"Two sizes in a run").

The exchange of sizes that refinement following the interface needs, on plain
arrays. A coarse particle of spacing k dr splits into the k^D sites of the fine
lattice its cell holds (the geometry of the zoned start lattice,
``scenes/lattice.zoned_lattice``), each with mass m / k^D and the parent's
velocity; k^D fine particles of one phase merge into one at their centre of
mass with their summed mass and momentum (Vacondio et al. 2013, Comput.
Methods Appl. Mech. Engrg. 256, the coalescing step's conservation). Mass and
momentum are kept to round-off, the centre of mass too; the volume at rest
(sum of m / rho0 per phase) with them. The colour and density are sums the
next force evaluation recomputes. Not yet called by the solver.
"""
import numpy as np


def child_offsets(dim, k, dr_coarse):
    """The k^D offsets of the fine sites from their coarse cell's centre."""
    o = ((np.arange(k) + 0.5) / k - 0.5) * dr_coarse
    grids = np.meshgrid(*([o] * dim), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def split(x, v, mass, dim, k, dr_coarse):
    """(x, v, mass, parent) of the k^D children of each particle in (x, v, mass).

    Children sit at the fine sites of the parent's cell; ``parent`` is the row of
    the parent each child came from (children of one parent are consecutive).
    """
    off = child_offsets(dim, k, dr_coarse)
    n, nc = len(x), len(off)
    xc = (x[:, None, :] + off[None, :, :]).reshape(n * nc, dim)
    vc = np.repeat(v, nc, axis=0)
    mc = np.repeat(mass / nc, nc)
    return xc, vc, mc, np.repeat(np.arange(n), nc)


def merge(x, v, mass, groups, length=None, periodic=None):
    """(x, v, mass) of one particle per group of rows (``groups``: an int array,
    the group of each row, 0..G-1): the group's centre of mass, momentum / mass
    and summed mass. Positions are taken relative to each group's first member
    by the minimum image where ``periodic``, so a group across a periodic face
    merges where it is."""
    g = np.asarray(groups)
    n_groups = int(g.max()) + 1 if len(g) else 0
    first = np.full(n_groups, -1)
    first[g[::-1]] = np.arange(len(g))[::-1]
    rel = x - x[first[g]]
    if periodic is not None:
        length = np.asarray(length, float)
        for d in range(x.shape[1]):
            if periodic[d]:
                rel[:, d] -= length[d] * np.round(rel[:, d] / length[d])
    m = np.bincount(g, weights=mass, minlength=n_groups)
    out_x = np.empty((n_groups, x.shape[1]))
    out_v = np.empty((n_groups, x.shape[1]))
    for d in range(x.shape[1]):
        out_x[:, d] = x[first, d] + np.bincount(g, weights=mass * rel[:, d], minlength=n_groups) / m
        out_v[:, d] = np.bincount(g, weights=mass * v[:, d], minlength=n_groups) / m
    return out_x, out_v, m


def coarse_cells(x, L, cell_edge, offset):
    """The C-order index of each point's cell on the fixed coarse lattice of the
    zoned start (cells of edge ``cell_edge`` from ``offset`` per axis, the scene's
    lattice offset on the transverse axes), positions taken into [0, L)."""
    n_cells = int(round(L / cell_edge))
    cell = np.zeros(len(x), np.int64)
    for d in range(x.shape[1]):
        c = np.floor(np.mod(x[:, d] - offset[d], L) / cell_edge).astype(np.int64)
        cell = cell * n_cells + np.clip(c, 0, n_cells - 1)
    return cell


def merge_groups(cell, phase, ids, size):
    """Groups of ``size`` rows to merge: rows of one phase in one coarse cell, taken
    ``size`` at a time in id order (a cell's remainder stays as it is).

    Returns (order, groups): the rows of the groups in (phase, cell, id) order and
    each one's group 0..G-1, so that :func:`merge` of ``x[order]`` etc. sums every
    group's members in id order, whatever the rows' order was.
    """
    order = np.lexsort((ids, cell, phase))
    key = (phase[order].astype(np.int64) << 58) | cell[order]
    first = np.r_[True, key[1:] != key[:-1]] if len(key) else np.zeros(0, bool)
    run_start = np.maximum.accumulate(np.where(first, np.arange(len(key)), 0))
    rank_in_run = np.arange(len(key)) - run_start
    run_len = np.bincount(np.cumsum(first) - 1)[np.cumsum(first) - 1] if len(key) else run_start
    keep = rank_in_run < (run_len // size) * size
    order = order[keep]
    members = np.flatnonzero(keep)
    groups = np.zeros(len(order), np.int64)
    if len(order):
        # a new group every ``size`` members of a run (runs are whole multiples here)
        new = (rank_in_run[members] % size) == 0
        groups = np.cumsum(new) - 1
    return order, groups
