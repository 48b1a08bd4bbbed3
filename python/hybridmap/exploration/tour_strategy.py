"""The tour strategy (DESIGN §7, ``--strategy tour``): candidates ordered as an open
travelling-salesman path from the robot, the first one driven to.

Two levels, as TARE (Cao et al., RSS 2021) keeps a dense local and a sparse global one:

* **Frontiers** (the current grid's with the hybrid map, the whole map's with the global grid):
  each reachable frontier goal is a candidate, its travel costs are the local planner's
  (``costmatrix.CostCache``: one search per new or moved candidate, rows kept by candidate id
  while the patch stays the same). As FUEL (Zhou et al., RA-L 2021) tracks its frontier
  clusters, a goal within ``tour.track_cells`` of one of the last decision keeps its id, so its
  costs and its place in the tour are kept.
* **Graph candidates** (hybrid map): unexplored gateways and areas with frontiers, their costs
  the graph distances (``TopologicalMap.pairwise_distances``) and the robot's the distance
  along the graph from its area.

Each level keeps its :class:`~hybridmap.tour.TourSolver`: the order is re-solved only when the
candidate set changes and kept unless a fresh one is clearly shorter (hysteresis). A frontier
the laser has seen on the way is no longer a candidate at the next decision: it drops out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..config import ExplorationConfig
from ..costmatrix import CostCache
from ..planning import PatchPlanner
from ..tour import TourParams, TourSolver
from .frontiers import FrontierOption
from .strategies import Candidate, PairwiseCosts, Pose, cheapest


class GoalTracker:
    """Stable ids for goal cells across decisions: pairs (new cell, cell of the previous call)
    within `tolerance` cells (in x and y) are matched closest first, each cell and each old id
    at most once; an unmatched cell gets a new id."""

    def __init__(self, tolerance: int) -> None:
        self.tolerance = tolerance
        self.last: dict[int, tuple[int, int]] = {}
        self.next_id = 0

    def reset(self) -> None:
        self.last = {}

    def ids(self, cells: Sequence[tuple[int, int]]) -> list[int]:
        prev_ids = list(self.last)
        out: list[int | None] = [None] * len(cells)
        if prev_ids and cells:
            new = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
            old = np.asarray([self.last[i] for i in prev_ids], dtype=np.int64).reshape(-1, 2)
            d = np.max(np.abs(new[:, None, :] - old[None, :, :]), axis=2)
            rows, cols = np.nonzero(d <= self.tolerance)
            used: set[int] = set()
            for k in np.lexsort((cols, rows, d[rows, cols])):
                i, j = int(rows[k]), int(cols[k])
                if out[i] is None and j not in used:
                    out[i] = prev_ids[j]
                    used.add(j)
        for i, v in enumerate(out):
            if v is None:
                out[i] = self.next_id
                self.next_id += 1
        ids = [int(v) for v in out if v is not None]
        self.last = dict(zip(ids, cells))
        return ids


class TourStrategy:
    """Frontiers and graph candidates in the order of an open TSP path from the robot."""

    name = "tour"
    #: The frontier being driven to stays the goal while it is a candidate
    #: (``Explorer.goal_holds`` may then skip a decision).
    keeps_target = True

    def __init__(self, cfg: ExplorationConfig) -> None:
        tc = cfg.tour
        params = TourParams(improve_factor=tc.improve_factor, backend=tc.backend)
        self.frontier_tour = TourSolver(params)
        self.candidate_tour = TourSolver(params)
        self.tour_cfg = tc
        self.tracker = GoalTracker(tc.track_cells)
        self.costs = self._fresh_costs()
        self.patch_key: tuple[tuple[int, int], tuple[int, ...]] | None = None
        self.target: int | None = None  # id of the frontier being driven to

    def _fresh_costs(self) -> CostCache:
        tc = self.tour_cfg
        return CostCache(snap_radius=0, max_age=tc.max_age, tolerance=tc.track_cells)

    def _same_patch(self, planner: PatchPlanner) -> None:
        """Costs are path costs inside one patch: on another patch (a new grid, a grown map)
        they are measured afresh. Ids and the kept order stay: a frontier still in view keeps
        its place in the tour."""
        key = (planner.origin, tuple(planner.shape))
        if key != self.patch_key:
            self.patch_key = key
            self.costs = self._fresh_costs()

    def pick_frontier(
        self,
        options: Sequence[FrontierOption],
        pose: Pose,
        planner: PatchPlanner | None = None,
    ) -> FrontierOption | None:
        if planner is None or not planner.inside or not options:
            return cheapest(options)
        if len(options) == 1:  # no tour to solve; the one frontier becomes the target
            self.target = self.tracker.ids([options[0].cell])[0]
            return options[0]
        self._same_patch(planner)
        # Two frontier groups may share their nearest reachable cell: one candidate each cell.
        by_cell: dict[tuple[int, int], FrontierOption] = {}
        for o in options:
            if o.cell not in by_cell or o.size > by_cell[o.cell].size:
                by_cell[o.cell] = o
        cells = list(by_cell)
        ids = self.tracker.ids(cells)
        # (the robot's search stays the planner's last one: paths are read from it)
        cc = self.costs.update(
            planner.planner, planner.start, dict(zip(ids, cells)), robot_costs=planner.costs
        )
        gains = np.asarray([by_cell[c].size for c in cells], dtype=np.float64)
        tour = self.frontier_tour.update(cc.ids, cc.start, cc.matrix, gains)
        if not tour.order:
            self.target = None
            return cheapest(options)
        # The frontier being driven to stays the goal while it is a candidate (reachable, not
        # seen yet): the tour decides what comes after it, not whether to turn away from it.
        target = self.target
        if target is None or target not in tour.order:  # (the order holds ids of this call)
            target = int(tour.order[0])  # type: ignore[call-overload]
        self.target = target
        return by_cell[cells[ids.index(target)]]

    def pick_candidate(
        self,
        candidates: Sequence[Candidate],
        pose: Pose,
        pairwise: PairwiseCosts | None = None,
    ) -> Candidate | None:
        if not candidates:
            return None
        if pairwise is None or len(candidates) == 1:
            return min(candidates, key=lambda c: c.graph_distance)
        nodes = [c.node for c in candidates]
        start = np.asarray([c.graph_distance for c in candidates], dtype=np.float64)
        tour = self.candidate_tour.update(nodes, start, pairwise(nodes))
        if not tour.order:
            return min(candidates, key=lambda c: c.graph_distance)
        return candidates[nodes.index(str(tour.order[0]))]  # the order holds the node ids


__all__ = ["GoalTracker", "TourStrategy"]
