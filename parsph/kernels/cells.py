"""Cell-linked lists and neighbour lists (CSR) in a box periodic per axis.

The box is described by its lower corner ``lo``, its extent ``length`` and
``periodic`` flags per axis. Cells have an edge >= support / reach and a
particle's candidates lie in the (2 reach + 1)^dim cells around its own
(``REACH`` = 2). Along a periodic
axis distances use the minimum image (the axis must hold at least
2 reach + 1 cells so that the neighbour cells are distinct); along a
non-periodic axis (a slab holding its ghosts) the cells simply end.

Particles are binned with a counting sort, so the cell list is two arrays:
``cell_start`` (ncell_total + 1) and ``cell_particles`` (particle indices
grouped by cell). Neighbour lists are built for the owned particles
``[0:n_owned]`` against all particles (ghosts included), in two passes (count
per cell, then fill per column of cells) so that threads never write the same
place.
"""
import numpy as np
from numba import njit, prange

# cells of edge support/2 searched 2 cells out: 5^dim cells hold about 30 % (2D) to
# 40 % (3D) fewer candidates than the 3^dim cells of edge support
REACH = 2


def grid_shape(length, support, periodic, reach=REACH):
    """Number of cells per axis: as many as fit with edge >= support / reach."""
    shape = np.maximum(np.floor(np.asarray(length, float) * reach / support).astype(np.int64), 1)
    for ax, p in enumerate(periodic):
        if p and shape[ax] < 2 * reach + 1:
            raise ValueError(
                f"periodic axis {ax} holds {shape[ax]} cells of edge >= {support / reach:g}; "
                f"at least {2 * reach + 1} are needed (increase L/h)")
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


def cell_order(x, lo, length, edge):
    """Permutation that puts particles ``x`` in row-major order of cells of about
    ``edge`` over the box [lo, lo + length) (stable within a cell).

    Applied to the owned particles at every neighbour-list rebuild: particles
    that are close in space are then close in memory, so the pair loops'
    gathers stay in cache as the flow mixes the initial lattice order.
    """
    length = np.asarray(length, np.float64)
    shape = grid_shape(length, edge, np.zeros(len(length), np.bool_), reach=1)
    return bin_particles(x, np.asarray(lo, np.float64), length / shape, shape)[2]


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
def _neighbour_cells(flat, shape, periodic, reach, length, out, shift):
    """Flat indices of the (2 reach + 1)^dim cells around ``flat`` (-1 where
    outside), and per cell the shift (0 or -+length) that a periodic wrap adds
    to its particles' coordinates, so candidates need no minimum-image test."""
    dim = shape.shape[0]
    coord = np.empty(dim, np.int64)
    rem = flat
    for d in range(dim - 1, -1, -1):
        coord[d] = rem % shape[d]
        rem //= shape[d]
    side = 2 * reach + 1
    total = 1
    for _ in range(dim):
        total *= side
    for k in range(total):
        rest = k
        f = 0
        ok = True
        for d in range(dim - 1, -1, -1):
            off = rest % side - reach
            rest //= side
            c = coord[d] + off
            shift[k, d] = 0.0
            if c < 0 or c >= shape[d]:
                if periodic[d]:
                    # the image across the face: b at x_b - L seen from the low side
                    shift[k, d] = -length[d] if c < 0 else length[d]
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
def _merge(src_a, na, src_b, nb, dst):
    """Merge the sorted keys src_a[:na] and src_b[:nb] into dst[:na + nb]."""
    i = 0
    j = 0
    o = 0
    while i < na and j < nb:
        if src_a[i] <= src_b[j]:
            dst[o] = src_a[i]
            i += 1
        else:
            dst[o] = src_b[j]
            j += 1
        o += 1
    while i < na:
        dst[o] = src_a[i]
        i += 1
        o += 1
    while j < nb:
        dst[o] = src_b[j]
        j += 1
        o += 1
    return o


@njit(cache=True)
def _sort_keys(keys, n, tmp):
    """Sort keys[0:n] (unique int64) in place.

    Insertion sort for runs of 16, then a bottom-up merge (O(n log n)) through
    the scratch array ``tmp``: a stencil layer in 2D (~30 keys) is nearly all
    insertion, one in 3D (~160) would cost ~n^2/4 moves by insertion alone. No
    allocation.
    """
    run = 16
    for r0 in range(0, n, run):
        r1 = min(r0 + run, n)
        for i in range(r0 + 1, r1):
            kv = keys[i]
            j = i - 1
            while j >= r0 and keys[j] > kv:
                keys[j + 1] = keys[j]
                j -= 1
            keys[j + 1] = kv
    width = run
    src, dst = keys, tmp
    while width < n:
        for r0 in range(0, n, 2 * width):
            mid = min(r0 + width, n)
            r1 = min(r0 + 2 * width, n)
            _merge(src[r0:mid], mid - r0, src[mid:r1], r1 - mid, dst[r0:r1])
        src, dst = dst, src
        width *= 2
    if src is not keys:
        for i in range(n):
            keys[i] = src[i]


@njit(inline="always", cache=True)
def _r2(xs, t, xa, ya, za, sx, sy, sz, dim3):
    """Squared distance of candidate slot t from (xa, ya, za) across the cell's
    periodic shift: (x_a - x_b) - s, the arithmetic of :func:`min_image`, so the
    lists are symmetric in (a, b) bit for bit."""
    dx = (xa - xs[t, 0]) - sx
    dy = (ya - xs[t, 1]) - sy
    r2 = dx * dx + dy * dy
    if dim3:
        dz = (za - xs[t, 2]) - sz
        r2 += dz * dz
    return r2


@njit(inline="always", cache=True)
def _cand_r2(cand, i, xa, ya, za, dim3):
    """:func:`_r2` for row i of a fill pass's candidates (positions, then their
    periodic shifts): the same arithmetic, (x_a - x_b) - shift, so the lists
    stay symmetric in (a, b) bit for bit."""
    dim = 3 if dim3 else 2
    dx = (xa - cand[i, 0]) - cand[i, dim]
    dy = (ya - cand[i, 1]) - cand[i, dim + 1]
    r2 = dx * dx + dy * dy
    if dim3:
        dz = (za - cand[i, 2]) - cand[i, dim + 2]
        r2 += dz * dz
    return r2


@njit(inline="always", cache=True)
def _pair_reach2(ha, hb, skin, h_small):
    """The squared reach of a pair in a two-size list build: (h_a + h_b + skin)^2,
    or -1 (no pair) where both are larger than ``h_small`` (those pairs come
    from a build of the larger particles alone; ``h_small`` inf: none left out)."""
    if ha > h_small and hb > h_small:
        return -1.0
    lim = ha + hb + skin
    return lim * lim


@njit(parallel=True, cache=True)
def _count_pass(xs, n_owned, start, order, active, shape, periodic, reach, length, r2max,
                h, pair_skin, h_small, counts):
    """For each owned particle, the number of candidates within reach in the
    (2 reach + 1)^dim cells around its own, into ``counts``. Threads take the
    ``active`` cells (those holding owned particles); the neighbour cells are
    found once per cell, not per particle; ``xs`` holds the positions in cell
    order (contiguous reads in the inner loop). With sizes ``h`` (in the same
    order; empty for one reach) the reach is the pair's, :func:`_pair_reach2`."""
    dim = xs.shape[1]
    dim3 = dim == 3
    per_pair = h.shape[0] > 0
    nnc = (2 * reach + 1) ** dim
    for j in prange(active.shape[0]):
        c = active[j]
        cells = np.empty(nnc, np.int64)
        shift = np.empty((nnc, dim))
        _neighbour_cells(c, shape, periodic, reach, length, cells, shift)
        for s in range(start[c], start[c + 1]):
            a = order[s]
            if a >= n_owned:
                continue
            xa = xs[s, 0]
            ya = xs[s, 1]
            za = xs[s, 2] if dim3 else 0.0
            ha = h[s] if per_pair else 0.0
            cnt = 0
            for k in range(nnc):
                cc = cells[k]
                if cc < 0:
                    continue
                sx = shift[k, 0]
                sy = shift[k, 1]
                sz = shift[k, 2] if dim3 else 0.0
                if per_pair:
                    for t in range(start[cc], start[cc + 1]):
                        lim2 = _pair_reach2(ha, h[t], pair_skin, h_small)
                        cnt += np.int64(_r2(xs, t, xa, ya, za, sx, sy, sz, dim3) < lim2)
                else:
                    for t in range(start[cc], start[cc + 1]):
                        cnt += np.int64(_r2(xs, t, xa, ya, za, sx, sy, sz, dim3) < r2max)
            counts[a] = cnt


@njit(parallel=True, cache=True)
def _fill_pass(xs, ks, n_owned, start, order, columns, shape, periodic, reach, length, r2max,
               h, pair_skin, h_small, offsets, nbr):
    """Write each owned particle's candidates at ``offsets`` in key order.

    Threads take columns of cells along the last axis (``columns``: the flat
    index of the column's first cell, for the columns holding owned
    particles). Down a column the stencil's candidates are kept sorted by key
    in a sliding window: a step to the next cell drops the stencil's trailing
    layer of (2 reach + 1)^(dim-1) cells and merges in the sorted leading one,
    so a cell costs a sort of one layer instead of the whole stencil. For each
    owned particle of a cell the window is then filtered by distance in that
    order, so every list comes out sorted without a sort of its own. A fixed
    order (by global id) makes every sum independent of the cell layout, the
    thread count and the rank count: serial and parallel runs agree bit for
    bit. The separation is :func:`_r2`'s, with the periodic shifts of
    :func:`_neighbour_cells`, so the lists are those :func:`_count_pass` counts
    (with sizes ``h``, in the order of ``xs``, to each pair's reach).
    """
    dim = xs.shape[1]
    dim3 = dim == 3
    per_pair = h.shape[0] > 0
    side = 2 * reach + 1
    n_tr = side ** (dim - 1)            # transverse cells of one stencil layer
    nz = shape[dim - 1]
    lz = length[dim - 1]
    pz = periodic[dim - 1]
    occupancy = 0
    for c in range(start.shape[0] - 1):
        occupancy = max(occupancy, start[c + 1] - start[c])
    layer_cap = n_tr * occupancy
    window_cap = side * layer_cap
    r2_box = r2max * (1.0 + 1e-6) + 1e-12 * (length.max() ** 2)
    for j in prange(columns.shape[0]):
        col = columns[j]                # flat index of the column's cell z = 0
        # the transverse cells: the stencil of the column's cell z = 0 at
        # last-axis offset 0 (the last axis varies fastest in the stencil), with
        # their flat index at z = 0 (-1 outside) and periodic shifts
        cells = np.empty(side ** dim, np.int64)
        shift = np.empty((side ** dim, dim))
        _neighbour_cells(col, shape, periodic, reach, length, cells, shift)
        tr_base = cells[reach::side]
        tr_shift = shift[reach::side]
        # the window's entries (slot, periodic shift, layer) in a ring of
        # side + 1 layers: a layer's entries are free once it has been dropped
        n_ent = (side + 1) * layer_cap
        e_slot = np.empty(n_ent, np.int64)
        e_shift = np.empty((n_ent, dim))
        e_layer = np.empty(n_ent, np.int64)
        window = np.empty(window_cap, np.int64)     # key << 32 | entry, sorted
        spare = np.empty(window_cap, np.int64)
        layer = np.empty(layer_cap, np.int64)
        tmp = np.empty(layer_cap, np.int64)
        cand = np.empty((window_cap, 2 * dim))
        local = np.empty(window_cap, np.int32)
        h_cand = np.empty(window_cap if per_pair else 0)
        row = np.empty(window_cap, np.int32)
        box_lo = np.empty(dim)
        box_hi = np.empty(dim)
        m = 0
        for u in range(-reach, nz + reach):
            # the window holds layers u - 2 reach .. u; it serves cell z = u - reach
            drop = u - side
            if drop >= -reach:
                w = 0
                for i in range(m):
                    e = window[i] & 0xFFFFFFFF
                    window[w] = window[i]
                    w += np.int64(e_layer[e] != drop)
                m = w
            # layer u enters: wrapped (with its shift) or, off a closed axis, empty
            zc = u
            sz = 0.0
            ok = True
            if zc < 0 or zc >= nz:
                if pz:
                    sz = -lz if zc < 0 else lz
                    zc %= nz
                else:
                    ok = False
            nl = 0
            ring = ((u + reach) % (side + 1)) * layer_cap
            if ok:
                for t in range(n_tr):
                    if tr_base[t] < 0:
                        continue
                    cc = tr_base[t] + zc
                    for s in range(start[cc], start[cc + 1]):
                        e = ring + nl
                        e_slot[e] = s
                        for d in range(dim - 1):
                            e_shift[e, d] = tr_shift[t, d]
                        e_shift[e, dim - 1] = sz
                        e_layer[e] = u
                        layer[nl] = (ks[s] << 32) | e
                        nl += 1
            if nl:
                _sort_keys(layer, nl, tmp)
                m = _merge(window, m, layer, nl, spare)
                window, spare = spare, window
            z = u - reach
            if z < 0 or z >= nz:
                continue
            c = col + z
            # the box of the cell's owned particles; none: nothing to write
            n_own = 0
            for d in range(dim):
                box_lo[d] = np.inf
                box_hi[d] = -np.inf
            for s in range(start[c], start[c + 1]):
                if order[s] < n_owned:
                    n_own += 1
                    for d in range(dim):
                        box_lo[d] = min(box_lo[d], xs[s, d])
                        box_hi[d] = max(box_hi[d], xs[s, d])
            if n_own == 0:
                continue
            # in key order: the candidates within reach of the box (a superset of
            # those within reach of a particle: the margin covers rounding), with
            # their positions and periodic shifts, contiguous for the filter
            mc = 0
            for i in range(m):
                e = window[i] & 0xFFFFFFFF
                sl = e_slot[e]
                gap2 = 0.0
                for d in range(dim):
                    sh = e_shift[e, d]
                    cand[mc, d] = xs[sl, d]
                    cand[mc, dim + d] = sh
                    q = xs[sl, d] + sh
                    g = max(box_lo[d] - q, q - box_hi[d], 0.0)
                    gap2 += g * g
                local[mc] = order[sl]
                if per_pair:
                    h_cand[mc] = h[sl]
                mc += np.int64(gap2 < r2_box)
            for s in range(start[c], start[c + 1]):
                a = order[s]
                if a >= n_owned:
                    continue
                xa = xs[s, 0]
                ya = xs[s, 1]
                za = xs[s, 2] if dim3 else 0.0
                cnt = 0
                # branch-free appends into the scratch row; the loop is chosen
                # outside, so the one-reach build pays nothing for sizes
                if per_pair:
                    ha = h[s]
                    for i in range(mc):
                        r2 = _cand_r2(cand, i, xa, ya, za, dim3)
                        row[cnt] = local[i]
                        cnt += np.int64(r2 < _pair_reach2(ha, h_cand[i], pair_skin, h_small))
                else:
                    for i in range(mc):
                        r2 = _cand_r2(cand, i, xa, ya, za, dim3)
                        row[cnt] = local[i]
                        cnt += np.int64(r2 < r2max)
                pos = offsets[a]
                for q in range(cnt):
                    nbr[pos + q] = row[q]


@njit(cache=True)
def _sort_cells_by_key(start, order, key):
    """Order each cell's particles by key (insertion sort: a cell holds a few).
    Only for speed: the layer sorts of :func:`_fill_pass` then start from
    sorted runs."""
    for c in range(start.shape[0] - 1):
        for i in range(start[c] + 1, start[c + 1]):
            o = order[i]
            kv = key[o]
            j = i - 1
            while j >= start[c] and key[order[j]] > kv:
                order[j + 1] = order[j]
                j -= 1
            order[j + 1] = o


def _outside(x, lo, length, periodic):
    """Periodic axes along which some particle lies outside [lo, lo + length)."""
    return [d for d in range(len(length)) if periodic[d] and len(x)
            and (x[:, d].min() < lo[d] or x[:, d].max() >= lo[d] + length[d])]


def _folded(x, lo, length, periodic):
    """``x``, or a copy folded into the box along the periodic axes where some
    particle has left it (between builds, or at a restart's first build, which
    does not wrap). Binned unfolded, such a particle is clamped into the edge
    cell and its stencil misses the candidates within its excursion of the far
    edge of the search radius."""
    axes = _outside(x, lo, length, periodic)
    if not axes:
        return x
    x = x.copy()
    _fold_into_box(x, lo, length, periodic, axes)
    return x


def _fold_into_box(x, lo, length, periodic, axes):
    """Fold ``x`` in place into [lo, lo + length) along ``axes``; only the
    particles outside move, so the others keep their bits."""
    for d in axes:
        col = x[:, d]
        out = (col < lo[d]) | (col >= lo[d] + length[d])
        v = col[out]
        v -= np.floor((v - lo[d]) / length[d]) * length[d]
        v[v >= lo[d] + length[d]] -= length[d]     # rounding can land on the far face
        v[v < lo[d]] += length[d]
        col[out] = v


def _keys(n, ids):
    """The order of every list: the global ids, or the local index when None."""
    return np.arange(n, dtype=np.int64) if ids is None else np.ascontiguousarray(ids, np.int64)


def build_neighbour_list(x, n_owned, lo, length, periodic, support, ids=None, h=None,
                         pair_skin=0.0, h_small=np.inf):
    """Neighbour list (CSR) of owned particles: all b with |r_ab| < support.

    Self is included (r = 0): eq. 2.11 and 2.17 sum over b including a.
    Each particle's neighbours are ordered by ``ids`` (global ids; the local
    index when None).

    With sizes ``h`` (one per row of ``x``), all b with |r_ab| < h_a + h_b +
    ``pair_skin`` (each below ``support``), leaving out the pairs of two
    particles larger than ``h_small`` (:func:`_split_pair_list`).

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
    reach = REACH
    shape = grid_shape(length, support, periodic, reach)
    edge = length / shape
    # binned and gathered folded, so the cell a particle sits in and the
    # position its candidates are measured from agree
    x = _folded(x, np.asarray(lo, float), length, periodic)
    cell_of, start, order = bin_particles(x, np.asarray(lo, float), edge, shape)
    # the threads share out only the cells that hold owned particles: a slab's
    # ghost-only layers at its two faces would otherwise fall to the first and
    # the last thread, which find nothing to do there
    active = np.flatnonzero(np.bincount(cell_of[:n_owned], minlength=len(start) - 1))
    counts = np.zeros(n_owned, np.int64)
    r2max = support * support
    offsets = np.zeros(n_owned + 1, np.int64)
    key = _keys(len(x), ids)
    if len(key) and (key.min() < 0 or key.max() >= 2 ** 31):
        # a key and a local index share one int64 in the sort of each list
        raise ValueError("particle ids must lie in [0, 2^31)")
    _sort_cells_by_key(start, order, key)
    xs = np.ascontiguousarray(x[order])
    ks = key[order]
    # the sizes in cell order, beside the positions
    h = np.empty(0) if h is None else np.ascontiguousarray(np.asarray(h, np.float64)[order])
    sized = (h, float(pair_skin), float(h_small))
    _count_pass(xs, n_owned, start, order, active, shape, periodic, reach, length, r2max, *sized,
                counts)
    np.cumsum(counts, out=offsets[1:])
    nbr = np.empty(offsets[-1], np.int32)
    columns = np.unique(active - active % shape[-1])
    _fill_pass(xs, ks, n_owned, start, order, columns, shape, periodic, reach, length, r2max,
               *sized, offsets, nbr)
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


# Particles of different sizes (parsph/kernels/multires.py). A pair's reach is
# either the pair kernel's support 2 h_ab = h_a + h_b ("pair") or 2 max(h_a, h_b)
# ("gather", which the density of the particle's own h needs as well: a coarse
# particle's sum reaches 2 h_a into the fine particles beside it). Both are
# symmetric in (a, b), so the lists stay symmetric. The candidates come from
# :func:`build_neighbour_list` with cells sized by the largest reach, and are
# filtered here, in list order (the order by id is kept).

@njit(inline="always", cache=True)
def _within_pair_reach(x, a, b, ha, hb, length, periodic, skin, gather):
    """|r_ab| < reach_ab + skin (``gather``: 2 max(h_a, h_b), else h_a + h_b), the
    separation by :func:`min_image`."""
    r2 = 0.0
    for d in range(x.shape[1]):
        dd = min_image(x[a, d] - x[b, d], length[d], periodic[d])
        r2 += dd * dd
    reach = 2.0 * max(ha, hb) if gather else ha + hb
    reach += skin
    return r2 < reach * reach


@njit(parallel=True, cache=True)
def _reach_filter(x, h, n_owned, offsets, nbr, length, periodic, skin, gather, kept, out):
    """Keep candidates b of a with |r_ab| < reach_ab + skin, in one pass: the kept
    indices of a go to out[offsets[a]:] (its candidates' own place, so no count
    pass comes first) and their number to kept[a]; :func:`_compact` packs them."""
    for a in prange(n_owned):
        ha = h[a]
        j = offsets[a]
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            if _within_pair_reach(x, a, b, ha, h[b], length, periodic, skin, gather):
                out[j] = b
                j += 1
        kept[a] = j - offsets[a]


@njit(parallel=True, cache=True)
def _merge_by_key(key, n_owned, off_a, nbr_a, row_b, off_b, nbr_b, offsets, nbr):
    """Each row: A's row, merged in key order with ``row_b``'s row of B where
    there is one (-1: none). Both are sorted by key and disjoint."""
    for a in prange(n_owned):
        j = offsets[a]
        i, i1 = off_a[a], off_a[a + 1]
        rb = row_b[a]
        q, q1 = (off_b[rb], off_b[rb + 1]) if rb >= 0 else (0, 0)
        while i < i1 or q < q1:
            if q >= q1 or (i < i1 and key[nbr_a[i]] < key[nbr_b[q]]):
                nbr[j] = nbr_a[i]
                i += 1
            else:
                nbr[j] = nbr_b[q]
                q += 1
            j += 1


@njit(parallel=True, cache=True)
def _compact(scratch, start, offsets, nbr):
    """nbr[offsets[a]:offsets[a + 1]] = the kept run of a at scratch[start[a]:]."""
    for a in prange(len(offsets) - 1):
        s = start[a]
        for k in range(offsets[a], offsets[a + 1]):
            nbr[k] = scratch[s + k - offsets[a]]


def _packed(kept, start, scratch):
    """The CSR list of the filters' kept runs (``kept`` per row at ``start``)."""
    offsets = np.zeros(len(kept) + 1, np.int64)
    np.cumsum(kept, out=offsets[1:])
    nbr = np.empty(offsets[-1], np.int32)
    _compact(scratch, start, offsets, nbr)
    return offsets, nbr


def _split_pair_list(xs, h, n_owned, lo, length, periodic, ids, skin, skin_large=None):
    """Lists to h_a + h_b + skin from two builds (``reach="pair"``), each to the
    pairs' own reach: every pair with a particle of the smallest size from cells
    at h_min + h_max + skin, and the larger particles among themselves from
    cells at 2 h_max + skin; a larger particle's two rows merged in id order.
    With most particles of the smallest size this is a fraction of one build at
    2 h_max + skin for all ((3/4)^D of the candidates with two sizes a factor 2
    apart), and no candidate is looked at twice. ``skin_large``: the skin of the
    pairs of two larger particles (default ``skin``)."""
    skin_large = skin if skin_large is None else skin_large
    h_small, h_max = float(h.min()), float(h.max())
    margin = 1.0 + 1e-9        # the cells a hair above the largest reach
    off_a, nbr_a = build_neighbour_list(xs, n_owned, lo, length, periodic,
                                        (h_small + h_max + skin) * margin, ids=ids, h=h,
                                        pair_skin=skin, h_small=h_small)
    key = _keys(len(xs), ids)
    large = np.flatnonzero(h > h_small)          # owned first: indices below n_owned
    n_own_b = int(np.searchsorted(large, n_owned))
    off_b, nbr_b = build_neighbour_list(np.ascontiguousarray(xs[large]), n_own_b, lo, length, periodic,
                                        (2.0 * h_max + skin_large) * margin, ids=key[large],
                                        h=h[large], pair_skin=skin_large)
    nbr_b = large[nbr_b].astype(np.int32)
    row_b = np.full(n_owned, -1, np.int64)
    row_b[large[:n_own_b]] = np.arange(n_own_b)
    counts = np.diff(off_a)
    counts[large[:n_own_b]] += np.diff(off_b)
    offsets = np.zeros(n_owned + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    nbr = np.empty(offsets[-1], np.int32)
    _merge_by_key(key, n_owned, off_a, nbr_a, row_b, off_b, nbr_b, offsets, nbr)
    return offsets, nbr


def build_neighbour_list_multires(x, h, n_owned, lo, length, periodic, ids=None, skin=0.0,
                                  reach="gather", split=True, skin_large=None):
    """Neighbour list (CSR) of owned particles with per-particle smoothing lengths ``h``
    (ghosts included): all b with |r_ab| < 2 max(h_a, h_b) + skin (``reach="gather"``,
    what :func:`parsph.kernels.multires.make_density_multires` with the particle's own
    h needs) or |r_ab| < h_a + h_b + skin (``reach="pair"``: the support 2 h_ab of
    the pair kernel). Self included; each list ordered by ``ids`` like
    :func:`build_neighbour_list`, whose cells, sized by the largest reach
    2 max(h) + skin, give the candidates (``reach="pair"`` with sizes and ``split``:
    two builds, :func:`_split_pair_list`, the same lists). ``skin_large`` (two
    builds only; one build takes ``skin`` for every pair, a superset): the skin
    of the pairs of two particles larger than the smallest (a relaxation's wide
    list keeps the usual skin there).
    """
    if reach not in ("gather", "pair"):
        raise ValueError(f"reach must be 'gather' or 'pair', got {reach!r}")
    h = np.ascontiguousarray(h, np.float64)
    if h.shape[0] != len(x):
        raise ValueError(f"h has {h.shape[0]} entries for {len(x)} particles")
    length = np.asarray(length, float)
    periodic = np.asarray(periodic, np.bool_)
    if split and reach == "pair" and len(h) and h.min() < h.max():
        return _split_pair_list(np.ascontiguousarray(x, np.float64), h, n_owned, lo, length,
                                periodic, ids, skin, skin_large)
    # a hair above the largest reach: the candidates' test and the filter's
    # separation round differently, and the filter decides
    support = (2.0 * float(h.max()) + skin) * (1.0 + 1e-9)
    off, cand = build_neighbour_list(x, n_owned, lo, length, periodic, support, ids=ids)
    xs = np.ascontiguousarray(x, np.float64)
    kept = np.empty(n_owned, np.int64)
    scratch = np.empty(len(cand), np.int32)
    _reach_filter(xs, h, n_owned, off, cand, length, periodic, float(skin), reach == "gather", kept,
                  scratch)
    return _packed(kept, off[:-1], scratch)
