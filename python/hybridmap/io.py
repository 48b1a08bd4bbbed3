"""Files a user keeps: ROS map_server PGM + YAML, and the saved hybrid map.

Everything is written atomically (a temporary file in the same folder, then ``os.replace``),
so an interrupted run never leaves a half-written file where a good one was.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import struct
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .config import MapConfig

MAGIC = b"HYBRIDMAP\x00"
FORMAT_VERSION = 1

# ROS map_server trinary values.
PGM_FREE = 254
PGM_OCCUPIED = 0
PGM_UNKNOWN = 205


class MapFileError(ValueError):
    """A saved map that is missing, truncated, altered or of another format."""


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "wb") -> Iterator[Any]:
    """Open a temporary file beside ``path``; on success it replaces ``path`` in one step."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); a map file gets the usual permissions.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def trinary(logodds: np.ndarray, free_threshold: float, occupied_threshold: float) -> np.ndarray:
    """map_server values of a log-odds array (rows = y): free 254, occupied 0, unknown 205."""
    out = np.full(logodds.shape, PGM_UNKNOWN, dtype=np.uint8)
    out[(logodds != 0) & (logodds < free_threshold)] = PGM_FREE
    out[logodds > occupied_threshold] = PGM_OCCUPIED
    return out


#: Map rows converted and written at a time by :func:`write_map_server`.
PGM_BLOCK_ROWS = 256


def write_map_server(
    stem: str | os.PathLike[str],
    logodds: np.ndarray,
    origin_xy: tuple[float, float],
    resolution: float,
    free_threshold: float,
    occupied_threshold: float,
    p_free: float = MapConfig.p_free,
    p_occupied: float = MapConfig.p_occupied,
) -> tuple[Path, Path]:
    """Write ``stem.pgm`` and ``stem.yaml`` in ROS map_server format.

    ``logodds`` rows grow with y; the PGM's first row is the top (largest y), as map_server reads
    it. ``origin_xy`` is the world position of the lower-left corner of cell [0, 0]. The values
    are converted and written :data:`PGM_BLOCK_ROWS` rows at a time: no second map-sized copy.
    """
    lo = np.asarray(logodds)
    if lo.ndim != 2:
        raise ValueError(f"logodds shape = {lo.shape} is invalid; accepted: a 2D array")
    h, w = lo.shape

    def blocks() -> Iterator[np.ndarray]:
        for top in range(h, 0, -PGM_BLOCK_ROWS):
            rows = lo[max(top - PGM_BLOCK_ROWS, 0) : top]
            yield trinary(rows, free_threshold, occupied_threshold)[::-1]

    return write_map_server_blocks(stem, w, h, blocks(), origin_xy, resolution)


def write_map_server_blocks(
    stem: str | os.PathLike[str],
    width: int,
    height: int,
    blocks: Iterable[np.ndarray],
    origin_xy: tuple[float, float],
    resolution: float,
) -> tuple[Path, Path]:
    """Write ``stem.pgm`` and ``stem.yaml`` from map_server values (254 free, 0 occupied, 205
    unknown) handed over in blocks of whole rows, top row (largest y) first, each ``(k, width)``
    uint8, ``height`` rows in all: a map is written without ever being dense in memory."""
    import yaml

    stem = Path(stem)
    pgm = stem.with_suffix(".pgm")
    yml = stem.with_suffix(".yaml")
    written = 0
    with atomic_write(pgm) as f:
        f.write(f"P5\n# hybridmap\n{width} {height}\n255\n".encode("ascii"))
        for block in blocks:
            b = np.asarray(block, dtype=np.uint8)
            if b.ndim != 2 or b.shape[1] != width:
                raise ValueError(
                    f"PGM block of shape {b.shape} is invalid; accepted: (rows, {width}) uint8"
                )
            f.write(np.ascontiguousarray(b).tobytes())
            written += b.shape[0]
        if written != height:
            raise ValueError(f"PGM blocks hold {written} rows; accepted: exactly {height}")
    meta = {
        "image": pgm.name,
        "resolution": float(resolution),
        "origin": [float(origin_xy[0]), float(origin_xy[1]), 0.0],
        "negate": 0,
        # map_server: p = (255 - v) / 255; 254 -> 0.004 (free), 0 -> 1.0 (occupied), 205 -> 0.196.
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    with atomic_write(yml, "w") as f:
        yaml.safe_dump(meta, f, sort_keys=False)
    return pgm, yml


def save_hybrid_map(
    path: str | os.PathLike[str],
    grids: dict[tuple[int, int], np.ndarray],
    header: dict[str, Any],
) -> Path:
    """Save grids and a JSON header (parameters, graph, ...) in the versioned format.

    Layout: MAGIC, u32 version, u64 header length, header JSON (utf-8), then the grids as
    float32 little-endian blocks in the order the header lists them, then the SHA-256 of
    everything before it.
    """
    path = Path(path)
    keys = sorted(grids)
    head = dict(header)
    head["format_version"] = FORMAT_VERSION
    head["grids"] = [[int(k[0]), int(k[1])] for k in keys]
    n = None
    for k in keys:
        a = grids[k]
        if a.ndim != 2 or a.shape[0] != a.shape[1] or (n is not None and a.shape[0] != n):
            raise MapFileError(
                f"grid {k} has shape {a.shape}; accepted: N x N, the same N for all grids"
            )
        n = a.shape[0]
    head["grid_cells_stored"] = int(n or 0)
    blob = json.dumps(head, sort_keys=True).encode("utf-8")
    buf = io.BytesIO()
    buf.write(MAGIC)
    buf.write(struct.pack("<IQ", FORMAT_VERSION, len(blob)))
    buf.write(blob)
    for k in keys:
        buf.write(np.ascontiguousarray(grids[k], dtype="<f4").tobytes())
    body = buf.getvalue()
    with atomic_write(path) as f:
        f.write(body)
        f.write(hashlib.sha256(body).digest())
    return path


def load_hybrid_map(
    path: str | os.PathLike[str],
) -> tuple[dict[tuple[int, int], np.ndarray], dict[str, Any]]:
    """Load and verify a saved hybrid map; any damage raises MapFileError, never a wrong map."""
    path = Path(path)
    if not path.is_file():
        raise MapFileError(
            f"map file '{path}' does not exist; accepted: a file written by HybridMap.save"
        )
    data = path.read_bytes()
    if len(data) < len(MAGIC) + 12 + 32 or not data.startswith(MAGIC):
        raise MapFileError(f"'{path}' is not a hybridmap file (bad magic or too short)")
    body, digest = data[:-32], data[-32:]
    if hashlib.sha256(body).digest() != digest:
        raise MapFileError(f"'{path}' is truncated or altered (checksum mismatch)")
    version, hlen = struct.unpack_from("<IQ", body, len(MAGIC))
    if version != FORMAT_VERSION:
        raise MapFileError(f"'{path}' has format version {version}; accepted: {FORMAT_VERSION}")
    start = len(MAGIC) + 12
    if hlen > len(body) - start:
        raise MapFileError(f"'{path}' declares a {hlen}-byte header in a {len(body)}-byte file")
    try:
        head = json.loads(body[start : start + hlen].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise MapFileError(f"'{path}' has a damaged header: {e}") from None
    try:
        n, keys = _grid_layout(head)
    except (KeyError, TypeError, ValueError) as e:
        raise MapFileError(
            f"'{path}' has an inconsistent header ({e}); accepted: a file written by HybridMap.save"
        ) from None
    offset = start + hlen
    need = offset + len(keys) * n * n * 4
    if need != len(body):
        raise MapFileError(
            f"'{path}' holds {len(body) - offset} grid bytes; expected {need - offset}"
        )
    grids: dict[tuple[int, int], np.ndarray] = {}
    for k in keys:
        a = (
            np.frombuffer(body, dtype="<f4", count=n * n, offset=offset)
            .reshape(n, n)
            .astype(np.float32)
        )
        grids[k] = a
        offset += n * n * 4
    return grids, head


def _grid_layout(head: Any) -> tuple[int, list[tuple[int, int]]]:
    """(cells per grid side, grid keys) from a header, checked for type and consistency."""
    if not isinstance(head, dict):
        raise TypeError(f"header is a {type(head).__name__}, not an object")
    n = head["grid_cells_stored"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"grid_cells_stored = {n!r}")
    raw = head["grids"]
    if not isinstance(raw, list):
        raise TypeError("grids is not a list")
    keys: list[tuple[int, int]] = []
    for k in raw:
        if (not isinstance(k, list) or len(k) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in k)):  # fmt: skip
            raise ValueError(f"grid key {k!r}")
        keys.append((k[0], k[1]))
    if len(set(keys)) != len(keys):
        raise ValueError("duplicate grid keys")
    if keys and n == 0:
        raise ValueError("grids of 0 cells")
    return n, keys
