"""Taylor-Green vortices in the periodic unit box (single phase, 2D).

u = -U cos(k x) sin(k y), v = U sin(k x) cos(k y), k = 2 pi n / L; the
analytic solution decays as exp(-2 nu k^2 t), the kinetic energy as
exp(-4 nu k^2 t) (reference.json). All particles are phase 1 (liquid).
"""
import numpy as np

from .lattice import lattice


def build(case, x_lo, x_hi):
    d = case.derived
    p = case.params
    x, ids = lattice(case.dim, d.n_side, d.dr, x_lo, x_hi)
    k = 2.0 * np.pi * p["wavenumber"] / d.L
    v = np.empty_like(x)
    v[:, 0] = -p["U"] * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])
    v[:, 1] = p["U"] * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
    return {"x": x, "v": v, "phase": np.ones(len(x), np.int8), "id": ids}
