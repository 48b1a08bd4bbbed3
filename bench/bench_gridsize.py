#!/usr/bin/env python3
"""Trajectory length and planning CPU of the hybrid map against the grid side (paper §III).

The hybrid mapper explores Stage's autolab.png and cave.png (25 x 20 m) with grids of 25, 37, 49,
73 and 99 cells a side (1.75 to 6.9 m at 7 cm cells), 3 seeds per point, through the sweep
machinery (a 2-process Dask LocalCluster by default).

    python3 bench/bench_gridsize.py [--quick] [--workers 2]

Both strategies of the hybrid map (``--strategies paper tour``): a larger grid may suit the tour
better. --quick: sides 25 and 73, one seed. Writes bench/results/gridsize_{strategy}.csv (one row
per run), gridsize.md (a table per strategy) and gridsize_{strategy}.png (path length and
planning CPU against the side).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from hybridmap.sweep import machine_info, markdown_table, plot_by_grid_cells, run_sweep, summarize

ROOT = Path(__file__).resolve().parents[1]
WORLDS_DIR = ROOT / "tests" / "data" / "worlds"
RESULTS = ROOT / "bench" / "results"
WORLDS = (str(WORLDS_DIR / "autolab.png"), str(WORLDS_DIR / "cave.png"))
SIDES = (25, 37, 49, 73, 99)
QUICK_SIDES = (25, 73)
IMAGE_SIZE = (25.0, 20.0)
CELL = 0.07


def _pm(s: dict[str, Any], col: str, fmt: str) -> str:
    m, sd = s.get(col), s.get(f"{col}_std")
    if m is None:
        return ""
    return fmt.format(m) + (f" ± {fmt.format(sd)}" if s["runs"] > 1 and sd is not None else "")


def table(rows: list[dict[str, Any]]) -> str:
    summary = sorted(summarize(rows), key=lambda s: (str(s["world_name"]), s["grid_cells"]))
    out = []
    for s in summary:
        out.append(
            [
                s["world_name"],
                s["grid_cells"],
                f"{s['grid_cells'] * CELL:.2f}",
                f"{s['complete']}/{s['runs'] + s['failed']}",
                _pm(s, "coverage", "{:.3f}"),
                _pm(s, "path_length_m", "{:.1f}"),
                _pm(s, "sim_time_s", "{:.0f}"),
                _pm(s, "planning_cpu_s", "{:.3f}"),
                _pm(s, "grids", "{:.0f}"),
                _pm(s, "area_nodes", "{:.0f}"),
                _pm(s, "gateway_nodes", "{:.0f}"),
                None if s["map_memory_bytes"] is None else f"{s['map_memory_bytes'] / 1000:.0f}",
            ]
        )
    head = [
        "world",
        "side cells",
        "side m",
        "complete",
        "coverage",
        "path m",
        "sim s",
        "plan CPU s",
        "grids",
        "area nodes",
        "gateway nodes",
        "memory kB",
    ]
    return markdown_table(head, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--quick", action="store_true", help="2 sides, 1 seed")
    ap.add_argument("--sides", nargs="+", type=int, default=None)
    ap.add_argument("--seeds", nargs="+", type=int, default=None, help="default 0 1 2 (quick: 0)")
    ap.add_argument("--strategies", nargs="+", default=["paper", "tour"], choices=("paper", "tour"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None, help="an existing Dask scheduler address")
    ap.add_argument("--out-dir", type=Path, default=RESULTS)
    a = ap.parse_args(argv)
    sides = a.sides or list(QUICK_SIDES if a.quick else SIDES)
    seeds = a.seeds if a.seeds is not None else ([0] if a.quick else [0, 1, 2])
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_info()
    cmd = "python3 bench/bench_gridsize.py" + (" --quick" if a.quick else "")
    lines = [
        "## Grid size: trajectory length and planning CPU (hybrid map), per strategy",
        "",
        f"`{cmd}` — sides {sides}, seeds {seeds}, strategies {a.strategies}, {a.workers} Dask "
        f"workers; {machine['nproc']} x {machine['cpu']}, Python {machine['python']}, "
        f"{machine['date']}.",
    ]
    failed_any = False
    for strategy in a.strategies:
        with tempfile.TemporaryDirectory(prefix="bench_gridsize.") as tmp:
            sw = run_sweep(
                worlds=WORLDS,
                mappers=("hybrid",),
                seeds=seeds,
                grid_cells=sides,
                size=IMAGE_SIZE,
                workers=a.workers,
                scheduler=a.scheduler,
                out=tmp,
                progress=True,
                plots=False,
                strategy=strategy,
            )
            shutil.copyfile(sw.csv, out / f"gridsize_{strategy}.csv")
        rows = sw.grid_rows
        plot = plot_by_grid_cells(
            rows,
            out / f"gridsize_{strategy}.png",
            metrics=("path_length_m", "planning_cpu_s", "coverage"),
            title=f"Hybrid map, strategy {strategy}: grid side vs path and planning CPU (mean ± std)",
        )
        failed = [r for r in rows if r["status"] != "ok"]
        failed_any = failed_any or bool(failed)
        lines += [
            "",
            f"### Strategy `{strategy}` ({len(rows)} runs, {len(failed)} failed)",
            "",
            table(rows),
            "",
            f"![grid side vs path length and planning CPU, {strategy}]({plot.name})",
        ]
        lines += [
            f"- failed: {r['world']} side {r['grid_cells']} seed {r['seed']}: {r['error']}"
            for r in failed
        ]
    text = "\n".join(lines)
    (out / "gridsize.md").write_text(text + "\n")
    print(text)
    return 1 if failed_any else 0


if __name__ == "__main__":
    sys.exit(main())
