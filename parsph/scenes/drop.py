"""A drop (circle in 2D, sphere in 3D) of radius R at the centre of the box.

Optional shape mode n with amplitude a: r(theta) = R_n (1 + a cos n theta) in
2D and r = R_n (1 + a P_n(cos theta)) in 3D (theta from the y axis in 2D and
from the x axis in 3D), with R_n chosen so the volume equals that of the
undeformed drop (pi R^2, 4/3 pi R^3). Optional uniform ``velocity`` of the
liquid (the gas starts at rest).
"""
import numpy as np
from numpy.polynomial import legendre

from .lattice import lattice


def _volume_radius(dim, R, n, a):
    """R_n keeping the deformed drop's volume equal to the round one's."""
    th = np.linspace(0.0, np.pi, 4001)
    if dim == 2:
        shape = 1 + a * np.cos(n * th) if n else np.ones_like(th)
        # area = 1/2 int_0^{2pi} r^2 = int_0^pi r^2 (symmetric in theta)
        ratio = np.trapezoid(shape ** 2, th) / np.pi
        return R / np.sqrt(ratio)
    pn = legendre.legval(np.cos(th), [0] * n + [1]) if n else np.ones_like(th)
    shape = 1 + a * pn
    # volume = 2 pi / 3 int_0^pi r^3 sin(theta)
    ratio = np.trapezoid(shape ** 3 * np.sin(th), th) / 2.0
    return R / ratio ** (1.0 / 3.0)


def liquid_mask(x, dim, L, R, mode=0, amplitude=0.0):
    c = 0.5 * L
    rel = x - c
    r = np.sqrt((rel ** 2).sum(axis=1))
    if mode == 0 or amplitude == 0.0:
        return r <= R
    Rn = _volume_radius(dim, R, mode, amplitude)
    if dim == 2:
        th = np.arctan2(rel[:, 0], rel[:, 1])
        bound = Rn * (1 + amplitude * np.cos(mode * th))
    else:
        cos_th = np.where(r > 0, rel[:, 0] / np.maximum(r, 1e-300), 1.0)
        bound = Rn * (1 + amplitude * legendre.legval(cos_th, [0] * mode + [1]))
    return r <= bound


def build(case, x_lo, x_hi):
    d = case.derived
    p = case.params
    x, ids = lattice(case.dim, d.n_side, d.dr, x_lo, x_hi)
    liquid = liquid_mask(x, case.dim, d.L, p["radius"], p["mode"], p["amplitude"])
    v = np.zeros_like(x)
    if p["velocity"] is not None:
        v[liquid] = np.asarray(p["velocity"], float)
    return {"x": x, "v": v, "phase": liquid.astype(np.int8), "id": ids}
