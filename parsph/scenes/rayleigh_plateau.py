"""Rayleigh-Plateau: a liquid column in gas, perturbed by an axial velocity.

Paper section 3: the column (y - L/2)^2 + (z - L/2)^2 <= r0^2 (eq. 3.1) along
x, periodic in all directions, with u_x = u0 sin(2 pi x / L) in the liquid
(eq. 3.2). ``dim: 2`` is the central xy slice: the strip |y - L/2| <= r0.
"""
import numpy as np

from .lattice import lattice


def liquid_mask(x, dim, L, r0):
    """Eq. 3.1 (3D) or its central xy slice (2D)."""
    c = 0.5 * L
    if dim == 2:
        return np.abs(x[:, 1] - c) <= r0
    return (x[:, 1] - c) ** 2 + (x[:, 2] - c) ** 2 <= r0 * r0


def build(case, x_lo, x_hi):
    d = case.derived
    p = case.params
    x, ids = lattice(case.dim, d.n_side, d.dr, x_lo, x_hi)
    liquid = liquid_mask(x, case.dim, d.L, p["r0"])
    v = np.zeros_like(x)
    v[liquid, 0] = p["u0"] * np.sin(2.0 * np.pi * x[liquid, 0] / d.L)   # eq. 3.2
    return {"x": x, "v": v, "phase": liquid.astype(np.int8), "id": ids}


def column_bins(x, phase, dim, L, n_bins):
    """This rank's part of the column diagnostics: per slice along x, the
    largest distance of a liquid particle from the axis (-inf where a slice
    holds none), and that distance overall."""
    liq = phase == 1
    xl = x[liq]
    c = 0.5 * L
    r = np.abs(xl[:, 1] - c) if dim == 2 else np.hypot(xl[:, 1] - c, xl[:, 2] - c)
    k = np.minimum((xl[:, 0] / L * n_bins).astype(np.int64), n_bins - 1)
    extent = np.full(n_bins, -np.inf)
    np.maximum.at(extent, k, r)
    return extent, (float(r.max()) if len(r) else 0.0)


def column_measures(extent, r_max, dr, r0):
    """Neck and bulge of the column from the global slice extents.

    neck_over_r0: the thinnest slice's outer liquid extent + dr/2 (the
    particle's half-spacing), over r0; 0 where a slice holds no liquid.
    rmax_over_r0: the disturbance measure of eq. 3.6, (r_max - r0)/r0, from
    the particles (post-processing measures it on the colour grid).
    """
    neck = np.where(np.isfinite(extent), extent + 0.5 * dr, 0.0).min()
    return {"neck_over_r0": float(neck / r0), "rmax_over_r0": float((r_max + 0.5 * dr - r0) / r0)}
