"""The files one run writes (DESIGN §5): stats.json, map.png, topology.png, topology.graphml,
map.pgm + map.yaml and the saved hybrid map (plus octomap.bt and reference.png when the run
carries an OctoMap reference). A map-log result has no world (``world = None``): no ground-truth
outlines are drawn."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .io import atomic_write, write_map_server


def write_json(path: Path, data: dict[str, Any]) -> None:
    with atomic_write(path, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")


def _write_pgm(m: Any, arr: Any, origin: tuple[int, int], stem: Path) -> None:
    """The map_server export: a hybrid map streams it from its grids; any other map converts the
    dense array the picture already used, rather than exporting a second copy."""
    if hasattr(m, "supergrid"):
        m.write_map_server(stem)
        return
    cell = m.config.cell_size
    write_map_server(
        stem, arr, (origin[0] * cell, origin[1] * cell), cell,
        m.model.free_threshold, m.model.occupied_threshold,
    )  # fmt: skip


def write_outputs(result: Any, out: Path) -> Path:
    """Write every output of a run (explore or map-log) into `out` and return it."""
    from . import viz

    out.mkdir(parents=True, exist_ok=True)
    m = result.map
    arr, origin = m.dense()
    cell = m.config.cell_size
    graph = getattr(m, "graph", None)
    world = getattr(result, "world", None)
    occ = None
    if world is not None:
        x0, y0 = world.origin
        occ = (world.occupancy, (x0, x0 + world.width_m, y0, y0 + world.height_m))
    traj = (
        result.trajectory[:, :2]
        if result.trajectory is not None and len(result.trajectory)
        else None
    )
    name = result.stats.get("world", "")
    viz.plot_map(
        out / "map.png", arr, origin, cell, m.config.grid_cells,
        graph=graph, trajectory=traj, p_free=m.config.p_free, p_occupied=m.config.p_occupied,
        title=f"{name}: {result.stats.get('mapper', 'hybrid')} map", world_occupancy=occ,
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
    if hasattr(m, "save"):
        m.save(out / "map.hmap")
        files.append("map.hmap")
    stats = dict(result.stats)
    ref = stats.get("reference")
    if isinstance(ref, dict):  # written by reference.attach_octomap_reference
        files += [f for f in ref.get("files", []) if (out / f).is_file()]
    stats["files"] = sorted(files)
    write_json(out / "stats.json", stats)
    return out
