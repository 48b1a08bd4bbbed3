"""The one hierarchical planner: the area/gateway graph first, then the local grids along it
(paper §II-F). The explorer follows its route lazily, one leg in the current grid at a time
(:meth:`HierarchicalPlanner.next_leg`); :meth:`HierarchicalPlanner.plan` composes the whole path
from one local search per grid (what the planning benchmark measures).

>>> hp = HierarchicalPlanner(hmap)                      # the explorer's weights by default
>>> plan = hp.plan((3.0, 3.0), (45.0, 17.0))            # cells, length_m, gateways, timings
>>> leg = hp.next_leg(area, target, key, patch_planner)  # the gateway to cross next, its path
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..mapping import HybridMap
from .gateway_index import ROUTE_WEIGHTS, GatewayIndex
from .patches import HALO_CELLS, PatchSource, default_params, path_length_m
from .topology_updater import gateway_cell

#: Local searches along the route: "dijkstra" (the paper's; one search yields the costs to every
#: crossing cell of the next gateway) or "astar" (octile heuristic, to one crossing cell chosen on
#: the straight line).
LOCAL_SEARCHES = ("dijkstra", "astar")
#: Accepted ``weights`` (see :mod:`hybridmap.planning.gateway_index`).
GRAPH_WEIGHTS = ROUTE_WEIGHTS


@dataclass
class HierarchicalPlan:
    """A plan through the hierarchy.

    ``cells``: (k, 2) int64 global cells from start to goal, 8-adjacent steps; ``length_m``:
    Euclidean length along them; ``cost``: sum of the local searches' costs; ``gateways``: the
    gateway nodes of the graph route in order; ``grids``: the grid of each local search along it;
    ``timings``: seconds spent in ``graph`` (the graph search), ``local`` (patch extraction,
    planner construction, searches, paths) and ``total``; ``searches``: local searches run.
    """

    cells: np.ndarray
    length_m: float
    cost: float
    gateways: list[str]
    grids: list[tuple[int, int]]
    timings: dict[str, float] = field(default_factory=dict)
    searches: int = 0


@dataclass
class Leg:
    """The next leg of a route from an area, inside the area's grid.

    ``status``: ``"ok"`` (cross ``gateway``: ``cell`` is the reachable cell snapped near its
    crossing point, ``path`` the world path to it), ``"no-route"`` (the graph does not connect
    the area to the target), ``"here"`` (the target is an area of this grid, nothing to cross),
    ``"no-gateway"`` (the route crosses no usable gateway of this grid) or ``"unreachable"``
    (the local search reaches no cell near ``gateway``'s crossing point)."""

    status: str
    gateway: str | None = None
    cell: tuple[int, int] | None = None
    path: np.ndarray | None = None


@dataclass
class _Endpoints:
    """The local searches from the goal and the start and what they give the route."""

    start_planner: tuple[Any, tuple[int, int], np.ndarray]
    start_edges: list[tuple[int, float]]
    goal_edges: dict[int, float]
    direct: float


class HierarchicalPlanner:
    """Plans over a hybrid map: the graph route first, then the grids along it.

    Lazy, as the explorer drives (:meth:`next_leg`): the route is the map graph's shortest path
    (``TopologicalMap.global_path``, straight-line weights) and only its first gateway in the
    current grid is planned to; it needs no index and follows the live map.

    Whole paths (:meth:`plan`, :meth:`plan_cells`):

    1. One local Dijkstra from the goal and one from the start over their grids' patches tell
       which gateways of its grid each reaches (and at what local cost).
    2. A* over the gateway graph (:class:`GatewayIndex`: passages, and a -> b between every two
       gateways of one area) from a virtual start to a virtual goal. ``weights="euclidean"``
       (default, the explorer's) weighs edges as the map graph does and the start and goal
       edges by the straight line to the gateway's centre; ``"local"`` by local path costs.
    3. Along the route, one local search per grid from the cell where the path entered it to a
       crossing cell of the route's next gateway (a cell just across the edge, in the next
       grid). ``local="dijkstra"`` takes the crossing cell of least cost + straight-line
       distance to the gateway after it (or the goal); ``"astar"`` the traversable one on the
       shortest straight line, planned to by A*. The start search serves the first grid and
       the goal search, reversed, the last.

    The index is built on the first whole plan (``index_time``) and, with ``keep_patches``, each
    grid's patch planner on the first plan through it (about 0.4 MB a grid): build a new
    planner after the map changes. Patches are the grid plus ``halo`` cells with the dense map's clearance, so
    every plan is a legal path on the dense map; ``edge_penalty`` applies ``params.w_edge``.
    """

    def __init__(
        self,
        hmap: HybridMap,
        params: Any = None,
        halo: int = HALO_CELLS,
        edge_penalty: bool = True,
        local: str = "dijkstra",
        weights: str = "euclidean",
        keep_patches: bool = True,
    ) -> None:
        if weights not in GRAPH_WEIGHTS:
            raise ValueError(
                f"weights = {weights!r} is invalid; accepted: one of {', '.join(GRAPH_WEIGHTS)}"
            )
        if local not in LOCAL_SEARCHES:
            raise ValueError(
                f"local = {local!r} is invalid; accepted: one of {', '.join(LOCAL_SEARCHES)}"
            )
        if isinstance(halo, bool) or not isinstance(halo, int) or halo < 1:
            raise ValueError(
                f"halo = {halo!r} is invalid; accepted: an integer >= 1 "
                "(crossing cells lie 1 cell past the edge)"
            )
        self.weights = weights
        self.local = local
        self.halo = halo
        self.hmap = hmap
        self.params = default_params() if params is None else params
        self.edge_penalty = bool(edge_penalty)
        self.n = int(hmap.config.grid_cells)
        self.cell = float(hmap.config.cell_size)
        self._src: PatchSource | None = None
        self._index: GatewayIndex | None = None
        self.index_time = 0.0
        # Patch planners by grid, kept across plans (their construction and search buffers do
        # not depend on the query) unless `keep_patches` is False: built anew in every plan.
        self.keep_patches = bool(keep_patches)
        self._patches: dict[tuple[int, int], tuple[Any, tuple[int, int]]] = {}

    # ------------------------------------------------------------------ lazy legs

    def next_leg(
        self,
        area: str | None,
        target: str,
        key: tuple[int, int] | None,
        local: Any,
        failed: Collection[str] = (),
        cut: Callable[[str], None] | None = None,
        retries: int = 3,
        overshoot: float = 0.0,
        snap_cells: int = 2,
    ) -> Leg:
        """The leg from `area` (in grid `key`) towards node `target`: the first gateway of the
        grid on the graph route, planned to with `local` (a PatchPlanner searched from the
        robot) at the reachable cell nearest (``best_near``, `snap_cells`) the cell `overshoot`
        metres across the gateway. A gateway in `failed` on the route is `cut` (the callback
        removes the area's link to it) and the route planned again, `retries` times at most."""
        g = self.hmap.graph
        node: str | None = None
        for _ in range(retries):
            path = g.global_path(area, target) if area is not None else None
            if not path:
                return Leg("no-route")
            if g.is_area(target) and g.grid_of(target) == key and len(path) <= 1:
                return Leg("here")
            node = next((n for n in path[1:] if g.is_gateway(n) and g.grid_of(n) == key), None)
            if node is None or node not in failed:
                break
            # A re-evaluation linked a crossing that failed before: cut it again, plan again.
            if cut is not None:
                cut(node)
            node = None
        if node is None:
            return Leg("no-gateway")
        _, best = local.best_near(gateway_cell(self.hmap, node, overshoot), snap_cells)
        if best is None:
            return Leg("unreachable", node)
        return Leg("ok", node, best, local.path_world(best))

    # ------------------------------------------------------------------ whole plans

    @property
    def src(self) -> PatchSource:
        if self._src is None:
            self._src = PatchSource(self.hmap, self.halo, self.params.robot_radius)
        return self._src

    @property
    def index(self) -> GatewayIndex:
        """The gateway graph, built on first use (timed in ``index_time``)."""
        if self._index is None:
            t0 = time.perf_counter()
            self._index = GatewayIndex(
                self.hmap, self.src, self.params, self.edge_penalty, self.weights
            )
            self.index_time = time.perf_counter() - t0
        return self._index

    def key_of_cell(self, cell: tuple[int, int]) -> tuple[int, int]:
        return (cell[0] // self.n, cell[1] // self.n)

    def plan(self, start_xy: Sequence[float], goal_xy: Sequence[float]) -> HierarchicalPlan | None:
        """Plan between two world points (metres); None if no route exists through the graph."""
        sg = self.hmap.supergrid
        s = sg.world_to_cell(float(start_xy[0]), float(start_xy[1]))
        t = sg.world_to_cell(float(goal_xy[0]), float(goal_xy[1]))
        return self.plan_cells((int(s[0]), int(s[1])), (int(t[0]), int(t[1])))

    def plan_cells(self, start: tuple[int, int], goal: tuple[int, int]) -> HierarchicalPlan | None:
        """Plan between two global cells; None if the start or goal is not traversable or no
        route exists through the graph."""
        start = (int(start[0]), int(start[1]))
        goal = (int(goal[0]), int(goal[1]))
        _ = self.index  # built once, outside the query's timings
        t_start = time.perf_counter()
        planners = self._patches if self.keep_patches else {}
        ends = self._endpoints(start, goal, planners)
        t_local = time.perf_counter() - t_start
        t0 = time.perf_counter()
        route = self._route(ends.start_edges, ends.goal_edges, ends.direct, goal)
        t_graph = time.perf_counter() - t0
        if route is None:
            return None
        t0 = time.perf_counter()
        composed = self._compose(route, start, goal, ends, planners)
        if composed is None:
            return None
        cells, cost, grids, searches = composed
        t_local += time.perf_counter() - t0
        return HierarchicalPlan(
            cells=cells,
            length_m=path_length_m(cells, self.cell),
            cost=cost,
            gateways=[self.index.ids[i] for i in route],
            grids=grids,
            timings={"graph": t_graph, "local": t_local, "total": time.perf_counter() - t_start},
            searches=searches + 2,
        )

    def _planner(
        self, planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]], key: tuple[int, int]
    ) -> tuple[Any, tuple[int, int]]:
        if key not in planners:
            planners[key] = self.src.planner(key, self.params, self.edge_penalty)
        return planners[key]

    def _endpoints(
        self,
        start: tuple[int, int],
        goal: tuple[int, int],
        planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]],
    ) -> _Endpoints:
        """Searches from the goal and from the start in their grids (the goal first: when both
        lie in one grid the planner is shared and must end up holding the start search), and
        the route's edges from the start and into the goal."""
        ix = self.index
        ks, kt = self.key_of_cell(start), self.key_of_cell(goal)
        pl_t, org_t = self._planner(planners, kt)
        pl_t.search(goal)
        cost_t = np.asarray(pl_t.costs())
        euclid = self.weights == "euclidean"
        s_xy, t_xy = ix.xy(np.array(start)), ix.xy(np.array(goal))
        goal_edges: dict[int, float] = {}
        for i in ix.by_grid.get(kt, []):
            if ix.point[i] >= 0:
                p = ix.inner[i][ix.point[i]]
                m = float(cost_t[p[1] - org_t[1], p[0] - org_t[0]])
                if math.isfinite(m):
                    goal_edges[i] = float(np.hypot(*(ix.centre[i] - t_xy))) if euclid else m
        pl_s, org_s = self._planner(planners, ks)
        # the start search serves every gateway of its grid (and the goal if it lies there)
        stops = [ix.outer[i] for i in ix.by_grid.get(ks, [])]
        if ks == kt:
            stops.append(np.array([goal], dtype=np.int64))
        pl_s.search(start, np.concatenate(stops) if stops else None)
        cost_s = np.asarray(pl_s.costs())
        start_edges: list[tuple[int, float]] = []
        for i in ix.by_grid.get(ks, []):
            if ix.point[i] >= 0:
                p = ix.outer[i][ix.point[i]]
                m = float(cost_s[p[1] - org_s[1], p[0] - org_s[0]])
                if math.isfinite(m):
                    start_edges.append(
                        (i, float(np.hypot(*(ix.centre[i] - s_xy))) if euclid else m)
                    )
        direct = math.inf
        if ks == kt and math.isfinite(cost_s[goal[1] - org_s[1], goal[0] - org_s[0]]):
            direct = (
                float(np.hypot(*(s_xy - t_xy)))
                if euclid
                else float(cost_s[goal[1] - org_s[1], goal[0] - org_s[0]])
            )
        return _Endpoints((pl_s, org_s, cost_s), start_edges, goal_edges, direct)

    def _route(
        self,
        start_edges: list[tuple[int, float]],
        goal_edges: dict[int, float],
        direct: float,
        goal: tuple[int, int],
    ) -> list[int] | None:
        """A* over gateway indices from a virtual start to a virtual goal; [] for the direct
        path inside one grid, None if the goal is unreachable. The heuristic is the straight
        line to the goal (from the node's position with the explorer's weights, from its
        crossing point less one cell with local costs): admissible for either, and nodes are
        reopened when a cheaper way to them turns up, so the route is the graph's optimum."""
        ix = self.index
        gx, gy = (goal[0] + 0.5) * self.cell, (goal[1] + 0.5) * self.cell
        if self.weights == "euclidean":
            d_goal = np.hypot(ix.node_xy[:, 0] - gx, ix.node_xy[:, 1] - gy)
        else:
            d_goal = np.hypot(ix.point_xy[:, 0] - gx, ix.point_xy[:, 1] - gy) - self.cell
        h = np.nan_to_num(np.maximum(0.0, d_goal), nan=0.0)
        route, best, _ = ix.route_graph.astar(start_edges, list(goal_edges.items()), direct, h)
        if not math.isfinite(best):
            return None
        return [i for i in route if i < len(ix.ids)]  # gateways only, no area hubs

    def _compose(
        self,
        route: list[int],
        start: tuple[int, int],
        goal: tuple[int, int],
        ends: _Endpoints,
        planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]],
    ) -> tuple[np.ndarray, float, list[tuple[int, int]], int] | None:
        """Local searches along the route: (cells, cost, grids, searches run), or None when a
        leg finds no way."""
        ix = self.index
        exits = [i for i, j in zip(route, route[1:]) if ix.grid[i] != ix.grid[j]]
        pieces: list[np.ndarray] = []
        total_cost = 0.0
        grids: list[tuple[int, int]] = []
        searches = 0
        entry = start
        goal_xy = ix.xy(np.array(goal))
        for n_exit, i in enumerate(exits):
            aim = ix.centre[exits[n_exit + 1]] if n_exit + 1 < len(exits) else goal_xy
            leg = self._exit_leg(i, entry, aim, n_exit == 0, ends, planners)
            if leg is None:
                return None
            exit_cell, cost, piece, ran = leg
            searches += ran
            total_cost += cost
            grids.append(ix.grid[i])
            pieces.append(piece if not pieces else piece[1:])
            entry = exit_cell
        kt = self.key_of_cell(goal)
        if self.key_of_cell(entry) != kt:
            return None
        last = self._goal_leg(entry, goal, not exits, ends, planners)
        if last is None:
            return None
        cost, piece, ran = last
        grids.append(kt)
        total_cost += cost
        pieces.append(piece if not pieces else piece[1:])
        cells = np.ascontiguousarray(np.concatenate(pieces), dtype=np.int64)
        return cells, total_cost, grids, searches + ran

    def _exit_leg(
        self,
        i: int,
        entry: tuple[int, int],
        aim: np.ndarray,
        first: bool,
        ends: _Endpoints,
        planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]],
    ) -> tuple[tuple[int, int], float, np.ndarray, int] | None:
        """From `entry` across gateway i: (exit cell, cost, cells, searches run)."""
        ix = self.index
        cand = ix.outer[i]
        cxy = (cand + 0.5) * self.cell
        to_aim = np.hypot(cxy[:, 0] - aim[0], cxy[:, 1] - aim[1])
        astar = self.local == "astar" and not first
        ran = 0
        if first:  # the start search serves the first grid
            pl, org, costs = ends.start_planner
        else:
            pl, org = self._planner(planners, ix.grid[i])
        if astar:  # aim at the crossing cell on the straight line entry -> cell -> aim
            trav = np.asarray(pl.traversable)[cand[:, 1] - org[1], cand[:, 0] - org[0]] != 0
            ex = ix.xy(np.array(entry))
            score = np.where(trav, np.hypot(cxy[:, 0] - ex[0], cxy[:, 1] - ex[1]) + to_aim, np.inf)
        elif not first:  # stopped as soon as the best crossing (cost + distance on) is known
            k = pl.search_best(entry, cand, to_aim)
            if k < 0:
                return None
            exit_cell = (int(cand[k, 0]), int(cand[k, 1]))
            return exit_cell, float(pl.cost(exit_cell)), np.asarray(pl.path(exit_cell)), 1
        else:
            c = costs[cand[:, 1] - org[1], cand[:, 0] - org[0]]
            score = c + to_aim
        k = int(np.argmin(score))
        if not math.isfinite(score[k]):
            return None
        exit_cell = (int(cand[k, 0]), int(cand[k, 1]))
        if astar:
            cost, piece = pl.plan_astar(entry, exit_cell)
            if not math.isfinite(cost):
                return None
            return exit_cell, float(cost), np.asarray(piece), 1
        return exit_cell, float(c[k]), np.asarray(pl.path(exit_cell)), ran

    def _goal_leg(
        self,
        entry: tuple[int, int],
        goal: tuple[int, int],
        same_grid: bool,
        ends: _Endpoints,
        planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]],
    ) -> tuple[float, np.ndarray, int] | None:
        """From `entry` to the goal in its grid: (cost, cells, searches run)."""
        pl, _ = self._planner(planners, self.key_of_cell(goal))
        ran = 0
        if same_grid:  # start and goal in one grid: the start search holds the path
            pl_s = ends.start_planner[0]
            cost, piece = float(pl_s.cost(goal)), np.asarray(pl_s.path(goal))
        elif pl.start == goal:  # the goal search is intact: its path to the entry, reversed
            cost, piece = float(pl.cost(entry)), np.asarray(pl.path(entry))[::-1]
        elif self.local == "astar":
            c, p = pl.plan_astar(entry, goal)
            cost, piece, ran = float(c), np.asarray(p), 1
        else:
            pl.search(entry, [goal])
            cost, piece, ran = float(pl.cost(goal)), np.asarray(pl.path(goal)), 1
        if len(piece) == 0 or not math.isfinite(cost):
            return None
        return cost, piece, ran
