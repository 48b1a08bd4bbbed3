#!/usr/bin/env python3
"""The explorer's own hierarchical planner vs A* over one dense grid, on worlds of growing area.

Worlds: the built-in office (25 x 20 m) tiled 1 x 1, 2 x 2 and 4 x 4 (1x, 4x and 16x the area),
with doors cut through the shared outer walls where the hallways meet them, so the tiled world
is one building.  Each world becomes a fully known hybrid map (``hierarchy.ground_truth_map``:
grids from ground truth at 0.07 m, gateways of every grid, one area node per traversable
component of each grid's patch).  Queries: seeded random pairs of reachable free cells in
different grids, at least 0.4 x the world's diagonal apart.

* Global (the best single-grid search): ``_core.LocalPlanner`` over the whole dense map
  (``export_dense``), no grid, so no edge term; A* (octile heuristic) per query, with the same
  bucket queue as the local planner.  Its construction (dense export, distance transform,
  traversability) does not depend on the query and is reported apart; the Dijkstra from the
  start gives the optimum the lengths are compared with.
* Hierarchical: ``hybridmap.planning.HierarchicalPlanner``, the planner the explorer follows
  (``HybridExplorer.go_towards`` takes its ``next_leg``).  ``explorer``: its default, the route
  over the map graph with the explorer's straight-line weights, one local Dijkstra per grid
  along it, each grid's patch planner (patch, distance transform, search buffers) built on the
  first plan through it and kept, as the global planner's construction is; ``explorer-fresh``:
  the same with every patch extracted and its planner built inside the timed call;
  ``local-cost``: the route graph weighted by local path costs (computed once per map,
  ``index``); ``explorer-astar``: the explorer's route, local A* legs.  The index (once per
  map) is not timed per query.
* Settings: the planner cost with its zigzag term (``turn``, w_turn 0.05) and plain Dijkstra
  (``plain``, w_turn 0); robot radius 0.3 m, the other weights at their defaults, for both.

Every query is timed ``--repeats`` times and the fastest run kept, for both planners, with
Python's garbage collector off while timing.
Speed-up = median over queries of global A* / hierarchical; the length ratio is hierarchical /
optimal path length (metres, along the cells).  Every hierarchical path is checked legal on the
dense map.

    python3 bench/bench_planning.py [--quick] [--pairs 30] [--repeats 3] [--seed 1]

Writes bench/results/planning.{json,md,png} (``--quick``: planning_quick.*, so a quick check
never replaces a full run) and prints the table.  DESIGN §6 target: the explorer's hierarchical
plan >= 10x faster than global A* at 4x area, paths <= 1.05x on the mean, the gap widening with
the area.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import statistics
import sys
import time
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from hybridmap import hierarchy as H
from hybridmap.planning import HierarchicalPlanner, default_params, path_length_m
from hybridmap.world import World

ROOT = Path(__file__).resolve().parents[1]
OUT_DIR = ROOT / "bench" / "results"
SETTINGS = {"turn": {}, "plain": {"w_turn": 0.0}}
#: name -> (route weights, local search, patch planners kept across queries); the first is the
#: explorer's own configuration.
VARIANTS = {
    "explorer": ("euclidean", "dijkstra", True),
    "explorer-fresh": ("euclidean", "dijkstra", False),
    "local-cost": ("local", "dijkstra", True),
    "explorer-astar": ("euclidean", "astar", True),
}
TARGET_SPEEDUP = 10.0
TARGET_LENGTH = 1.05


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _best(fn: Any, repeats: int) -> tuple[float, Any]:
    """(fastest wall time in seconds, last result) of ``repeats`` calls, with Python's garbage
    collector off while timing (as ``timeit`` does) so a collection does not land in one run."""
    best, out = math.inf, None
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            t0 = time.perf_counter()
            out = fn()
            best = min(best, time.perf_counter() - t0)
    finally:
        if enabled:
            gc.enable()
    return best, out


def _median(xs: list[float]) -> float:
    return float(statistics.median(xs)) if xs else math.nan


def _legal(
    gp: Any, plan: Any, s: tuple[int, int], t: tuple[int, int], opt: float
) -> tuple[bool, float]:
    """Whether the plan is a legal path on the dense map from s to t, and its cost there."""
    cost = gp.path_cost(plan.cells)
    ok = bool(
        tuple(plan.cells[0]) == s
        and tuple(plan.cells[-1]) == t
        and math.isfinite(cost)
        and cost >= opt - 1e-9 * opt
    )
    return ok, cost


def _query(
    gp: Any,
    construct_s: float,
    planners: dict[str, HierarchicalPlanner],
    s: tuple[int, int],
    t: tuple[int, int],
    repeats: int,
    cell: float,
) -> dict[str, Any]:
    """One query pair: the global optimum (Dijkstra), global A*, and every hierarchical variant."""
    _, (g_path, g_cost) = _best(partial(gp.plan_cells, s, t), 1)
    a_s, (_, a_cost) = _best(partial(gp.astar_cells, s, t), repeats)
    g_len = path_length_m(g_path, cell)
    row: dict[str, Any] = {
        "start": list(s),
        "goal": list(t),
        "global_astar_ms": a_s * 1e3,
        "global_astar_total_ms": (construct_s + a_s) * 1e3,
        "global_length_m": g_len,
        "global_cost": g_cost,
        "astar_cost_matches": bool(abs(a_cost - g_cost) <= 1e-9 * max(1.0, g_cost)),
    }
    for v, hp in planners.items():
        h_s, plan = _best(partial(hp.plan_cells, s, t), repeats)
        if plan is None:
            row[v] = {"failed": True}
            continue
        legal, legal_cost = _legal(gp, plan, s, t, g_cost)
        row[v] = {
            "failed": False,
            "ms": h_s * 1e3,
            "graph_ms": plan.timings["graph"] * 1e3,
            "local_ms": plan.timings["local"] * 1e3,
            "searches": plan.searches,
            "grids_on_route": len(plan.grids),
            "length_m": plan.length_m,
            "length_ratio": plan.length_m / g_len,
            "cost_ratio": legal_cost / g_cost,
            "legal": legal,
            "speedup": a_s / h_s,
            "speedup_with_construction": (construct_s + a_s) / h_s,
        }
    return row


def _aggregate(rows: list[dict[str, Any]], v: str, hp: HierarchicalPlanner) -> dict[str, Any]:
    ok = [r[v] for r in rows if not r[v]["failed"]]
    ratios = [x["length_ratio"] for x in ok]
    return {
        "index_ms": hp.index_time * 1e3,
        "failures": len(rows) - len(ok),
        "illegal": sum(not x["legal"] for x in ok),
        "ms": _median([x["ms"] for x in ok]),
        "graph_ms": _median([x["graph_ms"] for x in ok]),
        "searches": _median([x["searches"] for x in ok]),
        "speedup": _median([x["speedup"] for x in ok]),
        "speedup_with_construction": _median([x["speedup_with_construction"] for x in ok]),
        "length_ratio_mean": float(np.mean(ratios)) if ratios else math.nan,
        "length_ratio_max": float(np.max(ratios)) if ratios else math.nan,
        "cost_ratio_mean": float(np.mean([x["cost_ratio"] for x in ok])) if ok else math.nan,
    }


_PARAM_FIELDS = ("robot_radius", "w_turn", "w_obstacle", "obstacle_influence", "w_edge",
                 "edge_margin", "start_escape_radius", "bucket_queue")  # fmt: skip


def bench_world(tiles: int, pairs: int, repeats: int, seed: int) -> dict[str, Any]:
    world = H.tile_world(World.builtin("office"), tiles, tiles)
    t0 = time.perf_counter()
    hmap = H.ground_truth_map(world)
    build_s = time.perf_counter() - t0
    counts = hmap.graph.counts()
    n = hmap.config.grid_cells
    cell = hmap.config.cell_size
    diag = math.hypot(world.width_m, world.height_m)
    out: dict[str, Any] = {
        "tiles": [tiles, tiles],
        "area_multiple": tiles * tiles,
        "world_m": [world.width_m, world.height_m],
        "grids": len(hmap.supergrid.keys()),
        "area_nodes": counts["area_nodes"],
        "gateway_nodes": counts["gateway_nodes"],
        "graph_nodes": counts["area_nodes"] + counts["gateway_nodes"],
        "passages": counts["passage_edges"],
        "map_build_s": build_s,
        "settings": {},
    }
    queries = None
    for name, changes in SETTINGS.items():
        params = default_params(**changes)
        construct_s, gp = _best(partial(H.GlobalGridPlanner, hmap, params), repeats)
        out["dense_cells"] = int(gp.planner.width * gp.planner.height)
        if queries is None:
            queries = H.sample_queries(
                gp, pairs, seed=seed + tiles, min_distance=0.4 * diag, grid_cells=n
            )
        planners = {
            v: HierarchicalPlanner(hmap, params, weights=w, local=loc, keep_patches=keep)
            for v, (w, loc, keep) in VARIANTS.items()
        }
        for hp in planners.values():
            _ = hp.index  # built once per map, outside the queries
        rows = [_query(gp, construct_s, planners, s, t, repeats, cell) for s, t in queries]
        agg: dict[str, Any] = {
            "params": {k: getattr(params, k) for k in _PARAM_FIELDS},
            "global_construct_ms": construct_s * 1e3,
            "global_astar_ms": _median([r["global_astar_ms"] for r in rows]),
            "global_astar_total_ms": _median([r["global_astar_total_ms"] for r in rows]),
            "astar_cost_matches": all(r["astar_cost_matches"] for r in rows),
            "queries": rows,
        }
        for v, hp in planners.items():
            agg[v] = _aggregate(rows, v, hp)
        out["settings"][name] = agg
    out["pairs"] = len(queries or [])
    return out


def targets(results: list[dict[str, Any]]) -> dict[str, Any]:
    """DESIGN §6 verdicts, per setting and variant (the explorer's is the one that counts)."""
    by_area = {w["area_multiple"]: w for w in results}
    verdict: dict[str, Any] = {}
    for name in SETTINGS:
        for v in VARIANTS:
            curve = [(a, by_area[a]["settings"][name][v]) for a in sorted(by_area)]
            at4 = by_area.get(4, {}).get("settings", {}).get(name, {}).get(v)
            speedups = [s["speedup"] for _, s in curve]
            verdict[f"{name}/{v}"] = {
                "speedup_at_4x": at4["speedup"] if at4 else None,
                "speedup_with_construction_at_4x": at4["speedup_with_construction"]
                if at4
                else None,
                "length_ratio_mean_at_4x": at4["length_ratio_mean"] if at4 else None,
                "length_ratio_max_at_4x": at4["length_ratio_max"] if at4 else None,
                "speedup_at_4x_ok": bool(at4 and at4["speedup"] >= TARGET_SPEEDUP),
                "length_at_4x_ok": bool(at4 and at4["length_ratio_mean"] <= TARGET_LENGTH),
                "gap_widens": bool(
                    len(speedups) > 1 and all(b > a for a, b in zip(speedups, speedups[1:]))
                ),
                "speedup_curve": {str(a): s["speedup"] for a, s in curve},
            }
    return verdict


def table(results: list[dict[str, Any]], setting: str) -> list[str]:
    head = "| area | grids | graph nodes | global A* ms (+ constr.) |"
    for v in VARIANTS:
        head += f" {v} ms | speed-up | length ratio mean / max |"
    lines = [head, "|" + "---|" * (4 + 3 * len(VARIANTS))]
    for w in results:
        s = w["settings"][setting]
        cols = [f"{w['area_multiple']}x", str(w["grids"]), str(w["graph_nodes"])]
        cols.append(f"{s['global_astar_ms']:.1f} (+ {s['global_construct_ms']:.1f})")
        for v in VARIANTS:
            x = s[v]
            cols += [f"{x['ms']:.2f}", f"{x['speedup']:.1f}x"]
            cols.append(f"{x['length_ratio_mean']:.3f} / {x['length_ratio_max']:.3f}")
        lines.append("| " + " | ".join(cols) + " |")
    return lines


_STYLE = {"explorer": "bs", "explorer-fresh": "mv", "local-cost": "gD", "explorer-astar": "c^"}


def plot(results: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    areas = [w["area_multiple"] for w in results]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for name, ls in (("turn", "-"), ("plain", "--")):
        s = [w["settings"][name] for w in results]
        axes[0].plot(areas, [x["global_astar_ms"] for x in s], "k" + ls + "o",
                     label=f"global A* ({name})")  # fmt: skip
        for v, st in _STYLE.items():
            style = st[0] + ls + st[1]
            axes[0].plot(areas, [x[v]["ms"] for x in s], style, label=f"{v} ({name})")
            axes[1].plot(areas, [x[v]["speedup"] for x in s], style, label=f"{v} ({name})")
            axes[2].plot(areas, [x[v]["length_ratio_mean"] for x in s], style,
                         label=f"{v}, mean ({name})")  # fmt: skip
    axes[0].set_yscale("log")
    axes[0].set_ylabel("planning time per query (ms, median)")
    axes[0].set_title("Planning time vs world area")
    axes[1].axhline(TARGET_SPEEDUP, color="r", lw=0.8, ls=":", label=f"target {TARGET_SPEEDUP:g}x")
    axes[1].set_ylabel("speed-up: global A* / hierarchical")
    axes[1].set_title("Speed-up of the hierarchical plan")
    axes[2].axhline(TARGET_LENGTH, color="r", lw=0.8, ls=":", label=f"target <= {TARGET_LENGTH:g}")
    axes[2].set_ylabel("path length: hierarchical / optimal")
    axes[2].set_title("Path length ratio")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("world area (x 25 m x 20 m)")
        ax.set_xticks(areas)
        ax.set_xticklabels([f"{a}x" for a in areas])
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _target_lines(report: dict[str, Any]) -> list[str]:
    lines = [
        "| setting / variant | speed-up at 4x | with global construction | length ratio at 4x "
        "(mean / max) | curve (1x, 4x, 16x) | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for k, v in report["targets"].items():
        if v["speedup_at_4x"] is None:
            continue
        curve = ", ".join(f"{a}x: {s:.1f}" for a, s in v["speedup_curve"].items())
        ok = v["speedup_at_4x_ok"] and v["length_at_4x_ok"] and v["gap_widens"]
        lines.append(
            f"| {k} | {v['speedup_at_4x']:.1f}x | {v['speedup_with_construction_at_4x']:.1f}x "
            f"| {v['length_ratio_mean_at_4x']:.3f} / {v['length_ratio_max_at_4x']:.3f} | {curve} "
            f"| {'met' if ok else 'not met'} |"
        )
    return lines


def markdown(report: dict[str, Any]) -> str:
    res = report["worlds"]
    meta = report["meta"]
    lines = [
        "# Planning: the explorer's hierarchical planner vs A* over the dense grid",
        "",
        f"`python3 bench/bench_planning.py{' --quick' if meta['quick'] else ''}` — "
        f"{meta['pairs']} query pairs per world (seed {meta['seed']}), fastest of "
        f"{meta['repeats']} runs per query, medians over queries; {meta['cpu']}, load average "
        f"{meta['loadavg'][0]:.1f} at the start.",
        "",
        "Worlds: the built-in office tiled n x n with doors through the shared walls; fully "
        "known hybrid maps from ground truth. Global: A* (octile heuristic, bucket queue) over "
        "the dense map; its construction (distance transform etc., once per world) in "
        "brackets. Hierarchical: `hybridmap.planning.HierarchicalPlanner`, the planner "
        "`HybridExplorer.go_towards` follows; `explorer` is its default (the map graph's "
        "straight-line weights, local Dijkstra legs, patch planners built once per grid and "
        "kept, as the global planner's construction is), `explorer-fresh` builds every patch "
        "planner inside the timed call, `local-cost` weighs the route graph by local path "
        "costs, `explorer-astar` plans the legs by A*; each plan runs the start and goal "
        "searches, the graph search and one local search per grid along the route. Speed-up = median of per-query global A* / "
        "hierarchical; length ratio = hierarchical / optimal length.",
        "",
    ]
    for name, title in (("turn", "With the zigzag term (w_turn = 0.05)"),
                        ("plain", "Plain Dijkstra (w_turn = 0)")):  # fmt: skip
        lines += [f"## {title}", ""] + table(res, name) + [""]
    lines += ["## Targets (DESIGN §6)", ""] + _target_lines(report)
    lines += ["", "Per world: index (route graph, once per map), failures, illegal paths:", ""]
    lines += [
        "| area | map build s | setting | A* cost = Dijkstra cost | index ms ("
        + " / ".join(VARIANTS)
        + ") | failures | illegal | local searches per plan (explorer) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for w in res:
        for name in SETTINGS:
            s = w["settings"][name]
            cols = [f"{w['area_multiple']}x", f"{w['map_build_s']:.2f}", name]
            cols += [str(s["astar_cost_matches"])]
            cols.append(" / ".join(f"{s[v]['index_ms']:.0f}" for v in VARIANTS))
            cols.append(" / ".join(str(s[v]["failures"]) for v in VARIANTS))
            cols.append(" / ".join(str(s[v]["illegal"]) for v in VARIANTS))
            cols.append(f"{s['explorer']['searches']:.0f}")
            lines.append("| " + " | ".join(cols) + " |")
    lines += ["", "![planning time vs area](planning.png)", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="1x and 4x only, 10 pairs, 2 runs each")
    ap.add_argument(
        "--pairs", type=int, default=None, help="query pairs per world (default 30; quick 10)"
    )
    ap.add_argument(
        "--repeats",
        type=int,
        default=None,
        help="runs per query, fastest kept (default 3; quick 2)",
    )
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--tiles", type=int, nargs="+", default=None, help="tilings n (n x n); default 1 2 4"
    )
    ap.add_argument("--out-dir", type=Path, default=OUT_DIR)
    a = ap.parse_args(argv)
    tiles = a.tiles or ([1, 2] if a.quick else [1, 2, 4])
    pairs = a.pairs or (10 if a.quick else 30)
    repeats = a.repeats or (2 if a.quick else 3)
    for what, v in (("pairs", pairs), ("repeats", repeats)):
        if v < 1:
            print(
                f"bench_planning: error: --{what} = {v} is invalid; accepted: an integer >= 1",
                file=sys.stderr,
            )
            return 2
    if any(t < 1 for t in tiles):
        print(
            f"bench_planning: error: --tiles {tiles} is invalid; accepted: integers >= 1",
            file=sys.stderr,
        )
        return 2
    meta = {
        "quick": a.quick,
        "pairs": pairs,
        "repeats": repeats,
        "seed": a.seed,
        "tiles": tiles,
        "cpu": _cpu_model(),
        "python": platform.python_version(),
        "loadavg": list(os.getloadavg()),
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    results = []
    for t in tiles:
        t0 = time.perf_counter()
        results.append(bench_world(t, pairs, repeats, a.seed))
        print(f"[{t}x{t} tiles done in {time.perf_counter() - t0:.0f} s]", file=sys.stderr)
    report = {"meta": meta, "worlds": results, "targets": targets(results)}
    a.out_dir.mkdir(parents=True, exist_ok=True)
    stem = "planning_quick" if a.quick else "planning"  # a quick check never replaces a full run
    (a.out_dir / f"{stem}.json").write_text(json.dumps(report, indent=1))
    (a.out_dir / f"{stem}.md").write_text(markdown(report).replace("planning.png", f"{stem}.png"))
    plot(results, a.out_dir / f"{stem}.png")
    for name in SETTINGS:
        print(f"\n[{name}]")
        print("\n".join(table(results, name)))
    print()
    for k, v in report["targets"].items():
        if v["speedup_at_4x"] is not None:
            widens = {True: "yes", False: "NO", None: "n/a (one world)"}[v["gap_widens"]]
            print(
                f"{k:22s} speed-up at 4x {v['speedup_at_4x']:5.1f}x (target >= {TARGET_SPEEDUP:g}: "
                f"{'ok' if v['speedup_at_4x_ok'] else 'NO'}), length ratio "
                f"{v['length_ratio_mean_at_4x']:.3f} (<= {TARGET_LENGTH:g}: "
                f"{'ok' if v['length_at_4x_ok'] else 'NO'}), widening: {widens}"
            )
    print(f"\nwrote {a.out_dir / stem}.json, .md, .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
