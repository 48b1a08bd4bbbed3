"""The topological layer of the hybrid map (paper §II-C): a graph of area and gateway nodes.

*Gateway nodes* stand for the metric gateways that the C++ detector finds on the four edges of
each fixed-size grid; a passage between two grids therefore has two gateway nodes, one per side,
linked by a ``passage`` edge when both sides agree on the gateway's location and size.  *Area
nodes* stand for distinct topological areas inside one grid (two rooms split by a wall inside a
grid are two area nodes); an ``area-gateway`` edge says a local path leads from the area to the
gateway.  A gateway without a passage edge may lead somewhere unexplored (§II-F).

Everything here works on small graphs (tens to hundreds of nodes) and never touches cells.
"""

from __future__ import annotations

import heapq
import json
import math
import os
import uuid
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np

from .edges import EDGES, edge_letter, neighbour_key, opposite_edge
from .edges import as_grid_key as _as_key

__all__ = [
    "EDGES",
    "GatewayInfo",
    "TopologicalMap",
    "as_gateway_info",
    "edge_letter",
    "neighbour_key",
    "opposite_edge",
]

AREA = "area"
GATEWAY = "gateway"
AREA_GATEWAY = "area-gateway"
PASSAGE = "passage"

_FORMAT_VERSION = 1


def _as_xy(xy: Any, what: str = "position") -> tuple[float, float]:
    if hasattr(xy, "x") and hasattr(xy, "y"):
        x, y = xy.x, xy.y
    else:
        try:
            x, y = xy
        except (TypeError, ValueError):
            raise ValueError(
                f"{what} = {xy!r} is invalid; accepted: a pair of finite numbers (x, y)"
            ) from None
    x, y = float(x), float(y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{what} = {xy!r} is invalid; accepted: a pair of finite numbers (x, y)")
    return (x, y)


@dataclass(frozen=True)
class GatewayInfo:
    """A metric gateway as the topological layer sees it (mirrors the C++ ``Gateway``).

    ``first``/``last`` are inclusive local cell indices along the edge (x for N/S, y for E/W);
    ``center`` is the world position of the run's centre on the line between the two grids;
    ``width`` is in metres.
    """

    key: tuple[int, int]
    edge: str
    first: int
    last: int
    center: tuple[float, float]
    width: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "key", _as_key(self.key))
        object.__setattr__(self, "edge", edge_letter(self.edge))
        if int(self.first) != self.first or int(self.last) != self.last or self.last < self.first:
            raise ValueError(
                f"gateway span first = {self.first!r}, last = {self.last!r} is invalid; "
                "accepted: integers with first <= last"
            )
        object.__setattr__(self, "first", int(self.first))
        object.__setattr__(self, "last", int(self.last))
        object.__setattr__(self, "center", _as_xy(self.center, "gateway center"))
        width = float(self.width)
        if not (math.isfinite(width) and width > 0):
            raise ValueError(
                f"gateway width = {self.width!r} is invalid; accepted: a finite number > 0"
            )
        object.__setattr__(self, "width", width)

    @property
    def cells(self) -> int:
        """Number of edge cells of the run."""
        return self.last - self.first + 1


def as_gateway_info(gateway: Any) -> GatewayInfo:
    """Converts any gateway-like object (the bound C++ ``Gateway``, a ``GatewayInfo``) to a
    ``GatewayInfo``.  The centre may be ``center`` (a pair) or ``center_x``/``center_y``."""
    if isinstance(gateway, GatewayInfo):
        return gateway
    if hasattr(gateway, "center"):
        center = gateway.center
    else:
        center = (gateway.center_x, gateway.center_y)
    return GatewayInfo(
        key=gateway.key,
        edge=gateway.edge,
        first=gateway.first,
        last=gateway.last,
        center=center,
        width=gateway.width,
    )


_EDGE_RANK = {e: i for i, e in enumerate(EDGES)}


def _id_number(node: str) -> int:
    return int(node[1:])


def _spans_gap(f1: int, l1: int, f2: int, l2: int) -> int:
    """Number of cells strictly between two spans; negative when they overlap."""
    return max(f1, f2) - min(l1, l2) - 1


def _same_value(a: Any, b: Any) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
    return bool(a == b)


def _same_attrs(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    return a.keys() == b.keys() and all(_same_value(a[k], b[k]) for k in a)


class TopologicalMap:
    """Graph of area and gateway nodes over the grids of a super grid (paper §II-C, Fig. 1).

    Node ids are stable strings ``'A<n>'`` (areas) and ``'G<n>'`` (gateways) from counters, so a
    gateway keeps its id when re-detection extends it.  Node attributes:

    * every node: ``kind`` ('area' | 'gateway'), ``grid`` (ix, iy), ``grid_ix``, ``grid_iy``,
      ``x``, ``y`` (world metres: the gateway's centre; for an area the robot position when it
      was created);
    * gateways: ``edge`` ('N', 'E', 'S', 'W'), ``first``, ``last`` (inclusive local cells along
      the edge), ``width`` (metres);
    * areas: ``has_frontiers`` (bool), ``current`` (bool).

    Edge attributes: ``kind`` ('area-gateway' | 'passage') and ``weight`` (Euclidean distance
    between the node positions, metres; ≈ 0 for passages, whose two gateways share the edge line).

    Every change is appended to :attr:`log` as a dict with an ``'event'`` key (see
    :meth:`event_counts`).
    """

    def __init__(self, match_tolerance: int = 3, update_tolerance: int | None = None) -> None:
        """
        Args:
            match_tolerance: cells by which the first and the last cell of the two sides of a
                passage may differ for them to count as one traversable passage (paper: "same
                size and location over the edge (within a threshold)").
            update_tolerance: cells of gap up to which a re-detected gateway still matches an
                existing gateway node of the same edge (overlapping spans always match);
                defaults to ``match_tolerance``.
        """
        match_tolerance = self._check_tolerance("match_tolerance", match_tolerance)
        if update_tolerance is None:
            update_tolerance = match_tolerance
        update_tolerance = self._check_tolerance("update_tolerance", update_tolerance)
        self.graph: nx.Graph[str] = nx.Graph()
        self.graph.graph.update(
            format_version=_FORMAT_VERSION,
            match_tolerance=match_tolerance,
            update_tolerance=update_tolerance,
            next_area_id=1,
            next_gateway_id=1,
        )
        self.log: list[dict[str, Any]] = []
        self._by_grid: dict[tuple[int, int], set[str]] = {}
        self._current: str | None = None
        # The candidate sets of global exploration, kept up to date by every change made here
        # (a decision reads them without scanning the graph): areas flagged with frontiers, and
        # gateways without a passage edge.
        self._frontier_areas: set[str] = set()
        self._unexplored: set[str] = set()

    @staticmethod
    def _check_tolerance(name: str, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ValueError(f"{name} = {value!r} is invalid; accepted: an integer >= 0")
        return int(value)

    # ------------------------------------------------------------------ properties and queries

    @property
    def match_tolerance(self) -> int:
        return int(self.graph.graph["match_tolerance"])

    @property
    def update_tolerance(self) -> int:
        return int(self.graph.graph["update_tolerance"])

    @property
    def current_area(self) -> str | None:
        """The area node the robot is in (the last one created by :meth:`enter_grid`), or None."""
        return self._current

    def kind(self, node: str) -> str:
        return str(self.graph.nodes[node]["kind"])

    def is_area(self, node: str) -> bool:
        return node in self.graph and self.graph.nodes[node]["kind"] == AREA

    def is_gateway(self, node: str) -> bool:
        return node in self.graph and self.graph.nodes[node]["kind"] == GATEWAY

    def grid_of(self, node: str) -> tuple[int, int]:
        gx, gy = self.graph.nodes[node]["grid"]
        return (int(gx), int(gy))

    def position(self, node: str) -> tuple[float, float]:
        data = self.graph.nodes[node]
        return (float(data["x"]), float(data["y"]))

    def nodes_in(self, key: Any) -> list[str]:
        """All nodes of grid ``key``, in creation order."""
        return self._sorted(self._by_grid.get(_as_key(key), ()))

    def areas_in(self, key: Any) -> list[str]:
        """Area nodes of grid ``key``, in creation order (a grid can hold several)."""
        return [n for n in self.nodes_in(key) if self.graph.nodes[n]["kind"] == AREA]

    def gateways_in(self, key: Any) -> list[str]:
        """Gateway nodes of grid ``key``, ordered by edge (N, E, S, W), then by first cell, then
        by creation."""
        nodes = self.graph.nodes
        ranked = []
        for n in self._by_grid.get(_as_key(key), ()):
            d = nodes[n]
            if d["kind"] == GATEWAY:
                ranked.append((_EDGE_RANK[d["edge"]], d["first"], n[0], _id_number(n), n))
        ranked.sort()
        return [r[-1] for r in ranked]

    def gateways_by_edge(self, key: Any) -> dict[str, list[str]]:
        """gateways_in(key) split by edge ('N', 'E', 'S', 'W'), each list in the same order."""
        out: dict[str, list[str]] = {e: [] for e in EDGES}
        nodes = self.graph.nodes
        for n in self.gateways_in(key):
            out[nodes[n]["edge"]].append(n)
        return out

    def area_nodes(self) -> list[str]:
        return self._sorted(n for n, d in self.graph.nodes(data=True) if d["kind"] == AREA)

    def gateway_nodes(self) -> list[str]:
        return self._sorted(n for n, d in self.graph.nodes(data=True) if d["kind"] == GATEWAY)

    def grids(self) -> list[tuple[int, int]]:
        """Grid keys that hold at least one node."""
        return sorted(k for k, v in self._by_grid.items() if v)

    def gateway_info(self, node: str) -> GatewayInfo:
        """The metric gateway behind gateway node ``node``."""
        self._require(node, GATEWAY)
        d = self.graph.nodes[node]
        return GatewayInfo(
            d["grid"], d["edge"], d["first"], d["last"], (d["x"], d["y"]), d["width"]
        )

    def counterpart(self, gateway: str) -> str | None:
        """The gateway node on the other side of ``gateway``'s passage, or None if unexplored."""
        self._require(gateway, GATEWAY)
        for nbr, data in self.graph[gateway].items():
            if data["kind"] == PASSAGE:
                return str(nbr)
        return None

    def linked_areas(self, gateway: str) -> list[str]:
        """Area nodes linked to ``gateway`` (same grid by construction)."""
        self._require(gateway, GATEWAY)
        return self._sorted(n for n, d in self.graph[gateway].items() if d["kind"] == AREA_GATEWAY)

    def linked_gateways(self, area: str) -> list[str]:
        """Gateway nodes that ``area`` reaches."""
        self._require(area, AREA)
        return self._sorted(self.graph[area])

    def set_frontiers(self, area: str, has_frontiers: bool) -> None:
        """Records whether ``area`` still has frontiers (a global-exploration candidate)."""
        self._require(area, AREA)
        self._flag_frontiers(area, bool(has_frontiers))

    def _flag_frontiers(self, area: str, has: bool) -> None:
        self.graph.nodes[area]["has_frontiers"] = has
        if has:
            self._frontier_areas.add(area)
        else:
            self._frontier_areas.discard(area)

    def areas_with_frontiers(self) -> list[str]:
        """Area nodes flagged with frontiers, in id order (from the kept set: O(k log k) for k
        of them, whatever the graph's size)."""
        return self._sorted(self._frontier_areas)

    def unexplored_gateways(self) -> list[str]:
        """Gateway nodes with no passage edge to a counterpart: they may lead somewhere new (in
        id order, from the kept set)."""
        return self._sorted(self._unexplored)

    def is_unexplored_gateway(self, node: str) -> bool:
        """Whether `node` is a gateway without a passage edge (O(1), from the kept set)."""
        return node in self._unexplored

    def _has_passage(self, node: str) -> bool:
        return any(d["kind"] == PASSAGE for d in self.graph[node].values())

    def _recheck_gateway(self, node: str) -> None:
        """Puts a gateway in or out of the unexplored set after its edges changed."""
        if node not in self.graph or self.graph.nodes[node]["kind"] != GATEWAY:
            self._unexplored.discard(node)
        elif self._has_passage(node):
            self._unexplored.discard(node)
        else:
            self._unexplored.add(node)

    def _remove_passage(self, a: str, b: str) -> None:
        self.graph.remove_edge(a, b)
        self._recheck_gateway(a)
        self._recheck_gateway(b)

    def entrance_for(self, key: Any, from_key: Any, xy: Any) -> str | None:
        """The gateway of grid ``key`` on the edge facing grid ``from_key`` (an edge neighbour)
        nearest to world point ``xy``, or None: the gateway the robot just crossed."""
        key, from_key = _as_key(key), _as_key(from_key)
        edges = [e for e in EDGES if neighbour_key(key, e) == from_key]
        if not edges:
            raise ValueError(
                f"from_key = {from_key} is invalid for grid {key}; accepted: one of its four edge "
                f"neighbours {[neighbour_key(key, e) for e in EDGES]}"
            )
        return self.nearest(self.gateways_by_edge(key)[edges[0]], xy)

    def nearest(self, nodes: Iterable[str], xy: Any) -> str | None:
        """The node of ``nodes`` closest to world point ``xy`` (straight line), or None if empty."""
        px, py = _as_xy(xy)
        best, best_d = None, math.inf
        for n in nodes:
            x, y = self.position(n)
            d = math.hypot(x - px, y - py)
            if d < best_d:
                best, best_d = n, d
        return best

    def counts(self) -> dict[str, int]:
        """Node and edge counts by kind (area_nodes, gateway_nodes, area_gateway_edges,
        passage_edges)."""
        nodes = Counter(d["kind"] for _, d in self.graph.nodes(data=True))
        edges = Counter(d["kind"] for _, _, d in self.graph.edges(data=True))
        return {
            "area_nodes": nodes[AREA],
            "gateway_nodes": nodes[GATEWAY],
            "area_gateway_edges": edges[AREA_GATEWAY],
            "passage_edges": edges[PASSAGE],
        }

    def event_counts(self) -> Counter[str]:
        """How many times each topology event happened (``gateway_added``, ``merge``, ...)."""
        return Counter(e["event"] for e in self.log)

    # ------------------------------------------------------------------ global paths

    def global_path(self, source: str, target: str) -> list[str] | None:
        """Shortest node path over the graph (Dijkstra on ``weight``), or None if disconnected."""
        self._require(source)
        self._require(target)
        try:
            return list(nx.dijkstra_path(self.graph, source, target, weight="weight"))
        except nx.NetworkXNoPath:
            return None

    def distances_from(self, source: str) -> dict[str, float]:
        """One Dijkstra from ``source``: the distance to every reachable node (no paths)."""
        self._require(source)
        return dict(nx.single_source_dijkstra_path_length(self.graph, source, weight="weight"))

    def by_distance(self, source: str) -> Iterator[tuple[str, float]]:
        """(node, distance) from ``source`` in order of graph distance (Dijkstra on ``weight``,
        ties in the order found), lazily: a caller that stops after the first few nodes it wants has
        searched only the part of the graph nearer than they are."""
        self._require(source)
        adj = self.graph.adj
        best: dict[str, float] = {source: 0.0}
        done: set[str] = set()
        heap: list[tuple[float, int, str]] = [(0.0, 0, source)]
        tie = 0
        while heap:
            d, _, u = heapq.heappop(heap)
            if u in done:
                continue
            done.add(u)
            yield u, d
            for v, data in adj[u].items():
                nd = d + float(data.get("weight", 1.0))
                if v not in done and nd < best.get(v, math.inf):
                    best[v] = nd
                    tie += 1
                    heapq.heappush(heap, (nd, tie, v))

    def pairwise_distances(self, nodes: Sequence[str]) -> np.ndarray:
        """(k, k) graph distances among `nodes` (edge weights; inf where not connected): one C++
        Dijkstra per node (``RouteGraph.distances``), each stopped once the others are settled."""
        from . import _core

        for n in nodes:
            self._require(n)
        index = {n: i for i, n in enumerate(self.graph.nodes)}
        adj = self.graph.adj
        offsets = np.zeros(len(index) + 1, dtype=np.int64)
        targets: list[int] = []
        weights: list[float] = []
        for i, n in enumerate(self.graph.nodes):
            for m, d in adj[n].items():
                targets.append(index[m])
                weights.append(float(d.get("weight", 1.0)))
            offsets[i + 1] = len(targets)
        rg = _core.RouteGraph(
            offsets, np.asarray(targets, dtype=np.int64), np.asarray(weights, dtype=np.float64)
        )
        ids = [index[n] for n in nodes]
        return np.asarray(rg.distances(ids, ids), dtype=np.float64)

    def shortest_paths_from(self, source: str) -> tuple[dict[str, float], dict[str, list[str]]]:
        """One Dijkstra from ``source``: (distance, path) to every reachable node."""
        self._require(source)
        dist, paths = nx.single_source_dijkstra(self.graph, source, weight="weight")
        assert isinstance(dist, dict) and isinstance(paths, dict)  # a dict without a target
        return dict(dist), {k: list(v) for k, v in paths.items()}

    def path_length(self, path: Sequence[str]) -> float:
        """Sum of the edge weights along ``path`` (metres)."""
        total = 0.0
        for u, v in zip(path, path[1:]):
            if not self.graph.has_edge(u, v):
                raise ValueError(f"path step {u!r} -> {v!r} is invalid; accepted: adjacent nodes")
            total += float(self.graph.edges[u, v]["weight"])
        return total

    # ------------------------------------------------------------------ updates

    def update_gateways(self, key: Any, gateways: Iterable[Any]) -> dict[str, list[str]]:
        """Applies a fresh gateway detection of grid ``key`` (paper §II-C, second part).

        Each detected gateway is matched to an existing gateway node of this grid on the same
        edge whose span overlaps it (or lies within ``update_tolerance`` cells); the pairs are
        chosen greedily by largest overlap, so when two detections overlap one node the node keeps
        the better-overlapping one.  Matched nodes take the new span, centre and width (update or
        extend).  Unmatched detections become new nodes.  An unmatched node that overlaps a
        detection which went to another node (two gateways grew into one) is absorbed: its
        area links move to that node.  Other unmatched nodes are deleted with their edges.
        Finally the passages of this grid's gateways to the four neighbour grids are re-linked.

        Returns:
            ``{'added': [...], 'updated': [...], 'deleted': [...]}`` node ids (``updated`` holds
            the matched nodes whose span, centre or width changed).
        """
        key = _as_key(key)
        infos = [as_gateway_info(g) for g in gateways]
        for info in infos:
            if info.key != key:
                raise ValueError(
                    f"gateway key = {info.key} is invalid for update_gateways of grid {key}; "
                    "accepted: gateways of that grid only"
                )
        tol = self.update_tolerance
        added: list[str] = []
        updated: list[str] = []
        deleted: list[str] = []
        existing = self.gateways_by_edge(key)
        for edge in EDGES:
            dets = sorted((i for i in infos if i.edge == edge), key=lambda i: (i.first, i.last))
            olds = existing[edge]
            pairs = []
            for di, d in enumerate(dets):
                for o in olds:
                    od = self.graph.nodes[o]
                    gap = _spans_gap(d.first, d.last, od["first"], od["last"])
                    if gap <= tol:
                        centre_shift = abs((d.first + d.last) - (od["first"] + od["last"]))
                        pairs.append((gap, centre_shift, _id_number(o), di, o))
            pairs.sort()
            det_to_old: dict[int, str] = {}
            old_to_det: dict[str, int] = {}
            for _, _, _, di, o in pairs:
                if di not in det_to_old and o not in old_to_det:
                    det_to_old[di] = o
                    old_to_det[o] = di
            for di, o in det_to_old.items():
                if self._apply_detection(o, dets[di]):
                    updated.append(o)
            for o in olds:
                if o in old_to_det:
                    continue
                # pairs are sorted best overlap first; gap < 0 means the spans overlap
                survivor = next(
                    (
                        det_to_old[p[3]]
                        for p in pairs
                        if p[4] == o and p[0] < 0 and p[3] in det_to_old
                    ),
                    None,
                )
                if survivor is not None:
                    self._absorb_gateway(survivor, o)
                else:
                    self._remove_node(o)
                    self.log.append(
                        {"event": "gateway_deleted", "node": o, "grid": key, "edge": edge}
                    )
                deleted.append(o)
            for di, d in enumerate(dets):
                if di not in det_to_old:
                    added.append(self._new_gateway(d))
        self._relink_passages(key)
        return {"added": added, "updated": updated, "deleted": deleted}

    def set_reachability(self, area: str, reachable: Mapping[str, bool], merge: bool = True) -> str:
        """Records local path-finding results from ``area`` to gateways of its grid (§II-C).

        A reachable gateway gets an area–gateway edge; an unreachable one loses it if it had one
        ("to correct a wrongly detected connectivity").  With ``merge`` (the default), a reachable
        gateway already linked to another area node of the same grid means both are one
        topological area: that node is merged into ``area`` (rule (d)).

        Returns:
            ``area``, which always survives (it holds the union of the merged edges).
        """
        self._require(area, AREA)
        key = self.grid_of(area)
        items = list(reachable.items())
        for gw, _ in items:
            self._require(gw, GATEWAY)
            if self.grid_of(gw) != key:
                raise ValueError(
                    f"gateway {gw!r} of grid {self.grid_of(gw)} is invalid for area {area!r} "
                    f"of grid {key}; accepted: gateways of the area's own grid"
                )
        for gw, ok in items:
            if not ok:
                continue
            if merge:
                for other in self.linked_areas(gw):
                    if other != area:
                        self._merge_areas(area, other)
            if not self.graph.has_edge(area, gw):
                self._add_edge(area, gw, AREA_GATEWAY)
                self.log.append({"event": "area_gateway_added", "area": area, "gateway": gw})
        for gw, ok in items:
            if not ok and self.graph.has_edge(area, gw):
                self.graph.remove_edge(area, gw)
                self.log.append({"event": "area_gateway_removed", "area": area, "gateway": gw})
        return area

    def enter_grid(
        self,
        key: Any,
        robot_xy: Any,
        entrance_gateway: str | None = None,
        reachable_gateways: Iterable[str] = (),
    ) -> str:
        """The robot has entered grid ``key`` (paper §II-C, last part, rules (a)–(d)).

        (a) A new area node is created at ``robot_xy``, marked current (every other area is
        no longer current) and linked to the entrance gateway.  (b)/(c) Each gateway of
        ``reachable_gateways`` (found reachable by local path-finding) that is linked to no
        other area gets linked to the new area.  (d) A reachable gateway — the entrance included,
        the robot stands at it — already linked to another area node of this grid makes that node
        merge into the new one: the new node survives with both edge sets and has_frontiers OR-ed.

        ``entrance_gateway`` may be the gateway node of this grid or, equivalently, its passage
        counterpart on the grid the robot came from; None when the robot starts here.  Call
        :meth:`update_gateways` for the entered grid first, so its gateways (and the passage to
        the entrance) exist.

        Returns:
            the surviving current area node.
        """
        key = _as_key(key)
        xy = _as_xy(robot_xy, "robot_xy")
        entrance = None
        if entrance_gateway is not None:
            self._require(entrance_gateway, GATEWAY)
            entrance = entrance_gateway
            if self.grid_of(entrance) != key:
                entrance = self.counterpart(entrance_gateway)
                if entrance is None or self.grid_of(entrance) != key:
                    raise ValueError(
                        f"entrance_gateway = {entrance_gateway!r} is invalid for grid {key}; "
                        "accepted: a gateway node of that grid or its passage counterpart"
                    )
        reachable = [entrance] if entrance is not None else []
        for gw in reachable_gateways:
            self._require(gw, GATEWAY)
            if self.grid_of(gw) != key:
                raise ValueError(
                    f"reachable gateway {gw!r} of grid {self.grid_of(gw)} is invalid for grid "
                    f"{key}; accepted: gateways of the entered grid"
                )
            if gw not in reachable:
                reachable.append(gw)
        area = self._new_area(key, xy)
        self.log.append({"event": "enter_grid", "area": area, "grid": key, "entrance": entrance})
        self._set_current(area)
        return self.set_reachability(area, {gw: True for gw in reachable}, merge=True)

    def set_current(self, area: str | None) -> None:
        """Makes ``area`` the current area (None: no current area)."""
        if area is not None:
            self._require(area, AREA)
        self._set_current(area)

    # ------------------------------------------------------------------ persistence

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able description of the whole graph, counters and event log."""
        nodes = []
        for n in self.graph.nodes:
            d = dict(self.graph.nodes[n])
            d["grid"] = list(d["grid"])
            nodes.append({"id": n, **d})
        edges = [{"u": u, "v": v, **d} for u, v, d in self.graph.edges(data=True)]
        return {
            "graph": dict(self.graph.graph),
            "nodes": nodes,
            "edges": edges,
            "log": [self._jsonable_event(e) for e in self.log],
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TopologicalMap:
        """Inverse of :meth:`to_dict`."""
        attrs = dict(data["graph"])
        tmap = cls(int(attrs["match_tolerance"]), int(attrs["update_tolerance"]))
        tmap.graph.graph.update(attrs)
        for nd in data["nodes"]:
            nd = dict(nd)
            node = nd.pop("id")
            nd["grid"] = (int(nd["grid"][0]), int(nd["grid"][1]))
            tmap.graph.add_node(node, **nd)
        for ed in data["edges"]:
            ed = dict(ed)
            tmap.graph.add_edge(ed.pop("u"), ed.pop("v"), **ed)
        tmap.log = [cls._event_from_json(e) for e in data.get("log", [])]
        tmap._rebuild_index()
        return tmap

    def to_json(self, path: str | os.PathLike[str]) -> None:
        """Writes :meth:`to_dict` as JSON, atomically."""
        text = json.dumps(self.to_dict(), indent=1)
        _atomic_write(path, lambda f: f.write(text.encode("utf-8")))

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> TopologicalMap:
        with open(path, encoding="utf-8") as f:
            return cls.from_dict(json.load(f))

    def to_graphml(self, path: str | os.PathLike[str]) -> None:
        """Writes the graph with every attribute as GraphML, atomically (tmp file + os.replace).

        The tuple attribute ``grid`` is left out (GraphML stores scalars only); ``grid_ix`` and
        ``grid_iy`` carry it and :meth:`from_graphml` rebuilds it.  Graph attributes (tolerances,
        id counters) are written too.  The event log is not (see :meth:`to_dict`).
        """
        out: nx.Graph[str] = nx.Graph()
        out.graph.update(self.graph.graph)
        for n, d in self.graph.nodes(data=True):
            out.add_node(n, **{k: v for k, v in d.items() if k != "grid"})
        out.add_edges_from(self.graph.edges(data=True))
        _atomic_write(path, lambda f: nx.write_graphml(out, f))

    @classmethod
    def from_graphml(cls, path: str | os.PathLike[str]) -> TopologicalMap:
        """Reads a file written by :meth:`to_graphml`; nodes, edges and attributes (with their
        types) come back equal."""
        with open(path, "rb") as f:
            g = nx.read_graphml(f, node_type=str)
        if g.is_directed() or g.is_multigraph():
            raise ValueError(
                f"graphml file {os.fspath(path)!r} is invalid; accepted: an undirected simple graph"
            )
        attrs = {k: v for k, v in g.graph.items() if k not in ("node_default", "edge_default")}
        tmap = cls(int(attrs.get("match_tolerance", 3)), int(attrs.get("update_tolerance", 3)))
        tmap.graph.graph.update(attrs)
        for n, d in g.nodes(data=True):
            d = dict(d)
            d["grid"] = (int(d["grid_ix"]), int(d["grid_iy"]))
            tmap.graph.add_node(n, **d)
        tmap.graph.add_edges_from(g.edges(data=True))
        tmap._rebuild_index()
        return tmap

    def same_as(self, other: TopologicalMap) -> bool:
        """True when both graphs have the same graph attributes, nodes and edges with equal
        attribute dicts (values of the same type; floats equal to 1e-12)."""
        a, b = self.graph, other.graph
        if not _same_attrs(a.graph, b.graph):
            return False
        if set(a.nodes) != set(b.nodes) or a.number_of_edges() != b.number_of_edges():
            return False
        if not all(_same_attrs(a.nodes[n], b.nodes[n]) for n in a.nodes):
            return False
        for u, v, d in a.edges(data=True):
            if not b.has_edge(u, v) or not _same_attrs(d, b.edges[u, v]):
                return False
        return True

    def __repr__(self) -> str:
        c = self.counts()
        return (
            f"TopologicalMap({c['area_nodes']} areas, {c['gateway_nodes']} gateways, "
            f"{c['area_gateway_edges']} area-gateway edges, {c['passage_edges']} passages, "
            f"current={self._current!r})"
        )

    # ------------------------------------------------------------------ internals

    @staticmethod
    def _sorted(nodes: Iterable[str]) -> list[str]:
        return sorted(nodes, key=lambda n: (n[0], _id_number(n)))

    @staticmethod
    def in_id_order(nodes: Iterable[str]) -> list[str]:
        """Node ids sorted as every list of this class is: areas before gateways, by number."""
        return TopologicalMap._sorted(nodes)

    def _require(self, node: Any, kind: str | None = None) -> None:
        if node not in self.graph:
            raise ValueError(f"node = {node!r} is invalid; accepted: a node of the graph")
        if kind is not None and self.graph.nodes[node]["kind"] != kind:
            raise ValueError(
                f"node = {node!r} ({self.graph.nodes[node]['kind']}) is invalid here; accepted: "
                f"{'an' if kind == AREA else 'a'} {kind} node"
            )

    def _next_id(self, kind: str) -> str:
        counter = "next_area_id" if kind == AREA else "next_gateway_id"
        n = int(self.graph.graph[counter])
        self.graph.graph[counter] = n + 1
        return f"{'A' if kind == AREA else 'G'}{n}"

    def _add_node(self, node: str, key: tuple[int, int], **attrs: Any) -> None:
        self.graph.add_node(node, grid=key, grid_ix=key[0], grid_iy=key[1], **attrs)
        self._by_grid.setdefault(key, set()).add(node)
        if attrs["kind"] == AREA and attrs.get("has_frontiers"):
            self._frontier_areas.add(node)
        self._recheck_gateway(node)

    def _remove_node(self, node: str) -> None:
        key = self.grid_of(node)
        passages = [n for n, d in self.graph[node].items() if d["kind"] == PASSAGE]
        self.graph.remove_node(node)
        self._by_grid[key].discard(node)
        if not self._by_grid[key]:
            del self._by_grid[key]
        if self._current == node:
            self._current = None
        self._frontier_areas.discard(node)
        self._unexplored.discard(node)
        for n in passages:
            self._recheck_gateway(n)

    def _rebuild_index(self) -> None:
        self._by_grid = {}
        self._current = None
        self._frontier_areas = set()
        self._unexplored = set()
        for n, d in self.graph.nodes(data=True):
            gx, gy = d["grid"]
            self._by_grid.setdefault((int(gx), int(gy)), set()).add(n)
            if d["kind"] == AREA and d.get("has_frontiers"):
                self._frontier_areas.add(n)
            self._recheck_gateway(n)
            if d["kind"] == AREA and d.get("current"):
                self._current = n
        for n, d in self.graph.nodes(data=True):  # one area at most carries the flag
            if d["kind"] == AREA:
                d["current"] = n == self._current

    def _distance(self, u: str, v: str) -> float:
        (x1, y1), (x2, y2) = self.position(u), self.position(v)
        return math.hypot(x1 - x2, y1 - y2)

    def _add_edge(self, u: str, v: str, kind: str, crossed: bool = False) -> None:
        if kind == PASSAGE:
            self.graph.add_edge(u, v, kind=kind, weight=self._distance(u, v), crossed=crossed)
            self._unexplored.discard(u)
            self._unexplored.discard(v)
        else:
            self.graph.add_edge(u, v, kind=kind, weight=self._distance(u, v))

    def add_passage(self, a: str, b: str, event: str = "passage_added") -> bool:
        """Links gateways `a` and `b` by a passage (as a log's crossing proves one), logged as
        `event`; False (nothing changed) if they already share an edge."""
        self._require(a, GATEWAY)
        self._require(b, GATEWAY)
        if self.graph.has_edge(a, b):
            return False
        self._add_edge(a, b, PASSAGE)
        self.log.append({"event": event, "gateways": (a, b)})
        return True

    def _crossed(self, gateway: str) -> bool:
        return any(
            d["kind"] == PASSAGE and d.get("crossed", False) for d in self.graph[gateway].values()
        )

    def add_crossing(self, left: str, entrance: str) -> bool:
        """The robot drove from gateway `left` of one grid through gateway `entrance` of the grid
        across the edge: that passage is traversable whatever the span heuristic says, so the
        two are linked by a passage marked ``crossed``, kept by later re-detections (until a
        node is deleted). Returns whether the passage was added or marked."""
        self._require(left, GATEWAY)
        self._require(entrance, GATEWAY)
        a, b = self.graph.nodes[left], self.graph.nodes[entrance]
        if (
            neighbour_key(a["grid"], a["edge"]) != b["grid"]
            or opposite_edge(a["edge"]) != b["edge"]
        ):
            return False
        if _spans_gap(a["first"], a["last"], b["first"], b["last"]) >= 0:
            return False
        for g in (left, entrance):
            for nbr, d in list(self.graph[g].items()):
                if d["kind"] == PASSAGE and nbr not in (left, entrance):
                    self._remove_passage(g, nbr)
                    self.log.append({"event": "passage_removed", "gateways": (g, nbr)})
        if self.graph.has_edge(left, entrance):
            if self.graph.edges[left, entrance].get("crossed", False):
                return False
            self.graph.edges[left, entrance]["crossed"] = True
        else:
            self._add_edge(left, entrance, PASSAGE, crossed=True)
        self.log.append({"event": "passage_crossed", "gateways": (left, entrance)})
        return True

    def _new_gateway(self, info: GatewayInfo) -> str:
        node = self._next_id(GATEWAY)
        self._add_node(
            node,
            info.key,
            kind=GATEWAY,
            x=info.center[0],
            y=info.center[1],
            edge=info.edge,
            first=info.first,
            last=info.last,
            width=info.width,
        )
        self.log.append(
            {"event": "gateway_added", "node": node, "grid": info.key, "edge": info.edge,
             "first": info.first, "last": info.last}
        )  # fmt: skip
        return node

    def _apply_detection(self, node: str, info: GatewayInfo) -> bool:
        """Moves gateway ``node`` to the re-detected span; True if anything changed."""
        d = self.graph.nodes[node]
        new = {"first": info.first, "last": info.last, "x": info.center[0], "y": info.center[1],
               "width": info.width}  # fmt: skip
        if all(d[k] == v for k, v in new.items()):
            return False
        old_first, old_last = d["first"], d["last"]
        d.update(new)
        for nbr in self.graph[node]:
            self.graph.edges[node, nbr]["weight"] = self._distance(node, nbr)
        grew = (
            info.first <= old_first
            and info.last >= old_last
            and info.cells > old_last - old_first + 1
        )
        self.log.append(
            {"event": "gateway_extended" if grew else "gateway_updated", "node": node,
             "grid": info.key, "edge": info.edge, "first": info.first, "last": info.last,
             "old_first": old_first, "old_last": old_last}
        )  # fmt: skip
        return True

    def _absorb_gateway(self, survivor: str, absorbed: str) -> None:
        """Two gateway nodes grew into one metric gateway: ``survivor`` takes the area links."""
        for nbr, data in list(self.graph[absorbed].items()):
            if data["kind"] == AREA_GATEWAY and not self.graph.has_edge(survivor, nbr):
                self._add_edge(survivor, nbr, AREA_GATEWAY)
        key = self.grid_of(absorbed)
        self._remove_node(absorbed)
        self.log.append(
            {"event": "gateway_absorbed", "node": absorbed, "survivor": survivor, "grid": key}
        )

    def _relink_passages(self, key: tuple[int, int]) -> None:
        """Links each gateway of ``key`` to the matching gateway across its edge (at most one),
        and unlinks passages that no longer match."""
        tol = self.match_tolerance
        by_edge = self.gateways_by_edge(key)
        for edge in EDGES:
            ours = by_edge[edge]
            nkey = neighbour_key(key, edge)
            facing = opposite_edge(edge)
            theirs = self.gateways_by_edge(nkey)[facing] if ours else []
            pairs = []
            for a in ours:
                da = self.graph.nodes[a]
                for b in theirs:
                    db = self.graph.nodes[b]
                    df, dl = abs(da["first"] - db["first"]), abs(da["last"] - db["last"])
                    if df <= tol and dl <= tol:
                        ids = tuple(sorted((_id_number(a), _id_number(b))))
                        pairs.append((df + dl, ids, a, b))
            pairs.sort()
            wanted: dict[str, str] = {}
            # A passage the robot has driven through stays, and its two ends take no other.
            used: set[str] = {b for b in theirs if self._crossed(b)}
            wanted.update({a: a for a in ours if self._crossed(a)})
            for _, _, a, b in pairs:
                if a not in wanted and b not in used:
                    wanted[a] = b
                    used.add(b)
            for a in ours:
                for nbr, data in list(self.graph[a].items()):
                    if (
                        data["kind"] == PASSAGE
                        and wanted.get(a) != nbr
                        and not data.get("crossed", False)
                    ):
                        self._remove_passage(a, nbr)
                        self.log.append({"event": "passage_removed", "gateways": (a, nbr)})
            for a, b in wanted.items():
                if a != b and not self.graph.has_edge(a, b):
                    self._add_edge(a, b, PASSAGE)
                    self.log.append({"event": "passage_added", "gateways": (a, b)})

    def _new_area(self, key: tuple[int, int], xy: tuple[float, float]) -> str:
        node = self._next_id(AREA)
        self._add_node(node, key, kind=AREA, x=xy[0], y=xy[1], has_frontiers=True, current=False)
        self.log.append({"event": "area_added", "node": node, "grid": key})
        return node

    def _set_current(self, area: str | None) -> None:
        """Moves the ``current`` flag (only the current area carries it: O(1), not a scan)."""
        old = self._current
        if old is not None and old in self.graph:
            self.graph.nodes[old]["current"] = False
        if area is not None and self.graph.nodes[area]["kind"] == AREA:
            self.graph.nodes[area]["current"] = True
        self._current = area

    def _merge_areas(self, survivor: str, absorbed: str) -> None:
        """Rule (d): one node keeps both edge sets."""
        s, a = self.graph.nodes[survivor], self.graph.nodes[absorbed]
        for nbr, data in list(self.graph[absorbed].items()):
            if nbr != survivor and not self.graph.has_edge(survivor, nbr):
                self._add_edge(survivor, nbr, data["kind"])
        self._flag_frontiers(survivor, bool(s["has_frontiers"] or a["has_frontiers"]))
        was_current = self._current == absorbed
        key = self.grid_of(absorbed)
        self._remove_node(absorbed)
        if was_current or s["current"]:
            self._set_current(survivor)
        self.log.append({"event": "merge", "survivor": survivor, "absorbed": absorbed, "grid": key})

    @staticmethod
    def _jsonable_event(event: Mapping[str, Any]) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in event.items()}

    @staticmethod
    def _event_from_json(event: Mapping[str, Any]) -> dict[str, Any]:
        return {k: tuple(v) if isinstance(v, list) else v for k, v in event.items()}


def _atomic_write(path: str | os.PathLike[str], write: Any) -> None:
    """Writes through ``write(binary_file)`` into a temporary file beside ``path``, then renames
    it over ``path`` so readers never see a half-written file."""
    path = os.fspath(path)
    directory, name = os.path.split(os.path.abspath(path))
    # open(..., "x") honours the umask, unlike mkstemp's 0600
    tmp = os.path.join(directory, f".{name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "xb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
