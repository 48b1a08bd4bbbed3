"""SLAM-like damage applied to a clean occupancy raster (True = obstacle, rows bottom-up).

What real occupancy maps show and clean plans lack: speckle (isolated obstacle pixels in free
space and a ragged edge along walls), walls broken by gaps narrower than the robot (the laser
sees through them, the disc does not fit), and unknown islands (blobs never observed; a map_server
map's unknown is solid to the simulator). Every function takes a numpy Generator and returns a
new array; nothing loops over pixels.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["apply", "speckle", "unknown_islands", "wall_gaps"]

#: Widest gap cut into a wall, metres: below the robot's diameter (0.5 m) by more than a pixel.
MAX_GAP = 0.45


def _boundary(occ: np.ndarray) -> np.ndarray:
    """Free pixels with an obstacle among their 4 neighbours (inside the raster)."""
    near = np.zeros_like(occ)
    near[1:, :] |= occ[:-1, :]
    near[:-1, :] |= occ[1:, :]
    near[:, 1:] |= occ[:, :-1]
    near[:, :-1] |= occ[:, 1:]
    out: np.ndarray = near & ~occ
    return out


def speckle(
    occ: np.ndarray, res: float, rng: np.random.Generator, density: float, edge_density: float
) -> np.ndarray:
    """Sets ``density`` free pixels per square metre (one-pixel false hits in the open) and a
    share ``edge_density`` of the free pixels along obstacles (a ragged wall surface) to
    obstacle."""
    out = occ.copy()
    free = ~occ
    out |= free & (rng.random(occ.shape) < density * res * res)
    out |= _boundary(occ) & (rng.random(occ.shape) < edge_density)
    return out


def wall_gaps(
    occ: np.ndarray, res: float, rng: np.random.Generator, count: int, widths: tuple[float, float]
) -> np.ndarray:
    """Cuts ``count`` square notches, ``widths`` metres wide (at most :data:`MAX_GAP`), centred on
    wall pixels that border free space: through walls thinner than the notch they leave a gap
    narrower than the robot."""
    lo, hi = widths
    if not (0 < lo <= hi <= MAX_GAP):
        raise ValueError(
            f"gap widths = {widths!r} are invalid; accepted: 0 < lo <= hi <= {MAX_GAP}"
        )
    out = occ.copy()
    inner = np.zeros_like(occ)
    inner[1:-1, 1:-1] = True  # keep the raster's frame: a gap there would open onto nothing
    near_free = _boundary(~occ) & inner  # obstacle pixels with a free 4-neighbour
    rows, cols = np.nonzero(near_free)
    if len(rows) == 0 or count <= 0:
        return out
    picks = rng.choice(len(rows), size=min(count, len(rows)), replace=False)
    sizes = rng.uniform(lo, hi, size=len(picks))
    h, w = occ.shape
    for k, size in zip(picks, sizes):
        half = max(int(round(0.5 * size / res)), 0)
        r, c = int(rows[k]), int(cols[k])
        out[
            max(r - half, 1) : min(r + half + 1, h - 1), max(c - half, 1) : min(c + half + 1, w - 1)
        ] = False
    return out


def unknown_islands(
    occ: np.ndarray, res: float, rng: np.random.Generator, count: int, sizes: tuple[float, float]
) -> np.ndarray:
    """Adds ``count`` solid blobs (unions of 2-4 ellipses, ``sizes`` metres across) centred on
    free pixels: patches a SLAM map never observed."""
    out = occ.copy()
    rows, cols = np.nonzero(~occ)
    if len(rows) == 0 or count <= 0:
        return out
    h, w = occ.shape
    for k in rng.choice(len(rows), size=min(count, len(rows)), replace=False):
        cy, cx = (int(rows[k]) + 0.5) * res, (int(cols[k]) + 0.5) * res
        size = float(rng.uniform(*sizes))
        for _ in range(int(rng.integers(2, 5))):
            ex, ey = cx + rng.normal(0, 0.25 * size), cy + rng.normal(0, 0.25 * size)
            a = 0.5 * size * float(rng.uniform(0.4, 1.0))
            b = 0.5 * size * float(rng.uniform(0.4, 1.0))
            th = float(rng.uniform(0, math.pi))
            reach = max(a, b)
            c0, c1 = max(int((ex - reach) / res), 0), min(int((ex + reach) / res) + 2, w)
            r0, r1 = max(int((ey - reach) / res), 0), min(int((ey + reach) / res) + 2, h)
            if c1 <= c0 or r1 <= r0:
                continue
            xs = (np.arange(c0, c1)[None, :] + 0.5) * res - ex
            ys = (np.arange(r0, r1)[:, None] + 0.5) * res - ey
            u = math.cos(th) * xs + math.sin(th) * ys
            v = -math.sin(th) * xs + math.cos(th) * ys
            out[r0:r1, c0:c1] |= (u / a) ** 2 + (v / b) ** 2 <= 1.0
    return out


def apply(occ: np.ndarray, res: float, seed: int, damage: dict[str, Any]) -> np.ndarray:
    """The damage described by ``damage`` (keys ``islands`` [count, min m, max m], ``gaps``
    [count, min m, max m], ``speckle`` [pixels per m², edge share]; applied in that order) with a
    generator seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    out = occ
    unknown = set(damage) - {"islands", "gaps", "speckle"}
    if unknown:
        raise ValueError(f"damage {sorted(unknown)} is not known; accepted: islands, gaps, speckle")
    if "islands" in damage:
        n, a, b = damage["islands"]
        out = unknown_islands(out, res, rng, int(n), (float(a), float(b)))
    if "gaps" in damage:
        n, a, b = damage["gaps"]
        out = wall_gaps(out, res, rng, int(n), (float(a), float(b)))
    if "speckle" in damage:
        d, e = damage["speckle"]
        out = speckle(out, res, rng, float(d), float(e))
    return out
