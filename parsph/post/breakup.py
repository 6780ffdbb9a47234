"""Break-up time and disturbance growth from colour grids of successive snapshots.

* 2D (paper section 3.2): break-up is the first time the colour drops to 0.5
  on the symmetry line of the column (y = L/2), read at the neck: the x-slices
  where the liquid (c >= 0.5) is thinnest. In a clean run the axis minimum is
  at the neck anyway; reading it there ignores gas trapped inside the bulge,
  which dips the axis colour where the liquid is thickest (seen at L/h = 128,
  epsilon = 0: a false break-up at t+ 0.68, with the neck still 0.2 r0 wide).
  The literal "anywhere on the axis" time is reported beside it.
* 3D: DS2005's definition, the first time the thinnest ligament's radius
  (equivalent radius of the c >= 0.5 area of the thinnest x-slice) reaches
  0.05 r0, and separately the first time c on the axis drops below 0.5.
* 3D, below the particle scale: the time the ligament reaches one particle
  spacing, and whether the pinch after it is resolved (it follows as fast as
  a continuum thread of that radius would pinch, with no stall and no
  reconnection): :func:`thread_at_particle_scale`.
* Disturbance growth, eq. 3.6: (r_max(t) - r0) / r0 with r_max the largest
  distance from the axis of a cell with c >= 0.5.

Between two snapshots the crossing time is interpolated linearly in the
measured quantity; the resolution of the estimate is the snapshot spacing,
reported with it.
"""
import numpy as np


def axis_line(c):
    """Colour along the column's axis (y = L/2 (, z = L/2)): the mean of the
    nodes beside it, one value per x-slice."""
    n = c.shape[1]
    lo, hi = n // 2 - 1, n // 2          # the two rows of nodes beside the axis
    if c.ndim == 2:
        return 0.5 * (c[:, lo] + c[:, hi])
    return 0.25 * (c[:, lo, lo] + c[:, lo, hi] + c[:, hi, lo] + c[:, hi, hi])


def axis_colour_min(c):
    """Smallest colour on the column's axis of a grid."""
    return float(axis_line(c).min())


def neck_axis_colour(c, threshold=0.5):
    """Smallest axis colour over the x-slices with the least liquid (c >= threshold)."""
    area = (c >= threshold).reshape(c.shape[0], -1).sum(axis=1)
    return float(axis_line(c)[area == area.min()].min())


def ligament_radius(c, dr, threshold=0.5):
    """Thinnest slice: the half-width (2D) or equivalent radius (3D) of c >= 0.5."""
    inside = c >= threshold
    area = inside.reshape(inside.shape[0], -1).sum(axis=1) * dr ** (c.ndim - 1)
    size = area / 2.0 if c.ndim == 2 else np.sqrt(area / np.pi)
    return float(size.min())


def _slice_centre(g, threshold):
    """Where the rays of a 3D slice start, in node coordinates: the (c - threshold)-
    weighted centroid of the slice's c >= threshold nodes (the thread's own core,
    which need not be on the box axis once the thread bends or beads), or the
    slice's largest colour where the centroid falls outside the region; None when
    no node reaches the threshold. Offsets are taken from the box centre, where
    the column lies, so the region does not straddle the periodic faces."""
    from scipy.ndimage import map_coordinates

    if g.max() < threshold:
        return None
    n = g.shape[0]
    centre = n / 2 - 0.5
    w = np.where(g >= threshold, g - threshold, 0.0)
    ax = np.arange(n) - centre
    total = w.sum()
    if total > 0:
        cy, cz = centre + (w.sum(axis=1) * ax).sum() / total, centre + (w.sum(axis=0) * ax).sum() / total
        if map_coordinates(g, [[cy], [cz]], order=1, mode="grid-wrap")[0] >= threshold:
            return cy, cz
    i, j = np.unravel_index(np.argmax(g), g.shape)
    return float(i), float(j)


def ligament_radius_subcell(c, dr, threshold=0.5, n_angles=32, samples_per_cell=8):
    """Thinnest slice's radius of the c = threshold contour at sub-cell precision.

    In each x-slice the colour is interpolated (bilinear, periodic) along rays
    from a centre inside the contour (2 in 2D: +-y from the axis; ``n_angles`` in
    3D from the thread's own core, :func:`_slice_centre`) at
    ``samples_per_cell`` points per cell, and the first crossing of
    ``threshold`` on each ray is interpolated linearly; the slice's radius is the
    half-width (2D) or sqrt(mean r^2) (3D), which is sqrt(area / pi) of the
    contour for any centre it is star-shaped about. A 2D slice whose axis is
    below the threshold, or a 3D slice with no node at or above it, has radius
    0. Precision: about dr / ``samples_per_cell`` plus the bilinear
    interpolation error of the grid, far finer than the cell-count radius of
    :func:`ligament_radius`; but the colour is a kernel average, so a ligament
    thinner than about h has c < 0.5 everywhere and reads as broken whatever
    the grid.
    """
    from scipy.ndimage import map_coordinates

    n = c.shape[1]
    axis = n / 2 - 0.5                           # the box axis in node coordinates
    step = 1.0 / samples_per_cell
    s = np.arange(0.0, n / 2, step)              # distance along the ray, in cells
    angles = np.array([0.0, np.pi]) if c.ndim == 2 else np.linspace(0, 2 * np.pi, n_angles, endpoint=False)
    best = np.inf
    for i in range(c.shape[0]):
        if c.ndim == 2:
            start = (axis, None)
        else:
            start = _slice_centre(c[i], threshold)
            if start is None:
                return 0.0
        radii = []
        for th in angles:
            yy = start[0] + s * np.cos(th)
            if c.ndim == 2:
                vals = map_coordinates(c[i], [yy], order=1, mode="grid-wrap")
            else:
                zz = start[1] + s * np.sin(th)
                vals = map_coordinates(c[i], [yy, zz], order=1, mode="grid-wrap")
            below = np.nonzero(vals < threshold)[0]
            if len(below) == 0:
                r = s[-1]
            elif below[0] == 0:
                r = 0.0
            else:
                k = below[0]
                r = s[k - 1] + step * (vals[k - 1] - threshold) / (vals[k - 1] - vals[k])
            radii.append(r * dr)
        radii = np.asarray(radii)
        if c.ndim == 2:
            size = 0.0 if np.any(radii == 0.0) else radii.mean()
        else:
            size = np.sqrt((radii ** 2).mean())
        best = min(best, size)
    return float(best)


def r_max(c, dr, L, threshold=0.5):
    """Largest distance from the axis of a node with c >= threshold."""
    n = c.shape[1]
    y = (np.arange(n) + 0.5) * dr - 0.5 * L
    inside = c >= threshold
    if c.ndim == 2:
        r = np.abs(y)[None, :]
    else:
        r = np.sqrt(y[None, :, None] ** 2 + y[None, None, :] ** 2)
    r = np.broadcast_to(r, c.shape)
    return float(r[inside].max() + 0.5 * dr) if inside.any() else 0.0


def first_crossing(times, values, level):
    """First time ``values`` falls to ``level``, linearly interpolated; None if never."""
    for k in range(len(values)):
        if values[k] <= level:
            if k == 0:
                return float(times[0])
            t0, t1, v0, v1 = times[k - 1], times[k], values[k - 1], values[k]
            return float(t0 + (t1 - t0) * (v0 - level) / (v0 - v1))
    return None


# a thread thinner than this many h is narrower than the kernel's support: its
# c = 0.5 surface can vanish while particles still cross the neck
RESOLVED_THREAD_OVER_H = 1.5


def thread_before_break(times, radius, t_break, h):
    """The colour break's reading: the thread's radius at the last snapshot
    before the break (``radius`` at sub-cell precision), in units of h, and
    'resolved' where it is at least :data:`RESOLVED_THREAD_OVER_H` (the thread
    went from kernel-resolved to broken within one snapshot spacing), else
    'kernel_scale' (the colour broke a thread about one h thick, not a
    continuum pinch). (None, None) without a break or before the first snapshot."""
    if t_break is None:
        return None, None
    before = [k for k in range(len(times)) if times[k] < t_break]
    if not before:
        return None, None
    r = float(radius[before[-1]]) / h
    return r, ("resolved" if r >= RESOLVED_THREAD_OVER_H else "kernel_scale")


def particles_pinch(times, neck):
    """First logged time with no liquid particle across the neck (``neck`` = 0,
    stats.csv's ``neck_over_r0``); None while the particles still connect."""
    for t, v in zip(times, neck):
        if v <= 0.0:
            return float(t)
    return None


def pinch_remainder(radius_over_r0, ohnesorge):
    """Time (t+) a continuum thread of radius ``radius_over_r0`` needs to pinch.

    The slower of the two similarity laws of capillary pinch-off: inviscid,
    h_min = 0.717 (sigma / rho)^(1/3) tau^(2/3) (Day, Hinch & Lister 1998,
    Phys. Rev. Lett. 80, 704), and viscous, h_min = 0.0304 sigma tau / mu
    (Eggers 1993, Phys. Rev. Lett. 71, 3458). In t+ = t / t_c with
    t_c = sqrt(rho r0^3 / sigma) they read tau = (h / 0.717 r0)^(3/2) and
    tau = Oh (h / r0) / 0.0304, Oh = mu / sqrt(rho sigma r0).
    """
    inviscid = (radius_over_r0 / 0.717) ** 1.5
    viscous = ohnesorge * radius_over_r0 / 0.0304
    return float(max(inviscid, viscous))


def thread_at_particle_scale(times, radius, particle_scale, criterion, remainder=None, spacing=0.0):
    """When the thinnest ligament reaches the particle spacing, and what it does
    below it.

    A thread of radius ``particle_scale`` (the lattice spacing dr) is a chain
    a few particles across, thinner than the kernel's support: the colour no
    longer resolves its shape, nor the CSF its curvature, and what happens
    next is set by the motion of those few particles rather than by the
    capillary flow. The time it reaches that scale is a resolved quantity;
    the pinch after it is resolved only if it follows as fast as a continuum
    thread of that radius would pinch (``remainder``, :func:`pinch_remainder`)
    and the thread neither grows back above the particle scale nor spans the
    box again after the break-up.

    Parameters
    ----------
    times, radius : array_like
        Snapshot times and the ligament radius at each (the radius in the
        units of the next two arguments).
    particle_scale : float
        The particle spacing dr.
    criterion : float
        The break-up radius (DS2005: 0.05 r0).
    remainder : float, optional
        The continuum time from ``particle_scale`` to the pinch (t+).
    spacing : float
        The snapshot spacing: the crossing times' resolution.

    Returns
    -------
    dict
        ``t_plus``: the first time the radius falls to ``particle_scale``
        (None if never); ``breakup_after_plus``: the time from then to the first
        fall to ``criterion`` (None without break-up); ``rethickened_plus``: the
        times between the two at which the radius grew back above
        ``particle_scale`` (a thread that stalled instead of pinching);
        ``reconnected_plus``: the times after the break-up at which a ligament
        wider than ``criterion`` spans the box again; ``continuum_remainder_plus``:
        ``remainder``; ``breakup_resolved``: the break-up followed within
        ``remainder + spacing`` with neither; False too for a thread unbroken
        at the particle scale for longer than that; None where it cannot
        tell yet or without ``remainder``.
    """
    times = np.asarray(times, float)
    radius = np.asarray(radius, float)
    t_ps = first_crossing(times, radius, particle_scale)
    t_b = first_crossing(times, radius, criterion)
    rethick, reconnect = [], []
    if t_ps is not None:
        k = int(np.argmax(radius <= particle_scale))      # the first sample at or below
        below = True
        for j in range(k, len(times)):
            if radius[j] <= criterion:
                break
            if below and radius[j] > particle_scale:
                rethick.append(float(times[j]))
            below = radius[j] <= particle_scale
    if t_b is not None:
        k = int(np.argmax(radius <= criterion))
        broken = True
        for j in range(k, len(times)):
            if broken and radius[j] > criterion:
                reconnect.append(float(times[j]))
            broken = radius[j] <= criterion
    after = (t_b - t_ps) if (t_b is not None and t_ps is not None) else None
    resolved = None
    if after is not None and remainder is not None:
        resolved = bool(after <= remainder + spacing and not rethick and not reconnect)
    elif t_ps is not None and remainder is not None and times[-1] - t_ps > remainder + spacing:
        resolved = False        # at the particle scale for longer than a pinch takes, unbroken
    return {"t_plus": t_ps, "breakup_after_plus": after,
            "rethickened_plus": rethick, "reconnected_plus": reconnect,
            "continuum_remainder_plus": remainder, "breakup_resolved": resolved}
