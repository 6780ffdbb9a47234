"""The colour function on a regular grid (paper section 3).

    c(g) = sum_b c_b W(g - r_b, h) / theta_b,

the SPH interpolation (eq. 2.4 with Omega_b = 1/theta_b = m_b / rho_b) with the
same Wendland kernel as the run, on a periodic grid of cell dr (the initial
particle spacing), nodes at (i + 1/2) dr like the particle lattice.
"""
import math

import numpy as np
from numba import njit

from ..kernels.wendland import normalisation, w_of_r2


@njit(cache=True)
def _scatter(x, c, vol, n_grid, dr, h, c_norm, L, out):
    dim = x.shape[1]
    inv_h = 1.0 / h
    reach = int(math.ceil(2.0 * h / dr)) + 1
    for b in range(x.shape[0]):
        if c[b] == 0.0:
            continue
        w_b = c[b] * vol[b]
        i0 = int(math.floor(x[b, 0] / dr - 0.5))
        j0 = int(math.floor(x[b, 1] / dr - 0.5))
        k0 = int(math.floor(x[b, 2] / dr - 0.5)) if dim == 3 else 0
        kr = reach if dim == 3 else 0
        for di in range(-reach, reach + 2):
            i = i0 + di
            gx = (i + 0.5) * dr - x[b, 0]
            for dj in range(-reach, reach + 2):
                j = j0 + dj
                gy = (j + 0.5) * dr - x[b, 1]
                for dk in range(-kr, kr + 2 if dim == 3 else 1):
                    k = k0 + dk
                    r2 = gx * gx + gy * gy
                    if dim == 3:
                        gz = (k + 0.5) * dr - x[b, 2]
                        r2 += gz * gz
                    w = w_of_r2(r2, inv_h, c_norm)
                    if w == 0.0:
                        continue
                    ii = i % n_grid
                    jj = j % n_grid
                    if dim == 3:
                        out[ii, jj, k % n_grid] += w * w_b
                    else:
                        out[ii, jj, 0] += w * w_b


def colour_grid(x, colour, volume, dim, L, dr, h):
    """Colour interpolated onto the periodic grid of cell ``dr``; shape (n,)*dim, index [ix, iy(, iz)]."""
    n = int(round(L / dr))
    out = np.zeros((n, n, n if dim == 3 else 1))
    _scatter(np.ascontiguousarray(x, float), np.ascontiguousarray(colour, float),
             np.ascontiguousarray(volume, float), n, dr, h, normalisation(dim, h), L, out)
    return out if dim == 3 else out[:, :, 0]


def grid_axes(n, dr):
    return (np.arange(n) + 0.5) * dr
