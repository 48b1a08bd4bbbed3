"""The files one run writes (DESIGN §5): stats.json, map.png, topology.png, topology.graphml,
map.pgm + map.yaml and the saved hybrid map (plus octomap.bt and reference.png when the run
carries an OctoMap reference, and scans.npz when an exploration recorded its scans). A map-log
result has no world (``world = None``): no ground-truth outlines are drawn."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from .io import write_map_server
from .mapping import HybridMap
from .stats import write_stats

if TYPE_CHECKING:
    from .sim import Result


def _write_pgm(m: Any, arr: Any, origin: tuple[int, int], stem: Path) -> None:
    """The map_server export: a hybrid map streams it from its grids; any other map converts the
    dense array the picture already used, rather than exporting a second copy."""
    if isinstance(m, HybridMap):
        m.write_map_server(stem)
        return
    cell = m.config.cell_size
    write_map_server(
        stem, arr, (origin[0] * cell, origin[1] * cell), cell,
        m.model.free_threshold, m.model.occupied_threshold,
    )  # fmt: skip


def _around(
    shape: tuple[int, ...], origin: tuple[int, int], grid_cells: int
) -> tuple[int, int, int, int]:
    """The map's cells (x0, y0, w, h) grown by more than map.png's crop adds round them (a grid,
    or 5 % of the span)."""
    h, w = int(shape[0]), int(shape[1])
    margin = 2 * grid_cells + (max(w, h) + 9) // 10 + 1
    return (origin[0] - margin, origin[1] - margin, w + 2 * margin, h + 2 * margin)


def write_outputs(result: Result, out: Path) -> Path:
    """Write every output of a run (explore or map-log) into `out` and return it."""
    from . import viz
    from .score import score_result

    out.mkdir(parents=True, exist_ok=True)
    m = result.map
    arr, origin = m.dense()
    cell = m.config.cell_size
    graph = m.graph
    world = result.world
    occ = unseen = None
    if world is not None:
        x0, y0 = world.origin
        extent = (x0, x0 + world.width_m, y0, y0 + world.height_m)
        occ = (world.occupancy, extent)
        # A kilometre world is drawn cropped to what was explored: its unseen cells are read
        # only round the map (the legend still counts them all).
        window = (
            _around(arr.shape, origin, m.config.grid_cells) if viz.crops_world(extent) else None
        )
        score = score_result(result, window)
        unseen = (score.unseen, score.origin, score.unseen_cells)
    traj = (
        result.trajectory[:, :2]
        if result.trajectory is not None and len(result.trajectory)
        else None
    )
    name = result.stats.get("world", "")
    # Only the hybrid map is made of grids; the global baseline's one dense grid has none to draw.
    grid_cells = m.config.grid_cells if hasattr(m, "supergrid") else None
    viz.plot_map(
        out / "map.png", arr, origin, cell, grid_cells,
        graph=graph, trajectory=traj, model=m.model,
        title=f"{name}: {result.stats.get('mapper', 'hybrid')} map", world_occupancy=occ,
        frontiers_left=(result.stats.get("abandoned_frontiers", []),
                        result.stats.get("unreachable_frontiers", []),
                        result.stats.get("looked_at_frontiers", [])),
        unseen=unseen,
    )  # fmt: skip
    files = ["stats.json", "map.png", "map.pgm", "map.yaml"]
    if graph is not None:
        viz.plot_topology(
            out / "topology.png",
            graph,
            title=f"{name}: topological map",
            grid_size_m=m.config.grid_size_m,
        )
        graph.to_graphml(out / "topology.graphml")
        files += ["topology.png", "topology.graphml"]
    _write_pgm(m, arr, origin, out / "map")
    if isinstance(m, HybridMap):  # the baseline's dense grid has no saved-map format
        m.save(out / "map.hmap")
        files.append("map.hmap")
    scans = getattr(result, "scans", None)
    if scans and world is not None:  # an exploration's scans, for its replay (`animate`)
        from .mapping import beam_angles
        from .scanfile import SCANS_FILE, write_scans

        dt = float(result.config.dt)
        write_scans(out / SCANS_FILE, scans, beam_angles(m.laser), m.laser.max_range, dt)
        files.append(SCANS_FILE)
    stats = dict(result.stats)
    ref = stats.get("reference")
    if isinstance(ref, dict):  # written by reference.attach_octomap_reference
        files += [f for f in ref.get("files", []) if (out / f).is_file()]
    stats["files"] = sorted(files)
    write_stats(out / "stats.json", stats)
    return out
