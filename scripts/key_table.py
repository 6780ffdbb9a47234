"""Print the case-file key table of README.md, generated from the schema.

    python scripts/key_table.py           # print the markdown table
    python scripts/key_table.py --write   # rewrite README.md between the markers

The table has one row per block of ``parsph.case.SCHEMA`` (the top-level keys
first, then resolution, flow, time, output, checkpoint) followed by one row per
scene block (``parsph.scenes.SCENE_MODULES[name].BLOCK``). Each key is listed as
``name`` (default; what is allowed). A ``flow`` key that only some scenes take
names them. tests/unit/test_docs.py fails when README.md's table differs.
"""
from __future__ import annotations

import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

README = os.path.join(ROOT, "README.md")
START = "<!-- key-table:start -->"
END = "<!-- key-table:end -->"


def _value(v):
    """A default as it is written in a case file."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(e) for e in v) + "]"
    return str(v)


def _key(name, key, scenes=None):
    from parsph.schema import REQUIRED

    default = "required" if key.default is REQUIRED else _value(key.default)
    parts = [default]
    if key.choices:
        parts.append("one of " + ", ".join(_value(c) for c in key.choices))
    elif key.allowed:
        parts.append(key.allowed)
    if scenes:
        parts.append("scenes: " + ", ".join(scenes))
    text = "; ".join(parts).replace("|", "\\|")
    return f"`{name}` ({text})"


def rows():
    """(block, cell) pairs of the table."""
    from parsph.case import SCHEMA
    from parsph.scenes import SCENE_MODULES

    top = [_key(n, k) for n, k in SCHEMA.items() if not isinstance(k, dict)]
    out = [("(top level)", ", ".join(top))]
    for block, spec in SCHEMA.items():
        if not isinstance(spec, dict) or block in SCENE_MODULES:
            continue
        cells = []
        for name, key in spec.items():
            scenes = None
            if block == "flow":
                takers = [s for s, m in SCENE_MODULES.items() if name in m.FLOW_KEYS]
                if len(takers) < len(SCENE_MODULES):
                    scenes = takers
            cells.append(_key(name, key, scenes))
        out.append((f"`{block}`", ", ".join(cells)))
    for name, module in SCENE_MODULES.items():
        cells = [_key(k, key) for k, key in module.BLOCK.items()]
        out.append((f"`{name}`", ", ".join(cells)))
    return out


def table():
    """The markdown table (no trailing newline)."""
    lines = ["| block | keys (default) |", "|---|---|"]
    lines += [f"| {block} | {cell} |" for block, cell in rows()]
    return "\n".join(lines)


def readme_table(text):
    """The table between the markers of README text, or None when a marker is missing."""
    if START not in text or END not in text:
        return None
    return text.split(START, 1)[1].split(END, 1)[0].strip("\n")


def rewrite(text):
    """README text with the generated table between the markers."""
    if START not in text or END not in text:
        raise SystemExit(f"README.md has no {START} ... {END} markers")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{START}\n{table()}\n{END}{tail}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="rewrite README.md between the markers")
    args = ap.parse_args(argv)
    if not args.write:
        print(table())
        return 0
    with open(README) as fh:
        text = fh.read()
    new = rewrite(text)
    if new != text:
        with open(README, "w") as fh:
            fh.write(new)
        print("README.md: key table rewritten")
    else:
        print("README.md: key table up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
