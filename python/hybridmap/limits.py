"""Memory a run will need, estimated from its inputs before anything is allocated.

A world stretched to 10^6 m, a grid of 10^5 cells a side or a bitmap of 10^10 pixels would
otherwise end in a ``MemoryError`` (numpy) or ``std::bad_alloc`` (the C++ core) somewhere deep
in a run, or in the kernel's out-of-memory killer. Each check here compares an estimate of the
bytes an input implies with the memory the machine has free, and refuses the input with one
line naming it, its estimate and the largest value that fits.

The estimates are per element of the arrays a run keeps or builds at its peak, rounded up:

* a world pixel: the raster's occupancy and free-run bytes in C++ (2), the clearance map (8),
  and in Python the grey levels, occupancy, reachability masks and their distance transform
  (1 + 1 + 1 + 8 + 1): :data:`RASTER_BYTES_PER_PIXEL`;
* a map cell over the world's extent: the reference free-space mask, built once per run for
  coverage, with its index grids and sample temporaries (about 80 bytes at the peak), plus the
  map itself (a log-odds float and a scan stamp in the dense baseline): :data:`MAP_BYTES_PER_CELL`;
* a cell of one fixed-size grid: its log-odds (4) and what planning and gateway detection build
  over one grid with its halo (costs, clearance, parents, patches): :data:`GRID_BYTES_PER_CELL`;
* a window cell: the per-scan marks and the patch transferred to the grids:
  :data:`WINDOW_BYTES_PER_CELL`.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

__all__ = [
    "GRID_BYTES_PER_CELL",
    "MAP_BYTES_PER_CELL",
    "RASTER_BYTES_PER_PIXEL",
    "WINDOW_BYTES_PER_CELL",
    "available_memory",
    "check_grid",
    "check_world_cells",
    "format_bytes",
    "grid_bytes",
    "max_raster_pixels",
    "raster_bytes",
    "window_bytes",
    "world_cells",
    "world_map_bytes",
]

RASTER_BYTES_PER_PIXEL = 24
MAP_BYTES_PER_CELL = 96
GRID_BYTES_PER_CELL = 64
WINDOW_BYTES_PER_CELL = 8


def _meminfo_available() -> int | None:
    """MemAvailable of /proc/meminfo in bytes (Linux), or None."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_limit() -> int | None:
    """The memory limit of this process's cgroup (v2 memory.max, v1 limit_in_bytes), or None."""
    for name in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(name).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 1 << 60:  # "max" or a huge number: no limit
            return int(text)
    return None


def _address_space_limit() -> int | None:
    try:
        import resource
    except ImportError:  # not on this platform
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return None if soft == resource.RLIM_INFINITY else int(soft)


def available_memory() -> int:
    """Bytes this process can still allocate: the least of the free physical memory
    (MemAvailable, else the free pages of sysconf), the cgroup limit and the address-space limit."""
    limits = [_meminfo_available(), _cgroup_limit(), _address_space_limit()]
    if limits[0] is None:
        try:
            limits[0] = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            limits[0] = None
    known = [v for v in limits if v is not None and v > 0]
    return min(known) if known else 1 << 62  # nothing known: never refuse


def format_bytes(n: float) -> str:
    """1536 -> '1.5 kB' (powers of 1000, the units a user compares with `free -h`)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000.0
    raise AssertionError("unreachable")


def raster_bytes(width_px: int, height_px: int) -> int:
    """Bytes a world raster of width x height pixels needs at a run's peak."""
    return int(width_px) * int(height_px) * RASTER_BYTES_PER_PIXEL


def max_raster_pixels(available: int | None = None) -> int:
    """The most pixels a world raster may have with `available` bytes (default: free now)."""
    return (available_memory() if available is None else available) // RASTER_BYTES_PER_PIXEL


def world_cells(width_m: float, height_m: float, cell_size: float) -> int:
    """Map cells over a world of width x height metres (each side rounded up, plus one cell for
    an origin that is not a multiple of the cell size)."""
    return (math.ceil(width_m / cell_size) + 1) * (math.ceil(height_m / cell_size) + 1)


def world_map_bytes(width_m: float, height_m: float, cell_size: float) -> int:
    """Bytes of the map and its reference mask over a whole world at `cell_size`."""
    return world_cells(width_m, height_m, cell_size) * MAP_BYTES_PER_CELL


def grid_bytes(grid_cells: int) -> int:
    """Bytes one fixed-size grid of grid_cells x grid_cells needs, with its planning."""
    return int(grid_cells) ** 2 * GRID_BYTES_PER_CELL


def window_bytes(side: int) -> int:
    """Bytes of the scan window of side x side cells."""
    return int(side) ** 2 * WINDOW_BYTES_PER_CELL


def check_world_cells(
    width_m: float, height_m: float, cell_size: float, available: int | None = None
) -> None:
    """Refuses a world whose map at `cell_size` would not fit the free memory.

    Raises ``ConfigError`` naming the world size, the cell size, the estimate and the most
    cells (with the square world of that many cells) that fit.
    """
    free = available_memory() if available is None else available
    need = world_map_bytes(width_m, height_m, cell_size)
    if need <= free:
        return
    from .config import ConfigError  # here, not at the top: config validation calls this module

    cells = free // MAP_BYTES_PER_CELL
    side = math.sqrt(cells) * cell_size
    raise ConfigError(
        f"world size = {width_m:g} x {height_m:g} m at cell_size = {cell_size:g} m is "
        f"{world_cells(width_m, height_m, cell_size):.3g} cells and needs about "
        f"{format_bytes(need)}; accepted: at most {cells:.3g} cells (e.g. {side:.0f} x "
        f"{side:.0f} m) with the {format_bytes(free)} of memory available"
    )


def check_grid(grid_cells: int, window_side: int = 0, available: int | None = None) -> None:
    """Refuses a grid side (and a scan window side) whose one grid would not fit the free memory.

    Raises ``ConfigError`` naming grid_cells (or the window side), the estimate and the largest
    value that fits.
    """
    free = available_memory() if available is None else available
    need = grid_bytes(grid_cells) + window_bytes(window_side)
    if need <= free:
        return
    from .config import ConfigError  # here, not at the top: config validation calls this module

    if window_bytes(window_side) > free:
        most = math.isqrt(free // WINDOW_BYTES_PER_CELL)
        raise ConfigError(
            f"window side = {window_side} cells needs about {format_bytes(window_bytes(window_side))}; "
            f"accepted: at most {most} cells (a shorter laser range or larger cells) with the "
            f"{format_bytes(free)} of memory available"
        )
    most = math.isqrt((free - window_bytes(window_side)) // GRID_BYTES_PER_CELL)
    raise ConfigError(
        f"grid_cells = {grid_cells} needs about {format_bytes(need)} for one grid; accepted: "
        f"grid_cells <= {most} with the {format_bytes(free)} of memory available"
    )
