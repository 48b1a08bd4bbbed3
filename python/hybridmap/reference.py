"""Cell-by-cell comparison of a hybrid map with the OctoMap reference (DESIGN section 4).

Both maps are given as float32 log-odds arrays over the same rectangle of the global lattice
(rows = y, columns = x; 0.0 = never observed), e.g. ``SuperGrid.patch`` and
``OctomapReference.slice`` with the same origin and size. Cells are classified exactly as
``SensorModel::classify`` does (log-odds compared in float32 with logit(p_free) and
logit(p_occupied)), then folded into three states:

* ``free``: log-odds < logit(p_free);
* ``occupied``: log-odds > logit(p_occupied);
* ``unknown``: never observed (exactly 0) *or* uncertain (observed, between the thresholds).
  An uncertain cell says neither "free" nor "occupied", which is what a planner or a coverage
  count makes of an unknown cell, so it is counted with them; the per-map counts still report
  uncertain cells separately.

The comparison covers the union of the cells either map observed (log-odds != 0 in either);
cells that neither observed say nothing about agreement and are left out.
"""

from __future__ import annotations

import math
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .mapping import checked_sensor_model

if TYPE_CHECKING:
    from .sim import Result

__all__ = [
    "FREE",
    "LABELS",
    "OCCUPIED",
    "UNKNOWN",
    "attach_octomap_reference",
    "classify",
    "compare_maps",
    "plot_difference",
    "thresholds",
]

FREE, OCCUPIED, UNKNOWN = 0, 1, 2
#: State labels in the order of the confusion matrix's rows and columns.
LABELS = ("free", "occupied", "unknown")


def thresholds(model: Any = None) -> tuple[np.float32, np.float32]:
    """The float32 log-odds thresholds (free below, occupied above) of `model` (default: the
    map's SensorModel), exactly as SensorModel::classify compares them."""
    m = checked_sensor_model(model)
    return np.float32(m.free_threshold), np.float32(m.occupied_threshold)


def _as_log_odds(name: str, a: Any) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float32)
    if arr.ndim != 2:
        raise ValueError(
            f"{name} has {arr.ndim} dimensions; accepted: a 2-D log-odds array (rows = y)"
        )
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds NaN or infinite values; accepted: finite log-odds")
    return arr


def _four_states(log_odds: np.ndarray, free: np.float32, occupied: np.float32) -> np.ndarray:
    """0 free, 1 occupied, 2 never observed, 3 uncertain."""
    out = np.full(log_odds.shape, 3, dtype=np.uint8)
    out[log_odds < free] = FREE
    out[log_odds > occupied] = OCCUPIED
    out[log_odds == 0.0] = UNKNOWN
    return out


def classify(log_odds: Any, model: Any = None) -> np.ndarray:
    """Three-state classification (FREE, OCCUPIED, UNKNOWN; uncertain counts as UNKNOWN).

    Args:
        log_odds: 2-D array of log-odds (converted to float32).
        model: the SensorModel whose thresholds classify (default: the map's).

    Returns:
        uint8 array of the same shape.
    """
    free, occ = thresholds(model)
    states = _four_states(_as_log_odds("log_odds", log_odds), free, occ)
    states[states == 3] = UNKNOWN
    return states


def _counts(states4: np.ndarray) -> dict[str, int]:
    c = np.bincount(states4.ravel(), minlength=4)
    return {
        "free": int(c[0]),
        "occupied": int(c[1]),
        "never_observed": int(c[2]),
        "uncertain": int(c[3]),
    }


def compare_maps(hybrid: Any, octomap: Any, model: Any = None) -> dict[str, Any]:
    """Compares two log-odds maps over the same rectangle, over the cells either observed.

    Args:
        hybrid: 2-D log-odds of the hybrid map (rows = y).
        octomap: 2-D log-odds of the reference, same shape.
        model: the SensorModel whose thresholds classify both maps (default: the map's).

    Returns:
        A JSON-serialisable dict:
        ``labels`` (row/column order), ``confusion`` (3x3 list, rows = hybrid state, columns =
        octomap state, over the compared cells), ``cells_total``, ``cells_compared`` (observed by
        either), ``cells_observed_both``, ``agreements``, ``disagreements``, ``agreement``
        (share of compared cells in the same state; None when no cell was observed),
        ``cohen_kappa`` (chance-corrected agreement; None when undefined), ``counts`` (per map,
        over the whole rectangle: free, occupied, never_observed, uncertain), ``thresholds``
        and ``uncertain_policy``.

    Raises:
        ValueError: arrays not 2-D, of different shapes, or not finite; a model that is not a
        SensorModel.
    """
    m = checked_sensor_model(model)
    pf, po = float(m.p_free), float(m.p_occupied)
    free, occ = thresholds(m)
    h = _as_log_odds("hybrid", hybrid)
    o = _as_log_odds("octomap", octomap)
    if h.shape != o.shape:
        raise ValueError(
            f"hybrid has shape {h.shape} but octomap has {o.shape}; accepted: the same rectangle"
        )
    h4 = _four_states(h, free, occ)
    o4 = _four_states(o, free, occ)
    compared = (h != 0.0) | (o != 0.0)
    h3 = np.minimum(h4[compared], UNKNOWN)
    o3 = np.minimum(o4[compared], UNKNOWN)
    confusion = np.bincount(h3.astype(np.int64) * 3 + o3, minlength=9).reshape(3, 3)
    n = int(compared.sum())
    agreements = int(np.trace(confusion))
    agreement: float | None = agreements / n if n else None
    kappa: float | None = None
    if n:
        chance = float((confusion.sum(axis=1) * confusion.sum(axis=0)).sum()) / (
            float(n) * float(n)
        )
        if chance < 1.0:
            kappa = (agreements / n - chance) / (1.0 - chance)
    return {
        "labels": list(LABELS),
        "rows": "hybrid",
        "columns": "octomap",
        "confusion": confusion.tolist(),
        "cells_total": int(h.size),
        "cells_compared": n,
        "cells_observed_both": int(((h != 0.0) & (o != 0.0)).sum()),
        "agreements": agreements,
        "disagreements": n - agreements,
        "agreement": agreement,
        "cohen_kappa": kappa,
        "counts": {"hybrid": _counts(h4), "octomap": _counts(o4)},
        "thresholds": {
            "p_free": pf,
            "p_occupied": po,
            "free_log_odds": float(free),
            "occupied_log_odds": float(occ),
        },
        "uncertain_policy": "uncertain cells (observed, between the thresholds) count as unknown",
    }


# Picture categories: (hybrid state, octomap state) -> colour and legend text.
_AGREE_COLOURS = {
    (FREE, FREE): ("#d9d9d9", "both free"),
    (OCCUPIED, OCCUPIED): ("#404040", "both occupied"),
    (UNKNOWN, UNKNOWN): ("#969696", "both unknown/uncertain (observed)"),
}
_DIFFER_COLOURS = {
    (FREE, OCCUPIED): ("#e41a1c", "hybrid free, OctoMap occupied"),
    (OCCUPIED, FREE): ("#377eb8", "hybrid occupied, OctoMap free"),
    (FREE, UNKNOWN): ("#ff7f00", "hybrid free, OctoMap unknown"),
    (UNKNOWN, FREE): ("#4daf4a", "hybrid unknown, OctoMap free"),
    (OCCUPIED, UNKNOWN): ("#984ea3", "hybrid occupied, OctoMap unknown"),
    (UNKNOWN, OCCUPIED): ("#00bcd4", "hybrid unknown, OctoMap occupied"),
}


def plot_difference(
    path: str | PathLike[str],
    hybrid: Any,
    octomap: Any,
    origin: tuple[int, int],
    cell: float,
    model: Any = None,
    *,
    title: str | None = None,
    dpi: int = 150,
) -> Path:
    """Draws where the two maps agree (greys) and where they differ (one colour per kind).

    Args:
        path: image file to write (format from the suffix, e.g. .png).
        hybrid, octomap: 2-D log-odds over the same rectangle (rows = y).
        origin: global cell (gx, gy) of element [0, 0].
        cell: cell size in metres (axes are in metres, y up).
        model: the SensorModel that classifies, as for compare_maps.
        title: figure title; by default the agreement rate.

    Returns:
        The path written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    if not (isinstance(cell, (int, float)) and math.isfinite(cell) and cell > 0):
        raise ValueError(f"cell = {cell!r} is invalid; accepted: a cell size in metres > 0")
    if len(origin) != 2:
        raise ValueError(f"origin = {origin!r} is invalid; accepted: a global cell (gx, gy)")
    result = compare_maps(hybrid, octomap, model)
    free, occ = thresholds(model)
    image, categories = _difference_image(hybrid, octomap, free, occ)
    colours = ["#ffffff"] + [c for _, (c, _) in categories]

    height, width = image.shape
    x0, y0 = origin[0] * cell, origin[1] * cell
    fig = Figure(figsize=(8.0, 8.0 * max(height, 1) / max(width, 1) + 1.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.imshow(
        image,
        cmap=ListedColormap(colours),
        vmin=-0.5,
        vmax=len(colours) - 0.5,
        origin="lower",
        interpolation="nearest",
        extent=(x0, x0 + width * cell, y0, y0 + height * cell),
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    present = np.bincount(image.ravel(), minlength=len(colours))
    handles = [
        Patch(
            facecolor=c, edgecolor="black", linewidth=0.3, label=f"{label} ({int(present[k + 1])})"
        )
        for k, (_, (c, label)) in enumerate(categories)
        if present[k + 1] > 0 or k < len(_AGREE_COLOURS)
    ]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=8)
    if title is None:
        agreement = result["agreement"]
        rate = "n/a" if agreement is None else f"{100.0 * agreement:.2f} %"
        title = f"hybrid vs OctoMap: agreement {rate} of {result['cells_compared']} observed cells"
    ax.set_title(title, fontsize=10)
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    return out


def _difference_image(
    hybrid: Any, octomap: Any, free: np.float32, occ: np.float32
) -> tuple[np.ndarray, list[Any]]:
    """(category index per cell: 0 = observed by neither, k + 1 = categories[k]; the
    categories, agreements first, as ((hybrid state, octomap state), (colour, label)))."""
    h = np.asarray(hybrid, dtype=np.float32)
    o = np.asarray(octomap, dtype=np.float32)
    h3 = np.minimum(_four_states(h, free, occ), UNKNOWN)
    o3 = np.minimum(_four_states(o, free, occ), UNKNOWN)
    compared = (h != 0.0) | (o != 0.0)
    categories = list(_AGREE_COLOURS.items()) + list(_DIFFER_COLOURS.items())
    lookup = np.zeros(9, dtype=np.uint8)
    for k, ((hs, os_), _) in enumerate(categories):
        lookup[hs * 3 + os_] = k + 1
    image = np.where(compared, lookup[h3.astype(np.int64) * 3 + o3], 0).astype(np.uint8)
    return image, categories


def _union_rectangle(
    a: tuple[np.ndarray, tuple[int, int]], bounds: Any
) -> tuple[tuple[int, int], int, int]:
    """(origin, width, height) of the cells covered by a dense map and/or OctoMap's bounds."""
    arr, (ox, oy) = a
    boxes = []
    if arr.size:
        boxes.append((ox, oy, ox + arr.shape[1] - 1, oy + arr.shape[0] - 1))
    if bounds is not None:
        (bx0, by0), (bx1, by1) = bounds
        boxes.append((int(bx0), int(by0), int(bx1), int(by1)))
    if not boxes:
        return (0, 0), 0, 0
    x0 = min(b[0] for b in boxes)
    y0 = min(b[1] for b in boxes)
    x1 = max(b[2] for b in boxes)
    y1 = max(b[3] for b in boxes)
    return (x0, y0), x1 - x0 + 1, y1 - y0 + 1


def _embed(
    arr: np.ndarray, origin: tuple[int, int], rect: tuple[tuple[int, int], int, int]
) -> np.ndarray:
    (rx, ry), w, h = rect
    out = np.zeros((h, w), dtype=np.float32)
    if arr.size:
        dx, dy = origin[0] - rx, origin[1] - ry
        out[dy : dy + arr.shape[0], dx : dx + arr.shape[1]] = arr
    return out


def _octomap_from_scans(scans: Any, laser: Any, cell: float, model: Any) -> tuple[Any, float]:
    """The OctoMap of the scans ((pose, ranges) pairs with the laser's beam angles, or (pose,
    ranges, angles) triples) and the seconds its insert calls took. Every returned range is
    lengthened by the model's ``hit_depth`` (staying a return), as the map credits its hits, so
    that both maps are built from the same end points."""
    import time

    from . import _core
    from .mapping import beam_angles

    max_range = float(laser.max_range)
    default_angles = beam_angles(laser)
    depth = float(model.hit_depth)
    below_max = max_range - 1e-3 * cell  # a return still (OctoMap compares in float32)
    ref = _core.OctomapReference(cell, model=model)
    pc = time.perf_counter
    spent = 0.0
    for item in scans:
        pose, ranges = item[0], item[1]
        angles = item[2] if len(item) > 2 else default_angles
        if depth > 0.0:
            r = np.asarray(ranges, dtype=np.float64)
            ranges = np.where((r > 0.0) & (r < max_range), np.minimum(r + depth, below_max), r)
        a = pc()
        ref.insert_scan(pose, ranges, angles, max_range)
        spent += pc() - a
    return ref, spent


def attach_octomap_reference(
    result: Result, out: str | PathLike[str] | None = None
) -> dict[str, Any]:
    """Build the OctoMap reference from the scans a run integrated and compare it with its map.

    The scans come from ``result.scans``: ``(pose, ranges)`` pairs (``explore(...,
    record_scans=True)``; beam angles and max range from ``result.config.laser``) or
    ``(pose, ranges, angles)`` triples (``map_log``; max range from the config as well). Each
    goes through ``OctomapReference.insert_scan`` at the map's cell size with the map's sensor
    model; only those calls are timed.

    Sets ``result.stats['reference']`` (the comparison of :func:`compare_maps` over the union of
    the cells either map observed, plus time per scan and memory of each map) and, when ``out``
    is given, writes ``out/octomap.bt`` (for octovis) and ``out/reference.png``
    (:func:`plot_difference`). Returns the reference block.

    Raises:
        ValueError: the result holds no recorded scans.
    """
    scans = getattr(result, "scans", None)
    if not scans:
        raise ValueError(
            "result.scans is empty; accepted: a result of explore(..., record_scans=True) or "
            "map_log, which record the scans they integrate"
        )
    m = result.map
    model = m.model
    cell = float(m.config.cell_size)
    max_range = float(result.config.laser.max_range)
    ref, spent = _octomap_from_scans(scans, result.config.laser, cell, model)
    dense = m.dense()
    rect = _union_rectangle(dense, ref.bounds())
    origin, width, height = rect
    mine = _embed(dense[0], dense[1], rect)
    theirs = np.asarray(ref.slice(origin, width, height), dtype=np.float32)
    block: dict[str, Any] = {"kind": "octomap", "map": result.stats.get("mapper", "hybrid")}
    block.update(compare_maps(mine, theirs, model=model))
    n = len(scans)
    mapper = block["map"]
    map_time = float(result.stats.get("timings_s", {}).get("mapping", float("nan")))
    block.update(
        {
            "rectangle": {
                "origin": [int(origin[0]), int(origin[1])],
                "width": int(width),
                "height": int(height),
            },
            "scans": n,
            "resolution_m": cell,
            "max_range_m": max_range,
            "time_per_scan_s": {mapper: map_time / n, "octomap": spent / n},
            "time_total_s": {mapper: map_time, "octomap": spent},
            "time_note": "insert calls only: the run's window + transfer (mapping timing) vs "
            "OctomapReference.insert_scan on the same scans",
            "memory_bytes": {mapper: int(m.memory_bytes()), "octomap": int(ref.memory_bytes())},
            "octomap_leaves": int(ref.leaf_count()),
            "octomap_nodes": int(ref.node_count()),
            "files": [],
        }
    )
    if out is not None:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        ref.write_bt(folder / "octomap.bt")
        name = result.stats.get("world", "")
        rate = "n/a" if block["agreement"] is None else f"{100.0 * block['agreement']:.2f} %"
        plot_difference(
            folder / "reference.png", mine, theirs, origin, cell, model=model,
            title=f"{name}: {mapper} map vs OctoMap, agreement {rate} of "
            f"{block['cells_compared']} cells observed by either",
        )  # fmt: skip
        block["files"] = ["octomap.bt", "reference.png"]
    result.stats["reference"] = block
    return block
