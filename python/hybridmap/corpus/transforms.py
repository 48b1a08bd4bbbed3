"""Geometric variants of a world raster: scaled, rotated by quarter turns or any angle, mirrored.

A raster is (occupancy, res_x, res_y), occupancy True = obstacle with rows bottom-up. Scaling
changes the pixel size only (exact); quarter turns and mirrors permute pixels (exact); any other
angle resamples onto square pixels (nearest pixel centre), whatever falls outside the source
being solid, as outside every world.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["Raster", "apply", "mirror", "rotate", "rotate90", "scale"]

Raster = tuple[np.ndarray, float, float]


def scale(r: Raster, factor: float) -> Raster:
    occ, rx, ry = r
    if not factor > 0:
        raise ValueError(f"scale factor = {factor!r} is invalid; accepted: a number > 0")
    return occ, rx * factor, ry * factor


def rotate90(r: Raster, quarter_turns: int) -> Raster:
    """Counter-clockwise by ``quarter_turns`` x 90 degrees (rows bottom-up, so the array turns
    clockwise as printed)."""
    occ, rx, ry = r
    k = int(quarter_turns) % 4
    out = np.ascontiguousarray(np.rot90(occ, -k))
    return (out, ry, rx) if k % 2 else (out, rx, ry)


def mirror(r: Raster) -> Raster:
    """Mirrored across a vertical line (x -> -x)."""
    occ, rx, ry = r
    return np.ascontiguousarray(occ[:, ::-1]), rx, ry


def rotate(r: Raster, degrees: float) -> Raster:
    """Counter-clockwise by ``degrees``, resampled to square pixels of the finer source pixel
    size; the bounding box of the turned raster, solid outside the source."""
    occ, rx, ry = r
    h, w = occ.shape
    res = min(rx, ry)
    t = math.radians(degrees)
    c, s = math.cos(t), math.sin(t)
    wm, hm = w * rx, h * ry
    corners = np.array([[0, 0], [wm, 0], [0, hm], [wm, hm]])
    xr = corners[:, 0] * c - corners[:, 1] * s
    yr = corners[:, 0] * s + corners[:, 1] * c
    x0, y0 = xr.min(), yr.min()
    ow = int(math.ceil((xr.max() - x0) / res))
    oh = int(math.ceil((yr.max() - y0) / res))
    xs = x0 + (np.arange(ow)[None, :] + 0.5) * res
    ys = y0 + (np.arange(oh)[:, None] + 0.5) * res
    # Inverse rotation of each output pixel centre into the source.
    sx = c * xs + s * ys
    sy = -s * xs + c * ys
    px = np.floor(sx / rx).astype(np.int64)
    py = np.floor(sy / ry).astype(np.int64)
    inside = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    out = np.ones((oh, ow), dtype=bool)
    out[inside] = occ[py[inside], px[inside]]
    return out, res, res


def apply(r: Raster, steps: Sequence[Sequence[Any]]) -> Raster:
    """Applies ``steps`` in order: ["scale", f], ["rot90", k], ["mirror"], ["rotate", degrees]."""
    for step in steps:
        op, *args = step
        if op == "scale":
            r = scale(r, float(args[0]))
        elif op == "rot90":
            r = rotate90(r, int(args[0]))
        elif op == "mirror":
            r = mirror(r)
        elif op == "rotate":
            r = rotate(r, float(args[0]))
        else:
            raise ValueError(
                f"transform {op!r} is not known; accepted: scale, rot90, mirror, rotate"
            )
    return r
