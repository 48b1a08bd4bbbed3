"""The one interface both maps offer (DESIGN §4): the hybrid map and the global-grid baseline.

The explorer, the outputs, the pictures, the statistics and the OctoMap comparison read a map
only through these members, so either map runs through every stage unchanged.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from .config import LaserConfig, MapConfig

if TYPE_CHECKING:
    from .topology import TopologicalMap

__all__ = ["Mapper"]


@runtime_checkable
class Mapper(Protocol):
    """An occupancy map built scan by scan (log-odds cells of ``config.cell_size`` metres)."""

    @property
    def config(self) -> MapConfig:
        """Cell size, grid size and sensor model parameters."""
        ...

    @property
    def laser(self) -> LaserConfig:
        """The laser whose beam angles and range cap :meth:`integrate` defaults to."""
        ...

    @property
    def model(self) -> Any:
        """The ``_core.SensorModel`` (log-odds updates and the free/occupied thresholds)."""
        ...

    @property
    def graph(self) -> TopologicalMap | None:
        """The topological graph, or None for a map without one."""
        ...

    @property
    def scans(self) -> int:
        """Scans integrated so far."""
        ...

    def integrate(
        self,
        ranges: np.ndarray,
        pose: Any,
        angles: np.ndarray | None = None,
        max_range: float | None = None,
        drop_invalid: bool = False,
    ) -> int:
        """Integrate one scan taken at the sensor pose (x, y, theta); the beams used."""
        ...

    def dense(self) -> tuple[np.ndarray, tuple[int, int]]:
        """(log-odds array with rows = y over the mapped bounding box, origin cell)."""
        ...

    def states(self) -> tuple[np.ndarray, tuple[int, int]]:
        """(uint8 states 0 unknown / 1 free / 2 occupied / 3 uncertain, origin cell)."""
        ...

    def memory_bytes(self) -> int:
        """Bytes the map's cells hold."""
        ...

    def grid_count(self) -> int:
        """Fixed-size grids allocated (0 for a map without grids)."""
        ...

    def write_map_server(self, stem: str | os.PathLike[str]) -> tuple[Path, Path]:
        """Write ``stem.pgm`` + ``stem.yaml`` (ROS map_server); the two paths."""
        ...
