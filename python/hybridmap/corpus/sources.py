"""Where the corpus's non-procedural worlds come from: the shared worlds and the real log, both
kept in the repository's test data (tests/data), and the map that ``map-log`` builds from the log.

The data folder is found, in order, from ``$HYBRIDMAP_DATA``, ``./tests/data`` and the source
checkout this module lies in; the package itself never needs it for anything else.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

import numpy as np

from ..world import World, WorldError
from .transforms import Raster

__all__ = ["SHARED_WORLDS", "data_dir", "log_map_raster", "shared_raster"]

#: The shared worlds and how each is loaded (an image's size in metres, or its map yaml).
SHARED_WORLDS: dict[str, tuple[str, tuple[float, float] | None]] = {
    "autolab": ("worlds/autolab.png", (25.0, 20.0)),
    "cave": ("worlds/cave.png", (25.0, 20.0)),
    "mbicp": ("worlds/mbicp.png", (28.0, 10.0)),
    "building_31": ("worlds/building_31.yaml", None),
    "tb3_sandbox": ("worlds/tb3_sandbox.yaml", None),
}
#: The real laser log (CARMEN, gmapping-corrected poses) that the map-log worlds are built from.
REAL_LOG = "logs/aces-corrected.log.gz"


def data_dir() -> Path:
    """The test-data folder holding worlds/ and logs/."""
    candidates = []
    if os.environ.get("HYBRIDMAP_DATA"):
        candidates.append(Path(os.environ["HYBRIDMAP_DATA"]))
    candidates.append(Path.cwd() / "tests" / "data")
    candidates.append(Path(__file__).resolve().parents[3] / "tests" / "data")
    for c in candidates:
        if (c / "worlds").is_dir():
            return c
    raise WorldError(
        "the corpus's data folder (tests/data with worlds/ and logs/) was not found in "
        + ", ".join(str(c) for c in candidates)
        + "; accepted: run from the repository root or set HYBRIDMAP_DATA"
    )


def _raster_of(world: World) -> Raster:
    return np.array(world.occupancy, dtype=bool), world.res_x, world.res_y


@cache
def _shared(name: str) -> World:
    if name not in SHARED_WORLDS:
        raise WorldError(
            f"shared world {name!r} does not exist; accepted: " + ", ".join(SHARED_WORLDS)
        )
    rel, size = SHARED_WORLDS[name]
    path = data_dir() / rel
    return World.from_yaml(path) if size is None else World.from_image(path, size=size)


def shared_raster(name: str) -> Raster:
    """(occupancy, res_x, res_y) of a shared world, as the tests and benchmarks load it."""
    return _raster_of(_shared(name))


@cache
def _log_map(cell_size: float) -> np.ndarray:
    from ..logmap import map_log

    # Corpus v1 was built with each hit in its end point's own cell (hit_depth 0): kept so, the
    # maplog worlds stay bit for bit what the kept list describes.
    result = map_log(data_dir() / REAL_LOG, cell_size=cell_size, progress=False, hit_depth=0.0)
    states, _ = result.map.states()
    occ = np.ascontiguousarray(states != 1)  # free stays free; occupied and unknown are solid
    occ.setflags(write=False)
    return occ


def log_map_raster(cell_size: float) -> Raster:
    """The map ``hybridmap map-log`` builds from the real log at ``cell_size`` (8 m range),
    thresholded into a world: free cells free, occupied and unknown ones solid."""
    return np.array(_log_map(float(cell_size))), float(cell_size), float(cell_size)
