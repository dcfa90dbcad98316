"""Grasp files: read and parse ``tgq-grasp/1`` and ``/2`` (JSON or TOML, validated by the C++ core) and
write them back (JSON from the core, TOML from the core's JSON by the small writer here).
The format is ``docs/grasp-format.md``."""
from __future__ import annotations

import json
import math
from pathlib import Path

from . import _core

__all__ = ["parse_grasp", "read_grasp", "to_toml", "write_grasp"]


def read_grasp(path) -> _core.Grasp:
    """Read a ``tgq-grasp/1`` or ``/2`` file (.json or .toml) into a validated Grasp."""
    return _core.read_grasp(str(path))


def parse_grasp(text: str, format: str = "json") -> _core.Grasp:
    """Parse grasp text in ``format`` ("json" or "toml")."""
    return _core.parse_grasp(text, format)


def write_grasp(grasp: _core.Grasp, path) -> Path:
    """Write a grasp as JSON or TOML, chosen by the file extension."""
    path = Path(path)
    text = grasp.to_json()
    if path.suffix == ".toml":
        text = to_toml(json.loads(text))
    elif path.suffix != ".json":
        raise _core.InvalidInputError(f"path: expected a .json or .toml file name, got {str(path)!r}")
    path.write_text(text)
    return path


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        # repr is the shortest round-tripping form and valid TOML for finite values.
        if not math.isfinite(value):
            raise ValueError(f"cannot write non-finite number {value} to TOML")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string accepts JSON's escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):  # an inline table (a finger's shared_moment_arms)
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def to_toml(data: dict) -> str:
    """TOML text of a grasp dict: scalars and arrays at the top, then tables, then arrays of
    tables, whose tables of arrays are written inline (all the structure tgq-grasp/1 and /2
    use; deeper nesting is not supported)."""
    lines, tables, table_arrays = [], [], []
    for key, value in data.items():
        if isinstance(value, dict):
            tables.append((key, value))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            table_arrays.append((key, value))
        else:
            lines.append(f"{key} = {_toml_value(value)}")

    def body(table):
        for k, v in table.items():
            if isinstance(v, dict) and any(isinstance(x, dict) for x in v.values()):
                raise TypeError(f"nested table {k!r} is not supported")
            lines.append(f"{k} = {_toml_value(v)}")

    for key, table in tables:
        lines += ["", f"[{key}]"]
        body(table)
    for key, items in table_arrays:
        for table in items:
            lines += ["", f"[[{key}]]"]
            body(table)
    return "\n".join(lines) + "\n"
