"""Where a benchmark writes its figures: a dated, untracked file per run.

``benchmarks/runs/<date>-<commit>.json`` (``benchmarks/runs/`` is ignored by
git), so ``make bench`` never rewrites a tracked file; ``benchmarks/results.json``
holds the figures recorded in the documentation.
"""
import datetime
import os
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))


def default_path():
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, cwd=HERE).stdout.strip() or "nogit"
    except OSError:
        commit = "nogit"
    day = datetime.date.today().isoformat()
    os.makedirs(os.path.join(HERE, "runs"), exist_ok=True)
    return os.path.join(HERE, "runs", f"{day}-{commit}.json")


def write_record(key, value, path=None):
    """Merge ``{key: value}`` into the dated record (``default_path``) and return its path.

    The value is stamped with ``recorded_at`` (UTC). A second invocation on the
    same day and commit does not lose the first: an entry already under ``key``
    moves to ``earlier[key]`` (a list, oldest first) before the new one is written.
    """
    import json

    path = path or default_path()
    db = {}
    if os.path.exists(path):
        with open(path) as fh:
            db = json.load(fh)
    if key in db:
        db.setdefault("earlier", {}).setdefault(key, []).append(db[key])
    if isinstance(value, dict):
        stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        value = {**value, "recorded_at": stamp}
    db[key] = value
    with open(path, "w") as fh:
        json.dump(db, fh, indent=2)
    return path
