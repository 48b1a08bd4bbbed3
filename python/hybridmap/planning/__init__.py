"""Planning on the maps: one C++ search per patch (:class:`PatchPlanner`), the topology updates
that need it (:class:`TopologyUpdater`, paper §II-C), and the one hierarchical planner the
explorer and the planning benchmark share (:class:`HierarchicalPlanner`, paper §II-F)."""

from __future__ import annotations

from .gateway_index import ROUTE_WEIGHTS, GatewayIndex
from .hierarchical import LOCAL_SEARCHES, HierarchicalPlan, HierarchicalPlanner, Leg
from .patch import PatchPlanner, Trail
from .patches import HALO_CELLS, PatchSource, default_params, gateway_lines, path_length_m
from .topology_updater import TopologyUpdater, gateway_cell

__all__ = [
    "HALO_CELLS",
    "LOCAL_SEARCHES",
    "ROUTE_WEIGHTS",
    "GatewayIndex",
    "HierarchicalPlan",
    "HierarchicalPlanner",
    "Leg",
    "PatchPlanner",
    "PatchSource",
    "TopologyUpdater",
    "Trail",
    "default_params",
    "gateway_cell",
    "gateway_lines",
    "path_length_m",
]
