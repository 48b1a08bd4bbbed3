"""The simulation loop and the public ``explore`` entry point.

Per step (0.1 s): laser scan -> map (window + transfer, or the dense baseline) -> explorer
(topology on grid change, planning when needed) -> VFH+ -> robot. Deterministic for a seed.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import _core, limits
from .config import ConfigError, ExplorationConfig
from .exploration import Event, GlobalExplorer, GoalKind, HybridExplorer, State
from .globalmap import GlobalGridMap
from .mapper import Mapper
from .mapping import HybridMap
from .planning import path_length_m
from .score import coverage_of
from .stats import exploration_run_stats
from .world import World

__all__ = ["GlobalGridMap", "Result", "coverage", "explore", "reference_free", "vfh_params"]


@dataclass
class Result:
    """What one exploration run produced."""

    stats: dict[str, Any]
    map: Mapper  # HybridMap, or GlobalGridMap for the baseline
    trajectory: np.ndarray  # (k, 3) poses
    world: World | None
    config: ExplorationConfig
    log: list[tuple[float, str, str, str]] = field(default_factory=list)
    scans: list[tuple[Any, ...]] | None = None

    def save(self, out: str | os.PathLike[str]) -> Path:
        """Write every output file of DESIGN §5 into the folder `out`."""
        from .outputs import write_outputs

        return write_outputs(self, Path(out))

    def print_log(self) -> str:
        lines = [f"{t:8.1f}s  {a} -> {b}  ({why})" for t, a, b, why in self.log]
        return "\n".join(lines)


def reference_free(
    world: World, cell: float, radius: float, start_xy: tuple[float, float]
) -> tuple[np.ndarray, tuple[int, int]]:
    """Map-resolution mask of the reachable free space: cells lying wholly in free space whose
    centre the robot's footprint can cover (within its radius of a reachable centre position).

    Returns (mask with rows = y, origin cell)."""
    reach = np.asarray(
        world.raster.disc_reachable_mask(start_xy[0], start_xy[1], radius), dtype=bool
    )
    # Footprint sweep: pixels within `radius` of a reachable centre.
    dist = np.asarray(
        _core.distance_transform(reach.astype(np.uint8), world.res_x, world.res_y, False)
    )
    swept = dist <= radius
    free = ~np.asarray(world.occupancy, dtype=bool)
    x0, y0 = world.origin
    gx0 = int(math.floor(x0 / cell))
    gy0 = int(math.floor(y0 / cell))
    gx1 = int(math.ceil((x0 + world.width_m) / cell))
    gy1 = int(math.ceil((y0 + world.height_m) / cell))
    w, h = gx1 - gx0, gy1 - gy0
    # Sample 3 x 3 points per cell: a cell is reference free if all samples are free pixels and
    # its centre is swept.
    ok = np.ones((h, w), dtype=bool)
    H, W = free.shape
    gy, gx = np.mgrid[0:h, 0:w]
    for fy in (0.1, 0.5, 0.9):
        for fx in (0.1, 0.5, 0.9):
            px = np.floor(((gx0 + gx + fx) * cell - x0) / world.res_x).astype(np.int64)
            py = np.floor(((gy0 + gy + fy) * cell - y0) / world.res_y).astype(np.int64)
            inside = (px >= 0) & (py >= 0) & (px < W) & (py < H)
            pxc, pyc = np.clip(px, 0, W - 1), np.clip(py, 0, H - 1)
            sample = inside & free[pyc, pxc]
            if fx == 0.5 and fy == 0.5:
                sample &= swept[pyc, pxc]
            ok &= sample
    return ok, (gx0, gy0)


def coverage(
    map_states: np.ndarray,
    map_origin: tuple[int, int],
    ref: np.ndarray,
    ref_origin: tuple[int, int],
) -> float:
    """Share of the reference free cells that the map marks free."""
    total = int(ref.sum())
    if total == 0:
        return 0.0
    h, w = ref.shape
    aligned = np.zeros_like(ref)
    dx, dy = map_origin[0] - ref_origin[0], map_origin[1] - ref_origin[1]
    mh, mw = map_states.shape
    x0, y0 = max(0, dx), max(0, dy)
    x1, y1 = min(w, dx + mw), min(h, dy + mh)
    if x1 > x0 and y1 > y0:
        aligned[y0:y1, x0:x1] = map_states[y0 - dy : y1 - dy, x0 - dx : x1 - dx] == 1
    return float((aligned & ref).sum()) / total


def vfh_params(cfg: ExplorationConfig) -> Any:
    """The VFH+ parameters an exploration drives with: the robot's radius, speed and turn limits,
    the safety distance, and the two additions the config turns on."""
    vp = _core.VfhParams()
    vp.robot_radius = cfg.robot.radius
    vp.safety_distance = cfg.safety_distance
    vp.remember_unseen = cfg.vfh_memory
    vp.follow_clear_segment = cfg.vfh_clear_segment
    if cfg.narrow_passages:
        vp.safety_distance = min(cfg.vfh_safety, cfg.safety_distance)
        vp.segment_take = cfg.vfh_crawl_take
        vp.via_radius = cfg.vfh_via
        vp.escape_distance = cfg.vfh_escape
        vp.escape_after = int(min(round(cfg.vfh_escape_after / cfg.dt), 2**31 - 1))
        if cfg.vfh_look_scans > 1:
            # a crawl check failed by less than the range noise could explain: look first
            vp.near_miss = 3.0 * cfg.laser.noise_sigma
    vp.v_max = cfg.robot.v_max
    vp.w_max = math.radians(cfg.robot.w_max_deg)
    return vp


def explore(
    world: World,
    config: ExplorationConfig | None = None,
    seed: int = 0,
    start: tuple[float, float, float] | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    progress_every: float = 5.0,
    record_scans: bool = False,
    recorder: Any = None,
) -> Result:
    """Explore `world` from `start` (default: the free point of greatest clearance) until no
    candidate remains, the time limit, or the robot is stuck.

    With `record_scans`, `Result.scans` keeps every (pose, ranges) fed to the map, so a reference
    map (OctoMap) can be built from the very same scans afterwards. A `recorder`
    (:class:`hybridmap.record.RunRecorder`) sees the map at least every `recorder.period_s`
    simulated seconds and every path set; it changes nothing in the run."""
    cfg = config or ExplorationConfig()
    pose0 = _checked_start(world, cfg, seed, start)
    wall0 = time.perf_counter()
    run = _Run(world, cfg, seed, pose0, progress, progress_every, recorder)
    run.loop.recording = run.user_recording = record_scans
    termination = run.drive()
    if isinstance(run.explorer, HybridExplorer):
        # Gateways detected while the grid across was unknown never matched their counterparts:
        # every grid's gateways re-detected on the final map (as map-log does).
        t0 = time.perf_counter()
        run.explorer.topo.consolidate()
        run.explorer.topo.drop_unreached()
        run.explorer.topology_time += time.perf_counter() - t0
    return run.result(termination, time.perf_counter() - wall0, record_scans)


def _checked_start(
    world: World, cfg: ExplorationConfig, seed: int, start: tuple[float, float, float] | None
) -> tuple[float, float, float]:
    """The start pose, checked with the seed and the world's size before anything is allocated."""
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"seed = {seed!r} is invalid; accepted: an integer >= 0")
    if start is None:
        start = world.default_start()
    pose = (float(start[0]), float(start[1]), float(start[2]))
    if not all(math.isfinite(v) for v in pose):
        raise ConfigError(f"start = {pose} is invalid; accepted: finite x, y, theta")
    x0, y0 = world.origin
    if not (x0 <= pose[0] <= x0 + world.width_m and y0 <= pose[1] <= y0 + world.height_m):
        raise ConfigError(
            f"start = ({pose[0]:g}, {pose[1]:g}) is outside the world; accepted: x in "
            f"[{x0:g}, {x0 + world.width_m:g}], y in [{y0:g}, {y0 + world.height_m:g}]"
        )
    # Before anything is allocated: a world whose map would not fit in memory is refused.
    limits.check_world_cells(world.width_m, world.height_m, cfg.map.cell_size)
    if not world.raster.disc_free(pose[0], pose[1], cfg.robot.radius):
        raise ConfigError(
            f"start = ({pose[0]:g}, {pose[1]:g}) is inside an obstacle for a robot of radius "
            f"{cfg.robot.radius} m; accepted: a point with at least that clearance"
        )
    return pose


def _follow_params(cfg: ExplorationConfig) -> dict[GoalKind, Any]:
    """How each kind of goal is followed. Re-planning periods: a frontier goal every
    replan_period; a fallback goal (planned over the whole map, tens of ms) less often; a
    gateway leg never (followed lazily, §II-F)."""
    tu = cfg.tuning
    replan = {
        GoalKind.FRONTIER: tu.replan_period,
        GoalKind.FALLBACK: tu.fallback_replan_period,
        GoalKind.GATEWAY: 0.0,
        GoalKind.PROBE: 0.0,
    }
    out = {}
    for kind, period in replan.items():
        fp = _core.FollowParams(
            cfg.goal_tolerance, tu.follow_lookahead, period, cfg.stuck_time, cfg.goal_timeout
        )
        fp.approach = cfg.vfh_approach
        out[kind] = fp
    return out


def whole_map_timeout(cfg: ExplorationConfig, path_m: float, kept: float | None) -> float:
    """Seconds a goal planned over the whole map (a probe, a fallback frontier) is given: the
    config's goal_timeout plus its path at half the top speed, since it may lie anywhere on the
    map (a fixed 60 s gives up a fallback frontier 30 m away before the robot can get there).
    `kept`: the time given to the same goal before a re-plan, whose clock the loop keeps; never
    less than that."""
    timeout = cfg.goal_timeout + 2.0 * path_m / cfg.robot.v_max
    return timeout if kept is None else max(timeout, kept)


class _Run:
    """One exploration run: the C++ step loop, the map it feeds and the explorer that reacts to
    the loop's events. :meth:`drive` runs it to its end; :meth:`result` gathers what it made."""

    def __init__(
        self,
        world: World,
        cfg: ExplorationConfig,
        seed: int,
        start: tuple[float, float, float],
        progress: Callable[[dict[str, Any]], None] | None,
        progress_every: float,
        recorder: Any,
    ) -> None:
        self.world, self.cfg, self.seed, self.start = world, cfg, seed, start
        self.progress, self.progress_every, self.recorder = progress, progress_every, recorder
        self.cpu = time.thread_time  # CPU time of this thread: cheap to read (process_time is not)
        laser = _core.LaserSimulator(
            cfg.laser.beams, math.radians(cfg.laser.fov_deg), cfg.laser.max_range,
            cfg.laser.noise_sigma, cfg.laser.dropout, seed,
        )  # fmt: skip
        robot = _core.Robot(
            start, cfg.robot.radius, cfg.robot.v_max, math.radians(cfg.robot.w_max_deg)
        )
        vfh = _core.VfhPlus(vfh_params(cfg))
        self.loop = _core.Simulation(world.raster, laser, robot, vfh, cfg.dt)
        if cfg.vfh_look_scans > 1:
            self.loop.set_look(_core.LookParams(cfg.vfh_look_scans, cfg.vfh_look_hop))
        self.hmap: Any
        self.explorer: Any
        if cfg.mapper == "hybrid":
            self.hmap = HybridMap(cfg.map, cfg.laser)
            self.explorer = HybridExplorer(self.hmap, cfg, self.cpu)
            self.loop.attach_supergrid(self.hmap.supergrid, self.hmap.window)
        else:
            self.hmap = GlobalGridMap(cfg)
            self.explorer = GlobalExplorer(self.hmap.grid, self.hmap.model, cfg, self.cpu)
            self.loop.attach_dense(self.hmap.grid)
        self.follow = _follow_params(cfg)
        self.goal_timeout = cfg.goal_timeout  # s: the whole-map goal's (PROBE, FALLBACK) last
        self.angles = np.asarray(laser.angles, dtype=np.float64)
        self.user_recording = False  # every scan kept for the caller (`record_scans`)
        self.measure_from: int | None = None  # first scan recorded for the explorer's request
        self.explorer_time = 0.0
        self.trail_from = 0  # poses of the loop's trajectory already in the explorer's trail
        self.next_progress = progress_every
        self.shown_cov, self.shown_at = 0.0, -1e9

    def drive(self) -> str:
        """Step the loop and let the explorer react to each event; returns the termination."""
        cfg, loop = self.cfg, self.loop
        steps_max = int(math.ceil(cfg.max_sim_time / cfg.dt - 1e-9))
        chunk = steps_max
        if self.progress is not None:
            chunk = max(1, int(round(self.progress_every / cfg.dt)))
        if self.recorder is not None:  # hand control back often enough for its snapshots
            chunk = min(chunk, max(1, int(round(self.recorder.period_s / cfg.dt))))
        last_event_time, same_time_events = -1.0, 0
        while True:
            left = steps_max - loop.steps
            if left <= 0:
                return "time_limit"
            ev = loop.run(min(left, chunk))
            if self.recorder is not None:
                self.recorder.on_map(int(loop.scans), self.hmap, cfg.dt)
            self._report_progress()
            if ev == _core.SimEvent.STEP_LIMIT:
                continue
            # Decisions that never let time advance (a goal reached as soon as it is set, again
            # and again) would spin forever: give the goal up, and end a run that keeps spinning.
            if loop.time == last_event_time:
                same_time_events += 1
            else:
                last_event_time, same_time_events = loop.time, 0
            if same_time_events > cfg.tuning.spin_events:
                return "stuck"
            if (
                same_time_events
                and same_time_events % cfg.tuning.spin_give_up == 0
                and self.explorer.goal is not None
            ):
                self.explorer.give_up("no_progress", loop.pose)
            t0 = time.perf_counter()
            ended = self._react(Event.of(ev))
            self.explorer_time += time.perf_counter() - t0
            if ended is not None:
                return ended

    def _react(self, event: Event) -> str | None:
        """The explorer's answer to one event, passed on to the loop; the termination if the
        explorer is done."""
        explorer, loop = self.explorer, self.loop
        explorer.t = loop.time
        poses = loop.trajectory(self.trail_from)
        self.trail_from += len(poses)
        explorer.trail.extend(poses)
        if self.measure_from is not None:  # the scans the explorer asked for, taken standing
            scan_poses, ranges = loop.recorded_scans(self.measure_from)
            explorer.take_scans(scan_poses, ranges, self.angles)
            loop.recording = self.user_recording
            self.measure_from = None
        before = explorer.goal
        explorer.react(event, loop.pose, tuple(loop.key) if self.cfg.mapper == "hybrid" else None)
        if explorer.scan_request:
            self.measure_from = int(loop.recorded_count)
            loop.recording = True
            explorer.scan_request = 0
        if explorer.state == State.DONE:
            return "stuck" if explorer.stuck else str(explorer.outcome)
        if explorer.command is not None:
            loop.set_command(*explorer.command)
        elif explorer.goal is None:
            loop.clear_path()
            if self.recorder is not None:
                self.recorder.on_path(int(loop.scans), None)
        elif explorer.goal is not before or event is Event.REPLAN_DUE:
            g = explorer.goal
            path = g.path if len(g.path) else np.array([g.xy])
            follow = self.follow[g.kind]
            if g.kind in (GoalKind.PROBE, GoalKind.FALLBACK):
                # Planned over the whole map, from anywhere on it: time for the whole path at
                # half speed. A re-plan of the same goal keeps the clock it started (the loop
                # keeps its progress), so it keeps the time it was given too.
                kept = self.goal_timeout if explorer.keep_progress else None
                timeout = whole_map_timeout(self.cfg, path_length_m(path, 1.0), kept)
                self.goal_timeout = timeout
                follow = _core.FollowParams(
                    follow.goal_tolerance, follow.lookahead, follow.replan_period,
                    follow.stuck_time, timeout,
                )  # fmt: skip
                follow.approach = self.cfg.vfh_approach
            loop.set_path(path, follow, explorer.keep_progress)
            if self.recorder is not None:
                self.recorder.on_path(int(loop.scans), path)
        return None

    def _report_progress(self) -> None:
        loop = self.loop
        if self.progress is None or loop.time < self.next_progress:
            return
        self.next_progress += self.progress_every
        if loop.time - self.shown_at >= 30.0:  # a dense copy of the map: not at every update
            states, sorigin = self.hmap.states()
            self.shown_cov = coverage_of(self.world, self.cfg, self.start, states, sorigin)
            self.shown_at = loop.time
        self.progress(
            {
                "sim_time": loop.time,
                "coverage": self.shown_cov,
                "grids": _grids(self.hmap),
                "nodes": _nodes(self.hmap),
            }
        )

    def result(self, termination: str, wall: float, record_scans: bool) -> Result:
        """The run's stats (coverage against the reachable free space), map and trajectory."""
        loop, explorer, hmap, cfg = self.loop, self.explorer, self.hmap, self.cfg
        trajectory = np.asarray(loop.trajectory(), dtype=np.float64)
        scans = None
        if record_scans:
            poses, ranges = loop.recorded_scans()
            scans = [(tuple(float(v) for v in p), r) for p, r in zip(poses, ranges)]
        timings = dict(loop.timings())
        timings["explorer"] = self.explorer_time
        timings["topology"] = getattr(explorer, "topology_time", 0.0)
        timings["planning"] = explorer.planning_time
        states, sorigin = hmap.states()
        # The reachable free space (C++, computed once per world and start): the ground truth
        # of both coverage numbers ("coverage" is kept for older readers of stats.json).
        cov = coverage_of(self.world, cfg, self.start, states, sorigin)
        run_stats = exploration_run_stats(
            world_name=self.world.name, cfg=cfg, start=self.start, seed=self.seed,
            termination=termination, loop=loop, explorer=explorer, hmap=hmap, wall=wall,
            coverage=cov, coverage_reachable=cov, timings=timings,
        )  # fmt: skip
        return Result(
            stats=run_stats.to_dict(),
            map=hmap,
            trajectory=trajectory,
            world=self.world,
            config=cfg,
            log=list(explorer.log),
            scans=scans,
        )


def _grids(hmap: Any) -> int:
    sg = getattr(hmap, "supergrid", None)
    return int(sg.grid_count) if sg is not None else 0


def _nodes(hmap: Any) -> int:
    g = getattr(hmap, "graph", None)
    return int(g.graph.number_of_nodes()) if g is not None else 0
