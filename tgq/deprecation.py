"""Old spellings of renamed names: each keeps working for one release with a
``DeprecationWarning`` that says what to use instead (CHANGELOG.md lists them)."""
from __future__ import annotations

import warnings

__all__ = ["renamed_attribute", "warn_renamed"]


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated in favour of ``new``."""
    warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=stacklevel)


def renamed_attribute(old: str, new: str):
    """A read-only property ``old`` of a class that returns ``self.new`` with a warning."""

    def get(self):
        warn_renamed(f"{type(self).__name__}.{old}", f".{new}")
        return getattr(self, new)

    return property(get, doc=f"Deprecated spelling of ``{new}``.")
