"""hybridmap: hybrid metric-topological maps for 2D robot exploration.

Fixed-size occupancy grids joined in a super grid (C++ core), a topological graph of area and
gateway nodes on top (networkx), frontier exploration over both, VFH+ and a 2D laser simulator.
"""

from __future__ import annotations

try:
    from . import _core  # noqa: F401  (first, so that a missing build gives this message)
except ImportError as exc:  # pragma: no cover - only without a build
    raise ImportError(
        "hybridmap's compiled core (hybridmap._core) is missing: install the package with "
        "`pip install .` (or run ./setup.sh) so that scikit-build-core builds it"
    ) from exc

from ._version import __version__
from .config import (
    ConfigError,
    ExplorationConfig,
    LaserConfig,
    MapConfig,
    PlannerConfig,
    RobotConfig,
)
from .io import MapFileError
from .mapper import Mapper
from .mapping import HybridMap
from .sim import Result, explore
from .stats import RunStats
from .topology import TopologicalMap
from .world import World, WorldError

__all__ = [
    "__version__",
    "ConfigError",
    "ExplorationConfig",
    "HybridMap",
    "LaserConfig",
    "MapConfig",
    "Mapper",
    "MapFileError",
    "PlannerConfig",
    "Result",
    "RobotConfig",
    "RunStats",
    "TopologicalMap",
    "World",
    "WorldError",
    "explore",
]
