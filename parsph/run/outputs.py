"""A run's outputs: snapshots (and their XDMF), checkpoints, stats rows, the
diagnostic snapshot of a failure, and the progress line."""
import logging
import os
import time

from ..io import checkpoint, snapshot, xdmf

log = logging.getLogger("parsph.run")


class Outputs:
    """Snapshots, checkpoints and stats rows of one run, and what they cost."""

    def __init__(self, sim, run_dir, stats_writer, wall0):
        self.sim, self.run_dir, self.stats, self.wall0 = sim, run_dir, stats_writer, wall0
        self.bytes, self.seconds = 0, 0.0

    def snapshot(self):
        sim, s = self.sim, self.sim.slabs
        if sim.case.output.snapshots:
            t1 = time.perf_counter()
            path = snapshot.snapshot_path(self.run_dir, sim.n_out)
            snapshot.write_snapshot(path, s, sim.snapshot_fields(), sim.loop_state(),
                                    compression=sim.case.output.compression)
            self.seconds += time.perf_counter() - t1
            if s.is_root():
                self.bytes += os.path.getsize(path)
                xdmf.write_xdmf(self.run_dir, snapshot.list_snapshots(self.run_dir))
        sim.n_out += 1

    def checkpoint(self):
        sim, s = self.sim, self.sim.slabs
        t1 = time.perf_counter()
        path = checkpoint.write_checkpoint(self.run_dir, s, sim.parts, sim.loop_state(),
                                           sim.case.checkpoint.keep)
        if s.is_root():
            log.info("checkpoint %s (%.3g MB in %.2f s)", os.path.basename(path),
                     os.path.getsize(path) / 1e6, time.perf_counter() - t1)

    def _diagnostic_fields(self):
        p, n = self.sim.parts, self.sim.parts.n_owned
        return {"x": p.x[:n], "v": p.v[:n], "acc": p.acc[:n], "rho": p.rho[:n], "p": p.p[:n],
                "phase": p.phase[:n], "id": p.id[:n]}

    def diagnostic(self):
        """Every field of the failing step, for a look at what went wrong (collective)."""
        sim, s = self.sim, self.sim.slabs
        path = os.path.join(self.run_dir, "diagnostics", f"failed_step_{sim.step:09d}.h5")
        if s.is_root():
            os.makedirs(os.path.dirname(path), exist_ok=True)
        s.barrier()
        snapshot.write_snapshot(path, s, self._diagnostic_fields(), sim.loop_state())
        return path

    def local_diagnostic(self):
        """This rank's fields alone (no collective): a rank that failed by itself."""
        sim = self.sim
        path = os.path.join(self.run_dir, "diagnostics",
                            f"failed_step_{sim.step:09d}_rank{sim.slabs.rank}.h5")
        snapshot.write_local(path, self._diagnostic_fields(),
                             {**sim.loop_state(), "rank": sim.slabs.rank})
        return path

    def stats_row(self):
        st = self.sim.stats()
        st["wall_seconds"] = time.perf_counter() - self.wall0
        self.stats.row(st)
        self.sim.health.check_stats_row(self.sim, st)
        return st


def progress_line(sim, loop0, t_end):
    def line():
        now = time.perf_counter()
        rate = sim.particle_steps / max(now - loop0, 1e-300)
        steps_left = (t_end - sim.t) / max(sim.dt, 1e-300)
        eta = steps_left * sim.n_global / max(rate, 1e-300)
        s = sim.slabs
        extra = f"  imbalance {100 * s.imbalance:.1f} %" if s.size > 1 else ""
        r = sim.refinement
        if r is not None:       # the band following the interface: its particles and their cost
            extra += (f"  particles {sim.n_global} (split {r.n_split}, merged {r.n_merged}, "
                      f"relaxation evaluations {sim.relax_evaluations}"
                      + (f", coarse inside the band's support {r.n_breach}" if r.n_breach else "") + ")")
        return (f"step {sim.step}  t+ {sim.t_plus:.4f}  dt {sim.dt:.3g} ({sim.dt_limit})  "
                f"{rate:.3g} particle-steps/s  ETA {hms(eta)}{extra}")
    return line


def hms(seconds):
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, sec = divmod(rem, 60)
    return f"{h:d}:{m:02d}:{sec:02d}" if h else f"{m:d}:{sec:02d}"
