"""Post-processing: colour grid, break-up detector, droplet finder."""
import os

import numpy as np
import pytest

from parsph.case import build_case
from parsph.post import breakup, droplets, grid
from parsph.scenes import build_particles


def _colour(case):
    p = build_particles(case)
    d = case.derived
    vol = np.full(len(p["x"]), 1.0 / d.theta0)          # lattice volume 1/theta
    return grid.colour_grid(p["x"], p["phase"].astype(float), vol, case.dim, d.L, d.dr, d.h), d


def _crossing(profile, coords, level=0.5):
    k = np.flatnonzero((profile[:-1] - level) * (profile[1:] - level) <= 0)[0]
    return coords[k] + (coords[k + 1] - coords[k]) * (profile[k] - level) / (profile[k] - profile[k + 1])


def test_grid_colour_puts_the_strip_interface_within_half_dr():
    case = build_case({"scene": "rayleigh_plateau", "dim": 2, "resolution": {"L_over_h": 64}})
    c, d = _colour(case)
    y = grid.grid_axes(c.shape[1], d.dr)
    upper = [_crossing(c[i, c.shape[1] // 2:], y[c.shape[1] // 2:]) for i in range(0, c.shape[0], 7)]
    assert np.abs(np.array(upper) - 0.5 - 0.1).max() < d.dr / 2
    assert c.max() == pytest.approx(1.0, abs=2e-3) and c.min() == 0.0


def test_grid_colour_puts_the_circle_interface_within_half_dr():
    case = build_case({"scene": "drop", "dim": 2, "resolution": {"L_over_h": 64},
                       "drop": {"radius": 0.2}})
    c, d = _colour(case)
    for ang in np.linspace(0, np.pi / 2, 7):
        r = np.linspace(0.1, 0.3, 401)
        from scipy.ndimage import map_coordinates
        xs, ys = 0.5 + r * np.cos(ang), 0.5 + r * np.sin(ang)
        prof = map_coordinates(c, [xs / d.dr - 0.5, ys / d.dr - 0.5], order=1)
        assert abs(_crossing(prof, r) - 0.2) < d.dr / 2


def _column(n, L, radius_of_x, delta):
    dr = L / n
    ax = (np.arange(n) + 0.5) * dr
    X, Y = np.meshgrid(ax, ax, indexing="ij")
    R = radius_of_x(ax)[:, None]
    return 0.5 * (1 - np.tanh((np.abs(Y - 0.5 * L) - R) / delta))


def test_breakup_detector_finds_a_known_pinch_time():
    """A 2D column pinched at x = 0 to zero width at t+ = 1.234 (synthetic snapshots)."""
    L, n, r0, tb = 1.0, 128, 0.1, 1.234
    dr = L / n
    times = np.arange(0.0, 2.0, 0.05)
    axis = []
    for t in times:
        rmin = r0 * (1 - t / tb)             # the neck's half-width, zero at tb
        def radius(x, rmin=rmin):
            dist = np.minimum(x, L - x)
            return r0 - (r0 - rmin) * np.exp(-(dist / 0.15) ** 2)
        c = _column(n, L, radius, dr)
        axis.append(breakup.axis_colour_min(c))
    found = breakup.first_crossing(times, np.array(axis), 0.5)
    assert found == pytest.approx(tb, abs=0.05)            # within one snapshot spacing
    assert breakup.first_crossing(times, np.ones_like(times), 0.5) is None


def test_ligament_criterion_3d_finds_005_r0():
    r0 = 0.1
    times = np.linspace(0, 3, 31)
    radius = np.maximum(r0 * (1 - times / 2.2), 0.0)     # reaches 0.05 r0 at 2.2 * 0.95
    assert breakup.first_crossing(times, radius, 0.05 * r0) == pytest.approx(2.2 * 0.95, abs=1e-9)


def test_thread_at_particle_scale_reads_the_stall_and_the_reconnection():
    # a thread thinning linearly to dr at t+ 3, growing back above dr at 3.5,
    # breaking (0.05) at 4.0 and spanning the box again at 4.5
    dr = 0.2
    times = np.round(np.arange(0, 5.01, 0.1), 10)
    radius = np.where(times <= 3.0, 1.0 - (1.0 - dr) * times / 3.0, 0.15)
    radius[np.isclose(times, 3.5)] = 0.25
    radius[times >= 4.0] = 0.0
    radius[times >= 4.5] = 0.2
    got = breakup.thread_at_particle_scale(times, radius, dr, 0.05, remainder=0.3, spacing=0.1)
    assert got["t_plus"] == pytest.approx(3.0, abs=1e-9)
    assert got["breakup_after_plus"] == pytest.approx(3.9 + 0.1 * (0.10 / 0.15) - 3.0, abs=1e-9)
    assert got["rethickened_plus"] == pytest.approx([3.5])
    assert got["reconnected_plus"] == pytest.approx([4.5])
    assert got["breakup_resolved"] is False
    # a clean pinch: no stall, no reconnection
    clean = np.maximum(1.0 - times / 4.0, 0.0)
    fast = breakup.thread_at_particle_scale(times, clean, dr, 0.05, remainder=0.5, spacing=0.1)
    assert fast["t_plus"] == pytest.approx(3.2) and fast["breakup_after_plus"] == pytest.approx(0.6)
    assert fast["rethickened_plus"] == [] and fast["reconnected_plus"] == []
    assert fast["breakup_resolved"] is True
    # the same pinch, slower than a continuum thread of radius dr would take
    slow = breakup.thread_at_particle_scale(times, clean, dr, 0.05, remainder=0.4, spacing=0.1)
    assert slow["breakup_resolved"] is False
    assert breakup.thread_at_particle_scale(times, clean, dr, 0.05)["breakup_resolved"] is None
    # a thread that reaches dr and stays there, unbroken, longer than a pinch takes
    stalled = np.maximum(1.0 - times / 4.0, 0.15)
    assert breakup.thread_at_particle_scale(times, stalled, dr, 0.05, remainder=0.5,
                                            spacing=0.1)["breakup_resolved"] is False
    assert breakup.thread_at_particle_scale(times[:36], stalled[:36], dr, 0.05, remainder=0.5,
                                            spacing=0.1)["breakup_resolved"] is None


def test_pinch_remainder_follows_the_similarity_laws():
    # inviscid (DHL 1998): h = 0.717 r0 (tau / t_c)^(2/3), so h = 0.717 r0 after tau = t_c
    assert breakup.pinch_remainder(0.717, 0.0) == pytest.approx(1.0)
    assert breakup.pinch_remainder(0.717 / 8, 0.0) == pytest.approx(1.0 / 8 ** 1.5)
    # viscous (Eggers 1993): tau / t_c = Oh (h / r0) / 0.0304, the slower one is taken
    assert breakup.pinch_remainder(0.2, 1.0) == pytest.approx(0.2 / 0.0304)
    assert breakup.pinch_remainder(0.2, 0.0657) == pytest.approx(max((0.2 / 0.717) ** 1.5,
                                                                     0.0657 * 0.2 / 0.0304))


def test_droplets_straddling_the_periodic_boundary():
    n, L = 100, 1.0
    dr = L / n
    ax = (np.arange(n) + 0.5) * dr
    X, Y, Z = np.meshgrid(ax, ax, ax, indexing="ij")
    c = np.zeros((n, n, n))
    spheres = [((0.02, 0.5, 0.97), 0.15), ((0.5, 0.45, 0.5), 0.08)]
    for (cx, cy, cz), R in spheres:
        d = [np.minimum(np.abs(A - a), L - np.abs(A - a)) for A, a in ((X, cx), (Y, cy), (Z, cz))]
        r = np.sqrt(sum(q * q for q in d))
        c = np.maximum(c, 0.5 * (1 - np.tanh((r - R) / dr)))
    found = droplets.find_droplets(c, dr, L, r0=0.1)
    assert len(found) == 2
    assert found[0]["role"] == "main" and found[1]["role"] == "satellite"
    for drop, ((cx, cy, cz), R) in zip(found, spheres):
        assert drop["volume"] == pytest.approx(4 / 3 * np.pi * R ** 3, rel=0.02)
        got = np.array(drop["centroid"])
        want = np.array([cx, cy, cz])
        assert np.abs((got - want + 0.5) % 1.0 - 0.5).max() < dr


def test_isosurface_area_of_a_sphere_also_across_the_periodic_corner():
    """Marching tetrahedra: a sphere's c = 0.5 surface has area 4 pi R^2 within 1 %."""
    import math

    from parsph.post.isosurface import surface_area, triangles

    n, R = 40, 0.23
    dr = 1.0 / n
    g = (np.arange(n) + 0.5) * dr
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    for centre in (0.5, 0.0):           # 0.0: the sphere straddles all six faces
        d = [((q - centre + 0.5) % 1.0) - 0.5 for q in (X, Y, Z)]
        r = np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        c = 0.5 * (1 - np.tanh((r - R) / (1.5 * dr)))
        area = surface_area(triangles(c, dr))
        assert abs(area / (4 * math.pi * R * R) - 1) < 0.01


def test_axis_criterion_reads_the_neck_not_gas_trapped_in_the_bulge():
    """A gas bubble on the axis inside the bulge is not a break-up; a pinched neck is."""
    n = 128
    g = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(g, g, indexing="ij")
    half = 0.1 + 0.05 * np.cos(2 * np.pi * (X - 0.5))          # bulge at x = 0.5, neck at 0
    c = (np.abs(Y - 0.5) < half).astype(float)
    c[(X - 0.5) ** 2 + (Y - 0.5) ** 2 < 0.02 ** 2] = 0.0       # trapped gas in the bulge
    assert breakup.axis_colour_min(c) == 0.0                   # the literal criterion fires
    assert breakup.neck_axis_colour(c) == 1.0                  # the neck is intact
    pinched = c.copy()
    pinched[np.abs(X - g[0]) < 1e-9] = 0.0                      # cut the neck at x = 0
    assert breakup.neck_axis_colour(pinched) == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_subcell_ligament_radius_of_a_known_thread(dim):
    """A thread of radius a (a smooth step of width dr in c), thinnest at the neck,
    read to a tenth of a cell; the cell-count radius is off by up to half a cell."""
    n, L = 40, 1.0
    dr = L / n
    x = (np.arange(n) + 0.5) * dr
    y = x - 0.5
    a_neck = 0.037                       # 1.48 cells: not a whole number of cells
    a = a_neck + 0.05 * (1 - np.cos(2 * np.pi * x))
    if dim == 2:
        r = np.abs(y)[None, :]
        aa = a[:, None]
    else:
        r = np.hypot(y[None, :, None], y[None, None, :])
        aa = a[:, None, None]
    c = 0.5 * (1 - np.tanh((r - aa) / dr))
    got = breakup.ligament_radius_subcell(c, dr)
    assert got == pytest.approx(a_neck, abs=0.1 * dr)
    # a thread whose axis colour is below 0.5 reads as broken
    assert breakup.ligament_radius_subcell(0.4 * c, dr) == 0.0


def test_subcell_ligament_radius_of_a_thread_off_the_axis():
    """A 3D thread of radius a whose core is 0.6 r0 off the box axis at the neck
    (it bends there, as a beading thread does): read about its own core, to a
    tenth of a cell, though the colour on the box axis is below 0.5 there."""
    n, L = 48, 1.0                                   # r0 = 0.1
    dr = L / n
    x = (np.arange(n) + 0.5) * dr
    y = x - 0.5
    a_neck = 0.039
    a = a_neck + 0.05 * (1 - np.cos(2 * np.pi * x))
    shift = 0.06 * np.cos(np.pi * x) ** 2           # 0.6 r0 at the neck, 0 mid-way
    r = np.hypot(y[None, :, None] - shift[:, None, None], y[None, None, :])
    c = 0.5 * (1 - np.tanh((r - a[:, None, None]) / dr))
    centre = n // 2
    assert c[0, centre, centre] < 0.5 < c[0].max()  # the box axis misses the thread at the neck
    got = breakup.ligament_radius_subcell(c, dr)
    assert got == pytest.approx(a_neck, abs=0.1 * dr)


def test_close_fraction_counts_clumped_pairs_also_across_the_periodic_face():
    from parsph.post.clumping import close_fraction
    L, n = 1.0, 10
    dr = L / n
    g = (np.arange(n) + 0.5) * dr
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    assert close_fraction(x, L, dr) == (0.0, pytest.approx(1.0))
    # strained by 0.5 along x, stretched by 2 along y: still no clump (the nearest is 0.5 dr)
    gx, gy = (np.arange(2 * n) + 0.5) * dr / 2, (np.arange(n // 2) + 0.5) * dr * 2
    strained = np.stack(np.meshgrid(gx, gy, indexing="ij"), axis=-1).reshape(-1, 2)
    assert close_fraction(strained, L, dr)[0] == 0.0
    # one particle moved to 0.1 dr from its neighbour, and a pair across the face x = 0
    y = x.copy()
    y[1] = y[0] + [0.1 * dr, 0.0]
    y[5] = [0.01 * dr, 0.55 * dr]
    y[-1] = [L - 0.02 * dr, 0.55 * dr]
    frac, closest = close_fraction(y, L, dr)
    assert frac == pytest.approx(4 / len(y)) and closest == pytest.approx(0.03)


def _script(name):
    """A module of scripts/, imported as when run (it may import its siblings)."""
    import importlib
    import sys
    scripts = os.path.join(os.path.dirname(__file__), "..", "..", "scripts")
    sys.path.insert(0, scripts)
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(scripts)


def test_density_error_sources_measures_the_distance_across_the_periodic_face():
    """scripts/density_error_sources.py's distance to the other phase: the
    minimum image (a particle beside the face is near one across it), and the
    same as a brute-force search over the 27 images, in chunks."""
    nearest = _script("density_error_sources")._nearest
    rng = np.random.default_rng(3)
    a, b = rng.random((40, 3)), rng.random((5000, 3))
    shifts = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)], float)
    ref = np.sqrt(((a[:, None, None, :] - b[None, None, :, :] - shifts[None, :, None, :]) ** 2)
                  .sum(-1)).min(axis=(1, 2))
    assert np.allclose(nearest(a, b, 1.0), ref, rtol=0, atol=1e-14)
    assert nearest(np.array([[0.01, 0.5, 0.5]]), np.array([[0.98, 0.5, 0.5]]), 1.0)[0] == \
        pytest.approx(0.03)


def test_density_error_sources_radial_velocity_is_about_the_x_axis():
    """The column's axis is x in 2D and 3D (scenes/rayleigh_plateau): a particle
    above the axis moving in +y moves outward, one moving along x not at all."""
    radial = _script("density_error_sources")._radial_velocity
    x3 = np.array([[0.1, 0.5, 0.8], [0.9, 0.2, 0.5], [0.3, 0.5, 0.5]])
    v3 = np.array([[5.0, 0.0, 2.0], [0.0, 3.0, 0.0], [1.0, 1.0, 1.0]])
    assert radial(x3, v3, 1.0) == pytest.approx([2.0, -3.0, 0.0], abs=1e-15)
    x2, v2 = np.array([[0.7, 0.6], [0.2, 0.4]]), np.array([[4.0, -1.0], [0.0, -2.0]])
    assert radial(x2, v2, 1.0) == pytest.approx([-1.0, 2.0], abs=1e-15)


def test_particle_noise_tells_a_checkerboard_from_a_smooth_field():
    """scripts/particle_noise.py: a density checkerboard on a lattice is all
    particle-scale and anti-correlated with its neighbours; a long-wave field is
    all smooth."""
    split = _script("particle_noise").split
    n = 64
    dr = 1.0 / n
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x = np.column_stack([(i.ravel() + 0.5) * dr, (j.ravel() + 0.5) * dr])
    v = np.zeros_like(x)
    board = 1.0 + 1e-3 * np.where((i + j).ravel() % 2 == 0, 1.0, -1.0)
    e, smooth, dev, _, corr = split(x, board, v, dr, radius=4.0)
    assert abs(e).max() == pytest.approx(1e-3)
    assert smooth.std() < 0.05 * dev.std() and corr < -0.9
    wave = 1.0 + 1e-3 * np.sin(2 * np.pi * x[:, 0])
    e, smooth, dev, _, corr = split(x, wave, v, dr, radius=4.0)
    assert dev.std() < 0.05 * smooth.std()


def test_phase_mixing_counts_gas_inside_the_liquid_per_liquid_particle():
    """parsph.post.mixing: a gas particle with smoothed colour > 0.5 is inside the
    liquid; the run's figure is the largest count over the liquid particles."""
    from parsph.post.mixing import mixed_counts, phase_mixing
    phase = np.array([1, 1, 1, 1, 0, 0, 0, 0])
    color = np.array([1.0, 0.9, 0.6, 0.4, 0.0, 0.2, 0.5, 0.7])
    # gas at 0.7 is inside (0.5 exactly is not), liquid at 0.4 is outside
    assert mixed_counts(phase, color) == (1, 1, 4)
    clean = np.where(phase == 1, 1.0, 0.0)
    snaps = {"a": (0.0, clean), "b": (0.5, color), "c": (1.0, np.where(phase == 1, 0.8, 0.9))}

    def read(path, names):
        t, c = snaps[path]
        return {"phase": phase, "color": c}, {"t_plus": t}

    mix = phase_mixing(["a", "b", "c"], read)
    assert mix["history"]["gas_in_liquid"] == [0, 1, 4]
    assert mix["history"]["liquid_in_gas"] == [0, 1, 0]
    assert mix["max_gas_in_liquid_fraction"] == pytest.approx(1.0)
    assert mix["at_t_plus"] == 1.0 and mix["first_t_plus"] == 0.5

    def no_colour(path, names):
        raise KeyError("color")

    assert phase_mixing(["a"], no_colour) is None


def test_a_break_up_over_gas_inside_the_liquid_is_flagged():
    """The gas share at the snapshot before a colour break (mixing.fraction_before)
    and the column's headline warning above GAS_IN_LIQUID_LIMIT, silent below."""
    from parsph.post.mixing import GAS_IN_LIQUID_LIMIT, fraction_before
    from parsph.scenes.rayleigh_plateau.post import headline

    hist = {"t_plus": [0.0, 1.0, 2.0, 3.0], "gas_in_liquid": [0, 8, 40, 300], "n_liquid": [4000] * 4}
    assert fraction_before(hist, 2.5) == pytest.approx(0.01)      # t+ 2.0, not 3.0
    assert fraction_before(hist, 2.0) == pytest.approx(0.002)     # strictly before
    assert fraction_before(hist, 0.0) is None and fraction_before(hist, None) is None
    base = {"breakup_time_plus": 3.158, "breakup_time_resolution_plus": 0.2,
            "breakup_reading": "kernel_scale", "breakup_thread_radius_over_h": 0.77}
    quiet = headline(dict(base, breakup_gas_in_liquid_fraction=GAS_IN_LIQUID_LIMIT))
    assert not any("gas inside the liquid" in line for line in quiet)
    loud = headline(dict(base, breakup_gas_in_liquid_fraction=0.058))
    assert loud[1].startswith("warning: one snapshot before the break-up 5.8 % of the liquid's")


def test_headline_says_what_post_found(tmp_path):
    """post's terminal report: the run, the density errors against the target and a
    validation scene's analytic comparison, from summary.json's own numbers."""
    from parsph.case import build_case
    from parsph.post.headline import lines

    case = build_case({"scene": "taylor_green", "dim": 2, "resolution": {"L_over_h": 16}})
    summary = {"n_particles": 1024, "steps": 120, "t_end_plus": 0.3, "n_ranks": 2, "wall_seconds": 12.4,
               "particle_steps_per_second": 1.0e4, "status": "completed",
               "max_density_error_liquid": 0.0042, "max_density_error_gas": None,
               "density_error_target": 0.01, "within_target": True,
               "analytic": {"quantity": "kinetic-energy decay rate", "measured": 1.017,
                            "exact": 1.0, "error": 0.017}}
    out = lines(str(tmp_path), case, summary)
    assert out[0] == ("taylor_green 2D, L/h 16, 1024 particles; 120 steps to t+ 0.300 on 2 rank(s) "
                      "in 12 s (1e+04 particle-steps/s)")
    assert "density error over the run: liquid 0.42 %: within the 1 % target" in out
    assert "kinetic-energy decay rate: 1.017 against 1 (analytic), error 1.70 %" in out
    summary.update(max_density_error_liquid=0.013, within_target=False)
    over = lines(str(tmp_path), case, summary)
    assert "density error over the run: liquid 1.30 %: OVER the 1 % target" in over
