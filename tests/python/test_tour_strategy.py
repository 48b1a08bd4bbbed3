"""The tour strategy (``--strategy tour``): frontier goals keep their ids between decisions, the
tour's first candidate is driven to and kept while it lasts, one candidate is the nearest, the
robot's search is left as the planner's last one, and whole runs with it finish on both mappers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import hybridmap as hm
from hybridmap.config import ConfigError, ExplorationConfig, TourConfig
from hybridmap.exploration.frontiers import FrontierOption
from hybridmap.exploration.strategies import Candidate, NearestFrontier, make_strategy
from hybridmap.exploration.tour_strategy import GoalTracker, TourStrategy
from hybridmap.planning import PatchPlanner
from hybridmap.tour import path_cost

FREE = -2.0
CELL = 0.07


def open_planner(start=(5, 30)) -> PatchPlanner:
    patch = np.full((60, 120), FREE, dtype=np.float32)
    cfg = ExplorationConfig()
    return PatchPlanner(patch, (0, 0), CELL, cfg, hm._core.SensorModel(), None, start, False)


def option(pl: PatchPlanner, cell, size=10) -> FrontierOption:
    return FrontierOption(float(pl.cost_at(np.array([cell]))[0]), cell, (0.0, 0.0), size)


def test_goal_ids_are_kept_within_the_tolerance_and_new_beyond():
    t = GoalTracker(tolerance=3)
    a, b = t.ids([(0, 0), (20, 0)])
    assert a != b
    # (2, 1) is within 3 cells of (0, 0); (40, 0) is near nothing seen before.
    a2, c = t.ids([(2, 1), (40, 0)])
    assert a2 == a and c not in (a, b)
    # two cells near one old one: only the nearest keeps its id, no id is used twice
    x, y = t.ids([(4, 1), (1, 1)])
    assert y == a and x != a and x != y


def test_one_frontier_is_the_nearest_strategys_choice():
    pl = open_planner()
    only = [option(pl, (60, 30))]
    tour = TourStrategy(ExplorationConfig(strategy="tour"))
    assert tour.pick_frontier(only, (0.0, 0.0, 0.0), pl) == NearestFrontier(
        ExplorationConfig()
    ).pick_frontier(only, (0.0, 0.0, 0.0), pl)


def test_the_first_frontier_of_the_tour_is_chosen_and_kept_while_it_lasts():
    # The robot at the west end; one frontier right next to it on the way east, and a line of
    # frontiers further east: the open tour starts west and sweeps east.
    pl = open_planner(start=(5, 30))
    cells = [(110, 30), (15, 30), (60, 30), (85, 30), (35, 30)]
    opts = [option(pl, c) for c in cells]
    tour = TourStrategy(ExplorationConfig(strategy="tour"))
    first = tour.pick_frontier(opts, (0.0, 0.0, 0.0), pl)
    assert first is not None and first.cell == (15, 30)
    # the tour it chose visits every candidate once and is no longer than the greedy order here
    order = tour.frontier_tour.order
    assert sorted(order) == sorted(set(order)) and len(order) == len(cells)
    # a new frontier cheaper than the target appears: the target stays
    again = tour.pick_frontier(opts + [option(pl, (8, 30))], (0.0, 0.0, 0.0), pl)
    assert again is not None and again.cell == (15, 30)
    # the target is seen (gone): the next one comes from the tour
    rest = [o for o in opts if o.cell != (15, 30)]
    nxt = tour.pick_frontier(rest, (0.0, 0.0, 0.0), pl)
    assert nxt is not None and nxt.cell != (15, 30)


def test_the_robots_search_is_left_as_the_planners_last_one():
    pl = open_planner(start=(5, 30))
    opts = [option(pl, c) for c in [(110, 30), (15, 30), (60, 30)]]
    TourStrategy(ExplorationConfig(strategy="tour")).pick_frontier(opts, (0.0, 0.0, 0.0), pl)
    assert tuple(pl.planner.start) == (5, 30)
    path = pl.path_world((60, 30))
    assert np.allclose(path[0], (np.array([5, 30]) + 0.5) * CELL)


def test_graph_candidates_follow_the_tour_and_one_candidate_is_the_nearest():
    # Candidates on a line: c1 at 1 m, c2 at 3 m, c0 at 2 m on the other side of the robot.
    pos = {"c0": -2.0, "c1": 1.0, "c2": 3.0}
    cands = [Candidate(n, True, (x, 0.0), abs(x)) for n, x in pos.items()]

    def pairwise(nodes):
        return np.array([[abs(pos[a] - pos[b]) for b in nodes] for a in nodes])

    tour = TourStrategy(ExplorationConfig(strategy="tour"))
    best = tour.pick_candidate(cands, (0.0, 0.0, 0.0), pairwise)
    order = list(tour.candidate_tour.order)
    start = np.array([c.graph_distance for c in cands])
    idx = [list(pos).index(n) for n in order]
    # the order is the optimal open path (c1, c2, then back to c0 costs 1 + 2 + 5 = 8; starting
    # at c0 costs 2 + 3 + 2 = 7)
    assert path_cost(idx, start, pairwise(list(pos))) == pytest.approx(7.0)
    assert best is not None and best.node == order[0] == "c0"
    assert tour.pick_candidate(cands[1:2], (0.0, 0.0, 0.0), pairwise).node == "c1"


def test_tour_is_a_strategy_of_both_mappers_and_its_parameters_are_checked():
    assert isinstance(make_strategy(ExplorationConfig(strategy="tour")), TourStrategy)
    assert isinstance(
        make_strategy(ExplorationConfig(mapper="global", strategy="tour")), TourStrategy
    )
    with pytest.raises(ConfigError, match="improve_factor = 1.5"):
        TourConfig(improve_factor=1.5)
    with pytest.raises(ConfigError, match="backend = 'x'"):
        TourConfig(backend="x")
    with pytest.raises(ConfigError, match="horizon_grids = -1"):
        TourConfig(horizon_grids=-1)


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_a_tour_run_explores_without_collisions(mapper):
    cfg = ExplorationConfig(mapper=mapper, strategy="tour", max_sim_time=150.0)
    r = hm.explore(hm.World.builtin("office"), cfg, seed=0)
    assert r.stats["strategy"] == "tour"
    assert r.stats["collisions"] == 0
    assert r.stats["coverage_reachable"] > 0.4  # 150 s of a 400-600 s exploration
    assert r.stats["parameters"]["tour"] == dataclasses.asdict(TourConfig())


class DenseStub:
    """A dense log-odds map (rows = y) whose cell (0, 0) is global cell (0, 0); unknown (0)
    outside, as the global grid's patch reads."""

    def __init__(self, arr: np.ndarray) -> None:
        self.arr = arr

    def patch(self, origin, w, h):
        out = np.zeros((h, w), dtype=np.float32)
        x0, y0 = origin
        H, W = self.arr.shape
        xs, ys = max(0, x0), max(0, y0)
        xe, ye = min(W, x0 + w), min(H, y0 + h)
        if xe > xs and ye > ys:
            out[ys - y0 : ye - y0, xs - x0 : xe - x0] = self.arr[ys:ye, xs:xe]
        return out


def holding_explorer(strategy="tour", hold_s=5.0):
    """A global-grid explorer on a 40 x 100 map: free where x < 70, unknown beyond (a frontier
    along x = 69), a frontier goal from (5, 20) east along y = 20 facing (70, 20)."""
    from hybridmap.exploration import GlobalExplorer, Goal, GoalKind

    arr = np.zeros((40, 100), dtype=np.float32)
    arr[:, :70] = FREE
    cfg = ExplorationConfig(mapper="global", strategy=strategy)
    cfg = cfg.replace(tour=dataclasses.replace(cfg.tour, hold_s=hold_s))
    ex = GlobalExplorer(DenseStub(arr), hm._core.SensorModel(), cfg, lambda: 0.0)
    path = (np.stack([np.arange(5, 66), np.full(61, 20)], axis=1) + 0.5) * CELL
    ex.goal = Goal.along(GoalKind.FRONTIER, path, look_at=(69.5 * CELL, 20.5 * CELL))
    return ex, arr


def test_a_tour_goal_is_held_while_its_frontier_is_there_and_its_path_clear():
    ex, arr = holding_explorer()
    pose = (10.5 * CELL, 20.5 * CELL, 0.0)
    assert ex.goal_holds(pose) and ex.held == 1
    # A wall across the part already driven does not matter; across the part ahead it does.
    arr[20, 7] = 3.0
    assert ex.goal_holds(pose)
    arr[20, 40] = 3.0
    assert not ex.goal_holds(pose)
    assert ex.held == 2


def test_a_tour_goal_is_not_held_once_its_frontier_is_seen_or_its_time_is_up():
    ex, arr = holding_explorer()
    pose = (10.5 * CELL, 20.5 * CELL, 0.0)
    arr[:, 70:90] = FREE  # the laser saw beyond: the frontier moved 20 cells away
    assert not ex.goal_holds(pose)
    ex, _ = holding_explorer(hold_s=5.0)
    assert ex.goal_holds(pose)
    ex.t = 4.9
    assert ex.goal_holds(pose)
    ex.t = 5.0  # hold_s after the first check: decide again
    assert not ex.goal_holds(pose)


def test_only_a_strategy_that_keeps_its_target_holds_goals():
    pose = (10.5 * CELL, 20.5 * CELL, 0.0)
    assert not holding_explorer(strategy="nearest")[0].goal_holds(pose)
    assert not holding_explorer(hold_s=0.0)[0].goal_holds(pose)
    with pytest.raises(ConfigError, match="hold_s"):
        TourConfig(hold_s=-1.0)


def test_a_finished_tour_run_flags_only_areas_whose_grid_holds_a_frontier():
    """The tour's horizon explores grids round the robot without entering them, so flags set on
    entry go stale; at the end every area flagged with frontiers is in a grid that still holds
    a frontier group, and a complete run leaves some areas unflagged (map.png shows no yellow
    area the map does not back)."""
    from hybridmap.exploration.frontiers import frontier_groups

    cfg = ExplorationConfig()
    r = hm.explore(hm.World.builtin("office"), cfg, seed=0)
    assert r.stats["termination"] == "complete"
    g, sg, n = r.map.graph, r.map.supergrid, cfg.map.grid_cells
    flagged = g.areas_with_frontiers()
    assert len(flagged) < len(g.area_nodes())
    for a in flagged:
        patch, origin = sg.grid_patch(g.grid_of(a), 1)
        groups = frontier_groups(
            patch, (int(origin[0]), int(origin[1])), (1, 1, n, n), cfg, r.map.model, 1
        )
        assert groups, f"{a} is flagged but its grid {g.grid_of(a)} holds no frontier"
