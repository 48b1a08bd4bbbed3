"""Known maps to plan on, and the global-grid baseline the hierarchical planner is measured against.

A hybrid map answers "how do I get from here to there" in two levels (paper §II-F, §IV: "the
usage of a global graph for global navigation avoids the need for a global metric path-finding
step"): a search over the graph of gateway and area nodes picks the sequence of gateways, then
one local search per grid along it (C++ Dijkstra on that grid's patch) turns it into cells.
:class:`~hybridmap.planning.HierarchicalPlanner` (re-exported here; the explorer's own planner)
does that on any :class:`~hybridmap.mapping.HybridMap` with a graph — one built by exploration, loaded from a file, or built from ground truth by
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

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core
from .config import MapConfig
from .mapping import HybridMap
from .planning.hierarchical import HierarchicalPlan, HierarchicalPlanner
from .planning.patches import (
    HALO_CELLS,
    PatchSource,
    copy_params,
    default_params,
    gateway_lines,
    path_length_m,
)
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
    src = PatchSource(hmap, halo, params.robot_radius)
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
        pl, origin = src.planner(key, copy_params(params, w_turn=0.0), False)
        trav = np.asarray(pl.traversable) != 0
        for a, b, lo, hi in todo:
            inner, outer = gateway_lines(n, key, g.graph.nodes[a]["edge"], lo, hi)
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
    comp_params = copy_params(params, w_turn=0.0, start_escape_radius=0.0)
    src = PatchSource(hmap, halo, params.robot_radius)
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
            inner, outer = gateway_lines(n, key, d["edge"], d["first"], d["last"])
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


class GlobalGridPlanner:
    """The baseline: one Dijkstra over a single dense grid of the whole map (DESIGN §4), with
    the same cost as the local planner but no grid-edge term (there are no grids).

    ``construct_time`` is the planner's construction (dense export, distance transform,
    traversability); :meth:`plan_cells` returns the path and times the search."""

    def __init__(self, hmap: HybridMap, params: Any = None) -> None:
        t0 = time.perf_counter()
        self.params = copy_params(default_params() if params is None else params, w_edge=0.0)
        arr, origin = hmap.supergrid.export_dense()
        self.origin = (int(origin[0]), int(origin[1]))
        self.cell = float(hmap.config.cell_size)
        m = hmap.model
        self.planner = _core.LocalPlanner(arr, self.origin, self.cell, self.params, None, m)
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
