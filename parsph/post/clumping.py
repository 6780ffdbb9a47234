"""Particle clumping: pairs of particles of one phase much closer than the lattice spacing.

The Wendland kernel's gradient vanishes at zero distance, so the pressure
term of eq. 2.9 pushes two particles apart less the closer they are: a pair
pressed together by a force that does not act between them (the interface
term of eq. 2.20 pushes a phase's edge rows inwards, onto the next row) stays
together. A clumped pair counts as one particle for the resolution and for
the colour field. The fraction of a phase's particles whose nearest particle
of the same phase is within ``threshold`` dr is what :func:`close_fraction`
measures; the lattice start has none, and a uniformly strained lattice has
none until it is strained by a factor 1 / threshold.
"""
import numpy as np
from scipy.spatial import cKDTree

THRESHOLD = 0.2     # of dr: well below a strained lattice's spacing, a clump


def close_fraction(x, length, dr, threshold=THRESHOLD):
    """Fraction of the particles ``x`` (one phase, in a periodic box of side
    ``length``) whose nearest other particle is closer than ``threshold * dr``,
    and that nearest distance's minimum over them (in dr; inf below two particles)."""
    if len(x) < 2:
        return 0.0, float("inf")
    folded = np.mod(x, length)
    folded[folded >= length] = 0.0           # np.mod of a tiny negative can give length
    dist, _ = cKDTree(folded, boxsize=length).query(folded, k=2)
    nearest = dist[:, 1] / dr
    return float(np.mean(nearest < threshold)), float(nearest.min())


def clumping_history(snaps, length, dr, phase=1, read=None):
    """``{t_plus, fraction, closest_over_dr}`` over the snapshots for one phase
    (default the liquid); ``read(path, names)`` reads a snapshot's rows
    (default: all rows, :func:`parsph.io.snapshot.read_snapshot_rows`)."""
    if read is None:
        from ..io.snapshot import read_snapshot_rows
        read = read_snapshot_rows
    t, frac, closest = [], [], []
    for path in snaps:
        f, a = read(path, ["x", "phase"])
        fr, cl = close_fraction(f["x"][f["phase"] == phase], length, dr)
        t.append(float(a["t_plus"]))
        frac.append(fr)
        closest.append(cl)
    return {"t_plus": t, "fraction": frac, "closest_over_dr": closest, "threshold_over_dr": THRESHOLD}
