"""Pictures of the hybrid map (matplotlib, Agg, no pyplot state).

* :func:`plot_map` — the metric map with grid boundaries, the topological graph on top and the
  robot's trajectory, in the style of the paper's Figs. 5 and 6.
* :func:`plot_topology` — the graph alone at the nodes' world positions, as in Fig. 7.

Both write their image atomically (temporary file in the same directory, then ``os.replace``),
so a reader never sees a half-written picture.  ``graph`` may be a
:class:`hybridmap.topology.TopologicalMap`, a ``networkx.Graph`` with the same node attributes,
or None.
"""

from __future__ import annotations

import math
import os
import uuid
from collections.abc import Iterable, Sequence
from typing import Any

import networkx as nx
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .config import MapConfig
from .edges import EDGES, along_axis, edge_step

__all__ = ["plot_map", "plot_topology", "FIGSIZE", "DPI"]

#: Figure size in inches and resolution: 1500 x 1200 pixels.
FIGSIZE: tuple[float, float] = (10.0, 8.0)
DPI: int = 150

# Cell colours (RGB): unknown mid-grey, free white, occupied black, in-between light grey.
_UNKNOWN = (0.60, 0.60, 0.60)
_FREE = (1.0, 1.0, 1.0)
_OCCUPIED = (0.0, 0.0, 0.0)
_UNCERTAIN = (0.80, 0.80, 0.80)

_GRID = "#3f6fb5"
_WORLD = "#17becf"
_AREA = "#f57c00"
_AREA_FRONTIER = "#ffe135"
_AREA_EDGE = "#6d3b00"
_GATEWAY = "#2e7d32"
_AG_EDGE = "#8d5a24"
_PASSAGE = "#d81b60"
_TRAJECTORY = "#1e88e5"
_START = "#43a047"
_END = "#e53935"
_UNSEEN = "#e040fb"  # reachable by the robot's disc but never marked free (coverage_reachable)


# ------------------------------------------------------------------------------ public API


def plot_map(
    path: str | os.PathLike[str],
    logodds: Any,
    origin_cell: Sequence[int],
    cell_size: float,
    grid_cells: int | None,
    graph: Any = None,
    trajectory: Any = None,
    p_free: float = MapConfig.p_free,
    p_occupied: float = MapConfig.p_occupied,
    title: str | None = None,
    world_occupancy: Any = None,
    *,
    grid_keys: Iterable[Sequence[int]] | None = None,
    label_grids: bool = True,
    frontiers_left: tuple[Sequence[Any], Sequence[Any]] = ((), ()),
    unseen: tuple[Any, Sequence[int]] | None = None,
    figsize: tuple[float, float] = FIGSIZE,
    dpi: int = DPI,
) -> None:
    """Draws the metric map, its grids, the topological graph and the trajectory into ``path``.

    Args:
        path: output image (format from the extension; ``.png`` normally).
        logodds: 2D array of log-odds, row r = global cell row ``gy0 + r`` (y up), column c =
            global cell column ``gx0 + c`` (e.g. the super grid's dense export).
        origin_cell: (gx0, gy0), the global cell of ``logodds[0, 0]``.
        cell_size: metres per cell.
        grid_cells: N, cells per grid side; grid (ix, iy) covers global cells
            [ix*N, (ix+1)*N) x [iy*N, (iy+1)*N). None for a map without grids (the global
            grid baseline): no grid outlines are drawn.
        graph: the topological graph (TopologicalMap, networkx.Graph) or None.
        trajectory: (K, 2) array of robot positions in metres, or None.
        p_free, p_occupied: the sensor model's thresholds: free p < p_free, occupied
            p > p_occupied, unknown log-odds exactly 0, anything else "uncertain".
        title: figure title; a summary by default.
        world_occupancy: the ground truth, drawn as thin wall outlines: a 2D bool array aligned
            with ``logodds`` (same shape and origin), or a pair (array, (xmin, xmax, ymin, ymax))
            for a raster at its own resolution (row 0 = lowest y).
        grid_keys: grids to outline; by default those holding an observed cell or a node.
        label_grids: write "[ix, iy]" into a corner of each outlined grid.
        frontiers_left: (abandoned, unreachable) frontiers at the end of the run, each a
            mapping with "x" and "y" (stats.json's abandoned_frontiers, unreachable_frontiers).
        unseen: (mask, (gx0, gy0)): cells of the same size that the robot could reach but the
            map does not mark free (:func:`hybridmap.score.unseen_reachable`), drawn in their
            own colour.
    """
    lo, (gx0, gy0), cell_size, grid_cells = _map_arguments(
        logodds, origin_cell, cell_size, grid_cells, p_free, p_occupied
    )
    traj = _trajectory(trajectory)
    g = _as_graph(graph)
    grid_m = (grid_cells or 0) * cell_size

    fig, ax = _new_figure(figsize, dpi)
    height, width = lo.shape
    x_span = (gx0 * cell_size, (gx0 + width) * cell_size)
    map_extent = (*x_span, gy0 * cell_size, (gy0 + height) * cell_size)
    bounds = _Bounds()
    handles = _draw_cells(ax, lo, map_extent, p_free, p_occupied, bounds)
    if unseen is not None:
        handles += _draw_unseen(ax, unseen, cell_size, bounds)
    grid_handles, grids = _outline_grids(
        ax, lo, (gx0, gy0), (grid_cells, grid_m), grid_keys, g, label_grids, bounds
    )
    handles += grid_handles
    if world_occupancy is not None:
        handles += _draw_world(ax, world_occupancy, (height, width), map_extent, bounds)

    if len(traj):
        handles += _draw_trajectory(ax, traj, bounds)
    handles += _draw_frontiers_left(ax, *frontiers_left)
    if g.number_of_nodes():
        _draw_gateway_spans(ax, g)
        pos = _draw_graph(ax, g, offset=0.06 * grid_m, area_size=70, gateway_size=26)
        bounds.add_points(np.array(list(pos.values())))
        handles += _graph_handles(g)
    bounds.apply(ax, margin=0.03)
    _finish_map_axes(ax, title, handles, observed=bool(lo.size), grids=grids, g=g)
    _save(fig, path, dpi)


def _map_arguments(
    logodds: Any,
    origin_cell: Sequence[int],
    cell_size: float,
    grid_cells: int | None,
    p_free: float,
    p_occupied: float,
) -> tuple[np.ndarray, tuple[int, int], float, int | None]:
    """plot_map's map arguments checked (ValueError naming a bad one): (float32 log-odds,
    origin cell, cell size, grid cells)."""
    lo = np.asarray(logodds, dtype=np.float32)
    if lo.ndim != 2:
        raise ValueError(f"logodds shape = {lo.shape} is invalid; accepted: a 2D array")
    origin = _int_pair(origin_cell, "origin_cell")
    cell = _positive(cell_size, "cell_size")
    if grid_cells is not None and (
        isinstance(grid_cells, bool)
        or not isinstance(grid_cells, (int, np.integer))
        or grid_cells < 3
    ):
        raise ValueError(
            f"grid_cells = {grid_cells!r} is invalid; accepted: an integer >= 3 (or None: no grids)"
        )
    if not (0.0 < p_free <= 0.5 <= p_occupied < 1.0):
        raise ValueError(
            f"p_free = {p_free!r}, p_occupied = {p_occupied!r} is invalid; accepted: "
            "0 < p_free <= 0.5 <= p_occupied < 1"
        )
    return lo, origin, cell, None if grid_cells is None else int(grid_cells)


def _draw_cells(
    ax: Any, lo: np.ndarray, map_extent: Any, p_free: float, p_occupied: float, bounds: _Bounds
) -> list[Any]:
    """The map's cells as an image (nothing for an empty map); returns the legend handles."""
    if lo.size:
        ax.imshow(
            _map_rgb(lo, p_free, p_occupied),
            origin="lower",
            extent=map_extent,
            interpolation="nearest",
            zorder=1,
        )
        bounds.add_box(*map_extent)
    return [
        Patch(facecolor=_FREE, edgecolor="0.4", linewidth=0.5, label="free"),
        Patch(facecolor=_OCCUPIED, label="occupied"),
        Patch(facecolor=_UNKNOWN, label="unknown"),
    ]


def _outline_grids(
    ax: Any,
    lo: np.ndarray,
    origin: tuple[int, int],
    grid: tuple[int | None, float],
    grid_keys: Iterable[Sequence[int]] | None,
    g: nx.Graph,
    label_grids: bool,
    bounds: _Bounds,
) -> tuple[list[Any], int | None]:
    """The grids to outline (``grid_keys``, by default those holding an observed cell or a
    node), drawn; ``grid`` is (cells per side, metres per side), None cells for a map without
    grids. Returns the legend handles and the number of grids (None without grids)."""
    grid_cells, grid_m = grid
    if grid_cells is None:
        return [], None
    keys = set() if grid_keys is None else {_int_pair(k, "grid key") for k in grid_keys}
    if grid_keys is None:
        keys |= _observed_grids(lo, origin[0], origin[1], grid_cells)
        keys |= {(int(d["grid_ix"]), int(d["grid_iy"])) for _, d in g.nodes(data=True)}
    if not keys:
        return [], 0
    return _draw_grid_outlines(ax, keys, grid_cells, grid_m, label_grids, bounds), len(keys)


def _draw_grid_outlines(
    ax: Any,
    keys: set[tuple[int, int]],
    grid_cells: int,
    grid_m: float,
    label_grids: bool,
    bounds: _Bounds,
) -> list[Any]:
    """The outlines (and labels) of the grids ``keys``; returns the legend handles."""
    _draw_grids(ax, sorted(keys), grid_m, label_grids)
    for ix, iy in keys:
        bounds.add_box(ix * grid_m, (ix + 1) * grid_m, iy * grid_m, (iy + 1) * grid_m)
    return [Line2D([], [], color=_GRID, lw=0.8, ls=(0, (4, 2)), label=f"grid ({grid_cells}²)")]


def _draw_world(
    ax: Any, world_occupancy: Any, shape: tuple[int, int], map_extent: Any, bounds: _Bounds
) -> list[Any]:
    """The ground truth's wall outlines; returns the legend handles."""
    world, extent = _world(world_occupancy, shape, map_extent)
    if world.any() and not world.all():
        ax.contour(
            world.astype(np.float32),
            levels=[0.5],
            extent=extent,
            origin="lower",
            colors=_WORLD,
            linewidths=0.7,
            alpha=0.9,
            zorder=3,
        )
    bounds.add_box(*extent)
    return [Line2D([], [], color=_WORLD, lw=1.0, label="world walls")]


def _draw_trajectory(ax: Any, traj: np.ndarray, bounds: _Bounds) -> list[Any]:
    """The trajectory with its start and end marks; returns the legend handles."""
    ax.plot(traj[:, 0], traj[:, 1], color=_TRAJECTORY, lw=1.1, alpha=0.9, zorder=4)
    ax.plot(*traj[0], marker="^", ms=9, mfc=_START, mec="black", mew=0.8, ls="", zorder=8)
    ax.plot(*traj[-1], marker="*", ms=13, mfc=_END, mec="black", mew=0.8, ls="", zorder=8)
    bounds.add_points(traj)
    return [
        Line2D([], [], color=_TRAJECTORY, lw=1.5, label="trajectory"),
        Line2D([], [], marker="^", ms=8, mfc=_START, mec="black", ls="", label="start"),
        Line2D([], [], marker="*", ms=11, mfc=_END, mec="black", ls="", label="end"),
    ]


def _draw_frontiers_left(
    ax: Any, abandoned: Sequence[Any], unreachable: Sequence[Any]
) -> list[Any]:
    """Frontiers the run left: reachable ones abandoned (red crosses; the run is incomplete)
    and those no search from the robot reached (grey crosses); returns the legend handles."""
    handles: list[Any] = []
    for items, colour, label, size in (
        (abandoned, "#d7191c", "abandoned frontier", 11),
        (unreachable, "#555555", "unreachable frontier", 8),
    ):
        if not items:
            continue
        xy = np.array([(float(f["x"]), float(f["y"])) for f in items])
        ax.plot(xy[:, 0], xy[:, 1], "X", color=colour, ms=size, mec="white", mew=0.6, zorder=7)
        handles.append(Line2D([], [], ls="none", marker="X", color=colour, ms=size, label=label))
    return handles


def _finish_map_axes(
    ax: Any,
    title: str | None,
    handles: list[Any],
    observed: bool,
    grids: int | None,
    g: nx.Graph,
) -> None:
    """Axis labels, equal aspect, the background, the title (by default a summary of the
    ``grids`` outlined, None for a map without grids, and the graph's nodes) and the legend
    beside the map."""
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_facecolor(_UNKNOWN if observed else "white")  # beyond the map nothing was observed
    if title is None:
        counts = _counts(g)
        title = (
            f"Hybrid map — {grids} grids, {counts['area']} area nodes, "
            f"{counts['gateway']} gateway nodes"
            if grids is not None
            else "Occupancy grid map"
        )
    ax.set_title(title)
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        frameon=False,
        borderaxespad=0.0,
    )


def plot_topology(
    path: str | os.PathLike[str],
    graph: Any,
    title: str | None = None,
    *,
    grid_size_m: float | None = None,
    label_gateways: bool = False,
    figsize: tuple[float, float] = FIGSIZE,
    dpi: int = DPI,
) -> None:
    """Draws the topological graph alone, as the paper's Fig. 7, into ``path``.

    Area nodes are circles labelled with their grid "[ix, iy]" (yellow while they still have
    frontiers, ringed when current); gateway nodes are small squares (hollow while unexplored),
    each drawn slightly inside its own grid so the two sides of a passage and the passage edge
    between them are visible.  Nodes sit at their world positions, so the layout resembles the
    map.

    Args:
        grid_size_m: side of one grid in metres; when given, the grids holding nodes are
            outlined faintly and the gateway inset is scaled to it.
        label_gateways: write each gateway's node id beside it.
    """
    g = _as_graph(graph)
    fig, ax = _new_figure(figsize, dpi)
    bounds = _Bounds()
    grid_m = _positive(grid_size_m, "grid_size_m") if grid_size_m is not None else None
    if grid_m is not None and g.number_of_nodes():
        keys = sorted({(int(d["grid_ix"]), int(d["grid_iy"])) for _, d in g.nodes(data=True)})
        _draw_grids(ax, keys, grid_m, label=False, alpha=0.25)
        for ix, iy in keys:
            bounds.add_box(ix * grid_m, (ix + 1) * grid_m, iy * grid_m, (iy + 1) * grid_m)
    if g.number_of_nodes():
        offset = 0.07 * (grid_m if grid_m is not None else MapConfig().grid_size_m)
        pos = _draw_graph(ax, g, offset=offset, area_size=150, gateway_size=40, lw_scale=1.4)
        bounds.add_points(np.array(list(pos.values())))
        for n, d in g.nodes(data=True):
            x, y = pos[n]
            if d["kind"] == "area":
                ax.annotate(
                    f"[{d['grid_ix']}, {d['grid_iy']}]",
                    (x, y),
                    xytext=(0, 13 if d.get("current") else 9),
                    textcoords="offset points",
                    ha="center",
                    va="bottom",
                    fontsize=7,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75},
                    zorder=9,
                )
            elif label_gateways:
                ax.annotate(
                    str(n),
                    (x, y),
                    xytext=(5, -10),
                    textcoords="offset points",
                    fontsize=5,
                    color=_GATEWAY,
                    zorder=9,
                )
        ax.legend(
            handles=_graph_handles(g, sizes=(10, 7)),
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize=8,
            frameon=False,
            borderaxespad=0.0,
        )
    else:
        ax.text(0.5, 0.5, "empty graph", transform=ax.transAxes, ha="center", va="center")
    bounds.apply(ax, margin=0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, color="0.92", lw=0.5, zorder=0)
    if title is None:
        counts = _counts(g)
        title = f"Topological map — {counts['area']} area nodes, {counts['gateway']} gateway nodes"
    ax.set_title(title)
    _save(fig, path, dpi)


# ------------------------------------------------------------------------------ helpers


class _Bounds:
    """Running bounding box of what was drawn."""

    def __init__(self) -> None:
        self.lo = np.array([np.inf, np.inf])
        self.hi = np.array([-np.inf, -np.inf])

    def add_box(self, x0: float, x1: float, y0: float, y1: float) -> None:
        self.lo = np.minimum(self.lo, (x0, y0))
        self.hi = np.maximum(self.hi, (x1, y1))

    def add_points(self, pts: np.ndarray) -> None:
        if len(pts):
            self.lo = np.minimum(self.lo, pts.min(axis=0))
            self.hi = np.maximum(self.hi, pts.max(axis=0))

    def apply(self, ax: Any, margin: float) -> None:
        if not np.all(np.isfinite(self.lo)):
            self.lo, self.hi = np.array([0.0, 0.0]), np.array([1.0, 1.0])
        span = np.maximum(self.hi - self.lo, 1.0)
        pad = margin * span.max()
        ax.set_xlim(self.lo[0] - pad, self.hi[0] + pad)
        ax.set_ylim(self.lo[1] - pad, self.hi[1] + pad)


def _new_figure(figsize: tuple[float, float], dpi: int) -> tuple[Figure, Any]:
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _save(fig: Figure, path: str | os.PathLike[str], dpi: int) -> None:
    """Saves into a temporary file beside ``path`` (created with the umask's permissions), then
    renames it over ``path``."""
    path = os.fspath(path)
    directory, name = os.path.split(os.path.abspath(path))
    ext = os.path.splitext(name)[1].lstrip(".").lower() or "png"
    tmp = os.path.join(directory, f".{name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "xb") as f:
            fig.savefig(f, format=ext, dpi=dpi)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _int_pair(value: Any, what: str) -> tuple[int, int]:
    try:
        a, b = value
        if int(a) != a or int(b) != b:
            raise TypeError
        return int(a), int(b)
    except (TypeError, ValueError):
        raise ValueError(f"{what} = {value!r} is invalid; accepted: a pair of integers") from None


def _positive(value: Any, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{what} = {value!r} is invalid; accepted: a finite number > 0")
    return v


def _trajectory(trajectory: Any) -> np.ndarray:
    if trajectory is None:
        return np.zeros((0, 2))
    traj = np.asarray(trajectory, dtype=float)
    if traj.size == 0:
        return np.zeros((0, 2))
    if traj.ndim != 2 or traj.shape[1] < 2:
        raise ValueError(
            f"trajectory shape = {traj.shape} is invalid; accepted: (K, 2) positions in metres"
        )
    return traj[:, :2]


def _as_graph(graph: Any) -> nx.Graph:
    if graph is None:
        return nx.Graph()
    if isinstance(graph, nx.Graph):
        return graph
    inner = getattr(graph, "graph", None)
    if isinstance(inner, nx.Graph):
        return inner
    raise ValueError(
        f"graph = {type(graph).__name__} is invalid; accepted: a TopologicalMap, a networkx.Graph "
        "or None"
    )


def _counts(g: nx.Graph) -> dict[str, int]:
    kinds = [d.get("kind") for _, d in g.nodes(data=True)]
    return {"area": kinds.count("area"), "gateway": kinds.count("gateway")}


def _map_rgb(lo: np.ndarray, p_free: float, p_occupied: float) -> np.ndarray:
    """Cell classes to colours, vectorised: unknown / free / occupied / uncertain."""
    l_free = math.log(p_free / (1.0 - p_free))
    l_occ = math.log(p_occupied / (1.0 - p_occupied))
    cls = np.full(lo.shape, 3, dtype=np.uint8)  # uncertain
    cls[lo < l_free] = 1
    cls[lo > l_occ] = 2
    cls[lo == 0.0] = 0
    palette = np.array([_UNKNOWN, _FREE, _OCCUPIED, _UNCERTAIN], dtype=np.float32)
    return palette[cls]


def _observed_grids(lo: np.ndarray, gx0: int, gy0: int, n: int) -> set[tuple[int, int]]:
    """Grids holding at least one observed (non-zero) cell, by a block reduction."""
    if not lo.size:
        return set()
    pad_x, pad_y = gx0 % n, gy0 % n
    h, w = lo.shape
    bh, bw = -(-(pad_y + h) // n), -(-(pad_x + w) // n)
    mask = np.zeros((bh * n, bw * n), dtype=bool)
    mask[pad_y : pad_y + h, pad_x : pad_x + w] = lo != 0.0
    blocks = mask.reshape(bh, n, bw, n).any(axis=(1, 3))
    by, bx = np.nonzero(blocks)
    ix0, iy0 = gx0 // n, gy0 // n
    return {(int(ix0 + x), int(iy0 + y)) for x, y in zip(bx, by)}


def _draw_grids(
    ax: Any, keys: Sequence[tuple[int, int]], grid_m: float, label: bool, alpha: float = 0.55
) -> None:
    segs = set()
    for ix, iy in keys:
        x0, y0, x1, y1 = ix * grid_m, iy * grid_m, (ix + 1) * grid_m, (iy + 1) * grid_m
        segs |= {
            ((x0, y0), (x1, y0)),
            ((x0, y1), (x1, y1)),
            ((x0, y0), (x0, y1)),
            ((x1, y0), (x1, y1)),
        }
    ax.add_collection(
        LineCollection(
            sorted(segs),
            colors=_GRID,
            linewidths=0.6,
            linestyles=(0, (4, 2)),
            alpha=alpha,
            zorder=2,
        )
    )
    if label and len(keys) <= 400:
        for ix, iy in keys:
            ax.text(
                ix * grid_m + 0.03 * grid_m,
                (iy + 1) * grid_m - 0.03 * grid_m,
                f"[{ix}, {iy}]",
                fontsize=5.5,
                color=_GRID,
                alpha=0.9,
                ha="left",
                va="top",
                zorder=2,
            )


def _node_positions(g: nx.Graph, offset: float) -> dict[Any, tuple[float, float]]:
    """World positions; gateways moved ``offset`` metres into their own grid."""
    pos = {}
    for n, d in g.nodes(data=True):
        x, y = float(d["x"]), float(d["y"])
        if d.get("kind") == "gateway" and d.get("edge") in EDGES:
            nx_, ny_ = edge_step(d["edge"])  # the outward normal
            x, y = x - nx_ * offset, y - ny_ * offset
        pos[n] = (x, y)
    return pos


def _is_explored(g: nx.Graph, n: Any) -> bool:
    return any(d.get("kind") == "passage" for d in g[n].values())


def _draw_graph(
    ax: Any,
    g: nx.Graph,
    offset: float,
    area_size: float,
    gateway_size: float,
    lw_scale: float = 1.0,
) -> dict[Any, tuple[float, float]]:
    pos = _node_positions(g, offset)
    ag: list[Any] = []
    pa: list[Any] = []
    for u, v, d in g.edges(data=True):
        (pa if d.get("kind") == "passage" else ag).append((pos[u], pos[v]))
    if ag:
        ax.add_collection(
            LineCollection(ag, colors=_AG_EDGE, linewidths=0.8 * lw_scale, alpha=0.85, zorder=5)
        )
    if pa:
        ax.add_collection(LineCollection(pa, colors=_PASSAGE, linewidths=2.2 * lw_scale, zorder=5))

    gws = [n for n, d in g.nodes(data=True) if d.get("kind") == "gateway"]
    if gws:
        xy = np.array([pos[n] for n in gws])
        explored = np.array([_is_explored(g, n) for n in gws])
        face = np.where(explored[:, None], np.array([[0.18, 0.49, 0.20, 1.0]]), np.ones((1, 4)))
        ax.scatter(xy[:, 0], xy[:, 1], s=gateway_size, marker="s", c=face, edgecolors=_GATEWAY,
                   linewidths=1.0 * lw_scale, zorder=6)  # fmt: skip

    areas = [n for n, d in g.nodes(data=True) if d.get("kind") == "area"]
    if areas:
        xy = np.array([pos[n] for n in areas])
        frontier = np.array([bool(g.nodes[n].get("has_frontiers")) for n in areas])
        current = np.array([bool(g.nodes[n].get("current")) for n in areas])
        colours = [_AREA_FRONTIER if f else _AREA for f in frontier]
        ax.scatter(xy[:, 0], xy[:, 1], s=area_size, marker="o", c=colours, edgecolors=_AREA_EDGE,
                   linewidths=1.0 * lw_scale, zorder=7)  # fmt: skip
        if current.any():
            ax.scatter(xy[current, 0], xy[current, 1], s=area_size * 2.6, marker="o",
                       facecolors="none", edgecolors="black", linewidths=1.6, zorder=7)  # fmt: skip
    return pos


def _draw_gateway_spans(ax: Any, g: nx.Graph) -> None:
    """The metric gateways as thick strokes along the grid edges."""
    segs = []
    for _, d in g.nodes(data=True):
        if d.get("kind") != "gateway" or d.get("edge") not in EDGES:
            continue
        x, y, half = float(d["x"]), float(d["y"]), 0.5 * float(d.get("width", 0.0))
        if along_axis(d["edge"]) == 0:
            segs.append(((x - half, y), (x + half, y)))
        else:
            segs.append(((x, y - half), (x, y + half)))
    if segs:
        ax.add_collection(
            LineCollection(segs, colors=_GATEWAY, linewidths=3.0, alpha=0.45, capstyle="butt",
                           zorder=3)
        )  # fmt: skip


def _graph_handles(g: nx.Graph, sizes: tuple[float, float] = (8, 6)) -> list[Any]:
    area_ms, gw_ms = sizes
    kinds = {d.get("kind") for _, d in g.nodes(data=True)}
    handles: list[Any] = []
    if "area" in kinds:
        handles += [
            Line2D([], [], marker="o", ms=area_ms, mfc=_AREA, mec=_AREA_EDGE, ls="",
                   label="area node"),
            Line2D([], [], marker="o", ms=area_ms, mfc=_AREA_FRONTIER, mec=_AREA_EDGE, ls="",
                   label="area with frontiers"),
        ]  # fmt: skip
        if any(d.get("current") for _, d in g.nodes(data=True)):
            handles.append(
                Line2D([], [], marker="o", ms=area_ms * 1.6, mfc="none", mec="black", mew=1.5,
                       ls="", label="current area")
            )  # fmt: skip
    if "gateway" in kinds:
        handles += [
            Line2D([], [], marker="s", ms=gw_ms, mfc=_GATEWAY, mec=_GATEWAY, ls="",
                   label="gateway node"),
            Line2D([], [], marker="s", ms=gw_ms, mfc="white", mec=_GATEWAY, ls="",
                   label="unexplored gateway"),
        ]  # fmt: skip
    edge_kinds = {d.get("kind") for _, _, d in g.edges(data=True)}
    if "area-gateway" in edge_kinds:
        handles.append(Line2D([], [], color=_AG_EDGE, lw=1.0, label="area–gateway edge"))
    if "passage" in edge_kinds:
        handles.append(Line2D([], [], color=_PASSAGE, lw=2.2, label="passage"))
    return handles


def _draw_unseen(
    ax: Any, unseen: tuple[Any, Sequence[int]], cell_size: float, bounds: _Bounds
) -> list[Any]:
    """The reachable cells the map left unseen, over the map, cropped to where they are."""
    mask = np.asarray(unseen[0], dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"unseen mask shape = {mask.shape} is invalid; accepted: a 2D array")
    ux, uy = _int_pair(unseen[1], "unseen origin")
    rows, cols = np.nonzero(mask)
    if not len(rows):
        return []
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    rgba = np.zeros((r1 - r0, c1 - c0, 4), dtype=np.float32)
    rgba[mask[r0:r1, c0:c1]] = to_rgba(_UNSEEN, 0.85)
    extent = ((ux + c0) * cell_size, (ux + c1) * cell_size, (uy + r0) * cell_size,
              (uy + r1) * cell_size)  # fmt: skip
    ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest", zorder=2)
    bounds.add_box(*extent)
    area = len(rows) * cell_size * cell_size
    return [Patch(facecolor=_UNSEEN, label=f"reachable, unseen ({area:.1f} m²)")]


def _world(
    world_occupancy: Any, map_shape: tuple[int, int], map_extent: tuple[float, float, float, float]
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    if isinstance(world_occupancy, tuple) and len(world_occupancy) == 2:
        raster, extent = world_occupancy
        extent = tuple(float(v) for v in extent)
        if len(extent) != 4 or not (extent[0] < extent[1] and extent[2] < extent[3]):
            raise ValueError(
                f"world extent = {extent!r} is invalid; accepted: (xmin, xmax, ymin, ymax) with "
                "xmin < xmax and ymin < ymax"
            )
    else:
        raster, extent = world_occupancy, map_extent
    world = np.asarray(raster).astype(bool)
    if world.ndim != 2 or (raster is world_occupancy and world.shape != map_shape):
        raise ValueError(
            f"world_occupancy shape = {world.shape} is invalid; accepted: the map's shape "
            f"{map_shape}, or a pair (2D array, extent)"
        )
    return world, extent  # type: ignore[return-value]
