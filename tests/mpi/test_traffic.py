"""Halo traffic counted at the communicator against the planner's model (parsph/plan.py)."""
import pytest
from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition import halo
from parsph.decomposition.slabs import Slabs
from parsph.plan import plan
from parsph.simulation import Simulation


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("form", ["paper", "density_weighted"])
def test_halo_bytes_and_messages_per_step_match_the_plan(form):
    comm = MPI.COMM_WORLD
    case = build_case({"scene": "rayleigh_plateau", "dim": 2, "resolution": {"L_over_h": 32},
                       "flow": {"surface_tension_form": form}})
    sim = Simulation(case, Slabs(comm, case))
    sim.forces()
    dt, _ = sim.global_dt()
    steps = 40
    before = dict(halo.TRAFFIC)
    for _ in range(steps):
        sim.advance(dt)
        dt, _ = sim.global_dt()
    sent = {k: (halo.TRAFFIC[k] - before[k]) / steps for k in before}
    model = plan(case, comm.Get_size())
    mean_bytes = comm.allreduce(sent["bytes"]) / comm.Get_size()
    print(f"halo per rank per step: {mean_bytes:.0f} B measured, "
          f"{model['halo_bytes_per_step_per_rank']:.0f} B planned; {sent['messages']} messages, "
          f"{model['messages_per_step_per_rank']} planned")
    assert mean_bytes == pytest.approx(model["halo_bytes_per_step_per_rank"], rel=0.10)
    assert sent["messages"] == model["messages_per_step_per_rank"]
