"""Decisions of the hybrid explorer over a hand-built graph (no simulation): the global path
avoids a gateway whose crossing point did not take the robot across."""

from __future__ import annotations

import time

import numpy as np
import pytest

from hybridmap.config import ExplorationConfig
from hybridmap.exploration import HybridExplorer, State
from hybridmap.exploration.machine import Moves
from hybridmap.mapping import HybridMap
from hybridmap.topology import GatewayInfo

CFG = ExplorationConfig()
N = CFG.map.grid_cells
CS = CFG.map.cell_size


def gw(key: tuple[int, int], edge: str, first: int, last: int) -> GatewayInfo:
    """A gateway as the detector reports it: its centre on the edge line of grid `key`."""
    ix, iy = key
    along = (first + last + 1) / 2.0
    if edge in ("N", "S"):
        xy = ((ix * N + along) * CS, (iy + (1 if edge == "N" else 0)) * N * CS)
    else:
        xy = ((ix + (1 if edge == "E" else 0)) * N * CS, (iy * N + along) * CS)
    return GatewayInfo(key, edge, first, last, xy, (last - first + 1) * CS)


def centre(key: tuple[int, int]) -> tuple[float, float]:
    return ((key[0] + 0.5) * N * CS, (key[1] + 0.5) * N * CS)


class StubPlanner:
    """Every cell reachable at cost 1; a path is the goal cell alone."""

    def best_near(self, cell, radius_cells, region=None):
        return 1.0, (int(cell[0]), int(cell[1]))

    def path_world(self, goal):
        return (np.array([goal], dtype=np.float64) + 0.5) * CS


def build_ring() -> tuple[HybridMap, HybridExplorer, str, dict[tuple[tuple[int, int], str], str]]:
    """Four grids in a ring: (0,0) -E- (1,0) -N- (1,1) -W- (0,1) -S- (0,0), each entered once;
    the explorer's robot is in (0,0). Returns (map, explorer, current area, gateway by (grid,
    edge))."""
    hmap = HybridMap(CFG.map, CFG.laser)
    tm = hmap.graph
    a, b, c, d = (0, 0), (1, 0), (1, 1), (0, 1)
    tm.update_gateways(b, [gw(b, "W", 20, 28), gw(b, "N", 20, 28), gw(b, "E", 20, 28)])
    tm.update_gateways(c, [gw(c, "S", 20, 28), gw(c, "W", 20, 28)])
    tm.update_gateways(d, [gw(d, "E", 20, 28), gw(d, "S", 20, 28)])
    tm.update_gateways(a, [gw(a, "E", 20, 28), gw(a, "N", 20, 28)])
    on = {
        (k, e): next(g for g in tm.gateways_in(k) if tm.graph.nodes[g]["edge"] == e)
        for k, edges in ((a, "EN"), (b, "WNE"), (c, "SW"), (d, "ES"))
        for e in edges
    }
    tm.enter_grid(b, centre(b), None, [on[b, "W"], on[b, "N"], on[b, "E"]])
    tm.enter_grid(c, centre(c), None, [on[c, "S"], on[c, "W"]])
    tm.enter_grid(d, centre(d), None, [on[d, "E"], on[d, "S"]])
    area = tm.enter_grid(a, centre(a), None, [on[a, "E"], on[a, "N"]])
    ex = HybridExplorer(hmap, CFG, time.thread_time)
    ex.key = a
    return hmap, ex, area, on


@pytest.fixture
def ring():
    """The ring of build_ring; the target is the unexplored east gateway of (1,0). The short
    way is through (0,0)'s east gateway, the long way round through its north gateway."""
    hmap, ex, area, on = build_ring()
    return ex, hmap.graph, area, on, (*centre((0, 0)), 0.0)


def test_the_short_way_crosses_the_east_gateway(ring):
    ex, tm, area, on, pose = ring
    target = on[(1, 0), "E"]
    assert ex.go_towards(Moves(State.GLOBAL_EXPLORATION), target, pose, StubPlanner())
    assert ex.goal is not None and ex.goal.node == on[(0, 0), "E"]
    assert ex.goal.target == target


def test_a_failed_crossing_leaves_the_paths_and_the_long_way_is_taken(ring):
    ex, tm, area, on, pose = ring
    east, north = on[(0, 0), "E"], on[(0, 0), "N"]
    ex.crossing_failed(east)
    assert not tm.graph.has_edge(area, east)
    assert ex.go_towards(Moves(State.GLOBAL_EXPLORATION), on[(1, 0), "E"], pose, StubPlanner())
    assert ex.goal is not None and ex.goal.node == north


def test_a_failed_crossing_linked_again_by_a_re_evaluation_is_cut_again(ring):
    ex, tm, area, on, pose = ring
    east, north = on[(0, 0), "E"], on[(0, 0), "N"]
    ex.crossing_failed(east)
    tm.set_reachability(area, {east: True})  # what a later re-evaluation may do
    assert ex.go_towards(Moves(State.GLOBAL_EXPLORATION), on[(1, 0), "E"], pose, StubPlanner())
    assert ex.goal is not None and ex.goal.node == north
    assert not tm.graph.has_edge(area, east)


def test_with_both_crossings_failed_there_is_no_way(ring):
    ex, tm, area, on, pose = ring
    ex.crossing_failed(on[(0, 0), "E"])
    ex.crossing_failed(on[(0, 0), "N"])
    assert not ex.go_towards(Moves(State.GLOBAL_EXPLORATION), on[(1, 0), "E"], pose, StubPlanner())
    assert ex.goal is None


def test_the_global_tour_is_offered_the_candidates_nearest_along_the_graph(ring):
    """With a bound of k, the candidates are the k nearest to the current area along the graph
    (one Dijkstra stopped there); with a bound above their number, all of them, as the whole
    scan gives."""
    ex, g, area, on, _ = ring
    ex.horizon = 0  # no local horizon: every grid of the ring may hold a candidate
    dist = g.distances_from(area)
    others = sorted((a for a in g.areas_with_frontiers() if a != area), key=lambda a: dist[a])
    assert len(others) == 3 and dist[others[1]] < dist[others[2]]
    for k in (1, 2):
        if dist[others[k - 1]] == dist[others[k]]:
            continue  # a tie at the bound: either may be offered
        gws, areas = ex.nearest_candidates(area, set(), {}, k)
        assert not gws and [a for a, _ in areas] == g.in_id_order(others[:k])
        assert all(d == pytest.approx(dist[a]) for a, d in areas)
    gws, areas = ex.nearest_candidates(area, set(), {}, 10)
    assert [a for a, _ in areas] == g.in_id_order(others)
