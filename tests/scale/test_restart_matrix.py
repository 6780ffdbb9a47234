"""The restart matrix: a checkpoint written on 1, 4 or 7 ranks and continued on
1, 3, 8 or 13 gives the uninterrupted 1-rank run bit for bit (make test-scale).

Real ``mpirun`` jobs of the command line (``python -m parsph CASE --set
time.max_steps=N``, then ``--restart latest``), oversubscribed. The 2D case
is the smallest that 13 ranks fit (L/h 30, 3 600 particles), so 13 ranks sit
at its rank limit and its 60 lattice planes do not divide among 7, 8 or 13.
"""
import json
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from parsph.io.checkpoint import list_checkpoints

from ..helpers import MPI_ENV

WRITERS = (1, 4, 7)
READERS = (1, 3, 8, 13)
HALF = 30                      # steps before the checkpoint; as many after it


def _case(tmp_path):
    path = tmp_path / "case.yaml"
    path.write_text("scene: rayleigh_plateau\ndim: 2\nresolution: {L_over_h: 30, h_over_dr: 2.0}\n"
                    "flow: {epsilon: 0.5}\n"
                    "time: {end: 1.0, output_every: 1.0}\ncheckpoint: {every_minutes: null}\n")
    return path


def _parsph(ranks, case, run_dir, steps, restart=False):
    cmd = [sys.executable, "-m", "parsph", str(case), "--set", f"output.dir={run_dir}",
           "--set", f"time.max_steps={steps}"]
    cmd += ["--restart", "latest"] if restart else ["--overwrite"]
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), *cmd]
    r = subprocess.run(cmd, env=MPI_ENV, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"{ranks} ranks: {r.stderr[-3000:]}"


def _final(run_dir, ranks):
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["n_ranks"] == ranks and summary["status"] == "completed"
    with h5py.File(list_checkpoints(str(run_dir))[-1]) as fh:
        assert int(fh.attrs["n_ranks"]) == ranks
        o = np.argsort(fh["particles/id"][()])
        return int(fh.attrs["step"]), {k: fh["particles"][k][()][o] for k in ("id", "x", "v", "acc")}


@pytest.fixture(scope="module")
def matrix(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("restart_matrix")
    case = _case(tmp)
    _parsph(1, case, tmp / "straight", 2 * HALF)
    out = {"straight": _final(tmp / "straight", 1)}
    for w in WRITERS:
        _parsph(w, case, tmp / f"w{w}", HALF)
        assert _final(tmp / f"w{w}", w)[0] == HALF
        for r in READERS:
            run_dir = tmp / f"w{w}_r{r}"
            shutil.copytree(tmp / f"w{w}", run_dir)
            _parsph(r, case, run_dir, 2 * HALF, restart=True)
            out[(w, r)] = _final(run_dir, r)
    return out


@pytest.mark.parametrize("writer", WRITERS)
@pytest.mark.parametrize("reader", READERS)
def test_restart_written_on_w_ranks_read_on_r_ranks_is_bitwise(matrix, writer, reader):
    step0, ref = matrix["straight"]
    step, got = matrix[(writer, reader)]
    assert step == step0 == 2 * HALF
    for k in ref:
        assert np.array_equal(got[k], ref[k]), f"{k}: written on {writer}, read on {reader} ranks"
