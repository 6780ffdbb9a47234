"""Real ``mpirun`` jobs of the command line for the fault suite: launch, watch
the output line by line (timestamped), kill the whole job or one rank, and
read the state a run ended at.

Processes are only ever signalled by their own ids: the job's mpirun runs in
a POSIX process group of its own (setsid), and a rank is one of that mpirun's children.
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import h5py
import numpy as np

from parsph.io.checkpoint import list_checkpoints

from ..conftest import CASES
from ..helpers import MPI_ENV

CASE = os.path.join(CASES, "rp2d_L64.yaml")
# issue 32's case: 4 096 particles, 1 633 steps to t+ 0.4, a checkpoint every 150 steps
SETS = ("resolution.L_over_h=32", "time.end=0.4", "checkpoint.every_steps=150",
        "checkpoint.every_minutes=null", "checkpoint.keep=3")
# the same, shorter (t+ 0.1, about 410 steps, a checkpoint every 100): make test's form
SHORT = ("resolution.L_over_h=32", "time.end=0.1", "checkpoint.every_steps=100",
         "checkpoint.every_minutes=null", "checkpoint.keep=3")


class Job:
    """One ``mpirun -n ranks python -m parsph CASE`` in a setsid group of its own.

    ``lines``: (seconds since launch, text) of its merged stdout and stderr,
    read as they come; ``wait()`` returns the exit status and sets ``ended``
    (seconds since launch).
    """

    def __init__(self, ranks, run_dir, sets=SETS, args=(), fault=None, case=CASE):
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), sys.executable, "-m", "parsph", case]
        for s in (*sets, f"output.dir={run_dir}"):
            cmd += ["--set", s]
        cmd += list(args)
        env = dict(MPI_ENV)
        env.pop("PARSPH_TEST_INJECT_FAULT", None)
        if fault:
            env["PARSPH_TEST_INJECT_FAULT"] = fault
        self.ranks, self.run_dir = ranks, str(run_dir)
        self.t0 = time.monotonic()
        self.proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, start_new_session=True)
        self.lines = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.ended = None

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append((time.monotonic() - self.t0, line.rstrip("\n")))

    @property
    def output(self):
        return "\n".join(text for _, text in self.lines)

    def first(self, needle):
        """Seconds since launch of the first output line holding ``needle`` (None: none)."""
        return next((t for t, text in list(self.lines) if needle in text), None)

    def wait_for(self, needle, timeout):
        """Block until a line holds ``needle``; its time, or None if the job ended first."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            t = self.first(needle)
            if t is not None:
                return t
            if self.proc.poll() is not None:
                self._reader.join(5)
                return self.first(needle)
            time.sleep(0.02)
        return None

    def wait(self, timeout=300):
        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise
        self.ended = time.monotonic() - self.t0
        self._reader.join(5)
        return rc

    def rank_pids(self):
        """{rank: pid} of this job's ranks: mpirun's children with OMPI_COMM_WORLD_RANK."""
        out = {}
        for pid in _children(self.proc.pid):
            try:
                env = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
            except OSError:
                continue
            for kv in env:
                if kv.startswith(b"OMPI_COMM_WORLD_RANK="):
                    out[int(kv.split(b"=")[1])] = pid
        return out

    def kill(self):
        """SIGKILL to every process of the job's setsid group (mpirun and its ranks); the
        seconds since launch at which it was sent."""
        t = time.monotonic() - self.t0
        # the ranks have process groups of their own, but share mpirun's setsid id:
        # every member, at once, as a node failure or a scheduler's kill would
        for pid in [self.proc.pid] + [p for p in self.survivors() if p != self.proc.pid]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.proc.wait(30)
        self._reader.join(5)
        return t

    def survivors(self):
        """Processes still in the job's setsid group (none once it has ended)."""
        return [pid for pid in _all_pids() if _sid_of(pid) == self.proc.pid]


def _all_pids():
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def _sid_of(pid):
    try:
        return int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[4])
    except (OSError, IndexError, ValueError):
        return None


def _children(pid):
    out = []
    for p in _all_pids():
        try:
            ppid = int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid:
            out.append(p)
    return out


def wait_for_file(path, timeout, job=None):
    """Block until ``path`` exists (or the job ended); whether it does."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(path):
            return True
        if job is not None and job.proc.poll() is not None:
            return os.path.exists(path)
        time.sleep(0.02)
    return False


def final_state(run_dir):
    """(step, {x, v} sorted by particle id) of the run's latest checkpoint."""
    with h5py.File(list_checkpoints(str(run_dir))[-1]) as fh:
        o = np.argsort(fh["particles/id"][()])
        return int(fh.attrs["step"]), {k: fh["particles"][k][()][o] for k in ("x", "v")}


def max_difference(a, b):
    """The largest |a - b| of x and v (0.0: bit for bit)."""
    return max(float(np.abs(a[k] - b[k]).max()) for k in a)


def summary(run_dir):
    with open(os.path.join(str(run_dir), "summary.json")) as fh:
        return json.load(fh)


def report(row):
    """One row of the suite's table (docs/validation.md, Reliability), on stdout (-s)."""
    print("FAULT-TABLE " + json.dumps(row), flush=True)
