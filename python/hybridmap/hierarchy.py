"""Planning through the hierarchy: the topological graph first, then the local grids along it.

A hybrid map answers "how do I get from here to there" in two levels (paper §II-F, §IV: "the
usage of a global graph for global navigation avoids the need for a global metric path-finding
step"): a search over the graph of gateway and area nodes picks the sequence of gateways, then
one local search per grid along it (C++ Dijkstra on that grid's patch) turns it into cells.
:class:`HierarchicalPlanner` does that on any :class:`~hybridmap.mapping.HybridMap` with a
graph — one built by exploration, loaded from a file, or built from ground truth by
:func:`ground_truth_map`.  :class:`GlobalGridPlanner` is the baseline it is measured against:
one Dijkstra over a single dense grid of the whole map (DESIGN §4, §6).  An explored map's
graph only knows the grids the robot entered; :func:`rebuild_topology` derives the graph from
the grids alone first, so every grid the map knows can be planned through.

>>> world = tile_world(World.builtin("office"), 2, 1)   # two office tiles, joined by doors
>>> hmap = ground_truth_map(world)     # or: hmap = HybridMap.load(d); rebuild_topology(hmap)
>>> plan = HierarchicalPlanner(hmap).plan((3.0, 3.0), (45.0, 17.0))
>>> plan.length_m, plan.cells[:3], plan.gateways[:2]

Cells are global (gx, gy); a cell covers [gx * cell, (gx + 1) * cell) x [gy * cell, ...).
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .config import MapConfig
from .mapping import HybridMap
from .topology import TopologicalMap, neighbour_key, opposite_edge
from .world import World

__all__ = [
    "GlobalGridPlanner",
    "HierarchicalPlan",
    "HierarchicalPlanner",
    "default_params",
    "ground_truth_map",
    "build_areas",
    "link_crossings",
    "map_cells",
    "path_length_m",
    "rebuild_topology",
    "sample_queries",
    "tile_world",
]

#: Office-world tile doors (tile frame, metres): the horizontal hallway (y 8.5-10.5) continues
#: through the east/west walls, the vertical hallway (x 11.5-13.5) through the north/south walls.
OFFICE_DOORS_Y: tuple[float, ...] = (9.5,)
OFFICE_DOORS_X: tuple[float, ...] = (12.5,)

#: Cells of the neighbour grids a local search may use beyond its grid's edges (>= 1: the
#: crossing cells lie one cell past the edge).
HALO_CELLS = 1
#: Local searches along the route: "dijkstra" (the paper's; one search yields the costs to every
#: crossing cell of the next gateway) or "astar" (octile heuristic, to one crossing cell chosen on
#: the straight line).
LOCAL_SEARCHES = ("dijkstra", "astar")
#: Weights of the edges between two gateways of one area: "local" (the local path cost between
#: them, one search per gateway when the planner is built) or "euclidean" (straight line between
#: their centres, nothing to compute).
GRAPH_WEIGHTS = ("local", "euclidean")


def default_params(**changes: Any) -> Any:
    """The planner parameters the benchmark uses: robot radius 0.3 m (0.25 m disc + 0.05 m
    safety, as exploration plans), no start escape zone (a plan between two known points must
    not cut through cells without clearance), other weights at their defaults."""
    p = _core.PlannerParams(robot_radius=0.3, start_escape_radius=0.0)
    for k, v in changes.items():
        if not hasattr(p, k):
            raise ValueError(
                f"planner parameter {k!r} does not exist; accepted: fields of PlannerParams"
            )
        setattr(p, k, v)
    p.validate()
    return p


def _copy_params(p: Any, **changes: Any) -> Any:
    q = _core.PlannerParams(
        robot_radius=p.robot_radius, w_turn=p.w_turn, w_obstacle=p.w_obstacle,
        obstacle_influence=p.obstacle_influence, w_edge=p.w_edge, edge_margin=p.edge_margin,
        allow_unknown=p.allow_unknown, start_escape_radius=p.start_escape_radius,
        bucket_queue=p.bucket_queue,
    )  # fmt: skip
    for k, v in changes.items():
        setattr(q, k, v)
    q.validate()
    return q


def path_length_m(cells: np.ndarray, cell_size: float) -> float:
    """Euclidean length (metres) of a polyline through the centres of ``cells`` (k, 2)."""
    c = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    if len(c) < 2:
        return 0.0
    return float(np.hypot(*np.diff(c, axis=0).T).sum() * cell_size)


# ---------------------------------------------------------------------------------- worlds


def tile_world(
    base: World,
    nx: int,
    ny: int,
    doors_x: Sequence[float] = OFFICE_DOORS_X,
    doors_y: Sequence[float] = OFFICE_DOORS_Y,
    door_width: float = 1.2,
    wall_depth: float = 0.25,
    name: str | None = None,
) -> World:
    """``base`` repeated ``nx`` x ``ny`` times, with doors cut through the shared walls so the
    tiles connect: on every vertical seam a door of ``door_width`` centred at each tile-frame y
    of ``doors_y``, on every horizontal seam one at each x of ``doors_x`` (defaults: where the
    built-in office's hallways meet its outer walls).  A door clears the pixels within
    ``wall_depth`` metres of the seam on both sides."""
    for what, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"{what} = {v!r} is invalid; accepted: an integer >= 1")
    if not (math.isfinite(door_width) and door_width > 0):
        raise ValueError(f"door_width = {door_width!r} is invalid; accepted: a finite number > 0")
    occ = np.array(base.occupancy, dtype=bool)
    h, w = occ.shape
    rx, ry = base.res_x, base.res_y
    tile_w, tile_h = w * rx, h * ry
    big = np.tile(occ, (ny, nx))
    half_c, half_r = round(wall_depth / rx), round(wall_depth / ry)
    for i in range(1, nx):  # vertical seams at x = i * tile_w
        c = i * w
        for j in range(ny):
            for yd in doors_y:
                r0 = round((j * tile_h + yd - door_width / 2) / ry)
                r1 = round((j * tile_h + yd + door_width / 2) / ry)
                big[max(r0, 0) : r1, c - half_c : c + half_c] = False
    for j in range(1, ny):  # horizontal seams at y = j * tile_h
        r = j * h
        for i in range(nx):
            for xd in doors_x:
                c0 = round((i * tile_w + xd - door_width / 2) / rx)
                c1 = round((i * tile_w + xd + door_width / 2) / rx)
                big[r - half_r : r + half_r, max(c0, 0) : c1] = False
    return World.from_array(
        big, res_x=rx, res_y=ry, origin=base.origin, name=name or f"{base.name}_{nx}x{ny}"
    )


def map_cells(world: World, cell_size: float) -> tuple[np.ndarray, tuple[int, int]]:
    """The world's occupancy at map resolution: (bool array rows = y, origin cell).

    A cell is occupied if any world pixel overlapping it is occupied (conservative), free
    otherwise; the array covers every cell that overlaps the raster."""
    occ = np.asarray(world.occupancy, dtype=bool)
    x0, y0, x1, y1 = world.bounds
    gx0, gy0 = math.floor(x0 / cell_size), math.floor(y0 / cell_size)
    gx1, gy1 = math.ceil(x1 / cell_size), math.ceil(y1 / cell_size)

    def ranges(g0: int, g1: int, o: float, res: float, n: int) -> tuple[np.ndarray, np.ndarray]:
        a = np.arange(g0, g1, dtype=np.float64) * cell_size
        lo = np.floor((a - o) / res + 1e-9).astype(np.int64)
        hi = np.ceil((a + cell_size - o) / res - 1e-9).astype(np.int64)
        return np.clip(lo, 0, n), np.clip(hi, 0, n)

    # any-occupied over the overlapped pixel ranges, by prefix sums: columns, then rows
    clo, chi = ranges(gx0, gx1, x0, world.res_x, occ.shape[1])
    cs = np.zeros((occ.shape[0], occ.shape[1] + 1), dtype=np.int32)
    np.cumsum(occ, axis=1, out=cs[:, 1:])
    cols = (cs[:, chi] - cs[:, clo]) > 0
    rlo, rhi = ranges(gy0, gy1, y0, world.res_y, occ.shape[0])
    rs = np.zeros((cols.shape[0] + 1, cols.shape[1]), dtype=np.int32)
    np.cumsum(cols, axis=0, out=rs[1:, :])
    cells = (rs[rhi, :] - rs[rlo, :]) > 0
    return cells, (gx0, gy0)


# ---------------------------------------------------------------------------------- patches


class _PatchSource:
    """Grid patches for planning: grid + ``halo`` usable cells, plus an outer ring of
    ``ring`` cells whose occupied cells are kept (so clearance inside is exact, as on the dense
    map) and whose other cells are made unknown (so no path enters it)."""

    def __init__(self, hmap: HybridMap, halo: int, radius: float) -> None:
        self.sg = hmap.supergrid
        self.model = hmap.model
        self.n = int(hmap.config.grid_cells)
        self.cell = float(hmap.config.cell_size)
        self.halo = int(halo)
        # obstacles within the radius (floor(radius / cell) cells) decide traversability, and
        # occupied cells next to a move decide the corner rule (1 cell)
        self.ring = max(1, int(math.floor(radius / self.cell + 1e-6)))
        self.pad = self.halo + self.ring
        side = self.n + 2 * self.pad
        band = np.ones((side, side), dtype=bool)
        band[self.ring : side - self.ring, self.ring : side - self.ring] = False
        self.band = band
        self.occ_threshold = float(self.model.occupied_threshold)
        self.rect = (self.pad, self.pad, self.n, self.n)

    def patch(self, key: tuple[int, int]) -> tuple[np.ndarray, tuple[int, int]]:
        arr, origin = self.sg.grid_patch(key, self.pad)
        arr = np.asarray(arr)
        if not arr.flags.writeable:
            arr = arr.copy()
        arr[self.band & (arr <= self.occ_threshold)] = 0.0
        return arr, (int(origin[0]), int(origin[1]))

    def planner(
        self, key: tuple[int, int], params: Any, edge_penalty: bool
    ) -> tuple[Any, tuple[int, int]]:
        arr, origin = self.patch(key)
        rect = self.rect if edge_penalty else None
        pl = _core.LocalPlanner(
            arr, origin, self.cell, params, rect, self.model.p_free, self.model.p_occupied
        )
        return pl, origin


def _gateway_lines(
    n: int, key: tuple[int, int], edge: str, first: int, last: int
) -> tuple[np.ndarray, np.ndarray]:
    """(inner, outer) global cells (k, 2) of a gateway: its edge cells inside the grid and the
    cells just across the edge, in the neighbour grid."""
    ix, iy = key
    s = np.arange(first, last + 1, dtype=np.int64)
    if edge in ("N", "S"):
        gx = ix * n + s
        gin = iy * n + (n - 1 if edge == "N" else 0)
        gout = gin + (1 if edge == "N" else -1)
        inner = np.stack([gx, np.full_like(gx, gin)], axis=1)
        outer = np.stack([gx, np.full_like(gx, gout)], axis=1)
    else:
        gy = iy * n + s
        gin = ix * n + (n - 1 if edge == "E" else 0)
        gout = gin + (1 if edge == "E" else -1)
        inner = np.stack([np.full_like(gy, gin), gy], axis=1)
        outer = np.stack([np.full_like(gy, gout), gy], axis=1)
    return inner, outer


# ---------------------------------------------------------------------------------- ground truth


def ground_truth_map(
    world: World,
    config: MapConfig | None = None,
    params: Any = None,
    halo: int = HALO_CELLS,
    crossings: bool = True,
) -> HybridMap:
    """The fully known hybrid map of ``world``, with the topology exploration would leave.

    Grids: every cell at ``config.cell_size`` that overlaps the world, occupied
    (``clamp_max`` log-odds) if any world pixel in it is occupied, else free (``clamp_min``);
    cells of the grids beyond the world stay unknown.  Topology (:func:`rebuild_topology`):
    gateways of every grid (``HybridMap.update_gateways``, which also links the passages),
    crossed passages where the span heuristic missed one (``crossings``, :func:`link_crossings`),
    then one area node per connected component of traversable cells (robot radius
    ``params.robot_radius``) of each grid's planning patch (the grid plus ``halo`` cells) that
    holds a cell of the grid, linked to the gateways whose edge cells or crossing cells the
    component holds.  Components are found by C++ searches from unvisited traversable cells.
    Areas are placed at their cell of greatest clearance and have no frontiers; there is no
    current area.
    """
    hmap = HybridMap(config or MapConfig())
    params = default_params() if params is None else params
    n = hmap.config.grid_cells
    c = hmap.config.cell_size
    occ, (gx0, gy0) = map_cells(world, c)
    kx0, ky0 = gx0 // n, gy0 // n
    kx1, ky1 = (gx0 + occ.shape[1] - 1) // n, (gy0 + occ.shape[0] - 1) // n
    # one dense log-odds block aligned to the grids, unknown beyond the world
    block = np.zeros(((ky1 - ky0 + 1) * n, (kx1 - kx0 + 1) * n), dtype=np.float32)
    ox, oy = gx0 - kx0 * n, gy0 - ky0 * n
    block[oy : oy + occ.shape[0], ox : ox + occ.shape[1]] = np.where(
        occ, np.float32(hmap.model.clamp_max), np.float32(hmap.model.clamp_min)
    )
    keys = [(kx, ky) for ky in range(ky0, ky1 + 1) for kx in range(kx0, kx1 + 1)]
    for kx, ky in keys:
        sub = block[(ky - ky0) * n : (ky - ky0 + 1) * n, (kx - kx0) * n : (kx - kx0 + 1) * n]
        hmap.supergrid.grid_array((kx, ky), True)[:] = sub
    rebuild_topology(hmap, params, halo, crossings)
    return hmap


def rebuild_topology(
    hmap: HybridMap, params: Any = None, halo: int = HALO_CELLS, crossings: bool = True
) -> TopologicalMap:
    """Replaces ``hmap.graph`` by the topology its grids imply, as a robot that had entered
    every grid would have left it: gateways of every grid (with passages), crossed passages
    where the span heuristic missed a traversable one (:func:`link_crossings`), one area node
    per traversable component of each grid's patch (:func:`build_areas`).

    Exploration detects a grid's gateways only when the robot enters or leaves it, so a saved
    map's graph may lack the grids it only saw from outside; rebuilding first lets
    :class:`HierarchicalPlanner` plan through everything the grids know.  Returns the new graph.
    """
    hmap.graph = TopologicalMap(
        match_tolerance=hmap.graph.match_tolerance, update_tolerance=hmap.graph.update_tolerance
    )
    for key in _grid_keys(hmap):
        hmap.update_gateways(key)
    if crossings:
        link_crossings(hmap, params, halo)
    build_areas(hmap, params, halo)
    return hmap.graph


def _grid_keys(hmap: HybridMap) -> list[tuple[int, int]]:
    return sorted((int(k[0]), int(k[1])) for k in hmap.supergrid.keys())


def link_crossings(hmap: HybridMap, params: Any = None, halo: int = HALO_CELLS) -> int:
    """Links facing gateways that the span heuristic left apart but a robot can drive through.

    Gateway detection looks ``lookahead`` cells past each grid's own edge row, so when a wall
    runs parallel to an edge just beyond the look-ahead of one side only, the two sides'
    spans differ by more than the passage tolerance (e.g. one side spans a whole room, the
    other only the door in the wall) and ``update_gateways`` links no passage.  An exploring
    robot that drives through records the passage (``TopologicalMap.add_crossing``); on a
    known map the same is done where, inside the overlap of the two spans, a cell on each side
    of the edge is traversable.  Returns the number of passages added."""
    params = default_params() if params is None else params
    src = _PatchSource(hmap, halo, params.robot_radius)
    g = hmap.graph
    n = src.n
    added = 0
    for key in _grid_keys(hmap):
        todo = []
        for a in g.gateways_in(key):
            da = g.graph.nodes[a]
            if da["edge"] not in ("N", "E") or g.counterpart(a) is not None:
                continue
            other = neighbour_key(key, da["edge"])
            for b in g.gateways_in(other):
                db = g.graph.nodes[b]
                if db["edge"] != opposite_edge(da["edge"]) or g.counterpart(b) is not None:
                    continue
                lo, hi = max(da["first"], db["first"]), min(da["last"], db["last"])
                if lo <= hi:
                    todo.append((a, b, lo, hi))
        if not todo:
            continue
        pl, origin = src.planner(key, _copy_params(params, w_turn=0.0), False)
        trav = np.asarray(pl.traversable) != 0
        for a, b, lo, hi in todo:
            inner, outer = _gateway_lines(n, key, g.graph.nodes[a]["edge"], lo, hi)
            ok = (
                trav[inner[:, 1] - origin[1], inner[:, 0] - origin[0]]
                & trav[outer[:, 1] - origin[1], outer[:, 0] - origin[0]]
            )
            if (
                ok.any()
                and g.counterpart(a) is None
                and g.counterpart(b) is None
                and g.add_crossing(a, b)
            ):
                added += 1
    return added


def build_areas(
    hmap: HybridMap, params: Any = None, halo: int = HALO_CELLS
) -> dict[tuple[int, int], int]:
    """Adds one area node per traversable component of every grid's patch (see
    :func:`ground_truth_map`); gateways must be detected already.  Returns the number of
    components per grid."""
    params = default_params() if params is None else params
    comp_params = _copy_params(params, w_turn=0.0, start_escape_radius=0.0)
    src = _PatchSource(hmap, halo, params.robot_radius)
    g = hmap.graph
    n, pad, cell = src.n, src.pad, src.cell
    inside = np.zeros((n + 2 * pad, n + 2 * pad), dtype=bool)
    inside[pad : pad + n, pad : pad + n] = True
    counts: dict[tuple[int, int], int] = {}
    for key in _grid_keys(hmap):
        pl, origin = src.planner(key, comp_params, False)
        trav = np.asarray(pl.traversable, dtype=bool)
        labels = np.full(trav.shape, -1, dtype=np.int32)
        todo = trav & inside
        ncomp = 0
        while todo.any():
            r, col = divmod(int(np.argmax(todo)), trav.shape[1])
            pl.search((origin[0] + col, origin[1] + r))
            comp = np.isfinite(np.asarray(pl.costs()))
            labels[comp] = ncomp
            todo &= ~comp
            ncomp += 1
        counts[key] = ncomp
        if ncomp == 0:
            continue
        reach: list[list[str]] = [[] for _ in range(ncomp)]
        for gw in g.gateways_in(key):
            d = g.graph.nodes[gw]
            inner, outer = _gateway_lines(n, key, d["edge"], d["first"], d["last"])
            cells = np.concatenate([inner, outer]) - np.array(origin)
            found = np.unique(labels[cells[:, 1], cells[:, 0]])
            for lab in found[found >= 0]:
                reach[int(lab)].append(gw)
        clear = np.where(labels >= 0, np.asarray(pl.clearance), -1.0)
        clear[~inside] = -1.0
        for lab in range(ncomp):
            k = int(np.argmax(np.where(labels == lab, clear, -1.0)))
            r, col = divmod(k, trav.shape[1])
            if clear.flat[k] < 0:  # the component holds no grid cell (cannot happen: seeded inside)
                continue
            xy = ((origin[0] + col + 0.5) * cell, (origin[1] + r + 0.5) * cell)
            area = g.enter_grid(key, xy, None, reach[lab])
            g.set_frontiers(area, False)
    g.set_current(None)
    return counts


# ---------------------------------------------------------------------------------- planners


@dataclass
class HierarchicalPlan:
    """A plan through the hierarchy.

    ``cells``: (k, 2) int64 global cells from start to goal, 8-adjacent steps; ``length_m``:
    Euclidean length along them; ``cost``: sum of the local searches' costs; ``gateways``: the
    gateway nodes of the graph route in order; ``grids``: the grid of each local search along it;
    ``timings``: seconds spent in ``graph`` (the graph search), ``local`` (patch extraction,
    planner construction, searches, paths) and ``total``; ``searches``: local searches run.
    """

    cells: np.ndarray
    length_m: float
    cost: float
    gateways: list[str]
    grids: list[tuple[int, int]]
    timings: dict[str, float] = field(default_factory=dict)
    searches: int = 0


class HierarchicalPlanner:
    """Plans between two points of a hybrid map: graph first, then the grids along the route.

    1. One local Dijkstra from the goal and one from the start over their grids' patches give
       the true cost between each of them and every gateway of its grid it reaches.
    2. A* over the gateway graph — the map's ``passage`` edges, and a directed edge a -> b
       between every two gateways linked to one area node (enter through a, leave through b) —
       from a virtual start linked to the gateways the start reaches, to a virtual goal.  Each
       gateway has a crossing point (the traversable cell of its edge line nearest its centre);
       with ``weights="local"`` an edge a -> b weighs the local path cost between the crossing
       points (one search per gateway when the planner is built), with ``"euclidean"`` the
       straight line between them.
    3. Along the route, one local search per grid from the cell where the path entered it to a
       crossing cell of the route's next gateway (a cell just across the edge, in the next
       grid), where the next search starts.  With ``local="dijkstra"`` (the paper's) the search
       yields the cost of every crossing cell at once and the one of least cost + straight-line
       distance to the gateway after it (or the goal) is taken; with ``"astar"`` the traversable
       crossing cell on the shortest straight line is chosen first and A* (octile heuristic)
       plans to it.  The start search serves the first grid and the goal search, reversed, the
       last.

    The gateway graph is derived from the map's graph once, at construction (``index_time``):
    rebuild the planner after the map changes.  Patches are the grid plus ``halo`` cells of its
    neighbours, with the clearance the dense map has (see ``_PatchSource``), so every plan is a
    legal path on the dense map.  ``edge_penalty`` applies ``params.w_edge`` near the grid's
    edges, as the local planner does in exploration (paper §II-E).
    """

    def __init__(
        self,
        hmap: HybridMap,
        params: Any = None,
        halo: int = HALO_CELLS,
        edge_penalty: bool = True,
        local: str = "dijkstra",
        weights: str = "local",
    ) -> None:
        if weights not in GRAPH_WEIGHTS:
            raise ValueError(
                f"weights = {weights!r} is invalid; accepted: one of {', '.join(GRAPH_WEIGHTS)}"
            )
        self.weights = weights
        if local not in LOCAL_SEARCHES:
            raise ValueError(
                f"local = {local!r} is invalid; accepted: one of {', '.join(LOCAL_SEARCHES)}"
            )
        self.local = local
        if isinstance(halo, bool) or not isinstance(halo, int) or halo < 1:
            raise ValueError(
                f"halo = {halo!r} is invalid; accepted: an integer >= 1 "
                "(crossing cells lie 1 cell past the edge)"
            )
        self.hmap = hmap
        self.params = default_params() if params is None else params
        self.edge_penalty = bool(edge_penalty)
        self.src = _PatchSource(hmap, halo, self.params.robot_radius)
        self.n = self.src.n
        self.cell = self.src.cell
        t0 = time.perf_counter()
        self._build_index()
        self.index_time = time.perf_counter() - t0

    # ------------------------------------------------------------------ index

    def _build_index(self) -> None:
        """Gateway graph: passages from the map, and directed edges a -> b between two gateways
        of one area (enter the grid through a, leave it through b).  Each gateway is given a
        crossing point: a traversable cell of its edge line nearest its centre (``p_in``) and
        the cell across the edge from it (``p_out``), so the graph's costs are costs of real
        paths, not of points that slide along a long gateway."""
        g = self.hmap.graph
        nodes = g.gateway_nodes()
        self.ids = nodes
        self.idx = {node: i for i, node in enumerate(nodes)}
        m = len(nodes)
        self.centre = np.zeros((m, 2))
        self.grid: list[tuple[int, int]] = []
        self.inner: list[np.ndarray] = []
        self.outer: list[np.ndarray] = []
        self.by_grid: dict[tuple[int, int], list[int]] = {}
        for i, node in enumerate(nodes):
            d = g.graph.nodes[node]
            key = (int(d["grid"][0]), int(d["grid"][1]))
            self.centre[i] = (d["x"], d["y"])
            inner, outer = _gateway_lines(self.n, key, d["edge"], d["first"], d["last"])
            self.grid.append(key)
            self.inner.append(inner)
            self.outer.append(outer)
            self.by_grid.setdefault(key, []).append(i)
        # crossing points (index along the line; -1: no traversable crossing)
        self.point = np.full(m, -1, dtype=np.int64)
        pairs: dict[int, set[int]] = {}
        for area in g.area_nodes():
            gws = [self.idx[x] for x in g.linked_gateways(area)]
            for a in gws:
                pairs.setdefault(a, set()).update(b for b in gws if b != a)
        adj: list[dict[int, float]] = [dict() for _ in range(m)]
        for key, members in self.by_grid.items():
            pl, org = self.src.planner(key, self.params, self.edge_penalty)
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
            if self.weights == "euclidean":
                for a in members:
                    if self.point[a] < 0:
                        continue
                    pa = self._xy(self.inner[a][self.point[a]])
                    for b in pairs.get(a, ()):
                        if self.point[b] >= 0:
                            adj[a][b] = float(
                                np.hypot(*(pa - self._xy(self.outer[b][self.point[b]])))
                            )
            else:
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
        # a passage a -> b: from the cell across a's edge to b's crossing point
        for u, v, d in g.graph.edges(data=True):
            if d["kind"] == "passage":
                a, b = self.idx[u], self.idx[v]
                if self.point[a] >= 0 and self.point[b] >= 0:
                    pa_in, pa_out = self._points(a)
                    pb_in, pb_out = self._points(b)
                    adj[a][b] = float(np.hypot(*(pa_out - pb_in)))
                    adj[b][a] = float(np.hypot(*(pb_out - pa_in)))
        # A* heuristic: every edge leaving a gateway starts within one cell of its crossing
        # point and weighs at least the straight line it spans
        self.point_xy = np.full((m, 2), np.nan)
        for i in range(m):
            if self.point[i] >= 0:
                self.point_xy[i] = self._points(i)[0]
        self.adj = [list(a.items()) for a in adj]

    def _xy(self, cell: np.ndarray) -> np.ndarray:
        return (np.asarray(cell, dtype=np.float64) + 0.5) * self.cell

    def _points(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of gateway i's crossing point (inner) and of the cell across the edge."""
        k = int(self.point[i])
        return self._xy(self.inner[i][k]), self._xy(self.outer[i][k])

    # ------------------------------------------------------------------ planning

    def key_of_cell(self, cell: tuple[int, int]) -> tuple[int, int]:
        return (cell[0] // self.n, cell[1] // self.n)

    def plan(self, start_xy: Sequence[float], goal_xy: Sequence[float]) -> HierarchicalPlan | None:
        """Plan between two world points (metres); None if no route exists through the graph."""
        sg = self.hmap.supergrid
        s = sg.world_to_cell(float(start_xy[0]), float(start_xy[1]))
        t = sg.world_to_cell(float(goal_xy[0]), float(goal_xy[1]))
        return self.plan_cells((int(s[0]), int(s[1])), (int(t[0]), int(t[1])))

    def plan_cells(self, start: tuple[int, int], goal: tuple[int, int]) -> HierarchicalPlan | None:
        """Plan between two global cells; None if the start or goal is not traversable or no
        route exists through the graph."""
        t_start = time.perf_counter()
        start = (int(start[0]), int(start[1]))
        goal = (int(goal[0]), int(goal[1]))
        t_local = 0.0
        searches = 0
        planners: dict[tuple[int, int], tuple[Any, tuple[int, int]]] = {}

        def planner_for(key: tuple[int, int]) -> tuple[Any, tuple[int, int]]:
            if key not in planners:
                planners[key] = self.src.planner(key, self.params, self.edge_penalty)
            return planners[key]

        def costs_at(costs: np.ndarray, origin: tuple[int, int], cells: np.ndarray) -> np.ndarray:
            return costs[cells[:, 1] - origin[1], cells[:, 0] - origin[0]]

        # 1. searches from the goal and from the start in their grids (the goal first: when
        # both lie in one grid the planner is shared and must end up holding the start search)
        t0 = time.perf_counter()
        ks, kt = self.key_of_cell(start), self.key_of_cell(goal)
        pl_t, org_t = planner_for(kt)
        pl_t.search(goal)
        cost_t = np.asarray(pl_t.costs())
        goal_edges: dict[int, float] = {}
        for i in self.by_grid.get(kt, []):
            if self.point[i] >= 0:
                p = self.inner[i][self.point[i]]
                m = float(cost_t[p[1] - org_t[1], p[0] - org_t[0]])
                if math.isfinite(m):
                    goal_edges[i] = m
        pl_s, org_s = planner_for(ks)
        # the start search serves every gateway of its grid (and the goal if it lies there)
        stops = [self.outer[i] for i in self.by_grid.get(ks, [])]
        if ks == kt:
            stops.append(np.array([goal], dtype=np.int64))
        pl_s.search(start, np.concatenate(stops) if stops else None)
        cost_s = np.asarray(pl_s.costs())
        searches += 2
        start_edges: list[tuple[int, float]] = []
        for i in self.by_grid.get(ks, []):
            if self.point[i] >= 0:
                p = self.outer[i][self.point[i]]
                m = float(cost_s[p[1] - org_s[1], p[0] - org_s[0]])
                if math.isfinite(m):
                    start_edges.append((i, m))
        direct = math.inf
        if ks == kt:
            direct = float(cost_s[goal[1] - org_s[1], goal[0] - org_s[0]])
        t_local += time.perf_counter() - t0

        # 2. the graph search
        t0 = time.perf_counter()
        route = self._route(start_edges, goal_edges, direct, goal)
        t_graph = time.perf_counter() - t0
        if route is None:
            return None

        # 3. local searches along the route
        t0 = time.perf_counter()
        exits = [i for i, j in zip(route, route[1:]) if self.grid[i] != self.grid[j]]
        pieces: list[np.ndarray] = []
        total_cost = 0.0
        grids: list[tuple[int, int]] = []
        entry = start
        goal_xy = (np.array(goal, dtype=np.float64) + 0.5) * self.cell
        astar = self.local == "astar"
        for n_exit, i in enumerate(exits):
            key = self.grid[i]
            target = self.centre[exits[n_exit + 1]] if n_exit + 1 < len(exits) else goal_xy
            cand = self.outer[i]
            cxy = (cand + 0.5) * self.cell
            to_target = np.hypot(cxy[:, 0] - target[0], cxy[:, 1] - target[1])
            if n_exit == 0:  # the start search serves the first grid
                pl, org = pl_s, org_s
                c = costs_at(cost_s, org_s, cand)
                score = c + to_target
            elif not astar:
                pl, org = planner_for(key)
                pl.search(entry, cand)
                searches += 1
                c = costs_at(np.asarray(pl.costs()), org, cand)
                score = c + to_target
            else:  # aim at the crossing cell on the straight line entry -> cell -> target
                pl, org = planner_for(key)
                trav = np.asarray(pl.traversable)[cand[:, 1] - org[1], cand[:, 0] - org[0]] != 0
                ex = (np.array(entry, dtype=np.float64) + 0.5) * self.cell
                score = np.where(
                    trav, np.hypot(cxy[:, 0] - ex[0], cxy[:, 1] - ex[1]) + to_target, np.inf
                )
            k = int(np.argmin(score))
            if not math.isfinite(score[k]):
                return None
            exit_cell = (int(cand[k, 0]), int(cand[k, 1]))
            if astar and n_exit > 0:
                cost, piece = pl.plan_astar(entry, exit_cell)
                searches += 1
                if not math.isfinite(cost):
                    return None
            else:
                cost, piece = float(c[k]), pl.path(exit_cell)
            total_cost += float(cost)
            grids.append(key)
            piece = np.asarray(piece)
            pieces.append(piece if not pieces else piece[1:])
            entry = exit_cell
        if self.key_of_cell(entry) != kt:
            return None
        pl, org = planner_for(kt)
        if not exits:  # start and goal in one grid: the start search holds the path
            cost, piece = float(pl_s.cost(goal)), np.asarray(pl_s.path(goal))
        elif pl.start == goal:  # the goal search is intact: its path to the entry, reversed
            cost, piece = float(pl.cost(entry)), np.asarray(pl.path(entry))[::-1]
        elif astar:
            cost, piece = pl.plan_astar(entry, goal)
            piece = np.asarray(piece)
            searches += 1
        else:
            pl.search(entry, [goal])
            searches += 1
            cost, piece = float(pl.cost(goal)), np.asarray(pl.path(goal))
        if len(piece) == 0 or not math.isfinite(cost):
            return None
        grids.append(kt)
        total_cost += float(cost)
        pieces.append(piece if not pieces else piece[1:])
        cells = np.ascontiguousarray(np.concatenate(pieces), dtype=np.int64)
        t_local += time.perf_counter() - t0
        total = time.perf_counter() - t_start
        return HierarchicalPlan(
            cells=cells,
            length_m=path_length_m(cells, self.cell),
            cost=total_cost,
            gateways=[self.ids[i] for i in route],
            grids=grids,
            timings={"graph": t_graph, "local": t_local, "total": total},
            searches=searches,
        )

    def _route(
        self,
        start_edges: list[tuple[int, float]],
        goal_edges: dict[int, float],
        direct: float,
        goal: tuple[int, int],
    ) -> list[int] | None:
        """A* over gateway indices from a virtual start to a virtual goal; [] for the direct
        path inside one grid, None if the goal is unreachable.  The heuristic (straight line
        from the crossing point to the goal, less one cell) is admissible; nodes are reopened
        when a cheaper way to them turns up, so the route is the graph's optimum."""
        gx, gy = (goal[0] + 0.5) * self.cell, (goal[1] + 0.5) * self.cell
        d_goal = np.hypot(self.point_xy[:, 0] - gx, self.point_xy[:, 1] - gy) - self.cell
        h = np.nan_to_num(np.maximum(0.0, d_goal), nan=0.0).tolist()
        dist: dict[int, float] = {}
        parent: dict[int, int] = {}
        heap: list[tuple[float, float, int]] = []
        for i, w in start_edges:
            if w < dist.get(i, math.inf):
                dist[i] = w
                parent[i] = -1
                heapq.heappush(heap, (w + h[i], w, i))
        best, best_last = direct, -1
        adj = self.adj
        while heap:
            f, d, u = heapq.heappop(heap)
            if f >= best:
                break
            if d > dist[u]:
                continue
            gw = goal_edges.get(u)
            if gw is not None and d + gw < best:
                best, best_last = d + gw, u
            for v, w in adj[u]:
                nd = d + w
                if nd < dist.get(v, math.inf):
                    dist[v] = nd
                    parent[v] = u
                    heapq.heappush(heap, (nd + h[v], nd, v))
        if not math.isfinite(best):
            return None
        route: list[int] = []
        u = best_last
        while u != -1:
            route.append(u)
            u = parent[u]
        route.reverse()
        return route


class GlobalGridPlanner:
    """The baseline: one Dijkstra over a single dense grid of the whole map (DESIGN §4), with
    the same cost as the local planner but no grid-edge term (there are no grids).

    ``construct_time`` is the planner's construction (dense export, distance transform,
    traversability); :meth:`plan_cells` returns the path and times the search."""

    def __init__(self, hmap: HybridMap, params: Any = None) -> None:
        t0 = time.perf_counter()
        self.params = _copy_params(default_params() if params is None else params, w_edge=0.0)
        arr, origin = hmap.supergrid.export_dense()
        self.origin = (int(origin[0]), int(origin[1]))
        self.cell = float(hmap.config.cell_size)
        m = hmap.model
        self.planner = _core.LocalPlanner(
            arr, self.origin, self.cell, self.params, None, m.p_free, m.p_occupied
        )
        self.construct_time = time.perf_counter() - t0
        self.search_time = 0.0

    def plan_cells(self, start: tuple[int, int], goal: tuple[int, int]) -> tuple[np.ndarray, float]:
        """(cells (k, 2), cost) of the least-cost path; an empty path and inf if unreachable."""
        t0 = time.perf_counter()
        self.planner.search((int(start[0]), int(start[1])))
        path = np.asarray(self.planner.path((int(goal[0]), int(goal[1]))))
        self.search_time = time.perf_counter() - t0
        return path, float(self.planner.cost((int(goal[0]), int(goal[1]))))

    def astar_cells(
        self, start: tuple[int, int], goal: tuple[int, int]
    ) -> tuple[np.ndarray, float]:
        """The same optimum by A* (octile heuristic); ``search_time`` is set to its time."""
        t0 = time.perf_counter()
        cost, path = self.planner.plan_astar(
            (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
        )
        self.search_time = time.perf_counter() - t0
        return np.asarray(path), float(cost)

    def traversable_mask(self) -> np.ndarray:
        """Bool array (rows = y) of the traversable cells, origin ``self.origin``."""
        return np.asarray(self.planner.traversable, dtype=bool)

    def path_cost(self, cells: np.ndarray) -> float:
        """Cost of walking ``cells`` under this planner's cost (inf if a step is illegal)."""
        return float(self.planner.path_cost(np.asarray(cells, dtype=np.int64)))


def sample_queries(
    planner: GlobalGridPlanner,
    count: int,
    seed: int = 0,
    min_distance: float = 0.0,
    grid_cells: int | None = None,
) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """``count`` seeded (start, goal) cell pairs, both traversable and connected to the
    traversable cell of greatest clearance (so every pair is reachable), at least
    ``min_distance`` metres apart and, when ``grid_cells`` is given, in different grids."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count = {count!r} is invalid; accepted: an integer >= 1")
    pl = planner.planner
    trav = np.asarray(pl.traversable) != 0
    if not trav.any():
        raise ValueError("the map has no traversable cell; accepted: a map with free space")
    clear = np.where(trav, np.asarray(pl.clearance), -1.0)
    r, c = divmod(int(np.argmax(clear)), trav.shape[1])
    ox, oy = planner.origin
    pl.search((ox + c, oy + r))
    ys, xs = np.nonzero(np.isfinite(np.asarray(pl.costs())))
    cells = np.stack([xs + ox, ys + oy], axis=1).astype(np.int64)
    rng = np.random.default_rng(seed)
    out: list[tuple[tuple[int, int], tuple[int, int]]] = []
    for _ in range(1000):
        a = cells[rng.integers(len(cells), size=4096)]
        b = cells[rng.integers(len(cells), size=4096)]
        ok = np.hypot(*(a - b).T) * planner.cell >= min_distance
        if grid_cells is not None:
            ok &= np.any(a // grid_cells != b // grid_cells, axis=1)
        for i in np.flatnonzero(ok)[: count - len(out)]:
            out.append(((int(a[i, 0]), int(a[i, 1])), (int(b[i, 0]), int(b[i, 1]))))
        if len(out) == count:
            return out
    raise ValueError(
        f"min_distance = {min_distance} m leaves too few pairs; accepted: a distance that "
        "random pairs of the map's free space reach"
    )
