#!/usr/bin/env python3
"""The tour's solver and cost machinery (DESIGN §7, strategy `tour`), side by side.

Part 1, solvers. Open paths from a robot over n = 2..80 candidates, by
* ``ortools``: OR-Tools routing as the tour uses it (PATH_CHEAPEST_ARC, greedy descent,
  TSP-opt up to 16 candidates), ``ortools_gls``: the same then guided local search for 100
  solutions, ``lkh``: LKH-3 through elkai (one run);
* ``nearest``: always the cheapest unvisited candidate next (a greedy explorer's order).
Instances: ``euclid``, candidates uniform in 30 x 30 m, the robot among them, straight-line
costs; ``planner``, random traversable cells of the built-in office's fully known dense map at
0.07 m, costs from the planner's searches (C++ ``cost_matrix``: asymmetric, obstacles, zigzag).
Each (n, kind) has ``--seeds`` instances. Lengths are divided by the best known path: the brute-
force optimum for n <= 8, else the shortest any solver found. Times are CPU (process) time.

Part 2, costs. On the office and caves dense maps, k candidates: the matrix by ``cost_matrix``
(one Dijkstra per candidate, stopped when all candidates are final) against k whole-map searches,
and a ``CostCache`` update after one candidate changed (one search + the robot's).

    python3 bench/bench_tour.py [--quick] [--seeds 5]

Prints both tables and writes bench/results/tour.{json,md} (``--quick``: tour_quick.*).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from hybridmap import hierarchy as H
from hybridmap.costmatrix import CostCache, pairwise_costs
from hybridmap.tour import (
    TourParams,
    brute_force_order,
    nearest_neighbour_order,
    path_cost,
    solve_lkh,
    solve_ortools,
)
from hybridmap.world import World

ROOT = Path(__file__).resolve().parents[1]
OUT_DIR = ROOT / "bench" / "results"
SOLVERS = {
    "ortools": lambda s, c: solve_ortools(s, c, TourParams()),
    "ortools_gls": lambda s, c: solve_ortools(s, c, TourParams(gls_solutions=100)),
    "lkh": lambda s, c: solve_lkh(s, c, TourParams(backend="lkh")),
    "nearest": nearest_neighbour_order,
}
SIZES = (2, 3, 5, 8, 12, 20, 30, 40, 60, 80)


def dense_planner(name: str) -> Any:
    """A planner over the fully known dense map of a built-in world (robot radius 0.3 m)."""
    return H.GlobalGridPlanner(H.ground_truth_map(World.builtin(name)), H.default_params())


def reachable_cells(gp: Any) -> np.ndarray:
    """Traversable cells connected to the cell of greatest clearance, (m, 2) global."""
    pl = gp.planner
    trav = np.asarray(pl.traversable) != 0
    clear = np.where(trav, np.asarray(pl.clearance), -1.0)
    r, c = divmod(int(np.argmax(clear)), trav.shape[1])
    ox, oy = gp.origin
    pl.search((ox + c, oy + r))
    ys, xs = np.nonzero(np.isfinite(np.asarray(pl.costs())) & trav)
    return np.stack([xs + ox, ys + oy], axis=1).astype(np.int64)


def instance(kind: str, n: int, seed: int, gp: Any, cells: np.ndarray):
    rng = np.random.default_rng(seed * 1000 + n)
    if kind == "euclid":
        p = rng.uniform(0.0, 30.0, (n + 1, 2))
        d = np.linalg.norm(p[:, None] - p[None], axis=2)
        return d[0, 1:].copy(), d[1:, 1:].copy()
    pick = cells[rng.choice(len(cells), n + 1, replace=False)]
    m = pairwise_costs(gp.planner, pick)
    return m[0, 1:].copy(), m[1:, 1:].copy()


def bench_solvers(seeds: int, sizes: tuple[int, ...]) -> list[dict[str, Any]]:
    gp = dense_planner("office")
    cells = reachable_cells(gp)
    for fn in SOLVERS.values():  # the first OR-Tools call loads the library: not timed
        fn(*instance("euclid", 5, 99, gp, cells))
    rows = []
    for kind in ("euclid", "planner"):
        for n in sizes:
            times: dict[str, list[float]] = {k: [] for k in SOLVERS}
            lengths: dict[str, list[float]] = {k: [] for k in SOLVERS}
            for seed in range(seeds):
                s, c = instance(kind, n, seed, gp, cells)
                got = {}
                for name, fn in SOLVERS.items():
                    t0 = time.process_time()
                    order = fn(s, c) if n > 1 else [0]
                    times[name].append(time.process_time() - t0)
                    assert sorted(order) == list(range(n)), (name, order)
                    got[name] = path_cost(order, s, c)
                best = path_cost(brute_force_order(s, c), s, c) if n <= 8 else min(got.values())
                for name in SOLVERS:
                    lengths[name].append(got[name] / best)
            row: dict[str, Any] = {
                "kind": kind,
                "n": n,
                "best": "optimum" if n <= 8 else "best found",
            }
            for name in SOLVERS:
                row[f"{name}_ms"] = 1e3 * statistics.median(times[name])
                row[f"{name}_len"] = float(np.mean(lengths[name]))
                row[f"{name}_worst"] = float(np.max(lengths[name]))
            rows.append(row)
            print_solver_row(row)
    return rows


def print_solver_row(r: dict[str, Any]) -> None:
    parts = [f"{r['kind']:7s} n={r['n']:3d}"]
    for name in SOLVERS:
        parts.append(f"{name} {r[f'{name}_ms']:7.2f} ms x{r[f'{name}_len']:.4f}")
    parts.append(f"nearest/ortools x{r['nearest_len'] / r['ortools_len']:.3f}")
    print(" | ".join(parts), flush=True)


def whole_searches(gp: Any, cands: np.ndarray) -> np.ndarray:
    """The matrix by one whole-map search per candidate (what the bounded searches replace)."""
    pl = gp.planner
    out = np.empty((len(cands), len(cands)))
    for i, src in enumerate(cands):
        pl.search((int(src[0]), int(src[1])))
        out[i] = np.asarray(pl.costs())[cands[:, 1] - gp.origin[1], cands[:, 0] - gp.origin[0]]
    return out


def cost_row(world: str, gp: Any, cells: np.ndarray, k: int, repeats: int) -> dict[str, Any]:
    pl = gp.planner
    pick = cells[np.random.default_rng(7 + k).choice(len(cells), k + 1, replace=False)]
    robot, cands = (int(pick[0, 0]), int(pick[0, 1])), pick[1:]
    t_bounded, m = best_of(partial(pairwise_costs, pl, cands), repeats)
    t_whole, m2 = best_of(partial(whole_searches, gp, cands), repeats)
    assert np.array_equal(np.isfinite(m), np.isfinite(m2))
    assert np.allclose(m[np.isfinite(m)], m2[np.isfinite(m2)])
    ids = {i: (int(x), int(y)) for i, (x, y) in enumerate(cands)}
    cache = CostCache(snap_radius=0)
    cache.update(pl, robot, ids)
    moved = dict(ids)
    moved[0] = ids[1]
    t_cache, _ = best_of(partial(cache.update, pl, robot, moved, changed=[0]), repeats)
    return {
        "world": world,
        "dense_cells": int(pl.width * pl.height),
        "k": k,
        "bounded_ms": 1e3 * t_bounded,
        "whole_ms": 1e3 * t_whole,
        "cache_one_changed_ms": 1e3 * t_cache,
    }


def bench_costs(ks: tuple[int, ...], repeats: int) -> list[dict[str, Any]]:
    rows = []
    for world in ("office", "caves"):
        gp = dense_planner(world)
        cells = reachable_cells(gp)
        for k in ks:
            row = cost_row(world, gp, cells, k, repeats)
            rows.append(row)
            print(
                f"{world:6s} {row['dense_cells']:7d} cells k={k:3d}"
                f" | cost_matrix {row['bounded_ms']:8.1f} ms"
                f" | {k} whole searches {row['whole_ms']:8.1f} ms"
                f" (x{row['whole_ms'] / row['bounded_ms']:.2f})"
                f" | cache, one changed {row['cache_one_changed_ms']:6.1f} ms"
                f" (x{row['bounded_ms'] / row['cache_one_changed_ms']:.1f} less than the matrix)",
                flush=True,
            )
    return rows


def best_of(fn: Any, repeats: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def write(solver_rows: list[dict[str, Any]], cost_rows: list[dict[str, Any]], quick: bool) -> None:
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    stem = "tour_quick" if quick else "tour"
    (OUT_DIR / f"{stem}.json").write_text(
        json.dumps({"solvers": solver_rows, "costs": cost_rows}, indent=1)
    )
    lines = ["| kind | n | " + " | ".join(f"{s} ms | {s} len" for s in SOLVERS) + " |"]
    lines.append("|" + "---|" * (2 + 2 * len(SOLVERS)))
    for r in solver_rows:
        cells = " | ".join(f"{r[f'{s}_ms']:.2f} | {r[f'{s}_len']:.4f}" for s in SOLVERS)
        lines.append(f"| {r['kind']} | {r['n']} | {cells} |")
    lines += [
        "",
        "| world | dense cells | k | cost_matrix ms | whole searches ms | cache, one changed ms |",
    ]
    lines.append("|---|---|---|---|---|---|")
    for r in cost_rows:
        lines.append(
            f"| {r['world']} | {r['dense_cells']} | {r['k']} | {r['bounded_ms']:.1f} | "
            f"{r['whole_ms']:.1f} | {r['cache_one_changed_ms']:.1f} |"
        )
    (OUT_DIR / f"{stem}.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes, 2 seeds")
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args(argv)
    seeds = 2 if args.quick else args.seeds
    sizes = (2, 5, 8, 20, 40) if args.quick else SIZES
    ks = (5, 20) if args.quick else (5, 10, 20, 40, 80)
    solver_rows = bench_solvers(seeds, sizes)
    cost_rows = bench_costs(ks, 1 if args.quick else 3)
    write(solver_rows, cost_rows, args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
