#!/usr/bin/env python3
"""Exploration on the world corpus (DESIGN §7, issue 15): every corpus world x seeds x mappers.

Each run explores one :mod:`hybridmap.corpus` world from its default start with default
parameters (``mapper="hybrid"`` or ``"global"``) in a process pool, and records termination,
coverage, coverage_reachable (the ground truth: the share of the free space the robot's disc can
reach that the map marks free), collisions, path length, simulated and wall time and the set-aside
goals (count and reasons).

    python3 bench/bench_corpus.py [--families floorplan damaged] [--worlds floorplan-0* maplog-00]
                                  [--seeds 0 1 2] [--mappers hybrid global] [--max-sim-time 7200]
                                  [--workers 2] [--resume] [--sheet-runs 6]

Writes bench/results/corpus.json (one record per run, rewritten atomically after every run, so
an interrupted benchmark keeps what finished; ``--resume`` skips the runs already there),
corpus.md (per family and mapper: runs, share >= 0.98, worst coverage_reachable, median path,
"complete" below 0.98, and every run below 0.98) and corpus_worst.png: the map.png of the six
worst runs side by side (re-run, explorations being deterministic for a seed), with the reachable
cells they left unseen in magenta. Targets (issue 15): >= 98 % of hybrid and >= 95 % of global
runs reach 0.98 with 0 collisions; no "complete" below 0.98.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import statistics
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
TARGET = 0.98
SHARE_TARGET = {"hybrid": 0.98, "global": 0.95}
#: Every run's outputs (stats.json, map.png, ...), for the picture sheet and for a look.
RUNS = RESULTS / "tmp" / "corpus_runs"


def _run_dir(r: dict[str, Any]) -> str:
    variant = f"_sd{r['safety_distance']:g}" if "safety_distance" in r else ""
    variant += f"_{r['strategy']}" if "strategy" in r else ""
    variant += {True: "_probes", False: "_noprobes"}.get(r.get("probe_passages"), "")
    variant += f"_looks{r['vfh_look_scans']}" if "vfh_look_scans" in r else ""
    return f"{r['world']}_{r['mapper']}_s{r['seed']}{variant}"


def unseen_by_state(result: Any) -> dict[str, float]:
    """Shares of the reachable reference cells left unseen, by what the map says of them:
    ``unseen_unknown`` (never observed: exploration left them) and ``unseen_occupied`` (marked
    occupied: the map drew a wall there, mostly the free cell in front of a wall)."""
    from hybridmap.score import reachable_reference, reference_by_state

    cfg = result.config
    ref = reachable_reference(
        result.world, cfg.map.cell_size, cfg.robot.radius, result.stats["start"][:2]
    )
    states, origin = result.map.states()
    counts = reference_by_state(states, origin, ref)
    n = max(1, ref.count)
    return {
        "unseen_unknown": round(int(counts[0]) / n, 5),
        "unseen_occupied": round(int(counts[2]) / n, 5),
    }


def run_one(task: dict[str, Any]) -> dict[str, Any]:
    """One exploration in a worker process; a run that raises is a record with its error."""
    from hybridmap import ExplorationConfig, corpus
    from hybridmap.sim import explore

    rec: dict[str, Any] = {k: v for k, v in task.items() if k != "save"}
    t0 = time.perf_counter()
    try:
        world = corpus.load(task["world"])
        keys = ("safety_distance", "strategy", "probe_passages", "vfh_look_scans")
        extra = {k: task[k] for k in keys if k in task}
        cfg = ExplorationConfig(mapper=task["mapper"], max_sim_time=task["max_sim_time"], **extra)
        result = explore(world, cfg, seed=task["seed"])
        if task.get("save"):
            result.save(task["save"])
        s = result.stats
        reasons = Counter(str(b.get("reason", "")) for b in s.get("blacklist", []))
        rec.update(
            status="ok",
            termination=s["termination"],
            coverage=s["coverage"],
            coverage_reachable=s["coverage_reachable"],
            collisions=s["collisions"],
            path_length_m=s["path_length_m"],
            sim_time_s=s["sim_time_s"],
            wall_time_s=s["wall_time_s"],
            blacklisted_goals=s["blacklisted_goals"],
            blacklist_reasons=dict(sorted(reasons.items())),
            fallback_plans=s.get("fallback_plans", 0),
            recoveries=s.get("recoveries", 0),
            planning_cpu_s=s["planning_cpu_s"],
            strategy=s["strategy"],
            **unseen_by_state(result),
        )
    except Exception as e:  # a failed run is data, not the end of the benchmark
        rec.update(status="failed", error=f"{type(e).__name__}: {e}"[:500])
    rec["process_wall_s"] = round(time.perf_counter() - t0, 3)
    return rec


def _saved_by(d: Path, r: dict[str, Any]) -> bool:
    """Whether the outputs in `d` are those of run `r` (not of an earlier benchmark of the same
    world, mapper and seed on other code): same coverage, path and termination."""
    try:
        s = json.loads((d / "stats.json").read_text())
    except (OSError, ValueError):
        return False
    return all(s.get(k) == r.get(k) for k in ("coverage_reachable", "path_length_m", "termination"))


def _key(r: dict[str, Any]) -> tuple[str, str, int, float]:
    return (r["world"], r["mapper"], int(r["seed"]), float(r["max_sim_time"]))


def _select(args: argparse.Namespace) -> list[dict[str, Any]]:
    from hybridmap import corpus

    entries = corpus.entries()
    if args.families:
        entries = [e for e in entries if e["family"] in args.families]
    if args.worlds:
        entries = [e for e in entries if any(fnmatch.fnmatch(e["name"], p) for p in args.worlds)]
    if not entries:
        raise SystemExit("bench_corpus: error: no corpus world matches --worlds/--families")
    return entries


def _write_json(path: Path, records: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    from hybridmap.io import atomic_write

    with atomic_write(path, "w") as f:
        json.dump({"meta": meta, "runs": records}, f, indent=1)
        f.write("\n")


def run_all(tasks: list[dict[str, Any]], workers: int, on_done: Any) -> None:
    """Runs the tasks in order (seed 0 of every world first) in ``workers`` processes (1: in this
    process)."""
    if workers <= 1:
        for t in tasks:
            on_done(run_one(t))
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_one, t) for t in tasks]
        for fut in as_completed(futures):
            on_done(fut.result())


# ---------------------------------------------------------------------------------- report


def _fmt(v: float | None, f: str = "{:.3f}") -> str:
    return "" if v is None else f.format(v)


def family_table(records: list[dict[str, Any]]) -> str:
    """Per family and mapper: runs, share >= 0.98, worst coverage_reachable, median path..."""
    head = ["family", "mapper", "runs", "share >= 0.98", "worst coverage_reachable",
            "median coverage_reachable", "median path m", "complete", "complete < 0.98",
            "runs with collisions", "failed"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault((r["family"], r["mapper"]), []).append(r)
    for mapper in ("hybrid", "global"):
        for fam in ("floorplan", "damaged", "shared", "maplog", "all"):
            rs = (
                [r for r in records if r["mapper"] == mapper]
                if fam == "all"
                else groups.get((fam, mapper), [])
            )
            if not rs:
                continue
            ok = [r for r in rs if r["status"] == "ok"]
            good = [r for r in ok if r["coverage_reachable"] >= TARGET and r["collisions"] == 0]
            worst = min(ok, key=lambda r: r["coverage_reachable"], default=None)
            row = [
                f"**{fam}**" if fam == "all" else fam,
                mapper,
                str(len(rs)),
                f"{len(good) / len(rs):.2f} ({len(good)}/{len(rs)})",
                f"{worst['coverage_reachable']:.3f} ({worst['world']} s{worst['seed']})"
                if worst
                else "",
                _fmt(statistics.median(r["coverage_reachable"] for r in ok) if ok else None),
                _fmt(statistics.median(r["path_length_m"] for r in ok) if ok else None, "{:.0f}"),
                str(sum(r["termination"] == "complete" for r in ok)),
                str(
                    sum(
                        r["termination"] == "complete" and r["coverage_reachable"] < TARGET
                        for r in ok
                    )
                ),  # fmt: skip
                str(sum(r["collisions"] > 0 for r in ok)),
                str(len(rs) - len(ok)),
            ]
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


_SHARES: dict[tuple[str, float], float] = {}
#: Margins of the slack columns: the disc 1 cm and 2 cm larger than the robot's.
SLACK_MARGINS = (0.01, 0.02)


def reach_share(world: str, margin: float) -> float:
    """Share of a world's reachable space (the 0.25 m disc, from its default start) that a disc
    ``margin`` larger still reaches (:func:`hybridmap.score.reachable_share`): 1 minus it lies
    only behind passages with less than ``margin`` to spare on each side of the robot."""
    key = (world, round(margin, 6))
    if key not in _SHARES:
        from hybridmap import ExplorationConfig, corpus
        from hybridmap.score import reachable_share

        w = corpus.load(world)
        cfg = ExplorationConfig()
        r, cell = cfg.robot.radius, cfg.map.cell_size
        _SHARES[key] = reachable_share(w, cell, r, w.default_start(r)[:2], margin)
    return _SHARES[key]


def wide_share(world: str) -> float:
    """Share of a world's reachable space that stays reachable when passages must be
    2 (radius + safety + one cell) wide: what a planner that inflates obstacles by radius +
    safety on the 0.07 m map can reach at best (from the same start)."""
    from hybridmap import ExplorationConfig

    cfg = ExplorationConfig()
    return reach_share(world, cfg.safety_distance + cfg.map.cell_size)


def slack_summary(records: list[dict[str, Any]]) -> str:
    """How many runs below 0.98 are in worlds with more than 2 % of the reachable space behind
    passages with less than 1 cm (2 cm) to spare each side of the disc."""
    bad = [r for r in records if r["status"] == "ok" and r["coverage_reachable"] < TARGET]
    counts = [str(sum(reach_share(r["world"], m) < TARGET for r in bad)) for m in SLACK_MARGINS]
    cm = " / ".join(f"{m * 100:g} cm" for m in SLACK_MARGINS)
    return (
        f"Of the {len(bad)} runs below {TARGET}, {' / '.join(counts)} are in worlds where more "
        f"than {1 - TARGET:.0%} of the reachable space lies only behind passages with less than "
        f"{cm} to spare on each side of the disc (the `+1 cm` / `+2 cm` column below {TARGET})."
    )


def failures_table(records: list[dict[str, Any]]) -> str:
    """Every run below 0.98, with collisions or failed, worst first."""
    bad = [
        r for r in records
        if r["status"] != "ok" or r["coverage_reachable"] < TARGET or r["collisions"] > 0
    ]  # fmt: skip
    bad.sort(key=lambda r: r.get("coverage_reachable", -1.0))
    head = ["world", "mapper", "seed", "termination", "coverage_reachable", "collisions",
            "path m", "sim s", "wide-passage share", "+1 cm", "+2 cm",
            "set aside (reasons)"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in bad:
        if r["status"] != "ok":
            lines.append(f"| {r['world']} | {r['mapper']} | {r['seed']} | failed: "
                         f"{r.get('error', '')[:80]} | | | | | | | | |")  # fmt: skip
            continue
        reasons = ", ".join(f"{k} {v}" for k, v in r["blacklist_reasons"].items())
        lines.append(
            f"| {r['world']} | {r['mapper']} | {r['seed']} | {r['termination']} | "
            f"{r['coverage_reachable']:.3f} | {r['collisions']} | {r['path_length_m']:.0f} | "
            f"{r['sim_time_s']:.0f} | {wide_share(r['world']):.3f} | "
            + "".join(f"{reach_share(r['world'], m):.3f} | " for m in SLACK_MARGINS)
            + f"{r['blacklisted_goals']} ({reasons}) |"
        )
    return "\n".join(lines)


def markdown(records: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    ok = [r for r in records if r["status"] == "ok"]
    checks = []
    for mapper, share in SHARE_TARGET.items():
        rs = [r for r in records if r["mapper"] == mapper]
        if rs:
            good = sum(
                r["status"] == "ok" and r["coverage_reachable"] >= TARGET and r["collisions"] == 0
                for r in rs
            )
            verdict = "PASS" if good / len(rs) >= share else "MISS"
            checks.append(
                f"- {mapper}: {good}/{len(rs)} runs reach {TARGET} with 0 collisions "
                f"({good / len(rs):.1%}; target >= {share:.0%}): {verdict}"
            )
    dishonest = sum(r["termination"] == "complete" and r["coverage_reachable"] < TARGET for r in ok)
    checks.append(f"- 'complete' below {TARGET}: {dishonest} runs (target 0)")
    wall = sum(r["process_wall_s"] for r in records)
    return "\n\n".join(
        [
            f"# Corpus exploration ({meta['worlds']} worlds, seeds {meta['seeds']}, mappers "
            f"{meta['mappers']}, max sim time {meta['max_sim_time']:g} s, {meta['date']})",
            f"`{meta['command']}`; {len(records)} runs, {wall:.0f} s of worker wall time.",
            "\n".join(checks),
            family_table(records),
            "Runs below 0.98, with collisions or failed (worst first). `wide-passage share`, "
            "`+1 cm`, `+2 cm`: the share of the world's reachable space that a disc larger by "
            "safety + one cell, 1 cm and 2 cm still reaches.",
            failures_table(records),
            slack_summary(records),
        ]
    )


def picture_sheet(
    records: list[dict[str, Any]], n: int, out: Path, wide_only: bool = False
) -> list[dict[str, Any]]:
    """The map.png of the ``n`` worst runs side by side (a run without saved outputs is re-run).
    ``wide_only``: only runs that fell short by more than 0.1 of what wide passages reach (the
    failures a narrow door does not explain), one per world."""
    from PIL import Image

    ok = sorted((r for r in records if r["status"] == "ok"), key=lambda r: r["coverage_reachable"])
    if wide_only:
        seen: set[str] = set()
        picked = []
        for r in ok:
            if r["world"] not in seen and wide_share(r["world"]) - r["coverage_reachable"] > 0.1:
                seen.add(r["world"])
                picked.append(r)
        ok = picked
    ok = ok[:n]
    if not ok:
        return []
    tiles = []
    for r in ok:
        d = RUNS / _run_dir(r)
        if (d / "map.png").is_file() and _saved_by(d, r):  # saved by the run itself
            tiles.append(Image.open(d / "map.png").convert("RGB"))
            continue
        keys = ("world", "family", "mapper", "seed", "max_sim_time", "safety_distance", "strategy")
        again = run_one({**{k: r[k] for k in keys if k in r}, "save": str(d)})
        if again.get("coverage_reachable") != r["coverage_reachable"]:
            print(f"  note: re-run of {d.name} gave {again.get('coverage_reachable')}", flush=True)
        tiles.append(Image.open(d / "map.png").convert("RGB"))
    w, h = 1000, 800
    cols = 3
    rows = (len(tiles) + cols - 1) // cols
    sheet = Image.new("RGB", (cols * w, rows * h), "white")
    for i, im in enumerate(tiles):
        im.thumbnail((w, h))
        sheet.paste(im, ((i % cols) * w, (i // cols) * h))
    from hybridmap.io import atomic_write

    with atomic_write(out, "wb") as f:
        sheet.quantize(colors=128).save(f, format="PNG", optimize=True)  # small to keep in git
    return ok


def score_speed(tiles: int) -> None:
    """The reachable reference on the built-in office tiled tiles x tiles (doors cut between the
    tiles), old (sim.reference_free: numpy over the whole cell grid) against new (C++), side by
    side in this process; prints both times, their ratio and whether the masks are equal."""
    import numpy as np

    from hybridmap import World
    from hybridmap.score import _cache, reachable_reference
    from hybridmap.sim import reference_free

    office = np.asarray(World.builtin("office").occupancy)
    occ = np.tile(office, (tiles, tiles))
    h, w = office.shape
    for k in range(1, tiles):  # doors through touching outer walls, in the office's hallways
        for j in range(tiles):
            occ[j * h + h // 2 - 10 : j * h + h // 2 + 10, k * w - 6 : k * w + 6] = False
            occ[k * h - 6 : k * h + 6, j * w + w // 2 - 10 : j * w + w // 2 + 10] = False
    world = World.from_array(occ, 0.05, name=f"office{tiles}x{tiles}")
    start = world.default_start()[:2]
    world.clearance()  # cached in the raster: shared by both, not timed
    t0 = time.perf_counter()
    old, _ = reference_free(world, 0.07, 0.25, start)
    t1 = time.perf_counter()
    _cache.clear()
    ref = reachable_reference(world, 0.07, 0.25, start)
    t2 = time.perf_counter()
    same = bool(np.array_equal(old, ref.mask))
    print(f"{world.name}: {world.width_m:g} x {world.height_m:g} m, {occ.size / 1e6:.1f} M pixels, "
          f"{ref.mask.size / 1e6:.1f} M cells: reference_free {t1 - t0:.2f} s, reachable_reference "
          f"{t2 - t1:.2f} s, {(t1 - t0) / (t2 - t1):.1f}x faster, masks equal: {same}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--worlds", nargs="*", help="world names or shell patterns (floorplan-0*)")
    p.add_argument("--families", nargs="*", choices=("floorplan", "damaged", "shared", "maplog"))
    p.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2])
    p.add_argument("--mappers", nargs="*", default=["hybrid", "global"],
                   choices=("hybrid", "global"))  # fmt: skip
    p.add_argument("--max-sim-time", type=float, default=7200.0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--safety-distance", type=float, help="override the config's (0.05 m)")
    p.add_argument("--strategy", help="every mapper's strategy instead of its default (e.g. tour)")
    p.add_argument("--probe-passages", action=argparse.BooleanOptionalAction, default=None,
                   help="probes that measure the passages they do not pass (default: on)")  # fmt: skip
    p.add_argument("--look-scans", type=int, metavar="N",
                   help="scans averaged before a tight passage (vfh_look_scans; default 100)")  # fmt: skip
    p.add_argument("--resume", action="store_true", help="skip runs already in --out")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: write the tables and the sheet from --out")  # fmt: skip
    p.add_argument("--sheet-runs", type=int, default=6, help="worst runs on the picture sheet")
    p.add_argument("--out", type=Path, default=RESULTS / "corpus.json")
    p.add_argument("--no-save", action="store_true",
                   help="do not keep each run's outputs under bench/results/tmp/corpus_runs")  # fmt: skip
    p.add_argument(
        "--score-speed", type=int, metavar="N", help="only time the scorer on N x N offices"
    )
    args = p.parse_args(argv)
    if args.score_speed:
        score_speed(args.score_speed)
        return 0
    os.environ.setdefault("HYBRIDMAP_DATA", str(ROOT / "tests" / "data"))
    entries = _select(args)
    tasks = [
        {"world": e["name"], "family": e["family"], "mapper": m, "seed": s,
         "max_sim_time": args.max_sim_time}
        for s in args.seeds for m in args.mappers for e in entries
    ]  # fmt: skip
    if args.safety_distance is not None:  # a variant: recorded in every task and record
        for t in tasks:
            t["safety_distance"] = args.safety_distance
    if args.strategy is not None:
        for t in tasks:
            t["strategy"] = args.strategy
    if args.probe_passages is not None:
        for t in tasks:
            t["probe_passages"] = args.probe_passages
    if args.look_scans is not None:
        for t in tasks:
            t["vfh_look_scans"] = args.look_scans
    if not args.no_save:
        for t in tasks:
            t["save"] = str(RUNS / _run_dir(t))
    records: list[dict[str, Any]] = []
    kept_meta: dict[str, Any] = {}
    if (args.resume or args.report_only) and args.out.is_file():
        kept = json.loads(args.out.read_text())
        records, kept_meta = kept["runs"], kept.get("meta", {})
        done = {_key(r) for r in records if r["status"] == "ok"}
        records = [r for r in records if r["status"] == "ok"]
        tasks = [t for t in tasks if _key(t) not in done]
    meta = {
        "command": "python3 bench/bench_corpus.py "
        + " ".join(sys.argv[1:] if argv is None else argv),
        "worlds": len(entries),
        "seeds": args.seeds,
        "mappers": args.mappers,
        "max_sim_time": args.max_sim_time,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
    }
    if args.report_only:  # the report says how the runs it reads were made
        meta.update({k: kept_meta[k] for k in ("command", "date") if k in kept_meta})
    args.out.parent.mkdir(parents=True, exist_ok=True)
    total, t0 = len(tasks), time.perf_counter()
    print(f"{total} runs on {args.workers} workers ({len(records)} kept)", flush=True)

    def on_done(rec: dict[str, Any]) -> None:
        records.append(rec)
        _write_json(args.out, records, meta)
        n = len(records)
        text = (f"{rec['termination']:10s} cov_reach {rec['coverage_reachable']:.3f} "
                f"path {rec['path_length_m']:6.0f} m sim {rec['sim_time_s']:5.0f} s "
                f"wall {rec['wall_time_s']:6.1f} s set aside {rec['blacklisted_goals']}"
                if rec["status"] == "ok" else f"FAILED {rec.get('error')}")  # fmt: skip
        print(f"[{n:3d}] {rec['world']:22s} {rec['mapper']:6s} s{rec['seed']} {text} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)  # fmt: skip

    if not args.report_only:
        run_all(tasks, args.workers, on_done)
    records.sort(key=lambda r: (r["family"], r["world"], r["mapper"], r["seed"]))
    _write_json(args.out, records, meta)
    # The report describes what the file holds (a resumed run adds seeds to earlier ones).
    meta["seeds"] = sorted({int(r["seed"]) for r in records})
    meta["mappers"] = sorted({r["mapper"] for r in records}, reverse=True)
    meta["worlds"] = len({r["world"] for r in records})
    md = markdown(records, meta)
    sheet = args.out.with_name(args.out.stem + "_worst.png")
    worst = picture_sheet(records, args.sheet_runs, sheet)
    if worst:
        md += (
            "\n\nPicture sheet (`"
            + sheet.name
            + "`), worst first: "
            + ", ".join(
                f"{r['world']} {r['mapper']} s{r['seed']} ({r['coverage_reachable']:.3f}, "
                f"{r['termination']})"
                for r in worst
            )
        )
    wide_sheet = args.out.with_name(args.out.stem + "_worst_wide.png")
    wide = picture_sheet(records, args.sheet_runs, wide_sheet, wide_only=True)
    if wide:
        md += (
            f"\n\nSecond sheet (`{wide_sheet.name}`): the worst runs, one per world, that fell "
            "short by more than 0.1 of the wide-passage share (not explained by a narrow door): "
            + ", ".join(
                f"{r['world']} {r['mapper']} s{r['seed']} ({r['coverage_reachable']:.3f} of "
                f"{wide_share(r['world']):.3f}, {r['termination']})"
                for r in wide
            )
        )
    md_path = args.out.with_suffix(".md")
    from hybridmap.io import atomic_write

    with atomic_write(md_path, "w") as f:
        f.write(md + "\n")
    print(md)
    print(f"-> {args.out}, {md_path}, {sheet}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
