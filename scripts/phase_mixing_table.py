"""Print phase mixing (gas inside the liquid, :mod:`parsph.post.mixing`) for runs.

    python scripts/phase_mixing_table.py RUN_DIR [RUN_DIR ...]

One markdown row per run from its stored snapshots (no ``post`` needed): the
largest number of gas particles with smoothed colour > 0.5 (and that as a
fraction of the liquid particles) with its t+, the first t+ with any, the
largest number of liquid particles with c~ < 0.5, and from ``summary.json``
(when ``post`` has run) the break-up time and the liquid volume kept.
"""
from __future__ import annotations

import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from parsph.io.snapshot import list_snapshots  # noqa: E402
from parsph.post.mixing import phase_mixing  # noqa: E402


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def row(run_dir):
    """One table row for ``run_dir``."""
    mix = phase_mixing(list_snapshots(run_dir))
    if mix is None:
        return f"| {run_dir} | no colour field in the snapshots |"
    h = mix["history"]
    kl = max(range(len(h["t_plus"])), key=lambda i: h["liquid_in_gas"][i])
    path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else {}
    return (f"| {run_dir} | {mix['max_gas_in_liquid']} ({100 * mix['max_gas_in_liquid_fraction']:.2f} %) "
            f"at {mix['at_t_plus']:.2f} | {_fmt(mix['first_t_plus'], '.2f')} | "
            f"{h['liquid_in_gas'][kl]} ({100 * h['liquid_in_gas'][kl] / max(h['n_liquid'][kl], 1):.1f} %) "
            f"at {h['t_plus'][kl]:.2f} | {mix['n_liquid']} | "
            f"{_fmt(summary.get('breakup_time_plus'), '.2f')} | "
            f"{_fmt(summary.get('droplet_volume_over_initial'), '.3f')} |")


def main(argv):
    if not argv:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    print("| run | gas inside the liquid, max (of the liquid particles), t+ | first t+ | "
          "liquid with c~ < 0.5, max, t+ | liquid particles | break-up t+ | volume kept |")
    print("|---|---|---|---|---|---|---|")
    for d in argv:
        print(row(d))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
