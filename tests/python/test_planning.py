"""Planning bindings: distance transform, gateway detection through a SuperGrid, local planner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridmap import _core

N = 49
CELL = 0.07
FREE = float(_core.SensorModel().clamp_min)
OCC = float(_core.SensorModel().clamp_max)


def brute_edt(obs: np.ndarray, sx: float, sy: float, border: bool) -> np.ndarray:
    rows, cols = obs.shape
    pts = [(r, c) for r in range(rows) for c in range(cols) if obs[r, c]]
    if border:
        pts += [(r, c) for r in range(-1, rows + 1) for c in (-1, cols)]
        pts += [(r, c) for r in (-1, rows) for c in range(cols)]
    if not pts:
        return np.full(obs.shape, np.inf)
    p = np.array(pts, dtype=float)
    rr, cc = np.mgrid[0:rows, 0:cols]
    d = np.hypot(sx * (cc[..., None] - p[:, 1]), sy * (rr[..., None] - p[:, 0]))
    return d.min(axis=-1)


def grid(sg: _core.SuperGrid, key: tuple[int, int]) -> np.ndarray:
    """Writable zero-copy view of one grid (rows = local y)."""
    return sg.grid_array(key, create=True)


def corridor_supergrid() -> _core.SuperGrid:
    """Grids (0, 0) and (0, 1) solid except a 10-cell corridor at x 10..19 through both."""
    sg = _core.SuperGrid(N, CELL)
    for key in [(0, 0), (0, 1)]:
        a = grid(sg, key)
        a[:, :] = OCC
        a[:, 10:20] = FREE
    return sg


# --------------------------------------------------------------------------- distance transform


@pytest.mark.parametrize("spacing", [(1.0, 1.0), (0.07, 0.07), (0.5, 2.0)])
@pytest.mark.parametrize("border", [False, True])
def test_distance_transform_equals_brute_force(spacing: tuple[float, float], border: bool) -> None:
    rng = np.random.default_rng(3)
    for _ in range(10):
        shape = (int(rng.integers(1, 12)), int(rng.integers(1, 12)))
        obs = (rng.random(shape) < 0.1).astype(np.uint8)
        got = _core.distance_transform(obs, spacing[0], spacing[1], border)
        assert got.dtype == np.float64
        assert got.shape == obs.shape
        np.testing.assert_allclose(got, brute_edt(obs, spacing[0], spacing[1], border), rtol=1e-12)


def test_distance_transform_rejects_bad_spacing() -> None:
    with pytest.raises(ValueError, match="spacing_x = 0"):
        _core.distance_transform(np.zeros((3, 3), np.uint8), 0.0, 1.0, False)


# --------------------------------------------------------------------------- gateways


def test_corridor_across_an_edge_gives_matching_gateways_on_both_sides() -> None:
    sg = corridor_supergrid()
    lower = _core.detect_gateways(sg, (0, 0))
    upper = _core.detect_gateways(sg, (0, 1))
    assert len(lower) == 1 and len(upper) == 1
    a, b = lower[0], upper[0]
    assert a.key == (0, 0) and b.key == (0, 1)
    assert a.edge == _core.Edge.NORTH and b.edge == _core.Edge.SOUTH
    assert a.edge.opposite == b.edge
    assert (a.first, a.last) == (b.first, b.last) == (10, 19)
    assert a.cells == 10
    assert a.width == pytest.approx(10 * CELL)
    assert a.center == pytest.approx((15 * CELL, N * CELL))
    assert b.center == pytest.approx(a.center)
    assert "Edge.NORTH" in repr(a) and "first=10" in repr(a)


def test_wall_within_lookahead_beyond_the_edge_gives_no_gateway() -> None:
    sg = corridor_supergrid()
    grid(sg, (0, 1))[2, 10:20] = OCC  # three cells into the upper grid
    assert _core.detect_gateways(sg, (0, 0)) == []
    assert _core.detect_gateways(sg, (0, 1)) == []


def test_gateway_parameters_change_what_is_detected() -> None:
    sg = corridor_supergrid()
    assert _core.detect_gateways(sg, (0, 0), min_width_cells=11) == []
    assert len(_core.detect_gateways(sg, (0, 0), lookahead_cells=1, min_width_cells=10)) == 1
    with pytest.raises(ValueError, match="lookahead_cells = 0"):
        _core.detect_gateways(sg, (0, 0), lookahead_cells=0)
    with pytest.raises(ValueError, match="min_width_cells = 50"):
        _core.detect_gateways(sg, (0, 0), min_width_cells=50)


def test_patch_detection_equals_supergrid_detection() -> None:
    sg = corridor_supergrid()
    patch, origin = sg.grid_patch((0, 0), 6)
    got = _core.detect_gateways_patch(patch, origin, (0, 0), N, CELL)
    assert got == _core.detect_gateways(sg, (0, 0))
    small, small_origin = sg.grid_patch((0, 0), 3)
    with pytest.raises(ValueError, match="patch"):
        _core.detect_gateways_patch(small, small_origin, (0, 0), N, CELL)


def test_gateways_of_negative_keys() -> None:
    sg = _core.SuperGrid(N, CELL)
    for key in [(-2, -1), (-1, -1)]:
        a = grid(sg, key)
        a[:, :] = OCC
        a[30:40, :] = FREE  # horizontal corridor at local y 30..39
    west_grid, east_grid = _core.detect_gateways(sg, (-2, -1)), _core.detect_gateways(sg, (-1, -1))
    assert [(g.edge, g.first, g.last) for g in west_grid] == [(_core.Edge.EAST, 30, 39)]
    assert [(g.edge, g.first, g.last) for g in east_grid] == [(_core.Edge.WEST, 30, 39)]
    assert west_grid[0].center == pytest.approx((-N * CELL, (-N + 35) * CELL))


# --------------------------------------------------------------------------- local planner


def open_patch(w: int = 40, h: int = 30) -> np.ndarray:
    return np.full((h, w), FREE, dtype=np.float32)


def test_path_runs_from_start_to_goal_with_costs_growing_along_it() -> None:
    patch = open_patch()
    patch[5:25, 20] = OCC  # a wall to walk around
    origin = (-10, 4)
    pl = _core.LocalPlanner(patch, origin, CELL)
    start, goal = (-5, 19), (25, 19)
    pl.search(start)
    path = pl.path(goal)
    assert path.dtype == np.int64 and path.shape[1] == 2
    assert tuple(path[0]) == start and tuple(path[-1]) == goal
    assert np.all(np.abs(np.diff(path, axis=0)).max(axis=1) == 1)
    costs = pl.costs()
    along = costs[path[:, 1] - origin[1], path[:, 0] - origin[0]]
    assert along[0] == 0.0
    assert np.all(np.diff(along) > 0.0)
    assert along[-1] == pytest.approx(pl.cost(goal))
    assert pl.path_cost(path) == pytest.approx(pl.cost(goal))


def test_cost_grows_with_distance_on_an_open_map() -> None:
    pl = _core.LocalPlanner(open_patch(60, 20), (0, 0), CELL, _core.PlannerParams(w_obstacle=0.0))
    pl.search((5, 10))
    c = [pl.cost((x, 10)) for x in range(6, 55)]
    assert np.all(np.diff(c) > 0)
    assert c[0] == pytest.approx(CELL)  # one straight step, no penalties on an open map


def test_astar_matches_dijkstra_cost() -> None:
    rng = np.random.default_rng(8)
    patch = open_patch(50, 50)
    patch[rng.random(patch.shape) < 0.02] = OCC
    pl = _core.LocalPlanner(patch, (100, -20), CELL, grid_rect=(3, 3, 44, 44))
    start = (125, 5)
    pl.search(start)
    reached = 0
    for _ in range(20):
        goal = (100 + int(rng.integers(50)), -20 + int(rng.integers(50)))
        cost, path = pl.plan_astar(start, goal)
        if math.isinf(pl.cost(goal)):
            assert math.isinf(cost) and path.shape == (0, 2)
            continue
        assert cost == pytest.approx(pl.cost(goal), abs=1e-9)
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        assert pl.path_cost(path) == pytest.approx(cost, abs=1e-9)
        reached += 1
    assert reached > 10


def test_unreachable_goal_has_infinite_cost_and_empty_path() -> None:
    patch = open_patch()
    patch[:, 20] = OCC  # a full wall
    pl = _core.LocalPlanner(patch, (0, 0), CELL)
    pl.search((5, 5))
    assert math.isinf(pl.cost((30, 5)))
    assert pl.path((30, 5)).shape == (0, 2)


def test_traversable_cells_keep_the_robot_radius_from_obstacles() -> None:
    patch = open_patch()
    patch[15, 10] = OCC
    pl = _core.LocalPlanner(patch, (0, 0), CELL, _core.PlannerParams(robot_radius=0.25))
    clr, trav = pl.clearance, pl.traversable
    assert clr[15, 10] == 0.0
    assert np.all(trav[clr <= 0.25] == 0)
    assert np.all(trav[clr > 0.25] == 1)
    assert not clr.flags.writeable


def test_planner_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="robot_radius"):
        _core.PlannerParams(robot_radius=-1.0)
    with pytest.raises(ValueError, match="grid_rect"):
        _core.LocalPlanner(open_patch(), (0, 0), CELL, grid_rect=(0, 0, 100, 5))
    pl = _core.LocalPlanner(open_patch(), (0, 0), CELL)
    with pytest.raises(ValueError, match="start"):
        pl.search((-1, 0))
    with pytest.raises(RuntimeError):
        pl.cost((1, 1))


def test_plan_in_supergrid_equals_a_planner_on_the_grid_patch() -> None:
    sg = _core.SuperGrid(N, CELL)
    a = grid(sg, (0, 0))
    a[:, :] = FREE
    a[20, 5:40] = OCC
    start, goals = (10, 10), [(10, 40), (45, 45), (30, 5)]
    results = _core.plan_in_supergrid(sg, (0, 0), 5, start, goals)
    patch, origin = sg.grid_patch((0, 0), 5)
    pl = _core.LocalPlanner(patch, origin, CELL, grid_rect=(5, 5, N, N))
    pl.search(start)
    assert len(results) == len(goals)
    for (cost, path), goal in zip(results, goals):
        assert cost == pytest.approx(pl.cost(goal))
        np.testing.assert_array_equal(path, pl.path(goal))
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
