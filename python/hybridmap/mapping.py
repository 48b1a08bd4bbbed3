"""The hybrid map facade: super grid (C++) + robot-centred window (C++) + topological graph.
It implements :class:`~hybridmap.mapper.Mapper`, as the baseline's
:class:`~hybridmap.globalmap.GlobalGridMap` does.

>>> m = HybridMap()
>>> m.integrate(ranges, (x, y, theta))          # one laser scan at a sensor pose
>>> view = m.grid_array((0, 0))                   # zero-copy numpy view of one grid
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, limits
from .config import ExplorationConfig, LaserConfig, MapConfig
from .io import (
    PGM_UNKNOWN,
    load_hybrid_map,
    save_hybrid_map,
    trinary,
    write_map_server,
    write_map_server_blocks,
)
from .topology import TopologicalMap

MAP_FILE = "map.hmap"


def beam_angles(laser: LaserConfig) -> np.ndarray:
    """Beam angles relative to the heading: -fov/2 + i * fov / (n - 1), with the first angle and
    the step rounded to float32 as a LaserScan keeps them (the C++ laser simulator's angles)."""
    fov = math.radians(laser.fov_deg)
    first = float(np.float32(-fov / 2))
    step = float(np.float32(fov / (laser.beams - 1)))
    return first + np.arange(laser.beams, dtype=np.float64) * step


def sensor_model(cfg: MapConfig) -> Any:
    """The C++ sensor model of a map config; its hit depth is at most half a cell (a deeper one
    would credit a hit to a cell wholly behind the surface)."""
    depth = min(cfg.hit_depth, 0.5 * cfg.cell_size)
    return _core.SensorModel(
        cfg.p_hit, cfg.p_miss, cfg.p_min, cfg.p_max, cfg.p_free, cfg.p_occupied, depth
    )


def checked_sensor_model(model: Any) -> Any:
    """`model` if it is a SensorModel, the default map's for None; else a ValueError."""
    if model is None:
        return sensor_model(MapConfig())
    if not isinstance(model, _core.SensorModel):
        raise ValueError(f"model = {model!r} is invalid; accepted: a hybridmap SensorModel or None")
    return model


class HybridMap:
    """Fixed-size occupancy grids joined in a super grid, with the topological graph on top."""

    def __init__(self, config: MapConfig | None = None, laser: LaserConfig | None = None) -> None:
        self.config = config or MapConfig()
        self.laser = laser or LaserConfig()
        self.model = sensor_model(self.config)
        side = self.config.window_cells or _core.Window.min_side(
            self.laser.max_range, self.config.cell_size
        )
        limits.check_grid(self.config.grid_cells, side)  # before the core allocates either
        self.supergrid = _core.SuperGrid(self.config.grid_cells, self.config.cell_size, self.model)
        self.window = _core.Window(side, self.config.cell_size, self.model)
        self.graph = TopologicalMap(match_tolerance=self.config.passage_tolerance_cells)
        self.angles = beam_angles(self.laser)
        self.scans = 0

    # ------------------------------------------------------------------ mapping

    def integrate(
        self,
        ranges: np.ndarray,
        pose: Any,
        angles: np.ndarray | None = None,
        max_range: float | None = None,
        drop_invalid: bool = False,
    ) -> int:
        """Integrate one scan (ranges in metres, beam angles relative to the heading) taken at the
        sensor pose (x, y, theta): window update, then block-wise transfer onto the super grid.

        A range >= max_range means no return (free space only). NaN, inf, zero or negative ranges
        raise ValueError unless ``drop_invalid``. Returns the number of beams used.
        """
        a = self.angles if angles is None else angles
        used = self.window.insert(
            self.supergrid,
            pose,
            np.asarray(ranges, dtype=np.float64),
            np.asarray(a, dtype=np.float64),
            self.laser.max_range if max_range is None else max_range,
            drop_invalid,
        )
        self.scans += 1
        return int(used)

    def keys(self) -> list[tuple[int, int]]:
        """Keys (ix, iy) of the allocated grids, sorted."""
        return [(int(k[0]), int(k[1])) for k in self.supergrid.keys()]

    def grid_array(self, key: tuple[int, int]) -> np.ndarray:
        """Zero-copy float32 view (rows = local y) of one grid's log-odds.

        Raises ``KeyError`` naming the key and the allocated ones when no grid is there (grids
        exist only where the laser has looked)."""
        if not self.supergrid.has_grid(key):
            have = self.keys()
            shown = ", ".join(str(k) for k in have[:4]) + (", ..." if len(have) > 4 else "")
            raise KeyError(
                f"no grid at key {tuple(key)}; accepted: one of the {len(have)} allocated grids "
                f"({shown or 'none yet'}), see HybridMap.keys()"
            )
        return self.supergrid.grid_array(key)

    def dense(self) -> tuple[np.ndarray, tuple[int, int]]:
        """(log-odds array over the bounding box of all grids, origin cell)."""
        arr, origin = self.supergrid.export_dense()
        return arr, (int(origin[0]), int(origin[1]))

    def key_at(self, x: float, y: float) -> tuple[int, int]:
        k = self.supergrid.key_of_world(x, y)
        return (int(k[0]), int(k[1]))

    def detect_gateways(self, key: tuple[int, int]) -> list[Any]:
        return list(
            _core.detect_gateways(
                self.supergrid, key, self.config.lookahead_cells, self.config.min_width_cells
            )
        )

    def update_gateways(self, key: tuple[int, int]) -> dict[str, list[str]]:
        """Re-detect the gateways of one grid and apply them to the graph."""
        return self.graph.update_gateways(key, self.detect_gateways(key))

    def states(self) -> tuple[np.ndarray, tuple[int, int]]:
        """(uint8 states 0 unknown / 1 free / 2 occupied / 3 uncertain, origin cell)."""
        arr, origin = self.dense()
        return classify(arr, self.model), origin

    def memory_bytes(self) -> int:
        return int(self.supergrid.memory_bytes())

    def grid_count(self) -> int:
        """Grids allocated in the super grid."""
        return int(self.supergrid.grid_count)

    # ------------------------------------------------------------------ files

    def write_map_server(self, stem: str | os.PathLike[str]) -> tuple[Path, Path]:
        """ROS map_server PGM + YAML over the bounding box of all grids, streamed one row of
        grids at a time (the same bytes as converting the dense export, without building it)."""
        c = self.config.cell_size
        box = self.supergrid.bounding_box()
        if box is None:  # no grid yet: an empty map
            arr, origin = self.dense()
            return write_map_server(
                stem, arr, (origin[0] * c, origin[1] * c), c,
                self.model.free_threshold, self.model.occupied_threshold,
            )  # fmt: skip
        (cx0, cy0), (cx1, cy1) = box
        width, height = cx1 - cx0 + 1, cy1 - cy0 + 1
        return write_map_server_blocks(
            stem, width, height, self._pgm_strips(cx0, cy0, cx1, cy1), (cx0 * c, cy0 * c), c
        )

    def _pgm_strips(self, cx0: int, cy0: int, cx1: int, cy1: int) -> Iterator[np.ndarray]:
        """map_server values, one row of grids at a time, top first (cells outside every grid
        are unknown, as in the dense export)."""
        n = self.config.grid_cells
        by_row: dict[int, list[int]] = {}
        for ix, iy in self.supergrid.keys():
            by_row.setdefault(int(iy), []).append(int(ix))
        ft, ot = self.model.free_threshold, self.model.occupied_threshold
        width = cx1 - cx0 + 1
        for iy in range(cy1 // n, cy0 // n - 1, -1):
            strip = np.full((n, width), PGM_UNKNOWN, dtype=np.uint8)
            for ix in by_row.get(iy, ()):
                c0 = ix * n - cx0
                strip[:, c0 : c0 + n] = trinary(
                    np.asarray(self.supergrid.grid_array((ix, iy))), ft, ot
                )
            lo, hi = max(cy0 - iy * n, 0), min(cy1 - iy * n + 1, n)  # rows inside the box
            yield strip[lo:hi][::-1]

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Save every grid (bit-exact), the graph with its attributes and the parameters."""
        path = Path(path)
        if path.is_dir() or path.suffix == "":
            path = path / MAP_FILE
        grids = {k: np.array(self.supergrid.grid_array(k)) for k in self.supergrid.keys()}
        header = {
            "kind": "hybridmap",
            "map_config": _asdict(self.config),
            "laser_config": _asdict(self.laser),
            "graph": self.graph.to_dict(),
            "current_area": self.graph.current_area,
            "scans": self.scans,
        }
        return save_hybrid_map(path, grids, header)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> HybridMap:
        """Load a map written by :meth:`save` (a file, or a folder holding ``map.hmap``)."""
        from .io import MapFileError

        path = Path(path)
        if path.is_dir():
            path = path / MAP_FILE
        grids, head = load_hybrid_map(path)
        try:
            # A file from before the hit depth was built with each hit in its end point's cell.
            mc = {"hit_depth": 0.0, **head["map_config"]}
            m = cls(MapConfig(**mc), LaserConfig(**head["laser_config"]))
            if head["grid_cells_stored"] not in (0, m.config.grid_cells):
                raise MapFileError(
                    f"'{path}' stores grids of {head['grid_cells_stored']} cells; header says {m.config.grid_cells}"
                )
            for k, a in grids.items():
                m.supergrid.grid_array(k, True)[:] = a
            m.graph = TopologicalMap.from_dict(head["graph"])
            m.graph.set_current(head.get("current_area"))
            m.scans = int(head.get("scans", 0))
        except (KeyError, TypeError) as e:
            raise MapFileError(f"'{path}' has an incomplete header ({e})") from None
        return m

    def same_as(self, other: HybridMap) -> bool:
        """Grids bit-identical, graphs equal with attributes, same parameters."""
        if self.config != other.config or self.supergrid.keys() != other.supergrid.keys():
            return False
        for k in self.supergrid.keys():
            if not np.array_equal(self.grid_array(k), other.grid_array(k)):
                return False
        return bool(self.graph.same_as(other.graph))


def classify(logodds: np.ndarray, model: Any) -> np.ndarray:
    """Vectorised SensorModel.classify: 0 unknown, 1 free, 2 occupied, 3 uncertain."""
    out = np.full(logodds.shape, 3, dtype=np.uint8)
    out[logodds == 0] = 0
    out[(logodds != 0) & (logodds < model.free_threshold)] = 1
    out[logodds > model.occupied_threshold] = 2
    return out


def _asdict(cfg: Any) -> dict[str, Any]:
    import dataclasses

    return dataclasses.asdict(cfg)


__all__ = [
    "HybridMap", "beam_angles", "checked_sensor_model", "classify", "sensor_model",
    "ExplorationConfig",
]  # fmt: skip
