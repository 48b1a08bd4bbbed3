"""Frontier exploration on the hybrid map (paper §II-D–F, Fig. 3) and on the global-grid baseline.

The simulation loop per step: laser (C++) -> window -> super grid (C++) -> topology on a grid
change -> explorer (decisions, rarely; C++ planners) -> VFH+ (C++) -> robot (C++). Python never
walks cells: it picks among the few goals the C++ planners return.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable

import numpy as np

from . import _core
from .config import ExplorationConfig
from .mapping import HybridMap
from .planning import PatchPlanner, TopologyUpdater
from .topology import neighbour_key

# --------------------------------------------------------------------------- state machine


class State(str, Enum):
    START = "START"
    LOCAL_EXPLORATION = "LOCAL_EXPLORATION"
    GLOBAL_EXPLORATION = "GLOBAL_EXPLORATION"
    MOVING_LOCAL = "MOVING_LOCAL"  # following a local path to a frontier
    MOVING_GATEWAY = "MOVING_GATEWAY"  # following a local path to cross a gateway
    RECOVERY = "RECOVERY"
    DONE = "DONE"


@dataclass
class Goal:
    kind: str  # 'frontier' | 'gateway' | 'frontier-global'
    xy: tuple[float, float]
    path: np.ndarray  # (k, 2) world points
    started: float
    look_at: tuple[float, float] | None = None
    node: str | None = None  # gateway node to cross
    target: str | None = None  # global candidate node
    best_dist: float = math.inf
    best_time: float = 0.0


@dataclass
class Timings:
    sim: float = 0.0
    mapping: float = 0.0
    topology: float = 0.0
    planning: float = 0.0
    vfh: float = 0.0
    robot: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {k: round(v, 6) for k, v in self.__dict__.items()}


@dataclass
class Blacklist:
    """Goals given up (Yamauchi's inaccessible list): never chosen again."""

    radius: float
    points: list[tuple[float, float, str, str]] = field(default_factory=list)
    nodes: set[str] = field(default_factory=set)

    def add_point(self, xy: tuple[float, float], kind: str, reason: str) -> None:
        self.points.append((float(xy[0]), float(xy[1]), kind, reason))

    def near(self, xy: np.ndarray) -> np.ndarray:
        """Mask of the rows of xy (k, 2) within `radius` of a blacklisted point."""
        if not self.points or len(xy) == 0:
            return np.zeros(len(xy), dtype=bool)
        p = np.array([(a, b) for a, b, _, _ in self.points])
        d2 = ((xy[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)
        return (d2 < self.radius**2).any(axis=1)

    def as_list(self) -> list[dict[str, Any]]:
        return [
            {"x": round(a, 3), "y": round(b, 3), "kind": k, "reason": r}
            for a, b, k, r in self.points
        ]


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _same_place(a: Goal, b: Goal) -> bool:
    return a.kind == b.kind and math.hypot(a.xy[0] - b.xy[0], a.xy[1] - b.xy[1]) < 0.5


# --------------------------------------------------------------------------- explorers


class ExplorerBase:
    """What both explorers share: goal following, progress checks, blacklisting, recovery."""

    name = "base"
    give_up_unreachable = True  # frontiers the planner cannot reach are blacklisted at once

    def __init__(self, cfg: ExplorationConfig, clock: Callable[[], float]) -> None:
        self.cfg = cfg
        self.cell = cfg.map.cell_size
        self.state = State.START
        self.transitions: Counter[str] = Counter()
        self.log: list[tuple[float, str, str, str]] = []
        self.goal: Goal | None = None
        self.blacklist = Blacklist(radius=max(0.5, 2 * cfg.robot.radius))
        self.t = 0.0
        self.clock = clock
        self.planning_time = 0.0
        self.plans = 0
        self.goals_reached = 0
        self.recoveries = 0
        self.failed_in_row = 0
        self.stuck = False
        self.recovery_until = 0.0
        self.recovery_phase = ""
        self.last_moved = 0.0
        self.last_pose: tuple[float, float] | None = None
        self.visits: Counter[tuple[int, int]] = Counter()
        self.replan_period = 1.0
        self.fallback_replan_period = 10.0
        self.command: tuple[float, float, float] | None = None
        self.keep_progress = False
        self.spun = False
        self.visited_gateways: set[str] = set()

    def set_state(self, new: State, why: str = "") -> None:
        if new != self.state:
            self.transitions[f"{self.state.value}->{new.value}"] += 1
            self.log.append((round(self.t, 2), self.state.value, new.value, why))
            self.state = new

    # -- events from the C++ loop ------------------------------------------------

    def on_grid(self, key: tuple[int, int], pose: tuple[float, float, float]) -> None:
        """Hook: the robot entered another grid (hybrid map only)."""

    def map_changed(self) -> None:
        """Hook: time has passed since the last decision, so the map may have changed."""

    def redecide(self, pose: tuple[float, float, float]) -> None:
        raise NotImplementedError

    def replan_fallback(self, pose: tuple[float, float, float]) -> None:
        raise NotImplementedError

    def decide(self, pose: tuple[float, float, float]) -> None:
        raise NotImplementedError

    def crossing_failed(self, gateway: str) -> None:
        """Hook: the crossing point of `gateway` was reached without changing grid."""

    def react(
        self, event: str, pose: tuple[float, float, float], key: tuple[int, int] | None = None
    ) -> None:
        """One decision, on an event of the step loop (names of _core.SimEvent, lower case).

        Afterwards `self.goal` is the goal to follow (None: none), or `self.command` a fixed
        (v, w, seconds) to drive, or the state is DONE."""
        self.note_motion(pose)
        self.command = None
        old_goal = self.goal
        self.map_changed()
        if event == "grid_changed" and key is not None:
            self.on_grid(key, pose)
        elif event == "arrived" and self.goal is not None:
            if self.goal.kind == "gateway" and self.goal.node is not None:
                # At the crossing point without having changed grid: this gateway does not
                # take the robot across (no second try).
                self.visited_gateways.add(self.goal.node)
                self.crossing_failed(self.goal.node)
            g0 = self.goal
            self.note_arrival()
            self.set_state(State.LOCAL_EXPLORATION, "goal reached")
            if g0.kind in ("frontier", "fallback") and g0.look_at is not None:
                # Face the frontier: the laser sees only ahead, so a frontier beside or behind
                # the robot is resolved by turning towards it.
                err = _wrap(math.atan2(g0.look_at[1] - pose[1], g0.look_at[0] - pose[0]) - pose[2])
                if abs(err) > math.radians(45):
                    w = math.copysign(math.radians(self.cfg.robot.w_max_deg) * 0.8, err)
                    self.recovery_phase = "look"
                    self.command = (0.0, w, abs(err) / abs(w))
                    return
        elif event == "blocked" or (
            event in ("no_progress", "timeout") and self.failed_in_row >= 2
        ):
            if event != "blocked" and self.goal is not None:
                self.give_up(event)
            self.start_recovery("no opening" if event == "blocked" else "goals keep failing")
            return
        elif event in ("no_progress", "timeout") and self.goal is not None:
            self.give_up(event)
            self.set_state(State.LOCAL_EXPLORATION, f"goal given up ({event})")
        elif event == "command_done" and self.recovery_phase == "look":
            self.recovery_phase = ""
        elif event == "command_done":
            self.recovery_phase = ""
            self.goal = None
            self.set_state(State.LOCAL_EXPLORATION, "recovered")
        elif event == "replan_due" and self.goal is not None and self.goal.kind == "fallback":
            # Re-plan the dense-map path with what the map learnt (not a new budgeted fallback).
            self.timed_plan(lambda: self.replan_fallback(pose))
            self.keep_progress = (
                self.goal is not None and old_goal is not None and _same_place(self.goal, old_goal)
            )
            return
        elif event == "replan_due" and self.goal is not None and self.goal.kind == "frontier":
            self.timed_plan(lambda: self.redecide(pose))
            self.keep_progress = (
                self.goal is not None and old_goal is not None and _same_place(self.goal, old_goal)
            )
            return
        if self.is_stuck():
            self.stuck = True
            self.goal = None
            self.set_state(State.DONE, "stuck")
            return
        if self.state == State.START and not self.spun:
            # A first turn on the spot: the laser sees 180 degrees, the map starts with all around.
            self.spun = True
            w = math.radians(self.cfg.robot.w_max_deg) * 0.8
            self.recovery_phase = "look"
            self.command = (0.0, w, 2 * math.pi / w)
            return
        if self.goal is None and self.state != State.DONE:
            self.timed_plan(lambda: self.decide(pose))
        self.keep_progress = False

    def give_up(self, reason: str) -> None:
        g = self.goal
        if g is not None:
            if g.node is not None and g.kind == "gateway":
                self.blacklist.nodes.add(g.node)
            if g.target is not None:
                self.blacklist.nodes.add(g.target)
            self.blacklist.add_point(g.look_at or g.xy, g.kind, reason)
        self.goal = None
        self.failed_in_row += 1

    def note_motion(self, pose: tuple[float, float, float]) -> None:
        if (
            self.last_pose is None
            or math.hypot(pose[0] - self.last_pose[0], pose[1] - self.last_pose[1]) > 0.3
        ):
            self.last_pose = (pose[0], pose[1])
            self.last_moved = self.t
            self.failed_in_row = 0

    def start_recovery(self, why: str) -> None:
        """Turn half a turn on the spot: a disc robot can always turn, and VFH+ then sees what
        was behind it (backing off blind could hit what the laser never saw)."""
        self.recoveries += 1
        self.recovery_phase = "turn"
        self.set_state(State.RECOVERY, why)
        w = math.radians(self.cfg.robot.w_max_deg) * 0.6
        self.command = (0.0, w, math.pi / w)

    def is_stuck(self) -> bool:
        """No 0.3 m of motion for many stuck windows while goals keep failing, recoveries
        included."""
        return self.failed_in_row >= 8 and self.t - self.last_moved > 6 * self.cfg.stuck_time

    def goal_from_path(
        self, kind: str, path: np.ndarray, look_at: tuple[float, float] | None = None, **kw: Any
    ) -> Goal:
        xy = (float(path[-1, 0]), float(path[-1, 1])) if len(path) else (0.0, 0.0)
        return Goal(kind, xy, path, self.t, look_at=look_at, best_time=self.t, **kw)

    def timed_plan(self, fn: Callable[[], Any]) -> Any:
        t0 = self.clock()
        try:
            return fn()
        finally:
            self.planning_time += self.clock() - t0
            self.plans += 1

    def note_arrival(self) -> None:
        """A frontier goal reached twice without the frontier going away cannot be resolved from
        where the planner can take the robot: give it up (blacklist)."""
        g = self.goal
        assert g is not None
        self.goals_reached += 1
        la = g.look_at
        if g.kind in ("frontier", "fallback") and la is not None:
            k = (int(la[0] / self.cell) // 4, int(la[1] / self.cell) // 4)
            self.visits[k] += 1
            if self.visits[k] >= 2:
                self.blacklist.add_point(la, "frontier", "unresolved")
        self.goal = None

    # -- frontier goals (shared by both explorers) --------------------------------

    def choose_frontier(
        self,
        planner: PatchPlanner,
        patch: np.ndarray,
        origin: tuple[int, int],
        region: tuple[int, int, int, int] | None,
        model: Any,
    ) -> tuple[tuple[int, int], tuple[float, float]] | None:
        return self.frontier_goal(
            planner, patch, origin, region, model, note=self.give_up_unreachable
        )

    def frontier_goal(
        self,
        planner: PatchPlanner,
        patch: np.ndarray,
        origin: tuple[int, int],
        region: tuple[int, int, int, int] | None,
        model: Any,
        note: bool,
    ) -> tuple[tuple[int, int], tuple[float, float]] | None:
        """The reachable, non-blacklisted frontier representative of least path cost.

        A representative (the K-means centre snapped to its group) can sit where the robot cannot
        stand, e.g. at a door jamb; the goal is then the cheapest reachable cell near it, or else
        the cheapest reachable cell of its group."""
        groups = _core.extract_frontiers(
            patch,
            origin,
            region,
            self.cfg.frontier_min_size,
            self.cfg.frontier_k,
            model.p_free,
            model.p_occupied,
        )
        if not groups:
            return None
        best: tuple[float, tuple[int, int], tuple[float, float]] | None = None
        radius_cells = int(math.ceil((self.cfg.robot.radius + 0.45) / self.cell))
        left: list[tuple[float, float]] = []
        for grp in groups:
            reps = np.asarray(grp.representatives, dtype=np.int64).reshape(-1, 2)
            centres = (reps + 0.5) * self.cell
            keep = ~self.blacklist.near(centres)
            for rep, ctr in zip(reps[keep], centres[keep]):
                # Goals stay inside the region (the current grid): a goal in the halo would take
                # the robot out of the grid it is exploring.
                cost, cell = planner.best_near((int(rep[0]), int(rep[1])), radius_cells, region)
                look = (float(ctr[0]), float(ctr[1]))
                if cell is None:
                    cells = np.asarray(grp.cells, dtype=np.int64).reshape(-1, 2)
                    costs = planner.cost_at(cells)
                    if region is not None:
                        inside = (
                            (cells[:, 0] - origin[0] >= region[0])
                            & (cells[:, 0] - origin[0] < region[0] + region[2])
                            & (cells[:, 1] - origin[1] >= region[1])
                            & (cells[:, 1] - origin[1] < region[1] + region[3])
                        )
                        costs = np.where(inside, costs, np.inf)
                    k = int(np.argmin(costs)) if len(costs) else 0
                    if len(costs) == 0 or not np.isfinite(costs[k]):
                        left.append(look)
                        continue
                    cost, cell = float(costs[k]), (int(cells[k, 0]), int(cells[k, 1]))
                    look = ((cell[0] + 0.5) * self.cell, (cell[1] + 0.5) * self.cell)
                if best is None or cost < best[0]:
                    best = (cost, cell, look)
        if best is None and note:
            # Everything left is unreachable: note it as such (DESIGN: blacklisted).
            for ctr in left:
                self.blacklist.add_point(ctr, "frontier", "unreachable")
            return None
        return None if best is None else (best[1], best[2])


class HybridExplorer(ExplorerBase):
    """The paper's explorer: local frontiers in the current grid, global search over the graph."""

    name = "hybrid"
    # A frontier out of reach from this area may belong to another area of the same grid,
    # reached through another gateway: it is not given up when the local search misses it.
    give_up_unreachable = False

    def __init__(self, hmap: HybridMap, cfg: ExplorationConfig, clock: Callable[[], float]) -> None:
        super().__init__(cfg, clock)
        self.hmap = hmap
        self.topo = TopologyUpdater(hmap, cfg)
        self.key: tuple[int, int] | None = None
        self.region = self.topo.region
        self.last_plan = -1e9
        self.orphan_checked: dict[tuple[int, int], float] = {}
        self.chosen: Counter[str] = Counter()
        self.global_target: str | None = None
        self.frontier_cache: dict[tuple[int, int], tuple[float, bool]] = {}
        self.revived: Counter[tuple[int, int]] = Counter()
        self.fallbacks = 0
        self.topology_time = 0.0
        self.failed_crossings: set[str] = set()

    # -- topology --------------------------------------------------------------

    def grid_planner(
        self, key: tuple[int, int], pose: tuple[float, float, float]
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        return self.topo.grid_planner(key, pose)

    def on_grid_change(
        self, old: tuple[int, int] | None, new: tuple[int, int], pose: tuple[float, float, float]
    ) -> None:
        area, entrance, left, planner = self.topo.on_grid_change(old, new, pose)
        g = self.hmap.graph
        # Whether the new area has frontiers is known at once: its reachable frontiers.
        patch, origin = planner.patch, planner.origin
        g.set_frontiers(
            area,
            self.frontier_goal(planner, patch, origin, self.region, self.hmap.model, note=False)
            is not None,
        )
        for n in (entrance, left):
            if n is not None:
                self.visited_gateways.add(n)
                cp = g.counterpart(n)
                if cp is not None:
                    self.visited_gateways.add(cp)

    def reevaluate(self, pose: tuple[float, float, float], planner: PatchPlanner) -> None:
        assert self.key is not None
        self.topo.reevaluate(self.key, pose, planner)

    # -- decisions -------------------------------------------------------------

    def decide(self, pose: tuple[float, float, float]) -> None:
        assert self.key is not None
        planner, patch, origin = self.grid_planner(self.key, pose)
        self.last_plan = self.t
        g = self.hmap.graph
        if self.state in (State.START, State.LOCAL_EXPLORATION, State.MOVING_LOCAL):
            choice = self.choose_frontier(planner, patch, origin, self.region, self.hmap.model)
            if choice is not None:
                cell, look = choice
                path = planner.path_world(cell)
                self.goal = self.goal_from_path("frontier", path, look_at=look)
                self.set_state(State.MOVING_LOCAL, "frontier")
                return
            area = g.current_area
            if area is not None and area in g.graph:
                g.set_frontiers(area, False)
            self.reevaluate(pose, planner)
            self.set_state(State.GLOBAL_EXPLORATION, "area explored")
        # Global exploration over the graph: keep the candidate chosen until it is reached or
        # fails (the global path is followed lazily, leg by leg).
        while True:
            target = self.global_target if self.still_candidate(self.global_target) else None
            fresh = target is None
            if fresh:
                target = self.global_candidate(pose)
                self.global_target = target
            if target is None and self.revive_frontier_grids():
                continue
            if target is None and self.fallback_frontier(pose):
                return
            if target is None:
                self.note_unreachable_frontiers()
                self.set_state(State.DONE, "no candidates")
                return
            g = self.hmap.graph
            if fresh:
                # Areas are re-created on every entry, so their budget is kept per grid.
                budget_key = f"grid{g.grid_of(target)}" if g.is_area(target) else target
                self.chosen[budget_key] += 1
                if self.chosen[budget_key] > 6:
                    # Chosen again and again without being resolved: its progress budget is spent.
                    self.blacklist.nodes.add(target)
                    self.blacklist.add_point(g.position(target), "candidate", "budget")
                    self.global_target = None
                    continue
            if self.go_towards(target, pose, planner):
                return
            self.blacklist.nodes.add(target)
            self.global_target = None

    def still_candidate(self, node: str | None) -> bool:
        g = self.hmap.graph
        if node is None or node not in g.graph or node in self.blacklist.nodes:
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
        (at most once per grid every 20 s of simulated time)."""
        g = self.hmap.graph
        orphans: dict[tuple[int, int], list[str]] = {}
        for n in g.unexplored_gateways():
            if not g.linked_areas(n) and n not in self.visited_gateways:
                orphans.setdefault(g.grid_of(n), []).append(n)
        for key, nodes in orphans.items():
            if key == self.key or self.t - self.orphan_checked.get(key, -1e9) < 20.0:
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

    def global_candidate(self, pose: tuple[float, float, float]) -> str | None:
        """Unexplored gateways first, then areas with frontiers; the closest in a straight line,
        among those the graph connects to the current area."""
        g = self.hmap.graph
        cur = g.current_area
        if cur is None or cur not in g.graph:
            return None
        self.link_orphans()
        dist = g.distances_from(cur)
        bad = self.blacklist.nodes | self.visited_gateways
        gws = [
            n
            for n in g.unexplored_gateways()
            if n in dist and n not in bad and self.leads_somewhere(n)
        ]
        if gws:
            return self.closest(gws, dist, pose)
        areas = [
            a
            for a in g.areas_with_frontiers()
            if a in dist
            and a != cur
            and a not in self.blacklist.nodes
            and self.chosen[f"grid{g.grid_of(a)}"] <= 6
        ]
        if areas:
            return self.closest(areas, dist, pose)
        return None

    def closest(
        self, nodes: list[str], dist: dict[str, float], pose: tuple[float, float, float]
    ) -> str | None:
        """The candidate closest to the robot: in a straight line (the paper), or along the
        graph (config.candidate_distance == 'graph')."""
        g = self.hmap.graph
        if self.cfg.candidate_distance == "graph":
            return min(
                nodes,
                key=lambda n: (
                    dist[n],
                    math.hypot(g.position(n)[0] - pose[0], g.position(n)[1] - pose[1]),
                ),
            )
        return g.nearest(nodes, (pose[0], pose[1]))

    def grid_frontier_reps(self, key: tuple[int, int]) -> np.ndarray:
        """World centres (k, 2) of a grid's frontier representatives that are not blacklisted."""
        m = self.hmap.model
        n = self.cfg.map.grid_cells
        patch, origin = self.hmap.supergrid.grid_patch(key, 1)
        groups = _core.extract_frontiers(
            patch,
            (int(origin[0]), int(origin[1])),
            (1, 1, n, n),
            self.cfg.frontier_min_size,
            1,
            m.p_free,
            m.p_occupied,
        )
        reps = [np.asarray(gr.representatives).reshape(-1, 2) for gr in groups]
        if not reps:
            return np.zeros((0, 2))
        centres = (np.concatenate(reps) + 0.5) * self.cell
        return centres[~self.blacklist.near(centres)]

    def fallback_frontier(self, pose: tuple[float, float, float]) -> bool:
        """The graph offers no candidate but frontiers remain (a gap in the topology): plan once
        over the super grid's dense view to the cheapest remaining frontier, like the global-grid
        baseline would. Counted in the stats (fallback_plans); at most 30 per run."""
        if self.fallbacks >= 30 or not any(
            len(self.grid_frontier_reps((int(k[0]), int(k[1])))) for k in self.hmap.supergrid.keys()
        ):
            return False
        self.fallbacks += 1
        arr, origin = self.hmap.dense()
        start = self.hmap.supergrid.world_to_cell(pose[0], pose[1])
        # A rare rescue over the whole map: without the zigzag term (half the search).
        planner = PatchPlanner(
            arr,
            origin,
            self.cell,
            self.cfg,
            self.hmap.model,
            None,
            (int(start[0]), int(start[1])),
            turn_penalty=False,
        )
        choice = self.frontier_goal(planner, arr, origin, None, self.hmap.model, note=True)
        if choice is None:
            return False
        cell, look = choice
        # Kind "fallback": followed to its end, not re-decided locally every replan period.
        self.goal = self.goal_from_path("fallback", planner.path_world(cell), look_at=look)
        self.set_state(State.MOVING_LOCAL, "fallback: frontier over the dense map")
        return True

    def replan_fallback(self, pose: tuple[float, float, float]) -> None:
        self.goal = None
        self.fallbacks -= 1
        if not self.fallback_frontier(pose):
            self.set_state(State.LOCAL_EXPLORATION, "fallback goal explored")
            self.decide(pose)

    def note_unreachable_frontiers(self) -> None:
        """At the end, the frontiers left are the ones no area could reach: blacklisted as such."""
        for key in self.hmap.supergrid.keys():
            for c in self.grid_frontier_reps((int(key[0]), int(key[1]))):
                self.blacklist.add_point((c[0], c[1]), "frontier", "unreachable")

    def revive_frontier_grids(self) -> bool:
        """Before declaring the exploration complete, look for frontiers in every grid: the graph
        can miss some (an area left early, a gateway seen but never crossed). Their areas get
        their frontier flag back and the gateways into them become candidates again. Returns
        whether anything was revived (each grid at most a few times: the budget)."""
        g = self.hmap.graph
        revived = False
        for key in self.hmap.supergrid.keys():
            key = (int(key[0]), int(key[1]))
            if self.revived[key] >= 3 or len(self.grid_frontier_reps(key)) == 0:
                continue
            self.revived[key] += 1
            self.chosen[f"grid{key}"] = 0
            areas = [a for a in g.areas_in(key) if a not in self.blacklist.nodes]
            for a in areas:
                g.set_frontiers(a, True)
            into = [
                gw
                for nb_edge, nb in (
                    ("S", (key[0], key[1] + 1)),
                    ("N", (key[0], key[1] - 1)),
                    ("W", (key[0] + 1, key[1])),
                    ("E", (key[0] - 1, key[1])),
                )
                for gw in g.gateways_in(nb)
                if g.graph.nodes[gw]["edge"] == nb_edge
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
        if self.t - when > 2.0:
            # The far grid plus a band around it: an unobserved far grid has its frontier on
            # our side of the edge.
            halo = self.cfg.map.lookahead_cells + 2
            patch, origin = self.hmap.supergrid.grid_patch(key, halo)
            n = self.cfg.map.grid_cells + 2 * halo
            m = self.hmap.model
            has = bool(
                _core.extract_frontiers(
                    patch,
                    (int(origin[0]), int(origin[1])),
                    (1, 1, n - 2, n - 2),
                    self.cfg.frontier_min_size,
                    1,
                    m.p_free,
                    m.p_occupied,
                )
            )
            self.frontier_cache[key] = (self.t, has)
        if not has:
            self.visited_gateways.add(gateway)
        return has

    def crossing_failed(self, gateway: str) -> None:
        """A gateway whose crossing point does not take the robot across leaves the global
        paths from the current area (else every candidate behind it sends the robot back to the
        same point, again and again without time passing)."""
        self.failed_crossings.add(gateway)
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

    def go_towards(
        self, target: str, pose: tuple[float, float, float], planner: PatchPlanner
    ) -> bool:
        """Follow the global path lazily: plan only to the next gateway of the current grid."""
        g = self.hmap.graph
        cur = g.current_area
        node: str | None = None
        for _ in range(4):
            path = g.global_path(cur, target) if cur is not None else None
            if not path:
                return False
            if g.is_area(target) and g.grid_of(target) == self.key and len(path) <= 1:
                g.set_frontiers(target, False)
                return False
            # First gateway of the current grid on the path: cross it.
            node = next((n for n in path[1:] if g.is_gateway(n) and g.grid_of(n) == self.key), None)
            if node is None or node not in self.failed_crossings:
                break
            # A re-evaluation linked a crossing that failed before: cut it again, plan again.
            self.cut_crossing(node)
            node = None
        if node is None:
            return False
        cell = self.topo.gateway_cell(node, self.cfg.crossing_overshoot)
        cost, best = planner.best_near(cell, 2)
        if best is None:
            if cur is not None:
                g.set_reachability(cur, {node: False})
            return False
        goal_path = planner.path_world(best)
        self.goal = self.goal_from_path("gateway", goal_path, node=node, target=target)
        self.set_state(State.MOVING_GATEWAY, f"to {target} via {node}")
        return True

    # -- per step ----------------------------------------------------------------

    def map_changed(self) -> None:
        self.topo.version = int(round(self.t * 1000))

    def on_grid(self, key: tuple[int, int], pose: tuple[float, float, float]) -> None:
        """The robot entered grid `key` (or started in it): the topology update of §II-C."""
        old = self.key
        self.key = key
        fresh = not self.hmap.graph.areas_in(key)
        t0 = self.clock()
        self.on_grid_change(old, key, pose)
        self.topology_time += self.clock() - t0
        across = None
        if (
            self.goal is not None
            and self.goal.node is not None
            and self.goal.node in self.hmap.graph.graph
        ):
            g0 = self.hmap.graph
            across = neighbour_key(
                g0.grid_of(self.goal.node), g0.graph.nodes[self.goal.node]["edge"]
            )
        if self.state == State.MOVING_GATEWAY and self.goal is not None and key == across:
            # Crossed: on to the next leg, planned in the new grid. A crossed gateway is
            # explored whether or not its other side matched (no second try). Any other grid
            # change on the way (a path along a grid edge) keeps the path being followed.
            if self.goal.node is not None:
                self.visited_gateways.add(self.goal.node)
            tgt = self.global_target
            g = self.hmap.graph
            if tgt is not None and (
                tgt == self.goal.node
                or tgt not in g.graph
                or (g.is_area(tgt) and g.grid_of(tgt) == key)
            ):
                self.global_target = None  # the candidate is reached
            self.goals_reached += 1
            self.goal = None
            self.set_state(State.GLOBAL_EXPLORATION, "crossed into new grid")
        if self.state == State.GLOBAL_EXPLORATION and (fresh or self.global_target is None):
            # A new grid, or the candidate reached: explore locally first (§II-E/F).
            self.global_target = None
            self.set_state(State.LOCAL_EXPLORATION, "entered grid")

    def redecide(self, pose: tuple[float, float, float]) -> None:
        self.goal = None
        self.state = State.LOCAL_EXPLORATION
        self.decide(pose)


class GlobalExplorer(ExplorerBase):
    """Baseline: Yamauchi nearest-frontier exploration, Dijkstra over one dense global grid."""

    name = "global"

    def __init__(
        self, dense: Any, model: Any, cfg: ExplorationConfig, clock: Callable[[], float]
    ) -> None:
        super().__init__(cfg, clock)
        self.dense = dense
        self.model = model
        self.last_plan = -1e9

    def decide(self, pose: tuple[float, float, float]) -> None:
        self.last_plan = self.t
        arr = np.asarray(self.dense.array())
        origin = self.dense.origin
        origin = (int(origin[0]), int(origin[1]))
        start = self.dense.world_to_cell(pose[0], pose[1])
        planner = PatchPlanner(
            arr, origin, self.cell, self.cfg, self.model, None, (int(start[0]), int(start[1]))
        )
        choice = self.choose_frontier(planner, arr, origin, None, self.model)
        if choice is None:
            self.set_state(State.DONE, "no frontiers")
            return
        cell, look = choice
        self.goal = self.goal_from_path("frontier", planner.path_world(cell), look_at=look)
        self.set_state(State.MOVING_LOCAL, "nearest frontier")

    def redecide(self, pose: tuple[float, float, float]) -> None:
        self.goal = None
        self.decide(pose)
