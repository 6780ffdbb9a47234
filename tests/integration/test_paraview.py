"""ParaView reads our XDMF: every time step, every point and every field.

Opens a 3-rank run's ``snapshots.xdmf`` with ParaView's own Python
(``pvpython``, reader Xdmf3ReaderS) and compares with the HDF5 files. Skipped,
with the reason, where ``pvpython`` is absent (``.ci/run`` installs Debian's
``paraview`` and ``python3-paraview``).
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
import yaml

from ..helpers import MPI_ENV

PVPYTHON = shutil.which("pvpython")
pytestmark = pytest.mark.skipif(PVPYTHON is None, reason="pvpython (Debian: python3-paraview) not installed")

READ = r'''
import json, sys
from paraview.simple import Xdmf3ReaderS, servermanager
r = Xdmf3ReaderS(FileName=[sys.argv[1]])
r.UpdatePipelineInformation()
tv = r.TimestepValues
out = {"times": list(tv) if hasattr(tv, "__len__") else [tv], "steps": []}
for t in out["times"]:
    r.UpdatePipeline(t)
    d = servermanager.Fetch(r)
    pd = d.GetPointData()
    arrays = {pd.GetArray(i).GetName(): [pd.GetArray(i).GetNumberOfComponents(),
                                         pd.GetArray(i).GetNumberOfTuples()]
              for i in range(pd.GetNumberOfArrays())}
    v = pd.GetArray("v")
    out["steps"].append({"points": d.GetNumberOfPoints(), "arrays": arrays,
                         "v_last": list(v.GetTuple(v.GetNumberOfTuples() - 1)) if v else None})
print("JSON" + json.dumps(out))
'''


def _run(tmp_path, dim, extra):
    case = tmp_path / f"drop{dim}d.yaml"
    res = "{L_over_h: 16, h_over_dr: 2.0}" if dim == 2 else "{L_over_h: 12, h_over_dr: 1.5}"
    case.write_text(f"scene: drop\ndim: {dim}\nresolution: {res}\n"
                    f"output: {{dir: {tmp_path}/run{dim}}}\n")
    cmd = ["mpirun", "--oversubscribe", "-n", "3", sys.executable, "-m", "parsph", str(case),
           *sum((["--set", s] for s in extra), [])]
    r = subprocess.run(cmd, env=MPI_ENV, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return tmp_path / f"run{dim}"


def _paraview(run):
    script = run / "read.py"
    script.write_text(READ)
    r = subprocess.run([PVPYTHON, str(script), str(run / "snapshots.xdmf")], capture_output=True,
                       text=True, timeout=300, cwd=run)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "Skipping unrecognized" not in r.stdout + r.stderr
    return json.loads(r.stdout.split("JSON", 1)[1])


@pytest.mark.parametrize("dim,extra", [(2, ["time.end=0.02", "time.output_every=0.01"]),
                                       (3, ["time.max_steps=3"])])
def test_paraview_reads_every_time_step_point_and_field(tmp_path, dim, extra):
    run = _run(tmp_path, dim, extra)
    seen = _paraview(run)
    snaps = sorted((run / "snapshots").glob("snap_*.h5"))
    assert len(seen["times"]) == len(snaps) >= 1
    for step, path in zip(seen["steps"], snaps):
        with h5py.File(path) as fh:
            grp = fh["particles"]
            n = grp["x"].shape[0]
            assert step["points"] == n
            for name in grp:
                if name == "x":
                    continue
                comps = grp[name].shape[1] if grp[name].ndim == 2 else 1
                assert step["arrays"].get(name) == [comps, n], (name, step["arrays"])
            assert step["v_last"] == pytest.approx(list(grp["v"][-1]), abs=0)
        assert json.load(open(run / "summary.json"))["n_ranks"] == 3


def test_paraview_contours_the_colour_grid_of_a_3d_run(tmp_path):
    """post writes the colour grid as XDMF; ParaView's c = 0.5 contour of it has the
    area our marching tetrahedra give on the same grid (a column: 2 pi r L), less
    one cell of length: the XDMF grid is not periodic, so ParaView's contour ends
    at the first and last node planes, (n - 1) dr apart, where ours closes across
    the box. Within 2 %: marching cubes and marching tetrahedra facet a column of
    radius 3.6 cells differently."""
    from parsph.io.snapshot import list_snapshots, read_snapshot
    from parsph.post import grid, isosurface
    case = tmp_path / "rp3d.yaml"
    case.write_text("scene: rayleigh_plateau\ndim: 3\nresolution: {L_over_h: 24, h_over_dr: 1.5}\n"
                    f"time: {{end: 1.0, output_every: 1.0, max_steps: 2}}\noutput: {{dir: {tmp_path}/run}}\n")
    for cmd in (["-m", "parsph", str(case)], ["-m", "parsph", "post", str(tmp_path / "run")]):
        r = subprocess.run([sys.executable, *cmd], env=MPI_ENV, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
    script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "paraview_isosurface.py")
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    r = subprocess.run([PVPYTHON, script, str(tmp_path / "run"), "--time", "0"], capture_output=True,
                       text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    area_pv = float(r.stdout.split("area ")[1].split()[0])
    assert (tmp_path / "run" / "figures" / "paraview_isosurface.pvsm").exists()
    f, a = read_snapshot(list_snapshots(str(tmp_path / "run"))[0])
    d = yaml.safe_load(a["case"])["derived"]
    masses = np.array([d["mass_g"], d["mass_l"]])
    c = grid.colour_grid(f["x"], f["phase"].astype(float), masses[f["phase"]] / f["rho"], 3,
                         d["L"], d["dr"], d["h"])
    ours = isosurface.surface_area(isosurface.triangles(c, d["dr"]))
    print(f"c = 0.5 area: ParaView {area_pv:.5f}, parsph {ours:.5f}, 2 pi r0 L = {2 * np.pi * 0.1:.5f}")
    n = c.shape[0]
    assert area_pv == pytest.approx(ours * (n - 1) / n, rel=0.02)
