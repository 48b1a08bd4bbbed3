"""``scans.npz`` in a run folder: every scan a run integrated, with its sensor pose, so that the
run can be replayed (``hybridmap animate``).

Arrays: ``poses`` (n, 3) float64 sensor poses; ``ranges`` (n, beams) float32 (a no-return at the
range cap, a dropped beam NaN; shorter scans padded with NaN); ``angles`` the beam angles
relative to the heading, (beams,) when every scan shares them, else (n, beams) padded with NaN;
``max_range`` and ``dt`` (simulated seconds per scan; 0 for a log or a bag) as scalars.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .io import atomic_write

__all__ = ["SCANS_FILE", "RunScans", "read_scans", "write_scans"]

SCANS_FILE = "scans.npz"


@dataclass
class RunScans:
    poses: np.ndarray
    ranges: np.ndarray
    angles: np.ndarray
    max_range: float
    dt: float

    def __len__(self) -> int:
        return len(self.poses)

    def scan(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(ranges, angles) of scan i as float64, padding removed."""
        a = self.angles if self.angles.ndim == 1 else self.angles[i]
        r = self.ranges[i].astype(np.float64)
        keep = ~np.isnan(a)
        return r[keep], a[keep].astype(np.float64)


def _stack(rows: list[np.ndarray], dtype: Any) -> np.ndarray:
    width = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), width), np.nan, dtype=dtype)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


def write_scans(
    path: str | os.PathLike[str], scans: list[Any], default_angles: np.ndarray,
    max_range: float, dt: float,
) -> Path:  # fmt: skip
    """Write ``(pose, ranges)`` pairs (explore) or ``(pose, ranges, angles)`` triples (map-log,
    map-bag) to ``path``."""
    poses = np.array([s[0] for s in scans], dtype=np.float64).reshape(-1, 3)
    ranges = _stack([np.asarray(s[1]) for s in scans], np.float32)
    angle_rows = [np.asarray(s[2] if len(s) > 2 else default_angles) for s in scans]
    shared = all(
        len(a) == len(angle_rows[0]) and np.array_equal(a, angle_rows[0]) for a in angle_rows
    )
    angles = (
        np.asarray(angle_rows[0] if angle_rows else default_angles, dtype=np.float64)
        if shared
        else _stack(angle_rows, np.float32)
    )
    path = Path(path)
    with atomic_write(path, "wb") as f:
        np.savez_compressed(
            f, poses=poses, ranges=ranges, angles=angles,
            max_range=np.float64(max_range), dt=np.float64(dt),
        )  # fmt: skip
    return path


def read_scans(path: str | os.PathLike[str]) -> RunScans:
    """Read a ``scans.npz``; ValueError naming the file when it is not one."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            return RunScans(
                z["poses"], z["ranges"], z["angles"], float(z["max_range"]), float(z["dt"])
            )
    except (KeyError, ValueError, OSError, EOFError) as e:
        if isinstance(e, FileNotFoundError):
            raise
        raise ValueError(
            f"'{path}' is not a scans file ({e}); accepted: the scans.npz a run wrote"
        ) from None
