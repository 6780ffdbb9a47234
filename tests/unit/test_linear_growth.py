"""Linear Rayleigh-Plateau theory and its measurement (parsph/scenes/rayleigh_plateau/linear_growth.py)."""
import math

import numpy as np
import pytest

from parsph.scenes.rayleigh_plateau.linear_growth import (
    dispersion_rate,
    fit_growth,
    mode_amplitude,
    slice_radii,
)


def test_dispersion_limits():
    # Rayleigh (1878), inviscid: the fastest mode x = 0.697, w t_c = 0.3433
    xs = np.linspace(0.05, 0.99, 400)
    w = [dispersion_rate(x, 0.0) for x in xs]
    assert xs[int(np.argmax(w))] == pytest.approx(0.697, abs=0.005)
    assert max(w) == pytest.approx(0.3433, abs=2e-4)
    assert dispersion_rate(1.0, 0.0) == 0.0 and dispersion_rate(1.2, 0.1) == 0.0
    # Weber (1931), long waves: w^2 + 3 Oh x^2 w = x^2 (1 - x^2) / 2
    x, oh = 0.05, 0.5
    b, rhs = 3 * oh * x * x, 0.5 * x * x * (1 - x * x)
    assert dispersion_rate(x, oh) == pytest.approx(0.5 * (-b + math.sqrt(b * b + 4 * rhs)), rel=2e-3)
    # the paper's column: k r0 = 0.628, Oh = sqrt(1.4) / 18, gas 1000 times lighter
    assert dispersion_rate(0.2 * math.pi, math.sqrt(1.4) / 18, 1000.0) == pytest.approx(0.3008, abs=2e-4)
    # a gas slows it (its inertia), by about rho_g / rho_l
    assert dispersion_rate(0.6, 0.0, 10.0) < dispersion_rate(0.6, 0.0)


def test_fit_recovers_a_known_growth_and_flags_a_linear_one():
    from parsph.scenes.rayleigh_plateau.linear_growth import fit_misfit
    t = np.linspace(0.6, 3.0, 13)
    w, c = fit_growth(t, 0.12 * np.sinh(0.3 * t))
    assert w == pytest.approx(0.3, rel=1e-4) and c == pytest.approx(0.12, rel=1e-4)
    assert fit_misfit(t, 0.12 * np.sinh(0.3 * t), w, c) < 1e-6
    # growth slower and slower (the suppressed column): no sinh fits it
    a = 0.02 + 0.04 * np.sqrt(t - 0.5)
    w, c = fit_growth(t, a)
    assert fit_misfit(t, a, w, c) > 0.01


def test_fit_with_the_viscous_root_recovers_the_theory_where_sinh_reads_it_low():
    """The linear solution from A(0) = 0 has the roots w and -(w + b) of the
    relation (b = 3 Oh x^2): fitted with the theory's b it gives back w; c sinh(w t)
    fitted to the same curve over t+ 0.6-3 (16 snapshots at 0.2, as the 3D test)
    reads w about a fifth low at the paper's Oh."""
    from parsph.case import build_case
    from parsph.scenes.rayleigh_plateau.linear_growth import fit_misfit, viscous_term_for
    case = build_case({"scene": "rayleigh_plateau", "dim": 3,
                       "resolution": {"L_over_h": 24, "h_over_dr": 1.5},
                       "flow": {"We": 0.014, "Re": 1.8},
                       "rayleigh_plateau": {"r0": 0.1, "u0": 0.1}})
    x, oh = 0.2 * math.pi, math.sqrt(0.014) / 1.8
    b = viscous_term_for(case)
    assert b == pytest.approx(3.0 * oh * x * x, rel=1e-12)
    w0 = dispersion_rate(x, oh, 1000.0)
    t = np.arange(0.0, 3.0 + 1e-9, 0.2)
    sel = t >= 0.6 - 1e-9
    a = 0.05 * (np.exp(w0 * t) - np.exp(-(w0 + b) * t))
    w, c = fit_growth(t[sel], a[sel], viscous=b)
    assert w == pytest.approx(w0, rel=1e-5) and c == pytest.approx(0.1, rel=1e-4)
    assert fit_misfit(t[sel], a[sel], w, c, viscous=b) < 1e-6
    w_sinh, c_sinh = fit_growth(t[sel], a[sel])
    assert w_sinh / w0 - 1.0 == pytest.approx(-0.20, abs=0.01)
    assert fit_misfit(t[sel], a[sel], w_sinh, c_sinh) > 1e-3


def test_mode_amplitude_and_slice_radii():
    n = 64
    xc = (np.arange(n) + 0.5) / n
    r = 0.1 + 0.003 * np.cos(2 * math.pi * xc + 0.4)
    assert mode_amplitude(r, 1.0) == pytest.approx(0.003, rel=1e-12)
    assert mode_amplitude(np.full(n, 0.1), 1.0) == pytest.approx(0.0, abs=1e-15)
    # a lattice column of radius 0.1: each slice's equivalent radius is near 0.1
    dr = 1 / 60
    g = (np.arange(60) + 0.5) * dr
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    phase = (((x[:, 1] - 0.5) ** 2 + (x[:, 2] - 0.5) ** 2) <= 0.01).astype(np.int8)
    r = slice_radii(x, phase, 1.0, 30, dr)
    assert np.allclose(r, 0.1, rtol=0.03) and np.ptp(r) == 0.0


def test_volume_mode_amplitude_of_an_axially_displaced_column():
    """Particles of a column moved along the axis by xi = eps sin(k x) carry a
    volume per length lambda0 (1 - eps k cos(k x)): a radius mode
    A = r0 eps k / 2 to first order."""
    from parsph.scenes.rayleigh_plateau.linear_growth import volume_mode_amplitude
    dr, r0, k = 1 / 60, 0.1, 2 * math.pi
    g = (np.arange(60) + 0.5) * dr
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    phase = (((x[:, 1] - 0.5) ** 2 + (x[:, 2] - 0.5) ** 2) <= r0 * r0).astype(np.int8)
    assert volume_mode_amplitude(x, phase, 1.0, dr, r0) < 1e-12
    eps = 1e-3
    x[:, 0] += eps * np.sin(k * x[:, 0])
    # the lattice's column area differs from pi r0^2 by a few %: compare with its own
    area = phase.sum() * dr ** 3
    want = area * eps * k / 2 / (math.pi * r0) / r0
    assert volume_mode_amplitude(x, phase, 1.0, dr, r0) == pytest.approx(want, rel=1e-3)
