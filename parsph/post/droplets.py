"""Droplets: connected regions of c >= 0.5 on the periodic grid.

Components are labelled with ``scipy.ndimage.label`` (face connectivity) and
then merged across the periodic faces with a union-find, so a drop that
straddles the boundary is one drop. Volume = cells x dr^D; the equivalent
radius is that of a circle (2D) or sphere (3D) of the same volume; the
centroid is the periodic (circular) mean. The largest is the main drop, the
others satellites.
"""
import numpy as np
from scipy import ndimage


def _find(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


def label_periodic(mask):
    """Labels of the face-connected components of ``mask`` on a periodic grid (0 = none)."""
    lab, n = ndimage.label(mask)
    parent = np.arange(n + 1)
    for ax in range(mask.ndim):
        first = np.take(lab, 0, axis=ax)
        last = np.take(lab, -1, axis=ax)
        both = (first > 0) & (last > 0)
        for a, b in zip(first[both], last[both]):
            ra, rb = _find(parent, a), _find(parent, b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([_find(parent, i) for i in range(n + 1)])
    uniq = np.unique(roots[1:]) if n else np.array([], int)
    remap = np.zeros(n + 1, int)
    for new, r in enumerate(uniq, start=1):
        remap[roots == r] = new
    remap[0] = 0
    return remap[lab], len(uniq)


def find_droplets(c, dr, L, r0=None, threshold=0.5):
    """List of droplets, largest first: volume, radius (and over r0), centroid, role."""
    dim = c.ndim
    lab, n = label_periodic(c >= threshold)
    out = []
    n_grid = c.shape[0]
    coords = (np.arange(n_grid) + 0.5) * dr
    for k in range(1, n + 1):
        idx = np.nonzero(lab == k)
        cells = len(idx[0])
        vol = cells * dr ** dim
        radius = np.sqrt(vol / np.pi) if dim == 2 else (3 * vol / (4 * np.pi)) ** (1 / 3)
        centroid = []
        for ax in range(dim):
            ang = 2 * np.pi * coords[idx[ax]] / L
            mean = np.arctan2(np.sin(ang).mean(), np.cos(ang).mean())
            centroid.append(float((mean % (2 * np.pi)) * L / (2 * np.pi)))
        d = {"volume": float(vol), "radius": float(radius), "centroid": centroid}
        if r0:
            d["radius_over_r0"] = float(radius / r0)
        out.append(d)
    out.sort(key=lambda d: -d["volume"])
    for i, d in enumerate(out):
        d["role"] = "main" if i == 0 else "satellite"
    return out
