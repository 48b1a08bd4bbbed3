#!/usr/bin/env python3
"""Whole explorations, hybrid map vs the global-grid baseline, run for run (DESIGN §6).

Both mappers explore the built-in office and caves, Stage's autolab.png and cave.png (25 x 20 m)
and the map_server building_31.yaml from the same start with the same seeds, through the sweep
machinery (``hybridmap.sweep.run_sweep``, a 2-process Dask LocalCluster by default). Reported per
world and mapper (mean over seeds): coverage, trajectory length, simulated time, wall time,
planning CPU, map memory, collisions; and the hybrid / global ratios per world.

    python3 bench/bench_exploration.py [--quick] [--workers 2] [--seeds 0 1 2 3 4]

--quick: one seed, office and caves only. Writes bench/results/exploration.csv (one row per run),
exploration.md (the tables) and exploration.png. DESIGN §6 targets for the hybrid map against
the baseline: coverage >= 0.98, zero collisions, trajectory <= 1.10x, planning CPU well below.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from hybridmap.sweep import machine_info, markdown_table, plot_by_world, run_sweep, summarize

ROOT = Path(__file__).resolve().parents[1]
WORLDS_DIR = ROOT / "tests" / "data" / "worlds"
RESULTS = ROOT / "bench" / "results"
WORLDS = (
    "office",
    "caves",
    str(WORLDS_DIR / "autolab.png"),
    str(WORLDS_DIR / "cave.png"),
    str(WORLDS_DIR / "building_31.yaml"),
)
QUICK_WORLDS = ("office", "caves")
IMAGE_SIZE = (25.0, 20.0)
#: (column, header, format, ratio shown, with ± std)
MEASURES = (
    ("coverage", "coverage", "{:.3f}", True, True),
    ("path_length_m", "path m", "{:.1f}", True, True),
    ("sim_time_s", "sim s", "{:.0f}", True, False),
    ("wall_time_s", "wall s", "{:.2f}", True, False),
    ("planning_cpu_s", "plan CPU s", "{:.3f}", True, True),
    ("map_memory_bytes", "memory kB", "{:.0f}", True, False),
    ("collisions", "collisions", "{:g}", False, False),
)
TARGET_COVERAGE = 0.98
TARGET_PATH_RATIO = 1.10


def _cell(s: dict[str, Any], col: str, fmt: str, with_std: bool) -> str:
    m, sd = s.get(col), s.get(f"{col}_std")
    if m is None:
        return ""
    scale = 1000.0 if col == "map_memory_bytes" else 1.0
    text = fmt.format(m / scale)
    if with_std and s["runs"] > 1 and sd is not None:
        text += " ± " + fmt.format(sd / scale)
    return text


def tables(rows: list[dict[str, Any]]) -> tuple[str, str, list[dict[str, Any]]]:
    """(per world and mapper table, ratio table with target checks, ratio records)."""
    summary = summarize(rows, by=("world_name", "mapper"))
    main = [
        [s["world_name"], s["mapper"], f"{s['complete']}/{s['runs'] + s['failed']}"]
        + [_cell(s, col, fmt, pm) for col, _, fmt, _, pm in MEASURES]
        for s in summary
    ]
    head = ["world", "mapper", "complete"] + [h for _, h, _, _, _ in MEASURES]
    main_md = markdown_table(head, main)

    ratios = []
    by = {(s["world_name"], s["mapper"]): s for s in summary}
    for w in dict.fromkeys(s["world_name"] for s in summary):
        h, g = by.get((w, "hybrid")), by.get((w, "global"))
        if h is None or g is None:
            continue
        rec: dict[str, Any] = {"world": w}
        for col, _, _, shown, _ in MEASURES:
            if shown:
                hv, gv = h.get(col), g.get(col)
                rec[col] = (hv / gv) if hv is not None and gv else None
        rec["hybrid_coverage"] = h.get("coverage")
        rec["hybrid_collisions"] = h.get("collisions")
        ratios.append(rec)

    def verdict(ok: bool | None) -> str:
        return "n/a" if ok is None else ("PASS" if ok else "MISS")

    rrows = []
    for r in ratios:
        cov, col, path = r["hybrid_coverage"], r["hybrid_collisions"], r["path_length_m"]
        rrows.append(
            [r["world"]]
            + [r[c] for c, _, _, shown, _ in MEASURES if shown]
            + [
                verdict(None if cov is None else cov >= TARGET_COVERAGE),
                verdict(None if col is None else col == 0),
                verdict(None if path is None else path <= TARGET_PATH_RATIO),
            ]
        )
    rhead = (
        ["world"]
        + [f"{h} h/g" for _, h, _, shown, _ in MEASURES if shown]
        + ["coverage >= 0.98", "0 collisions", "path <= 1.10x"]
    )
    return main_md, markdown_table(rhead, rrows), ratios


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--quick", action="store_true", help="1 seed, office and caves only")
    ap.add_argument(
        "--seeds", nargs="+", type=int, default=None, help="default 0 1 2 3 4 (quick: 0)"
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None, help="an existing Dask scheduler address")
    ap.add_argument("--max-sim-time", type=float, default=7200.0)
    ap.add_argument("--out-dir", type=Path, default=RESULTS)
    a = ap.parse_args(argv)
    worlds = QUICK_WORLDS if a.quick else WORLDS
    seeds = a.seeds if a.seeds is not None else ([0] if a.quick else [0, 1, 2, 3, 4])
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_info()
    with tempfile.TemporaryDirectory(prefix="bench_exploration.") as tmp:
        sw = run_sweep(
            worlds=worlds,
            mappers=("hybrid", "global"),
            seeds=seeds,
            size=IMAGE_SIZE,
            max_sim_time=a.max_sim_time,
            workers=a.workers,
            scheduler=a.scheduler,
            out=tmp,
            progress=True,
            plots=False,
        )
        shutil.copyfile(sw.csv, out / "exploration.csv")
    rows = sw.grid_rows
    main_md, ratio_md, _ = tables(rows)
    plot = plot_by_world(
        rows,
        out / "exploration.png",
        metrics=("path_length_m", "planning_cpu_s", "wall_time_s", "coverage", "map_memory_bytes"),
        title="Exploration: hybrid map vs global grid (mean, whiskers = std over seeds)",
    )
    cmd = "python3 bench/bench_exploration.py" + (" --quick" if a.quick else "")
    failed = [r for r in rows if r["status"] != "ok"]
    text = "\n".join(
        [
            "## Exploration: hybrid vs global grid",
            "",
            f"`{cmd}` — {len(rows)} runs ({len(failed)} failed), seeds {seeds}, "
            f"{a.workers} Dask workers; {machine['nproc']} x {machine['cpu']}, Python "
            f"{machine['python']}, {machine['date']}.",
            "",
            main_md,
            "",
            "Ratios hybrid / global (of the means) and the DESIGN §6 targets for the hybrid map:",
            "",
            ratio_md,
            "",
            f"![hybrid vs global, by world]({plot.name})",
        ]
        + (
            [""]
            + [
                f"- failed: {r['world']} {r['mapper']} seed {r['seed']}: {r['error']}"
                for r in failed
            ]
            if failed
            else []
        )
    )
    (out / "exploration.md").write_text(text + "\n")
    print(text)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
