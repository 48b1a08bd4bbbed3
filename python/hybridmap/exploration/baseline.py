"""The global-grid baseline's explorer: frontiers over one dense grid (Yamauchi), Dijkstra over
the whole grid, the same robot, laser and VFH+ (DESIGN §4)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..config import ExplorationConfig
from ..planning import PatchPlanner
from .explorer import Explorer, Pose
from .goals import Goal, GoalKind
from .machine import Moves, State


class GlobalExplorer(Explorer):
    """Each decision searches the whole dense grid from the robot and lets the strategy pick
    among every reachable frontier (nearest, or explore_lite's cost)."""

    name = "global"

    def __init__(
        self, dense: Any, model: Any, cfg: ExplorationConfig, clock: Callable[[], float]
    ) -> None:
        super().__init__(cfg, clock)
        self.dense = dense
        self.model = model

    def whole_map_search(
        self, pose: Pose, shrink: float = 0.0
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        arr = np.asarray(self.dense.array())
        o = self.dense.origin
        origin = (int(o[0]), int(o[1]))
        start = self.dense.world_to_cell(pose[0], pose[1])
        planner = PatchPlanner(
            arr, origin, self.cell, self.cfg, self.model, None, (int(start[0]), int(start[1])),
            closed=self.closed.array(), passed=self.trail.cells(), shrink=shrink,
        )  # fmt: skip
        return planner, arr, origin

    def decide(self, moves: Moves, pose: Pose) -> None:
        planner, arr, origin = self.whole_map_search(pose)
        choice = self.frontier_goal(planner, arr, origin, None, self.model, pose)
        if choice is None:
            self.sweep(moves, pose, planner, arr, origin)
            return
        cell, look = choice
        self.goal = Goal.along(GoalKind.FRONTIER, planner.path_world(cell), look_at=look)
        moves.to(State.MOVING_LOCAL, f"frontier ({self.strategy.name})")

    def map_patch(self, origin: tuple[int, int], side: int) -> np.ndarray:
        return np.asarray(self.dense.patch(origin, side, side))

    def model_of(self) -> Any:
        return self.model
