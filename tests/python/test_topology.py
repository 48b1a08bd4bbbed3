"""Tests of the topological layer (paper §II-C, Figs. 2 and 7) with synthetic gateways."""

from __future__ import annotations

import enum
import itertools
import json
import os
import random
from dataclasses import dataclass

import networkx as nx
import pytest

from hybridmap.topology import (
    GatewayInfo,
    TopologicalMap,
    as_gateway_info,
    edge_letter,
    neighbour_key,
    opposite_edge,
)

N = 49  # cells per grid side
CS = 0.07  # cell size, metres
AG = "area-gateway"
P = "passage"


def gw(key, edge, first, last) -> GatewayInfo:
    """A gateway with the geometry the C++ detector would report (centre on the edge line)."""
    ix, iy = key
    along = (first + last + 1) / 2.0
    if edge in ("N", "S"):
        x = (ix * N + along) * CS
        y = (iy + (1 if edge == "N" else 0)) * N * CS
    else:
        x = (ix + (1 if edge == "E" else 0)) * N * CS
        y = (iy * N + along) * CS
    return GatewayInfo(key, edge, first, last, (x, y), (last - first + 1) * CS)


def grid_point(key, fx=0.5, fy=0.5):
    """World point at fraction (fx, fy) of grid ``key``."""
    return ((key[0] + fx) * N * CS, (key[1] + fy) * N * CS)


def edge_set(tm: TopologicalMap):
    return {(min(u, v), max(u, v), d["kind"]) for u, v, d in tm.graph.edges(data=True)}


def e(u, v, kind=AG):
    return (min(u, v), max(u, v), kind)


def gateway_on(tm: TopologicalMap, key, edge):
    nodes = [g for g in tm.gateways_in(key) if tm.graph.nodes[g]["edge"] == edge]
    assert len(nodes) == 1
    return nodes[0]


# ---------------------------------------------------------------------------- Fig. 2 scenario


def replay_fig2(one_call_merge: bool):
    """Replays Fig. 2 and returns the map plus the node ids and the per-step snapshots."""
    tm = TopologicalMap()
    k11, k12, k21 = (1, 1), (1, 2), (2, 1)
    snaps = {}
    # (a) The robot enters (1,1) through its south gateway; of the rest only the north gateway is
    # detected (the grid is mostly unexplored) and it is reachable.
    tm.update_gateways(k11, [gw(k11, "S", 20, 28), gw(k11, "N", 10, 18)])
    south, north = gateway_on(tm, k11, "S"), gateway_on(tm, k11, "N")
    a1 = tm.enter_grid(
        k11, grid_point(k11, 0.5, 0.1), entrance_gateway=south, reachable_gateways=[north]
    )
    snaps["a"] = (set(tm.graph.nodes), edge_set(tm), tm.current_area)
    # (b) It exits north unintentionally; both grids are re-detected.
    assert tm.update_gateways(k11, [gw(k11, "S", 20, 28), gw(k11, "N", 10, 18)]) == {
        "added": [], "updated": [], "deleted": []
    }  # fmt: skip
    res = tm.update_gateways(k12, [gw(k12, "S", 10, 18)])
    (g12s,) = res["added"]
    a2 = tm.enter_grid(
        k12, grid_point(k12, 0.3, 0.1), entrance_gateway=north, reachable_gateways=[]
    )
    snaps["b"] = (set(tm.graph.nodes), edge_set(tm), tm.current_area)
    # (c) Later it comes back into (1,1) through its east gateway (from (2,1)).
    (g21w,) = tm.update_gateways(k21, [gw(k21, "W", 30, 40)])["added"]
    (east,) = tm.update_gateways(
        k11, [gw(k11, "S", 20, 28), gw(k11, "N", 10, 18), gw(k11, "E", 30, 40)]
    )["added"]
    if one_call_merge:
        a3 = tm.enter_grid(
            k11, grid_point(k11, 0.9, 0.7), entrance_gateway=east, reachable_gateways=[north]
        )
    else:
        a3 = tm.enter_grid(
            k11, grid_point(k11, 0.9, 0.7), entrance_gateway=east, reachable_gateways=[]
        )
        snaps["c"] = (set(tm.graph.nodes), edge_set(tm), tm.current_area)
        # (d) Paths to the other gateways are searched: the north gateway is reachable and already
        # belongs to the first area node of this grid, so the two area nodes merge.
        assert tm.set_reachability(a3, {north: True}) == a3
    snaps["d"] = (set(tm.graph.nodes), edge_set(tm), tm.current_area)
    ids = dict(a1=a1, a2=a2, a3=a3, south=south, north=north, east=east, g12s=g12s, g21w=g21w)
    return tm, ids, snaps


def test_fig2_each_step_has_exactly_the_papers_nodes_and_edges():
    tm, i, snaps = replay_fig2(one_call_merge=False)
    a1, a2, a3 = i["a1"], i["a2"], i["a3"]
    south, north, east, g12s, g21w = i["south"], i["north"], i["east"], i["g12s"], i["g21w"]

    assert snaps["a"] == ({a1, south, north}, {e(a1, south), e(a1, north)}, a1)
    assert snaps["b"] == (
        {a1, a2, south, north, g12s},
        {e(a1, south), e(a1, north), e(north, g12s, P), e(a2, g12s)},
        a2,
    )
    assert snaps["c"] == (
        {a1, a2, a3, south, north, east, g12s, g21w},
        {e(a1, south), e(a1, north), e(north, g12s, P), e(a2, g12s), e(east, g21w, P), e(a3, east)},
        a3,
    )
    assert snaps["d"] == (
        {a2, a3, south, north, east, g12s, g21w},
        {e(a3, south), e(a3, north), e(a3, east), e(north, g12s, P), e(a2, g12s), e(east, g21w, P)},
        a3,
    )
    assert tm.areas_in((1, 1)) == [a3]
    assert [ev for ev in tm.log if ev["event"] == "merge"] == [
        {"event": "merge", "survivor": a3, "absorbed": a1, "grid": (1, 1)}
    ]
    assert [n for n in tm.area_nodes() if tm.graph.nodes[n]["current"]] == [a3]
    assert tm.unexplored_gateways() == [south]


def test_fig2_merge_in_enter_grid_gives_the_same_graph_as_merge_by_later_reachability():
    stepwise, _, _ = replay_fig2(one_call_merge=False)
    one_call, _, _ = replay_fig2(one_call_merge=True)
    assert stepwise.same_as(one_call)


def test_merged_area_weights_are_distances_from_the_surviving_node():
    tm, i, _ = replay_fig2(one_call_merge=False)
    for gwn in (i["south"], i["north"], i["east"]):
        (ax, ay), (gx, gy) = tm.position(i["a3"]), tm.position(gwn)
        assert tm.graph.edges[i["a3"], gwn]["weight"] == pytest.approx(
            ((ax - gx) ** 2 + (ay - gy) ** 2) ** 0.5
        )
    assert tm.graph.edges[i["north"], i["g12s"]]["weight"] == pytest.approx(0.0, abs=1e-12)


def test_merge_ors_the_frontier_flags():
    tm = TopologicalMap()
    k = (0, 0)
    tm.update_gateways(k, [gw(k, "N", 5, 15), gw(k, "E", 5, 15)])
    n, ea = gateway_on(tm, k, "N"), gateway_on(tm, k, "E")
    a1 = tm.enter_grid(k, grid_point(k), None, [n])
    tm.set_frontiers(a1, True)
    a2 = tm.enter_grid(k, grid_point(k, 0.9, 0.5), ea, [])
    tm.set_frontiers(a2, False)
    tm.set_reachability(a2, {n: True})
    assert tm.areas_in(k) == [a2]
    assert tm.graph.nodes[a2]["has_frontiers"] is True
    assert tm.areas_with_frontiers() == [a2]


# ---------------------------------------------------------------------------- Fig. 7: split grid


def test_grid_split_by_a_wall_keeps_two_area_nodes():
    tm = TopologicalMap()
    k = (1, 1)
    tm.update_gateways(
        k, [gw(k, "W", 10, 20), gw(k, "N", 30, 40), gw(k, "S", 5, 15), gw(k, "E", 25, 35)]
    )
    w, n, s, ea = (gateway_on(tm, k, d) for d in "WNSE")
    # First entrance from the west: the north gateway is on this side of the wall.
    a1 = tm.enter_grid(k, grid_point(k, 0.05, 0.3), entrance_gateway=w, reachable_gateways=[n])
    tm.set_reachability(a1, {s: False, ea: False})
    # Second entrance from the south: the east gateway is reachable, west and north are not.
    a2 = tm.enter_grid(k, grid_point(k, 0.2, 0.05), entrance_gateway=s, reachable_gateways=[ea])
    tm.set_reachability(a2, {w: False, n: False})
    assert tm.areas_in(k) == [a1, a2]
    assert edge_set(tm) == {e(a1, w), e(a1, n), e(a2, s), e(a2, ea)}
    assert tm.event_counts()["merge"] == 0
    assert tm.current_area == a2
    assert tm.graph.nodes[a1]["current"] is False


def test_reentering_through_a_known_gateway_continues_its_area():
    tm = TopologicalMap()
    k = (0, 0)
    tm.update_gateways(k, [gw(k, "W", 10, 20), gw(k, "N", 30, 40)])
    w, n = gateway_on(tm, k, "W"), gateway_on(tm, k, "N")
    a1 = tm.enter_grid(k, grid_point(k, 0.05, 0.3), w, [n])
    a2 = tm.enter_grid(k, grid_point(k, 0.05, 0.35), w, [])
    assert tm.areas_in(k) == [a2] and a2 != a1
    assert edge_set(tm) == {e(a2, w), e(a2, n)}


# ---------------------------------------------------------------------------- re-detection


def test_redetection_extends_a_gateway_keeping_its_node_id():
    tm = TopologicalMap()
    k = (0, 0)
    (g,) = tm.update_gateways(k, [gw(k, "N", 10, 17)])["added"]
    res = tm.update_gateways(k, [gw(k, "N", 8, 20)])
    assert res == {"added": [], "updated": [g], "deleted": []}
    d = tm.graph.nodes[g]
    assert (d["first"], d["last"]) == (8, 20)
    assert d["width"] == pytest.approx(13 * CS)
    assert (d["x"], d["y"]) == pytest.approx(gw(k, "N", 8, 20).center)
    assert tm.log[-1]["event"] == "gateway_extended"


def test_redetection_updates_a_shifted_gateway_and_its_edge_weights():
    tm = TopologicalMap()
    k = (0, 0)
    (g,) = tm.update_gateways(k, [gw(k, "E", 10, 17)])["added"]
    a = tm.enter_grid(k, grid_point(k, 0.2, 0.2), None, [g])
    res = tm.update_gateways(k, [gw(k, "E", 20, 27)])  # gap of 2 cells <= tolerance 3
    assert res == {"added": [], "updated": [g], "deleted": []}
    assert tm.log[-1]["event"] == "gateway_updated"
    assert tm.graph.edges[a, g]["weight"] == pytest.approx(tm._distance(a, g))
    (gx, gy), (ax, ay) = gw(k, "E", 20, 27).center, grid_point(k, 0.2, 0.2)
    assert tm.graph.edges[a, g]["weight"] == pytest.approx(((gx - ax) ** 2 + (gy - ay) ** 2) ** 0.5)


def test_redetection_beyond_tolerance_replaces_the_node():
    tm = TopologicalMap()
    k = (0, 0)
    (g,) = tm.update_gateways(k, [gw(k, "E", 10, 17)])["added"]
    res = tm.update_gateways(k, [gw(k, "E", 22, 29)])  # gap of 4 cells > 3
    assert res["deleted"] == [g] and len(res["added"]) == 1 and res["updated"] == []
    assert g not in tm.graph


def test_redetection_deletes_vanished_gateways_with_their_edges():
    tm = TopologicalMap()
    k, up = (0, 0), (0, 1)
    tm.update_gateways(up, [gw(up, "S", 10, 20)])
    (g, h) = tm.update_gateways(k, [gw(k, "N", 10, 20), gw(k, "W", 3, 12)])["added"]
    a = tm.enter_grid(k, grid_point(k), None, [g, h])
    assert tm.graph.degree[g] == 2  # its area and its passage
    res = tm.update_gateways(k, [gw(k, "W", 3, 12)])
    assert res == {"added": [], "updated": [], "deleted": [g]}
    assert g not in tm.graph
    assert edge_set(tm) == {e(a, h)}
    assert tm.unexplored_gateways() == [gateway_on(tm, up, "S"), h]


def test_same_edge_only_matches_on_redetection():
    tm = TopologicalMap()
    k = (0, 0)
    (g,) = tm.update_gateways(k, [gw(k, "N", 10, 20)])["added"]
    res = tm.update_gateways(k, [gw(k, "S", 10, 20)])
    assert res["deleted"] == [g] and len(res["added"]) == 1


def test_two_detections_over_one_node_the_node_keeps_the_better_overlap():
    tm = TopologicalMap()
    k = (0, 0)
    (g,) = tm.update_gateways(k, [gw(k, "N", 10, 30)])["added"]
    res = tm.update_gateways(k, [gw(k, "N", 8, 15), gw(k, "N", 22, 34)])  # overlaps 6 and 9
    assert res["updated"] == [g] and res["deleted"] == [] and len(res["added"]) == 1
    assert (tm.graph.nodes[g]["first"], tm.graph.nodes[g]["last"]) == (22, 34)
    (new,) = res["added"]
    assert (tm.graph.nodes[new]["first"], tm.graph.nodes[new]["last"]) == (8, 15)


def test_two_gateways_grown_into_one_merge_their_area_links():
    tm = TopologicalMap()
    k = (0, 0)
    g1, g2 = tm.update_gateways(k, [gw(k, "N", 10, 17), gw(k, "N", 22, 29)])["added"]
    a1 = tm.enter_grid(k, grid_point(k, 0.2, 0.9), None, [g1])
    res = tm.update_gateways(k, [gw(k, "N", 10, 29)])
    assert res == {"added": [], "updated": [g1], "deleted": [g2]}
    a2 = tm.enter_grid(k, grid_point(k, 0.8, 0.9), None, [])
    tm.set_reachability(a2, {g1: True})
    assert tm.areas_in(k) == [a2]
    assert edge_set(tm) == {e(a2, g1)}
    assert tm.event_counts()["gateway_absorbed"] == 1
    assert a1 not in tm.graph


def test_gateway_of_another_grid_is_rejected():
    tm = TopologicalMap()
    with pytest.raises(ValueError, match="gateway key"):
        tm.update_gateways((0, 0), [gw((0, 1), "N", 1, 9)])


# ---------------------------------------------------------------------------- reachability


def test_unreachable_gateway_loses_its_previous_link():
    tm = TopologicalMap()
    k = (0, 0)
    n, ea = tm.update_gateways(k, [gw(k, "N", 5, 15), gw(k, "E", 5, 15)])["added"]
    a = tm.enter_grid(k, grid_point(k), None, [n, ea])
    assert edge_set(tm) == {e(a, n), e(a, ea)}
    tm.set_reachability(a, {ea: False})
    assert edge_set(tm) == {e(a, n)}
    assert tm.log[-1] == {"event": "area_gateway_removed", "area": a, "gateway": ea}
    n_events = len(tm.log)
    tm.set_reachability(a, {ea: False})  # nothing to delete: nothing happens
    assert len(tm.log) == n_events and edge_set(tm) == {e(a, n)}


def test_reachability_is_limited_to_the_areas_grid():
    tm = TopologicalMap()
    (g,) = tm.update_gateways((0, 1), [gw((0, 1), "S", 5, 15)])["added"]
    a = tm.enter_grid((0, 0), grid_point((0, 0)))
    with pytest.raises(ValueError, match="own grid"):
        tm.set_reachability(a, {g: True})
    with pytest.raises(ValueError, match="area node"):
        tm.set_reachability(g, {g: True})


def test_entrance_must_be_in_the_grid_or_its_counterpart():
    tm = TopologicalMap()
    (g,) = tm.update_gateways((0, 1), [gw((0, 1), "S", 5, 15)])["added"]
    with pytest.raises(ValueError, match="entrance_gateway"):
        tm.enter_grid((0, 0), grid_point((0, 0)), entrance_gateway=g)
    with pytest.raises(ValueError, match="reachable gateway"):
        tm.enter_grid((0, 0), grid_point((0, 0)), reachable_gateways=[g])
    assert tm.area_nodes() == [] and tm.current_area is None  # a refused entry changes nothing


# ---------------------------------------------------------------------------- passages


@pytest.mark.parametrize(
    ("theirs", "linked"),
    [((13, 23), True), ((7, 17), True), ((14, 24), False), ((13, 24), False), ((6, 17), False)],
)
def test_passage_needs_first_and_last_within_three_cells(theirs, linked):
    tm = TopologicalMap()
    (a,) = tm.update_gateways((0, 0), [gw((0, 0), "N", 10, 20)])["added"]
    (b,) = tm.update_gateways((0, 1), [gw((0, 1), "S", *theirs)])["added"]
    assert tm.graph.has_edge(a, b) is linked
    assert tm.unexplored_gateways() == ([] if linked else [a, b])


def test_passage_links_only_facing_edges_of_edge_neighbours():
    tm = TopologicalMap()
    tm.update_gateways((0, 0), [gw((0, 0), "N", 10, 20), gw((0, 0), "E", 10, 20)])
    tm.update_gateways((0, 1), [gw((0, 1), "N", 10, 20), gw((0, 1), "E", 10, 20)])
    tm.update_gateways((1, 1), [gw((1, 1), "S", 10, 20), gw((1, 1), "W", 10, 20)])
    assert tm.counts()["passage_edges"] == 1  # (0,1) E <-> (1,1) W only
    assert {tm.grid_of(g) for g in tm.gateway_nodes() if tm.counterpart(g)} == {(0, 1), (1, 1)}


def test_passage_is_removed_when_one_side_changes_and_relinks_when_it_agrees_again():
    tm = TopologicalMap()
    (a,) = tm.update_gateways((2, 3), [gw((2, 3), "W", 10, 20)])["added"]
    (b,) = tm.update_gateways((1, 3), [gw((1, 3), "E", 11, 19)])["added"]
    assert tm.counterpart(a) == b and tm.counterpart(b) == a
    tm.update_gateways((1, 3), [gw((1, 3), "E", 11, 30)])  # the other side saw it wider
    assert tm.counterpart(a) is None and tm.counterpart(b) is None
    tm.update_gateways((2, 3), [gw((2, 3), "W", 10, 31)])
    assert tm.counterpart(a) == b
    assert tm.event_counts() == {
        "gateway_added": 2, "passage_added": 2, "passage_removed": 1, "gateway_extended": 2
    }  # fmt: skip


def test_each_gateway_has_at_most_one_counterpart_the_closest():
    tm = TopologicalMap(match_tolerance=5)
    (a,) = tm.update_gateways((0, 0), [gw((0, 0), "N", 10, 20)])["added"]
    b1, b2 = tm.update_gateways((0, 1), [gw((0, 1), "S", 6, 16), gw((0, 1), "S", 18, 22)])["added"]
    # b1 is off by (4, 4) and b2 by (8, 2): only b1 is within 5 on both ends.
    assert tm.counterpart(a) == b1 and tm.counterpart(b2) is None


def test_neighbour_geometry():
    assert neighbour_key((1, 1), "N") == (1, 2)
    assert neighbour_key((1, 1), "S") == (1, 0)
    assert neighbour_key((1, 1), "E") == (2, 1)
    assert neighbour_key((-1, 0), "W") == (-2, 0)
    assert [opposite_edge(x) for x in "NESW"] == ["S", "W", "N", "E"]


# ---------------------------------------------------------------------------- gateway duck type


class FakeEdge(enum.Enum):
    NORTH = 0
    EAST = 1
    SOUTH = 2
    WEST = 3


@dataclass(frozen=True)
class FakeCoreGateway:
    """Stands for hybridmap._core.Gateway (read-only attributes, edge an enum)."""

    key: tuple
    edge: FakeEdge
    first: int
    last: int
    center: tuple
    width: float


def test_core_like_gateways_convert_to_gateway_info():
    g = FakeCoreGateway((2, -1), FakeEdge.WEST, 3, 11, (6.86, -2.0), 0.63)
    info = as_gateway_info(g)
    assert info == GatewayInfo((2, -1), "W", 3, 11, (6.86, -2.0), 0.63)
    assert info.cells == 9
    tm = TopologicalMap()
    (node,) = tm.update_gateways((2, -1), [g])["added"]
    assert tm.gateway_info(node) == info


def test_edge_names_are_normalised_and_bad_ones_rejected():
    assert [edge_letter(x) for x in ("N", "east", "SOUTH", "Edge.WEST", FakeEdge.NORTH)] == list(
        "NESWN"
    )
    with pytest.raises(ValueError, match="accepted: one of N, E, S, W"):
        edge_letter("up")
    with pytest.raises(ValueError, match="first <= last"):
        GatewayInfo((0, 0), "N", 5, 4, (0.0, 0.0), 0.1)
    with pytest.raises(ValueError, match="match_tolerance"):
        TopologicalMap(match_tolerance=-1)


# ---------------------------------------------------------------------------- global paths


def build_block_world(seed: int, size: int = 3) -> TopologicalMap:
    """A size x size block of grids, each with one area reaching a gateway on every inner edge."""
    rng = random.Random(seed)
    tm = TopologicalMap()
    keys = [(ix, iy) for ix in range(size) for iy in range(size)]
    spans = {}
    for ix, iy in keys:  # a shared span per inner boundary, so both sides match
        if ix + 1 < size:
            f = rng.randint(1, 30)
            spans[((ix, iy), "E")] = spans[((ix + 1, iy), "W")] = (f, f + rng.randint(7, 15))
        if iy + 1 < size:
            f = rng.randint(1, 30)
            spans[((ix, iy), "N")] = spans[((ix, iy + 1), "S")] = (f, f + rng.randint(7, 15))
    for k in keys:
        tm.update_gateways(k, [gw(k, edge, *sp) for (kk, edge), sp in spans.items() if kk == k])
    for k in keys:
        tm.enter_grid(
            k, grid_point(k, rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9)), None, tm.gateways_in(k)
        )
    return tm


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_global_path_is_the_shortest_of_all_simple_paths(seed):
    tm = build_block_world(seed)
    areas = tm.area_nodes()
    assert len(areas) == 9 and tm.counts()["passage_edges"] == 12
    for src, dst in itertools.combinations(areas, 2):
        path = tm.global_path(src, dst)
        assert path[0] == src and path[-1] == dst
        best = min(tm.path_length(p) for p in nx.all_simple_paths(tm.graph, src, dst))
        assert tm.path_length(path) == pytest.approx(best, rel=1e-12)
        dist, paths = tm.shortest_paths_from(src)
        assert dist[dst] == pytest.approx(best, rel=1e-12)


def test_global_path_is_none_between_disconnected_parts():
    tm = TopologicalMap()
    a = tm.enter_grid((0, 0), grid_point((0, 0)))
    b = tm.enter_grid((5, 5), grid_point((5, 5)))
    assert tm.global_path(a, b) is None
    assert tm.global_path(a, a) == [a]
    with pytest.raises(ValueError, match="adjacent"):
        tm.path_length([a, b])


def test_nearest_is_the_straight_line_closest_node():
    tm = build_block_world(4)
    xy = grid_point((2, 1), 0.5, 0.5)
    nodes = tm.gateway_nodes()
    best = tm.nearest(nodes, xy)
    dists = {
        n: ((tm.position(n)[0] - xy[0]) ** 2 + (tm.position(n)[1] - xy[1]) ** 2) for n in nodes
    }
    assert dists[best] == min(dists.values())
    assert tm.nearest([], xy) is None


def test_entrance_for_finds_the_crossed_gateway():
    tm = build_block_world(5)
    g = tm.entrance_for((1, 1), (1, 0), grid_point((1, 1), 0.5, 0.0))
    assert g == gateway_on(tm, (1, 1), "S")
    assert tm.entrance_for((0, 0), (0, -1), grid_point((0, 0), 0.5, 0.0)) is None


def test_counts():
    tm, _, _ = replay_fig2(one_call_merge=False)
    assert tm.counts() == {
        "area_nodes": 2,
        "gateway_nodes": 5,
        "area_gateway_edges": 4,
        "passage_edges": 2,
    }


# ---------------------------------------------------------------------------- persistence


def test_graphml_round_trip_keeps_nodes_edges_attributes_and_types(tmp_path):
    tm, i, _ = replay_fig2(one_call_merge=False)
    tm.set_frontiers(i["a2"], False)
    path = tmp_path / "topology.graphml"
    tm.to_graphml(path)
    assert os.listdir(tmp_path) == ["topology.graphml"]  # no temporary file left behind
    back = TopologicalMap.from_graphml(path)
    assert back.same_as(tm) and tm.same_as(back)
    for n, d in tm.graph.nodes(data=True):
        assert {k: type(v) for k, v in back.graph.nodes[n].items()} == {
            k: type(v) for k, v in d.items()
        }
        assert back.graph.nodes[n] == d
    for u, v, d in tm.graph.edges(data=True):
        assert back.graph.edges[u, v] == d
    assert back.graph.nodes[i["a2"]]["has_frontiers"] is False
    assert back.current_area == tm.current_area
    assert back.areas_in((1, 1)) == tm.areas_in((1, 1))
    # New nodes in the loaded map do not reuse ids.
    (g,) = back.update_gateways((7, 7), [gw((7, 7), "N", 1, 9)])["added"]
    assert g not in tm.graph


def test_same_as_notices_a_changed_attribute(tmp_path):
    tm, i, _ = replay_fig2(one_call_merge=False)
    tm.to_graphml(tmp_path / "t.graphml")
    back = TopologicalMap.from_graphml(tmp_path / "t.graphml")
    back.graph.nodes[i["north"]]["first"] = 11
    assert not back.same_as(tm)
    back.graph.nodes[i["north"]]["first"] = 10.0  # same number, other type
    assert not back.same_as(tm)


def test_dict_round_trip_through_json_keeps_graph_and_log():
    tm, _, _ = replay_fig2(one_call_merge=False)
    back = TopologicalMap.from_dict(json.loads(json.dumps(tm.to_dict())))
    assert back.same_as(tm)
    assert back.log == tm.log
    assert back.current_area == tm.current_area


def test_json_file_round_trip(tmp_path):
    tm = build_block_world(6)
    tm.to_json(tmp_path / "topology.json")
    assert TopologicalMap.from_json(tmp_path / "topology.json").same_as(tm)


def test_an_empty_map_round_trips(tmp_path):
    tm = TopologicalMap(match_tolerance=2)
    tm.to_graphml(tmp_path / "e.graphml")
    back = TopologicalMap.from_graphml(tmp_path / "e.graphml")
    assert back.same_as(tm) and back.match_tolerance == 2 and back.current_area is None


# ---------------------------------------------------------------------------- candidate sets


def scanned_candidates(tm: TopologicalMap) -> tuple[list[str], list[str]]:
    """The candidate sets by their definitions, from a scan of the whole graph."""
    g = tm.graph
    frontier = [n for n in tm.area_nodes() if g.nodes[n]["has_frontiers"]]
    crossed = {n for u, v, d in g.edges(data=True) if d["kind"] == P for n in (u, v)}
    unexplored = [n for n in tm.gateway_nodes() if n not in crossed]
    return frontier, unexplored


@pytest.mark.parametrize("seed", range(6))
def test_kept_candidate_sets_equal_a_scan_after_every_change(seed, tmp_path):
    """Areas with frontiers and unexplored gateways are kept up to date by every change (new,
    re-detected, absorbed and deleted gateways, passages made, unmade and crossed, merges and
    frontier flags): after each random step they equal the scan of the whole graph, and a map
    read back from JSON or GraphML keeps them."""
    rng = random.Random(seed)
    tm = TopologicalMap()
    keys = [(ix, iy) for ix in range(3) for iy in range(2)]
    for _ in range(120):
        k = rng.choice(keys)
        op = rng.random()
        if op < 0.45:  # re-detect a grid: spans move, appear, vanish
            dets = [
                gw(k, edge, f, f + rng.randint(3, 12))
                for edge in "NESW"
                if rng.random() < 0.6
                for f in [rng.choice((5, 6, 20, 21, 33))]
            ]
            tm.update_gateways(k, dets)
        elif op < 0.7:
            gws = tm.gateways_in(k)
            tm.enter_grid(
                k, grid_point(k, rng.random(), rng.random()), None, rng.sample(gws, len(gws) // 2)
            )
        elif op < 0.8 and tm.area_nodes():
            tm.set_frontiers(rng.choice(tm.area_nodes()), rng.random() < 0.5)
        elif op < 0.9:
            areas, gws = tm.areas_in(k), tm.gateways_in(k)
            if areas and gws:
                tm.set_reachability(rng.choice(areas), {g: rng.random() < 0.7 for g in gws})
        else:
            gws = tm.gateway_nodes()
            if len(gws) >= 2:
                tm.add_crossing(*rng.sample(gws, 2))
        assert (tm.areas_with_frontiers(), tm.unexplored_gateways()) == scanned_candidates(tm)
    assert scanned_candidates(tm)[1], "the walk never left an unexplored gateway"
    back = TopologicalMap.from_dict(json.loads(json.dumps(tm.to_dict())))
    assert (back.areas_with_frontiers(), back.unexplored_gateways()) == scanned_candidates(tm)
    tm.to_graphml(tmp_path / "t.graphml")
    back = TopologicalMap.from_graphml(tmp_path / "t.graphml")
    assert (back.areas_with_frontiers(), back.unexplored_gateways()) == scanned_candidates(tm)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_by_distance_yields_every_reachable_node_nearest_first_at_its_dijkstra_distance(seed):
    tm = build_block_world(seed)
    src = tm.area_nodes()[seed]
    seen = list(tm.by_distance(src))
    dist = tm.distances_from(src)
    assert [n for n, _ in seen] and {n for n, _ in seen} == set(dist)
    assert all(d == pytest.approx(dist[n], rel=1e-12) for n, d in seen)
    assert [d for _, d in seen] == sorted(d for _, d in seen)
    # lazily: taking the first three searches no further
    it = tm.by_distance(src)
    assert [next(it)[0] for _ in range(3)] == [n for n, _ in seen[:3]]
