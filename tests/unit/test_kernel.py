"""Wendland C2 kernel (eq. 2.2): normalisation and gradient consistency."""
import math

import numpy as np
import pytest

from parsph.kernels.wendland import f_of_r2, kernel_values, lattice_number_density, normalisation


@pytest.mark.parametrize("dim", [2, 3])
def test_continuous_normalisation(dim):
    h = 0.37
    r = np.linspace(0, 2 * h, 200001)
    w = kernel_values(r, h, normalisation(dim, h))
    shell = 2 * math.pi * r if dim == 2 else 4 * math.pi * r ** 2
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, abs=1e-8)
    assert kernel_values(np.array([2 * h, 3 * h]), h, normalisation(dim, h)).max() == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_derivative(dim):
    h = 0.5
    c = normalisation(dim, h)
    for r in (0.01, 0.3, 0.7, 0.99):
        eps = 1e-6
        dw = (kernel_values(np.array([r + eps]), h, c)[0] - kernel_values(np.array([r - eps]), h, c)[0]) / (2 * eps)
        # grad W = F r_vec  =>  dW/dr = F r
        assert f_of_r2(r * r, 1 / h, c) * r == pytest.approx(dw, rel=1e-6)


def _lattice(dim, h, dr):
    n = int(math.ceil(2 * h / dr)) + 1
    k = np.arange(-n, n + 1) * dr
    g = np.meshgrid(*([k] * dim), indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)   # r_b - r_a for a at the origin


@pytest.mark.parametrize("dim,h_over_dr", [(2, 2.0), (3, 2.0)])
def test_lattice_consistency(dim, h_over_dr):
    """On a lattice at h/dr = 2: sum W V = 1 and sum (r_b - r_a) grad_a W V = I, to 1e-3."""
    dr = 0.01
    h = h_over_dr * dr
    rel = _lattice(dim, h, dr)
    c = normalisation(dim, h)
    vol = dr ** dim
    r2 = (rel ** 2).sum(axis=1)
    w = np.array([kernel_values(np.array([math.sqrt(q)]), h, c)[0] for q in r2])
    assert abs(w.sum() * vol - 1.0) < 1e-3
    assert lattice_number_density(dim, h, dr) * vol == pytest.approx(w.sum() * vol, rel=1e-12)
    f = np.array([f_of_r2(q, 1 / h, c) for q in r2])
    grad_a = f[:, None] * (-rel)                  # grad_a W_ab = F (r_a - r_b)
    m = (rel[:, :, None] * grad_a[:, None, :]).sum(axis=0) * vol
    assert np.abs(m - np.eye(dim)).max() < 1e-3
    assert np.abs(grad_a.sum(axis=0) * vol).max() < 1e-12
