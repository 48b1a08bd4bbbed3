"""Frontier goals: the frontier groups of a patch (C++), each turned into a reachable goal cell."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import _core
from ..config import ExplorationConfig
from ..planning import PatchPlanner
from .goals import SetAside

Region = tuple[int, int, int, int]


@dataclass(frozen=True)
class FrontierOption:
    """A frontier group's representative as a goal: the reachable `cell` to drive to, its path
    `cost`, the point to face on arrival (`look`), and the group's size in cells (its gain)."""

    cost: float
    cell: tuple[int, int]
    look: tuple[float, float]
    size: int
    #: The group's cells (global, (size, 2)); shared by the options of one group.
    cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), np.int64), compare=False,
                              repr=False)  # fmt: skip


def frontier_groups(
    patch: np.ndarray,
    origin: tuple[int, int],
    region: Region | None,
    cfg: ExplorationConfig,
    model: _core.SensorModel,
    k: int | None = None,
) -> list[_core.FrontierGroup]:
    """The frontier groups of `patch` inside `region` (C++ extraction and K-means)."""
    return list(
        _core.extract_frontiers(
            patch,
            origin,
            region,
            cfg.frontier_min_size,
            cfg.frontier_k if k is None else k,
            model,
        )
    )


def frontier_options(
    planner: PatchPlanner,
    patch: np.ndarray,
    origin: tuple[int, int],
    region: Region | None,
    cfg: ExplorationConfig,
    model: _core.SensorModel,
    set_aside: SetAside | None,
    retry: bool = False,
) -> tuple[list[FrontierOption], list[tuple[tuple[float, float], np.ndarray]]]:
    """Every reachable frontier representative not set aside (`SetAside.near`; None: none is),
    in group order, and the centres and group cells of those no reachable cell serves.

    A representative (the K-means centre snapped to its group) can sit where the robot cannot
    stand, e.g. at a door jamb; the goal is then the cheapest reachable cell near it, or else
    the cheapest reachable cell of its group. Goals stay inside `region` (the current grid): a
    goal in the halo would take the robot out of the grid it is exploring."""
    cell = cfg.map.cell_size
    radius_cells = int(math.ceil((cfg.robot.radius + cfg.tuning.frontier_reach_margin) / cell))
    options: list[FrontierOption] = []
    left: list[tuple[tuple[float, float], np.ndarray]] = []
    for grp in frontier_groups(patch, origin, region, cfg, model):
        reps = np.asarray(grp.representatives, dtype=np.int64).reshape(-1, 2)
        centres = (reps + 0.5) * cell
        keep = np.ones(len(reps), dtype=bool)
        if set_aside is not None:
            keep = ~set_aside.near(centres, retry)
        cells = np.asarray(grp.cells, dtype=np.int64).reshape(-1, 2)
        for rep, ctr in zip(reps[keep], centres[keep]):
            cost, best = planner.best_near((int(rep[0]), int(rep[1])), radius_cells, region)
            look = (float(ctr[0]), float(ctr[1]))
            if best is None:
                found = _cheapest_cell(planner, cells, origin, region)
                if found is None:
                    left.append((look, cells))
                    continue
                cost, best = found
                look = ((best[0] + 0.5) * cell, (best[1] + 0.5) * cell)
            options.append(FrontierOption(float(cost), best, look, len(cells), cells))
    return options, left


#: The 8 neighbour offsets of a cell.
_NEIGHBOURS = np.array([(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy])


def leads_to_room(
    read: Callable[[tuple[int, int], int], np.ndarray],
    cells: np.ndarray,
    model: _core.SensorModel,
    room_cells: float,
) -> bool:
    """Whether the unknown that a frontier group (`cells`, global, (k, 2)) borders has room for
    the robot: an unknown 8-neighbour of the group at least `room_cells` (cell centre to cell
    centre) from every cell the map marks occupied.

    A group whose unknown neighbours all lie closer than that to an obstacle borders a pocket
    no pose of the robot's disc can enter: the unseen inside of a piece of furniture seen
    through a gap in its outline, a crack between two obstacles. Only the map's occupied cells
    count as obstacles (unknown and uncertain ones may be free), so the test errs towards
    "room". `read(origin, side)` gives the map's log-odds over a square of cells (unknown
    beyond the map: `Explorer.map_patch`); a square round the group is read."""
    if len(cells) == 0:
        return False
    m = int(np.ceil(room_cells)) + 2
    lo = cells.min(axis=0) - m
    side = int((cells.max(axis=0) - lo).max()) + m + 1
    win = read((int(lo[0]), int(lo[1])), side)
    occupied = win > model.occupied_threshold
    room = _core.distance_transform(occupied.astype(np.uint8)) >= room_cells
    room &= win == 0
    nb = (cells[:, None, :] + _NEIGHBOURS[None, :, :]).reshape(-1, 2) - lo
    return bool(room[nb[:, 1], nb[:, 0]].any())


def _cheapest_cell(
    planner: PatchPlanner, cells: np.ndarray, origin: tuple[int, int], region: Region | None
) -> tuple[float, tuple[int, int]] | None:
    """The reachable cell of `cells` (global, (k, 2)) of least cost inside `region`, if any."""
    if len(cells) == 0:
        return None
    costs = planner.cost_at(cells)
    if region is not None:
        cx, cy = cells[:, 0] - origin[0], cells[:, 1] - origin[1]
        inside = (
            (cx >= region[0])
            & (cx < region[0] + region[2])
            & (cy >= region[1])
            & (cy < region[1] + region[3])
        )
        costs = np.where(inside, costs, np.inf)
    k = int(np.argmin(costs))
    if not np.isfinite(costs[k]):
        return None
    return float(costs[k]), (int(cells[k, 0]), int(cells[k, 1]))


def passable_mask(
    patch: np.ndarray,
    origin: tuple[int, int],
    model: _core.SensorModel,
    starts: Sequence[tuple[int, int]],
    radius_m: float,
    cell: float,
    sub: int = 1,
) -> np.ndarray:
    """The cells of `patch` (log-odds, [r, c] = global cell origin + (c, r)) where a disc of
    `radius_m` could stand, reached from one of the global cells `starts`, if every cell the map
    does not mark occupied were free: the most the robot could reach were the unknown all free
    (C++ flood fill of `WorldRaster.reachable_mask`; the patch is ringed with free cells, as the
    world beyond the map is unknown). The disc's centre and the occupied cells are sampled
    `sub` x `sub` times a cell: at `sub` 1 the disc stands only at cell centres, at 2 also on
    cell boundaries (the middle of a gap an even number of cells wide), and `radius_m` is the
    distance kept from those samples. A cell is in the mask if any of its samples is. bool, the
    patch's shape."""
    if sub < 1:
        raise ValueError(f"sub = {sub} is invalid; accepted: an integer >= 1")
    step = cell / sub
    pad = int(math.ceil(radius_m / step)) + 2
    h, w = patch.shape[0] * sub, patch.shape[1] * sub
    occ = np.zeros((h + 2 * pad, w + 2 * pad), dtype=np.uint8)
    blocked = patch > model.occupied_threshold
    if sub > 1:
        blocked = np.repeat(np.repeat(blocked, sub, axis=0), sub, axis=1)
    occ[pad:-pad, pad:-pad] = blocked
    x0, y0 = origin[0] * cell - pad * step, origin[1] * cell - pad * step
    raster = _core.WorldRaster(occ, step, step, x0, y0)
    mask = np.zeros(occ.shape, dtype=bool)
    for start in starts:
        # the sample nearest the start cell's centre
        c = (start[0] - origin[0]) * sub + sub // 2 + pad
        r = (start[1] - origin[1]) * sub + sub // 2 + pad
        sx, sy = x0 + (c + 0.5) * step, y0 + (r + 0.5) * step
        inside = 0 <= r < occ.shape[0] and 0 <= c < occ.shape[1]
        if inside and not mask[r, c] and not raster.occupied_at(sx, sy):  # (a new component)
            mask |= np.asarray(raster.reachable_mask(sx, sy, radius_m), dtype=bool)
    mask = mask[pad:-pad, pad:-pad]
    if sub == 1:
        return mask
    return np.asarray(mask.reshape(patch.shape[0], sub, patch.shape[1], sub).any(axis=(1, 3)))


def averaged_points(
    poses: np.ndarray, ranges: np.ndarray, angles: np.ndarray, max_range: float, sigma: float
) -> np.ndarray | None:
    """World points (k, 2) of scans taken from one pose (`poses` (n, 3), `ranges` (n, beams)):
    each beam's returns from its nearest surface (within 4 `sigma` of its least: a beam grazing
    an edge returns from two surfaces in turn, and no average may lie between them) averaged,
    so the noise falls by the root of the returns. None when the scans are not of one pose."""
    if len(poses) == 0 or np.ptp(poses, axis=0).max() > 1e-9:
        return None
    r = np.where(np.isfinite(ranges) & (ranges > 0.0) & (ranges < max_range), ranges, np.inf)
    least = r.min(axis=0)
    keep = np.isfinite(r) & (r <= least[None, :] + 4.0 * sigma)
    n = keep.sum(axis=0)
    seen = n > 0
    mean = np.where(keep, r, 0.0).sum(axis=0)[seen] / n[seen]
    x, y, th = poses[0]
    phi = th + angles[seen]
    return np.stack([x + mean * np.cos(phi), y + mean * np.sin(phi)], axis=1)


def passage_clearance(
    points: np.ndarray,
    neck: tuple[float, float],
    heading: float,
    radius: float,
    along: float = 0.3,
    across: float = 0.2,
    step: float = 0.005,
) -> float | None:
    """How far a disc's centre can keep from `points` (k, 2) on its best way through the
    passage at `neck`, the way running at `heading` (rad): for each cross-section within
    `along` metres of the neck, the most clearance over centres within `across` metres of the
    way's line; the least of those. None when the points do not show the passage: nothing
    within `radius` + 0.15 m of the neck on one of its sides."""
    u = np.array([math.cos(heading), math.sin(heading)])
    n = np.array([-u[1], u[0]])
    rel = points - np.asarray(neck)
    near = np.hypot(rel[:, 0], rel[:, 1]) < radius + 0.15
    side = rel[near] @ n
    if not (np.any(side > 0.0) and np.any(side < 0.0)):
        return None
    s = np.arange(-along, along + 1e-9, 4 * step)
    t = np.arange(-across, across + 1e-9, step)
    centres = (
        np.asarray(neck)[None, None, :] + s[:, None, None] * u + t[None, :, None] * n
    ).reshape(-1, 2)
    d = np.hypot(
        centres[:, None, 0] - points[None, :, 0], centres[:, None, 1] - points[None, :, 1]
    ).min(axis=1)
    return float(d.reshape(len(s), len(t)).max(axis=1).min())


#: What a measured passage is (`passable_clearance_verdict`).
MEASURED_NARROW = "narrower than the robot"
MEASURED_TIGHT = "as wide as the robot within the measurement's error, not passed"
MEASURED_WIDE = "wide enough, not passed"
MEASURED_UNSEEN = "not in view"


def passable_clearance_verdict(
    clearance: float | None, radius: float, sigma: float, scans: int, step: float = 0.005
) -> str:
    """What a passage whose measured clearance (`passage_clearance`, over `scans` averaged
    scans with range noise `sigma`) is to a disc of `radius`: narrower only when short of it by
    more than 3 standard errors of the average and half the centres' `step` (the best centre
    can be missed by that much), so a passage the robot fits through is never called narrower
    on noise; wide at the radius or more; in between, too near the robot's width to tell
    (`MEASURED_TIGHT`). Only a narrower one lets the run end complete."""
    if clearance is None or scans <= 0:
        return MEASURED_UNSEEN
    if clearance < radius - 3.0 * sigma / math.sqrt(scans) - 0.5 * step:
        return MEASURED_NARROW
    if clearance < radius:
        return MEASURED_TIGHT
    return MEASURED_WIDE
