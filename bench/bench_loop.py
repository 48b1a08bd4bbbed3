#!/usr/bin/env python3
"""Whole-loop speed: simulated time / wall time of complete explorations, with per-stage times.

``explore()`` runs in this process, one run at a time (so each has a core to itself), on the
built-in office and caves with the hybrid map (its default strategy, the tour, and the paper's
rule) and the global-grid baseline. Per run it reports
the real-time factor (sim_time / wall_time) and where the wall time went: the C++ step loop's
laser, mapping, VFH+ and robot stages, and the Python explorer (of which topology and planning
are parts). "other" is what the stages do not cover (loop bookkeeping, path following).

    python3 bench/bench_loop.py [--quick] [--seeds 0 1 2]

--quick: seed 0 only. Writes bench/results/loop.csv (one row per run) and loop.md. DESIGN §6
target: the whole exploration >= 1000x real time.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Any

from hybridmap import ExplorationConfig, World, explore
from hybridmap.sweep import machine_info, markdown_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
WORLDS = ("office", "caves")
#: mapper/strategy: the hybrid map's default (tour) and the paper's rule, and the baseline.
MAPPERS = ("hybrid/tour", "hybrid/paper", "global/nearest")
LOOP_STAGES = ("laser", "mapping", "vfh", "robot")
EXPLORER_PARTS = ("topology", "planning")
TARGET_RTF = 1000.0
COLUMNS = (
    "world",
    "mapper",
    "seed",
    "termination",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
    "scans",
    "steps",
) + tuple(f"{s}_s" for s in LOOP_STAGES + ("explorer",) + EXPLORER_PARTS + ("other",))


def run(world: World, mapper: str, seed: int) -> dict[str, Any]:
    kind, strategy = mapper.split("/")
    r = explore(world, ExplorationConfig(mapper=kind, strategy=strategy), seed=seed)
    s = r.stats
    t = s["timings_s"]
    wall = float(s["wall_time_s"])
    row: dict[str, Any] = {
        "world": world.name,
        "mapper": mapper,
        "seed": seed,
        "termination": s["termination"],
        "sim_time_s": s["sim_time_s"],
        "wall_time_s": wall,
        "real_time_factor": s["sim_time_s"] / wall if wall > 0 else None,
        "scans": s["scans"],
        "steps": s["steps"],
    }
    for k in LOOP_STAGES + ("explorer",) + EXPLORER_PARTS:
        row[f"{k}_s"] = float(t.get(k, 0.0))
    row["other_s"] = max(0.0, wall - sum(row[f"{k}_s"] for k in LOOP_STAGES + ("explorer",)))
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="seed 0 only")
    ap.add_argument("--seeds", nargs="+", type=int, default=None, help="default 0 1 2 (quick: 0)")
    ap.add_argument("--out-dir", type=Path, default=RESULTS)
    a = ap.parse_args(argv)
    seeds = a.seeds if a.seeds is not None else ([0] if a.quick else [0, 1, 2])
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_info()
    rows = []
    for name in WORLDS:
        world = World.load(name)
        for mapper in MAPPERS:
            for seed in seeds:
                row = run(world, mapper, seed)
                rows.append(row)
                print(
                    f"  {name:8s} {mapper:7s} seed {seed}: {row['sim_time_s']:7.1f} s simulated in "
                    f"{row['wall_time_s']:6.2f} s wall = {row['real_time_factor']:6.0f}x real time "
                    f"({row['termination']})",
                    flush=True,
                )
    with open(out / "loop.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)

    per_run = markdown_table(
        ["world", "mapper", "seed", "end", "sim s", "wall s", "x real time", "scans"],
        [
            [
                r["world"],
                r["mapper"],
                r["seed"],
                r["termination"],
                r["sim_time_s"],
                r["wall_time_s"],
                r["real_time_factor"],
                r["scans"],
            ]
            for r in rows
        ],
    )
    stages = LOOP_STAGES + ("explorer",) + EXPLORER_PARTS + ("other",)
    share_rows = []
    verdicts = []
    for name in WORLDS:
        for mapper in MAPPERS:
            rs = [r for r in rows if r["world"] == name and r["mapper"] == mapper]
            wall = sum(r["wall_time_s"] for r in rs)
            sim = sum(r["sim_time_s"] for r in rs)
            steps = sum(r["steps"] for r in rs)
            rtf = sim / wall if wall > 0 else float("nan")
            verdicts.append((name, mapper, rtf))
            cells = []
            for k in stages:
                spent = sum(r[f"{k}_s"] for r in rs)
                cells.append(f"{1e6 * spent / steps:.1f} ({100 * spent / wall:.0f}%)")
            share_rows.append([name, mapper, rtf] + cells)
    stage_md = markdown_table(
        ["world", "mapper", "x real time"] + [f"{k} µs/step (% wall)" for k in stages], share_rows
    )
    verdict_md = ", ".join(
        f"{n} {m} {rtf:.0f}x: {'PASS' if rtf >= TARGET_RTF else 'MISS'}" for n, m, rtf in verdicts
    )
    cmd = "python3 bench/bench_loop.py" + (" --quick" if a.quick else "")
    text = "\n".join(
        [
            "## Whole loop: real-time factor and per-stage times",
            "",
            f"`{cmd}` — complete explorations in one process, one at a time, seeds {seeds}; "
            f"{machine['nproc']} x {machine['cpu']}, Python {machine['python']}, "
            f"{machine['date']}.",
            "",
            per_run,
            "",
            "Per simulation step (0.1 s simulated), over all seeds; explorer includes topology and "
            "planning; other = wall - (laser + mapping + vfh + robot + explorer):",
            "",
            stage_md,
            "",
            f"Target >= {TARGET_RTF:.0f}x real time (sum sim / sum wall): {verdict_md}.",
        ]
    )
    (out / "loop.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
