"""The topology updates that need local planning (gateway reachability from the robot, paper
§II-C), and where a gateway is crossed."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from ..config import ExplorationConfig
from ..edges import edge_between, edge_step
from ..topology import as_gateway_info
from .patch import ClosedPassages, PatchPlanner, Trail

if TYPE_CHECKING:
    from ..mapping import HybridMap


def gateway_cell(hmap: Any, node: str, outward: float) -> tuple[int, int]:
    """The cell at gateway `node`'s centre, `outward` metres across its edge (negative: inside)."""
    d = hmap.graph.graph.nodes[node]
    ox, oy = edge_step(d["edge"])
    c = hmap.supergrid.world_to_cell(d["x"] + ox * outward, d["y"] + oy * outward)
    return int(c[0]), int(c[1])


class TopologyUpdater:
    """Keeps a HybridMap's graph in step with its grids (paper §II-C): gateway re-detection in the
    old and new grid on every grid change, a new current area linked to the entrance and to every
    reachable gateway (merging areas that share one), and reachability on re-evaluation."""

    def __init__(self, hmap: HybridMap, cfg: ExplorationConfig) -> None:
        self.hmap = hmap
        self.cfg = cfg
        self.cell = cfg.map.cell_size
        n = cfg.map.grid_cells
        need = math.ceil((cfg.crossing_overshoot + cfg.robot.radius + 0.15) / self.cell)
        self.halo = max(cfg.map.lookahead_cells + 1, need)
        self.region = (self.halo, self.halo, n, n)
        self.version = 0
        self._cache: tuple[Any, Any] | None = None
        #: Passages closed to the planners (the explorer's, shared; its version keys the cache).
        self.closed = ClosedPassages()
        #: The cells the robot has been in, open to the planners (the explorer's, shared).
        self.trail = Trail(cfg.map.cell_size)

    def grid_planner(
        self, key: tuple[int, int], pose: tuple[float, float, float]
    ) -> tuple[PatchPlanner, np.ndarray, tuple[int, int]]:
        """A planner search from `pose` over grid `key` plus its halo.

        Searches are reused while the map has not changed (the same number of scans) and the
        robot is in the same cell: one decision often asks twice (topology, then goals)."""
        start = self.hmap.supergrid.world_to_cell(pose[0], pose[1])
        start = (int(start[0]), int(start[1]))
        stamp = (key, start, self.map_version(), self.closed.version, len(self.trail))
        if self._cache is not None and self._cache[0] == stamp:
            cached: tuple[PatchPlanner, np.ndarray, tuple[int, int]] = self._cache[1]
            return cached
        patch, origin = self.hmap.supergrid.grid_patch(key, self.halo)
        origin = (int(origin[0]), int(origin[1]))
        pl = PatchPlanner(
            patch, origin, self.cell, self.cfg, self.hmap.model, self.region, start,
            closed=self.closed.array(), passed=self.trail.cells(),
        )  # fmt: skip
        self._cache = (stamp, (pl, patch, origin))
        return pl, patch, origin

    def map_version(self) -> int:
        """Changes whenever the map may have: the scans integrated so far (set by the caller)."""
        return self.version

    def gateway_cell(self, node: str, outward: float) -> tuple[int, int]:
        """The cell at a gateway's centre, `outward` metres across its edge (negative: inside)."""
        return gateway_cell(self.hmap, node, outward)

    def reachable_gateways(self, key: tuple[int, int], planner: PatchPlanner) -> dict[str, bool]:
        """Local path-finding from the planner's start to each gateway of the grid."""
        g = self.hmap.graph
        out: dict[str, bool] = {}
        for node in g.gateways_in(key):
            cost, cell = planner.best_near(self.gateway_cell(node, -0.5 * self.cell), 3)
            out[node] = cell is not None
        return out

    def on_grid_change(
        self, old: tuple[int, int] | None, new: tuple[int, int], pose: tuple[float, float, float]
    ) -> tuple[str, str | None, str | None, PatchPlanner]:
        """The robot went from grid `old` (None at the start) into `new`.

        Returns (current area, entrance gateway of `new`, gateway of `old` it left through, the
        planner search from the robot in `new`)."""
        g = self.hmap.graph
        if old is not None:
            self.hmap.update_gateways(old)
        self.hmap.update_gateways(new)
        entrance = left = None
        if old is not None and abs(old[0] - new[0]) + abs(old[1] - new[1]) == 1:
            entrance = g.entrance_for(new, old, (pose[0], pose[1]))
            edge = edge_between(old, new)
            left = g.nearest(
                g.gateways_by_edge(old)[edge],
                (pose[0], pose[1]),
            )
        prev = g.current_area
        if left is not None and prev is not None and prev in g.graph and g.grid_of(prev) == old:
            # The robot drove from its area through `left`: that area reaches the gateway.
            g.set_reachability(prev, {left: True})
        if entrance is not None and left is not None:
            g.add_crossing(left, entrance)
        planner, _, _ = self.grid_planner(new, pose)
        reach = self.reachable_gateways(new, planner)
        area = g.enter_grid(new, (pose[0], pose[1]), entrance, [n for n, ok in reach.items() if ok])
        g.set_frontiers(area, True)
        return area, entrance, left, planner

    def reevaluate(
        self,
        key: tuple[int, int],
        pose: tuple[float, float, float],
        planner: PatchPlanner | None = None,
    ) -> str:
        """Re-detect a grid's gateways and the current area's reachability (§II-C)."""
        g = self.hmap.graph
        self.hmap.update_gateways(key)
        area = g.current_area
        if area is None or area not in g.graph or g.grid_of(area) != key:
            area = g.enter_grid(key, (pose[0], pose[1]), None, [])
        if planner is None:
            planner, _, _ = self.grid_planner(key, pose)
        g.set_reachability(area, self.reachable_gateways(key, planner))
        return area

    def grid_frontier_groups(self, key: tuple[int, int]) -> list[_core.FrontierGroup]:
        """The frontier groups of grid `key`'s cells (read with a one-cell halo, where their
        unknown neighbours lie), one representative each."""
        n = self.cfg.map.grid_cells
        patch, origin = self.hmap.supergrid.grid_patch(key, 1)
        return list(
            _core.extract_frontiers(
                patch, (int(origin[0]), int(origin[1])), (1, 1, n, n),
                self.cfg.frontier_min_size, 1, self.hmap.model,
            )
        )  # fmt: skip

    def consolidate(self) -> dict[str, int]:
        """Bring the graph of every entered grid in line with the final map.

        With a long range the scans keep changing grids long after the trajectory left them, so a
        grid's gateways (detected when it was last entered or left) go stale and no longer match
        their counterparts across the edge. At the end the gateways of every grid holding a node are
        re-detected (which re-links the passages against the fresh neighbours), then each area node
        re-runs the local path-finding from its own position (§II-C), merging areas of a grid that
        reach a common gateway (rule (d)). Last, an area keeps its frontier flag only if its grid
        still holds a frontier (the flag is set on entry, and the scans, the tour's horizon among
        them, resolve a grid's frontiers without entering it).
        """
        g = self.hmap.graph
        keys = sorted(g.grids())
        for key in keys:
            self.hmap.update_gateways(key)
        areas = 0
        for key in keys:
            for area in g.areas_in(key):
                if area not in g.graph:  # merged into an earlier area of this grid
                    continue
                ax, ay = g.position(area)
                planner, _, _ = self.grid_planner(key, (ax, ay, 0.0))
                g.set_reachability(area, self.reachable_gateways(key, planner), merge=True)
                areas += 1
        has: dict[tuple[int, int], bool] = {}
        cleared = 0
        for area in g.areas_with_frontiers():
            key = g.grid_of(area)
            if key not in has:
                has[key] = bool(self.grid_frontier_groups(key))
            if not has[key]:
                g.set_frontiers(area, False)
                cleared += 1
        return {"grids": len(keys), "areas": areas, "frontier_flags_cleared": cleared}

    def drop_unreached(self, extra_edges: Iterable[tuple[str, str]] = ()) -> int:
        """Drop the gateways no area reaches: those in a component of the graph (with
        `extra_edges` added, e.g. passages a log crossed) that holds no area node.

        Such a gateway, on the final map, is reached by local path-finding from no area of its
        grid and tied by no passage to one that is (space seen from afar that no path of the run
        connects to: the sparse fan of long beams through a doorway, or a part of a grid the
        tour's local horizon explored without entering). It cannot be part of a route, so it
        leaves the saved graph through a fresh detection of its grid without it (the public
        update rule); entering that grid again detects it again. Returns the gateways dropped."""
        import networkx as nx

        g = self.hmap.graph
        joined = g.graph.copy()
        joined.add_edges_from(extra_edges)
        orphans: dict[tuple[int, int], set[tuple[str, int, int]]] = {}
        for comp in nx.connected_components(joined):
            if any(g.is_area(x) for x in comp):
                continue
            for x in comp:
                d = g.graph.nodes[x]
                orphans.setdefault(g.grid_of(x), set()).add((d["edge"], d["first"], d["last"]))
        dropped = 0
        for key, spans in sorted(orphans.items()):
            kept = []
            for det in self.hmap.detect_gateways(key):
                info = as_gateway_info(det)
                if (info.edge, info.first, info.last) not in spans:
                    kept.append(det)
            before = len(g.gateways_in(key))
            g.update_gateways(key, kept)
            dropped += before - len(g.gateways_in(key))
        return dropped
