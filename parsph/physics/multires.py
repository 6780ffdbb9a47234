"""Pair terms with particles of different sizes (issue 31; docs/method.md,
"Multi-resolution pair terms (kernels)").

Each particle a carries its own smoothing length h_a, mass m_a and reference
volume V0_a (its volume at rest on its own lattice, that of its size level:
1/theta_lattice ∝ dr^D at the same h/dr on every level). A split's child
carries an h between its level's and the coarse one for a while, with its
level's V0, so the ratio V0_b / V0_a comes from the particles' V0, not from
their h. The forms (all reduce to today's, operation for operation, when
every particle has one size: the ratio is then 1.0 exactly):

* Density (gather, the particle's own h, as SPHinXsys'
  ``DensitySummation<Inner<AdaptiveSmoothingLength>>``):
  theta_a = sum_b (V0_b / V0_a) W(r_ab, h_a),  rho_a = m_a theta_a.
  theta is still the inverse particle volume 1/V_a, from positions and sizes
  alone, never from the neighbours' masses, so a particle next to the other
  phase keeps its density (Hu & Adams 2006; Ott & Schnetter 2003); with every
  h equal it is eq. 2.11.
* Pair forces (pressure 2.9, viscous 2.10, interface 2.20, the transport
  velocity): the kernel of the pair smoothing length h_ab = (h_a + h_b)/2
  (symmetric, so grad_a W_ab = -grad_b W_ab and the forces are antisymmetric),
  and the Hu & Adams factor 1/theta_a^2 + 1/theta_b^2 = V_a^2 + V_b^2 written
  with the reference volumes as V0_a V0_b (1/D_a^2 + 1/D_b^2), D = V0 theta
  the normalised number density (1 at rest):

      1/theta_a^2 (V0_b / V0_a) + 1/theta_b^2 (V0_a / V0_b).

  The pair scalar is symmetric in (a, b), so momentum is conserved; where the
  volumes differ by a factor 2^D at a size boundary the literal V_a^2 + V_b^2
  weighs the larger particle's volume squared: a constant pressure pushes
  with O(p / (rho h)) across the boundary, and the viscous pair of a coarse
  and a fine particle is (k + 1/k) / 2 times its one-size value, k = 2^D the
  volume ratio (2.1 in 2D, 4.1 in 3D); the reference-volume form keeps the
  viscous pair at its one-size value and cuts the constant-pressure residue
  (measured in tests/unit/test_multires_kernels.py).
"""
from numba import njit


@njit(inline="always", cache=True)
def pair_smoothing_length(h_a, h_b):
    """h_ab = (h_a + h_b) / 2: symmetric in (a, b) to the bit, and h when h_a = h_b = h."""
    return 0.5 * (h_a + h_b)


@njit(inline="always", cache=True)
def volume_ratio(v0_a, v0_b):
    """V0_b / V0_a from the two reference volumes (those of the particles' size
    levels, in any common unit); 1.0 exactly for equal ones."""
    return v0_b / v0_a


@njit(inline="always", cache=True)
def pair_volume_factors(f_a, f_b, v0_a, v0_b):
    """(f_a V0_b / V0_a, f_b V0_a / V0_b) for per-particle factors f = 1/theta^2 or
    p/theta^2: the two terms of the Hu & Adams factor with reference volumes (module
    doc). Swapping (a, b) swaps the two values bit for bit."""
    return f_a * volume_ratio(v0_a, v0_b), f_b * volume_ratio(v0_b, v0_a)


@njit(inline="always", cache=True)
def reference_scale(v0_ref, v0_a):
    """V0_ref / V0_a: the transport velocity's factor p_b theta0 / rho_ref
    (theta0 = 1/V0 of the reference size) for particle a."""
    return volume_ratio(v0_a, v0_ref)
