"""Cell-linked lists and neighbour lists (CSR) in a box periodic per axis.

The box is described by its lower corner ``lo``, its extent ``length`` and
``periodic`` flags per axis. Cells have an edge >= the kernel support 2h.
Along a periodic axis distances use the minimum image (the axis must hold at
least 3 cells so that the 3 neighbour cells are distinct); along a
non-periodic axis (a slab holding its ghosts) the cells simply end.

Particles are binned with a counting sort, so the cell list is two arrays:
``cell_start`` (ncell_total + 1) and ``cell_particles`` (particle indices
grouped by cell). Neighbour lists are built for the owned particles
``[0:n_owned]`` against all particles (ghosts included), in two passes over
the cells (count, then fill) so that threads never write the same place.
"""
import numpy as np
from numba import njit, prange


def grid_shape(length, support, periodic):
    """Number of cells per axis: as many as fit with edge >= support."""
    shape = np.maximum(np.floor(np.asarray(length, float) / support).astype(np.int64), 1)
    for ax, p in enumerate(periodic):
        if p and shape[ax] < 3:
            raise ValueError(
                f"periodic axis {ax} holds {shape[ax]} cells of edge >= {support:g}; "
                "at least 3 are needed (increase L/h)")
    return shape


@njit(cache=True)
def _cell_coords(x, lo, cell_edge, shape, out):
    n, dim = x.shape
    for i in range(n):
        flat = 0
        for d in range(dim):
            c = int((x[i, d] - lo[d]) / cell_edge[d])
            if c < 0:
                c = 0
            elif c >= shape[d]:
                c = shape[d] - 1
            flat = flat * shape[d] + c
        out[i] = flat


@njit(cache=True)
def bin_particles(x, lo, cell_edge, shape):
    """Counting sort of particles into cells; returns (cell_of, start, order)."""
    n = x.shape[0]
    ncell = 1
    for d in range(shape.shape[0]):
        ncell *= shape[d]
    cell_of = np.empty(n, np.int64)
    _cell_coords(x, lo, cell_edge, shape, cell_of)
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        start[cell_of[i] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell_of, start, order


@njit(inline="always", cache=True)
def min_image(dx, length, periodic):
    """Minimum-image separation along one axis.

    Written with comparisons, not rounding, so that the separation of (b, a)
    is exactly minus that of (a, b): pair forces stay antisymmetric to the bit.
    """
    if periodic:
        half = 0.5 * length
        if dx > half:
            dx -= length
        elif dx < -half:
            dx += length
    return dx


@njit(cache=True)
def _neighbour_cells(flat, shape, periodic, out):
    """Flat indices of the 3^dim cells around ``flat``; -1 where outside."""
    dim = shape.shape[0]
    coord = np.empty(dim, np.int64)
    rem = flat
    for d in range(dim - 1, -1, -1):
        coord[d] = rem % shape[d]
        rem //= shape[d]
    total = 1
    for d in range(dim):
        total *= 3
    for k in range(total):
        rest = k
        f = 0
        ok = True
        for d in range(dim - 1, -1, -1):
            off = rest % 3 - 1
            rest //= 3
            c = coord[d] + off
            if c < 0 or c >= shape[d]:
                if periodic[d]:
                    c %= shape[d]
                else:
                    ok = False
            f += c * _stride(shape, d)
        out[k] = f if ok else -1


@njit(inline="always", cache=True)
def _stride(shape, d):
    s = 1
    for e in range(d + 1, shape.shape[0]):
        s *= shape[e]
    return s


@njit(cache=True)
def _sort_by_key(nbr, lo, hi, key, kbuf):
    """Insertion sort of nbr[lo:hi] by key[nbr]: the lists are short (tens to a
    few hundred) and come in runs already sorted, so this beats a general sort
    and allocates nothing."""
    m = hi - lo
    for i in range(m):
        kbuf[i] = key[nbr[lo + i]]
    for i in range(1, m):
        kv = kbuf[i]
        bv = nbr[lo + i]
        j = i - 1
        while j >= 0 and kbuf[j] > kv:
            kbuf[j + 1] = kbuf[j]
            nbr[lo + j + 1] = nbr[lo + j]
            j -= 1
        kbuf[j + 1] = kv
        nbr[lo + j + 1] = bv


@njit(parallel=True, cache=True)
def _cell_pass(x, n_owned, start, order, shape, periodic, length, r2max, fill,
               counts, offsets, nbr, key):
    """One pass over the cells (threads take cells): for each owned particle of a
    cell, its candidates in the 3^dim cells around it. ``fill`` False counts them
    into ``counts``; True writes them at ``offsets`` and sorts them by ``key``.
    Working per cell finds the neighbour cells once per cell, not per particle."""
    dim = x.shape[1]
    nnc = 3 ** dim
    ncell = start.shape[0] - 1
    for c in prange(ncell):
        if start[c] == start[c + 1]:
            continue
        cells = np.empty(nnc, np.int64)
        _neighbour_cells(c, shape, periodic, cells)
        cap = 0
        for k in range(nnc):
            if cells[k] >= 0:
                cap += start[cells[k] + 1] - start[cells[k]]
        kbuf = np.empty(cap if fill else 0, np.int64)
        for s in range(start[c], start[c + 1]):
            a = order[s]
            if a >= n_owned:
                continue
            pos = offsets[a] if fill else 0
            cnt = 0
            for k in range(nnc):
                cc = cells[k]
                if cc < 0:
                    continue
                for t in range(start[cc], start[cc + 1]):
                    b = order[t]
                    r2 = 0.0
                    for d in range(dim):
                        dx = min_image(x[a, d] - x[b, d], length[d], periodic[d])
                        r2 += dx * dx
                    if r2 < r2max:
                        if fill:
                            nbr[pos + cnt] = b
                        cnt += 1
            if fill:
                # a fixed order (by global id) makes every sum independent of the
                # cell layout, the thread count and the rank count: serial and
                # parallel runs then agree bit for bit.
                _sort_by_key(nbr, pos, pos + cnt, key, kbuf)
            else:
                counts[a] = cnt


def build_neighbour_list(x, n_owned, lo, length, periodic, support, ids=None):
    """Neighbour list (CSR) of owned particles: all b with |r_ab| < support.

    Self is included (r = 0): eq. 2.11 and 2.17 sum over b including a.
    Each particle's neighbours are ordered by ``ids`` (global ids; the local
    index when None).

    Returns
    -------
    offsets : int64 (n_owned + 1,)
    nbr : int32 (offsets[-1],)  neighbour indices into ``x`` (ghosts included);
        int32 halves the index stream every pair loop reads
    """
    if len(x) >= 2 ** 31:
        raise ValueError("more than 2^31 particles on one rank; use more ranks")
    length = np.asarray(length, float)
    periodic = np.asarray(periodic, np.bool_)
    shape = grid_shape(length, support, periodic)
    edge = length / shape
    _, start, order = bin_particles(x, np.asarray(lo, float), edge, shape)
    counts = np.zeros(n_owned, np.int64)
    r2max = support * support
    offsets = np.zeros(n_owned + 1, np.int64)
    key = np.arange(len(x), dtype=np.int64) if ids is None else np.ascontiguousarray(ids, np.int64)
    dummy = np.empty(0, np.int32)
    _cell_pass(x, n_owned, start, order, shape, periodic, length, r2max, False,
               counts, offsets, dummy, key)
    np.cumsum(counts, out=offsets[1:])
    nbr = np.empty(offsets[-1], np.int32)
    _cell_pass(x, n_owned, start, order, shape, periodic, length, r2max, True,
               counts, offsets, nbr, key)
    return offsets, nbr


def brute_force_neighbours(x, n_owned, length, periodic, support):
    """Reference O(N^2) neighbour sets, for tests."""
    length = np.asarray(length, float)
    out = []
    for a in range(n_owned):
        dx = x[a] - x
        for d, p in enumerate(periodic):
            if p:
                dx[:, d] = np.where(dx[:, d] > 0.5 * length[d], dx[:, d] - length[d], dx[:, d])
                dx[:, d] = np.where(dx[:, d] < -0.5 * length[d], dx[:, d] + length[d], dx[:, d])
        r2 = (dx * dx).sum(axis=1)
        out.append(np.flatnonzero(r2 < support * support))
    return out
