"""What a run reports: the typed ``stats.json`` of ``explore`` and ``map-log`` alike.

:class:`RunStats` holds the fields every run has (world, times, path, map size, graph counts,
timings, parameters, version) plus one optional section per kind of run:
:class:`ExplorationSection` (a simulated exploration) or :class:`LogSection` (a recorded log).
:meth:`RunStats.to_dict` gives the JSON keys in the order stats.json has always had them, and
``extra`` carries keys other stages append (``reference``, ``files``, a recording) at the end.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from ._version import package_version
from .config import ExplorationConfig
from .io import atomic_write
from .mapper import Mapper

__all__ = [
    "ExplorationSection",
    "GraphCounts",
    "LogSection",
    "RunStats",
    "exploration_run_stats",
    "log_run_stats",
    "write_stats",
]


@dataclass
class GraphCounts:
    """Node and edge counts of the topological graph by kind (all 0 without a graph)."""

    area_nodes: int = 0
    gateway_nodes: int = 0
    area_gateway_edges: int = 0
    passage_edges: int = 0


@dataclass
class ExplorationSection:
    """What only a simulated exploration has: how it ended, its quality and its decisions."""

    termination: str
    real_time_factor: float | None
    coverage: float
    collisions: int
    steps: int
    planning_cpu_s: float
    plans: int
    held_goals: int
    goals_reached: int
    recoveries: int
    fallback_plans: int
    blacklisted_goals: int
    blacklist: list[dict[str, Any]]
    state_transitions: dict[str, int]
    seed: int
    coverage_reachable: float | None = None  # written right after coverage when set
    strategy: str = ""
    # Frontiers left at the end: reachable ones given up (the run is then "incomplete"), and
    # those no search from the robot reached; each {x, y, size_cells, reason}.
    abandoned_frontiers: list[dict[str, Any]] = field(default_factory=list)
    unreachable_frontiers: list[dict[str, Any]] = field(default_factory=list)
    # Reachable frontiers the robot looked at without resolving them (not "abandoned").
    looked_at_frontiers: list[dict[str, Any]] = field(default_factory=list)
    # Narrow passages the robot failed to get through, closed to the planners: {x, y,
    # reopened} (reopened: opened again by the final sweep), or {x, y, measured} for one the
    # laser measured narrower than the robot (closed for good).
    closed_passages: list[dict[str, Any]] = field(default_factory=list)
    # Passages a probe did not pass, measured on averaged scans: {x, y, clearance_m, verdict}.
    measured_passages: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class LogSection:
    """What only a recorded log has: its beams and how the trajectory crossed the grids."""

    beams: int
    beams_per_scan: int | list[int]
    beams_used: int
    no_return_beams: int
    grid_changes: int
    final_graph: dict[str, int]


@dataclass
class RunStats:
    """The statistics of one run (explore or map-log); ``to_dict()`` is stats.json."""

    world: str
    mapper: str
    start: list[float]
    sim_time_s: float
    wall_time_s: float
    path_length_m: float
    scans: int
    grids: int
    graph: GraphCounts
    map_memory_bytes: int
    timings_s: dict[str, float]
    parameters: dict[str, Any]
    version: str
    topology_events: dict[str, int] | None = None  # None: the map has no graph
    exploration: ExplorationSection | None = None
    log: LogSection | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object, keys in stats.json's historical order (explore and map-log differ
        where the sections sit)."""
        ex, lg = self.exploration, self.log
        d: dict[str, Any] = {"world": self.world, "mapper": self.mapper, "start": self.start}
        if ex is not None:
            d["termination"] = ex.termination
        if lg is not None:
            d["scans"] = self.scans
            d.update(
                _section_dict(lg, ("beams", "beams_per_scan", "beams_used", "no_return_beams"))
            )
        d["sim_time_s"], d["wall_time_s"] = self.sim_time_s, self.wall_time_s
        if ex is not None:
            d["real_time_factor"] = ex.real_time_factor
        d["path_length_m"] = self.path_length_m
        if ex is not None:
            d["coverage"] = ex.coverage
            if ex.coverage_reachable is not None:
                d["coverage_reachable"] = ex.coverage_reachable
            d["collisions"] = ex.collisions
        d["grids"] = self.grids
        d.update(_section_dict(self.graph))
        if lg is not None:
            d.update(_section_dict(lg, ("grid_changes", "final_graph")))
        d["map_memory_bytes"] = self.map_memory_bytes
        if ex is not None:
            d["steps"], d["scans"] = ex.steps, self.scans
            d.update(_section_dict(ex, _EXPLORATION_DECISIONS))
        d["timings_s"] = self.timings_s
        if lg is not None and self.topology_events is not None:
            d["topology_events"] = self.topology_events
        if ex is not None:
            d["seed"] = ex.seed
        d["parameters"], d["version"] = self.parameters, self.version
        if ex is not None and self.topology_events is not None:
            d["topology_events"] = self.topology_events
        d.update(self.extra)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RunStats:
        """Read back what :meth:`to_dict` wrote (e.g. a stats.json); unknown keys go to
        ``extra``. KeyError names a missing common key."""
        rest = dict(d)
        ex = _take_section(ExplorationSection, rest) if "termination" in rest else None
        lg = _take_section(LogSection, rest) if "beams_used" in rest else None
        graph = _take_section(GraphCounts, rest)
        common = {
            f.name: rest.pop(f.name)
            for f in fields(cls)
            if f.name not in ("graph", "exploration", "log", "extra", "topology_events")
        }
        events = rest.pop("topology_events", None)
        return cls(
            **common, graph=graph, topology_events=events, exploration=ex, log=lg, extra=rest
        )

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write ``to_dict()`` as indented JSON, atomically."""
        return write_stats(path, self.to_dict())


_EXPLORATION_DECISIONS = (
    "planning_cpu_s",
    "plans",
    "held_goals",
    "goals_reached",
    "recoveries",
    "fallback_plans",
    "blacklisted_goals",
    "blacklist",
    "strategy",
    "abandoned_frontiers",
    "unreachable_frontiers",
    "looked_at_frontiers",
    "closed_passages",
    "measured_passages",
    "state_transitions",
)


def _section_dict(obj: Any, names: tuple[str, ...] | None = None) -> dict[str, Any]:
    keys = names if names is not None else tuple(f.name for f in fields(obj))
    return {k: getattr(obj, k) for k in keys}


def _take_section(cls: Any, rest: dict[str, Any]) -> Any:
    """Pop the keys of a section dataclass out of ``rest`` (shared keys such as ``scans`` stay)."""
    kwargs = {f.name: rest.pop(f.name) for f in fields(cls) if f.name in rest}
    return cls(**kwargs)


def write_stats(path: str | os.PathLike[str], stats: Mapping[str, Any]) -> Path:
    """``stats`` as indented JSON with a final newline, written atomically."""
    path = Path(path)
    with atomic_write(path, "w") as f:
        json.dump(dict(stats), f, indent=2)
        f.write("\n")
    return path


def _map_counts(m: Mapper) -> tuple[GraphCounts, dict[str, int] | None]:
    """The graph counts and the sorted topology event counts of a map (none without a graph)."""
    if m.graph is None:
        return GraphCounts(), None
    return GraphCounts(**m.graph.counts()), dict(sorted(m.graph.event_counts().items()))


def exploration_run_stats(
    *,
    world_name: str,
    cfg: ExplorationConfig,
    start: tuple[float, float, float],
    seed: int,
    termination: str,
    loop: _core.Simulation,
    explorer: Any,
    hmap: Mapper,
    wall: float,
    coverage: float,
    timings: dict[str, float],
    coverage_reachable: float | None = None,
) -> RunStats:
    """The stats of a finished exploration, read from the simulation loop (``_core.Simulation``),
    the explorer and the map: rounded as stats.json always had them."""
    sim_time = round(loop.time, 6)
    graph, events = _map_counts(hmap)
    section = ExplorationSection(
        termination=termination,
        real_time_factor=round(sim_time / wall, 1) if wall > 0 else None,
        coverage=round(coverage, 5),
        coverage_reachable=None if coverage_reachable is None else round(coverage_reachable, 5),
        collisions=int(loop.collisions),
        steps=int(loop.steps),
        planning_cpu_s=round(explorer.planning_time, 6),
        plans=explorer.plans,
        held_goals=explorer.held,
        goals_reached=explorer.goals_reached,
        recoveries=explorer.recoveries,
        fallback_plans=int(explorer.extra_stats().get("fallback_plans", 0)),
        blacklisted_goals=len(explorer.set_aside),
        blacklist=explorer.set_aside.as_list(),
        state_transitions=dict(sorted(explorer.machine.counts.items())),
        strategy=cfg.strategy_name,
        abandoned_frontiers=list(explorer.abandoned),
        unreachable_frontiers=list(explorer.unreachable),
        looked_at_frontiers=list(explorer.looked_at),
        closed_passages=explorer.closed.records(),
        measured_passages=list(explorer.measured),
        seed=seed,
    )
    return RunStats(
        world=world_name,
        mapper=cfg.mapper,
        start=[round(v, 6) for v in start],
        sim_time_s=sim_time,
        wall_time_s=round(wall, 4),
        path_length_m=round(loop.path_length, 4),
        scans=int(loop.scans),
        grids=hmap.grid_count(),
        graph=graph,
        map_memory_bytes=hmap.memory_bytes(),
        timings_s={k: round(v, 6) for k, v in timings.items()},
        parameters=cfg.to_dict(),
        version=package_version(),
        topology_events=events,
        exploration=section,
    )


def log_run_stats(
    *,
    name: str,
    cfg: ExplorationConfig,
    poses: Any,
    stamps: Any,
    hmap: Mapper,
    section: LogSection,
    wall: float,
    timings: dict[str, float],
    log_parameters: dict[str, Any],
    source: str = "log",
) -> RunStats:
    """The stats of a map built along a recorded trajectory (``poses`` (N, 3), ``stamps`` (N,)
    numpy arrays); ``log_parameters`` is stats.json's ``parameters[source]`` ("log" for a
    CARMEN log, "bag" for a ROS bag)."""
    graph, events = _map_counts(hmap)
    return RunStats(
        world=name,
        mapper="hybrid",
        start=[round(v, 6) for v in poses[0].tolist()] if len(poses) else [],
        sim_time_s=round(float(stamps[-1] - stamps[0]), 6) if len(stamps) else 0.0,
        wall_time_s=round(wall, 4),
        path_length_m=round(float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum()), 4)
        if len(poses) > 1
        else 0.0,
        scans=len(poses),
        grids=hmap.grid_count(),
        graph=graph,
        map_memory_bytes=hmap.memory_bytes(),
        timings_s={k: round(v, 6) for k, v in timings.items()},
        parameters={**cfg.to_dict(), source: log_parameters},
        version=package_version(),
        topology_events=events,
        log=section,
    )
