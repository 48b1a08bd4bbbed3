#!/usr/bin/env python3
"""Scale: cost per step, peak memory and start-up as the world grows (issue 14).

Worlds: the built-in office (25 x 20 m) tiled 1 x 1, 2 x 2, 4 x 4 and 8 x 8 (1x, 4x, 16x and 64x
the area, ``hierarchy.tile_world``: doors through the shared walls) and the 1 200 x 615 m campus
of ``hybridmap.worlds_large`` (a Stage-style bitmap at 0.1 m/pixel loaded with ``--size``).
Both mappers explore each from the default start, seed 0, default parameters; the global
baseline's simulated time is capped where it stops being practical (``GLOBAL_CAPS``).

Every run is its own process (``--one``), so its peak RSS (``VmHWM``) is its own. Per run:

* start-up: imports, world loading (the raster and its free-run table), the default start —
  everything before the first simulated step; the coverage reference (``sim.reference_free``,
  computed once at the end of a run without a progress display) is timed on its own, and the
  peak RSS reached before it is reported beside the whole run's;
* µs per step by stage (``stats.json`` ``timings_s`` / ``steps``), explored area (free cells of
  the map, m²), the outputs' writing time and the pictures' pixel sizes;
* the real-time factor over the whole process: simulated time / (start-up + loop + reference +
  outputs).

    python3 bench/bench_scale.py [--quick] [--tiles 1 2 4 8] [--no-campus] [--max-sim-time S]

Writes bench/results/scale.json and scale.png (``--quick``: scale_quick.*), prints the table
and the ratios: hybrid µs/step at 64x against 1x per stage (issue 14 wants <= 1.5x), global
against hybrid per world.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

T_PROCESS = time.perf_counter()

ROOT = Path(__file__).resolve().parents[1]
OUT_DIR = ROOT / "bench" / "results"
STAGES = ("laser", "mapping", "explorer", "topology", "planning", "vfh", "robot")
#: Simulated-time caps of the global baseline, by world (seconds); absent = no cap.
GLOBAL_CAPS = {"office_4x4": 900.0, "office_8x8": 600.0, "campus": 900.0}
CAMPUS_SIZE = (1200.0, 615.0)
CAMPUS_RES = 0.1


def _rss_mb() -> float:
    """This process's peak resident set, MB: VmHWM, which starts afresh at exec (ru_maxrss
    would carry the parent's peak over into a child it forked)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _load_world(spec: dict[str, Any]) -> Any:
    from hybridmap import hierarchy as H
    from hybridmap.world import World

    if spec["world"] == "campus":
        return World.load(spec["image"], size=CAMPUS_SIZE)
    n = int(spec["tiles"])
    return H.tile_world(World.builtin("office"), n, n)


def _picture_px(path: Path) -> list[int] | None:
    from PIL import Image

    if not path.is_file():
        return None
    with Image.open(path) as im:
        return [int(im.size[0]), int(im.size[1])]


def run_one(spec: dict[str, Any]) -> dict[str, Any]:
    """One exploration, every phase timed; called in a fresh process."""
    from hybridmap import sim
    from hybridmap.config import ExplorationConfig

    t_import = time.perf_counter() - T_PROCESS
    t0 = time.perf_counter()
    world = _load_world(spec)
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    start = world.default_start()
    t_start = time.perf_counter() - t0
    ref: dict[str, float] = {}
    original = sim.reference_free

    def timed_reference(*args: Any, **kwargs: Any) -> Any:
        ref["rss_before_mb"] = _rss_mb()
        t = time.perf_counter()
        out = original(*args, **kwargs)
        ref["seconds"] = ref.get("seconds", 0.0) + time.perf_counter() - t
        return out

    sim.reference_free = timed_reference  # type: ignore[assignment]
    cfg = ExplorationConfig(mapper=spec["mapper"], max_sim_time=float(spec["max_sim_time"]))
    t0 = time.perf_counter()
    res = sim.explore(world, cfg, seed=0, start=start)
    t_explore = time.perf_counter() - t0
    s = res.stats
    states, _ = res.map.states()
    cell = cfg.map.cell_size
    explored = float((states == 1).sum()) * cell * cell
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(spec.get("keep_outputs") or tmp)  # kept to be looked at, when asked
        t0 = time.perf_counter()
        res.save(folder)
        t_out = time.perf_counter() - t0
        pics = {k: _picture_px(folder / f"{k}.png") for k in ("map", "topology")}
        pgm_bytes = (folder / "map.pgm").stat().st_size
    steps = max(int(s["steps"]), 1)
    us = {k: 1e6 * float(v) / steps for k, v in s["timings_s"].items()}
    startup = t_import + t_load + t_start
    total = startup + t_explore + t_out
    return {
        **spec,
        "loadavg_at_end": [round(v, 2) for v in os.getloadavg()],
        "world_px": [int(world.shape[1]), int(world.shape[0])],
        "world_m2": round(world.width_m * world.height_m, 1),
        "startup_s": round(startup, 3),
        "import_s": round(t_import, 3),
        "load_s": round(t_load, 3),
        "default_start_s": round(t_start, 3),
        "reference_s": round(ref.get("seconds", 0.0), 3),
        "loop_wall_s": round(t_explore - ref.get("seconds", 0.0), 3),
        "outputs_s": round(t_out, 3),
        "process_s": round(total, 3),
        "peak_rss_mb": round(_rss_mb(), 1),
        "peak_rss_before_reference_mb": round(ref.get("rss_before_mb", _rss_mb()), 1),
        "sim_time_s": s["sim_time_s"],
        "rtf_loop": s["real_time_factor"],
        "rtf_process": round(float(s["sim_time_s"]) / total, 1),
        "termination": s["termination"],
        "coverage": s["coverage"],
        "explored_m2": round(explored, 1),
        "steps": int(s["steps"]),
        "grids": s["grids"],
        "area_nodes": s["area_nodes"],
        "gateway_nodes": s["gateway_nodes"],
        "map_memory_bytes": s["map_memory_bytes"],
        "us_per_step": {k: round(v, 2) for k, v in us.items()},
        "pictures_px": pics,
        "pgm_bytes": pgm_bytes,
    }


def _spawn(spec: dict[str, Any]) -> dict[str, Any]:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--one", json.dumps(spec)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-3:]
        return {**spec, "error": " | ".join(tail) or f"exit {done.returncode}"}
    out = json.loads(done.stdout.strip().splitlines()[-1])
    out["wall_outside_s"] = round(time.perf_counter() - t0, 3)
    return out


def _specs(tiles: list[int], campus: Path | None, max_sim: float) -> list[dict[str, Any]]:
    specs: list[dict[str, Any]] = []
    worlds: list[dict[str, Any]] = [
        {"world": "office", "tiles": n, "name": f"office_{n}x{n}", "area_multiple": n * n}
        for n in tiles
    ]
    if campus is not None:
        worlds.append({"world": "campus", "image": str(campus), "name": "campus"})
    for w in worlds:
        for mapper in ("hybrid", "global"):
            cap = GLOBAL_CAPS.get(w["name"], max_sim) if mapper == "global" else max_sim
            specs.append({**w, "mapper": mapper, "max_sim_time": min(cap, max_sim)})
    return specs


def _own_explorer(r: dict[str, Any]) -> float:
    """The explorer's own decisions: its time less the topology and planning it calls."""
    us = r["us_per_step"]
    return float(us.get("explorer", 0.0) - us.get("topology", 0.0) - us.get("planning", 0.0))


def ratios(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Hybrid 64x (largest tiling) / 1x per stage, and global / hybrid per world."""
    ok = [r for r in results if "error" not in r]
    hyb = {r["name"]: r for r in ok if r["mapper"] == "hybrid"}
    glob = {r["name"]: r for r in ok if r["mapper"] == "global"}
    tiled = sorted((r for r in hyb.values() if r["world"] == "office"), key=lambda r: r["tiles"])
    out: dict[str, Any] = {}
    if len(tiled) >= 2:
        lo, hi = tiled[0], tiled[-1]
        per = {}
        for k in (*STAGES, "explorer_own"):
            a = _own_explorer(lo) if k == "explorer_own" else lo["us_per_step"].get(k)
            b = _own_explorer(hi) if k == "explorer_own" else hi["us_per_step"].get(k)
            if a and b is not None and a > 0:
                per[k] = round(b / a, 2)
        out["hybrid_largest_over_1x"] = {
            "worlds": [lo["name"], hi["name"]],
            "per_stage": per,
            "within_1.5x": {k: v <= 1.5 for k, v in per.items()},
        }
    out["global_over_hybrid_total_us"] = {
        n: round(_total(glob[n]) / _total(hyb[n]), 2) for n in glob if n in hyb and _total(hyb[n])
    }
    return out


def _total(r: dict[str, Any]) -> float:
    us = r["us_per_step"]
    # explorer already contains topology and planning
    return float(sum(v for k, v in us.items() if k not in ("topology", "planning")))


def table(results: list[dict[str, Any]]) -> list[str]:
    head = ["world", "mapper", "sim s", "explored m²", "start-up s", "ref s", "peak RSS MB"]
    head += ["RSS before ref", "RTF process", *[f"{k} µs" for k in STAGES], "explorer own µs"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in results:
        if "error" in r:
            lines.append(f"| {r['name']} | {r['mapper']} | error: {r['error']} |")
            continue
        us = r["us_per_step"]
        cols = [r["name"], r["mapper"], f"{r['sim_time_s']:.0f}", f"{r['explored_m2']:.0f}"]
        cols += [f"{r['startup_s']:.2f}", f"{r['reference_s']:.2f}", f"{r['peak_rss_mb']:.0f}"]
        cols += [f"{r['peak_rss_before_reference_mb']:.0f}", f"{r['rtf_process']:.0f}"]
        cols += [f"{us.get(k, 0.0):.1f}" for k in STAGES] + [f"{_own_explorer(r):.1f}"]
        lines.append("| " + " | ".join(cols) + " |")
    return lines


def plot(results: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in results if "error" not in r]
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.2))
    colours = dict(zip((*STAGES, "total"), plt.get_cmap("tab10").colors))
    ax = axes[0]
    for mapper, style in (("hybrid", "-o"), ("global", "--s")):
        rs = sorted((r for r in ok if r["mapper"] == mapper), key=lambda r: r["explored_m2"])
        if not rs:
            continue
        xs = [max(r["explored_m2"], 1.0) for r in rs]
        for k in ("laser", "mapping", "explorer", "topology", "planning", "vfh"):
            if not any(r["us_per_step"].get(k, 0.0) > 0 for r in rs):
                continue  # a stage this mapper does not have (the global map has no topology)
            ys = [max(r["us_per_step"].get(k, 0.0), 0.01) for r in rs]
            ax.plot(xs, ys, style, color=colours[k], label=f"{mapper} {k}", ms=4, lw=1.2)
        ax.plot(xs, [_total(r) for r in rs], style, color="black", label=f"{mapper} total", lw=2)
    ax.set(xscale="log", yscale="log", xlabel="explored area (m²)", ylabel="µs per step")
    ax.set_title("Cost per step by stage (solid: hybrid, dashed: global)")
    ax.legend(fontsize=6.5, ncol=2)
    ax.grid(alpha=0.3, which="both")
    for ax, key, label in (
        (axes[1], "peak_rss_mb", "peak RSS (MB)"),
        (axes[2], "startup_s", "start-up before the first step (s)"),
    ):
        for mapper, style in (("hybrid", "-o"), ("global", "--s")):
            rs = sorted((r for r in ok if r["mapper"] == mapper), key=lambda r: r["world_m2"])
            if rs:
                ax.plot([r["world_m2"] for r in rs], [r[key] for r in rs], style, label=mapper)
        if key == "peak_rss_mb":
            rs = sorted((r for r in ok if r["mapper"] == "hybrid"), key=lambda r: r["world_m2"])
            ax.plot([r["world_m2"] for r in rs], [r["peak_rss_before_reference_mb"] for r in rs],
                    ":^", label="hybrid, before the coverage reference")  # fmt: skip
            ax.axhline(2048, color="red", lw=0.8, ls=":", label="2 GB target")
        else:
            rs = sorted((r for r in ok if r["mapper"] == "hybrid"), key=lambda r: r["world_m2"])
            ax.plot([r["world_m2"] for r in rs], [r["reference_s"] for r in rs], ":^",
                    label="coverage reference (timed apart)")  # fmt: skip
            ax.axhline(5.0, color="red", lw=0.8, ls=":", label="5 s target")
        ax.set(xscale="log", yscale="log", xlabel="world size (m²)", ylabel=label)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    axes[1].set_title("Peak memory of the whole process")
    axes[2].set_title("Start-up, wall clock (imports, world, default start)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _campus_image(work: Path) -> Path:
    from hybridmap.worlds_large import write_campus_png

    path = work / "campus.png"
    if not path.is_file():
        write_campus_png(path, CAMPUS_RES)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="1x and 4x office, 300 s, no campus")
    ap.add_argument("--tiles", type=int, nargs="+", default=None, help="default 1 2 4 8")
    ap.add_argument("--no-campus", action="store_true", help="leave the campus out")
    ap.add_argument("--max-sim-time", type=float, default=None, help="default 7200")
    ap.add_argument(
        "--runs-from",
        type=Path,
        nargs="+",
        default=[],
        help="JSON files of runs made with --one (one object a line): used instead of running "
        "the same world and mapper again",
    )
    ap.add_argument("--work-dir", type=Path, default=Path(tempfile.gettempdir()) / "bench_scale")
    ap.add_argument("--out-dir", type=Path, default=OUT_DIR)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(run_one(json.loads(a.one))))
        return 0
    tiles = a.tiles or ([1, 2] if a.quick else [1, 2, 4, 8])
    max_sim = a.max_sim_time or (300.0 if a.quick else 7200.0)
    if any(t < 1 for t in tiles) or max_sim <= 0:
        print("bench_scale: error: --tiles must be >= 1 and --max-sim-time > 0", file=sys.stderr)
        return 2
    a.work_dir.mkdir(parents=True, exist_ok=True)
    campus = None if (a.quick or a.no_campus) else _campus_image(a.work_dir)
    done = {}
    for f in a.runs_from:
        for line in f.read_text().splitlines():
            if line.strip().startswith("{"):
                r = json.loads(line)
                done[(r["name"], r["mapper"])] = r
    results = []
    for spec in _specs(tiles, campus, max_sim):
        r = done.get((spec["name"], spec["mapper"])) or _spawn(spec)
        results.append(r)
        print(json.dumps({k: r.get(k) for k in ("name", "mapper", "startup_s", "peak_rss_mb",
                                                "rtf_process", "error")}), flush=True)  # fmt: skip
    report = {
        "meta": {
            "python": platform.python_version(),
            "cpu_count": os.cpu_count(),
            "loadavg": list(os.getloadavg()),
            "tiles": tiles,
            "max_sim_time": max_sim,
            "global_caps": GLOBAL_CAPS,
            "time": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        },
        "runs": results,
        "ratios": ratios(results),
    }
    stem = "scale_quick" if a.quick else "scale"
    a.out_dir.mkdir(parents=True, exist_ok=True)
    from hybridmap.io import atomic_write

    with atomic_write(a.out_dir / f"{stem}.json", "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    plot(results, a.out_dir / f"{stem}.png")
    print("\n".join(table(results)))
    print(json.dumps(report["ratios"], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
