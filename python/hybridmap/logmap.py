"""Build the hybrid map along a recorded CARMEN laser log (``hybridmap map-log``).

Every FLASER scan is integrated at its recorded (corrected) laser pose: window update, then
block-wise transfer onto the super grid, exactly as during exploration. The topology follows the
recorded trajectory the way it follows the simulated robot (paper §II-C): whenever the recorded
pose changes grid, :meth:`TopologyUpdater.on_grid_change` runs for the grid left and the grid
entered; the current grid is re-evaluated (:meth:`TopologyUpdater.reevaluate`) every few scans,
just before the trajectory leaves it and at the end. At the end, every entered grid's gateways
are re-detected on the final map and its area nodes re-evaluated (``TopologyUpdater.consolidate``), edges the
trajectory crossed but the span rule left unpaired get their passage, and gateways no area
reaches are left out (``_finish_graph``).

Recorded poses are sparse (a corrected log keeps a scan every ~0.5-1 m), so two consecutive poses
may lie several grids apart, or in diagonal grids. The robot drove through every grid between
them, so the grid change is replayed for each grid the straight segment between the two poses
crosses, in order, with edge-neighbour steps only: an entrance gateway is then always known and
the graph stays connected as it does for a continuously moving robot.

The log's frame is the world frame: the map, the trajectory and the exported ``map.yaml`` origin
are all in it.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .config import (
    RECORDED_MAX_RANGE,
    ConfigError,
    ExplorationConfig,
    LaserConfig,
    MapConfig,
    check_above,
)
from .edges import edge_between, opposite_edge
from .logs import NO_RETURN_RANGE, LaserLog, read_carmen
from .mapping import HybridMap
from .planning import TopologyUpdater
from .sim import Result
from .stats import LogSection, log_run_stats

__all__ = ["LogResult", "Scan", "ScanMapping", "grid_steps", "map_log", "map_scans", "scans_result"]

#: Scans between two re-evaluations of the current grid while the pose stays in it.
REEVALUATE_EVERY = 10


@dataclass
class LogResult(Result):
    """What ``map_log`` produced: a :class:`~hybridmap.sim.Result` with ``world = None`` and the
    scans as integrated (``(pose, ranges, angles)``; no-returns set to the max range), which
    :func:`hybridmap.reference.attach_octomap_reference` replays into OctoMap."""

    # (pose, ranges, angles) triples; Any because Result declares explore's (pose, ranges) pairs.
    scans: Any = field(default_factory=list)


def grid_steps(
    p0: tuple[float, float],
    p1: tuple[float, float],
    grid_size: float,
    start_key: tuple[int, int] | None = None,
    end_key: tuple[int, int] | None = None,
) -> list[tuple[tuple[int, int], tuple[float, float], tuple[float, float]]]:
    """The grids the straight segment p0 -> p1 enters after p0's grid, in order.

    Each entry is (grid key, point of the segment inside that grid: the middle of the part that
    lies in it, or p1 for p1's own grid, point where the segment crosses into it). Consecutive
    keys are edge neighbours: a segment through a grid corner enters one of the two side grids
    first (the x one on an exact tie). This walks grids (a handful per call), not cells.
    ``start_key`` / ``end_key`` override the grids of p0 / p1 (the super grid's own key
    computation, which may round differently right at a boundary), so the walk always ends in
    the end grid.
    """
    x0, y0 = p0[0] / grid_size, p0[1] / grid_size
    x1, y1 = p1[0] / grid_size, p1[1] / grid_size
    ix, iy = start_key if start_key is not None else (math.floor(x0), math.floor(y0))
    ex, ey = end_key if end_key is not None else (math.floor(x1), math.floor(y1))
    dx, dy = x1 - x0, y1 - y0
    sx = 1 if ex > ix else -1
    sy = 1 if ey > iy else -1
    tdx = abs(1.0 / dx) if dx != 0 else math.inf
    tdy = abs(1.0 / dy) if dy != 0 else math.inf
    tmx = ((ix + 1 - x0) if dx > 0 else (x0 - ix)) * tdx if dx != 0 else math.inf
    tmy = ((iy + 1 - y0) if dy > 0 else (y0 - iy)) * tdy if dy != 0 else math.inf
    nx, ny = abs(ex - ix), abs(ey - iy)
    steps: list[tuple[tuple[int, int], float]] = []
    while nx > 0 or ny > 0:
        if ny == 0 or (nx > 0 and tmx <= tmy):
            t, tmx = tmx, tmx + tdx
            ix += sx
            nx -= 1
        else:
            t, tmy = tmy, tmy + tdy
            iy += sy
            ny -= 1
        steps.append(((ix, iy), min(max(t, 0.0), 1.0)))

    def at(t: float) -> tuple[float, float]:
        return (float(p0[0] + t * (p1[0] - p0[0])), float(p0[1] + t * (p1[1] - p0[1])))

    out = []
    for k, (key, t_in) in enumerate(steps):
        inside = (
            (float(p1[0]), float(p1[1]))
            if k + 1 == len(steps)
            else at(0.5 * (t_in + steps[k + 1][1]))
        )
        out.append((key, inside, at(t_in)))
    return out


def _progress(enabled: bool, total: int, desc: str = "map-log") -> Any:
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="scan", dynamic_ncols=True, file=sys.stderr, desc=desc)


def _passage_between(g: Any, ours: list[str], theirs: list[str]) -> bool:
    return any(
        g.graph.has_edge(a, b) and g.graph.edges[a, b]["kind"] == "passage"
        for a in ours
        for b in theirs
    )


def _has_passage(g: Any, node: str) -> bool:
    return any(d["kind"] == "passage" for d in g.graph[node].values())


def _crossed_passages(
    topo: TopologyUpdater,
    crossings: list[tuple[tuple[int, int], tuple[int, int], tuple[float, float]]],
) -> list[tuple[str, str]]:
    """Gateway pairs the trajectory crossed between that the span rule did not pair.

    Passages pair a gateway with the one across the edge when both ends of their spans agree
    within the match tolerance. In a real building a wall that ends within the look-ahead depth
    on one side only (a corridor not square to the grid, a door frame) shifts one end of one span
    by a few cells, and the two gateways stay unpaired although the robot drove through them. The
    recorded crossing is direct evidence of the passage, so for each crossed edge with no passage
    the gateways on both sides that hold the crossing point (within the tolerance), overlap each
    other and have no passage yet are paired.
    """
    g = topo.hmap.graph
    n = topo.hmap.config.grid_cells
    tol = g.match_tolerance
    used: set[str] = set()
    pairs: list[tuple[str, str]] = []
    for old, new, at in crossings:
        edge = edge_between(old, new)
        ours = g.gateways_by_edge(old)[edge]
        theirs = g.gateways_by_edge(new)[opposite_edge(edge)]
        if _passage_between(g, ours, theirs) or any(
            (a, b) in pairs or (b, a) in pairs for a in ours for b in theirs
        ):
            continue
        cell = topo.hmap.supergrid.world_to_cell(at[0], at[1])
        along = int(cell[0] if edge in ("N", "S") else cell[1]) % n

        def holds(x: str, along: int = along) -> bool:
            d = g.graph.nodes[x]
            return (
                d["first"] - tol <= along <= d["last"] + tol
                and x not in used
                and not _has_passage(g, x)
            )

        a = g.nearest([x for x in ours if holds(x)], at)
        b = g.nearest([x for x in theirs if holds(x)], at)
        if a is None or b is None:
            continue
        da, db = g.graph.nodes[a], g.graph.nodes[b]
        if min(da["last"], db["last"]) < max(da["first"], db["first"]):
            continue  # the spans do not overlap: not one opening
        pairs.append((a, b))
        used.update((a, b))
    return pairs


def _finish_graph(
    topo: TopologyUpdater,
    crossings: list[tuple[tuple[int, int], tuple[int, int], tuple[float, float]]],
) -> dict[str, int]:
    """Crossed passages (see ``_crossed_passages``), then drop the gateways no area reaches.

    A gateway that, on the final map, no area node of its grid reaches by local path-finding, and
    no passage ties to one that is reached, lies in space the trajectory never connected to
    (typically the sparse fan of long free beams through a doorway, where 1-degree beams 8 m out
    are two cells apart and leave no drivable path). It cannot be part of a route built from this
    log, so it is left out of the saved graph, through a fresh detection of its grid without it
    (the public update rule). Gateways are derived from the grids: entering that grid again (e.g.
    exploring on from the loaded map) detects it again.
    """
    g = topo.hmap.graph
    pairs = _crossed_passages(topo, crossings)
    dropped = topo.drop_unreached(pairs)
    added = 0
    for a, b in pairs:
        if a in g.graph and b in g.graph and g.add_passage(a, b, "passage_crossed"):
            added += 1
    return {"crossed_passages_added": added, "unreached_gateways_dropped": dropped}


#: One scan as the mapping consumes it: sensor pose (x, y, theta) in the map frame, ranges in
#: metres (a no-return at the range cap, an invalid beam NaN), beam angles relative to the heading.
Scan = tuple[tuple[float, float, float], np.ndarray, np.ndarray]


@dataclass
class ScanMapping:
    """What :func:`map_scans` built: the map, the scans as integrated and the counters."""

    hmap: HybridMap
    scans: list[Scan]
    timings: dict[str, float]
    beams_used: int
    no_returns: int
    grid_changes: int
    final: dict[str, int]


class _TrajectoryTopology:
    """The topology following a recorded trajectory (the module docstring): grid changes replayed
    along the straight segment between poses, re-evaluation every few scans."""

    def __init__(self, topo: TopologyUpdater, grid_size: float, reevaluate_every: int) -> None:
        self.topo = topo
        self.grid_size = grid_size
        self.every = reevaluate_every
        self.key: tuple[int, int] | None = None
        self.last: tuple[float, float, float] | None = None
        self.since_eval = 0
        self.grid_changes = 0
        self.crossings: list[tuple[tuple[int, int], tuple[int, int], tuple[float, float]]] = []

    def step(self, pose: tuple[float, float, float]) -> None:
        topo = self.topo
        new = topo.hmap.key_at(pose[0], pose[1])
        if self.key is None:
            topo.on_grid_change(None, new, pose)
            self.key, self.since_eval = new, 0
        elif new != self.key:
            assert self.last is not None
            topo.reevaluate(self.key, self.last)  # the grid as last seen from inside it
            for step_key, xy, at in grid_steps(
                self.last[:2], pose[:2], self.grid_size, self.key, new
            ):
                topo.on_grid_change(self.key, step_key, (xy[0], xy[1], pose[2]))
                self.crossings.append((self.key, step_key, at))
                self.key = step_key
                self.grid_changes += 1
            self.since_eval = 0
        else:
            self.since_eval += 1
            if self.since_eval >= self.every:
                topo.reevaluate(self.key, pose)
                self.since_eval = 0
        self.last = pose

    def finish(self) -> dict[str, int]:
        if self.key is not None and self.last is not None:
            self.topo.reevaluate(self.key, self.last)
        final = self.topo.consolidate()
        final.update(_finish_graph(self.topo, self.crossings))
        return final


def map_scans(
    cfg: ExplorationConfig,
    scans: Iterable[Scan],
    total: int,
    *,
    progress: bool = True,
    desc: str = "map-log",
    reevaluate_every: int = REEVALUATE_EVERY,
) -> ScanMapping:
    """Integrate recorded scans into a fresh HybridMap and build its topology along them.

    Shared by ``map-log`` (CARMEN) and ``map-bag`` (ROS bags): every scan is integrated at its
    pose with its own beam angles (``cfg.laser.max_range`` is the cap: a range >= it is a
    no-return, NaN and ranges <= 0 are dropped), then the topology follows the trajectory.
    """
    pc = time.perf_counter
    max_range = cfg.laser.max_range
    hmap = HybridMap(cfg.map, cfg.laser)
    follow = _TrajectoryTopology(TopologyUpdater(hmap, cfg), cfg.map.grid_size_m, reevaluate_every)
    timings = {"mapping": 0.0, "topology": 0.0}
    kept: list[Scan] = []
    beams_used = no_returns = 0
    bar = _progress(progress, total, desc)
    try:
        for pose, ranges, angles in scans:
            no_returns += int(np.count_nonzero(ranges >= max_range))
            a = pc()
            beams_used += hmap.integrate(
                ranges, pose, angles=angles, max_range=max_range, drop_invalid=True
            )
            b = pc()
            timings["mapping"] += b - a
            kept.append((pose, ranges, angles))
            follow.step(pose)
            timings["topology"] += pc() - b
            if bar is not None:
                bar.update(1)
                nodes = hmap.graph.graph.number_of_nodes()
                bar.set_postfix(grids=int(hmap.supergrid.grid_count), nodes=nodes, refresh=False)
        a = pc()
        final = follow.finish()
        timings["topology"] += pc() - a
    finally:
        if bar is not None:
            bar.close()
    return ScanMapping(
        hmap, kept, timings, beams_used, no_returns, follow.grid_changes, final
    )  # fmt: skip


def check_parameters(
    cell_size: Any, max_range: Any, reference: Any, reevaluate_every: Any
) -> float:
    """Check the parameters shared by map-log and map-bag; returns max_range as a float."""
    low = float(cell_size) if isinstance(cell_size, (int, float)) else 0.0
    max_range = check_above("max_range", max_range, low, "the cell size, in metres")
    if reference not in (None, "octomap"):
        raise ConfigError(f"reference = {reference!r} is invalid; accepted: None or 'octomap'")
    if (
        isinstance(reevaluate_every, bool)
        or not isinstance(reevaluate_every, int)
        or reevaluate_every < 1
    ):
        raise ConfigError(
            f"reevaluate_every = {reevaluate_every!r} is invalid; accepted: an integer >= 1"
        )
    return float(max_range)


def scans_result(
    run: ScanMapping,
    cfg: ExplorationConfig,
    *,
    name: str,
    stamps: np.ndarray,
    source: tuple[str, dict[str, Any]],
    timings: dict[str, float],
    wall0: float,
    extra: dict[str, Any] | None = None,
    reference: str | None = None,
    out: str | os.PathLike[str] | None = None,
) -> LogResult:
    """The LogResult (stats.json of DESIGN §5) of a mapped scan sequence.

    ``source`` = (key, parameters) of the input (``("log", {...})`` or ``("bag", {...})``),
    written under ``parameters``; ``timings`` holds the reading time(s); ``extra`` adds keys.
    """
    hmap = run.hmap
    poses = np.array([p for p, _, _ in run.scans], dtype=np.float64).reshape(-1, 3)
    beam_counts = np.array([len(r) for _, r, _ in run.scans], dtype=np.int64)
    beams = cfg.laser.beams
    section = LogSection(
        beams=int(beam_counts.sum()),
        beams_per_scan=beams if np.all(beam_counts == beams) else sorted(set(beam_counts.tolist())),
        beams_used=run.beams_used,
        no_return_beams=run.no_returns,
        grid_changes=run.grid_changes,
        final_graph=run.final,
    )
    run_stats = log_run_stats(
        name=name, cfg=cfg, poses=poses, stamps=np.asarray(stamps, dtype=np.float64),
        hmap=hmap, section=section, wall=time.perf_counter() - wall0,
        timings={**timings, **run.timings}, log_parameters=source[1], source=source[0],
    )  # fmt: skip
    run_stats.extra.update(extra or {})
    stats = run_stats.to_dict()
    result = LogResult(
        stats=stats, map=hmap, trajectory=poses, world=None,
        config=cfg, scans=run.scans,
    )  # fmt: skip
    if reference == "octomap":
        from .reference import attach_octomap_reference

        attach_octomap_reference(result, out)
    return result


def map_log(
    path: str | os.PathLike[str],
    cell_size: float = MapConfig.cell_size,
    grid_cells: int = MapConfig.grid_cells,
    max_range: float = RECORDED_MAX_RANGE,
    progress: bool = True,
    reference: str | None = None,
    out: str | os.PathLike[str] | None = None,
    *,
    no_return_range: float = NO_RETURN_RANGE,
    reevaluate_every: int = REEVALUATE_EVERY,
    hit_depth: float = MapConfig.hit_depth,
) -> LogResult:
    """Build the hybrid map (super grid + topological graph) along a CARMEN log's trajectory.

    Args:
        path: CARMEN log (FLASER lines), plain or gzip.
        cell_size: cell edge in metres.
        grid_cells: grid side in cells.
        max_range: range cap in metres: a range >= max_range, or flagged by the log as a
            no-return (>= ``no_return_range``), marks free space up to max_range and no obstacle.
        progress: a tqdm bar over the scans on stderr (only when stderr is a terminal).
        reference: None, or 'octomap' to build the OctoMap reference from the same scans and
            add the comparison (``stats['reference']``; ``octomap.bt`` and ``reference.png`` into
            ``out`` when given).
        out: output folder for the reference files (the map files are written by ``.save(out)``).
        no_return_range: the log's no-return value (CARMEN: 80 m).
        reevaluate_every: scans between two re-evaluations of the current grid.
        hit_depth: metres beyond a beam's end point where its hit is credited
            (``MapConfig.hit_depth``).

    Returns:
        A LogResult: ``.stats``, ``.map`` (HybridMap), ``.trajectory`` ((N, 3) recorded poses),
        ``.world`` (None), ``.scans`` and ``.save(out)``.

    Raises:
        ConfigError (a ValueError) naming a bad parameter; FileNotFoundError;
        LogFormatError (a ValueError) naming the file and line of a malformed log.
    """
    wall0 = time.perf_counter()
    max_range = check_parameters(cell_size, max_range, reference, reevaluate_every)
    # Every parameter is checked before the (possibly long) log is read.
    cfg = ExplorationConfig(
        map=MapConfig(cell_size=cell_size, grid_cells=grid_cells, hit_depth=hit_depth),
        laser=LaserConfig(fov_deg=180.0, max_range=max_range, noise_sigma=0.0),
    )
    a = time.perf_counter()
    log: LaserLog = read_carmen(path, no_return_range)
    t_read = time.perf_counter() - a
    beams = int(Counter(log.beam_counts.tolist()).most_common(1)[0][0])
    cfg = cfg.replace(
        laser=LaserConfig(beams=beams, fov_deg=180.0, max_range=max_range, noise_sigma=0.0)
    )
    # The log's own no-return flag becomes a range at the cap, which the window reads as "free
    # up to max_range"; ranges <= 0 are dropped by the window (drop_invalid).
    scans = (
        (
            (float(r.pose[0]), float(r.pose[1]), float(r.pose[2])),
            np.where(r.no_return, max_range, r.ranges),
            r.angles,
        )
        for r in log
    )
    run = map_scans(
        cfg, scans, len(log), progress=progress, desc="map-log", reevaluate_every=reevaluate_every
    )
    params = {
        "path": str(path),
        "max_range": max_range,
        "no_return_range": float(no_return_range),
        "reevaluate_every": reevaluate_every,
        "drop_invalid": True,
    }
    return scans_result(
        run, cfg, name=Path(path).name, stamps=log.timestamps, source=("log", params),
        timings={"read": t_read}, wall0=wall0, reference=reference, out=out,
    )  # fmt: skip
