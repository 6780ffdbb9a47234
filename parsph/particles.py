"""Particles as a struct of arrays (docs/method.md, data flow).

Owned particles come first, ghosts after: kernels loop over ``[0:n_owned]``
and read neighbours from the whole array. Stage fields are allocated once
per (re)size and reused step after step.
"""
import numpy as np
from numba import njit, prange

# The one table of the fields that travel with a particle and their dtypes:
# migration packs them, checkpoints write them, a restart reads them.
# acc_tv: a~ of the transport velocity (physics/transport.py), which the next
# step's drift needs, like acc its kick
# level: the particle's size, 0 the finest (h), 1 the coarse (coarse_factor h;
# scenes/lattice.py); 0 everywhere in a run of one size
# h_scale: the particle's h over its level's, 1 but for a split's children, whose
# h shrinks step by step from CHILD_H_START to the fine one (adaptive.py);
# h_scale_build its value at the last neighbour build, which the list and its
# flags were made with (a restart rebuilds them from it, as from x_build)
CARRIED = {"x": np.float64, "v": np.float64, "acc": np.float64, "acc_tv": np.float64,
           "phase": np.int8, "level": np.int8, "id": np.int64, "x_build": np.float64,
           "h_scale": np.float64, "h_scale_build": np.float64}
# what a new ghost copies from its owner (the halo exchange at a rebuild)
GHOST = ("x", "v", "phase", "level", "id", "h_scale", "h_scale_build")
# fields recomputed every step by the stages
# (moving: the particles a relaxation moves, for its evaluations between builds)
# (volume = 1/theta, inv_theta2 = 1/theta^2 and p_over_theta2 = p/theta^2: per-particle factors of
# eqs. 2.9, 2.10, 2.16-2.18, 2.20, so that pair loops multiply instead of divide)
STAGE = {"theta": np.float64, "volume": np.float64, "rho": np.float64, "p": np.float64,
         "inv_theta2": np.float64,
         "p_over_theta2": np.float64, "n_liquid": np.int32, "ghost_nb": np.bool_, "band": np.bool_,
         "color": np.float64,
         "normal": np.float64, "nhat": np.float64, "mask": np.bool_, "kappa": np.float64,
         "acc_st": np.float64, "moving": np.bool_}
VECTOR = {"x", "v", "acc", "acc_tv", "normal", "nhat", "acc_st", "x_build"}
DTYPES = {**CARRIED, **STAGE}


def width(name, dim):
    """Columns of field ``name`` in a packed row."""
    return dim if name in VECTOR else 1


def pack_rows(arrays, names, index, dim):
    """Rows ``index`` of the named fields as one float64 array (ids are exact up to 2^53)."""
    out = np.empty((len(index), sum(width(n, dim) for n in names)))
    c = 0
    for name in names:
        w = width(name, dim)
        out[:, c:c + w] = arrays[name][index].reshape(len(index), w)
        c += w
    return out


def unpack_rows(buf, names, dim):
    """The named fields (with their own dtypes) from rows packed by :func:`pack_rows`."""
    out, c = {}, 0
    for name in names:
        w = width(name, dim)
        col = buf[:, c:c + w]
        out[name] = (col.copy() if name in VECTOR else col[:, 0].astype(DTYPES[name]))
        c += w
    return out


@njit(parallel=True, cache=True)
def gather_rows(src, index, out, col, shift, shifted):
    """out[i, col:col + w] = src[index[i]] as float64 (threaded), with ``shift``
    added to the first column when ``shifted``: the halo's send buffers (x
    shifted across the periodic wrap), without numpy's temporaries."""
    w = src.shape[1]
    for i in prange(index.shape[0]):
        b = index[i]
        for k in range(w):
            out[i, col + k] = np.float64(src[b, k])
        if shifted:
            out[i, col] += shift


class Particles:
    """Arrays of one rank's particles; ``n_owned`` first, then ghosts."""

    def __init__(self, dim, x, v, phase, ids, acc=None, x_build=None, acc_tv=None, level=None,
                 h_scale=None, h_scale_build=None):
        self.dim = dim
        self.n_owned = len(x)
        self.x = np.ascontiguousarray(x, np.float64)
        self.v = np.ascontiguousarray(v, np.float64)
        self.phase = np.ascontiguousarray(phase, np.int8)
        self.id = np.ascontiguousarray(ids, np.int64)
        self.level = (np.zeros(len(self.x), np.int8) if level is None
                      else np.ascontiguousarray(level, np.int8))
        self.h_scale = (np.ones(len(self.x)) if h_scale is None
                        else np.ascontiguousarray(h_scale, np.float64))
        self.h_scale_build = (self.h_scale.copy() if h_scale_build is None
                              else np.ascontiguousarray(h_scale_build, np.float64))
        self.acc = np.zeros_like(self.x) if acc is None else np.ascontiguousarray(acc, np.float64)
        self.acc_tv = (np.zeros_like(self.x) if acc_tv is None
                       else np.ascontiguousarray(acc_tv, np.float64))
        # positions at the last neighbour-list build (owned only): the Verlet test
        self.x_build = self.x.copy() if x_build is None else np.ascontiguousarray(x_build, np.float64)
        self._alloc_stage(self.n_owned)

    @property
    def n_total(self):
        return len(self.x)

    def _alloc_stage(self, n):
        for name, dt in STAGE.items():
            shape = (n, self.dim) if name in VECTOR else (n,)
            cur = getattr(self, name, None)
            if cur is None or cur.shape != shape:
                setattr(self, name, np.zeros(shape, dt))

    def set_ghosts(self, carried):
        """Replace the ghosts by ``carried`` (dict of x, v, phase, id arrays)."""
        n = self.n_owned
        for name in GHOST:
            own = getattr(self, name)[:n]
            setattr(self, name, np.ascontiguousarray(np.concatenate([own, carried[name]])))
        for name in ("acc", "acc_tv"):      # owned only; ghosts get zero rows
            setattr(self, name, np.ascontiguousarray(np.concatenate(
                [getattr(self, name)[:n], np.zeros((len(carried["x"]), self.dim))])))
        self._alloc_stage(self.n_total)

    def drop_ghosts(self):
        n = self.n_owned
        for name in CARRIED:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[:n]))

    def keep(self, index):
        """Keep only the owned particles ``index`` (after migration), no ghosts."""
        for name in CARRIED:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[:self.n_owned][index]))
        self.n_owned = len(self.x)
        self._alloc_stage(self.n_owned)

    def append_owned(self, carried):
        """Append arriving owned particles (dict of CARRIED arrays); no ghosts."""
        for name in CARRIED:
            own = getattr(self, name)[:self.n_owned]
            setattr(self, name, np.ascontiguousarray(np.concatenate([own, carried[name]])))
        self.n_owned = len(self.x)
        self._alloc_stage(self.n_owned)
