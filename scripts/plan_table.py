"""The planner's estimates for the shipped cases, as Markdown tables (docs/performance.md).

    python scripts/plan_table.py            # shipped cases at chosen job shapes
    python scripts/plan_table.py --cores    # the paper's largest runs on 16, 64, 256 cores

Each row is ``parsph.tools.plan.plan`` for one shipped case and one job shape: the
workstation (2 ranks x 1 thread) and a cluster job within the case's rank limit.
The model's constants (parsph/tools/plan.py) were measured on the 2-core development
machine; a cluster's cores differ, so the wall times are a guide to sizing,
not a promise.
"""
import os
import sys

from parsph.case import load_case
from parsph.tools.plan import plan, recommend

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JOBS = [  # case, ranks, threads, nodes
    ("rp2d_L64", 2, 1, 1), ("rp2d_L128", 2, 1, 1), ("rp2d_L128", 16, 2, 1),
    ("rp2d_L256", 32, 2, 1), ("rp2d_L512", 64, 2, 2),
    ("rp3d_L32", 2, 1, 1), ("rp3d_L64", 16, 2, 1), ("rp3d_L64", 24, 4, 2),
    ("rp3d_L128", 48, 4, 4),
    # two sizes against one on the workstation and a cluster job (docs/performance.md)
    ("rp2d_L64_multires", 2, 1, 1), ("rp2d_L256", 2, 1, 1), ("rp2d_L256_multires", 2, 1, 1),
    ("rp3d_L64", 2, 1, 1), ("rp3d_L64_multires", 2, 1, 1), ("rp3d_L64_multires", 12, 4, 1),
]


# the paper's largest runs on 16, 64 and 256 cores of 64-core nodes
CORES = [("rp2d_L512", 16, 1), ("rp2d_L512", 64, 1), ("rp2d_L512", 256, 4),
         ("rp3d_L128", 16, 1), ("rp3d_L128", 64, 1), ("rp3d_L128", 256, 4)]


def cores_table():
    print("| case | cores (nodes) | recommended ranks x threads | ghosts | memory / rank "
          "| s / step | wall | node-hours |")
    print("|---|---|---|---|---|---|---|---|")
    for name, cores, nodes in CORES:
        case = load_case(os.path.join(ROOT, "cases", f"{name}.yaml"))
        p = recommend(case, cores, nodes)
        print(f"| {name} | {cores} ({nodes}) | {p['ranks']} x {p['threads']} | "
              f"{100 * p['ghost_fraction']:.0f} % | {p['memory_bytes_per_rank'] / 2**30:.2f} GiB | "
              f"{p['seconds_per_step']:.3g} | {p['wall_seconds'] / 3600:.1f} h | {p['node_hours']:.0f} |")


def main():
    if "--cores" in sys.argv[1:]:
        cores_table()
        return
    print("| case | ranks x threads (nodes) | particles | rank limit | ghosts | memory / rank "
          "| s_l / u0 | steps (lower bound) | s / step | wall | node-hours |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, ranks, threads, nodes in JOBS:
        case = load_case(os.path.join(ROOT, "cases", f"{name}.yaml"))
        p = plan(case, ranks, threads, nodes)
        wall = p["wall_seconds"]
        print(f"| {name} | {ranks} x {threads} ({nodes}) | {p['particles']:,} | {p['rank_limit']} | "
              f"{100 * p['ghost_fraction']:.0f} % | {p['memory_bytes_per_rank'] / 2**30:.2f} GiB | "
              f"{case.derived.sound_speed_l:.1f} | {p['steps']:,.0f} | {p['seconds_per_step']:.3g} | "
              f"{wall / 3600:.1f} h | {wall * nodes / 3600:.1f} |")


if __name__ == "__main__":
    main()
