"""Wall time to the paper's answer: the shipped defaults against a reference setting, back to back.

    python benchmarks/time_to_solution.py [--L 64] [--end 2.0] [--rounds 3] [--ranks 2]
        [--settings default reference] [--quick]

Each round runs every setting of the paper's 2D case (cases/rp2d_L64.yaml at
--L, to t+ = --end, snapshots every 0.05 t+, 1 thread per rank) under mpirun,
then ``post``, and records steps, neighbour builds per step, particle-steps/s,
wall time, the density errors against the target (``within_target``, and the
errors while the neck is resolved) and the break-up time. Settings:

* ``default``: the shipped defaults (projected start, sound speed derived from
  the 1 % target, the paper's CSF);
* ``reference``: the literal eq. 3.2 start at s_l = 60 u0, Morris' CFL
  number 0.25 and Brackbill's capillary number 0.25, the paper-style setting
  the defaults are measured against;
* ``weighted``: the defaults with ``flow.surface_tension_form=density_weighted``;
* ``cfl0.25``, ``cfl0.5``, ``cfl1``: ``time.cfl`` = 0.25, 0.5 and 1 with
  ``time.capillary_number`` = 0.25: fewer steps where the acoustic limit
  binds, until the capillary limit takes over (at cfl 1);
* ``cfl1_cap0.5``: cfl 1 with capillary number 0.5 (the defaults, given
  explicitly): the acoustic limit binds at cfl 1.

Rounds alternate the settings, so a noisy machine affects them alike; the
medians and the ratio of wall times (reference / setting) are printed and
written to the dated record in benchmarks/runs/. ``--quick`` is L/h = 32 to
t+ = 1.3, one round.
"""
import argparse
import os
import statistics
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
SETTINGS = {
    "default": [],
    "reference": ["rayleigh_plateau.initial_velocity=paper", "flow.sound_speed_l=60", "time.cfl=0.25",
                  "time.capillary_number=0.25"],
    "weighted": ["flow.surface_tension_form=density_weighted"],
    "cfl0.25": ["time.cfl=0.25", "time.capillary_number=0.25"],
    "cfl0.5": ["time.cfl=0.5", "time.capillary_number=0.25"],
    "cfl1": ["time.cfl=1", "time.capillary_number=0.25"],
    "cfl1_cap0.5": ["time.cfl=1", "time.capillary_number=0.5"],
}


def run(setting, L, end, ranks, out_root, k):
    from _runs import run_and_post

    run_dir = os.path.join(out_root, f"L{L}_{setting}_{k}")
    sets = [f"resolution.L_over_h={L}", f"time.end={end}", "time.output_every=0.05"] + SETTINGS[setting]
    s = run_and_post(os.path.join(ROOT, "cases", "rp2d_L64.yaml"), sets, run_dir, ranks)
    resolved = s.get("density_error_while_neck_resolved") or {}
    return {"setting": setting, "L_over_h": L, "t_end_plus": end, "ranks": ranks,
            "steps": s["steps"], "builds_per_step": s["neighbour_builds"] / max(s["steps"], 1),
            "particle_steps_per_second": s["particle_steps_per_second"],
            "wall_seconds": s["wall_seconds"], "sound_speed_l": s["sound_speed_l"],
            "max_density_error_liquid": s["max_density_error_liquid"],
            "max_density_error_gas": s["max_density_error_gas"], "within_target": s["within_target"],
            "neck_resolved": resolved, "breakup_time_plus": s.get("breakup_time_plus"),
            "run_dir": os.path.relpath(run_dir, ROOT)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L", type=int, default=64)
    ap.add_argument("--end", type=float, default=2.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--settings", nargs="+", default=["default", "reference"], choices=list(SETTINGS))
    ap.add_argument("--quick", action="store_true", help="L/h = 32 to t+ = 1.3, one round")
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "time_to_solution"))
    a = ap.parse_args()
    if a.quick:
        a.L, a.end, a.rounds = 32, 1.3, 1
    from _out import write_record

    records = []
    for k in range(a.rounds):
        for setting in a.settings:
            r = run(setting, a.L, a.end, a.ranks, a.runs, k)
            records.append(r)
            print(f"round {k + 1}: {setting:9s} s_l {r['sound_speed_l']:.1f}  {r['steps']} steps  "
                  f"{r['builds_per_step']:.3f} builds/step  {r['particle_steps_per_second']:.3g} p-steps/s  "
                  f"{r['wall_seconds']:.0f} s  break-up t+ {r['breakup_time_plus']}  density error "
                  f"{100 * r['max_density_error_liquid']:.2f} / {100 * r['max_density_error_gas']:.2f} % "
                  f"(within target: {r['within_target']})", flush=True)
    med = {s: statistics.median(r["wall_seconds"] for r in records if r["setting"] == s)
           for s in a.settings}
    print(f"2D L/h = {a.L} to t+ = {a.end}, {a.ranks} ranks, {a.rounds} round(s): median wall "
          + ", ".join(f"{s} {w:.0f} s" for s, w in med.items()))
    if "reference" in med:
        for s, w in med.items():
            if s != "reference":
                print(f"  reference / {s}: {med['reference'] / w:.2f}x")
    write_record(f"time_to_solution_L{a.L}", {"runs": records, "median_wall_seconds": med})


if __name__ == "__main__":
    main()
