"""Planning on the maps: one C++ planner search per patch, and the topology updates that
need it (gateway reachability from the robot, paper §II-C)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from .config import ExplorationConfig

_OUTWARD = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}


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
    ) -> None:
        """`turn_penalty` False: no zigzag term (w_turn = 0), a search over cells instead of
        (cell, heading) states, about half the time."""
        p = cfg.planner
        params = _core.PlannerParams()
        # Narrow passages: the disc must fit, the safety distance is a cost band. Else plan with
        # the clearance VFH+ keeps (radius + safety).
        if cfg.narrow_passages:
            params.robot_radius = cfg.robot.radius
            params.safety_margin = cfg.safety_distance
            params.w_safety = p.w_safety
        else:
            params.robot_radius = cfg.robot.radius + cfg.safety_distance
        params.w_turn = p.w_turn if turn_penalty else 0.0
        params.w_obstacle = p.w_obstacle
        params.obstacle_influence = p.obstacle_influence
        params.w_edge = p.w_edge if grid_rect is not None else 0.0
        params.edge_margin = p.edge_margin
        self.origin = origin
        self.cell = cell
        self.patch = patch
        self.shape = patch.shape
        self.planner = _core.LocalPlanner(
            patch, origin, cell, params, grid_rect, model.p_free, model.p_occupied
        )
        self.start = start_cell
        self.inside = self._inside(start_cell)
        if self.inside:
            self.planner.search(start_cell)
            self.costs = np.asarray(self.planner.costs())
        else:
            self.costs = np.full(self.shape, np.inf)

    def _inside(self, c: tuple[int, int]) -> bool:
        x, y = c[0] - self.origin[0], c[1] - self.origin[1]
        return 0 <= x < self.shape[1] and 0 <= y < self.shape[0]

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


class TopologyUpdater:
    """Keeps a HybridMap's graph in step with its grids (paper §II-C): gateway re-detection in the
    old and new grid on every grid change, a new current area linked to the entrance and to every
    reachable gateway (merging areas that share one), and reachability on re-evaluation."""

    def __init__(self, hmap: Any, cfg: ExplorationConfig) -> None:
        self.hmap = hmap
        self.cfg = cfg
        self.cell = cfg.map.cell_size
        n = cfg.map.grid_cells
        need = math.ceil((cfg.crossing_overshoot + cfg.robot.radius + 0.15) / self.cell)
        self.halo = max(cfg.map.lookahead_cells + 1, need)
        self.region = (self.halo, self.halo, n, n)
        self.version = 0
        self._cache: tuple[Any, Any] | None = None

    def grid_planner(
        self, key: tuple[int, int], pose: tuple[float, float, float]
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        """A planner search from `pose` over grid `key` plus its halo.

        Searches are reused while the map has not changed (the same number of scans) and the
        robot is in the same cell: one decision often asks twice (topology, then goals)."""
        start = self.hmap.supergrid.world_to_cell(pose[0], pose[1])
        start = (int(start[0]), int(start[1]))
        stamp = (key, start, self.map_version())
        if self._cache is not None and self._cache[0] == stamp:
            return self._cache[1]
        patch, origin = self.hmap.supergrid.grid_patch(key, self.halo)
        origin = (int(origin[0]), int(origin[1]))
        pl = PatchPlanner(patch, origin, self.cell, self.cfg, self.hmap.model, self.region, start)
        self._cache = (stamp, (pl, patch, origin))
        return pl, patch, origin

    def map_version(self) -> int:
        """Changes whenever the map may have: the scans integrated so far (set by the caller)."""
        return self.version

    def gateway_cell(self, node: str, outward: float) -> tuple[int, int]:
        """The cell at a gateway's centre, `outward` metres across its edge (negative: inside)."""
        d = self.hmap.graph.graph.nodes[node]
        ox, oy = _OUTWARD[d["edge"]]
        c = self.hmap.supergrid.world_to_cell(d["x"] + ox * outward, d["y"] + oy * outward)
        return int(c[0]), int(c[1])

    def reachable_gateways(self, key: tuple[int, int], planner: PatchPlanner) -> dict[str, bool]:
        """Local path-finding from the planner's start to each gateway of the grid."""
        g = self.hmap.graph
        out: dict[str, bool] = {}
        for node in g.gateways_in(key):
            cost, cell = planner.best_near(self.gateway_cell(node, -0.5 * self.cell), 3)
            out[node] = cell is not None
        return out

    def on_grid_change(
        self, old: tuple[int, int] | None, new: tuple[int, int], pose: tuple[float, float, float]
    ) -> tuple[str, str | None, str | None, PatchPlanner]:
        """The robot went from grid `old` (None at the start) into `new`.

        Returns (current area, entrance gateway of `new`, gateway of `old` it left through, the
        planner search from the robot in `new`)."""
        g = self.hmap.graph
        if old is not None:
            self.hmap.update_gateways(old)
        self.hmap.update_gateways(new)
        entrance = left = None
        if old is not None and abs(old[0] - new[0]) + abs(old[1] - new[1]) == 1:
            entrance = g.entrance_for(new, old, (pose[0], pose[1]))
            edge = {(0, 1): "N", (0, -1): "S", (1, 0): "E", (-1, 0): "W"}[
                (new[0] - old[0], new[1] - old[1])
            ]
            left = g.nearest(
                g.gateways_by_edge(old)[edge],
                (pose[0], pose[1]),
            )
        prev = g.current_area
        if left is not None and prev is not None and prev in g.graph and g.grid_of(prev) == old:
            # The robot drove from its area through `left`: that area reaches the gateway.
            g.set_reachability(prev, {left: True})
        if entrance is not None and left is not None:
            g.add_crossing(left, entrance)
        planner, _, _ = self.grid_planner(new, pose)
        reach = self.reachable_gateways(new, planner)
        area = g.enter_grid(new, (pose[0], pose[1]), entrance, [n for n, ok in reach.items() if ok])
        g.set_frontiers(area, True)
        return area, entrance, left, planner

    def reevaluate(
        self,
        key: tuple[int, int],
        pose: tuple[float, float, float],
        planner: PatchPlanner | None = None,
    ) -> str:
        """Re-detect a grid's gateways and the current area's reachability (§II-C)."""
        g = self.hmap.graph
        self.hmap.update_gateways(key)
        area = g.current_area
        if area is None or area not in g.graph or g.grid_of(area) != key:
            area = g.enter_grid(key, (pose[0], pose[1]), None, [])
        if planner is None:
            planner, _, _ = self.grid_planner(key, pose)
        g.set_reachability(area, self.reachable_gateways(key, planner))
        return area
