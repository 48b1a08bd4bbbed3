"""hybridmap: hybrid metric-topological maps for 2D robot exploration.

Fixed-size occupancy grids joined in a super grid (C++ core), a topological graph of area and
gateway nodes on top (networkx), frontier exploration over both, VFH+ and a 2D laser simulator.
"""

from __future__ import annotations

try:
    from . import _core
except ImportError as exc:  # pragma: no cover - only without a build
    raise ImportError(
        "hybridmap's compiled core (hybridmap._core) is missing: install the package with "
        "`pip install .` (or run ./setup.sh) so that scikit-build-core builds it"
    ) from exc

from .config import (
    ConfigError,
    ExplorationConfig,
    LaserConfig,
    MapConfig,
    PlannerConfig,
    RobotConfig,
)
from .io import MapFileError
from .mapping import HybridMap
from .sim import Result, explore
from .topology import TopologicalMap
from .world import World, WorldError

__version__ = getattr(_core, "__version__", "0.1.0")

__all__ = [
    "ConfigError",
    "ExplorationConfig",
    "HybridMap",
    "LaserConfig",
    "MapConfig",
    "MapFileError",
    "PlannerConfig",
    "Result",
    "RobotConfig",
    "TopologicalMap",
    "World",
    "WorldError",
    "explore",
]
