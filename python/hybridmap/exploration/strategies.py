"""How the next goal is chosen, behind one small protocol (DESIGN §7 "Strategies").

The state machine asks a strategy two questions: which frontier of the current patch to drive
to, and (hybrid map) which global candidate of the graph to head for once the area is explored.
A new strategy plugs in here without touching the machine."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..config import ExplorationConfig
from ..planning import PatchPlanner
from .frontiers import FrontierOption

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class Candidate:
    """A global candidate of the graph: an unexplored gateway or an area with frontiers, its
    position and its distance from the current area along the graph."""

    node: str
    gateway: bool
    xy: tuple[float, float]
    graph_distance: float


#: Travel costs among graph candidates by node id: a (k, k) matrix for k ids.
PairwiseCosts = Callable[[list[str]], np.ndarray]


class Strategy(Protocol):
    """Chooses goals. Both methods return one of the options given, or None for none.

    `planner` is the search from the robot the options' costs come from (a strategy may search
    from the options too, but must leave the robot's search as the planner's last one);
    `pairwise` gives travel costs among candidates for a strategy that needs them."""

    name: str
    #: Whether the frontier being driven to stays the goal while it is a candidate (then a
    #: decision that finds it still there may be skipped: ``Explorer.goal_holds``).
    keeps_target: bool

    def pick_frontier(
        self,
        options: Sequence[FrontierOption],
        pose: Pose,
        planner: PatchPlanner | None = None,
    ) -> FrontierOption | None: ...

    def pick_candidate(
        self,
        candidates: Sequence[Candidate],
        pose: Pose,
        pairwise: PairwiseCosts | None = None,
    ) -> Candidate | None: ...


def cheapest(options: Sequence[FrontierOption]) -> FrontierOption | None:
    """The option of least path cost, the first one on ties."""
    return min(options, key=lambda o: o.cost) if options else None


class PaperStrategy:
    """The paper's rule (§II-E/F): the reachable frontier of least path cost; over the graph,
    unexplored gateways before areas with frontiers, the closest one first — along the graph
    (``candidate_distance == "graph"``) or in a straight line (the paper's words)."""

    name = "paper"
    keeps_target = False

    def __init__(self, cfg: ExplorationConfig) -> None:
        self.along_graph = cfg.candidate_distance == "graph"

    def pick_frontier(
        self,
        options: Sequence[FrontierOption],
        pose: Pose,
        planner: PatchPlanner | None = None,
    ) -> FrontierOption | None:
        return cheapest(options)

    def pick_candidate(
        self,
        candidates: Sequence[Candidate],
        pose: Pose,
        pairwise: PairwiseCosts | None = None,
    ) -> Candidate | None:
        gateways = [c for c in candidates if c.gateway]
        pool = gateways or [c for c in candidates if not c.gateway]
        if not pool:
            return None

        def straight(c: Candidate) -> float:
            return math.hypot(c.xy[0] - pose[0], c.xy[1] - pose[1])

        if self.along_graph:
            return min(pool, key=lambda c: (c.graph_distance, straight(c)))
        return min(pool, key=straight)


class NearestFrontier(PaperStrategy):
    """Yamauchi's rule, the global-grid baseline's: the frontier of least path cost."""

    name = "nearest"


class ExploreLite(PaperStrategy):
    """explore_lite's frontier cost: potential_scale x distance - gain_scale x size (metres;
    its defaults 1e-3 and 1.0), frontiers under `min_frontier_m` dropped."""

    name = "explore_lite"

    def __init__(
        self,
        cfg: ExplorationConfig,
        potential_scale: float = 1e-3,
        gain_scale: float = 1.0,
        min_frontier_m: float = 0.5,
    ) -> None:
        super().__init__(cfg)
        self.cell = cfg.map.cell_size
        self.potential_scale = potential_scale
        self.gain_scale = gain_scale
        self.min_cells = min_frontier_m / self.cell

    def pick_frontier(
        self,
        options: Sequence[FrontierOption],
        pose: Pose,
        planner: PatchPlanner | None = None,
    ) -> FrontierOption | None:
        big = [o for o in options if o.size >= self.min_cells]
        if not big:
            return None
        return min(
            big,
            key=lambda o: self.potential_scale * o.cost - self.gain_scale * o.size * self.cell,
        )


def make_strategy(cfg: ExplorationConfig) -> Strategy:
    """The strategy the config names (its mapper's default for "default")."""
    if cfg.strategy_name == "tour":
        from .tour_strategy import TourStrategy

        return TourStrategy(cfg)
    kinds: dict[str, type[PaperStrategy]] = {
        "paper": PaperStrategy,
        "nearest": NearestFrontier,
        "explore_lite": ExploreLite,
    }
    return kinds[cfg.strategy_name](cfg)
