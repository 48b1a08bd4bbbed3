"""Frontier goals: the frontier groups of a patch (C++), each turned into a reachable goal cell."""

from __future__ import annotations

import math
from dataclasses import dataclass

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
) -> tuple[list[FrontierOption], list[tuple[tuple[float, float], int]]]:
    """Every reachable frontier representative not set aside (`SetAside.near`; None: none is),
    in group order, and the centres and group sizes of those no reachable cell serves.

    A representative (the K-means centre snapped to its group) can sit where the robot cannot
    stand, e.g. at a door jamb; the goal is then the cheapest reachable cell near it, or else
    the cheapest reachable cell of its group. Goals stay inside `region` (the current grid): a
    goal in the halo would take the robot out of the grid it is exploring."""
    cell = cfg.map.cell_size
    radius_cells = int(math.ceil((cfg.robot.radius + cfg.tuning.frontier_reach_margin) / cell))
    options: list[FrontierOption] = []
    left: list[tuple[tuple[float, float], int]] = []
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
                    left.append((look, len(cells)))
                    continue
                cost, best = found
                look = ((best[0] + 0.5) * cell, (best[1] + 0.5) * cell)
            options.append(FrontierOption(float(cost), best, look, len(cells)))
    return options, left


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
