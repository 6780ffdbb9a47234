"""The case-file schema machinery: typed keys, validation, one-message errors.

A case (and each scene's own block) is a tree of :class:`Key`. Validation
fills defaults and raises :class:`CaseError` with one message naming the key,
the value and what is allowed.
"""
from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass
from typing import Any

import yaml

REQUIRED = object()


class CaseError(ValueError):
    """A case file problem: the message names the key, the value and what is allowed."""


@dataclass(frozen=True)
class Key:
    kind: str                      # int | float | str | bool | floats | strs
    default: Any
    check: Any = None              # callable(value) -> bool
    allowed: str = ""              # human text of what is allowed
    nullable: bool = False
    choices: tuple = ()


def positive(v):
    return v > 0


def nonnegative(v):
    return v >= 0



def fmt(v):
    if isinstance(v, str):
        return repr(v)
    return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()


def _coerce(path, key: Key, value):
    if value is None:
        if key.nullable:
            return None
        raise CaseError(f"case key '{path}': value null is not allowed; expected {kind_text(key)}")
    k = key.kind
    ok = True
    if k == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
        if not ok and isinstance(value, float) and value.is_integer():
            value, ok = int(value), True
    elif k == "float":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
        if ok and not math.isfinite(value):
            raise CaseError(f"case key '{path}': value {value} is not finite; expected {kind_text(key)}")
    elif k == "str":
        ok = isinstance(value, str)
    elif k == "bool":
        ok = isinstance(value, bool)
    elif k == "floats":
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(e, (int, float)) and not isinstance(e, bool) for e in value)
        value = [float(e) for e in value] if ok else value
    elif k == "strs":
        ok = isinstance(value, (list, tuple)) and all(isinstance(e, str) for e in value)
        value = list(value) if ok else value
    if not ok:
        raise CaseError(f"case key '{path}': value {fmt(value)} has the wrong type; "
                        f"expected {kind_text(key)}")
    if key.choices and value not in key.choices:
        raise CaseError(f"case key '{path}': value {fmt(value)} is not allowed; "
                        f"choose one of {', '.join(map(str, key.choices))}")
    if key.check is not None and not key.check(value):
        raise CaseError(f"case key '{path}': value {fmt(value)} is out of range; allowed: {key.allowed}")
    return value


def kind_text(key):
    text = {"int": "an integer", "float": "a number", "str": "a string", "bool": "true or false",
            "floats": "a list of numbers", "strs": "a list of strings"}[key.kind]
    if key.allowed:
        text += f" ({key.allowed})"
    if key.choices:
        text = "one of " + ", ".join(map(str, key.choices))
    return text


def _suggest(path, name, valid):
    lower = {v.lower(): v for v in valid}
    close = [lower[c] for c in difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.5)]
    if not close:   # 'Reynolds' -> 'Re': a valid key that starts the given one
        close = [v for v in sorted(valid, key=len, reverse=True) if name.lower().startswith(v.lower())]
    hint = f"; did you mean '{path}{close[0]}'?" if close else ""
    return (f"unknown case key '{path}{name}'{hint} allowed keys"
            f"{' under ' + path.rstrip('.') if path else ''}: {', '.join(sorted(valid))}")


def validate_block(raw, schema, path=""):
    if not isinstance(raw, dict):
        raise CaseError(f"case key '{path.rstrip('.') or '<top>'}': value {fmt(raw)} "
                        "must be a mapping of keys")
    out = {}
    for name in raw:
        if not isinstance(name, str) or name not in schema:
            raise CaseError(_suggest(path, str(name), schema))
    for name, spec in schema.items():
        full = path + name
        if isinstance(spec, dict):
            out[name] = validate_block(raw.get(name) or {}, spec, full + ".")
        elif name in raw:
            out[name] = _coerce(full, spec, raw[name])
        elif spec.default is REQUIRED:
            raise CaseError(f"case key '{full}' is required; expected {kind_text(spec)}")
        else:
            out[name] = copy.deepcopy(spec.default)
    return out
