"""The simulation loop and the public ``explore`` entry point.

Per step (0.1 s): laser scan -> map (window + transfer, or the dense baseline) -> explorer
(topology on grid change, planning when needed) -> VFH+ -> robot. Deterministic for a seed.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import _core
from .config import ConfigError, ExplorationConfig
from .explore import GlobalExplorer, HybridExplorer, State
from .mapping import HybridMap, beam_angles, classify, sensor_model
from .world import World


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("hybridmap")
    except Exception:
        return str(getattr(_core, "__version__", "0.0.0"))


@dataclass
class Result:
    """What one exploration run produced."""

    stats: dict[str, Any]
    map: Any  # HybridMap, or GlobalGridMap for the baseline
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


class GlobalGridMap:
    """The baseline's map: one dense grid (C++ DenseGrid) with the hybrid map's read API."""

    def __init__(self, cfg: ExplorationConfig) -> None:
        self.config = cfg.map
        self.laser = cfg.laser
        self.model = sensor_model(cfg.map)
        self.grid = _core.DenseGrid(cfg.map.cell_size, self.model)
        self.angles = beam_angles(cfg.laser)
        self.graph = None
        self.scans = 0

    def integrate(self, ranges: np.ndarray, pose: Any, drop_invalid: bool = False) -> int:
        self.scans += 1
        return int(
            self.grid.integrate(pose, ranges, self.angles, self.laser.max_range, drop_invalid)
        )

    def dense(self) -> tuple[np.ndarray, tuple[int, int]]:
        o = self.grid.origin
        return np.array(self.grid.array()), (int(o[0]), int(o[1]))

    def states(self) -> tuple[np.ndarray, tuple[int, int]]:
        arr, o = self.dense()
        return classify(arr, self.model), o

    def memory_bytes(self) -> int:
        return int(self.grid.memory_bytes())

    def write_map_server(self, stem: str | os.PathLike[str]) -> Any:
        from .io import write_map_server

        arr, o = self.dense()
        c = self.config.cell_size
        return write_map_server(
            stem,
            arr,
            (o[0] * c, o[1] * c),
            c,
            self.model.free_threshold,
            self.model.occupied_threshold,
        )


def reference_free(
    world: World, cell: float, radius: float, start_xy: tuple[float, float]
) -> tuple[np.ndarray, tuple[int, int]]:
    """Map-resolution mask of the reachable free space: cells lying wholly in free space whose
    centre the robot's footprint can cover (within its radius of a reachable centre position).

    Returns (mask with rows = y, origin cell)."""
    reach = np.asarray(world.raster.reachable_mask(start_xy[0], start_xy[1], radius), dtype=bool)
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
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"seed = {seed!r} is invalid; accepted: an integer >= 0")
    if start is None:
        start = world.default_start()
    start = (float(start[0]), float(start[1]), float(start[2]))
    if not all(math.isfinite(v) for v in start):
        raise ConfigError(f"start = {start} is invalid; accepted: finite x, y, theta")
    x0, y0 = world.origin
    if not (x0 <= start[0] <= x0 + world.width_m and y0 <= start[1] <= y0 + world.height_m):
        raise ConfigError(
            f"start = ({start[0]:g}, {start[1]:g}) is outside the world; accepted: x in "
            f"[{x0:g}, {x0 + world.width_m:g}], y in [{y0:g}, {y0 + world.height_m:g}]"
        )
    raster = world.raster
    if not raster.disc_free(start[0], start[1], cfg.robot.radius):
        raise ConfigError(
            f"start = ({start[0]:g}, {start[1]:g}) is inside an obstacle for a robot of radius "
            f"{cfg.robot.radius} m; accepted: a point with at least that clearance"
        )
    wall0 = time.perf_counter()
    cpu = time.thread_time  # CPU time of this thread: cheap to read (process_time is not)
    laser = _core.LaserSimulator(
        cfg.laser.beams, math.radians(cfg.laser.fov_deg), cfg.laser.max_range,
        cfg.laser.noise_sigma, cfg.laser.dropout, seed,
    )  # fmt: skip
    robot = _core.Robot(start, cfg.robot.radius, cfg.robot.v_max, math.radians(cfg.robot.w_max_deg))
    vfh = _core.VfhPlus(vfh_params(cfg))
    loop = _core.Simulation(raster, laser, robot, vfh, cfg.dt)
    if cfg.mapper == "hybrid":
        hmap: Any = HybridMap(cfg.map, cfg.laser)
        explorer: Any = HybridExplorer(hmap, cfg, cpu)
        loop.attach_supergrid(hmap.supergrid, hmap.window)
    else:
        hmap = GlobalGridMap(cfg)
        explorer = GlobalExplorer(hmap.grid, hmap.model, cfg, cpu)
        loop.attach_dense(hmap.grid)
    # Re-planning periods: a frontier goal every replan_period; a fallback goal (planned over
    # the whole map, tens of ms) less often; a gateway leg never (followed lazily, §II-F).
    replan = {
        "frontier": explorer.replan_period,
        "fallback": explorer.fallback_replan_period,
        "gateway": 0.0,
    }
    follow = {
        kind: _core.FollowParams(cfg.goal_tolerance, 0.6, period, cfg.stuck_time, cfg.goal_timeout)
        for kind, period in replan.items()
    }
    steps_max = int(math.ceil(cfg.max_sim_time / cfg.dt - 1e-9))
    termination = "time_limit"
    explorer_time = 0.0
    next_progress = progress_every
    ref_free: tuple[np.ndarray, tuple[int, int]] | None = None
    shown_cov, shown_at = 0.0, -1e9
    loop.recording = record_scans
    chunk = max(1, int(round(progress_every / cfg.dt))) if progress is not None else steps_max
    if recorder is not None:  # hand control back often enough for its snapshots
        chunk = min(chunk, max(1, int(round(recorder.period_s / cfg.dt))))
    event = "idle"
    last_event_time, same_time_events = -1.0, 0
    while True:
        left = steps_max - loop.steps
        if left <= 0:
            break
        ev = loop.run(min(left, chunk))
        event = ev.name.lower()
        if recorder is not None:
            recorder.on_map(int(loop.scans), hmap, cfg.dt)
        if progress is not None and loop.time >= next_progress:
            next_progress += progress_every
            if ref_free is None:  # once, and only for a progress display
                ref_free = reference_free(
                    world, cfg.map.cell_size, cfg.robot.radius, (start[0], start[1])
                )
            if loop.time - shown_at >= 30.0:  # a dense copy of the map: not at every update
                states, sorigin = hmap.states()
                shown_cov, shown_at = coverage(states, sorigin, *ref_free), loop.time
            progress(
                {
                    "sim_time": loop.time,
                    "coverage": shown_cov,
                    "grids": _grids(hmap),
                    "nodes": _nodes(hmap),
                }
            )
        if ev == _core.SimEvent.STEP_LIMIT:
            continue
        # Decisions that never let time advance (a goal reached as soon as it is set, again
        # and again) would spin forever: give the goal up, and end a run that keeps spinning.
        if loop.time == last_event_time:
            same_time_events += 1
        else:
            last_event_time, same_time_events = loop.time, 0
        if same_time_events > 200:
            termination = "stuck"
            break
        if same_time_events and same_time_events % 20 == 0 and explorer.goal is not None:
            explorer.give_up("no_progress")
        t0 = time.perf_counter()
        explorer.t = loop.time
        before = explorer.goal
        explorer.react(event, loop.pose, tuple(loop.key) if cfg.mapper == "hybrid" else None)
        if explorer.state == State.DONE:
            termination = "stuck" if explorer.stuck else "complete"
            explorer_time += time.perf_counter() - t0
            break
        if explorer.command is not None:
            loop.set_command(*explorer.command)
        elif explorer.goal is None:
            loop.clear_path()
            if recorder is not None:
                recorder.on_path(int(loop.scans), None)
        elif explorer.goal is not before or event == "replan_due":
            g = explorer.goal
            loop.set_path(
                g.path if len(g.path) else np.array([g.xy]),
                follow[g.kind],
                explorer.keep_progress,
            )
            if recorder is not None:
                recorder.on_path(int(loop.scans), g.path if len(g.path) else np.array([g.xy]))
        explorer_time += time.perf_counter() - t0
    t = loop.time
    sim_time = round(t, 6)
    wall = time.perf_counter() - wall0
    trajectory = np.asarray(loop.trajectory(), dtype=np.float64)
    scans = None
    if record_scans:
        poses, ranges = loop.recorded_scans()
        scans = [(tuple(float(v) for v in p), r) for p, r in zip(poses, ranges)]
    timings = dict(loop.timings())
    timings["explorer"] = explorer_time
    timings["topology"] = getattr(explorer, "topology_time", 0.0)
    timings["planning"] = explorer.planning_time
    states, sorigin = hmap.states()
    if ref_free is None:
        ref_free = reference_free(world, cfg.map.cell_size, cfg.robot.radius, (start[0], start[1]))
    cov = coverage(states, sorigin, *ref_free)
    counts = hmap.graph.counts() if getattr(hmap, "graph", None) is not None else {}
    stats: dict[str, Any] = {
        "world": world.name,
        "mapper": cfg.mapper,
        "start": [round(v, 6) for v in start],
        "termination": termination,
        "sim_time_s": sim_time,
        "wall_time_s": round(wall, 4),
        "real_time_factor": round(sim_time / wall, 1) if wall > 0 else None,
        "path_length_m": round(loop.path_length, 4),
        "coverage": round(cov, 5),
        "collisions": int(loop.collisions),
        "grids": _grids(hmap),
        "area_nodes": counts.get("area_nodes", 0),
        "gateway_nodes": counts.get("gateway_nodes", 0),
        "area_gateway_edges": counts.get("area_gateway_edges", 0),
        "passage_edges": counts.get("passage_edges", 0),
        "map_memory_bytes": hmap.memory_bytes(),
        "steps": int(loop.steps),
        "scans": int(loop.scans),
        "planning_cpu_s": round(explorer.planning_time, 6),
        "plans": explorer.plans,
        "goals_reached": explorer.goals_reached,
        "recoveries": explorer.recoveries,
        "fallback_plans": int(getattr(explorer, "fallbacks", 0)),
        "blacklisted_goals": len(explorer.blacklist.points) + len(explorer.blacklist.nodes),
        "blacklist": explorer.blacklist.as_list(),
        "state_transitions": dict(sorted(explorer.transitions.items())),
        "timings_s": {k: round(v, 6) for k, v in timings.items()},
        "seed": seed,
        "parameters": cfg.to_dict(),
        "version": _version(),
    }
    if getattr(hmap, "graph", None) is not None:
        stats["topology_events"] = dict(sorted(hmap.graph.event_counts().items()))
    return Result(
        stats=stats,
        map=hmap,
        trajectory=trajectory,
        world=world,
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


def write_json(path: Path, data: dict[str, Any]) -> None:
    from .io import atomic_write

    with atomic_write(path, "w") as f:
        json.dump(data, f, indent=2, sort_keys=False)
        f.write("\n")
