"""Run directory, parallel HDF5 snapshots and checkpoints, the XDMF sidecar.

The functions that take part in a collective accept the decomposition object
(:class:`parsph.decomposition.slabs.Slabs`, which owns the communicator) or,
for tools and tests, a bare mpi4py communicator.
"""


def communicator(dec):
    """The mpi4py communicator of a decomposition object (or the communicator itself)."""
    return getattr(dec, "comm", dec)
