"""A kilometre-scale test world of our own making: a campus of buildings between roads.

The campus is a grid of blocks separated by roads; every block but the central plaza holds one
building: parallel corridors along x that open through doors in the building's end walls, one
spine corridor along y that joins them, and rows of rooms between the corridors, each room with
a door onto its corridor. Trees stand along the roads and a fountain in the plaza. The default
start (the point of greatest clearance in the largest region) lies in the plaza.

``campus_occupancy`` returns the occupancy (rows bottom-up, True = obstacle) at a chosen
resolution; ``write_campus_png`` saves it as a Stage-style bitmap (black = obstacle) to be loaded
with ``--size W H``. Room widths come from a SplitMix64 stream, so the drawing is the same on
every platform and numpy version.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .world import _unit_floats

__all__ = ["CampusLayout", "campus_occupancy", "write_campus_png"]


@dataclass(frozen=True)
class CampusLayout:
    """Dimensions of the campus, metres."""

    width: float = 1200.0
    height: float = 615.0
    blocks_x: int = 8
    blocks_y: int = 4
    road: float = 12.0  # road width between blocks (and around the campus)
    lawn: float = 6.0  # free margin between a block's edge and its building
    outer_wall: float = 0.4
    inner_wall: float = 0.2
    corridor: float = 2.5
    room_depth: float = 6.0
    room_width: tuple[float, float] = (4.0, 9.0)
    door: float = 1.1
    entrance: float = 2.0
    tree: float = 1.0  # side of a square tree trunk
    tree_spacing: float = 20.0
    fountain: float = 4.0  # radius of the plaza's fountain
    seed: int = 20261215


class _Canvas:
    """A bottom-up boolean raster and rectangle fills in world metres."""

    def __init__(self, width: float, height: float, resolution: float) -> None:
        self.res = resolution
        self.occ = np.zeros((round(height / resolution), round(width / resolution)), dtype=bool)

    def fill(self, x0: float, x1: float, y0: float, y1: float, value: bool = True) -> None:
        r = self.res
        c0, c1 = max(round(x0 / r), 0), round(x1 / r)
        r0, r1 = max(round(y0 / r), 0), round(y1 / r)
        self.occ[r0 : max(r1, r0 + 1), c0 : max(c1, c0 + 1)] = value

    def disc(self, cx: float, cy: float, radius: float) -> None:
        r = self.res
        c0, c1 = max(int((cx - radius) / r), 0), int((cx + radius) / r) + 1
        r0, r1 = max(int((cy - radius) / r), 0), int((cy + radius) / r) + 1
        ys = (np.arange(r0, r1) + 0.5)[:, None] * r - cy
        xs = (np.arange(c0, c1) + 0.5)[None, :] * r - cx
        self.occ[r0:r1, c0:c1] |= xs * xs + ys * ys <= radius * radius


def _room_walls(
    cv: _Canvas, lay: CampusLayout, x0: float, x1: float, y0: float, y1: float, door_y: float,
    rand: Iterator[float],
) -> None:  # fmt: skip
    """A row of rooms filling [x0, x1] x [y0, y1], each with a door in its wall at ``door_y``
    (the corridor side); rooms are split by walls across the row."""
    t = lay.inner_wall
    lo, hi = lay.room_width
    x = x0
    while x < x1 - 1e-9:
        w = lo + (hi - lo) * next(rand)
        right = x1 if x1 - (x + w) < lo else x + w
        cx = 0.5 * (x + right)
        cv.fill(cx - 0.5 * lay.door, cx + 0.5 * lay.door, door_y - 0.5 * t, door_y + 0.5 * t, False)
        if right < x1:
            cv.fill(right - 0.5 * t, right + 0.5 * t, y0, y1)
        x = right


def _building(
    cv: _Canvas, lay: CampusLayout, x0: float, x1: float, y0: float, y1: float,
    rand: Iterator[float],
) -> None:  # fmt: skip
    """One building in [x0, x1] x [y0, y1]: wings of two room rows around a corridor along x,
    a spine corridor along y through the middle, entrances at every corridor's ends."""
    t_out, t = lay.outer_wall, lay.inner_wall
    cv.fill(x0, x1, y0, y0 + t_out)
    cv.fill(x0, x1, y1 - t_out, y1)
    cv.fill(x0, x0 + t_out, y0, y1)
    cv.fill(x1 - t_out, x1, y0, y1)
    inner_y0, inner_y1 = y0 + t_out, y1 - t_out
    wing = 2 * lay.room_depth + lay.corridor + 2 * t
    n_wings = max(1, int((inner_y1 - inner_y0) // wing))
    pitch = (inner_y1 - inner_y0) / n_wings
    sx = 0.5 * (x0 + x1)
    half_spine = 0.5 * lay.corridor
    for k in range(n_wings):
        wy0 = inner_y0 + k * pitch
        wy1 = wy0 + pitch
        cy = 0.5 * (wy0 + wy1)
        c0, c1 = cy - 0.5 * lay.corridor, cy + 0.5 * lay.corridor
        # Walls between wings and along the corridor; doors are cut by the room rows.
        if k > 0:
            cv.fill(x0, x1, wy0 - 0.5 * t, wy0 + 0.5 * t)
        cv.fill(x0, x1, c0 - t, c0)
        cv.fill(x0, x1, c1, c1 + t)
        for xa, xb in ((x0 + t_out, sx - half_spine - t), (sx + half_spine + t, x1 - t_out)):
            _room_walls(cv, lay, xa, xb, wy0, c0 - t, c0 - 0.5 * t, rand)
            _room_walls(cv, lay, xa, xb, c1 + t, wy1, c1 + 0.5 * t, rand)
        # Entrances at both ends of the corridor.
        e0, e1 = cy - 0.5 * lay.entrance, cy + 0.5 * lay.entrance
        cv.fill(x0, x0 + t_out, e0, e1, False)
        cv.fill(x1 - t_out, x1, e0, e1, False)
        cv.fill(x0 + t_out, x1 - t_out, c0, c1, False)
    # The spine: walls along it, open where it crosses the corridors, entrances at its ends.
    cv.fill(sx - half_spine - t, sx - half_spine, inner_y0, inner_y1)
    cv.fill(sx + half_spine, sx + half_spine + t, inner_y0, inner_y1)
    cv.fill(sx - half_spine, sx + half_spine, y0, y1, False)
    for k in range(n_wings):
        cy = inner_y0 + (k + 0.5) * pitch
        cv.fill(sx - half_spine - t, sx + half_spine + t, cy - 0.5 * lay.corridor,
                cy + 0.5 * lay.corridor, False)  # fmt: skip


def _trees(cv: _Canvas, lay: CampusLayout) -> None:
    """Square trunks along the middle of every road, skipping the crossings."""
    bw = (lay.width - (lay.blocks_x + 1) * lay.road) / lay.blocks_x
    bh = (lay.height - (lay.blocks_y + 1) * lay.road) / lay.blocks_y
    half = 0.5 * lay.tree
    for j in range(lay.blocks_y + 1):  # roads along x
        cy = j * (bh + lay.road) + 0.5 * lay.road
        for i in range(lay.blocks_x):
            bx = lay.road + i * (bw + lay.road)
            for x in np.arange(bx + 0.5 * lay.tree_spacing, bx + bw, lay.tree_spacing):
                cv.fill(x - half, x + half, cy - half, cy + half)
    for i in range(lay.blocks_x + 1):  # roads along y
        cx = i * (bw + lay.road) + 0.5 * lay.road
        for j in range(lay.blocks_y):
            by = lay.road + j * (bh + lay.road)
            for y in np.arange(by + 0.5 * lay.tree_spacing, by + bh, lay.tree_spacing):
                cv.fill(cx - half, cx + half, y - half, y + half)


def campus_occupancy(resolution: float = 0.1, layout: CampusLayout | None = None) -> np.ndarray:
    """The campus as a boolean raster (True = obstacle), rows bottom-up, ``resolution`` m/pixel."""
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution = {resolution!r} is invalid; accepted: a number > 0 (m/px)")
    lay = layout or CampusLayout()
    cv = _Canvas(lay.width, lay.height, resolution)
    rand = _unit_floats(lay.seed)
    bw = (lay.width - (lay.blocks_x + 1) * lay.road) / lay.blocks_x
    bh = (lay.height - (lay.blocks_y + 1) * lay.road) / lay.blocks_y
    plaza = (lay.blocks_x // 2, lay.blocks_y // 2)
    for j in range(lay.blocks_y):
        for i in range(lay.blocks_x):
            bx0 = lay.road + i * (bw + lay.road)
            by0 = lay.road + j * (bh + lay.road)
            if (i, j) == plaza:
                cv.disc(bx0 + 0.5 * bw, by0 + 0.5 * bh, lay.fountain)
                continue
            m = lay.lawn
            _building(cv, lay, bx0 + m, bx0 + bw - m, by0 + m, by0 + bh - m, rand)
    _trees(cv, lay)
    t = lay.outer_wall  # the campus fence
    cv.fill(0.0, lay.width, 0.0, t)
    cv.fill(0.0, lay.width, lay.height - t, lay.height)
    cv.fill(0.0, t, 0.0, lay.height)
    cv.fill(lay.width - t, lay.width, 0.0, lay.height)
    return cv.occ


def write_campus_png(
    path: str | os.PathLike[str], resolution: float = 0.1, layout: CampusLayout | None = None
) -> tuple[float, float]:
    """Write the campus as a Stage-style bitmap (black obstacles on white, top row = greatest y)
    and return its size in metres, for ``--size W H``."""
    from PIL import Image

    from .io import atomic_write

    lay = layout or CampusLayout()
    occ = campus_occupancy(resolution, lay)
    # Mode "1" (one bit a pixel): a kilometre bitmap stays a few megabytes on disk.
    image = Image.fromarray(~occ[::-1]).convert("1")
    with atomic_write(path, "wb") as f:
        image.save(f, format="PNG", optimize=False)
    return (lay.width, lay.height)
