"""Goals the explorer drives to, and the goals it has set aside (Yamauchi's inaccessible list)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np


class GoalKind(str, Enum):
    """What a goal is for; decides how it is followed (DESIGN §3)."""

    FRONTIER = "frontier"  # a frontier of the current grid, re-decided every replan period
    GATEWAY = "gateway"  # the next leg of a global path: cross a gateway, never re-planned
    FALLBACK = "fallback"  # a frontier planned over the whole map, followed to its end
    PROBE = (
        "probe"  # a frontier only a disc a cell smaller reaches: driven to once, never re-planned
    )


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
class SetAsidePlace:
    """A place goals were given up at: how often (`count`), the last reason, and how much of the
    map around it was known then (`known`): when that changes, the place is tried again."""

    x: float
    y: float
    kind: str
    reason: str
    count: int = 1
    known: int = -1
    active: bool = True


#: Counts the known cells of the map around a world point (x, y).
KnownProbe = Callable[[float, float], int]


@dataclass
class SetAside:
    """Goals given up: places and graph nodes (Yamauchi's inaccessible list, explore_lite's
    blacklist) — but nothing is given up for good on a local reason. A place is tried again when
    the map around it changes (`probe`), or when the run would otherwise end; only a place given
    up `max_tries` times is abandoned."""

    radius: float
    max_tries: int = 3
    probe: KnownProbe | None = None
    places: list[SetAsidePlace] = field(default_factory=list)
    nodes: set[str] = field(default_factory=set)

    def add_point(self, xy: tuple[float, float], kind: str, reason: str) -> None:
        """Give up the goal at `xy`; a place already set aside nearby counts once more."""
        x, y = float(xy[0]), float(xy[1])
        known = self.probe(x, y) if self.probe is not None else -1
        for p in self.places:
            if p.kind == kind and (p.x - x) ** 2 + (p.y - y) ** 2 < self.radius**2:
                p.count, p.reason, p.known, p.active = p.count + 1, reason, known, True
                return
        self.places.append(SetAsidePlace(x, y, kind, reason, known=known))

    def abandon(self, xy: tuple[float, float], kind: str, reason: str) -> None:
        """Give up the goal at `xy` for good (its place counts `max_tries` times)."""
        self.add_point(xy, kind, reason)
        for p in self.places:
            if p.kind == kind and (p.x - xy[0]) ** 2 + (p.y - xy[1]) ** 2 < self.radius**2:
                p.count = max(p.count, self.max_tries)

    def exhausted(self, p: SetAsidePlace) -> bool:
        return p.count >= self.max_tries

    def near(self, xy: np.ndarray, retry: bool = False) -> np.ndarray:
        """Mask of the rows of xy (k, 2) within `radius` of a place still set aside: active, or
        (with `retry`) abandoned for good. A place whose surroundings the map has learnt more
        of since it was set aside is active no more."""
        if not self.places or len(xy) == 0:
            return np.zeros(len(xy), dtype=bool)
        px = np.fromiter((p.x for p in self.places), dtype=np.float64, count=len(self.places))
        py = np.fromiter((p.y for p in self.places), dtype=np.float64, count=len(self.places))
        # (k, places) at once; only the places some row is near are asked whether they hold.
        close = ((xy[:, 0, None] - px) ** 2 + (xy[:, 1, None] - py) ** 2) < self.radius**2
        mask = np.zeros(len(xy), dtype=bool)
        for j in np.flatnonzero(close.any(axis=0)).tolist():
            if self.holds(self.places[j], retry):
                mask |= close[:, j]
        return mask

    def holds(self, p: SetAsidePlace, retry: bool) -> bool:
        """Whether `p` still excludes goals near it."""
        if self.exhausted(p):
            return True
        if retry or not p.active:
            return False
        if self.probe is not None and self.probe(p.x, p.y) != p.known:
            p.active = False  # the map around it changed: try it again
        return p.active

    def abandoned_near(self, xy: tuple[float, float]) -> SetAsidePlace | None:
        """The place abandoned for good within `radius` of `xy`, if any."""
        for p in self.places:
            if self.exhausted(p) and (p.x - xy[0]) ** 2 + (p.y - xy[1]) ** 2 < self.radius**2:
                return p
        return None

    def __len__(self) -> int:
        return len(self.places) + len(self.nodes)

    def as_list(self) -> list[dict[str, Any]]:
        return [
            {"x": round(p.x, 3), "y": round(p.y, 3), "kind": p.kind, "reason": p.reason,
             "times": p.count}
            for p in self.places
        ]  # fmt: skip


@dataclass
class Visits:
    """Arrivals per block of cells: a frontier reached again and again without going away
    cannot be resolved from where the planner takes the robot."""

    cell: float  # metres per cell
    block: int  # cells per block side
    counts: Counter[tuple[int, int]] = field(default_factory=Counter)
    costs: dict[tuple[int, int], float] = field(default_factory=dict)  # least path costs

    def block_of(self, xy: tuple[float, float]) -> tuple[int, int]:
        """The block holding the point `xy` (metres)."""
        return int(xy[0] / self.cell) // self.block, int(xy[1] / self.cell) // self.block

    def arrive(self, xy: tuple[float, float]) -> int:
        """Count an arrival at `xy`; returns the arrivals in its block so far."""
        k = self.block_of(xy)
        self.counts[k] += 1
        return self.counts[k]

    def nearer(self, xy: tuple[float, float], cost: float, by: float) -> bool:
        """Whether a path cost `cost` to `xy` is at least `by` below the least one noted in its
        block before (none noted: True); notes it."""
        k = self.block_of(xy)
        best = self.costs.get(k, math.inf)
        self.costs[k] = min(best, cost)
        return cost < best - by

    def near(self, xy: tuple[float, float]) -> int:
        """Arrivals counted in the block of `xy` and the 8 round it (nothing is counted)."""
        kx, ky = self.block_of(xy)
        return sum(self.counts.get((kx + dx, ky + dy), 0) for dx in (-1, 0, 1) for dy in (-1, 0, 1))
