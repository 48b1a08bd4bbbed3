"""The one hierarchical planner: the explorer's leg is the planner's next leg, and whole plans
with the explorer's weights follow a shortest route of the map graph and are legal paths."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from test_explorer_decisions import build_ring, centre  # the ring of grids, shared

from hybridmap import hierarchy as H
from hybridmap.config import ExplorationConfig
from hybridmap.exploration import State
from hybridmap.exploration.machine import Moves
from hybridmap.mapping import HybridMap
from hybridmap.planning import HierarchicalPlanner
from hybridmap.world import World

CFG = ExplorationConfig()
N = CFG.map.grid_cells
CS = CFG.map.cell_size


class OffsetPlanner:
    """Every cell reachable; the best cell near a goal is one cell east of it (so the leg's cell
    shows where the snap went), a path is the start cell then that cell."""

    def best_near(self, cell, radius_cells, region=None):  # type: ignore[no-untyped-def]
        return 1.0, (int(cell[0]) + 1, int(cell[1]))

    def path_world(self, goal):  # type: ignore[no-untyped-def]
        return (np.array([[3, 3], goal], dtype=np.float64) + 0.5) * CS


@pytest.fixture
def ring():  # type: ignore[no-untyped-def]
    """Four grids in a ring (0,0) -E- (1,0) -N- (1,1) -W- (0,1) -S- (0,0); the robot in (0,0)."""
    return build_ring()


@pytest.mark.parametrize("failed", [(), ((0, 0), "E")])
@pytest.mark.parametrize("target", [((1, 0), "E"), ((1, 1), "W"), ((0, 1), "S")])
def test_the_explorers_leg_is_the_planners_next_leg(ring, target, failed) -> None:  # type: ignore[no-untyped-def]
    hmap, ex, area, on = ring
    if failed:
        ex.crossing_failed(on[failed])
    leg = HierarchicalPlanner(hmap).next_leg(
        area,
        on[target],
        (0, 0),
        OffsetPlanner(),
        failed=set(ex.failed_crossings),
        cut=ex.cut_crossing,
        retries=ex.tuning.crossing_retries,
        overshoot=CFG.crossing_overshoot,
        snap_cells=ex.tuning.gateway_snap_cells,
    )
    assert ex.go_towards(Moves(State.GLOBAL_EXPLORATION), on[target], (*centre((0, 0)), 0.0),
                         OffsetPlanner())  # fmt: skip
    assert leg.status == "ok" and ex.goal is not None
    assert ex.goal.node == leg.gateway and ex.goal.target == on[target]
    assert leg.path is not None and leg.cell is not None
    assert np.array_equal(ex.goal.path, leg.path)
    assert leg.gateway in ((on[(0, 0), "N"],) if failed else (on[(0, 0), "E"], on[(0, 0), "N"]))
    # the leg ends one cell east of the cell overshoot metres across the gateway
    g0 = ex.topo.gateway_cell(leg.gateway, CFG.crossing_overshoot)
    assert leg.cell == (g0[0] + 1, g0[1])


def test_with_every_crossing_failed_the_planner_offers_no_leg(ring) -> None:  # type: ignore[no-untyped-def]
    hmap, ex, area, on = ring
    for edge in "EN":
        ex.crossing_failed(on[(0, 0), edge])
    leg = HierarchicalPlanner(hmap).next_leg(
        area,
        on[(1, 0), "E"],
        (0, 0),
        OffsetPlanner(),
        failed=ex.failed_crossings,
        cut=ex.cut_crossing,
    )
    assert leg.status == "no-route" and leg.path is None


@pytest.fixture(scope="module")
def known() -> tuple[HybridMap, H.GlobalGridPlanner, list]:  # type: ignore[type-arg]
    hmap = H.ground_truth_map(H.tile_world(World.builtin("office"), 2, 1))
    gp = H.GlobalGridPlanner(hmap)
    pairs = H.sample_queries(gp, 6, seed=3, min_distance=15.0, grid_cells=N)
    return hmap, gp, pairs


def test_plans_with_the_explorers_weights_are_legal_paths_on_the_dense_map(known) -> None:  # type: ignore[no-untyped-def]
    hmap, gp, pairs = known
    hp = HierarchicalPlanner(hmap)  # the explorer's defaults
    assert hp.weights == "euclidean"
    trav = gp.traversable_mask()
    for s, t in pairs:
        plan = hp.plan_cells(s, t)
        assert plan is not None
        cells = plan.cells
        assert tuple(cells[0]) == s and tuple(cells[-1]) == t
        assert (np.abs(np.diff(cells, axis=0)).max(axis=1) == 1).all()
        assert trav[cells[:, 1] - gp.origin[1], cells[:, 0] - gp.origin[0]].all()
        assert math.isfinite(gp.path_cost(cells))


def test_the_route_is_a_shortest_path_of_the_map_graph(known) -> None:  # type: ignore[no-untyped-def]
    """With the explorer's weights, the route's gateways lie in order on a shortest path of the
    map graph from a start to a goal node linked to the same gateways by straight lines: the
    shortest hops between consecutive gateways add up to the shortest path."""
    hmap, gp, pairs = known
    hp = HierarchicalPlanner(hmap)
    ix = hp.index
    for s, t in pairs:
        ends = hp._endpoints(s, t, {})
        plan = hp.plan_cells(s, t)
        assert plan is not None and plan.gateways
        G = hmap.graph.graph.copy()
        G.add_weighted_edges_from(("start", ix.ids[i], w) for i, w in ends.start_edges)
        G.add_weighted_edges_from((ix.ids[i], "goal", w) for i, w in ends.goal_edges.items())
        best = nx.dijkstra_path_length(G, "start", "goal", weight="weight")
        stops = ["start", *plan.gateways, "goal"]
        hops = sum(
            nx.dijkstra_path_length(G, a, b, weight="weight") for a, b in zip(stops, stops[1:])
        )
        assert hops == pytest.approx(best, rel=1e-9)


def test_keeping_patch_planners_across_plans_changes_no_plan(known) -> None:  # type: ignore[no-untyped-def]
    hmap, gp, pairs = known
    kept, fresh = HierarchicalPlanner(hmap), HierarchicalPlanner(hmap, keep_patches=False)
    for s, t in pairs + [(t, s) for s, t in pairs]:
        a, b = kept.plan_cells(s, t), fresh.plan_cells(s, t)
        assert a is not None and b is not None
        assert np.array_equal(a.cells, b.cells) and a.gateways == b.gateways
