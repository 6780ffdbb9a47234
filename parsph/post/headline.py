"""What ``post`` says on the terminal: the headline of a finished run.

The run (scene, resolution, particles, ranks, steps, wall time), its density
errors against the target, the scene's own findings (its ``headline`` hook:
for a column the break-up time with its reading and the drops; for a
validation scene its analytic comparison), the particle-scale checks of a
two-phase run, and where the figures and the ParaView files are. Everything
it prints is in summary.json.
"""
import os

from ..io.grid_xdmf import NAME as GRID_NAME


def _run_line(case, summary):
    d = case.derived
    line = (f"{case.scene} {case.dim}D, L/h {case.resolution.L_over_h}, "
            f"{summary.get('n_particles', d.n_particles)} particles")
    end = summary.get("n_particles_end")
    if end is not None and end != summary.get("n_particles"):
        line += f" at the start, {end} at the end"
    if "steps" in summary:
        line += (f"; {summary['steps']} steps to t+ {summary.get('t_end_plus', float('nan')):.3f} on "
                 f"{summary.get('n_ranks', 1)} rank(s) in {summary.get('wall_seconds', 0.0):.0f} s "
                 f"({summary.get('particle_steps_per_second', 0.0):.3g} particle-steps/s)")
    status = summary.get("status")
    if status and status != "completed":
        line += f"; status: {status}"
    return line


def _density_line(summary):
    target = summary.get("density_error_target")
    e_l, e_g = summary.get("max_density_error_liquid"), summary.get("max_density_error_gas")
    if target is None or e_l is None:
        return None
    parts = [f"liquid {100 * e_l:.2f} %"] + ([] if e_g is None else [f"gas {100 * e_g:.2f} %"])
    verdict = "within" if summary.get("within_target") else "OVER"
    line = f"density error over the run: {', '.join(parts)}: {verdict} the {100 * target:g} % target"
    neck = summary.get("density_error_while_neck_resolved")
    if neck:
        line += (f" (while the neck is resolved, to t+ {neck['until_t_plus']:.2f}: liquid "
                 f"{100 * neck['liquid']:.2f} %, gas {100 * neck['gas']:.2f} %)")
    return line


def _analytic_line(summary):
    a = summary.get("analytic")
    if not a:
        return None
    return (f"{a['quantity']}: {a['measured']:.5g} against {a['exact']:.5g} (analytic), "
            f"error {100 * a['error']:.2f} %")


def _particle_lines(summary):
    out = []
    clump = summary.get("liquid_clumping")
    if clump:
        out.append(f"liquid particles in clumped pairs (nearest liquid particle < "
                   f"{clump['history']['threshold_over_dr']:g} dr): at most "
                   f"{100 * clump['max_fraction']:.1f} % (t+ {clump['at_t_plus']:.2f}); "
                   f"closest pair {clump['closest_over_dr']:.3f} dr")
    mix = summary.get("phase_mixing")
    if mix:
        out.append(f"gas particles inside the liquid (smoothed colour > 0.5): at most "
                   f"{mix['max_gas_in_liquid']} ({100 * mix['max_gas_in_liquid_fraction']:.1f} % "
                   f"of the liquid particles, t+ {mix['at_t_plus']:.2f})"
                   + (f", first at t+ {mix['first_t_plus']:.2f}" if mix["first_t_plus"] is not None else ""))
    return out


def _files_line(run_dir):
    figs = os.path.join(run_dir, "figures")
    names = sorted(f for f in os.listdir(figs) if f.endswith(".png")) if os.path.isdir(figs) else []
    out = []
    if names:
        out.append(f"figures: {figs}/ ({', '.join(names)})")
    views = [p for p in (os.path.join(run_dir, "snapshots.xdmf"), os.path.join(figs, GRID_NAME + ".xdmf"))
             if os.path.exists(p)]
    if views:
        out.append("ParaView (File > Open): " + ", ".join(views))
    return out


def lines(run_dir, case, summary, scene_headline=None):
    """The headline of a run (module doc) from its case and summary.json."""
    out = [_run_line(case, summary)]
    for line in (_density_line(summary), _analytic_line(summary)):
        if line:
            out.append(line)
    if scene_headline is not None:
        out += scene_headline(summary)
    out += _particle_lines(summary)
    out += _files_line(run_dir)
    out.append(f"all numbers: {os.path.join(run_dir, 'summary.json')}")
    return out
