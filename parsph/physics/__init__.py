"""The equations of paper section 2, one module per term: a leaf.

Each term module holds the per-pair (or per-particle) expression as a small
``@njit(inline="always")`` function with its equation in the docstring. The
pair loops that apply them live in :mod:`parsph.kernels.pairloops`, and the
stage pipeline that picks the terms a scene needs in :mod:`parsph.stages`;
the imports run case -> stages -> kernels -> physics, never back.
"""
