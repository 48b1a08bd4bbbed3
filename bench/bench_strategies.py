#!/usr/bin/env python3
"""Strategy x mapper: the paper's rule and the tour on the hybrid map against nearest-frontier,
explore_lite and the tour on one global grid, run for run (DESIGN §7, issue "tour").

Worlds: the shared ones of bench_exploration (the built-in office and caves, Stage's autolab.png
and cave.png at 25 x 20 m, map_server's building_31.yaml), optionally with corpus worlds
(``--corpus 'floorplan-0*' ...``). Every (world, seed) runs every combination from the same
start in a process pool. Reported per world (geometric mean over seeds of each run's path over
the global nearest-frontier baseline's on the same seed) and overall (geometric mean over
worlds): path, simulated time, planning CPU, coverage_reachable, collisions, real-time factor.

Targets (issue "tour"): the hybrid tour's path <= 0.90x the global nearest-frontier baseline
(geometric mean over worlds), <= 1.0x on every shared world, <= 1.05x the global tour; planning
CPU <= 10 % of the global tour's; coverage_reachable >= 0.98 and 0 collisions; the whole loop
>= 1000x real time.

    python3 bench/bench_strategies.py [--seeds 0 1 2 3 4] [--workers 2] [--corpus PATTERN ...]
        [--picture office]

Writes bench/results/strategies.{json,md,png} and strategies_paths.png (one world explored by
the paper's rule and by the tour, side by side, with their paths).
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
WORLDS_DIR = ROOT / "tests" / "data" / "worlds"
SHARED = ("office", "caves", "autolab.png", "cave.png", "building_31.yaml")
IMAGE_SIZE = (25.0, 20.0)
#: (mapper, strategy); the first global one is the baseline every path is divided by.
COMBOS = (
    ("hybrid", "paper"),
    ("hybrid", "tour"),
    ("global", "nearest"),
    ("global", "explore_lite"),
    ("global", "tour"),
)
BASELINE = ("global", "nearest")
TARGET_PATH = 0.90
TARGET_PATH_EACH = 1.0
TARGET_VS_GLOBAL_TOUR = 1.05
TARGET_PLAN_SHARE = 0.10
TARGET_COVERAGE = 0.98
TARGET_RTF = 1000.0


def load_world(name: str) -> Any:
    from hybridmap import World, corpus

    if name.startswith("corpus:"):
        return corpus.load(name[len("corpus:") :])
    if "." in name:
        size = IMAGE_SIZE if name.endswith(".png") else None
        return World.load(str(WORLDS_DIR / name), size=size)
    return World.builtin(name)


#: The stats.json values each run's record keeps.
RECORD_KEYS = (
    "termination", "coverage_reachable", "collisions", "path_length_m", "sim_time_s",
    "wall_time_s", "planning_cpu_s", "real_time_factor",
)  # fmt: skip


def run_one(task: dict[str, Any]) -> dict[str, Any]:
    """One exploration in a worker process; a run that raises is a record with its error."""
    from hybridmap import ExplorationConfig
    from hybridmap.sim import explore

    rec = dict(task)
    try:
        cfg = ExplorationConfig(
            mapper=task["mapper"], strategy=task["strategy"], max_sim_time=task["max_sim_time"]
        )
        r = explore(load_world(task["world"]), cfg, seed=task["seed"])
        rec.update(status="ok", **{k: r.stats[k] for k in RECORD_KEYS})
    except Exception as e:  # a failed run is data
        rec.update(status="failed", error=f"{type(e).__name__}: {e}"[:400])
    return rec


def geo(xs: list[float]) -> float:
    xs = [x for x in xs if x > 0 and math.isfinite(x)]
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else math.nan


def summarize(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Per world and combination: geometric-mean path ratio to the baseline on the same seed,
    means of the rest; overall geometric means over worlds."""
    ok = [r for r in records if r["status"] == "ok"]
    runs = {(r["world"], r["mapper"], r["strategy"], r["seed"]): r for r in ok}
    worlds = sorted({r["world"] for r in ok}, key=lambda w: (w.startswith("corpus:"), w))
    per: dict[str, dict[str, Any]] = {}
    for w in worlds:
        per[w] = {}
        for m, st in COMBOS:
            rs = [r for (ww, mm, ss, _), r in runs.items() if (ww, mm, ss) == (w, m, st)]
            if not rs:
                continue
            ratios, tour_ratios, plan_ratios = [], [], []
            for r in rs:
                base = runs.get((w, *BASELINE, r["seed"]))
                gt = runs.get((w, "global", "tour", r["seed"]))
                if base:
                    ratios.append(r["path_length_m"] / base["path_length_m"])
                if gt:
                    tour_ratios.append(r["path_length_m"] / gt["path_length_m"])
                    plan_ratios.append(r["planning_cpu_s"] / max(gt["planning_cpu_s"], 1e-9))
            n = len(rs)
            per[w][f"{m}/{st}"] = {
                "runs": n,
                "path_m": sum(r["path_length_m"] for r in rs) / n,
                "path_ratio": geo(ratios),
                "vs_global_tour": geo(tour_ratios),
                "plan_share_of_global_tour": geo(plan_ratios),
                "sim_s": sum(r["sim_time_s"] for r in rs) / n,
                "planning_cpu_s": sum(r["planning_cpu_s"] for r in rs) / n,
                "coverage_min": min(r["coverage_reachable"] for r in rs),
                "coverage_mean": sum(r["coverage_reachable"] for r in rs) / n,
                "collisions": sum(r["collisions"] for r in rs),
                "rtf": sum(r["sim_time_s"] for r in rs)
                / max(sum(r["wall_time_s"] for r in rs), 1e-9),
                "complete": sum(r["termination"] == "complete" for r in rs),
                "stuck_or_timeout": sum(r["termination"] in ("stuck", "time_limit") for r in rs),
            }
    overall: dict[str, Any] = {}
    for m, st in COMBOS:
        k = f"{m}/{st}"
        cells = [per[w][k] for w in worlds if k in per[w]]
        if not cells:
            continue
        overall[k] = {
            "worlds": len(cells),
            "path_ratio": geo([c["path_ratio"] for c in cells]),
            "path_ratio_shared": geo(
                [
                    per[w][k]["path_ratio"]
                    for w in worlds
                    if k in per[w] and not w.startswith("corpus:")
                ]
            ),
            "vs_global_tour": geo([c["vs_global_tour"] for c in cells]),
            "plan_share_of_global_tour": geo([c["plan_share_of_global_tour"] for c in cells]),
            "coverage_min": min(c["coverage_min"] for c in cells),
            "collisions": sum(c["collisions"] for c in cells),
            "rtf": geo([c["rtf"] for c in cells]),
        }
    return {"worlds": worlds, "per_world": per, "overall": overall}


def verdicts(summary: dict[str, Any]) -> list[tuple[str, str, bool]]:
    o = summary["overall"].get("hybrid/tour")
    if o is None:
        return []
    shared = [w for w in summary["worlds"] if not w.startswith("corpus:")]
    each = {w: summary["per_world"][w]["hybrid/tour"]["path_ratio"] for w in shared}
    worst = max(each, key=lambda w: each[w]) if each else None
    out = [
        (f"path vs global nearest (geo-mean, {o['worlds']} worlds) <= {TARGET_PATH}",
         f"{o['path_ratio']:.3f}", o["path_ratio"] <= TARGET_PATH),
        (f"path vs global nearest on every shared world <= {TARGET_PATH_EACH}",
         f"worst {worst} {each[worst]:.3f}" if worst else "-",
         bool(each) and max(each.values()) <= TARGET_PATH_EACH),
        (f"path vs the global tour (geo-mean) <= {TARGET_VS_GLOBAL_TOUR}",
         f"{o['vs_global_tour']:.3f}", o["vs_global_tour"] <= TARGET_VS_GLOBAL_TOUR),
        (f"planning CPU vs the global tour's (geo-mean) <= {TARGET_PLAN_SHARE:.0%}",
         f"{o['plan_share_of_global_tour']:.1%}", o["plan_share_of_global_tour"] <= TARGET_PLAN_SHARE),
        (f"coverage_reachable >= {TARGET_COVERAGE} on every run", f"min {o['coverage_min']:.3f}",
         o["coverage_min"] >= TARGET_COVERAGE),
        ("0 collisions", str(o["collisions"]), o["collisions"] == 0),
        (f"whole loop >= {TARGET_RTF:.0f}x real time (geo-mean)", f"{o['rtf']:.0f}x",
         o["rtf"] >= TARGET_RTF),
    ]  # fmt: skip
    return out


def markdown(summary: dict[str, Any], meta: dict[str, Any]) -> str:
    lines = [
        "# Strategy x mapper",
        "",
        f"`{meta['command']}` — {meta['runs']} runs ({meta['failed']} failed), seeds "
        f"{meta['seeds']}, {meta['workers']} processes; {meta['date']}, load average "
        f"{meta['load']:.1f} at the start.",
        "",
        "Path ratio: each run's path over the global nearest-frontier baseline's on the same "
        "world and seed, geometric mean over seeds; `vs g/tour`: the same against the global "
        "tour; plan CPU share: planning CPU over the global tour's. rtf: simulated / wall time.",
        "",
        "| world | mapper / strategy | path m | path ratio | vs g/tour | sim s | plan CPU s "
        "| plan CPU share of g/tour | coverage min / mean | collisions | complete | stuck or "
        "time limit | rtf |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for w in summary["worlds"]:
        for k, c in summary["per_world"][w].items():
            lines.append(
                f"| {w} | {k} | {c['path_m']:.0f} | {c['path_ratio']:.3f} | "
                f"{c['vs_global_tour']:.3f} | {c['sim_s']:.0f} | {c['planning_cpu_s']:.2f} | "
                f"{c['plan_share_of_global_tour']:.1%} | {c['coverage_min']:.3f} / "
                f"{c['coverage_mean']:.3f} | {c['collisions']} | {c['complete']}/{c['runs']} | "
                f"{c['stuck_or_timeout']} | {c['rtf']:.0f}x |"
            )
    lines += [
        "",
        "Overall (geometric means over worlds):",
        "",
        "| mapper / strategy | worlds | path ratio (all) | path ratio (shared worlds) | vs g/tour "
        "| plan CPU share of g/tour | coverage min | collisions | rtf |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for k, o in summary["overall"].items():
        lines.append(
            f"| {k} | {o['worlds']} | {o['path_ratio']:.3f} | {o['path_ratio_shared']:.3f} | "
            f"{o['vs_global_tour']:.3f} | {o['plan_share_of_global_tour']:.1%} | "
            f"{o['coverage_min']:.3f} | {o['collisions']} | {o['rtf']:.0f}x |"
        )
    v = verdicts(summary)
    if v:
        lines += ["", "Targets for the hybrid tour:", "", "| target | measured | verdict |",
                  "|---|---|---|"]  # fmt: skip
        lines += [f"| {t} | {m} | {'met' if ok else 'NOT met'} |" for t, m, ok in v]
    lines += ["", "![path ratio by world](strategies.png)", "",
              "![paths side by side](strategies_paths.png)"]  # fmt: skip
    return "\n".join(lines) + "\n"


def plot(summary: dict[str, Any], path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    worlds = summary["worlds"]
    keys = [f"{m}/{s}" for m, s in COMBOS]
    fig = Figure(figsize=(max(8.0, 0.9 * len(worlds) + 3), 7.5), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1)
    width = 0.8 / len(keys)
    for panel, (field, label, log) in enumerate(
        [("path_ratio", "path / global nearest (same seed)", False),
         ("planning_cpu_s", "planning CPU s per run", True)]
    ):  # fmt: skip
        ax = axes[panel]
        for j, k in enumerate(keys):
            xs = [i + (j - len(keys) / 2 + 0.5) * width for i in range(len(worlds))]
            ys = [summary["per_world"][w].get(k, {}).get(field, math.nan) for w in worlds]
            ax.bar(xs, ys, width=width, label=k)
        if field == "path_ratio":
            ax.axhline(1.0, color="k", lw=0.8)
            ax.axhline(TARGET_PATH, color="r", lw=0.8, ls=":", label=f"target {TARGET_PATH}")
        if log:
            ax.set_yscale("log")
        ax.set_xticks(range(len(worlds)))
        ax.set_xticklabels([w.replace("corpus:", "") for w in worlds], rotation=30, ha="right",
                           fontsize=8)  # fmt: skip
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title("Strategy x mapper, by world (geometric mean over seeds)")
    fig.tight_layout()
    fig.savefig(path)


def paths_picture(world_name: str, seed: int, path: Path) -> dict[str, float]:
    """The world explored by the paper's rule and by the tour (hybrid map), side by side."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hybridmap import ExplorationConfig
    from hybridmap.sim import explore

    world = load_world(world_name)
    x0, y0 = world.origin
    extent = (x0, x0 + world.width_m, y0, y0 + world.height_m)
    fig = Figure(figsize=(13, 5.2), dpi=110)
    FigureCanvasAgg(fig)
    lengths = {}
    for ax, (mapper, strategy) in zip(fig.subplots(1, 3), [("hybrid", "paper"), ("hybrid", "tour"),
                                                        ("global", "nearest")]):  # fmt: skip
        r = explore(world, ExplorationConfig(mapper=mapper, strategy=strategy), seed=seed)
        occ = np.asarray(world.occupancy, dtype=float)
        ax.imshow(1.0 - 0.8 * occ, cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent)
        tr = r.trajectory
        ax.plot(tr[:, 0], tr[:, 1], lw=0.9, color="tab:blue")
        ax.plot(tr[0, 0], tr[0, 1], "g^", ms=8)
        ax.plot(tr[-1, 0], tr[-1, 1], "r*", ms=10)
        s = r.stats
        lengths[f"{mapper}/{strategy}"] = s["path_length_m"]
        ax.set_title(f"{mapper} / {strategy}: {s['path_length_m']:.0f} m, "
                     f"coverage {s['coverage_reachable']:.3f}", fontsize=10)  # fmt: skip
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
    fig.suptitle(f"{world_name}, seed {seed}: the same start, three explorers")
    fig.tight_layout()
    fig.savefig(path)
    return lengths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--corpus", nargs="*", default=[], help="corpus world names or patterns")
    ap.add_argument("--shared", nargs="*", default=list(SHARED), help="shared worlds to run")
    ap.add_argument("--max-sim-time", type=float, default=7200.0)
    ap.add_argument("--picture", default="office", help="world of the side-by-side picture")
    ap.add_argument("--out-dir", type=Path, default=RESULTS)
    ap.add_argument("--name", default="strategies", help="file stem of the results")
    a = ap.parse_args(argv)
    os.environ.setdefault("HYBRIDMAP_DATA", str(ROOT / "tests" / "data"))
    from hybridmap import corpus

    worlds = list(a.shared)
    if a.corpus:
        names = [e["name"] for e in corpus.entries()]
        worlds += [f"corpus:{n}" for n in names if any(fnmatch.fnmatch(n, p) for p in a.corpus)]
    tasks = [
        {"world": w, "mapper": m, "strategy": st, "seed": s, "max_sim_time": a.max_sim_time}
        for s in a.seeds for w in worlds for m, st in COMBOS
    ]  # fmt: skip
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    records: list[dict[str, Any]] = []
    print(f"{len(tasks)} runs on {a.workers} workers", flush=True)
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        futures = [pool.submit(run_one, t) for t in tasks]
        for fut in as_completed(futures):
            r = fut.result()
            records.append(r)
            txt = (f"{r['termination']:10s} path {r['path_length_m']:6.0f} m cov "
                   f"{r['coverage_reachable']:.3f} plan {r['planning_cpu_s']:6.2f} s"
                   if r["status"] == "ok" else f"FAILED {r['error']}")  # fmt: skip
            print(f"[{len(records):3d}/{len(tasks)}] {r['world']:24s} {r['mapper']}/"
                  f"{r['strategy']:12s} s{r['seed']} {txt} ({time.perf_counter() - t0:.0f} s)",
                  flush=True)  # fmt: skip
    summary = summarize(records)
    meta = {
        "command": "python3 bench/bench_strategies.py "
        + " ".join(sys.argv[1:] if argv is None else argv),
        "runs": len(records),
        "failed": sum(r["status"] != "ok" for r in records),
        "seeds": a.seeds,
        "workers": a.workers,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load": load,
    }
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{a.name}.json").write_text(
        json.dumps({"meta": meta, "summary": summary, "runs": records}, indent=1) + "\n"
    )
    plot(summary, out / f"{a.name}.png")
    if a.picture:
        paths_picture(a.picture, a.seeds[0], out / f"{a.name}_paths.png")
    text = (
        markdown(summary, meta)
        .replace("strategies.png", f"{a.name}.png")
        .replace("strategies_paths.png", f"{a.name}_paths.png")
    )
    (out / f"{a.name}.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
