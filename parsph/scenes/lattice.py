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
