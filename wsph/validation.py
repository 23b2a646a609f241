"""Input errors that name the offending field, and the number checks every model class uses.

:class:`SceneError` is raised by scene, material and condition validation; its message starts
with the dotted name of the field (``bodies[0].material.gamma: must be > 1``).
"""

from __future__ import annotations

import math


class SceneError(ValueError):
    """Invalid scene input. ``field`` is the dotted name of the offending field."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


def _positive(value, name: str, allow_zero: bool = False):
    """``float(value)``, checked finite and > 0 (>= 0 with ``allow_zero``); else :class:`SceneError` on ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SceneError(name, f"must be a number (got {value!r})") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise SceneError(name, f"must be {'>= 0' if allow_zero else '> 0'} and finite (got {value!r})")
    return v
