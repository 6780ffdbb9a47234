"""The equations of paper section 2, one module per term, and the stage pipeline.

Each term module holds the per-pair (or per-particle) expression as a small
``@njit(inline="always")`` function with its equation in the docstring; the
pair loops that apply them live in :mod:`parsph.kernels.pairloops` and are
specialised to the terms a scene needs by :mod:`parsph.physics.pipeline`.
"""
