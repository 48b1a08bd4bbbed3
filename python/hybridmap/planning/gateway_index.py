"""The gateway graph a full plan is routed over: the map's gateways, each with a crossing point
on its edge line, and weighted directed edges between them.

Two weightings (``ROUTE_WEIGHTS``):

* ``"euclidean"`` — the explorer's: the map graph itself, its area nodes as hubs (indices after
  the gateways) and its own edge weights (straight lines between node positions). A route over
  it is a shortest path of ``TopologicalMap.global_path``'s graph.
* ``"local"`` — the local path cost between the crossing points of a and b (one search per
  gateway when the index is built), a passage the straight line between its two sides.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import _core
from ..mapping import HybridMap
from .patches import PatchSource, gateway_lines

#: Weights of the route graph's edges: "euclidean" (the map graph's straight-line weights, as
#: the explorer routes) or "local" (local path costs between crossing points).
ROUTE_WEIGHTS = ("euclidean", "local")


class GatewayIndex:
    """Gateways by index: grid, centre, edge-line cells (``inner`` in the grid, ``outer`` just
    across the edge), crossing point (index along the line, -1: none traversable) and the
    route graph's adjacency ``adj[i] = [(j, weight), ...]`` (with the explorer's weights, the
    indices from ``len(ids)`` on are area hubs, at ``node_xy``). Built once per map state."""

    def __init__(
        self, hmap: HybridMap, src: PatchSource, params: Any, edge_penalty: bool, weights: str
    ) -> None:
        self.g = hmap.graph
        self.n = src.n
        self.cell = src.cell
        self._lines()
        pairs = self._area_pairs()
        adj: list[dict[int, float]] = [dict() for _ in self.ids]
        for key, members in self.by_grid.items():
            pl, org = src.planner(key, params, edge_penalty)
            self._crossing_points(members, pl, org)
            if weights == "local":
                self._local_edges(members, pairs, pl, org, adj)
        if weights == "euclidean":
            self._graph_edges(adj)
        self._passage_edges(adj, weights)
        if weights != "euclidean":
            self.node_xy = self.centre
        self.point_xy = np.full((len(self.ids), 2), np.nan)
        for i in range(len(self.ids)):
            if self.point[i] >= 0:
                self.point_xy[i] = self.points(i)[0]
        self.adj = [list(a.items()) for a in adj]
        self.route_graph = _route_graph(self.adj)

    def _lines(self) -> None:
        g = self.g
        self.ids: list[str] = g.gateway_nodes()
        self.idx = {node: i for i, node in enumerate(self.ids)}
        self.centre = np.zeros((len(self.ids), 2))
        self.grid: list[tuple[int, int]] = []
        self.inner: list[np.ndarray] = []
        self.outer: list[np.ndarray] = []
        self.by_grid: dict[tuple[int, int], list[int]] = {}
        for i, node in enumerate(self.ids):
            d = g.graph.nodes[node]
            key = (int(d["grid"][0]), int(d["grid"][1]))
            self.centre[i] = (d["x"], d["y"])
            inner, outer = gateway_lines(self.n, key, d["edge"], d["first"], d["last"])
            self.grid.append(key)
            self.inner.append(inner)
            self.outer.append(outer)
            self.by_grid.setdefault(key, []).append(i)
        self.point = np.full(len(self.ids), -1, dtype=np.int64)

    def _area_pairs(self) -> dict[int, set[int]]:
        """Gateway -> the other gateways of the areas it is linked to."""
        pairs: dict[int, set[int]] = {}
        for area in self.g.area_nodes():
            gws = [self.idx[x] for x in self.g.linked_gateways(area)]
            for a in gws:
                pairs.setdefault(a, set()).update(b for b in gws if b != a)
        return pairs

    def _crossing_points(self, members: list[int], pl: Any, org: tuple[int, int]) -> None:
        """A traversable cell of each gateway's edge line, with the cell across the edge
        traversable too, nearest the line's middle: the graph's costs are costs of real paths,
        not of points that slide along a long gateway."""
        trav = np.asarray(pl.traversable) != 0
        for a in members:
            inner, outer = self.inner[a], self.outer[a]
            ok_in = trav[inner[:, 1] - org[1], inner[:, 0] - org[0]]
            ok_out = trav[outer[:, 1] - org[1], outer[:, 0] - org[0]]
            ok = ok_in & ok_out
            if ok.any():
                mid = (len(inner) - 1) / 2.0
                self.point[a] = int(
                    np.argmin(np.where(ok, np.abs(np.arange(len(inner)) - mid), np.inf))
                )

    def _local_edges(
        self,
        members: list[int],
        pairs: dict[int, set[int]],
        pl: Any,
        org: tuple[int, int],
        adj: list[dict[int, float]],
    ) -> None:
        """a -> b: the local path cost from a's crossing point to the cell across b's edge."""
        for a in members:
            targets = [b for b in pairs.get(a, ()) if self.point[b] >= 0]
            if self.point[a] < 0 or not targets:
                continue
            p = self.inner[a][self.point[a]]
            pl.search((int(p[0]), int(p[1])))
            costs = np.asarray(pl.costs())
            for b in targets:
                q = self.outer[b][self.point[b]]
                w = float(costs[q[1] - org[1], q[0] - org[0]])
                if math.isfinite(w):
                    adj[a][b] = w

    def _graph_edges(self, adj: list[dict[int, float]]) -> None:
        """Each area becomes a hub node (index ``len(ids)`` on) linked both ways to its
        gateways, weighed as the map graph weighs the area-gateway edges: a -> area -> b is the
        map graph's path, with 2k edges for an area of k gateways instead of k^2."""
        graph = self.g.graph
        m = len(self.ids)
        areas = self.g.area_nodes()
        self.node_xy = np.concatenate(
            [self.centre, np.array([self.g.position(a) for a in areas]).reshape(-1, 2)]
        )
        for j, area in enumerate(areas):
            hub: dict[int, float] = {}
            for x in self.g.linked_gateways(area):
                i = self.idx[x]
                if self.point[i] >= 0:
                    w = float(graph.edges[area, x]["weight"])
                    hub[i] = w
                    adj[i][m + j] = w
            adj.append(hub)

    def _passage_edges(self, adj: list[dict[int, float]], weights: str) -> None:
        """A passage a -> b: from the cell across a's edge to b's crossing point (``local``), or
        the map graph's weight of the passage edge (``euclidean``)."""
        for u, v, d in self.g.graph.edges(data=True):
            if d["kind"] != "passage":
                continue
            a, b = self.idx[u], self.idx[v]
            if self.point[a] < 0 or self.point[b] < 0:
                continue
            if weights == "euclidean":
                adj[a][b] = adj[b][a] = float(d["weight"])
                continue
            pa_in, pa_out = self.points(a)
            pb_in, pb_out = self.points(b)
            adj[a][b] = float(np.hypot(*(pa_out - pb_in)))
            adj[b][a] = float(np.hypot(*(pb_out - pa_in)))

    def xy(self, cell: np.ndarray) -> np.ndarray:
        return (np.asarray(cell, dtype=np.float64) + 0.5) * self.cell

    def points(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of gateway i's crossing point (inner) and of the cell across the edge."""
        k = int(self.point[i])
        return self.xy(self.inner[i][k]), self.xy(self.outer[i][k])


def _route_graph(adj: list[list[tuple[int, float]]]) -> _core.RouteGraph:
    """The adjacency lists in compressed-row form, for the C++ A* (edge order kept)."""
    counts = np.fromiter((len(a) for a in adj), dtype=np.int64, count=len(adj))
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    targets = np.fromiter((v for a in adj for v, _ in a), dtype=np.int64, count=int(offsets[-1]))
    weights = np.fromiter((w for a in adj for _, w in a), dtype=np.float64, count=int(offsets[-1]))
    return _core.RouteGraph(offsets, targets, weights)
