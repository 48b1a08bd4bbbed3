#!/usr/bin/env python3
"""Run every benchmark of bench/ with one command; --quick for a smoke run of a few minutes.

    python3 bench/run_all.py [--quick] [--no-build] [--workers 2] [--skip STEP ..] [--only STEP ..]
                             [--results DIR]

Steps, in order (each a separate process, so one failing does not stop the others):

  mapping      C++ bench/cpp/mapping_bench: µs/scan into the super grid, a dense grid and OctoMap
               (-> results/mapping.json, mapping.txt)
  planner      C++ bench/cpp/planner_bench (Google Benchmark): local Dijkstra / A* on 59x59 to
               1000x1000 (-> results/planner.json, planner.txt)
  planning     bench/bench_planning.py, if present: the explorer's hierarchical planner vs global A*
  exploration  bench/bench_exploration.py: hybrid vs global explorations on 5 worlds (Dask)
  gridsize     bench/bench_gridsize.py: trajectory length and planning CPU against grid side (Dask)
  memory       bench/bench_memory.py: memory vs explored area, super grid / dense / OctoMap
  loop         bench/bench_loop.py: whole-loop real-time factor and per-stage times
  reallog      bench/bench_reallog.py, if present: scans/s on the real ACES laser log

The C++ programs are built in build/bench (Release; configured on first use with
-DHYBRIDMAP_BUILD_BENCH=ON -DHYBRIDMAP_BUILD_TESTS=OFF -DHYBRIDMAP_BUILD_PYTHON=OFF) unless
--no-build; when that build fails, the newest build/*/mapping_bench (planner_bench) is used and
the summary says so. The Python steps import hybridmap as installed (or from PYTHONPATH; the Dask
workers inherit it).

Every result file goes into --results (default bench/results; a quick check elsewhere leaves the
checked-in results alone), among them run_all.json (machine, mode; per step: command, exit
status, seconds, mode, date) and summary.md (the machine and every step's table or output).
Exit status 1 if a step failed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
RESULTS = BENCH / "results"
BUILD = ROOT / "build" / "bench"
CPP_TARGETS = ("mapping_bench", "planner_bench")
STEPS = ("mapping", "planner", "planning", "exploration", "gridsize", "memory", "loop", "reallog")


def machine() -> dict[str, Any]:
    try:
        from hybridmap.sweep import machine_info

        return machine_info()
    except ImportError:  # the C++ steps can run without the package
        import platform

        return {"nproc": os.cpu_count(), "python": platform.python_version()}


def stream(cmd: list[str], log: list[str]) -> int:
    """Run cmd from the repo root, echoing its output line by line and keeping it in log."""
    print("$ " + " ".join(cmd), flush=True)
    with subprocess.Popen(
        cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1
    ) as p:
        assert p.stdout is not None
        for line in p.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            log.append(line.rstrip("\n"))
        return p.wait()


def build_cpp(no_build: bool, notes: list[str]) -> dict[str, Path | None]:
    """Paths of the C++ bench programs: build/bench's after building it, else the newest found."""
    built = no_build
    cmake = shutil.which("cmake")
    if not no_build and cmake is not None:
        configure = [cmake, "-S", str(ROOT), "-B", str(BUILD), "-DCMAKE_BUILD_TYPE=Release",
                     "-DHYBRIDMAP_BUILD_BENCH=ON", "-DHYBRIDMAP_BUILD_TESTS=OFF",
                     "-DHYBRIDMAP_BUILD_PYTHON=OFF"]  # fmt: skip
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        built = (BUILD / "CMakeCache.txt").exists() or stream(configure, []) == 0
        build = [cmake, "--build", str(BUILD), "--target", *CPP_TARGETS, "-j2"]
        built = built and stream(build, []) == 0
    if not built:
        notes.append("building build/bench failed (or no cmake): the newest existing binaries ran")
    found: dict[str, Path | None] = {}
    for t in CPP_TARGETS:
        mine = BUILD / t
        if built and mine.is_file():
            found[t] = mine
            continue
        others = sorted(
            (p for p in (ROOT / "build").glob(f"*/{t}") if p.is_file()),
            key=lambda p: p.stat().st_mtime,
        )
        pick = others[-1] if others else None
        found[t] = pick
        if pick is not None and pick != mine:
            notes.append(f"{t}: used {pick.relative_to(ROOT)}")
    return found


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smoke run of a few minutes")
    ap.add_argument("--no-build", action="store_true", help="use existing C++ bench binaries")
    ap.add_argument("--workers", type=int, default=2, help="Dask workers of the sweep steps")
    ap.add_argument("--skip", nargs="+", default=[], choices=STEPS, metavar="STEP")
    ap.add_argument("--only", nargs="+", default=[], choices=STEPS, metavar="STEP")
    ap.add_argument(
        "--results",
        type=Path,
        default=RESULTS,
        help="folder for every result file (default bench/results)",
    )
    a = ap.parse_args(argv)
    results: Path = a.results.resolve()
    results.mkdir(parents=True, exist_ok=True)
    wanted = [s for s in STEPS if (not a.only or s in a.only) and s not in a.skip]
    quick = ["--quick"] if a.quick else []
    py = sys.executable
    notes: list[str] = []
    info = machine()
    t_all = time.perf_counter()
    print(f"benchmarks ({'quick' if a.quick else 'full'}): {', '.join(wanted)}", flush=True)

    bins: dict[str, Path | None] = {}
    if {"mapping", "planner"} & set(wanted):
        bins = build_cpp(a.no_build, notes)

    def command(step: str) -> list[str] | None:
        if step == "mapping":
            b = bins.get("mapping_bench")
            if b is None:
                return None
            extra = ["--scans", "500", "--reps", "2"] if a.quick else []
            return [str(b), "--json", str(results / "mapping.json"), *extra]
        if step == "planner":
            b = bins.get("planner_bench")
            if b is None:
                return None
            extra = ["--benchmark_min_time=0.05"] if a.quick else []
            return [
                str(b),
                f"--benchmark_out={results / 'planner.json'}",
                "--benchmark_out_format=json",
                *extra,
            ]
        if step == "reallog":
            script = BENCH / "bench_reallog.py"
            # About 10 s at its defaults: the same in both modes, so quick never degrades its file.
            out = ["--out", str(results / "reallog.json")]
            return [py, str(script), *out] if script.exists() else None
        script = BENCH / f"bench_{step}.py"
        if not script.exists():
            return None
        workers = ["--workers", str(a.workers)] if step in ("exploration", "gridsize") else []
        return [py, str(script), *quick, *workers, "--out-dir", str(results)]

    steps: list[dict[str, Any]] = []
    for step in wanted:
        cmd = command(step)
        print(f"\n==== {step} ====", flush=True)
        if cmd is None:
            print("(not available: skipped)")
            steps.append({"step": step, "status": "not available", "command": None})
            continue
        log: list[str] = []
        t0 = time.perf_counter()
        started = time.time()
        rc = stream(cmd, log)
        secs = time.perf_counter() - t0
        # The step's table: {step}.md, or a variant it writes in quick mode ({step}_quick.md).
        fresh = [p for p in results.glob(f"{step}*.md") if p.stat().st_mtime >= started - 1]
        md = max(fresh, key=lambda p: p.stat().st_mtime) if fresh else results / f"{step}.md"
        fresh_md = bool(fresh)
        if not fresh_md:  # the C++ programs and bench_reallog print their tables only
            (results / f"{step}.txt").write_text("\n".join(log) + "\n")
        steps.append(
            {
                "step": step,
                "mode": "quick" if a.quick else "full",
                "date": info.get("date"),
                "status": "ok" if rc == 0 else f"exit {rc}",
                "command": " ".join(
                    str(Path(c).relative_to(ROOT)) if c.startswith(str(ROOT)) else c for c in cmd
                ),
                "seconds": round(secs, 1),
                "markdown": md.name if fresh_md else None,
                "text": None if fresh_md else f"{step}.txt",
            }
        )
        print(f"---- {step}: {'ok' if rc == 0 else f'exit {rc}'} in {secs:.0f} s", flush=True)

    total = time.perf_counter() - t_all
    # A partial run (--only / --skip) updates its steps and keeps the others' last results.
    previous: dict[str, Any] = {}
    if (results / "run_all.json").exists() and len(wanted) < len(STEPS):
        try:
            previous = {
                s["step"]: s for s in json.loads((results / "run_all.json").read_text())["steps"]
            }
        except (ValueError, KeyError, TypeError):
            previous = {}
    merged = {**previous, **{s["step"]: s for s in steps}}
    record = {
        "machine": info,
        "mode": "quick" if a.quick else "full",
        "seconds": round(total, 1),
        "ran": wanted,
        "notes": notes,
        "steps": [merged[k] for k in STEPS if k in merged],
    }
    (results / "run_all.json").write_text(json.dumps(record, indent=2) + "\n")
    (results / "summary.md").write_text(summary(record, results))
    print(f"\n==== {total:.0f} s in all ====")
    for s in steps:
        print(f"  {s['step']:12s} {s['status']:14s} {s.get('seconds', '')}")
    for n in notes:
        print(f"  note: {n}")
    return 0 if all(s["status"] in ("ok", "not available") for s in steps) else 1


def summary(record: dict[str, Any], results: Path) -> str:
    m = record["machine"]
    flag = " --quick" if record["mode"] == "quick" else ""
    partial = "" if len(record["ran"]) == len(STEPS) else f" --only {' '.join(record['ran'])}"
    lines = [
        "# Benchmark summary",
        "",
        f"Last written by `python3 bench/run_all.py{flag}{partial}` on "
        f"{m.get('date', '?')}: {m.get('nproc', '?')} cores, {m.get('cpu', '?')}, Python "
        f"{m.get('python', '?')}, {m.get('platform', '')}; {record['seconds']:.0f} s. Each "
        "step below says when and in which mode it last ran.",
        "",
    ]
    lines += [f"- note: {n}" for n in record["notes"]]
    for s in record["steps"]:
        took = f", {s['seconds']} s" if "seconds" in s else ""
        when = f" ({s.get('mode', '?')} run, {s.get('date', '?')}{took})" if "mode" in s else ""
        lines += ["", f"## {s['step']}: {s['status']}{when}", ""]
        if s.get("command"):
            lines += [f"`{s['command']}`", ""]
        md = results / s["markdown"] if s.get("markdown") else None
        txt = results / s["text"] if s.get("text") else None
        if md is not None and md.exists():
            text = md.read_text().rstrip().splitlines()
            levels = [len(ln) - len(ln.lstrip("#")) for ln in text if ln.startswith("#")]
            shift = "#" * max(0, 3 - min(levels, default=3))  # its headings under the step's
            lines += [shift + ln if ln.startswith("#") else ln for ln in text]
        elif txt is not None and txt.exists():
            lines += ["```", *txt.read_text().rstrip().splitlines()[-150:], "```"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
