"""The c = 0.5 isosurface of a 3D colour grid, and a PNG rendering of it.

Marching tetrahedra: each grid cube is split into the six tetrahedra of the
Kuhn triangulation (all sharing the cube's main diagonal), which matches
across neighbouring cubes, so the surface is closed where the field is. In a
tetrahedron with one (or three) corners inside, the surface is one triangle
on the three edges that cross the level; with two inside, a quadrilateral
(two triangles). Crossing points are interpolated linearly along the edges.
The grid is padded by one periodic layer, so surfaces that cross the box
faces close across them. Vectorised numpy, no dependency beyond matplotlib
for the rendering.
"""
import numpy as np

# corner b of a cube sits at offset (b & 1, (b >> 1) & 1, (b >> 2) & 1)
_CORNERS = np.array([[b & 1, (b >> 1) & 1, (b >> 2) & 1] for b in range(8)])
# the six monotone paths 0 -> 7 through the cube
_TETRA = np.array([[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7],
                   [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]])


def _crossing(p, v, i, j, level):
    """Points where the level crosses edge (i, j) of each tetrahedron (rows)."""
    rows = np.arange(len(p))
    vi, vj = v[rows, i], v[rows, j]
    s = ((level - vi) / (vj - vi))[:, None]
    return p[rows, i] + s * (p[rows, j] - p[rows, i])


def triangles(c, dr, level=0.5, periodic=True):
    """Triangles (m, 3, 3) of the ``level`` isosurface of grid ``c`` (node k at (k + 1/2) dr)."""
    if periodic:
        c = np.pad(c, ((0, 1), (0, 1), (0, 1)), mode="wrap")
    nx, ny, nz = (s - 1 for s in c.shape)
    # corner values of every cube, (nx, ny, nz, 8)
    corner_vals = np.stack([c[o[0]:o[0] + nx, o[1]:o[1] + ny, o[2]:o[2] + nz] for o in _CORNERS],
                           axis=-1)
    inside = corner_vals >= level
    some = inside.any(axis=-1) & ~inside.all(axis=-1)
    cubes = np.argwhere(some)
    if len(cubes) == 0:
        return np.empty((0, 3, 3))
    vals = corner_vals[some]                                         # (k, 8)
    pos = (cubes[:, None, :] + _CORNERS[None, :, :] + 0.5) * dr      # (k, 8, 3)
    v = vals[:, _TETRA].reshape(-1, 4)                               # (6k, 4)
    p = pos[:, _TETRA].reshape(-1, 4, 3)
    ins = v >= level
    count = ins.sum(axis=1)
    out = []
    for n_in in (1, 3):
        sel = count == n_in
        if not sel.any():
            continue
        pv, vv, iv = p[sel], v[sel], ins[sel]
        # the lone corner: the inside one (n_in = 1) or the outside one (n_in = 3)
        lone = np.argmax(iv if n_in == 1 else ~iv, axis=1)
        others = np.array([[k for k in range(4) if k != m] for m in range(4)])[lone]
        tri = np.stack([_crossing(pv, vv, lone, others[:, k], level) for k in range(3)], axis=1)
        out.append(tri)
    sel = count == 2
    if sel.any():
        pv, vv, iv = p[sel], v[sel], ins[sel]
        order = np.argsort(~iv, axis=1, kind="stable")               # inside corners first
        a, b, cc, d = (order[:, k] for k in range(4))
        q0 = _crossing(pv, vv, a, cc, level)
        q1 = _crossing(pv, vv, a, d, level)
        q2 = _crossing(pv, vv, b, d, level)
        q3 = _crossing(pv, vv, b, cc, level)
        out.append(np.stack([q0, q1, q2], axis=1))
        out.append(np.stack([q0, q2, q3], axis=1))
    return np.concatenate(out)


def surface_area(tri):
    """Total area of triangles (m, 3, 3)."""
    return float(0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                      axis=1).sum())


def render(ax, tri, L, title=None, elev=20, azim=-60, span=1.0):
    """Draw triangles on a matplotlib 3D axis, shaded by a fixed light.

    ``span`` < 1 shows only the central ``span`` L of y and z (the column's region).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if len(tri):
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-300
        light = np.array([0.4, -0.5, 0.77])
        shade = 0.35 + 0.65 * np.abs(n @ (light / np.linalg.norm(light)))
        colours = np.clip(shade[:, None] * np.array([0.16, 0.38, 0.72]), 0, 1)
        ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none"))
    lo, hi = 0.5 * L * (1 - span), 0.5 * L * (1 + span)
    ax.set(xlim=(0, L), ylim=(lo, hi), zlim=(lo, hi))
    ax.set_box_aspect((1, span, span))
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
