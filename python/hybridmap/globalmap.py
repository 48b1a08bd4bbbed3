"""The global-grid baseline's map (DESIGN §4): one dense grid (C++ DenseGrid) over the explored
bounding box, same sensor model, with the hybrid map's read API (:class:`~hybridmap.mapper.Mapper`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .config import ExplorationConfig
from .io import write_map_server
from .mapping import beam_angles, classify, sensor_model

__all__ = ["GlobalGridMap"]


class GlobalGridMap:
    """The baseline's map: one dense grid (C++ DenseGrid) with the hybrid map's read API."""

    def __init__(self, cfg: ExplorationConfig) -> None:
        self.config = cfg.map
        self.laser = cfg.laser
        self.model = sensor_model(cfg.map)
        self.grid = _core.DenseGrid(cfg.map.cell_size, self.model)
        self.angles = beam_angles(cfg.laser)
        self.graph = None
        self.scans = 0

    def integrate(
        self,
        ranges: np.ndarray,
        pose: Any,
        angles: np.ndarray | None = None,
        max_range: float | None = None,
        drop_invalid: bool = False,
    ) -> int:
        """Integrate one scan at the sensor pose (the laser's beam angles and range cap unless
        given); returns the beams used."""
        self.scans += 1
        return int(
            self.grid.integrate(
                pose,
                np.asarray(ranges, dtype=np.float64),
                self.angles if angles is None else np.asarray(angles, dtype=np.float64),
                self.laser.max_range if max_range is None else max_range,
                drop_invalid,
            )
        )

    def dense(self) -> tuple[np.ndarray, tuple[int, int]]:
        o = self.grid.origin
        return np.array(self.grid.array()), (int(o[0]), int(o[1]))

    def states(self) -> tuple[np.ndarray, tuple[int, int]]:
        arr, o = self.dense()
        return classify(arr, self.model), o

    def memory_bytes(self) -> int:
        return int(self.grid.memory_bytes())

    def grid_count(self) -> int:
        return 0  # one dense array, no fixed-size grids

    def write_map_server(self, stem: str | os.PathLike[str]) -> tuple[Path, Path]:
        arr, o = self.dense()
        c = self.config.cell_size
        return write_map_server(
            stem,
            arr,
            (o[0] * c, o[1] * c),
            c,
            self.model.free_threshold,
            self.model.occupied_threshold,
        )
