"""Planning patches of a hybrid map's grids: the patch source (a grid plus a halo, with the
dense map's clearance), the cells of a gateway's edge line, and the planner parameters the
hierarchical planner and its benchmark share."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import _core
from ..mapping import HybridMap

#: Cells of the neighbour grids a local search may use beyond its grid's edges (>= 1: the
#: crossing cells lie one cell past the edge).
HALO_CELLS = 1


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


def copy_params(p: Any, **changes: Any) -> Any:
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


class PatchSource:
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
        pl = _core.LocalPlanner(arr, origin, self.cell, params, rect, self.model)
        return pl, origin


def gateway_lines(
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
