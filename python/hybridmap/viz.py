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
from .mapping import checked_sensor_model, classify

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

#: Span in metres up to which pictures use their nominal line widths and marker sizes; beyond
#: it both shrink with the span (to floors), so a kilometre map is not a blot of markers.
NOMINAL_SPAN_M = 60.0
#: A world whose span is over 1 / _CROP_SCALE nominal spans is drawn cropped to what was explored.
_CROP_SCALE = 0.25
#: Largest side, in samples, of a raster handed to matplotlib (the map's cells, the world's
#: pixels): larger ones are reduced by blocks first, walls kept (the figure has ~1500 pixels).
MAX_RASTER_SIDE = 2400
_MIN_LINE_SCALE = 0.25
_MIN_MARKER_SCALE = 0.15


def plot_map(
    path: str | os.PathLike[str],
    logodds: Any,
    origin_cell: Sequence[int],
    cell_size: float,
    grid_cells: int | None,
    graph: Any = None,
    trajectory: Any = None,
    model: Any = None,
    title: str | None = None,
    world_occupancy: Any = None,
    *,
    grid_keys: Iterable[Sequence[int]] | None = None,
    label_grids: bool = True,
    frontiers_left: tuple[Sequence[Any], ...] = ((), (), ()),
    unseen: tuple[Any, Sequence[int]] | tuple[Any, Sequence[int], int] | None = None,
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
        model: the map's SensorModel (default: MapConfig's), whose thresholds classify cells:
            free below p_free, occupied above p_occupied, unknown log-odds exactly 0, anything
            else "uncertain".
        title: figure title; a summary by default.
        world_occupancy: the ground truth, drawn as thin wall outlines: a 2D bool array aligned
            with ``logodds`` (same shape and origin), or a pair (array, (xmin, xmax, ymin, ymax))
            for a raster at its own resolution (row 0 = lowest y).
        grid_keys: grids to outline; by default those holding an observed cell or a node.
        label_grids: write "[ix, iy]" into a corner of each outlined grid.
        frontiers_left: (abandoned, unreachable[, looked at]) frontiers, mappings with x, y.
        unseen: (mask, (gx0, gy0)): cells of the same size that the robot could reach but the
            map does not mark free (:func:`hybridmap.score.unseen_reachable`), drawn in their
            own colour; (mask, (gx0, gy0), total) when the mask covers only a window of them
            (a kilometre world): `total` unseen cells in all, for the legend.
    """
    lo, (gx0, gy0), cell_size, grid_cells = _map_arguments(
        logodds, origin_cell, cell_size, grid_cells
    )
    traj = _trajectory(trajectory)
    g = _as_graph(graph)
    grid_m = (grid_cells or 0) * cell_size
    fig, ax = _new_figure(figsize, dpi)
    map_extent = _extent_of(lo.shape, (gx0, gy0), cell_size)
    keys = _grid_keys(lo, (gx0, gy0), grid_cells, grid_keys, g)
    # Line widths and markers shrink with the explored span (a kilometre map stays legible).
    explored = _explored_box(lo.size > 0, map_extent, keys, grid_m, traj, g)
    scale = _extent_scale(explored)
    lw, mk = max(scale, _MIN_LINE_SCALE), max(scale, _MIN_MARKER_SCALE)
    bounds = _Bounds()
    handles = _draw_cells(ax, lo, map_extent, checked_sensor_model(model), bounds)
    shown = _shown_world(world_occupancy, lo.shape, map_extent, explored, grid_m)
    if unseen is not None:
        # (cut as the world is: a cropped world's picture shows its unseen cells to its edge)
        handles += _draw_unseen(ax, unseen, cell_size, bounds, None if shown is None else shown[2])
    if keys and grid_cells is not None:
        labels = label_grids and scale == 1.0
        handles += _draw_grid_outlines(ax, keys, grid_cells, grid_m, labels, bounds, lw)
    if shown is not None:
        handles += _draw_world(ax, shown[:2], bounds, lw)
    if len(traj):
        handles += _draw_trajectory(ax, traj, bounds, lw)
    handles += _draw_frontiers_left(ax, *frontiers_left)
    if g.number_of_nodes():
        handles += _draw_map_graph(ax, g, grid_m, (lw, mk), bounds)
    bounds.apply(ax, margin=0.03)
    grids = None if grid_cells is None else len(keys)
    _finish_map_axes(ax, title, handles, bool(lo.size), grids, g)
    _save(fig, path, dpi)


def _shown_world(
    world_occupancy: Any,
    map_shape: tuple[int, int],
    map_extent: tuple[float, float, float, float],
    explored: tuple[float, float, float, float] | None,
    grid_m: float,
) -> tuple[np.ndarray, tuple[float, float, float, float], Any] | None:
    """The ground truth as drawn, (raster, extent, crop): a world much larger than the nominal
    span is cropped to what was explored (crop = the extent shown, else None)."""
    if world_occupancy is None:
        return None
    world = _world(world_occupancy, map_shape, map_extent)
    frame = explored if crops_world(world[1]) else None
    raster, extent = _crop_world(*world, frame, grid_m)
    return raster, extent, None if frame is None else extent


def _map_arguments(
    logodds: Any,
    origin_cell: Sequence[int],
    cell_size: float,
    grid_cells: int | None,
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
    return lo, origin, cell, None if grid_cells is None else int(grid_cells)


def _draw_cells(ax: Any, lo: np.ndarray, map_extent: Any, model: Any, bounds: _Bounds) -> list[Any]:
    """The map's cells as an image (reduced by blocks beyond MAX_RASTER_SIDE, walls kept;
    nothing for an empty map); returns the legend handles."""
    if lo.size:
        cls, shown_extent = _reduce_classes(classify(lo, model), map_extent)
        ax.imshow(
            _PALETTE[cls], origin="lower", extent=shown_extent, interpolation="nearest", zorder=1
        )
        bounds.add_box(*map_extent)
    return [
        Patch(facecolor=_FREE, edgecolor="0.4", linewidth=0.5, label="free"),
        Patch(facecolor=_OCCUPIED, label="occupied"),
        Patch(facecolor=_UNKNOWN, label="unknown"),
    ]


def _extent_of(
    shape: tuple[int, ...], origin: tuple[int, int], cell: float
) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) in metres of an array of cells (rows = y) whose [0, 0] is `origin`."""
    return (
        origin[0] * cell,
        (origin[0] + shape[1]) * cell,
        origin[1] * cell,
        (origin[1] + shape[0]) * cell,
    )


def _grid_keys(
    lo: np.ndarray,
    origin: tuple[int, int],
    grid_cells: int | None,
    grid_keys: Iterable[Sequence[int]] | None,
    g: nx.Graph[Any],
) -> set[tuple[int, int]]:
    """The grids to outline: ``grid_keys``, by default those holding an observed cell or a
    node; none for a map without grids (``grid_cells`` None)."""
    if grid_cells is None:
        return set()
    keys = set() if grid_keys is None else {_int_pair(k, "grid key") for k in grid_keys}
    if grid_keys is None:
        keys |= _observed_grids(lo, origin[0], origin[1], grid_cells)
        keys |= {(int(d["grid_ix"]), int(d["grid_iy"])) for _, d in g.nodes(data=True)}
    return keys


def _draw_grid_outlines(
    ax: Any,
    keys: set[tuple[int, int]],
    grid_cells: int,
    grid_m: float,
    label_grids: bool,
    bounds: _Bounds,
    lw: float = 1.0,
) -> list[Any]:
    """The outlines (and labels) of the grids ``keys``; returns the legend handles."""
    _draw_grids(ax, sorted(keys), grid_m, label_grids, lw=lw)
    for ix, iy in keys:
        bounds.add_box(ix * grid_m, (ix + 1) * grid_m, iy * grid_m, (iy + 1) * grid_m)
    return [Line2D([], [], color=_GRID, lw=0.8, ls=(0, (4, 2)), label=f"grid ({grid_cells}²)")]


def _draw_world(
    ax: Any, world_extent: tuple[np.ndarray, Any], bounds: _Bounds, lw: float = 1.0
) -> list[Any]:
    """The ground truth's wall outlines (a bool raster and its extent); returns the legend
    handles."""
    world, extent = world_extent
    if world.any() and not world.all():
        ax.contour(
            world.astype(np.float32),
            levels=[0.5],
            extent=extent,
            origin="lower",
            colors=_WORLD,
            linewidths=0.7 * lw,
            alpha=0.9,
            zorder=3,
        )
    bounds.add_box(*extent)
    return [Line2D([], [], color=_WORLD, lw=1.0, label="world walls")]


def _draw_trajectory(ax: Any, traj: np.ndarray, bounds: _Bounds, lw: float = 1.0) -> list[Any]:
    """The trajectory with its start and end marks; returns the legend handles."""
    ax.plot(traj[:, 0], traj[:, 1], color=_TRAJECTORY, lw=1.1 * lw, alpha=0.9, zorder=4)
    ax.plot(*traj[0], marker="^", ms=9, mfc=_START, mec="black", mew=0.8, ls="", zorder=8)
    ax.plot(*traj[-1], marker="*", ms=13, mfc=_END, mec="black", mew=0.8, ls="", zorder=8)
    bounds.add_points(traj)
    return [
        Line2D([], [], color=_TRAJECTORY, lw=1.5, label="trajectory"),
        Line2D([], [], marker="^", ms=8, mfc=_START, mec="black", ls="", label="start"),
        Line2D([], [], marker="*", ms=11, mfc=_END, mec="black", ls="", label="end"),
    ]


def _draw_map_graph(
    ax: Any, g: nx.Graph[Any], grid_m: float, scales: tuple[float, float], bounds: _Bounds
) -> list[Any]:
    """The graph over the map (line and marker scales ``(lw, mk)``); returns the legend
    handles."""
    lw, mk = scales
    _draw_gateway_spans(ax, g, lw=lw)
    pos = _draw_graph(ax, g, offset=0.06 * grid_m, area_size=70 * mk * mk,
                      gateway_size=26 * mk * mk, lw_scale=lw)  # fmt: skip
    bounds.add_points(np.array(list(pos.values())))
    return _graph_handles(g)


def _draw_frontiers_left(
    ax: Any,
    abandoned: Sequence[Any],
    unreachable: Sequence[Any],
    looked_at: Sequence[Any] = (),
) -> list[Any]:
    """Frontiers the run left: reachable ones abandoned (red crosses; the run is incomplete),
    those no search from the robot reached (grey crosses) and those the robot looked at without
    resolving them (small orange crosses); returns the legend handles."""
    handles: list[Any] = []
    for items, colour, label, size in (
        (abandoned, "#d7191c", "abandoned frontier", 11),
        (unreachable, "#555555", "unreachable frontier", 8),
        (looked_at, "#e66101", "frontier looked at, left", 7),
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
    g: nx.Graph[Any],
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
    scale = _extent_scale(_explored_box(False, (0, 0, 0, 0), set(), 0.0, np.zeros((0, 2)), g))
    lw, mk = max(scale, _MIN_LINE_SCALE), max(scale, _MIN_MARKER_SCALE)
    if grid_m is not None and g.number_of_nodes():
        keys = sorted({(int(d["grid_ix"]), int(d["grid_iy"])) for _, d in g.nodes(data=True)})
        _draw_grids(ax, keys, grid_m, label=False, alpha=0.25, lw=lw)
        for ix, iy in keys:
            bounds.add_box(ix * grid_m, (ix + 1) * grid_m, iy * grid_m, (iy + 1) * grid_m)
    if g.number_of_nodes():
        offset = 0.07 * (grid_m if grid_m is not None else MapConfig().grid_size_m)
        pos = _draw_graph(ax, g, offset=offset, area_size=150 * mk * mk,
                          gateway_size=40 * mk * mk, lw_scale=1.4 * lw)  # fmt: skip
        bounds.add_points(np.array(list(pos.values())))
        if scale == 1.0:  # labels of a wide map would cover one another
            _annotate_nodes(ax, g, pos, label_gateways)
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


def _annotate_nodes(
    ax: Any, g: nx.Graph[Any], pos: dict[Any, tuple[float, float]], label_gateways: bool
) -> None:
    """Area nodes labelled "[ix, iy]" with their grid; gateways with their id if asked."""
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
                str(n), (x, y), xytext=(5, -10), textcoords="offset points", fontsize=5,
                color=_GATEWAY, zorder=9,
            )  # fmt: skip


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


def _as_graph(graph: Any) -> nx.Graph[Any]:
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


def _counts(g: nx.Graph[Any]) -> dict[str, int]:
    kinds = [d.get("kind") for _, d in g.nodes(data=True)]
    return {"area": kinds.count("area"), "gateway": kinds.count("gateway")}


_PALETTE = np.array([_UNKNOWN, _FREE, _OCCUPIED, _UNCERTAIN], dtype=np.float32)
_PRIORITY = np.array([0, 2, 3, 1], dtype=np.uint8)
_CLASS_OF_PRIORITY = np.array([0, 3, 1, 2], dtype=np.uint8)


def _block_reduce(a: np.ndarray, k: int, fill: int) -> np.ndarray:
    """Maximum over k x k blocks (the array padded with ``fill`` to whole blocks)."""
    h, w = a.shape
    bh, bw = -(-h // k), -(-w // k)
    padded = np.full((bh * k, bw * k), fill, dtype=a.dtype)
    padded[:h, :w] = a
    out: np.ndarray = padded.reshape(bh, k, bw, k).max(axis=(1, 3))
    return out


def _reduce_factor(shape: tuple[int, ...]) -> int:
    return max(1, -(-max(shape) // MAX_RASTER_SIDE)) if len(shape) == 2 and min(shape) else 1


def _padded_extent(
    extent: tuple[float, float, float, float], shape: tuple[int, int], k: int
) -> tuple[float, float, float, float]:
    """The extent of an array of ``shape`` over ``extent`` once padded to whole k x k blocks."""
    h, w = shape
    x0, x1, y0, y1 = extent
    return (x0, x0 + (x1 - x0) * (-(-w // k) * k) / w, y0, y0 + (y1 - y0) * (-(-h // k) * k) / h)


def _reduce_classes(
    cls: np.ndarray, extent: tuple[float, float, float, float]
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """A map wider than MAX_RASTER_SIDE cells, reduced by blocks (walls kept), with its extent."""
    k = _reduce_factor(cls.shape)
    if k == 1:
        return cls, extent
    reduced = _CLASS_OF_PRIORITY[_block_reduce(_PRIORITY[cls], k, 0)]
    return reduced, _padded_extent(extent, cls.shape, k)


def _explored_box(
    has_map: bool,
    map_extent: tuple[float, float, float, float],
    keys: set[tuple[int, int]],
    grid_m: float,
    traj: np.ndarray,
    g: nx.Graph[Any],
) -> tuple[float, float, float, float] | None:
    """(x0, x1, y0, y1) around everything explored: the map, its grids, the trajectory and the
    graph's nodes; None when there is nothing."""
    b = _Bounds()
    if has_map:
        b.add_box(*map_extent)
    for ix, iy in keys:
        b.add_box(ix * grid_m, (ix + 1) * grid_m, iy * grid_m, (iy + 1) * grid_m)
    b.add_points(traj)
    if g.number_of_nodes():
        b.add_points(np.array([(float(d["x"]), float(d["y"])) for _, d in g.nodes(data=True)]))
    if not np.all(np.isfinite(b.lo)):
        return None
    return (float(b.lo[0]), float(b.hi[0]), float(b.lo[1]), float(b.hi[1]))


def crops_world(extent: tuple[float, float, float, float]) -> bool:
    """Whether a world of this extent (x0, x1, y0, y1) is drawn cropped to what was explored
    (plot_map): one much larger than the nominal span."""
    return _extent_scale(extent) < _CROP_SCALE


def _extent_scale(box: tuple[float, float, float, float] | None) -> float:
    """1 up to NOMINAL_SPAN_M, then NOMINAL_SPAN_M / span: line widths and markers follow it."""
    if box is None:
        return 1.0
    span = max(box[1] - box[0], box[3] - box[2])
    return 1.0 if span <= NOMINAL_SPAN_M else NOMINAL_SPAN_M / span


def _crop_box(
    explored: tuple[float, float, float, float], grid_m: float
) -> tuple[float, float, float, float]:
    """The explored box (x0, x1, y0, y1) grown by a grid or 5 % of its span: what a kilometre
    world's picture shows."""
    margin = max(grid_m, 0.05 * max(explored[1] - explored[0], explored[3] - explored[2]))
    return (explored[0] - margin, explored[1] + margin, explored[2] - margin, explored[3] + margin)


def _crop_world(
    world: np.ndarray,
    extent: tuple[float, float, float, float],
    explored: tuple[float, float, float, float] | None,
    grid_m: float,
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """The ground truth cut to the explored box (grown by a grid or 5 % of its span) and reduced
    by blocks to at most MAX_RASTER_SIDE pixels a side: a kilometre world is neither drawn nor
    framed whole around a small explored part. A world the box covers is returned unchanged."""
    x0, x1, y0, y1 = extent
    h, w = world.shape
    if explored is not None and h and w:
        box = _crop_box(explored, grid_m)
        px = (x1 - x0) / w
        py = (y1 - y0) / h
        c0 = max(int(math.floor((box[0] - x0) / px)), 0)
        c1 = min(int(math.ceil((box[1] - x0) / px)), w)
        r0 = max(int(math.floor((box[2] - y0) / py)), 0)
        r1 = min(int(math.ceil((box[3] - y0) / py)), h)
        if (c0, c1, r0, r1) != (0, w, 0, h) and c1 > c0 and r1 > r0:
            world = world[r0:r1, c0:c1]
            extent = (x0 + c0 * px, x0 + c1 * px, y0 + r0 * py, y0 + r1 * py)
    world = world.astype(bool, copy=False)
    k = _reduce_factor(world.shape)
    if k > 1:
        reduced = _block_reduce(world, k, 0)
        return reduced, _padded_extent(extent, world.shape, k)
    return world, extent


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
    ax: Any,
    keys: Sequence[tuple[int, int]],
    grid_m: float,
    label: bool,
    alpha: float = 0.55,
    lw: float = 1.0,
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
            linewidths=0.6 * lw,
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


def _node_positions(g: nx.Graph[Any], offset: float) -> dict[Any, tuple[float, float]]:
    """World positions; gateways moved ``offset`` metres into their own grid."""
    pos = {}
    for n, d in g.nodes(data=True):
        x, y = float(d["x"]), float(d["y"])
        if d.get("kind") == "gateway" and d.get("edge") in EDGES:
            nx_, ny_ = edge_step(d["edge"])  # the outward normal
            x, y = x - nx_ * offset, y - ny_ * offset
        pos[n] = (x, y)
    return pos


def _is_explored(g: nx.Graph[Any], n: Any) -> bool:
    return any(d.get("kind") == "passage" for d in g[n].values())


def _draw_graph(
    ax: Any,
    g: nx.Graph[Any],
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
                       facecolors="none", edgecolors="black", linewidths=1.6 * min(lw_scale, 1.0),
                       zorder=7)  # fmt: skip
    return pos


def _draw_gateway_spans(ax: Any, g: nx.Graph[Any], lw: float = 1.0) -> None:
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
            LineCollection(segs, colors=_GATEWAY, linewidths=3.0 * lw, alpha=0.45, capstyle="butt",
                           zorder=3)
        )  # fmt: skip


def _graph_handles(g: nx.Graph[Any], sizes: tuple[float, float] = (8, 6)) -> list[Any]:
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
    ax: Any,
    unseen: tuple[Any, Sequence[int]] | tuple[Any, Sequence[int], int],
    cell_size: float,
    bounds: _Bounds,
    frame: tuple[float, float, float, float] | None = None,
) -> list[Any]:
    """The reachable cells the map left unseen, over the map, cropped to where they are (and to
    `frame`, x0 x1 y0 y1, when given) and reduced by blocks to at most MAX_RASTER_SIDE."""
    mask = np.asarray(unseen[0], dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"unseen mask shape = {mask.shape} is invalid; accepted: a 2D array")
    ux, uy = _int_pair(unseen[1], "unseen origin")
    total = int(unseen[2]) if len(unseen) > 2 else int(np.count_nonzero(mask))
    area = total * cell_size * cell_size
    if frame is not None:
        h, w = mask.shape
        c0 = min(max(int(math.floor(frame[0] / cell_size)) - ux, 0), w)
        c1 = min(max(int(math.ceil(frame[1] / cell_size)) - ux, c0), w)
        r0 = min(max(int(math.floor(frame[2] / cell_size)) - uy, 0), h)
        r1 = min(max(int(math.ceil(frame[3] / cell_size)) - uy, r0), h)
        mask, ux, uy = mask[r0:r1, c0:c1], ux + c0, uy + r0
    rows, cols = np.nonzero(mask)
    if not len(rows):
        return (
            [Patch(facecolor=_UNSEEN, label=f"reachable, unseen ({area:.1f} m²)")] if area else []
        )
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    part = mask[r0:r1, c0:c1]
    extent = ((ux + c0) * cell_size, (ux + c1) * cell_size, (uy + r0) * cell_size,
              (uy + r1) * cell_size)  # fmt: skip
    k = _reduce_factor(part.shape)
    if k > 1:
        extent = _padded_extent(extent, part.shape, k)
        part = _block_reduce(part.astype(np.uint8), k, 0).astype(bool)
    rgba = np.zeros((*part.shape, 4), dtype=np.float32)
    rgba[part] = to_rgba(_UNSEEN, 0.85)
    ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest", zorder=2)
    bounds.add_box(*extent)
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
    world = np.asarray(raster)
    if world.dtype != np.bool_:  # (a bool raster is used as it is: a kilometre world is not copied)
        world = world.astype(bool)
    if world.ndim != 2 or (raster is world_occupancy and world.shape != map_shape):
        raise ValueError(
            f"world_occupancy shape = {world.shape} is invalid; accepted: the map's shape "
            f"{map_shape}, or a pair (2D array, extent)"
        )
    return world, extent
