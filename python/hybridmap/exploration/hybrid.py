"""The paper's explorer on the hybrid map: frontiers of the current grid first (§II-E), then a
global candidate over the area/gateway graph, followed lazily leg by leg (§II-F)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np

from ..config import ExplorationConfig
from ..edges import EDGES, neighbour_key, opposite_edge
from ..mapping import HybridMap
from ..planning import HierarchicalPlanner, PatchPlanner, TopologyUpdater
from .explorer import Explorer, Pose
from .frontiers import frontier_groups
from .goals import Goal, GoalKind
from .machine import LOCAL_FIRST, Moves, State
from .strategies import Candidate


class HybridExplorer(Explorer):
    """Local frontiers in the current grid, global candidates over the graph."""

    name = "hybrid"

    def __init__(self, hmap: HybridMap, cfg: ExplorationConfig, clock: Callable[[], float]) -> None:
        super().__init__(cfg, clock)
        self.hmap = hmap
        self.topo = TopologyUpdater(hmap, cfg)
        self.topo.closed = self.closed  # one object: the passages closed reach its planners
        self.topo.trail = self.trail  # ... and so do the cells the robot has been in
        self.key: tuple[int, int] | None = None
        self.region = self.topo.region
        self.global_target: str | None = None
        # Budgets and memories of the global level.
        self.chosen: Counter[str] = Counter()
        self.revived: Counter[tuple[int, int]] = Counter()
        self.orphan_checked: dict[tuple[int, int], float] = {}
        self.frontier_cache: dict[tuple[int, int], tuple[float, bool]] = {}
        self.visited_gateways: set[str] = set()
        self.failed_crossings: set[str] = set()
        self.fallbacks = 0
        self.topology_time = 0.0
        self.horizon = cfg.tour.horizon_grids if cfg.strategy_name == "tour" else 0
        self.horizon_key: tuple[int, int] | None = None  # the grid the horizon is centred on

    # -- topology ---------------------------------------------------------------------------

    def grid_planner(
        self, key: tuple[int, int], pose: Pose
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        return self.topo.grid_planner(key, pose)

    def map_changed(self) -> None:
        self.topo.version = int(round(self.t * 1000))

    def enter_grid(self, moves: Moves, key: tuple[int, int], pose: Pose) -> None:
        """The robot entered grid `key` (or started in it): the topology update of §II-C, then
        on to the next leg when a gateway was crossed, or local exploration in a new grid."""
        old, self.key = self.key, key
        g = self.hmap.graph
        fresh = not g.areas_in(key)
        t0 = self.clock()
        self.update_topology(old, key, pose)
        self.topology_time += self.clock() - t0
        goal = self.goal
        across = None
        if goal is not None and goal.node is not None and goal.node in g.graph:
            across = neighbour_key(g.grid_of(goal.node), g.graph.nodes[goal.node]["edge"])
        if moves.state is State.MOVING_GATEWAY and goal is not None and key == across:
            # Crossed: on to the next leg, planned in the new grid. A crossed gateway is
            # explored whether or not its other side matched (no second try). Any other grid
            # change on the way (a path along a grid edge) keeps the path being followed.
            if goal.node is not None:
                self.visited_gateways.add(goal.node)
            tgt = self.global_target
            if tgt is not None and (
                tgt == goal.node or tgt not in g.graph or (g.is_area(tgt) and g.grid_of(tgt) == key)
            ):
                self.global_target = None  # the candidate is reached
            self.goals_reached += 1
            self.goal = None
            moves.to(State.GLOBAL_EXPLORATION, "crossed into new grid")
        if moves.state is State.GLOBAL_EXPLORATION and (fresh or self.global_target is None):
            # A new grid, or the candidate reached: explore locally first (§II-E/F).
            self.global_target = None
            moves.to(State.LOCAL_EXPLORATION, "entered grid")

    def update_topology(
        self, old: tuple[int, int] | None, new: tuple[int, int], pose: Pose
    ) -> None:
        area, entrance, left, planner = self.topo.on_grid_change(old, new, pose)
        g = self.hmap.graph
        # Whether the new area has frontiers is known at once: its reachable frontiers.
        found = self.has_frontier(
            planner, planner.patch, planner.origin, self.region, self.hmap.model
        )
        g.set_frontiers(area, found)
        for n in (entrance, left):
            if n is not None:
                self.visited_gateways.add(n)
                cp = g.counterpart(n)
                if cp is not None:
                    self.visited_gateways.add(cp)

    # -- decisions --------------------------------------------------------------------------

    def decide(self, moves: Moves, pose: Pose) -> None:
        self.decide_from(moves, pose, moves.state in LOCAL_FIRST)

    def redecide(self, moves: Moves, pose: Pose) -> None:
        self.goal = None
        self.decide_from(moves, pose, True)

    def decide_from(self, moves: Moves, pose: Pose, local_first: bool) -> None:
        """A frontier of the current grid (when `local_first`), else a global candidate."""
        assert self.key is not None
        g = self.hmap.graph
        if local_first:
            local, lpatch, lorigin, lregion = self.local_horizon(pose)
            choice = self.frontier_goal(local, lpatch, lorigin, lregion, self.hmap.model, pose)
            if choice is not None:
                cell, look = choice
                path = local.path_world(cell)
                self.goal = Goal.along(GoalKind.FRONTIER, path, look_at=look)
                moves.to(State.MOVING_LOCAL, "frontier")
                return
            area = g.current_area
            if area is not None and area in g.graph:
                g.set_frontiers(area, False)
            self.topo.reevaluate(self.key, pose, self.grid_planner(self.key, pose)[0])
            moves.to(State.GLOBAL_EXPLORATION, "area explored")
        # (built only here with a horizon: the local level does not need the grid's own search)
        self.explore_globally(moves, pose, self.grid_planner(self.key, pose)[0])

    def local_horizon(
        self, pose: Pose
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int], tuple[int, int, int, int] | None]:
        """Where local frontiers are looked for: the current grid (the paper's rule), or with the
        tour strategy the grids round it too (``tour.horizon_grids`` each side: a bounded local
        level, as TARE's local horizon), searched without the zigzag term.

        The horizon is centred on a grid and moves with hysteresis: to the robot's grid once the
        robot is half a grid beyond the one it is centred on (a robot on a grid edge would
        otherwise see two horizons by turns)."""
        assert self.key is not None
        n = self.cfg.map.grid_cells
        h = self.horizon * n
        if h == 0:
            return (*self.grid_planner(self.key, pose), self.region)
        cx, cy = (int(v) for v in self.hmap.supergrid.world_to_cell(pose[0], pose[1]))
        if self.horizon_key is None or self.horizon_key == self.key:
            self.horizon_key = self.key
        else:
            ax, ay = self.horizon_key
            beyond = max(ax * n - cx, cx - (ax + 1) * n + 1, ay * n - cy, cy - (ay + 1) * n + 1)
            if beyond > n // 2:
                self.horizon_key = self.key
        big, big_origin = self.hmap.supergrid.grid_patch(self.horizon_key, h)
        big_origin = (int(big_origin[0]), int(big_origin[1]))
        return self.search_from(big, big_origin, (cx, cy)), big, big_origin, None

    def explore_globally(self, moves: Moves, pose: Pose, planner: PatchPlanner) -> None:
        """Keep the candidate chosen until it is reached or fails (the global path is followed
        lazily, leg by leg); when the graph offers none, revive grids with frontiers, plan over
        the whole map, or end."""
        while True:
            target = self.global_target if self.still_candidate(self.global_target) else None
            fresh = target is None
            if fresh:
                target = self.global_candidate(pose)
                self.global_target = target
            if target is None and self.revive_frontier_grids():
                continue
            if target is None and self.fallback_frontier(moves, pose):
                return
            if target is None:
                self.sweep(moves, pose, *self.whole_map_search(pose))
                return
            if fresh and self.over_budget(target):
                continue
            if self.go_towards(moves, target, pose, planner):
                return
            self.set_aside.nodes.add(target)
            self.global_target = None

    def over_budget(self, target: str) -> bool:
        """Count a choice of `target`; chosen again and again without being resolved, its
        progress budget is spent and it is set aside. Areas are re-created on every entry, so
        their budget is kept per grid."""
        g = self.hmap.graph
        budget_key = f"grid{g.grid_of(target)}" if g.is_area(target) else target
        self.chosen[budget_key] += 1
        if self.chosen[budget_key] <= self.tuning.candidate_budget:
            return False
        self.set_aside.nodes.add(target)
        self.set_aside.add_point(g.position(target), "candidate", "budget")
        self.global_target = None
        return True

    def still_candidate(self, node: str | None) -> bool:
        g = self.hmap.graph
        if node is None or node not in g.graph or node in self.set_aside.nodes:
            return False
        if g.is_gateway(node):
            return (
                node not in self.visited_gateways
                and g.counterpart(node) is None
                and self.leads_somewhere(node)
            )
        return bool(g.graph.nodes[node]["has_frontiers"])

    def link_orphans(self) -> None:
        """Gateways detected after their grid's areas were last evaluated have no area link, so
        the graph cannot lead to them. Re-evaluate such grids from their area nodes' positions
        (at most once per grid every `orphan_recheck` s of simulated time)."""
        g = self.hmap.graph
        orphans: dict[tuple[int, int], list[str]] = {}
        for n in g.unexplored_gateways():
            if not g.linked_areas(n) and n not in self.visited_gateways:
                orphans.setdefault(g.grid_of(n), []).append(n)
        for key, nodes in orphans.items():
            last = self.orphan_checked.get(key, -1e9)
            if key == self.key or self.t - last < self.tuning.orphan_recheck:
                continue
            self.orphan_checked[key] = self.t
            for area in g.areas_in(key):
                ax, ay = g.position(area)
                planner, _, _ = self.grid_planner(key, (ax, ay, 0.0))
                reach = {
                    n: ok
                    for n, ok in self.topo.reachable_gateways(key, planner).items()
                    if n in nodes and ok
                }
                if reach:
                    g.set_reachability(area, reach, merge=False)
                    nodes = [n for n in nodes if n not in reach]
                if not nodes:
                    break

    def global_candidate(self, pose: Pose) -> str | None:
        """The strategy's choice among the candidates the graph connects to the current area:
        unexplored gateways that may lead somewhere, and areas with frontiers."""
        g = self.hmap.graph
        cur = g.current_area
        if cur is None or cur not in g.graph:
            return None
        self.link_orphans()
        bad = self.set_aside.nodes | self.visited_gateways
        checked: dict[tuple[int, int], bool] = {}  # grid -> frontiers, once per decision
        limit = self.cfg.tour.global_candidates if self.horizon else 0
        if limit:
            gws, areas = self.nearest_candidates(cur, bad, checked, limit)
        else:
            dist = g.distances_from(cur)
            gws = [
                (n, dist[n])
                for n in g.unexplored_gateways()
                if n in dist and self.gateway_candidate(n, bad)
            ]
            areas = [
                (a, dist[a])
                for a in g.areas_with_frontiers()
                if a in dist and self.area_candidate(a, cur, checked)
            ]
        cands = [Candidate(n, True, g.position(n), d) for n, d in gws]
        cands += [Candidate(a, False, g.position(a), d) for a, d in areas]
        best = self.strategy.pick_candidate(cands, pose, g.pairwise_distances)
        return None if best is None else best.node

    def nearest_candidates(
        self, cur: str, bad: set[str], checked: dict[tuple[int, int], bool], limit: int
    ) -> tuple[list[tuple[str, float]], list[tuple[str, float]]]:
        """The `limit` candidates nearest to area `cur` along the graph (gateways, areas; each
        in id order, as the whole lists are): one Dijkstra from `cur` stopped once they are
        found, so a decision on a kilometre map searches only the graph round the robot."""
        g = self.hmap.graph
        found: dict[str, float] = {}
        for n, d in g.by_distance(cur):
            if (g.is_unexplored_gateway(n) and self.gateway_candidate(n, bad)) or (
                g.is_area(n)
                and g.graph.nodes[n]["has_frontiers"]
                and self.area_candidate(n, cur, checked)
            ):
                found[n] = d
                if len(found) >= limit:
                    break
        ids = g.in_id_order(found)
        return (
            [(n, found[n]) for n in ids if g.is_gateway(n)],
            [(n, found[n]) for n in ids if g.is_area(n)],
        )

    def gateway_candidate(self, n: str, bad: set[str]) -> bool:
        """Whether unexplored gateway `n` is a global candidate: not set aside or visited, its
        far grid outside the local horizon, and it may lead somewhere."""
        g = self.hmap.graph
        return (
            n not in bad
            and not self.in_horizon(neighbour_key(g.grid_of(n), g.graph.nodes[n]["edge"]))
            and self.leads_somewhere(n)
        )

    def area_candidate(self, a: str, cur: str, checked: dict[tuple[int, int], bool]) -> bool:
        """Whether area `a` (flagged with frontiers) is a global candidate: not the current one,
        not set aside or over budget, outside the local horizon, and (tour) its grid still holds
        a frontier."""
        g = self.hmap.graph
        return (
            a != cur
            and a not in self.set_aside.nodes
            and self.chosen[f"grid{g.grid_of(a)}"] <= self.tuning.candidate_budget
            and not self.in_horizon(g.grid_of(a))
            and (self.horizon == 0 or self.still_has_frontiers(a, checked))
        )

    def in_horizon(self, key: tuple[int, int]) -> bool:
        """Whether grid `key` lies in the local horizon round the current grid (tour strategy):
        the local level has just found no reachable frontier there, so no global candidate
        leads into it."""
        if self.horizon == 0 or self.key is None:
            return False
        return max(abs(key[0] - self.key[0]), abs(key[1] - self.key[1])) <= self.horizon

    def still_has_frontiers(self, area: str, checked: dict[tuple[int, int], bool]) -> bool:
        """Whether the grid of an area flagged with frontiers still holds some (the tour's local
        horizon resolves the frontiers of grids round the robot without entering them, so the
        flag goes stale); clears the flag when not. `checked` keeps each grid's answer for the
        other areas of the grid."""
        g = self.hmap.graph
        key = g.grid_of(area)
        if key not in checked:
            checked[key] = bool(len(self.grid_frontier_reps(key)))
        has = checked[key]
        if not has:
            g.set_frontiers(area, False)
        return has

    def grid_frontier_reps(self, key: tuple[int, int]) -> np.ndarray:
        """World centres (k, 2) of a grid's frontier representatives that are not set aside."""
        groups = self.topo.grid_frontier_groups(key)
        reps = [np.asarray(gr.representatives).reshape(-1, 2) for gr in groups]
        if not reps:
            return np.zeros((0, 2))
        centres = (np.concatenate(reps) + 0.5) * self.cell
        kept: np.ndarray = centres[~self.set_aside.near(centres)]
        return kept

    def fallback_frontier(self, moves: Moves, pose: Pose, replan: bool = False) -> bool:
        """The graph offers no candidate but frontiers remain (a gap in the topology): plan once
        over the super grid's dense view to the cheapest remaining frontier, like the global-grid
        baseline would. Counted in the stats (fallback_plans), at most `fallback_budget`; the
        re-plan of a fallback goal (`replan`) is not a new one."""
        if (not replan and self.fallbacks >= self.tuning.fallback_budget) or not any(
            len(self.grid_frontier_reps((int(k[0]), int(k[1])))) for k in self.hmap.supergrid.keys()
        ):
            return False
        self.fallbacks += 0 if replan else 1
        planner, arr, origin = self.whole_map_search(pose)
        choice = self.frontier_goal(planner, arr, origin, None, self.hmap.model, pose)
        if choice is None:
            return False
        cell, look = choice
        # A fallback goal is followed to its end, not re-decided locally every replan period.
        self.goal = Goal.along(GoalKind.FALLBACK, planner.path_world(cell), look_at=look)
        moves.to(State.MOVING_LOCAL, "fallback: frontier over the dense map")
        return True

    def replan_fallback(self, moves: Moves, pose: Pose) -> None:
        """Re-plan the whole-map path with what the map learnt (not a new budgeted fallback)."""
        self.goal = None
        if not self.fallback_frontier(moves, pose, replan=True):
            moves.to(State.LOCAL_EXPLORATION, "fallback goal explored")
            self.decide(moves, pose)

    def whole_map_search(
        self, pose: Pose, shrink: float = 0.0
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        """One search from the robot over the super grid's dense view (a rare rescue, without
        the zigzag term: half the search); `shrink` metres off the planner's disc."""
        arr, origin = self.hmap.dense()
        start = self.hmap.supergrid.world_to_cell(pose[0], pose[1])
        return self.search_from(arr, origin, (int(start[0]), int(start[1])), shrink), arr, origin

    def search_from(
        self,
        patch: np.ndarray,
        origin: tuple[int, int],
        start: tuple[int, int],
        shrink: float = 0.0,
    ) -> PatchPlanner:
        """A search from `start` over a patch wider than a grid (no grid edge to keep off), without
        the zigzag term: half the search."""
        return PatchPlanner(
            patch, origin, self.cell, self.cfg, self.hmap.model, None, start,
            turn_penalty=False, closed=self.closed.array(), passed=self.trail.cells(),
            shrink=shrink,
        )  # fmt: skip

    def map_patch(self, origin: tuple[int, int], side: int) -> np.ndarray:
        return np.asarray(self.hmap.supergrid.patch(origin, side, side))

    def model_of(self) -> Any:
        return self.hmap.model

    def revive_frontier_grids(self) -> bool:
        """Before declaring the exploration complete, look for frontiers in every grid: the graph
        can miss some (an area left early, a gateway seen but never crossed). Their areas get
        their frontier flag back and the gateways into them become candidates again. Returns
        whether anything was revived (each grid at most `revive_budget` times)."""
        g = self.hmap.graph
        revived = False
        for k in self.hmap.supergrid.keys():
            key = (int(k[0]), int(k[1]))
            if self.revived[key] >= self.tuning.revive_budget or not len(
                self.grid_frontier_reps(key)
            ):
                continue
            self.revived[key] += 1
            self.chosen[f"grid{key}"] = 0
            areas = [a for a in g.areas_in(key) if a not in self.set_aside.nodes]
            for a in areas:
                g.set_frontiers(a, True)
            # The gateways of the four neighbours on the edge facing this grid.
            into = [
                gw
                for e in EDGES
                for gw in g.gateways_in(neighbour_key(key, e))
                if g.graph.nodes[gw]["edge"] == opposite_edge(e)
            ]
            for gw in into:
                self.visited_gateways.discard(gw)
                self.frontier_cache.pop(key, None)
            revived = revived or bool(areas) or bool(into)
        return revived

    def leads_somewhere(self, gateway: str) -> bool:
        """Whether an unexplored gateway may lead to unexplored space: the grid across it still
        holds frontier cells. A gateway whose far side the laser has already seen whole leads
        nowhere new and is marked explored ("seen"), so the robot is not sent through it."""
        g = self.hmap.graph
        key = neighbour_key(g.grid_of(gateway), g.graph.nodes[gateway]["edge"])
        when, has = self.frontier_cache.get(key, (-1e9, True))
        if self.t - when > self.tuning.frontier_cache:
            # The far grid plus a band around it: an unobserved far grid has its frontier on
            # our side of the edge.
            halo = self.cfg.map.lookahead_cells + 2
            patch, origin = self.hmap.supergrid.grid_patch(key, halo)
            n = self.cfg.map.grid_cells + 2 * halo
            region = (1, 1, n - 2, n - 2)
            origin = (int(origin[0]), int(origin[1]))
            has = bool(frontier_groups(patch, origin, region, self.cfg, self.hmap.model, 1))
            self.frontier_cache[key] = (self.t, has)
        if not has:
            self.visited_gateways.add(gateway)
        return has

    def crossing_failed(self, gateway: str) -> None:
        """A gateway whose crossing point does not take the robot across is explored (no second
        try) and leaves the global paths from the current area (else every candidate behind it
        sends the robot back to the same point, again and again without time passing)."""
        self.visited_gateways.add(gateway)
        self.failed_crossings.add(gateway)
        self.cut_crossing(gateway)

    def leg_failed(self, gateway: str) -> None:
        """A leg to `gateway` made no progress (or VFH+ found no way): the current area's link
        to it is cut, so the next global path does not send the robot the same way again; the
        topology's re-evaluation may restore it when the map changes."""
        self.cut_crossing(gateway)

    def cut_crossing(self, gateway: str) -> None:
        """Remove the current area's link to `gateway`, if it has one."""
        g = self.hmap.graph
        cur = g.current_area
        if (
            cur is not None
            and cur in g.graph
            and gateway in g.graph
            and g.grid_of(gateway) == g.grid_of(cur)
            and g.graph.has_edge(cur, gateway)
        ):
            g.set_reachability(cur, {gateway: False})

    def go_towards(self, moves: Moves, target: str, pose: Pose, planner: PatchPlanner) -> bool:
        """Follow the global path lazily: the hierarchical planner's next leg, to the first
        gateway of the current grid on the route (failed crossings cut from it)."""
        g = self.hmap.graph
        cur = g.current_area
        leg = HierarchicalPlanner(self.hmap).next_leg(
            cur,
            target,
            self.key,
            planner,
            failed=self.failed_crossings,
            cut=self.cut_crossing,
            retries=self.tuning.crossing_retries,
            overshoot=self.cfg.crossing_overshoot,
            snap_cells=self.tuning.gateway_snap_cells,
        )
        if leg.status == "here":
            g.set_frontiers(target, False)
        elif leg.status == "unreachable" and cur is not None and leg.gateway is not None:
            g.set_reachability(cur, {leg.gateway: False})
        if leg.path is None:
            return False
        self.goal = Goal.along(GoalKind.GATEWAY, leg.path, node=leg.gateway, target=target)
        moves.to(State.MOVING_GATEWAY, f"to {target} via {leg.gateway}")
        return True

    def extra_stats(self) -> dict[str, Any]:
        return {"fallback_plans": self.fallbacks}


__all__ = ["HybridExplorer"]
