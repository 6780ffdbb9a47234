"""Domain decomposition: slabs along x, ghosts, migration, reductions.

The only place (with :mod:`parsph.io`) that imports mpi4py; the rest of the
code receives plain arrays.
"""
from .slabs import Slabs

__all__ = ["Slabs"]
