"""What both explorers share: reacting to the step loop's events through the state machine,
goal following, progress, setting goals aside and recovery."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from .. import _core
from ..config import ExplorationConfig
from ..geometry import wrap_angle
from ..planning import PatchPlanner
from ..planning.patch import ClosedPassages, Trail, any_near, close_cells
from .frontiers import (
    MEASURED_NARROW,
    Region,
    averaged_points,
    frontier_options,
    leads_to_room,
    passable_clearance_verdict,
    passable_mask,
    passage_clearance,
)
from .goals import Goal, GoalKind, SetAside, Visits
from .machine import Event, Flow, Moves, State, StateMachine, Step, handler_for, tail
from .strategies import Strategy, make_strategy

Pose = tuple[float, float, float]
#: A fixed (v, w, seconds) drive: turns on the spot.
Command = tuple[float, float, float]
T = TypeVar("T")
#: Reasons a frontier was set aside after the robot had reached it and looked at it.
LOOKED_AT = frozenset({"unresolved", "retried by the final sweep"})
#: Why a frontier no search reaches was left: the first makes the run incomplete.
MAYBE_PASSABLE = "unreachable: a passage the map may draw too narrow"
#: Goals that serve a frontier: faced on arrival, counted as visits to it.
FACES_FRONTIER = frozenset({GoalKind.FRONTIER, GoalKind.FALLBACK, GoalKind.PROBE})
NO_PASSAGE = "unreachable: no passage the robot fits through"
#: Why a frontier behind a passage the map may draw too narrow does not keep the run incomplete.
PROBED_LOOKED_AT = "reached by a probe and faced"
#: The probe's disc, this many cells smaller than the robot's. `maybe_mask` keeps its disc's
#: centre (sampled at half cells) a cell less half a cell from the occupied half cells' centres,
#: a quarter cell inside their cell; the planner measures between cell centres, half a cell
#: inside, and its centre lies up to 0.36 cells from the mask's: with 1.5 cells off, the probe's
#: planner reaches every frontier `maybe_mask` reaches.
PROBE_SHRINK_CELLS = 1.5
#: How far ahead of a stuck robot its path is searched for a narrow passage, and how close two
#: closed passages may be before they count as one (metres).
BOTTLENECK_AHEAD = 1.0
BOTTLENECK_SAME_M = 0.3
#: Most samples of the end-of-run check for passages the map may draw too narrow at half a cell
#: (4 a cell); a larger map is checked at cell centres.
PASSABLE_SUB_CELLS_MAX = 64_000_000
#: Margin round the robot and its goal of the search that checks a detour exists (metres).
DETOUR_MARGIN = 8.0
#: Largest side (cells) of that search; beyond it the goal counts as not reachable round the
#: passage (kept open the first time, closed on a second failure there).
DETOUR_MAX_CELLS = 1500
#: Longest side (cells) of a path's bounding box that `Explorer.path_clear` reads.
HOLD_PATH_CELLS = 400


@dataclass
class Progress:
    """When the robot last moved `moved_m`, and the goals failed since."""

    moved_m: float
    last_pose: tuple[float, float] | None = None
    last_moved: float = 0.0
    failures: int = 0

    def note(self, pose: Pose, t: float) -> None:
        p = self.last_pose
        if p is None or math.hypot(pose[0] - p[0], pose[1] - p[1]) > self.moved_m:
            self.last_pose = (pose[0], pose[1])
            self.last_moved = t
            self.failures = 0

    def stuck(self, t: float, cfg: ExplorationConfig) -> bool:
        """Goals keep failing and the robot has not moved for many stuck windows, recoveries
        included."""
        tu = cfg.tuning
        return (
            self.failures >= tu.stuck_failures
            and t - self.last_moved > tu.stuck_windows * cfg.stuck_time
        )


class Explorer:
    """Reacts to the events of the C++ step loop (`react`). Afterwards `goal` is the goal to
    follow (None: none), or `command` a fixed drive, or `state` is DONE."""

    name = "base"

    def __init__(self, cfg: ExplorationConfig, clock: Callable[[], float]) -> None:
        self.cfg = cfg
        self.tuning = cfg.tuning
        self.cell = cfg.map.cell_size
        self.clock = clock
        self.machine = StateMachine()
        self.strategy: Strategy = make_strategy(cfg)
        self.goal: Goal | None = None
        self.command: Command | None = None
        self.keep_progress = False
        self.set_aside = SetAside(
            radius=max(self.tuning.set_aside_radius, 2 * cfg.robot.radius),
            max_tries=self.tuning.set_aside_tries,
            probe=self.known_near,
        )
        # What the run left: reachable frontiers abandoned, frontiers no search reaches.
        self.abandoned: list[dict[str, Any]] = []
        self.unreachable: list[dict[str, Any]] = []
        # Reachable frontiers the robot looked at without resolving them (account_for_frontiers).
        self.looked_at: list[dict[str, Any]] = []
        self.first_xy: tuple[float, float] | None = None  # where the run started
        # Passages the robot failed to get through, closed to the planners (close_bottleneck).
        self.closed = ClosedPassages()
        # The cells the robot's centre has been in, open to the planners (fed by the loop).
        self.trail = Trail(self.cell)
        self.visits = Visits(self.cell, self.tuning.visit_block_cells)
        self.sweep_visits = Visits(self.cell, self.tuning.visit_block_cells)  # sweep's choices
        self.probed: list[tuple[float, float]] = []  # frontiers probed (`probe`)
        self.probes_reached: list[tuple[float, float]] = []  # ... and reached and faced
        # A passage a probe did not pass, to measure with the laser: (point, heading of the way).
        self.measure_at: tuple[tuple[float, float], float] | None = None
        self.measuring_stand = False  # standing for the scans (`stand_to_measure`)
        self.scan_request = 0  # scans to take standing still (handed over by `take_scans`)
        self.scans: tuple[np.ndarray, np.ndarray, np.ndarray] | None = (
            None  # (poses, ranges, angles) taken
        )
        self.measured: list[dict[str, Any]] = []  # every passage measured, for stats.json
        self.progress = Progress(self.tuning.moved_m)
        self.t = 0.0
        self.stuck = False
        self.planning_time = 0.0
        self.plans = 0
        self.goals_reached = 0
        self.recoveries = 0
        self.held = 0  # replan periods a frontier goal was kept without a decision
        self.held_goal: tuple[Goal, float] | None = None  # the goal kept, since when

    @property
    def state(self) -> State:
        return self.machine.state

    @property
    def log(self) -> list[tuple[float, str, str, str]]:
        return self.machine.log

    def react(self, event: Event, pose: Pose, key: tuple[int, int] | None = None) -> None:
        """One decision, on an event of the step loop."""
        if self.first_xy is None:
            self.first_xy = (pose[0], pose[1])
        self.progress.note(pose, self.t)
        self.command = None
        self.keep_progress = False
        self.map_changed()
        moves = Moves(self.machine.state)
        step = Step(event, pose, key)
        if handler_for(moves.state, event)(self, moves, step) is Flow.DECIDE:
            tail(self, moves, pose)
        self.machine.apply(moves, self.t)

    # -- what the explorers decide (overridden) --------------------------------------------

    def decide(self, moves: Moves, pose: Pose) -> None:
        """A new goal (or DONE) when there is none."""
        raise NotImplementedError

    def redecide(self, moves: Moves, pose: Pose) -> None:
        """The replan period of a frontier goal is up: decide again with what the map learnt."""
        self.goal = None
        self.decide(moves, pose)

    def replan_fallback(self, moves: Moves, pose: Pose) -> None:
        """The replan period of a whole-map goal is up (hybrid map only)."""

    def goal_holds(self, pose: Pose) -> bool:
        """Whether the frontier goal is kept at its replan period without a new decision: with a
        strategy that keeps its target while the target is a candidate (the tour), for up to
        ``tour.hold_s`` from its first check, as long as its frontier is still there (at least
        ``frontier_min_size`` frontier cells within ``tour.track_cells`` of the point it faces)
        and no cell of the path left to drive has become occupied. The decision it saves would
        keep the same target (its frontier is still a candidate) and only re-plan the path to
        it: FUEL re-plans on the same two events, the target seen or the path blocked."""
        g, hold = self.goal, self.cfg.tour.hold_s
        if (
            hold <= 0.0
            or g is None
            or g.kind is not GoalKind.FRONTIER
            or g.look_at is None
            or not self.strategy.keeps_target
        ):
            return False
        if self.held_goal is None or self.held_goal[0] is not g:
            self.held_goal = (g, self.t)
        if self.t - self.held_goal[1] >= hold:
            return False
        t0 = self.clock()
        try:
            ok = self.frontier_at(g.look_at) and self.path_clear(g.path, pose)
        finally:
            self.planning_time += self.clock() - t0
        self.held += int(ok)
        return ok

    def frontier_at(self, xy: tuple[float, float]) -> bool:
        """At least ``frontier_min_size`` frontier cells within ``tour.track_cells`` (in x and y)
        of the cell of `xy`."""
        k = self.cfg.tour.track_cells
        cx, cy = int(math.floor(xy[0] / self.cell)), int(math.floor(xy[1] / self.cell))
        side = 2 * k + 1
        patch = self.map_patch((cx - k - 1, cy - k - 1), side + 2)  # a halo of one cell
        mask = _core.frontier_mask(patch, (1, 1, side, side), self.model_of())
        return int(np.count_nonzero(mask)) >= self.cfg.frontier_min_size

    def path_clear(self, path: np.ndarray, pose: Pose) -> bool:
        """No cell of `path` (world points, (k, 2)) from the point nearest the robot on is
        occupied in the map; False for a path whose bounding box spans more than
        ``HOLD_PATH_CELLS`` cells (a decision is cheaper than reading it)."""
        if len(path) == 0:
            return False
        d = np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])
        cells = np.floor(path[int(np.argmin(d)) :] / self.cell).astype(np.int64)
        lo = cells.min(axis=0)
        side = int((cells.max(axis=0) - lo).max()) + 1
        if side > HOLD_PATH_CELLS:
            return False
        patch = self.map_patch((int(lo[0]), int(lo[1])), side)
        values = patch[cells[:, 1] - lo[1], cells[:, 0] - lo[0]]
        return not bool(np.any(values > self.model_of().occupied_threshold))

    def enter_grid(self, moves: Moves, key: tuple[int, int], pose: Pose) -> None:
        """The robot entered another grid (hybrid map only)."""

    def crossing_failed(self, gateway: str) -> None:
        """The crossing point of `gateway` was reached without changing grid."""

    def map_changed(self) -> None:
        """Time has passed since the last decision, so the map may have changed."""

    # -- shared mechanics -----------------------------------------------------------------

    def give_up(self, reason: str, pose: Pose) -> None:
        """Set the current goal aside (its place, its gateway and its candidate); a probe's
        passage is measured first (`start_measure`)."""
        g = self.goal
        if g is not None and g.kind is GoalKind.PROBE and len(g.path) >= 2:
            # Measure the narrowest place on the rest of its path before the run goes on
            # (`start_measure`): VFH+ may have stopped the robot metres from it.
            ahead = self.narrowest_ahead(np.asarray(g.path, dtype=np.float64), pose, math.inf)
            if ahead is not None and ahead[2] < self.narrow_clearance():
                self.measure_at = (ahead[0], ahead[1])
        if g is not None and g.kind is not GoalKind.PROBE:  # (a probe is tried once: `probed`)
            if g.node is not None and g.kind is GoalKind.GATEWAY:
                self.set_aside.nodes.add(g.node)
            if g.target is not None:
                self.set_aside.nodes.add(g.target)
            kind = "gateway" if g.kind is GoalKind.GATEWAY else "frontier"
            self.set_aside.add_point(g.look_at or g.xy, kind, reason)
        self.goal = None
        self.progress.failures += 1

    def fail_goal(self, reason: str, pose: Pose) -> str:
        """The goal failed (no progress, or VFH+ blocked after a recovery turn). When the robot
        was stuck before a narrow passage on its path, the passage is closed to the planners and
        the goal dropped without being set aside: the next plan goes round, or finds the goal
        unreachable. A passage is closed only when the goal stays reachable without it
        (`goal_reachable`), or when it is the only way and failed before (the first time the
        only way is kept open and the goal set aside), and the robot is not standing in it; the
        final sweep opens every closed passage again (`sweep`). Else the goal is
        set aside (`give_up`); a failed gateway leg also cuts the way to that gateway
        (`leg_failed`). Returns what was done, for the log."""
        if self.close_bottleneck(pose):
            self.goal = None
            self.progress.failures += 1
            return f"goal given up ({reason}): passage closed"
        g = self.goal
        if g is not None and g.kind is GoalKind.GATEWAY and g.node is not None:
            self.leg_failed(g.node)
        self.give_up(reason, pose)
        return f"goal given up ({reason})"

    def close_bottleneck(self, pose: Pose) -> bool:
        """Close the narrowest point of the goal's path within `BOTTLENECK_AHEAD` metres ahead
        of the robot if it is a narrow passage (clearance under radius + safety + a cell, where
        VFH+'s enlarged obstacles can shut the opening although the planner's disc fits) not
        closed before; the only way to the goal is kept open the first time it fails and closed
        the second; returns whether it did."""
        g = self.goal
        if g is None or g.kind in (GoalKind.GATEWAY, GoalKind.PROBE) or len(g.path) < 2:
            # (a gateway leg's path comes from the hierarchical planner; a probe's passage is
            # the question it asks, not a way to close)
            return False
        ahead = self.narrowest_ahead(np.asarray(g.path, dtype=np.float64), pose)
        if ahead is None or not ahead[2] < self.narrow_clearance():
            return False
        b = ahead[0]
        if math.hypot(b[0] - pose[0], b[1] - pose[1]) < self.cfg.robot.radius + 2 * self.cell:
            return False  # the robot stands in it: closing it would wall the robot in
        if self.closed.seen_near(b, BOTTLENECK_SAME_M):
            return False
        self.closed.add(b)
        if not self.timed_plan(lambda: self.goal_reachable(pose, g.xy)):
            if self.closed.kept_open_near(b, BOTTLENECK_SAME_M):
                return True  # the only way, failed again: closed until the final sweep
            self.closed.keep_open()  # the only way there: keep it open, set the goal aside
            return False
        return True

    def narrow_clearance(self) -> float:
        """Map clearance (m) under which a place on a path is a narrow passage: radius + safety
        + a cell, where VFH+'s enlarged obstacles can shut the opening although the planner's
        disc fits."""
        return self.cfg.robot.radius + self.cfg.safety_distance + self.cell

    def narrowest_ahead(
        self, path: np.ndarray, pose: Pose, reach: float = BOTTLENECK_AHEAD
    ) -> tuple[tuple[float, float], float, float] | None:
        """The point of `path` (world, (k, 2)) with the least clearance in the map within
        `reach` metres of path ahead of the robot's nearest path point: (point, heading of the
        path there, clearance in metres), or None when no path point lies that near."""
        d = np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])
        i = int(np.argmin(d))
        step = np.hypot(np.diff(path[i:, 0]), np.diff(path[i:, 1]))
        along = d[i] + np.concatenate([[0.0], np.cumsum(step)])
        ahead = path[i:][along <= reach]
        if len(ahead) == 0:
            return None
        cells = np.floor(ahead / self.cell).astype(np.int64)
        margin = int(math.ceil(1.0 / self.cell))  # the walls a metre round the points
        lo = cells.min(axis=0) - margin
        side = int((cells.max(axis=0) - lo).max()) + margin + 1
        patch = self.map_patch((int(lo[0]), int(lo[1])), side)
        occupied = (patch > self.model_of().occupied_threshold).astype(np.uint8)
        clearance = _core.distance_transform(occupied) * self.cell
        cells -= lo
        clr = clearance[cells[:, 1], cells[:, 0]]
        j = int(np.argmin(clr))
        a, b = path[i + max(j - 1, 0)], path[min(i + j + 1, len(path) - 1)]
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        return (float(ahead[j, 0]), float(ahead[j, 1])), heading, float(clr[j])

    def start_measure(self, moves: Moves, pose: Pose) -> None:
        """Turn to face the passage a probe did not pass (`measure_at`), then stand for
        `tuning.measure_scans` scans of it (`stand_to_measure`)."""
        assert self.measure_at is not None
        (x, y), _ = self.measure_at
        moves.to(State.MEASURING, "face a passage the probe did not pass")
        err = wrap_angle(math.atan2(y - pose[1], x - pose[0]) - pose[2])
        w = math.copysign(self.turn_rate(self.tuning.look_turn), err)
        self.measuring_stand = False
        self.command = (0.0, w, abs(err) / abs(w))

    def stand_to_measure(self) -> bool:
        """Facing the passage: stand still for the scans (True), or they are taken (False)."""
        if self.measuring_stand:
            return False
        self.measuring_stand = True
        self.scans = None
        self.scan_request = self.tuning.measure_scans
        self.command = (0.0, 0.0, self.tuning.measure_scans * self.cfg.dt)
        return True

    def take_scans(self, poses: np.ndarray, ranges: np.ndarray, angles: np.ndarray) -> None:
        """The scans the loop took while the robot stood (`scan_request`), and the laser's
        beam angles."""
        self.scans = (poses, ranges, angles)

    def measure(self, pose: Pose) -> str:
        """Measure the passage a probe did not pass on the scans taken standing before it: each
        beam's returns averaged (`averaged_points`: 1 cm of noise becomes 2 mm over 25 scans),
        the most a disc's centre can keep from them on its best way through
        (`passage_clearance`). Narrower than the robot's radius by more than the averaged noise
        could explain: closed for good, and the frontiers behind it are unreachable, with no
        passage (the run can be complete). Else, or not in view, the passage stays what the map
        says: a frontier behind it keeps the run incomplete. Returns what was found, for the
        log; every measurement goes to stats.json (`measured_passages`)."""
        assert self.measure_at is not None
        neck, heading = self.measure_at
        self.measure_at, self.measuring_stand = None, False
        laser, r = self.cfg.laser, self.cfg.robot.radius
        scans, self.scans = self.scans, None
        n = 0 if scans is None else len(scans[0])
        points = None
        if scans is not None:
            points = averaged_points(*scans, laser.max_range, laser.noise_sigma)
        clearance = None if points is None else passage_clearance(points, neck, heading, r)
        verdict = passable_clearance_verdict(clearance, r, laser.noise_sigma, n)
        self.measured.append(
            {
                "x": round(neck[0], 3),
                "y": round(neck[1], 3),
                "clearance_m": None if clearance is None else round(clearance, 4),
                "verdict": verdict,
            }
        )
        if verdict == MEASURED_NARROW:
            self.closed.close_measured(neck)
        return f"passage measured: {verdict}"

    def goal_reachable(self, pose: Pose, xy: tuple[float, float]) -> bool:
        """Whether a search from the robot over the map round it and `xy` (a square with
        `DETOUR_MARGIN` metres to spare, at most `DETOUR_MAX_CELLS` a side, else False), the
        closed passages closed, reaches the cell of `xy`."""
        lo = np.floor(np.minimum(pose[:2], xy) / self.cell - DETOUR_MARGIN / self.cell)
        hi = np.ceil(np.maximum(pose[:2], xy) / self.cell + DETOUR_MARGIN / self.cell)
        side = int(max(hi - lo)) + 1
        if side > DETOUR_MAX_CELLS:
            return False  # (a goal this far: no search of that size on a failure)
        origin = (int(lo[0]), int(lo[1]))
        patch = self.map_patch(origin, side)
        start = (int(np.floor(pose[0] / self.cell)), int(np.floor(pose[1] / self.cell)))
        planner = PatchPlanner(
            patch, origin, self.cell, self.cfg, self.model_of(), None, start,
            turn_penalty=False, closed=self.closed.array(), passed=self.trail.cells(),
        )  # fmt: skip
        goal = np.floor(np.asarray([xy]) / self.cell).astype(np.int64)
        return bool(np.isfinite(planner.cost_at(goal)[0]))

    def leg_failed(self, gateway: str) -> None:
        """The robot could not get to `gateway` on a global leg (the hybrid explorer cuts the
        current area's link to it; the baseline has no gateways)."""

    def note_arrival(self) -> None:
        """A frontier goal reached `frontier_visits` times without the frontier going away
        cannot be resolved from where the planner can take the robot: set it aside."""
        g = self.goal
        assert g is not None
        self.goals_reached += 1
        if g.kind is GoalKind.PROBE and g.look_at is not None:
            self.probes_reached.append(g.look_at)
        if g.kind in FACES_FRONTIER and g.look_at is not None:
            if self.visits.arrive(g.look_at) >= self.tuning.frontier_visits:
                self.set_aside.add_point(g.look_at, "frontier", "unresolved")
        self.goal = None

    def look_command(self, goal: Goal, pose: Pose) -> Command | None:
        """Face the frontier a goal served: the laser sees only ahead, so a frontier beside or
        behind the robot is resolved by turning towards it."""
        la = goal.look_at
        if goal.kind not in FACES_FRONTIER or la is None:
            return None
        err = wrap_angle(math.atan2(la[1] - pose[1], la[0] - pose[0]) - pose[2])
        if abs(err) <= math.radians(self.tuning.look_min_deg):
            return None
        w = math.copysign(self.turn_rate(self.tuning.look_turn), err)
        return (0.0, w, abs(err) / abs(w))

    def full_turn(self) -> Command:
        w = self.turn_rate(self.tuning.look_turn)
        return (0.0, w, 2 * math.pi / w)

    def start_recovery(self, moves: Moves, why: str) -> None:
        """Turn half a turn on the spot: a disc robot can always turn, and VFH+ then sees what
        was behind it (backing off blind could hit what the laser never saw)."""
        self.recoveries += 1
        moves.to(State.RECOVERY, why)
        w = self.turn_rate(self.tuning.recovery_turn)
        self.command = (0.0, w, math.pi / w)

    def turn_rate(self, share: float) -> float:
        return math.radians(self.cfg.robot.w_max_deg) * share

    def timed_plan(self, fn: Callable[[], T]) -> T:
        t0 = self.clock()
        try:
            return fn()
        finally:
            self.planning_time += self.clock() - t0
            self.plans += 1

    def extra_stats(self) -> dict[str, Any]:
        """Explorer-specific numbers for stats.json."""
        return {}

    def frontier_goal(
        self,
        planner: PatchPlanner,
        patch: np.ndarray,
        origin: tuple[int, int],
        region: Region | None,
        model: Any,
        pose: Pose,
        retry: bool = False,
    ) -> tuple[tuple[int, int], tuple[float, float]] | None:
        """The strategy's frontier among the reachable ones not set aside (with `retry`: not
        abandoned for good): (goal cell, point to face)."""
        options, _ = frontier_options(
            planner, patch, origin, region, self.cfg, model, self.set_aside, retry
        )
        best = self.strategy.pick_frontier(options, pose, planner)
        return None if best is None else (best.cell, best.look)

    def has_frontier(
        self,
        planner: PatchPlanner,
        patch: np.ndarray,
        origin: tuple[int, int],
        region: Region | None,
        model: Any,
    ) -> bool:
        """Whether any reachable frontier not set aside is left (the strategy is not asked)."""
        options, _ = frontier_options(
            planner, patch, origin, region, self.cfg, model, self.set_aside, False
        )
        return bool(options)

    # -- the end of a run -------------------------------------------------------------------

    def whole_map_search(
        self, pose: Pose, shrink: float = 0.0
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        """One search from the robot over the whole map: (planner, log-odds, origin); `shrink`
        metres off the planner's disc (a probe's)."""
        raise NotImplementedError

    def known_near(self, x: float, y: float) -> int:
        """Known cells of the map within a few cells of (x, y): a set-aside place is tried again
        when this changes."""
        k = self.tuning.retry_probe_cells
        c = (int(np.floor(x / self.cell)), int(np.floor(y / self.cell)))
        return int(np.count_nonzero(self.map_patch((c[0] - k, c[1] - k), 2 * k + 1)))

    def map_patch(self, origin: tuple[int, int], side: int) -> np.ndarray:
        """A square of the map's log-odds (unknown: 0) with its first cell at `origin`."""
        raise NotImplementedError

    def sweep(
        self,
        moves: Moves,
        pose: Pose,
        planner: PatchPlanner,
        arr: np.ndarray,
        origin: tuple[int, int],
    ) -> bool:
        """The run would end: every frontier of the whole map once more, searched from the robot
        (`planner`, over `arr`), goals set aside before included. A reachable one not abandoned
        for good becomes the goal; else the run is DONE, complete only when no reachable
        frontier is left."""
        choice = self.frontier_goal(planner, arr, origin, None, self.model_of(), pose, True)
        if choice is None and self.closed:
            # Nothing is given up for good behind a passage closed on the way: open them all
            # again (for good: none is closed twice) and search once more.
            self.closed.reopen_all()
            planner, arr, origin = self.whole_map_search(pose)
            choice = self.frontier_goal(planner, arr, origin, None, self.model_of(), pose, True)
        for _ in range(self.tuning.spin_events):
            if choice is None or self.sweep_nearer(planner, choice):
                break
            if self.sweep_visits.arrive(choice[1]) <= self.tuning.set_aside_tries:
                break
            # The sweep sent the robot to this frontier again and again and it stays: it cannot
            # be resolved from where the planner takes the robot (two such places would
            # otherwise take turns until the time limit).
            self.set_aside.abandon(choice[1], "frontier", "retried by the final sweep")
            choice = self.frontier_goal(planner, arr, origin, None, self.model_of(), pose, True)
        if choice is not None:
            cell, look = choice
            self.goal = Goal.along(GoalKind.FALLBACK, planner.path_world(cell), look_at=look)
            moves.to(State.MOVING_LOCAL, "final sweep: a frontier tried again")
            return True
        if self.probe(moves, pose, planner):
            return True
        self.account_for_frontiers(planner, arr, origin)
        why = (
            f"{len(self.abandoned)} reachable frontier(s) abandoned, "
            f"{self.maybe_passable()} unreachable through passages the map may draw too narrow"
            if self.outcome == "incomplete"
            else "no reachable frontier left"
        )
        moves.to(State.DONE, why)
        return False

    def probe(self, moves: Moves, pose: Pose, planner: PatchPlanner) -> bool:
        """Nothing the planner reaches is left: drive once to a frontier behind a passage the
        map may draw too narrow (`maybe_mask`: a wall's cell holds the wall anywhere in it, so
        a gap a few centimetres wider than the robot can measure a cell short), on a plan for a
        disc `PROBE_SHRINK_CELLS` cells smaller (`probe_passages`). The path is never
        re-planned; VFH+ decides on the laser (looking first where the passage is tight:
        `vfh_look_scans`). Each place is probed once (`tuning.same_goal_m`); a probe that does
        not get through measures the passage (`give_up`). Returns whether a probe was set."""
        if not self.cfg.probe_passages:
            return False
        wide, arr, origin = self.whole_map_search(pose, shrink=PROBE_SHRINK_CELLS * self.cell)
        options, _ = frontier_options(
            wide, arr, origin, None, self.cfg, self.model_of(), self.set_aside, True
        )
        if not options:
            return False
        cells = np.asarray([o.cell for o in options], dtype=np.int64)
        normal = planner.cost_at(cells)  # planner's map may be older: only its reach matters
        fresh = [
            o
            for o, c in zip(options, normal, strict=True)
            if not np.isfinite(c) and not any_near(self.probed, o.look, self.tuning.same_goal_m)
        ]
        if not fresh:
            return False
        maybe = self.maybe_mask(wide.start, arr, origin)  # only what would leave it incomplete
        fresh = [
            o for o in fresh if maybe[o.cells[:, 1] - origin[1], o.cells[:, 0] - origin[0]].any()
        ]
        best = self.strategy.pick_frontier(fresh, pose, wide)
        if best is None:
            return False
        self.probed.append(best.look)
        self.goal = Goal.along(GoalKind.PROBE, wide.path_world(best.cell), look_at=best.look)
        moves.to(State.MOVING_LOCAL, "final sweep: probe a passage the map may draw too narrow")
        return True

    def sweep_nearer(
        self, planner: PatchPlanner, choice: tuple[tuple[int, int], tuple[float, float]]
    ) -> bool:
        """Whether the robot is nearer (by `moved_m` of path) to the sweep's choice than when it
        was last chosen: then choosing it again is no new try. A sweep goal far away is re-planned
        on the way there (`replan_fallback`), and the re-plan, which leaves out the goals set
        aside before, hands back to the sweep: counted, those re-plans abandoned a frontier the
        robot was still driving to."""
        cost = float(planner.cost_at(np.asarray([choice[0]], dtype=np.int64))[0])
        return self.sweep_visits.nearer(choice[1], cost, self.tuning.moved_m)

    def account_for_frontiers(
        self, planner: PatchPlanner, arr: np.ndarray, origin: tuple[int, int]
    ) -> None:
        """What the map's frontiers are at the end, each one of:

        * *abandoned* (the run is incomplete): a reachable frontier the robot gave up for
          another reason than having looked at it (no progress, timeout, blocked);
        * *unreachable*: no search from the robot reaches it; the run is incomplete too when
          a disc a little smaller than the robot's could reach it, from the robot or from
          where the run started, over every cell not marked occupied (`maybe_mask`: a passage
          the map may draw too narrow, or one through unknown cells), but not when even that
          disc cannot (a door narrower than the robot). A door a centimetre narrower than the
          robot can look the same on the map as one a centimetre wider: only going there can
          tell them apart. With probes (`probe_passages`) both count until measured, and a
          frontier a probe reached and faced is looked at; without, neither counts;
        * *looked at*: reached and faced `frontier_visits` times, or retried by the final
          sweep `set_aside_tries` times after the robot had once reached it, without going
          away (a sweep goal the robot never reached stays abandoned); or bordering unknown
          without room for the robot (`leads_to_room`). Its unknown lies where the laser
          cannot see from any place the robot can stand: the inside of furniture seen through
          a gap in its outline, a crack. It does not make the run incomplete.

        stats.json lists all three (`abandoned_frontiers`, `unreachable_frontiers`,
        `looked_at_frontiers`)."""
        model = self.model_of()
        options, left = frontier_options(planner, arr, origin, None, self.cfg, model, None, True)
        # An occupied cell's centre lies within half a cell of the wall it holds, so a distance
        # between cell centres can be up to half a cell short of the true clearance.
        slack = self.cfg.robot.radius - 0.5 * self.cell
        room = slack / self.cell
        self.abandoned, self.looked_at, self.unreachable = [], [], []
        for o in options:
            place = self.set_aside.abandoned_near(o.look)
            reason = place.reason if place is not None else f"ignored by {self.strategy.name}"
            if not leads_to_room(self.map_patch, o.cells, model, room):
                self.looked_at.append(_frontier_record(o.look, o.size, "no room for the robot"))
            elif reason == "unresolved" or (reason in LOOKED_AT and self.visits.near(o.look)):
                self.looked_at.append(_frontier_record(o.look, o.size, reason))
            else:
                self.abandoned.append(_frontier_record(o.look, o.size, reason))
        if left:
            passable = self.maybe_mask(planner.start, arr, origin)
            for xy, cells in left:
                cx, cy = cells[:, 0] - origin[0], cells[:, 1] - origin[1]
                if not passable[cy, cx].any():
                    self.unreachable.append(_frontier_record(xy, len(cells), NO_PASSAGE))
                elif self.probe_reached_near(xy):
                    self.looked_at.append(_frontier_record(xy, len(cells), PROBED_LOOKED_AT))
                else:
                    self.unreachable.append(_frontier_record(xy, len(cells), MAYBE_PASSABLE))

    def maybe_mask(
        self, start: tuple[int, int], arr: np.ndarray, origin: tuple[int, int]
    ) -> np.ndarray:
        """The cells of `arr` (log-odds, first cell `origin`) the robot's disc could reach, were
        every wall as far as its occupied cell allows, from `start` (a cell) or from where the
        run started, passages the laser measured narrower than the robot closed: a frontier
        there the planner does not reach lies behind a passage the map may draw too narrow
        (`MAYBE_PASSABLE`)."""
        model = self.model_of()
        # From the robot, and from where the run started: a robot that crawled into a pocket
        # whose way out the map now draws too narrow must not call the rest unreachable.
        starts = [start]
        if self.first_xy is not None:
            fx, fy = (int(np.floor(v / self.cell)) for v in self.first_xy)
            starts.append((fx, fy))
        # With probes to settle them (`probe_passages`), the disc's centre also between cell
        # centres (the middle of a gap an even number of cells wide lies on a cell boundary),
        # the walls a cell beyond the occupied cells' near edges at most: a 0.525 m door drawn
        # six 7 cm cells wide is "maybe". Without, at cell centres, half a cell off the disc.
        fine = self.cfg.probe_passages and arr.size * 4 <= PASSABLE_SUB_CELLS_MAX
        sub = 2 if fine else 1
        thin = self.cfg.robot.radius - self.cell + 0.5 * self.cell / sub
        if self.closed.measured:  # passages the laser measured narrower than the robot
            arr = close_cells(arr, origin, self.cell, np.asarray(self.closed.measured), model)
        return passable_mask(arr, origin, model, starts, thin, self.cell, sub)

    def probe_reached_near(self, xy: tuple[float, float]) -> bool:
        """Whether a probe reached the frontier at `xy` and faced it (`probes_reached`)."""
        return any_near(self.probes_reached, xy, self.tuning.same_goal_m)

    def model_of(self) -> Any:
        raise NotImplementedError

    @property
    def outcome(self) -> str:
        """How a run that reached DONE ended: complete, or incomplete with frontiers abandoned."""
        return "incomplete" if self.abandoned or self.maybe_passable() else "complete"

    def maybe_passable(self) -> int:
        """The unreachable frontiers left that make the run incomplete (`MAYBE_PASSABLE`)."""
        return sum(f["reason"] == MAYBE_PASSABLE for f in self.unreachable)


def _frontier_record(xy: tuple[float, float], size: int, reason: str) -> dict[str, Any]:
    return {"x": round(xy[0], 3), "y": round(xy[1], 3), "size_cells": int(size), "reason": reason}
