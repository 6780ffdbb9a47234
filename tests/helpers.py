"""Small helpers shared by the tests: run a case in-process on COMM_SELF."""
from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation


def make_sim(raw):
    case = build_case(raw)
    return case, Simulation(case, Slabs(MPI.COMM_SELF, case))
