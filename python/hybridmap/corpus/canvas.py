"""A metric drawing surface for generated worlds: oriented boxes, convex polygons and discs set
into a boolean raster (True = obstacle), each vectorised over its own bounding window.

Rows are bottom-up (row 0 = lowest y), columns along x, as every occupancy array of the project.
A pixel belongs to a shape when its centre does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["Canvas"]

Point = tuple[float, float]


class Canvas:
    """A ``width_m`` x ``height_m`` raster of square ``res`` m pixels, all free at first."""

    def __init__(self, width_m: float, height_m: float, res: float) -> None:
        if not (res > 0 and width_m > 0 and height_m > 0):
            raise ValueError(
                f"canvas {width_m} x {height_m} m at {res} m/pixel is invalid; accepted: "
                "positive sizes"
            )
        self.res = float(res)
        self.occ = np.zeros((round(height_m / res), round(width_m / res)), dtype=bool)

    @property
    def width_m(self) -> float:
        return self.occ.shape[1] * self.res

    @property
    def height_m(self) -> float:
        return self.occ.shape[0] * self.res

    def _window(
        self, x0: float, x1: float, y0: float, y1: float
    ) -> tuple[slice, slice, np.ndarray, np.ndarray] | None:
        """Pixel slices of the world box and the centres' coordinates (columns, rows) in it."""
        h, w = self.occ.shape
        c0, c1 = max(int(math.floor(x0 / self.res)) - 1, 0), min(int(x1 / self.res) + 2, w)
        r0, r1 = max(int(math.floor(y0 / self.res)) - 1, 0), min(int(y1 / self.res) + 2, h)
        if c1 <= c0 or r1 <= r0:
            return None
        xs = (np.arange(c0, c1) + 0.5) * self.res
        ys = (np.arange(r0, r1) + 0.5) * self.res
        return slice(r0, r1), slice(c0, c1), xs[None, :], ys[:, None]

    def box(
        self, p: Point, q: Point, thickness: float, value: bool = True, extend: float = 0.0
    ) -> None:
        """The rectangle of width ``thickness`` centred on segment p-q, lengthened by ``extend``
        at both ends (flat ends: a door cut this way is exactly |pq| wide)."""
        (px, py), (qx, qy) = p, q
        length = math.hypot(qx - px, qy - py)
        if length == 0.0:
            return
        ux, uy = (qx - px) / length, (qy - py) / length
        half = 0.5 * thickness
        pad = half + extend + self.res
        win = self._window(
            min(px, qx) - pad, max(px, qx) + pad, min(py, qy) - pad, max(py, qy) + pad
        )
        if win is None:
            return
        rs, cs, xs, ys = win
        along = (xs - px) * ux + (ys - py) * uy
        across = np.abs(-(xs - px) * uy + (ys - py) * ux)
        inside = (along >= -extend) & (along <= length + extend) & (across <= half)
        view = self.occ[rs, cs]
        view[inside] = value

    def wall(self, p: Point, q: Point, thickness: float) -> None:
        """A wall along p-q whose ends reach half its thickness past p and q, so that walls meeting
        at a point close the corner. At least 0.75 pixel either side of the line, so that a slanted
        wall stays 4-connected (no ray or disc slips through a diagonal staircase)."""
        t = max(thickness, 1.5 * self.res)
        self.box(p, q, t, True, extend=0.5 * t)

    def rect(self, x0: float, y0: float, x1: float, y1: float, value: bool = True) -> None:
        """The axis-aligned rectangle [x0, x1] x [y0, y1]."""
        win = self._window(x0, x1, y0, y1)
        if win is None:
            return
        rs, cs, xs, ys = win
        inside = (xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1)
        view = self.occ[rs, cs]
        view[inside] = value

    def polygon(self, pts: Sequence[Point], value: bool = True) -> None:
        """A convex polygon (vertices in either order)."""
        arr = np.asarray(pts, dtype=np.float64)
        win = self._window(arr[:, 0].min(), arr[:, 0].max(), arr[:, 1].min(), arr[:, 1].max())
        if win is None:
            return
        rs, cs, xs, ys = win
        n = len(arr)
        signs = []
        for i in range(n):
            ax, ay = arr[i]
            bx, by = arr[(i + 1) % n]
            signs.append((bx - ax) * (ys - ay) - (by - ay) * (xs - ax))
        s = np.stack(np.broadcast_arrays(*signs))
        inside = (s >= 0).all(axis=0) | (s <= 0).all(axis=0)
        view = self.occ[rs, cs]
        view[inside] = value

    def disc(self, c: Point, r: float, value: bool = True) -> None:
        win = self._window(c[0] - r, c[0] + r, c[1] - r, c[1] + r)
        if win is None:
            return
        rs, cs, xs, ys = win
        view = self.occ[rs, cs]
        view[(xs - c[0]) ** 2 + (ys - c[1]) ** 2 <= r * r] = value
