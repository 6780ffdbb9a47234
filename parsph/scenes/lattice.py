"""The uniform particle lattice shared by all scenes."""
import numpy as np


def lattice(dim, n_side, dr, x_lo, x_hi, offset=0.0):
    """Lattice points (i + 1/2) dr with x in [x_lo, x_hi), and their global ids.

    ``offset`` shifts the transverse coordinates (y, z; not x, so the slabs
    are unaffected): a scene uses -dr/2 to put a lattice row on the box's
    centre line. The id is the C-order index (i_x, i_y[, i_z]) of the full
    n_side^dim lattice.
    """
    ix = np.arange(n_side)
    xc = (ix + 0.5) * dr
    ix = ix[(xc >= x_lo) & (xc < x_hi)]
    axes = [ix] + [np.arange(n_side)] * (dim - 1)
    grids = np.meshgrid(*axes, indexing="ij")
    idx = np.stack([g.ravel() for g in grids], axis=1).astype(np.int64)
    x = (idx + 0.5) * dr
    x[:, 1:] += offset
    ids = np.zeros(len(idx), np.int64)
    for d in range(dim):
        ids = ids * n_side + idx[:, d]
    return x, ids


def transverse_coordinates(n_side, dr, offset=0.0):
    """The lattice's y (or z) coordinates."""
    return (np.arange(n_side) + 0.5) * dr + offset


# Particles of two sizes (resolution.coarse_factor k > 1): the box is tiled by
# coarse cells of k x k (x k) fine lattice sites. A coarse cell whose centre is
# inside resolution.fine_zone keeps its k^D fine particles; one outside holds
# one coarse particle at its centre, with k times the spacing and h. The two
# lattices tile the box without gap or overlap whatever the zone's shape (its
# edge is a staircase of coarse cells).
# ``interface``: the start's zone is the band within ``radius`` of the scene's
# initial interface (its ``interface_distance`` hook) and, unless
# resolution.coarsen_liquid, the whole liquid; in the run the band follows the
# interface (parsph/adaptive.py).
ZONES = ("cylinder", "sphere", "slab", "interface")


def in_zone(x, zone, radius, L=1.0, distance=None):
    """Whether points x lie in the fine zone: ``cylinder``, within ``radius`` of the
    box's centre line along x (2D: the band |y - L/2| <= radius); ``sphere``,
    within ``radius`` of the box centre; ``slab``, |x - L/2| <= radius;
    ``interface``, ``distance(x)`` (from the initial interface, or from the
    liquid: :func:`interface_distance`) <= radius."""
    c = 0.5 * L
    if zone == "interface":
        return distance(x) <= radius
    if zone == "slab":
        return np.abs(x[:, 0] - c) <= radius
    if zone == "sphere":
        return ((x - c) ** 2).sum(axis=1) <= radius * radius
    return ((x[:, 1:] - c) ** 2).sum(axis=1) <= radius * radius


def _coarse_centres(dim, n_side, dr, k, offset, x_lo=-np.inf, x_hi=np.inf):
    """Centres and C-order indices of the coarse cells (x in [x_lo, x_hi))."""
    x, ids = lattice(dim, n_side // k, k * dr, x_lo, x_hi)
    x[:, 1:] += offset
    return x, ids


def zoned_count(dim, n_side, dr, offset, k, zone, radius, L=1.0, distance=None):
    """The particle count of the two-size lattice."""
    x, _ = _coarse_centres(dim, n_side, dr, k, offset)
    fine = int(in_zone(x, zone, radius, L, distance).sum())
    return fine * k ** dim + (len(x) - fine)


def zoned_lattice(dim, n_side, dr, x_lo, x_hi, offset, k, zone, radius, L=1.0, distance=None):
    """(x, ids, level) of the two-size lattice with x in [x_lo, x_hi): level 0
    the fine sites (ids their index in the fine lattice), level 1 the coarse ones
    (ids n_side^dim + their cell's index), so ids are global and the same on any
    number of ranks."""
    xf, idf = lattice(dim, n_side, dr, x_lo, x_hi, offset)
    # the coarse cell of each fine site: its index along each axis, floor(i / k)
    idx = np.empty((len(idf), dim), np.int64)
    rest = idf.copy()
    for d in range(dim - 1, -1, -1):
        idx[:, d] = rest % n_side
        rest //= n_side
    cell = np.zeros(len(idf), np.int64)
    for d in range(dim):
        cell = cell * (n_side // k) + idx[:, d] // k
    xc_all, _ = _coarse_centres(dim, n_side, dr, k, offset)
    fine_cell = in_zone(xc_all, zone, radius, L, distance)
    keep = fine_cell[cell]
    xc, idc = _coarse_centres(dim, n_side, dr, k, offset, x_lo, x_hi)
    coarse = ~in_zone(xc, zone, radius, L, distance)
    x = np.concatenate([xf[keep], xc[coarse]])
    ids = np.concatenate([idf[keep], n_side ** dim + idc[coarse]])
    level = np.concatenate([np.zeros(int(keep.sum()), np.int8), np.ones(int(coarse.sum()), np.int8)])
    order = np.argsort(ids, kind="stable")
    return x[order], ids[order], level[order]


def case_lattice(case, x_lo, x_hi, offset=0.0):
    """(x, ids, level) of a case's start lattice on [x_lo, x_hi): one size (level
    0 everywhere) or, with resolution.coarse_factor > 1, the two-size lattice."""
    d, r = case.derived, case.resolution
    if r.coarse_factor == 1:
        x, ids = lattice(case.dim, d.n_side, d.dr, x_lo, x_hi, offset)
        return x, ids, np.zeros(len(ids), np.int8)
    return zoned_lattice(case.dim, d.n_side, d.dr, x_lo, x_hi, offset, r.coarse_factor,
                         r.fine_zone, zone_radius(r.fine_zone, r.fine_radius, d.h), d.L,
                         interface_distance(case.scene, case.dim, d.L, case.params,
                                            r.coarsen_liquid))


def zone_radius(zone, radius, h):
    """The start's zone radius: ``fine_radius``, and for ``interface`` 2 h more,
    as in the run, where a coarse particle splits within ``fine_radius`` of a
    particle that has the other phase within 2 h (parsph/adaptive.py)."""
    return radius + 2.0 * h if zone == "interface" else radius


def interface_distance(scene, dim, L, params, coarsen_liquid=False):
    """x -> the distance of x from the start's fine core, or None where the scene
    has no hook ``interface_distance(dim, L, params, x)`` (a signed distance,
    negative in the liquid): from the interface, |d|, where the liquid may be
    coarse (``coarsen_liquid``), else from the liquid, max(d, 0), so the liquid
    starts fine throughout."""
    from . import hook
    f = hook(scene, "interface_distance")
    if f is None:
        return None
    if coarsen_liquid:
        return lambda x: np.abs(f(dim, L, params, x))
    return lambda x: np.maximum(f(dim, L, params, x), 0.0)
