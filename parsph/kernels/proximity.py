"""Whether a point has a target within a reach: the searches of the refinement
that follows the interface (``parsph/adaptive.py``; docs/method.md, "Refinement
that follows the interface").

Neither search stores a list: each query walks the 3^D cells (edge >= the
largest reach) around its own and stops at its first hit. Distances take the
minimum image along periodic axes, so the cells may be as few as one per axis
(a cell met twice through the wrap only repeats candidates, which cannot
change an "any"). Along a non-periodic axis (a slab with its ghosts) the
cells end.
"""
import numpy as np
from numba import njit, prange

from .cells import _stride, bin_particles, min_image


def _grid(lo, length, reach):
    length = np.asarray(length, np.float64)
    shape = np.maximum(np.floor(length / reach).astype(np.int64), 1)
    return np.asarray(lo, np.float64), length, shape, length / shape


@njit(inline="always", cache=True)
def _cell_of(xq, lo, edge, shape):
    coord = np.empty(xq.shape[0], np.int64)
    for d in range(xq.shape[0]):
        c = int((xq[d] - lo[d]) / edge[d])
        coord[d] = min(max(c, 0), shape[d] - 1)
    return coord


@njit(parallel=True, cache=True)
def _any_within(xq, tag_q, reach_q, xt, tag_t, other, lo, length, periodic, edge, shape,
                start, order, out):
    dim = xq.shape[1]
    n_cells = 1
    for _ in range(dim):
        n_cells *= 3
    for i in prange(xq.shape[0]):
        coord = _cell_of(xq[i], lo, edge, shape)
        r2max = reach_q[i] * reach_q[i]
        hit = False
        for k in range(n_cells):
            if hit:
                break
            rest = k
            flat = 0
            ok = True
            for d in range(dim - 1, -1, -1):
                c = coord[d] + rest % 3 - 1
                rest //= 3
                if c < 0 or c >= shape[d]:
                    if periodic[d]:
                        c %= shape[d]
                    else:
                        ok = False
                flat += c * _stride(shape, d)
            if not ok:
                continue
            for s in range(start[flat], start[flat + 1]):
                j = order[s]
                if other and tag_t[j] == tag_q[i]:
                    continue
                r2 = 0.0
                for d in range(dim):
                    dx = min_image(xt[j, d] - xq[i, d], length[d], periodic[d])
                    r2 += dx * dx
                if r2 < r2max:
                    hit = True
                    break
        out[i] = hit


def any_within(xq, reach, xt, lo, length, periodic, tag_q=None, tag_t=None):
    """For each query point, whether some target lies closer than its reach.

    Parameters
    ----------
    xq : (n, D) float64, the queries; ``reach`` a scalar or one per query.
    xt : (m, D) float64, the targets, all inside [lo, lo + length) along the
        non-periodic axes.
    lo, length, periodic : the box (per axis).
    tag_q, tag_t : int arrays or None. Given, only targets whose tag differs
        from the query's count (a particle of the other phase).

    Returns
    -------
    (n,) bool.
    """
    xq = np.ascontiguousarray(xq, np.float64)
    xt = np.ascontiguousarray(xt, np.float64)
    reach = np.broadcast_to(np.asarray(reach, np.float64), (len(xq),)).copy()
    out = np.zeros(len(xq), np.bool_)
    if len(xq) == 0 or len(xt) == 0:
        return out
    lo, length, shape, edge = _grid(lo, length, float(reach.max()))
    _, start, order = bin_particles(xt, lo, edge, shape)
    other = tag_q is not None
    tq = np.zeros(len(xq), np.int64) if tag_q is None else np.asarray(tag_q, np.int64)
    tt = np.zeros(len(xt), np.int64) if tag_t is None else np.asarray(tag_t, np.int64)
    _any_within(xq, tq, reach, xt, tt, other, lo, length, np.asarray(periodic, np.bool_),
                edge, shape, start, order, out)
    return out
