"""Ground-truth scoring of an exploration: ``coverage_reachable`` (DESIGN §7).

The share of the free space that the robot's disc (its radius, not radius + safety) can reach
from the start which the map marks free. The reachable space is computed once per world, start
and cell size by the C++ core (:func:`hybridmap._core.reachable_reference`) at the map's
resolution; the comparison with a map is a numpy slice over the overlap of the two.

* :func:`reachable_reference` — the reference cells (mask, global cell origin, count);
* :func:`coverage_reachable` — the score of a map (state array + origin) against them;
* :func:`unseen_reachable` — the reference cells the map does not mark free (for map.png), and
  :func:`unseen_in_window` the same over a window of them (a kilometre world's map.png);
* :func:`score_result` — both at once for an exploration :class:`~hybridmap.sim.Result`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from .world import World

__all__ = [
    "ReachableReference",
    "Score",
    "coverage_of",
    "coverage_reachable",
    "reachable_reference",
    "reachable_share",
    "reference_by_state",
    "score_map",
    "score_result",
    "unseen_in_window",
    "unseen_reachable",
]

#: The map's free state (SensorModel.classify: 0 unknown, 1 free, 2 occupied, 3 uncertain).
FREE = 1
_CACHE_SIZE = 4


@dataclass(frozen=True)
class ReachableReference:
    """Reference cells of coverage: ``mask[r, c]`` is global cell (origin[0] + c, origin[1] + r)
    of edge ``cell``; True where the disc can reach and the cell lies wholly in free space."""

    mask: np.ndarray
    origin: tuple[int, int]
    cell: float
    count: int


@dataclass(frozen=True)
class Score:
    """A map's score: ``coverage_reachable`` and the reachable cells it left unseen.

    ``unseen[r, c]`` is global cell (origin[0] + c, origin[1] + r): the whole reference's frame,
    or only a window of it when one was asked for (`score_map`); ``unseen_cells`` counts them
    all either way."""

    coverage_reachable: float
    unseen: np.ndarray  # bool
    origin: tuple[int, int]
    cell: float
    unseen_cells: int


_cache: list[tuple[tuple[Any, ...], World, ReachableReference]] = []


def reachable_reference(
    world: World, cell: float, radius: float, start_xy: Sequence[float]
) -> ReachableReference:
    """The reachable free space of a disc of ``radius`` starting at ``start_xy`` in ``world``, at
    map cells of edge ``cell``: cells whose 3 x 3 samples are free pixels and whose centre the
    disc's footprint sweeps. Equal to :func:`hybridmap.sim.reference_free`, in C++.

    The last few results are kept (a world is immutable), so scoring a run and drawing its map
    compute it once."""
    # Rounded as stats.json keeps the start, so a run and its saved outputs share one result.
    x, y = round(float(start_xy[0]), 6), round(float(start_xy[1]), 6)
    key = (id(world), float(cell), float(radius), x, y)
    for k, w, ref in _cache:
        if k == key and w is world:
            return ref
    mask, origin, count = _core.reachable_reference(world.raster, cell, radius, x, y)
    ref = ReachableReference(
        mask=np.asarray(mask).view(np.bool_),
        origin=(int(origin[0]), int(origin[1])),
        cell=float(cell),
        count=int(count),
    )
    _cache.insert(0, (key, world, ref))
    del _cache[_CACHE_SIZE:]
    return ref


def reachable_share(
    world: World, cell: float, radius: float, start_xy: Sequence[float], margin: float
) -> float:
    """Share of the reachable free space of a disc of ``radius`` (:func:`reachable_reference`)
    that a disc ``margin`` larger still reaches from ``start_xy``: 1 minus it is the space that
    lies only behind passages with less than ``margin`` to spare on each side of the disc.

    Only cells both discs sweep count. A larger disc's footprint pokes further through a gap it
    cannot pass, so the share need not fall strictly as ``margin`` grows.

    A diagnostic of how hard a world is, not a score: a robot that senses and moves with
    centimetre errors cannot be expected through gaps with a few millimetres to spare, and this
    tells how much of a world lies behind them (``bench/bench_corpus.py``'s failure table)."""
    m = float(margin)
    if not (math.isfinite(m) and m >= 0.0):
        raise ValueError(f"margin = {margin!r} is invalid; accepted: a finite number >= 0 (metres)")
    ref = reachable_reference(world, cell, radius, start_xy)
    if ref.count == 0:
        return 0.0
    if m == 0.0:
        return 1.0
    wider = reachable_reference(world, cell, radius + m, start_xy)
    both = _overlap(wider.mask, wider.origin, ref)
    if both is None:
        return 0.0
    (ry, rx), (wy, wx) = both
    # (a larger disc may sweep a cell the smaller one does not: only cells both reach count)
    return int(np.count_nonzero(ref.mask[ry, rx] & wider.mask[wy, wx])) / ref.count


def _overlap(
    map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference
) -> tuple[tuple[slice, slice], tuple[slice, slice]] | None:
    """(ref slices, map slices) of the cells both arrays hold, or None if they do not meet."""
    h, w = ref.mask.shape
    mh, mw = map_states.shape
    dx, dy = int(map_origin[0]) - ref.origin[0], int(map_origin[1]) - ref.origin[1]
    x0, y0 = max(0, dx), max(0, dy)
    x1, y1 = min(w, dx + mw), min(h, dy + mh)
    if x1 <= x0 or y1 <= y0:
        return None
    return (
        (slice(y0, y1), slice(x0, x1)),
        (slice(y0 - dy, y1 - dy), slice(x0 - dx, x1 - dx)),
    )


def coverage_reachable(
    map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference
) -> float:
    """Share of the reference cells that the map (a state array, rows = y, whose [0, 0] is global
    cell ``map_origin``) marks free; 0.0 when there is no reference cell."""
    if ref.count == 0:
        return 0.0
    return _seen(map_states, map_origin, ref) / ref.count


def unseen_reachable(
    map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference
) -> np.ndarray:
    """Boolean mask in the reference's frame (``ref.origin``): reference cells the map does not
    mark free (unknown, occupied, uncertain or outside the map)."""
    unseen = ref.mask.copy()
    states = np.asarray(map_states)
    ov = _overlap(states, map_origin, ref)
    if ov is not None:
        rs, ms = ov
        unseen[rs] &= states[ms] != FREE
    return unseen


def reference_by_state(
    map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference
) -> np.ndarray:
    """How many reference cells the map holds in each state: an int64 array indexed by state
    (0 unknown, 1 free, 2 occupied, 3 uncertain); cells outside the map count as unknown. The
    unseen ones split by cause: unknown = exploration left them, occupied = the map drew an
    obstacle there."""
    counts = np.zeros(4, dtype=np.int64)
    states = np.asarray(map_states)
    ov = _overlap(states, map_origin, ref)
    if ov is not None:
        rs, ms = ov
        counts += np.bincount(states[ms][ref.mask[rs]], minlength=4)[:4]
    counts[0] += ref.count - int(counts.sum())
    return counts


Window = tuple[int, int, int, int]  # (gx0, gy0, width, height) in global cells


def unseen_in_window(
    map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference, window: Window
) -> tuple[np.ndarray, tuple[int, int]]:
    """:func:`unseen_reachable` cut to `window` (clipped to the reference): (mask, its global
    origin cell). Only the window is read and copied: a kilometre reference is not."""
    gx0, gy0, w, h = (int(v) for v in window)
    h_ref, w_ref = ref.mask.shape
    c0 = min(max(gx0 - ref.origin[0], 0), w_ref)
    c1 = min(max(gx0 + w - ref.origin[0], c0), w_ref)
    r0 = min(max(gy0 - ref.origin[1], 0), h_ref)
    r1 = min(max(gy0 + h - ref.origin[1], r0), h_ref)
    part = ReachableReference(
        ref.mask[r0:r1, c0:c1], (ref.origin[0] + c0, ref.origin[1] + r0), ref.cell, 0
    )
    return unseen_reachable(map_states, map_origin, part), part.origin


def score_map(
    world: World,
    map_states: np.ndarray,
    map_origin: Sequence[int],
    cell: float,
    radius: float,
    start_xy: Sequence[float],
    window: Window | None = None,
) -> Score:
    """The score of one map of ``world`` explored from ``start_xy`` by a disc of ``radius``; its
    unseen mask over the whole reference, or over `window` only."""
    ref = reachable_reference(world, cell, radius, start_xy)
    seen = _seen(map_states, map_origin, ref)
    if window is None:
        unseen, origin = unseen_reachable(map_states, map_origin, ref), ref.origin
    else:
        unseen, origin = unseen_in_window(map_states, map_origin, ref, window)
    return Score(
        coverage_reachable=seen / ref.count if ref.count else 0.0,
        unseen=unseen,
        origin=origin,
        cell=ref.cell,
        unseen_cells=ref.count - seen,
    )


def _seen(map_states: np.ndarray, map_origin: Sequence[int], ref: ReachableReference) -> int:
    """Reference cells the map marks free."""
    states = np.asarray(map_states)
    ov = _overlap(states, map_origin, ref)
    if ov is None:
        return 0
    rs, ms = ov
    return int(np.count_nonzero(ref.mask[rs] & (states[ms] == FREE)))


def coverage_of(
    world: World,
    config: Any,
    start: Sequence[float],
    map_states: np.ndarray,
    map_origin: Sequence[int],
) -> float:
    """``coverage_reachable`` of a map of ``world`` explored from ``start`` with ``config`` (an
    :class:`~hybridmap.config.ExplorationConfig`: its cell size and robot radius)."""
    ref = reachable_reference(world, config.map.cell_size, config.robot.radius, start)
    return coverage_reachable(map_states, map_origin, ref)


def score_result(result: Any, window: Window | None = None) -> Score:
    """The score of an exploration result (anything with ``world``, ``config``, ``map.states()``
    and ``stats['start']``, as :class:`hybridmap.sim.Result`); `window` as `score_map`."""
    if result.world is None:
        raise ValueError("result.world is None; accepted: a result that keeps its world")
    states, origin = result.map.states()
    start = result.stats["start"]
    if not (len(start) >= 2 and all(math.isfinite(float(v)) for v in start[:2])):
        raise ValueError(f"stats['start'] = {start!r} is invalid; accepted: finite (x, y, theta)")
    return score_map(
        result.world,
        states,
        origin,
        result.config.map.cell_size,
        result.config.robot.radius,
        (float(start[0]), float(start[1])),
        window,
    )
