"""Hierarchical planning (graph, then the local grids along it) against the global-grid optimum,
on a fully known map of two office tiles joined by doors."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from hybridmap import hierarchy as H
from hybridmap.config import MapConfig
from hybridmap.topology import TopologicalMap
from hybridmap.world import World

CELL = MapConfig().cell_size
N = MapConfig().grid_cells
PAIRS = 8

#: The benchmark's cost (zigzag, obstacle and edge terms) and a pure length cost.
SETTINGS = {
    "default": H.default_params(),
    "length": H.default_params(w_turn=0.0, w_obstacle=0.0, w_edge=0.0),
}


@pytest.fixture(scope="module")
def world() -> World:
    return H.tile_world(World.builtin("office"), 2, 1)


@pytest.fixture(scope="module")
def hmap(world: World):  # type: ignore[no-untyped-def]
    return H.ground_truth_map(world)


@pytest.fixture(scope="module")
def setups(hmap):  # type: ignore[no-untyped-def]
    """Per setting: the global planner and the seeded far-apart query pairs."""
    out = {}
    for name, params in SETTINGS.items():
        gp = H.GlobalGridPlanner(hmap, params)
        pairs = H.sample_queries(gp, PAIRS, seed=7, min_distance=15.0, grid_cells=N)
        optima = [gp.plan_cells(s, t) for s, t in pairs]
        out[name] = (gp, pairs, optima)
    return out


def test_tiles_are_joined_by_doors(world: World) -> None:
    base = World.builtin("office")
    assert world.shape == (base.shape[0], 2 * base.shape[1])
    reach = world.reachable_mask((3.0, 3.0), radius=0.3)
    x, y = 45.0, 17.0  # a room of the second tile
    assert reach[int(y / world.res_y), int(x / world.res_x)]


def test_map_cells_are_occupied_iff_an_overlapping_pixel_is() -> None:
    rng = np.random.default_rng(1)
    occ = rng.random((23, 31)) < 0.05
    w = World.from_array(occ, resolution=0.05, origin=(0.013, -0.21))
    cells, (gx0, gy0) = H.map_cells(w, CELL)
    x0, y0 = w.origin
    eps = 1e-9  # boundaries that coincide (0.14 = 0.09 + 0.05) do not overlap
    for r in range(cells.shape[0]):
        for c in range(cells.shape[1]):
            a, b = (gx0 + c) * CELL, (gx0 + c + 1) * CELL
            lo, hi = (gy0 + r) * CELL, (gy0 + r + 1) * CELL
            px = [
                p
                for p in range(occ.shape[1])
                if x0 + p * 0.05 < b - eps and x0 + (p + 1) * 0.05 > a + eps
            ]
            py = [
                q
                for q in range(occ.shape[0])
                if y0 + q * 0.05 < hi - eps and y0 + (q + 1) * 0.05 > lo + eps
            ]
            assert px and py
            assert cells[r, c] == occ[np.ix_(py, px)].any()


def test_ground_truth_topology_is_one_connected_building(hmap) -> None:  # type: ignore[no-untyped-def]
    g = hmap.graph
    linked = [a for a in g.area_nodes() if g.linked_gateways(a)]
    comps = [c for c in nx.connected_components(g.graph) if any(a in c for a in linked)]
    assert len(comps) == 1
    # components never share a gateway, so no area was merged into another
    assert all(len(g.linked_areas(gw)) <= 1 for gw in g.gateway_nodes())
    assert g.event_counts()["merge"] == 0
    assert g.current_area is None


def test_rebuilding_the_topology_of_a_map_reproduces_its_graph(world: World) -> None:
    hmap = H.ground_truth_map(world)
    before = hmap.graph
    hmap.graph = TopologicalMap()  # as if the robot had entered no grid
    hp = H.HierarchicalPlanner(hmap)
    assert hp.plan((3.0, 3.0), (45.0, 17.0)) is None  # no graph, no route
    H.rebuild_topology(hmap)
    assert hmap.graph.same_as(before)
    assert H.HierarchicalPlanner(hmap).plan((3.0, 3.0), (45.0, 17.0)) is not None


@pytest.mark.parametrize("setting", sorted(SETTINGS))
@pytest.mark.parametrize(
    ("local", "weights"), [("dijkstra", "euclidean"), ("dijkstra", "local"), ("astar", "euclidean")]
)
def test_hierarchical_paths_are_legal_and_never_beat_the_global_optimum(
    hmap, setups, setting: str, local: str, weights: str
) -> None:  # type: ignore[no-untyped-def]
    gp, pairs, optima = setups[setting]
    hp = H.HierarchicalPlanner(hmap, SETTINGS[setting], local=local, weights=weights)
    trav = gp.traversable_mask()
    for (s, t), (opt_path, opt_cost) in zip(pairs, optima):
        assert len(opt_path) > 0 and math.isfinite(opt_cost)
        plan = hp.plan_cells(s, t)
        assert plan is not None, f"no hierarchical plan {s} -> {t}"
        cells = plan.cells
        assert tuple(cells[0]) == s and tuple(cells[-1]) == t
        steps = np.abs(np.diff(cells, axis=0))
        assert (steps.max(axis=1) == 1).all()
        assert trav[cells[:, 1] - gp.origin[1], cells[:, 0] - gp.origin[0]].all()
        cost = gp.path_cost(cells)  # inf if a step cuts a corner or enters a blocked cell
        assert math.isfinite(cost)
        assert cost >= opt_cost - 1e-9 * opt_cost
        length = H.path_length_m(cells, CELL)
        assert plan.length_m == pytest.approx(length)
        if setting == "length":  # the optimum is the shortest path
            assert length >= H.path_length_m(opt_path, CELL) - 1e-9
        assert len(plan.grids) >= 2 and plan.searches >= 2
        assert set(plan.timings) == {"graph", "local", "total"}


def test_plan_inside_one_grid_and_from_a_point_to_itself(hmap, setups) -> None:  # type: ignore[no-untyped-def]
    gp, pairs, _ = setups["default"]
    hp = H.HierarchicalPlanner(hmap)
    s = pairs[0][0]
    same = hp.plan_cells(s, s)
    assert same is not None and same.cells.tolist() == [list(s)] and same.length_m == 0.0
    # a goal a few cells away in the same grid: one search, no gateway
    trav = gp.traversable_mask()
    key = hp.key_of_cell(s)
    near = None
    for dx in range(-6, 7):
        for dy in range(-6, 7):
            c = (s[0] + dx, s[1] + dy)
            inside = hp.key_of_cell(c) == key
            if inside and (dx, dy) != (0, 0) and trav[c[1] - gp.origin[1], c[0] - gp.origin[0]]:
                near = c
    assert near is not None
    plan = hp.plan_cells(s, near)
    assert plan is not None and plan.gateways == [] and plan.grids == [key]
    assert tuple(plan.cells[0]) == s and tuple(plan.cells[-1]) == near


def test_blocked_start_has_no_plan(hmap, setups) -> None:  # type: ignore[no-untyped-def]
    gp, pairs, _ = setups["default"]
    hp = H.HierarchicalPlanner(hmap)
    wall = (0, 0)  # the corner of the outer wall
    assert hp.plan_cells(wall, pairs[0][1]) is None
    assert hp.plan_cells(pairs[0][0], wall) is None


def test_plan_takes_world_points(hmap) -> None:  # type: ignore[no-untyped-def]
    hp = H.HierarchicalPlanner(hmap)
    plan = hp.plan((3.0, 3.0), (45.0, 17.0))
    assert plan is not None
    assert tuple(plan.cells[0]) == (int(3.0 / CELL), int(3.0 / CELL))
    assert tuple(plan.cells[-1]) == (int(45.0 / CELL), int(17.0 / CELL))
    assert plan.length_m > math.hypot(42.0, 14.0)


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"local": "bfs"}, "local"), ({"weights": "manhattan"}, "weights"), ({"halo": 0}, "halo")],
)
def test_bad_planner_arguments_are_named(hmap, kwargs, word: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=word):
        H.HierarchicalPlanner(hmap, **kwargs)


def test_bad_tiling_is_named() -> None:
    with pytest.raises(ValueError, match="nx"):
        H.tile_world(World.builtin("office"), 0, 1)
