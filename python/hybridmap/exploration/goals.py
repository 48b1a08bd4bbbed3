"""Goals the explorer drives to, and the goals it has set aside (Yamauchi's inaccessible list)."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np


class GoalKind(str, Enum):
    """What a goal is for; decides how it is followed (DESIGN §3)."""

    FRONTIER = "frontier"  # a frontier of the current grid, re-decided every replan period
    GATEWAY = "gateway"  # the next leg of a global path: cross a gateway, never re-planned
    FALLBACK = "fallback"  # a frontier planned over the whole map, followed to its end


@dataclass
class Goal:
    """A path to follow: its end `xy`, the world points `path` (k, 2), the frontier it serves
    (`look_at`), the gateway node it crosses and the global candidate it leads to."""

    kind: GoalKind
    xy: tuple[float, float]
    path: np.ndarray
    look_at: tuple[float, float] | None = None
    node: str | None = None
    target: str | None = None

    @classmethod
    def along(cls, kind: GoalKind, path: np.ndarray, **kw: Any) -> Goal:
        """The goal at the end of `path`."""
        xy = (float(path[-1, 0]), float(path[-1, 1])) if len(path) else (0.0, 0.0)
        return cls(kind, xy, path, **kw)

    def same_place(self, other: Goal | None, within: float) -> bool:
        """Whether `other` is a goal of the same kind within `within` metres (a re-decision
        that keeps the goal: its progress budget carries over)."""
        return (
            other is not None
            and self.kind == other.kind
            and math.hypot(self.xy[0] - other.xy[0], self.xy[1] - other.xy[1]) < within
        )


@dataclass
class SetAside:
    """Goals given up: places (never chosen again within `radius`) and graph nodes."""

    radius: float
    points: list[tuple[float, float, str, str]] = field(default_factory=list)
    nodes: set[str] = field(default_factory=set)

    def add_point(self, xy: tuple[float, float], kind: str, reason: str) -> None:
        self.points.append((float(xy[0]), float(xy[1]), kind, reason))

    def near(self, xy: np.ndarray) -> np.ndarray:
        """Mask of the rows of xy (k, 2) within `radius` of a set-aside point."""
        if not self.points or len(xy) == 0:
            return np.zeros(len(xy), dtype=bool)
        p = np.array([(a, b) for a, b, _, _ in self.points])
        d2 = ((xy[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)
        return (d2 < self.radius**2).any(axis=1)

    def __len__(self) -> int:
        return len(self.points) + len(self.nodes)

    def as_list(self) -> list[dict[str, Any]]:
        return [
            {"x": round(a, 3), "y": round(b, 3), "kind": k, "reason": r}
            for a, b, k, r in self.points
        ]


@dataclass
class Visits:
    """Arrivals per block of cells: a frontier reached again and again without going away
    cannot be resolved from where the planner takes the robot."""

    cell: float  # metres per cell
    block: int  # cells per block side
    counts: Counter[tuple[int, int]] = field(default_factory=Counter)

    def arrive(self, xy: tuple[float, float]) -> int:
        """Count an arrival at `xy`; returns the arrivals in its block so far."""
        k = (int(xy[0] / self.cell) // self.block, int(xy[1] / self.cell) // self.block)
        self.counts[k] += 1
        return self.counts[k]
