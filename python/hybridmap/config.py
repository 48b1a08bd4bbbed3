"""Typed parameter objects, validated once where input enters (DESIGN §2).

Every field is also a CLI flag of ``hybridmap explore`` and is written to ``stats.json``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any


class ConfigError(ValueError):
    """A parameter outside the range it accepts; the message names both."""


def _num(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: a number")
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: a finite number")
    return v


def _positive(name: str, value: Any) -> None:
    if _num(name, value) <= 0:
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: a finite number > 0")


def _non_negative(name: str, value: Any) -> None:
    if _num(name, value) < 0:
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: a finite number >= 0")


def _int_at_least(name: str, value: Any, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: an integer >= {low}")


def _prob(name: str, value: Any, low: float, high: float, what: str) -> None:
    v = _num(name, value)
    if not (low < v < high):
        raise ConfigError(f"{name} = {value!r} is invalid; accepted: {what}")


@dataclass(frozen=True)
class MapConfig:
    """The metric map: cells, grids, sensor model and gateway detection."""

    cell_size: float = 0.07
    grid_cells: int = 49
    p_hit: float = 0.7
    p_miss: float = 0.4
    p_min: float = 0.12
    p_max: float = 0.97
    p_free: float = 0.45
    p_occupied: float = 0.55
    gateway_lookahead: float = 0.35
    gateway_min_width: float = 0.56
    passage_tolerance_cells: int = 3
    window_cells: int = 0  # 0: the smallest odd side that holds the laser range

    def __post_init__(self) -> None:
        _positive("cell_size", self.cell_size)
        _int_at_least("grid_cells", self.grid_cells, 3)
        _prob("p_hit", self.p_hit, 0.5, 1.0, "a probability in (0.5, 1)")
        _prob("p_miss", self.p_miss, 0.0, 0.5, "a probability in (0, 0.5)")
        _prob("p_min", self.p_min, 0.0, 0.5, "a probability in (0, p_miss]")
        _prob("p_max", self.p_max, 0.5, 1.0, "a probability in [p_hit, 1)")
        if self.p_min > self.p_miss:
            raise ConfigError(
                f"p_min = {self.p_min!r} is invalid; accepted: p_min <= p_miss ({self.p_miss})"
            )
        if self.p_max < self.p_hit:
            raise ConfigError(
                f"p_max = {self.p_max!r} is invalid; accepted: p_max >= p_hit ({self.p_hit})"
            )
        _prob("p_free", self.p_free, 0.0, 0.5000001, "a probability in (0, 0.5]")
        _prob("p_occupied", self.p_occupied, 0.4999999, 1.0, "a probability in [0.5, 1)")
        _positive("gateway_lookahead", self.gateway_lookahead)
        _positive("gateway_min_width", self.gateway_min_width)
        _int_at_least("passage_tolerance_cells", self.passage_tolerance_cells, 0)
        _int_at_least("window_cells", self.window_cells, 0)
        if self.window_cells and self.window_cells % 2 == 0:
            raise ConfigError(
                f"window_cells = {self.window_cells} is invalid; accepted: an odd integer, or 0 for auto"
            )
        # A grid must be wide enough for gateway detection: its edge has to hold the narrowest
        # gateway, and the look-ahead past an edge must stay within the neighbouring grid.
        need = max(self.min_width_cells, self.lookahead_cells + 1)
        if self.grid_cells < need:
            raise ConfigError(
                f"grid_cells = {self.grid_cells} with cell_size = {self.cell_size} m gives "
                f"grids of {self.grid_size_m:.3g} m; accepted: grid_cells >= {need} at this cell "
                f"size (a grid must hold gateway_min_width = {self.gateway_min_width} m and "
                f"gateway_lookahead = {self.gateway_lookahead} m)"
            )

    @property
    def grid_size_m(self) -> float:
        return self.cell_size * self.grid_cells

    @property
    def lookahead_cells(self) -> int:
        return max(1, round(self.gateway_lookahead / self.cell_size))

    @property
    def min_width_cells(self) -> int:
        return max(1, math.ceil(self.gateway_min_width / self.cell_size - 1e-9))


@dataclass(frozen=True)
class LaserConfig:
    """SICK LMS200 as the paper ran it: 180° field of view, 181 beams, range capped at 4 m."""

    beams: int = 181
    fov_deg: float = 180.0
    max_range: float = 4.0
    noise_sigma: float = 0.01
    dropout: float = 0.0

    def __post_init__(self) -> None:
        _int_at_least("beams", self.beams, 2)
        v = _num("fov_deg", self.fov_deg)
        if not 0 < v <= 360:
            raise ConfigError(
                f"fov_deg = {self.fov_deg!r} is invalid; accepted: degrees in (0, 360]"
            )
        _positive("laser_range", self.max_range)
        _non_negative("noise_sigma", self.noise_sigma)
        d = _num("dropout", self.dropout)
        if not 0 <= d < 1:
            raise ConfigError(
                f"dropout = {self.dropout!r} is invalid; accepted: a probability in [0, 1)"
            )


@dataclass(frozen=True)
class RobotConfig:
    """Pioneer 2DX as a disc."""

    radius: float = 0.25
    v_max: float = 0.5
    w_max_deg: float = 90.0

    def __post_init__(self) -> None:
        _positive("robot_radius", self.radius)
        _positive("v_max", self.v_max)
        _positive("w_max_deg", self.w_max_deg)


@dataclass(frozen=True)
class PlannerConfig:
    """Local path finding cost function (zigzag, obstacle and edge penalties) and search."""

    w_turn: float = 0.05
    w_obstacle: float = 1.0
    obstacle_influence: float = 0.6
    w_edge: float = 0.3
    edge_margin: float = 0.35
    # Weight of the safety band (clearance between the radius and radius + safety distance)
    # when narrow passages are passable (ExplorationConfig.narrow_passages).
    w_safety: float = 2.0
    algorithm: str = "dijkstra"

    def __post_init__(self) -> None:
        for name in ("w_turn", "w_obstacle", "w_edge", "w_safety"):
            _non_negative(name, getattr(self, name))
        _positive("obstacle_influence", self.obstacle_influence)
        _positive("edge_margin", self.edge_margin)
        if self.algorithm not in ("dijkstra", "astar"):
            raise ConfigError(
                f"algorithm = {self.algorithm!r} is invalid; accepted: 'dijkstra' or 'astar'"
            )


@dataclass(frozen=True)
class ExplorerTuning:
    """The explorer's own constants: re-planning periods, budgets, thresholds and turn rates of
    its state machine. Written to stats.json with every other parameter."""

    replan_period: float = 1.0  # s: a frontier goal is re-decided this often
    fallback_replan_period: float = 10.0  # s: a goal planned over the whole map is re-planned
    follow_lookahead: float = 0.6  # m: VFH+ aims at the path point this far ahead
    same_goal_m: float = 0.5  # m: a re-decided goal this close keeps the old one's progress
    moved_m: float = 0.3  # m of motion that count as the robot having moved
    look_min_deg: float = 45.0  # at a frontier goal, turn to face it when it is this far off
    look_turn: float = 0.8  # share of w_max for looking turns and the first full turn
    recovery_turn: float = 0.6  # share of w_max for the recovery half turn
    recovery_after: int = 2  # failed goals in a row before the next failure starts a recovery
    stuck_failures: int = 8  # failed goals in a row and ...
    stuck_windows: float = 6.0  # ... no motion for this many stuck_time: the run is stuck
    frontier_visits: int = 2  # arrivals at a frontier that stays: set aside as unresolved
    visit_block_cells: int = 4  # side of the blocks (cells) arrivals are counted in
    set_aside_radius: float = 0.5  # m: at least this (else 2 x radius) round a set-aside goal
    frontier_reach_margin: float = 0.45  # m beyond the radius: reachable cell near a frontier
    candidate_budget: int = 6  # times a global candidate (an area: its grid) may be chosen
    fallback_budget: int = 30  # plans over the whole map per run
    revive_budget: int = 3  # times the frontiers of one grid are revived
    orphan_recheck: float = 20.0  # s between re-evaluations of a grid's unlinked gateways
    frontier_cache: float = 2.0  # s a far grid's "still has frontiers" answer is kept
    crossing_retries: int = 4  # routes re-planned when one leads over a failed crossing
    gateway_snap_cells: int = 2  # cells round a crossing point searched for a reachable one
    spin_events: int = 200  # decisions at one instant before the run counts as stuck
    spin_give_up: int = 20  # ... and every this many, the goal is set aside

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.type in ("int", int):
                _int_at_least(f.name, v, 1)
            else:
                _positive(f.name, v)


@dataclass(frozen=True)
class ExplorationConfig:
    """Everything one exploration run uses."""

    map: MapConfig = field(default_factory=MapConfig)
    laser: LaserConfig = field(default_factory=LaserConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    tuning: ExplorerTuning = field(default_factory=ExplorerTuning)
    mapper: str = "hybrid"
    dt: float = 0.1
    max_sim_time: float = 7200.0
    safety_distance: float = 0.05
    # VFH+ keeps what left its 180 deg view (its certainty grid does, in the paper); without it
    # an obstacle at the edge of the view turns the robot back and forth on the spot.
    vfh_memory: bool = True
    # VFH+ follows the segment to the path's carrot where the laser sees it clear by radius +
    # safety although the histogram (obstacles enlarged over whole sectors) blocks it: clutter.
    vfh_clear_segment: bool = True
    # Passages the robot's disc fits through are passable: the planner's hard limit is the
    # radius, the safety distance a cost band (like costmap inflation), and VFH+ crawls a
    # segment that keeps radius + vfh_crawl_take x safety at crawl speed. False: the safety
    # distance is a wall for the planner and VFH+ (the robot keeps radius + safety).
    narrow_passages: bool = True
    vfh_crawl_take: float = 0.2
    # Frontiers shorter than the narrowest passage the robot fits through (2 x (radius + safety)
    # = 0.6 m) are mostly walls seen at grazing angles: 10 cells of 0.07 m.
    frontier_min_size: int = 10
    frontier_k: int = 1
    goal_tolerance: float = 0.25
    goal_timeout: float = 60.0
    crossing_overshoot: float = 0.3
    stuck_time: float = 8.0
    candidate_distance: str = "graph"
    # How the next goal is chosen: "default" is the mapper's own (hybrid: the paper's rule,
    # global: nearest frontier); see STRATEGIES.
    strategy: str = "default"

    def __post_init__(self) -> None:
        for name, typ in _SECTIONS.items():
            if not isinstance(getattr(self, name), typ):
                raise ConfigError(
                    f"{name} = {getattr(self, name)!r} is invalid; accepted: a {typ.__name__}"
                )
        if self.mapper not in ("hybrid", "global"):
            raise ConfigError(
                f"mapper = {self.mapper!r} is invalid; accepted: 'hybrid' or 'global'"
            )
        _positive("dt", self.dt)
        _positive("max_sim_time", self.max_sim_time)
        _non_negative("safety_distance", self.safety_distance)
        for name in ("vfh_memory", "vfh_clear_segment", "narrow_passages"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"{name} = {getattr(self, name)!r} is invalid; accepted: True or False"
                )
        take = _num("vfh_crawl_take", self.vfh_crawl_take)
        if not 0 <= take <= 1:
            raise ConfigError(
                f"vfh_crawl_take = {self.vfh_crawl_take!r} is invalid; accepted: a fraction in [0, 1]"
            )
        _int_at_least("frontier_min_size", self.frontier_min_size, 1)
        _int_at_least("frontier_k", self.frontier_k, 1)
        _positive("goal_tolerance", self.goal_tolerance)
        _positive("goal_timeout", self.goal_timeout)
        _non_negative("crossing_overshoot", self.crossing_overshoot)
        _positive("stuck_time", self.stuck_time)
        if self.candidate_distance not in ("graph", "euclidean"):
            raise ConfigError(
                f"candidate_distance = {self.candidate_distance!r} is invalid; accepted: 'graph' or 'euclidean'"
            )
        accepted = STRATEGIES[self.mapper]
        if self.strategy != "default" and self.strategy not in accepted:
            raise ConfigError(
                f"strategy = {self.strategy!r} is invalid for mapper {self.mapper!r}; accepted: "
                + ", ".join(repr(a) for a in ("default", *accepted))
            )
        if self.map.cell_size >= self.laser.max_range:
            raise ConfigError(
                f"cell_size = {self.map.cell_size} is invalid; accepted: smaller than the laser range "
                f"({self.laser.max_range} m)"
            )
        if self.map.cell_size > self.robot.radius:
            raise ConfigError(
                f"cell_size = {self.map.cell_size} is invalid; accepted: at most the robot radius "
                f"({self.robot.radius} m), or the robot cannot be planned for"
            )

    @property
    def strategy_name(self) -> str:
        """The strategy in use: `strategy`, or the mapper's default for "default"."""
        return STRATEGIES[self.mapper][0] if self.strategy == "default" else self.strategy

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ExplorationConfig:
        """The inverse of :meth:`to_dict`; unknown keys raise ConfigError naming them."""
        if not isinstance(d, dict):
            raise ConfigError(
                f"config = {d!r} is invalid; accepted: a dict as written by to_dict()"
            )
        d = dict(d)
        _check_keys("config", d, cls)
        for k, typ in _SECTIONS.items():
            if k in d and isinstance(d[k], dict):
                _check_keys(k, d[k], typ)
                d[k] = typ(**d[k])
        return cls(**d)

    def replace(self, **changes: Any) -> ExplorationConfig:
        return dataclasses.replace(self, **changes)


#: Strategies per mapper, the default first.
STRATEGIES: dict[str, tuple[str, ...]] = {
    "hybrid": ("paper",),
    "global": ("nearest", "explore_lite"),
}

_SECTIONS: dict[str, type] = {
    "map": MapConfig,
    "laser": LaserConfig,
    "robot": RobotConfig,
    "planner": PlannerConfig,
    "tuning": ExplorerTuning,
}


def _check_keys(where: str, d: dict[str, Any], typ: type) -> None:
    names = [f.name for f in dataclasses.fields(typ)]
    unknown = sorted(str(k) for k in d if k not in names)
    if unknown:
        raise ConfigError(
            f"{where} has unknown key(s) {', '.join(map(repr, unknown))}; "
            f"accepted: {', '.join(names)}"
        )
