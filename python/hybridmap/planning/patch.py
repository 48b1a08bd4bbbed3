"""One C++ planner search per patch: costs and paths from one start to many goals."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ..config import ExplorationConfig

#: Safety-band weight of a probe's search (`shrink`): a cell below the normal disc's limit
#: costs hundreds of free ones, so a probe's path takes a narrow place only where no way
#: round it exists (a narrow place the robot cannot pass, on the way, would end the probe).
PROBE_W_SAFETY = 1000.0


class PatchPlanner:
    """One C++ LocalPlanner search on a patch; costs and paths to many goals at once."""

    def __init__(
        self,
        patch: np.ndarray,
        origin: tuple[int, int],
        cell: float,
        cfg: ExplorationConfig,
        model: Any,
        grid_rect: tuple[int, int, int, int] | None,
        start_cell: tuple[int, int],
        turn_penalty: bool = True,
        closed: np.ndarray | None = None,
        passed: np.ndarray | None = None,
        shrink: float = 0.0,
    ) -> None:
        """`turn_penalty` False: no zigzag term (w_turn = 0), a search over cells instead of
        (cell, heading) states, about half the time. `closed`: world points (k, 2) of passages
        the robot failed to get through (`Explorer.close_bottleneck`); the search treats the
        3 x 3 cells round each as occupied (the patch itself, read for frontiers, is kept).
        `passed`: global cells (k, 2) the robot's centre has been in (`Trail`); those not
        occupied (nor closed) are traversable whatever their clearance. `shrink`: metres off
        the disc's hard limit (a probe through a passage the map may draw too narrow)."""
        p = cfg.planner
        params = _core.PlannerParams()
        # Narrow passages: the disc must fit with the clearance VFH+ keeps there (radius +
        # vfh_safety), the safety distance is a cost band. Else plan with the clearance VFH+
        # keeps everywhere (radius + safety).
        if cfg.narrow_passages:
            params.robot_radius = cfg.robot.radius + cfg.vfh_safety - cfg.plan_cell_allowance * cell
            params.safety_margin = cfg.safety_distance
            params.w_safety = p.w_safety
        else:
            params.robot_radius = cfg.robot.radius + cfg.safety_distance
        if shrink > 0.0:
            # A probe: the disc `shrink` smaller, and the band it gains costs as much as the
            # safety band at its steepest, so the path takes a narrow place only where it must.
            params.robot_radius = max(0.0, params.robot_radius - shrink)
            params.safety_margin += shrink
            params.w_safety = max(params.w_safety, PROBE_W_SAFETY)
        params.w_turn = p.w_turn if turn_penalty else 0.0
        params.w_obstacle = p.w_obstacle
        params.obstacle_influence = p.obstacle_influence
        params.w_edge = p.w_edge if grid_rect is not None else 0.0
        params.edge_margin = p.edge_margin
        self.origin = origin
        self.cell = cell
        self.patch = patch
        self.shape = patch.shape
        self.grid = patch if closed is None else close_cells(patch, origin, cell, closed, model)
        self.planner = _core.LocalPlanner(self.grid, origin, cell, params, grid_rect, model)
        if passed is not None and len(passed):
            x, y = passed[:, 0] - origin[0], passed[:, 1] - origin[1]
            inside = (x >= 0) & (y >= 0) & (x < self.shape[1]) & (y < self.shape[0])
            if inside.any():
                self.planner.open_cells(passed[inside])
        self.start = start_cell
        self.inside = self._inside(start_cell)
        if self.inside:
            self.planner.search(start_cell)
            self.costs = np.asarray(self.planner.costs())
        else:
            self.costs = np.full(self.shape, np.inf)

    def _inside(self, c: tuple[int, int]) -> bool:
        x, y = c[0] - self.origin[0], c[1] - self.origin[1]
        return bool(0 <= x < self.shape[1] and 0 <= y < self.shape[0])

    def cost_at(self, cells: np.ndarray) -> np.ndarray:
        """Costs of global cells (k, 2); inf outside the patch or unreachable."""
        if len(cells) == 0:
            return np.zeros(0)
        cx = cells[:, 0] - self.origin[0]
        cy = cells[:, 1] - self.origin[1]
        ok = (cx >= 0) & (cy >= 0) & (cx < self.shape[1]) & (cy < self.shape[0])
        out = np.full(len(cells), np.inf)
        out[ok] = self.costs[cy[ok], cx[ok]]
        return out

    def best_near(
        self,
        cell: tuple[int, int],
        radius_cells: int,
        region: tuple[int, int, int, int] | None = None,
    ) -> tuple[float, tuple[int, int] | None]:
        """Cheapest reachable cell within a disc around `cell` (cost plus twice the distance to
        it), optionally only inside `region` (x0, y0, w, h in patch columns/rows); the first in
        row-major order on ties (LocalPlanner.best_near)."""
        if not self.inside:
            return math.inf, None
        score, best = self.planner.best_near(cell, radius_cells, region)
        return float(score), best

    def path_world(self, goal: tuple[int, int]) -> np.ndarray:
        cells = np.asarray(self.planner.path(goal), dtype=np.float64).reshape(-1, 2)
        return (cells + 0.5) * self.cell


def close_cells(
    patch: np.ndarray, origin: tuple[int, int], cell: float, points: np.ndarray, model: Any
) -> np.ndarray:
    """`patch` with the 3 x 3 cells round each world point of `points` (k, 2) set to the
    model's most occupied log-odds: a copy when any falls inside, else `patch` itself."""
    if len(points) == 0:
        return patch
    c = np.floor(np.asarray(points, dtype=np.float64) / cell).astype(np.int64)
    off = np.array([(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
    cells = (c[:, None, :] + off[None, :, :]).reshape(-1, 2) - np.asarray(origin)
    h, w = patch.shape
    ok = (cells[:, 0] >= 0) & (cells[:, 1] >= 0) & (cells[:, 0] < w) & (cells[:, 1] < h)
    if not ok.any():
        return patch
    out = np.array(patch, dtype=np.float32, order="C", copy=True)
    out[cells[ok, 1], cells[ok, 0]] = model.clamp_max
    return out


class Trail:
    """The map cells the robot's centre has been in, each once, in the order first entered. Its
    disc fitted there, so the planners may cross them whatever the clearance the map shows (a
    gap the robot got through stays a way back when the map later draws it too narrow)."""

    def __init__(self, cell: float) -> None:
        self.cell = cell
        self._seen: set[tuple[int, int]] = set()
        self._buf = np.zeros((256, 2), dtype=np.int64)
        self._n = 0
        self._last: tuple[int, int] | None = None

    def __len__(self) -> int:
        return self._n

    def extend(self, xy: np.ndarray) -> None:
        """Add the cells of world points `xy` (k, >= 2; poses are fine)."""
        if len(xy) == 0:
            return
        c = np.floor(np.asarray(xy, dtype=np.float64)[:, :2] / self.cell).astype(np.int64)
        keep = np.ones(len(c), dtype=bool)
        keep[1:] = np.any(c[1:] != c[:-1], axis=1)  # (consecutive repeats: the usual case)
        for gx, gy in c[keep].tolist():
            k = (gx, gy)
            if k == self._last or k in self._seen:
                self._last = k
                continue
            self._seen.add(k)
            self._last = k
            if self._n == len(self._buf):
                self._buf = np.concatenate([self._buf, np.zeros_like(self._buf)])
            self._buf[self._n] = k
            self._n += 1

    def cells(self) -> np.ndarray | None:
        """The cells (k, 2) for `PatchPlanner(passed=)`, or None when there are none."""
        return self._buf[: self._n] if self._n else None


def any_near(points: list[tuple[float, float]], xy: tuple[float, float], within: float) -> bool:
    """Whether one of `points` lies within `within` metres of `xy`."""
    return any(math.hypot(xy[0] - q[0], xy[1] - q[1]) < within for q in points)


@dataclass
class ClosedPassages:
    """Narrow passages the robot failed to get through (`Explorer.close_bottleneck`): closed to
    the planners until the final sweep opens them all again. `version` changes with every
    change, for the planners' caches; one object is shared by the explorer and its topology
    updater."""

    points: list[tuple[float, float]] = field(default_factory=list)
    reopened: list[tuple[float, float]] = field(default_factory=list)
    # Passages left open once because they were the only way to the goal (`kept_open_near`).
    kept_open: list[tuple[float, float]] = field(default_factory=list)
    # Passages the laser measured narrower than the robot (`Explorer.measure`): closed
    # for good, never reopened.
    measured: list[tuple[float, float]] = field(default_factory=list)
    version: int = 0

    def __bool__(self) -> bool:
        return bool(self.points)

    def seen_near(self, xy: tuple[float, float], within: float) -> bool:
        """Whether a passage closed now or before lies within `within` metres of `xy`."""
        return any_near(self.points + self.reopened, xy, within)

    def kept_open_near(self, xy: tuple[float, float], within: float) -> bool:
        """Whether a passage within `within` metres of `xy` was kept open before."""
        return any_near(self.kept_open, xy, within)

    def add(self, xy: tuple[float, float]) -> None:
        self.points.append(xy)
        self.version += 1

    def drop_last(self) -> None:
        self.points.pop()
        self.version += 1

    def keep_open(self) -> None:
        """Undo the last `add`: that passage was the only way, it stays open this time."""
        self.kept_open.append(self.points[-1])
        self.drop_last()

    def close_measured(self, xy: tuple[float, float]) -> None:
        """Close, for good, a passage the laser measured narrower than the robot."""
        self.measured.append(xy)
        self.version += 1

    def reopen_all(self) -> None:
        """Open every closed passage again, for good (none is closed twice)."""
        self.reopened += self.points
        self.points = []
        self.version += 1

    def array(self) -> np.ndarray | None:
        """The closed passages as world points (k, 2) for `PatchPlanner(closed=)`, or None."""
        pts = self.points + self.measured
        return np.asarray(pts, dtype=np.float64) if pts else None

    def records(self) -> list[dict[str, Any]]:
        """For stats.json: {x, y, reopened} of every passage closed in the run (`measured`
        for the ones the laser measured narrower than the robot)."""
        return [
            {"x": round(x, 3), "y": round(y, 3), "reopened": again}
            for pts, again in ((self.points, False), (self.reopened, True))
            for x, y in pts
        ] + [{"x": round(x, 3), "y": round(y, 3), "measured": True} for x, y in self.measured]
