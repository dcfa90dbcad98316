"""Paths of numeric inputs in a tgq-grasp/1 document: ``fingers[0].max_tensions[2]``.

One spelling for the inputs everywhere (sensitivities, ``tgq optimize --vary``): the keys
and indices of the grasp file, joined as they would be written in Python.
"""
from __future__ import annotations

import json
import re
from typing import Any, List, Mapping, Union

from . import _core

__all__ = ["parse_path", "get_path", "set_path", "with_inputs", "expand_pattern"]

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+|\*)\]|\.")

Key = Union[str, int]


def parse_path(path: str) -> List[Key]:
    """``"fingers[0].dh[1][0]"`` -> ``["fingers", 0, "dh", 1, 0]`` (``*`` stays a string)."""
    keys: List[Key] = []
    pos = 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if not m or m.end() == pos:
            raise _core.InvalidInputError(f"path: expected names and [index] parts such as "
                                          f"'fingers[0].max_tensions[1]', got {path!r}")
        if m.group(1):
            keys.append(m.group(1))
        elif m.group(2):
            keys.append("*" if m.group(2) == "*" else int(m.group(2)))
        pos = m.end()
    if not keys:
        raise _core.InvalidInputError(f"path: expected a non-empty path, got {path!r}")
    return keys


def _step(node: Any, key: Key, path: str):
    try:
        return node[key]
    except (KeyError, IndexError, TypeError):
        raise _core.InvalidInputError(f"path: {path!r} does not name a number of this grasp "
                                      f"(no {key!r} there)") from None


def _fill_defaults(data: dict, keys: List[Key]) -> None:
    # min_tensions is optional in the file and means zeros; a path into it still names an input.
    if len(keys) >= 3 and keys[0] == "fingers" and keys[2] == "min_tensions" and isinstance(keys[1], int):
        fingers = data.get("fingers", [])
        if 0 <= keys[1] < len(fingers) and "min_tensions" not in fingers[keys[1]]:
            fingers[keys[1]]["min_tensions"] = [0.0] * len(fingers[keys[1]].get("max_tensions", []))


def get_path(data: Mapping, path: str) -> float:
    """The number at ``path`` in a grasp document (a dict as read from JSON)."""
    keys = parse_path(path)
    if isinstance(data, dict):
        _fill_defaults(data, keys)
    node: Any = data
    for k in keys:
        node = _step(node, k, path)
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        raise _core.InvalidInputError(f"path: {path!r} names a {type(node).__name__}, expected a number")
    return float(node)


def set_path(data: dict, path: str, value: float) -> None:
    """Set the number at ``path`` in a grasp document, in place."""
    keys = parse_path(path)
    _fill_defaults(data, keys)
    node: Any = data
    for k in keys[:-1]:
        node = _step(node, k, path)
    old = _step(node, keys[-1], path)
    if isinstance(old, bool) or not isinstance(old, (int, float)):
        raise _core.InvalidInputError(f"path: {path!r} names a {type(old).__name__}, expected a number")
    node[keys[-1]] = float(value)


def expand_pattern(data: Mapping, pattern: str, what: str = "vary") -> List[str]:
    """Every numeric path matching ``pattern``, where ``[*]`` matches any index and a path
    that ends at an array or table matches every number below it:
    ``fingers[*].max_tensions`` -> ``fingers[0].max_tensions[0]``, ...
    ``what`` names the argument in the error raised when nothing matches.
    """
    keys = parse_path(pattern)
    out: List[str] = []

    def name(prefix: str, k: Key) -> str:
        return f"{prefix}[{k}]" if isinstance(k, int) else (f"{prefix}.{k}" if prefix else k)

    def walk(node: Any, rest: List[Key], prefix: str):
        if not rest:
            if isinstance(node, bool):
                return
            if isinstance(node, (int, float)):
                out.append(prefix)
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, [], f"{prefix}[{i}]")
            elif isinstance(node, dict):
                for k, v in node.items():
                    walk(v, [], f"{prefix}.{k}")
            return
        k, tail = rest[0], rest[1:]
        if k == "*":
            if isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, tail, f"{prefix}[{i}]")
            return
        if isinstance(node, dict) and isinstance(k, str) and k in node:
            walk(node[k], tail, name(prefix, k))
        elif isinstance(node, list) and isinstance(k, int) and 0 <= k < len(node):
            walk(node[k], tail, name(prefix, k))

    walk(data, keys, "")
    if not out:
        raise _core.InvalidInputError(f"{what}: {pattern!r} matches no number of this grasp")
    return out


def with_inputs(grasp, values: Mapping[str, float]):
    """A copy of ``grasp`` (a tgq.Grasp) with the numbers at the given paths replaced."""
    data = json.loads(grasp.to_json())
    for path, value in values.items():
        set_path(data, path, value)
    return _core.parse_grasp(json.dumps(data), "json")
