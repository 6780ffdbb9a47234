"""One step's pieces on two commits, back to back: what a change to the code gave.

    python benchmarks/commits.py --base REV [--checkpoint FILE | --case 2d_L128]
        [--steps 200] [--rounds 3] [--ranks 1] [--threads 1]

Checks ``REV`` out into a temporary git worktree and runs
``benchmarks/profile_step.py --json`` of this tree and of that one as separate
processes, alternated in each round (the machine is shared: each round
measures both back to back), with each tree's own ``parsph`` first on the
Python path. Prints the medians over the rounds of each piece (ms per step),
the neighbour builds, and the ratio base / this tree; the figures go to the
dated record (benchmarks/_out.py). Compare trees whose results agree (the
benchmark does not check that): the step counts and builds are printed so a
change in the flow is seen.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import _out

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def _profile(tree, source, steps, ranks, threads):
    cmd = [sys.executable, os.path.join(tree, "benchmarks", "profile_step.py"), *source,
           "--steps", str(steps), "--threads", str(threads), "--json"]
    env = {**ENV, "NUMBA_NUM_THREADS": str(threads), "PYTHONPATH": tree}
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), "-x", f"NUMBA_NUM_THREADS={threads}",
               "-x", f"PYTHONPATH={tree}", *cmd]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=tree).stdout
    return json.loads([line for line in out.splitlines() if line.startswith("{")][-1])


def _median(runs):
    pieces = {k for r in runs for k in r["pieces"]}
    return {"seconds_per_step": statistics.median(r["seconds_per_step"] for r in runs),
            "builds": statistics.median(r["builds"] for r in runs),
            "particles": runs[0]["particles"], "steps": runs[0]["steps"],
            "pieces": {k: statistics.median(r["pieces"].get(k, 0.0) for r in runs) for k in pieces}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True, help="the commit to compare this tree against")
    ap.add_argument("--checkpoint", help="continue a developed flow from this checkpoint")
    ap.add_argument("--case", default="2d_L128")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    source = ["--case", args.case]
    if args.checkpoint:
        source += ["--checkpoint", os.path.abspath(args.checkpoint)]
    rev = subprocess.run(["git", "rev-parse", "--short", args.base], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="parsph-base-") as tmp:
        base_tree = os.path.join(tmp, "tree")
        subprocess.run(["git", "worktree", "add", "--detach", base_tree, rev], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            runs = {"base": [], "this": []}
            for k in range(args.rounds):
                for name, tree in (("base", base_tree), ("this", ROOT)):
                    r = _profile(tree, source, args.steps, args.ranks, args.threads)
                    runs[name].append(r)
                    print(f"round {k + 1} {name}: {1e3 * r['seconds_per_step']:.2f} ms/step, "
                          f"{r['builds']} builds", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", base_tree], cwd=ROOT,
                           capture_output=True)
    med = {name: _median(rs) for name, rs in runs.items()}
    b, t = med["base"], med["this"]
    print(f"\n{args.checkpoint or args.case}: {t['particles']} particles, {args.ranks} rank(s) x "
          f"{args.threads} thread(s), {args.steps} steps, medians of {args.rounds} rounds; "
          f"base {rev}, builds {b['builds']:g} / {t['builds']:g}")
    print(f"  {'piece':38s} {'base':>9s} {'this':>9s} {'base/this':>9s}")
    for key in sorted(b["pieces"], key=lambda k: -b["pieces"][k]):
        bv, tv = 1e3 * b["pieces"][key], 1e3 * t["pieces"].get(key, 0.0)
        print(f"  {key:38s} {bv:9.3f} {tv:9.3f} {bv / tv if tv else float('nan'):9.2f}")
    print(f"  {'step':38s} {1e3 * b['seconds_per_step']:9.3f} {1e3 * t['seconds_per_step']:9.3f} "
          f"{b['seconds_per_step'] / t['seconds_per_step']:9.2f}")
    path = _out.write_record(f"commits_{rev}_{os.path.basename(args.checkpoint or args.case)}",
                             {"base": rev, "ranks": args.ranks, "threads": args.threads,
                              "rounds": args.rounds, "medians": med})
    print(f"record: {path}")


if __name__ == "__main__":
    main()
