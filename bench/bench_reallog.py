#!/usr/bin/env python3
"""Scans per second on a real laser log: hybrid map vs dense grid vs OctoMap, in one run.

Every FLASER scan of the log is inserted at its recorded pose into

* the hybrid map: ``Window.insert`` (window update + block-wise transfer onto the super grid),
* the dense global grid: ``DenseGrid.integrate`` (the baseline, same sensor model, same rays),
* OctoMap: ``OctomapReference.insert_scan`` (``OcTree::insertPointCloud`` at z = 0),

with the same ranges (no-returns set to the range cap), angles, cap and cell size. The scans
are prepared before timing and only the insert calls are timed (one call per scan from Python,
so each figure carries the same few microseconds of binding overhead). Each repeat starts from
empty maps; the first repeat warms caches and is not counted; the median of the others is
reported. Ratios > 1 mean the hybrid map is faster.

    python3 bench/bench_reallog.py [--log LOG] [--max-range 4 8] [--repeats 5] [--out FILE]

Writes bench/results/reallog.json and prints a table. DESIGN §6 targets: the hybrid map >= 30x
faster than OctoMap and within 1.3x of the dense grid.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from hybridmap import _core
from hybridmap.logs import NO_RETURN_RANGE, read_carmen
from hybridmap.reference import compare_maps

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_LOG = ROOT / "tests" / "data" / "logs" / "aces-corrected.log.gz"
DEFAULT_OUT = ROOT / "bench" / "results" / "reallog.json"
MAPPERS = ("hybrid", "dense", "octomap")


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def prepare(
    log_path: Path, max_range: float
) -> list[tuple[tuple[float, float, float], np.ndarray, np.ndarray]]:
    """(pose, ranges, angles) per scan as map-log feeds them: the log's no-returns at the cap."""
    out = []
    for rec in read_carmen(log_path, NO_RETURN_RANGE):
        ranges = np.ascontiguousarray(
            np.where(rec.no_return, max_range, rec.ranges), dtype=np.float64
        )
        angles = np.ascontiguousarray(rec.angles, dtype=np.float64)
        out.append(((float(rec.pose[0]), float(rec.pose[1]), float(rec.pose[2])), ranges, angles))
    return out


def run_once(scans: list[Any], max_range: float, cell: float, grid_cells: int) -> dict[str, Any]:
    """One pass of every scan into fresh maps of each kind; seconds spent in the insert calls."""
    model = _core.SensorModel()
    sg = _core.SuperGrid(grid_cells, cell, model)
    window = _core.Window(_core.Window.min_side(max_range, cell), cell, model)
    dense = _core.DenseGrid(cell, model)
    octo = _core.OctomapReference(cell, model=model)
    spent = dict.fromkeys(MAPPERS, 0.0)
    pc = time.perf_counter
    for pose, ranges, angles in scans:
        a = pc()
        window.insert(sg, pose, ranges, angles, max_range, True)
        b = pc()
        dense.integrate(pose, ranges, angles, max_range, True)
        c = pc()
        octo.insert_scan(pose, ranges, angles, max_range)
        d = pc()
        spent["hybrid"] += b - a
        spent["dense"] += c - b
        spent["octomap"] += d - c
    return {"spent": spent, "maps": (sg, dense, octo)}


def agreement(sg: Any, dense: Any, octo: Any) -> dict[str, float | None]:
    """State agreement of the dense grid and of OctoMap with the hybrid map (sanity check)."""
    lo, hi = sg.bounding_box()
    origin, w, h = (int(lo[0]), int(lo[1])), int(hi[0] - lo[0] + 1), int(hi[1] - lo[1] + 1)
    ours = np.asarray(sg.patch(origin, w, h))
    model = dense.model
    return {
        "dense": compare_maps(ours, np.asarray(dense.patch(origin, w, h)), model=model)[
            "agreement"
        ],
        "octomap": compare_maps(ours, np.asarray(octo.slice(origin, w, h)), model=model)[
            "agreement"
        ],
    }


def bench(
    log_path: Path, max_range: float, cell: float, grid_cells: int, repeats: int
) -> dict[str, Any]:
    scans = prepare(log_path, max_range)
    runs = [run_once(scans, max_range, cell, grid_cells) for _ in range(repeats + 1)]
    counted = runs[1:]
    n = len(scans)
    result: dict[str, Any] = {
        "max_range_m": max_range,
        "scans": n,
        "beams": int(sum(len(s[1]) for s in scans)),
    }
    per: dict[str, Any] = {}
    for m in MAPPERS:
        totals = [r["spent"][m] for r in counted]
        med = statistics.median(totals)
        per[m] = {
            "total_s_median": med,
            "total_s_runs": totals,
            "us_per_scan": 1e6 * med / n,
            "scans_per_s": n / med,
        }
    sg, dense, octo = runs[-1]["maps"]
    per["hybrid"]["memory_bytes"] = int(sg.memory_bytes())
    per["dense"]["memory_bytes"] = int(dense.memory_bytes())
    per["octomap"]["memory_bytes"] = int(octo.memory_bytes())
    result["mappers"] = per
    result["ratios"] = {
        "octomap_time_over_hybrid": per["octomap"]["total_s_median"]
        / per["hybrid"]["total_s_median"],
        "hybrid_time_over_dense": per["hybrid"]["total_s_median"] / per["dense"]["total_s_median"],
        "dense_time_over_hybrid": per["dense"]["total_s_median"] / per["hybrid"]["total_s_median"],
    }
    result["targets"] = {
        "octomap_time_over_hybrid_at_least": 30.0,
        "hybrid_time_over_dense_at_most": 1.3,
        "met": bool(
            result["ratios"]["octomap_time_over_hybrid"] >= 30.0
            and result["ratios"]["hybrid_time_over_dense"] <= 1.3
        ),
    }
    result["state_agreement_with_hybrid"] = agreement(sg, dense, octo)
    return result


def table(results: list[dict[str, Any]]) -> str:
    lines = [
        f"{'range':>6} {'mapper':>8} {'scans/s':>10} {'us/scan':>9} {'memory':>10}  time / hybrid",
        "-" * 70,
    ]
    for r in results:
        h = r["mappers"]["hybrid"]["total_s_median"]
        for m in MAPPERS:
            d = r["mappers"][m]
            lines.append(
                f"{r['max_range_m']:>5g}m {m:>8} {d['scans_per_s']:>10.0f} "
                f"{d['us_per_scan']:>9.1f} "
                f"{d['memory_bytes'] / 1e6:>8.2f}MB  {d['total_s_median'] / h:>6.2f}x"
            )
        ra = r["ratios"]
        lines.append(
            f"{'':>6} hybrid is {ra['octomap_time_over_hybrid']:.1f}x faster than OctoMap "
            "(target >= 30), "
            f"{ra['hybrid_time_over_dense']:.2f}x the dense grid's time (target <= 1.3); "
            f"agreement with hybrid: dense {r['state_agreement_with_hybrid']['dense']:.4f}, "
            f"OctoMap {r['state_agreement_with_hybrid']['octomap']:.4f}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--log", type=Path, default=DEFAULT_LOG)
    p.add_argument("--max-range", type=float, nargs="+", default=[4.0, 8.0], metavar="M")
    p.add_argument("--cell-size", type=float, default=0.07)
    p.add_argument("--grid-cells", type=int, default=49)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error(f"--repeats = {a.repeats} is invalid; accepted: an integer >= 1")
    results = [bench(a.log, r, a.cell_size, a.grid_cells, a.repeats) for r in a.max_range]
    doc = {
        "benchmark": "bench_reallog",
        "log": a.log.name,
        "cell_size_m": a.cell_size,
        "grid_cells": a.grid_cells,
        "repeats_counted": a.repeats,
        "timed": "insert calls only, one per scan from Python; "
        "median of the repeats after one warm-up",
        "machine": {
            "cpu": _cpu_model(),
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
            # Other jobs on the machine slow every mapper; read the ratios, not the absolutes.
            "load_average_1_5_15": list(os.getloadavg()),
        },
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "results": results,
    }
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(doc, indent=2) + "\n")
    print(
        f"{a.log.name}: {results[0]['scans']} scans, cell {a.cell_size} m, grids {a.grid_cells}^2"
    )
    print(table(results))
    print(f"-> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
