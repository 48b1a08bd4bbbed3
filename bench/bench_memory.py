#!/usr/bin/env python3
"""Map memory as the explored area grows: super grid vs dense global grid vs OctoMap.

One exploration of the built-in office (hybrid mapper, seed 0) records every scan it integrates
(``explore(..., record_scans=True)``). The scans are replayed, in order and at the same poses,
into three fresh maps at the same cell size and sensor model:

* the super grid through the robot-centred window (``_core.SuperGrid`` + ``_core.Window``),
* one dense grid over the explored bounding box (``_core.DenseGrid``, the baseline),
* OctoMap (``_core.OctomapReference``, ``OcTree::insertPointCloud`` at z = 0),

sampling each ``memory_bytes()`` every N scans, with the explored area (cells observed, i.e.
log-odds != 0, in the super grid, times cell^2). The window's fixed buffer (side^2 cells) is
not counted in the super grid's figure; it is reported beside it.

    python3 bench/bench_memory.py [--quick] [--world office] [--samples 40]

--quick: 10 samples. Writes bench/results/memory.csv, memory.md and memory.png.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from hybridmap import ExplorationConfig, World, _core, explore
from hybridmap.mapping import beam_angles, sensor_model
from hybridmap.sweep import machine_info, markdown_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
COLUMNS = (
    "scans",
    "explored_m2",
    "grids",
    "supergrid_bytes",
    "dense_bytes",
    "octomap_bytes",
    "dense_observed_m2",
    "octomap_leaves",
    "bbox_float32_bytes",
)


def replay(result: Any, samples: int) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    cfg = result.config
    cell = cfg.map.cell_size
    model = sensor_model(cfg.map)
    angles = beam_angles(cfg.laser)
    rng = float(cfg.laser.max_range)
    sg = _core.SuperGrid(cfg.map.grid_cells, cell, model)
    side = cfg.map.window_cells or _core.Window.min_side(rng, cell)
    win = _core.Window(side, cell, model)
    dense = _core.DenseGrid(cell, model)
    octo = _core.OctomapReference(cell, model=model)
    scans = result.scans
    every = max(1, len(scans) // max(1, samples))
    spent = {"supergrid": 0.0, "dense": 0.0, "octomap": 0.0}
    pc = time.perf_counter
    out = []
    for i, (pose, ranges) in enumerate(scans, start=1):
        r = np.asarray(ranges, dtype=np.float64)
        t0 = pc()
        win.insert(sg, pose, r, angles, rng, True)
        t1 = pc()
        dense.integrate(pose, r, angles, rng, True)
        t2 = pc()
        octo.insert_scan(pose, r, angles, rng)
        t3 = pc()
        spent["supergrid"] += t1 - t0
        spent["dense"] += t2 - t1
        spent["octomap"] += t3 - t2
        if i % every == 0 or i == len(scans):
            arr, _ = sg.export_dense()
            seen = np.asarray(arr) != 0
            observed = int(np.count_nonzero(seen))
            rows_seen, cols_seen = (
                np.flatnonzero(seen.any(axis=1)),
                np.flatnonzero(seen.any(axis=0)),
            )
            bbox = (
                (rows_seen[-1] - rows_seen[0] + 1) * (cols_seen[-1] - cols_seen[0] + 1)
                if observed
                else 0
            )
            dense_observed = int(np.count_nonzero(np.asarray(dense.array())))
            out.append(
                {
                    "scans": i,
                    "explored_m2": round(observed * cell * cell, 3),
                    "grids": int(sg.grid_count),
                    "supergrid_bytes": int(sg.memory_bytes()),
                    "dense_bytes": int(dense.memory_bytes()),
                    "octomap_bytes": int(octo.memory_bytes()),
                    "dense_observed_m2": round(dense_observed * cell * cell, 3),
                    "octomap_leaves": int(octo.leaf_count()),
                    "bbox_float32_bytes": int(bbox) * 4,
                }
            )
    info = {
        "scans": len(scans),
        "window_side": int(side),
        "window_cells_bytes_float32": int(side * side * 4),
        "insert_us_per_scan": {k: 1e6 * v / len(scans) for k, v in spent.items()},
    }
    return out, info


def plot(rows: list[dict[str, Any]], path: Path, title: str) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4), layout="constrained")
    FigureCanvasAgg(fig)
    ax, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    area = [r["explored_m2"] for r in rows]
    series = (
        ("supergrid_bytes", "super grid (49x49 grids)"),
        ("dense_bytes", "dense global grid (DenseGrid)"),
        ("octomap_bytes", "OctoMap"),
        ("bbox_float32_bytes", "float32 array over the observed bounding box"),
    )
    for key, label in series:
        ax.plot(area, [r[key] / 1e6 for r in rows], marker=".", label=label)
        ax2.plot(
            area,
            [r[key] / max(r["explored_m2"], 1e-9) / 1e3 for r in rows],
            marker=".",
            label=label,
        )
    ax.set_xlabel("explored area [m²]")
    ax.set_ylabel("memory [MB]")
    ax2.set_xlabel("explored area [m²]")
    ax2.set_ylabel("memory per explored m² [kB]")
    for a in (ax, ax2):
        a.grid(alpha=0.3)
        a.legend(fontsize="small", loc="center right" if a is ax2 else "best")
    fig.suptitle(title)
    fig.savefig(path, format="png", dpi=110)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 samples")
    ap.add_argument("--world", default="office")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--samples", type=int, default=None, help="default 40 (quick: 10)")
    ap.add_argument("--out-dir", type=Path, default=RESULTS)
    a = ap.parse_args(argv)
    samples = a.samples or (10 if a.quick else 40)
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_info()
    world = World.load(a.world)
    result = explore(world, ExplorationConfig(mapper="hybrid"), seed=a.seed, record_scans=True)
    rows, info = replay(result, samples)
    with open(out / "memory.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    png = plot(
        rows,
        out / "memory.png",
        f"Map memory vs explored area ({world.name}, {info['scans']} scans)",
    )
    show = (
        rows
        if len(rows) <= 12
        else [rows[i] for i in np.linspace(0, len(rows) - 1, 12).round().astype(int)]
    )
    table = markdown_table(
        [
            "scans",
            "explored m²",
            "grids",
            "super grid kB",
            "dense kB",
            "OctoMap kB",
            "bbox float32 kB",
            "dense / super",
            "OctoMap / super",
            "bbox / super",
        ],
        [
            [
                r["scans"],
                r["explored_m2"],
                r["grids"],
                r["supergrid_bytes"] / 1e3,
                r["dense_bytes"] / 1e3,
                r["octomap_bytes"] / 1e3,
                r["bbox_float32_bytes"] / 1e3,
                r["dense_bytes"] / r["supergrid_bytes"],
                r["octomap_bytes"] / r["supergrid_bytes"],
                r["bbox_float32_bytes"] / r["supergrid_bytes"],
            ]
            for r in show
        ],
    )
    us = info["insert_us_per_scan"]
    last = rows[-1]
    s = result.stats
    cmd = "python3 bench/bench_memory.py" + (" --quick" if a.quick else "")
    cmd += "" if a.world == "office" else f" --world {a.world}"
    text = "\n".join(
        [
            "## Memory: super grid vs dense global grid vs OctoMap",
            "",
            f"`{cmd}` — replay of the {info['scans']} scans of one {world.name} exploration "
            f"(hybrid, seed {a.seed}: {s['termination']}, coverage {s['coverage']:.3f}, "
            f"{s['path_length_m']:.0f} m); {machine['nproc']} x {machine['cpu']}, Python "
            f"{machine['python']}, {machine['date']}.",
            "",
            table,
            "",
            "Columns: super grid = grids x 49² float32 cells plus bookkeeping; dense = the "
            "baseline's DenseGrid (a float log-odds and a uint32 per cell, grown with 64-cell "
            "margins); bbox float32 = 4 bytes per cell of the observed bounding box, the least "
            "any dense array needs.",
            "",
            f"At the end: {last['explored_m2']:.0f} m² observed in the super grid "
            f"({last['dense_observed_m2']:.0f} m² in the dense grid), {last['grids']} grids. The "
            f"window adds a fixed {info['window_side']} x {info['window_side']} cells "
            f"({info['window_cells_bytes_float32'] / 1e3:.0f} kB as float32) to the super grid. "
            f"Insert time in this replay (Python loop, one call per scan): super grid "
            f"{us['supergrid']:.1f} µs/scan, dense {us['dense']:.1f} µs/scan, OctoMap "
            f"{us['octomap']:.1f} µs/scan.",
            "",
            f"![memory vs explored area]({png.name})",
        ]
    )
    (out / "memory.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
