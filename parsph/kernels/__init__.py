"""Numba code only: the smoothing kernel, cell lists and neighbour lists.

Everything here takes and returns plain numpy arrays; no MPI, no Python
objects inside the jitted functions.
"""
