"""The one parser every test reads tgq's JSON output with: RFC 8259 JSON, so NaN, Infinity
and -Infinity (which Python's json module accepts by default) are errors."""
from __future__ import annotations

import json


def _refuse(name):
    raise ValueError(f"not JSON: {name} (a number without a value must be null)")


def loads(text: str):
    """``json.loads`` that raises ``ValueError`` on NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_refuse)
