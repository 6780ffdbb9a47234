"""Run a case under mpirun and post-process it: what the whole-run benchmarks share."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# what mpirun needs here: root allowed, one Numba thread per rank (ranks share the cores)
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "NUMBA_NUM_THREADS": "1"}


def run_and_post(base, sets, run_dir, ranks):
    """``mpirun -n ranks python -m parsph base --set ... --set output.dir=run_dir``, then
    ``post``; returns the run's summary.json."""
    cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), sys.executable, "-m", "parsph", base,
           "--overwrite"] + [a for kv in list(sets) + [f"output.dir={run_dir}"] for a in ("--set", kv)]
    subprocess.run(cmd, check=True, env=ENV, cwd=ROOT, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, "-m", "parsph", "post", run_dir], check=True, env=ENV, cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(run_dir, "summary.json")) as fh:
        return json.load(fh)
