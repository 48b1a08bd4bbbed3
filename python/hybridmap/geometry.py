"""Small plane-geometry helpers shared by the Python modules."""

from __future__ import annotations

import math


def wrap_angle(a: float) -> float:
    """`a` wrapped into [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi
