"""Set-up shared by the tests: a simulation in-process on COMM_SELF, the environment for mpirun."""
import math
import os

from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation


def fits(L_over_h, even=False):
    """The smallest resolution >= L_over_h that COMM_WORLD's size fits (slabs at
    least one halo, 2.3 h, wide), so the MPI tests run on any rank count
    (make test-scale)."""
    n = max(L_over_h, math.ceil(2.3 * MPI.COMM_WORLD.Get_size() * 1.001))
    return n + (n % 2) if even else n


def make_sim(raw):
    case = build_case(raw)
    return case, Simulation(case, Slabs(MPI.COMM_SELF, case))


# what mpirun needs here: root allowed, one Numba thread per rank (ranks share 2 cores)
MPI_ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "NUMBA_NUM_THREADS": "1"}
