"""The ``hybridmap`` command line (DESIGN §5).

hybridmap explore [WORLD] [options]      explore a world with a simulated robot
hybridmap map-log LOG --out DIR          build the hybrid map along a CARMEN laser log
hybridmap map-bag BAG --out DIR          build the hybrid map from a ROS bag's laser scans
hybridmap animate RUN_DIR --out run.mp4  a video of a run (map, trajectory, graph)
hybridmap sweep ...                      run an experiment grid on Dask
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

PROG = "hybridmap"


class UsageError(Exception):
    """A user mistake: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def _finite(name: str) -> Any:
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: a number"
            ) from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: a finite number"
            )
        return v

    return parse


def _int(name: str) -> Any:
    def parse(text: str) -> int:
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: an integer"
            ) from None

    return parse


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog=PROG, description="Hybrid metric-topological mapping and exploration for 2D robots."
    )
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    e = sub.add_parser(
        "explore",
        help="explore a world with a simulated robot and write the maps",
        description="Explore WORLD (a built-in name, an image or a map_server .yaml; default: office).",
    )
    e.add_argument(
        "world",
        nargs="?",
        default="office",
        metavar="WORLD",
        help="built-in name (office, caves), image (.png/.pgm) or ROS map_server .yaml",
    )
    g = e.add_mutually_exclusive_group()
    g.add_argument(
        "--size",
        nargs=2,
        type=_finite("--size"),
        metavar=("W", "H"),
        help="image world size in metres",
    )
    g.add_argument(
        "--resolution",
        type=_finite("--resolution"),
        metavar="R",
        help="image world metres per pixel",
    )
    e.add_argument(
        "--start",
        nargs=3,
        type=_finite("--start"),
        metavar=("X", "Y", "THETA"),
        help="start pose in the world frame (m, m, rad); default: the point of greatest clearance",
    )
    e.add_argument(
        "--mapper",
        choices=("hybrid", "global"),
        default="hybrid",
        help="hybrid map or the global-grid baseline",
    )
    e.add_argument(
        "--grid-cells",
        type=_int("--grid-cells"),
        default=49,
        metavar="N",
        help="grid side in cells (default 49)",
    )
    e.add_argument(
        "--cell-size",
        type=_finite("--cell-size"),
        default=0.07,
        metavar="M",
        help="cell size in metres (default 0.07)",
    )
    e.add_argument(
        "--laser-range",
        type=_finite("--laser-range"),
        default=4.0,
        metavar="M",
        help="laser range cap (default 4.0)",
    )
    e.add_argument(
        "--noise",
        type=_finite("--noise"),
        default=0.01,
        metavar="SIGMA",
        help="range noise sigma in metres (default 0.01)",
    )
    e.add_argument(
        "--dropout",
        type=_finite("--dropout"),
        default=0.0,
        metavar="P",
        help="probability a beam is dropped (default 0)",
    )
    e.add_argument(
        "--seed", type=_int("--seed"), default=0, metavar="S", help="random seed (default 0)"
    )
    e.add_argument(
        "--max-sim-time",
        type=_finite("--max-sim-time"),
        default=7200.0,
        metavar="S",
        help="simulated seconds before giving up (default 7200)",
    )
    e.add_argument(
        "--reference",
        choices=("octomap",),
        default=None,
        help="also build an OctoMap from the same scans and compare",
    )
    e.add_argument("--out", default="out", metavar="DIR", help="output folder (default ./out)")
    e.add_argument("--no-progress", action="store_true", help="no progress bar")
    e.add_argument(
        "--print-log", action="store_true", help="print the state-machine log at the end"
    )
    e.add_argument(
        "--record", default=None, metavar="RUN.mcap",
        help="also write the run as a ROS 2 bag (MCAP): /scan /odom /tf /map /plan ...",
    )  # fmt: skip

    m = sub.add_parser("map-log", help="build the hybrid map along a recorded CARMEN laser log")
    m.add_argument("log", metavar="LOG", help="CARMEN log (FLASER lines), plain or gzip")
    m.add_argument("--out", default="out", metavar="DIR", help="output folder (default ./out)")
    m.add_argument("--cell-size", type=_finite("--cell-size"), default=0.07, metavar="M")
    m.add_argument("--grid-cells", type=_int("--grid-cells"), default=49, metavar="N")
    m.add_argument(
        "--max-range",
        type=_finite("--max-range"),
        default=8.0,
        metavar="M",
        help="range cap in metres (default 8)",
    )
    m.add_argument("--reference", choices=("octomap",), default=None)
    m.add_argument("--no-progress", action="store_true")

    from . import animate
    from .rosbag import mapbag

    mapbag.add_parser(sub)
    animate.add_parser(sub)

    s = sub.add_parser(
        "sweep",
        help="run worlds x mappers x parameters x seeds on Dask, one CSV row per run",
        description="Run every world x mapper x grid size x seed on Dask (a LocalCluster of "
        "--workers processes, or the cluster of --scheduler ADDRESS) and write DIR/results.csv "
        "(one row per run, rewritten after each run) and plots. A rerun with the same --out "
        "skips the runs already done; failed runs are rows with status 'failed', tried again.",
    )
    s.add_argument(
        "--worlds",
        nargs="+",
        default=["office"],
        metavar="WORLD",
        help="built-in names, images (.png/.pgm, with --size) or map_server .yaml "
        "files (default: office)",
    )
    s.add_argument(
        "--mappers", nargs="+", default=["hybrid", "global"], choices=("hybrid", "global")
    )
    s.add_argument("--seeds", nargs="+", type=_int("--seeds"), default=[0], metavar="S")
    s.add_argument("--grid-cells", nargs="+", type=_int("--grid-cells"), default=[49], metavar="N")
    s.add_argument(
        "--size",
        nargs=2,
        type=_finite("--size"),
        metavar=("W", "H"),
        help="size in metres of the image worlds (built-in and yaml worlds ignore it)",
    )
    s.add_argument(
        "--max-sim-time",
        type=_finite("--max-sim-time"),
        default=7200.0,
        metavar="S",
        help="simulated seconds per run before giving up (default 7200)",
    )
    s.add_argument(
        "--workers",
        type=_int("--workers"),
        default=2,
        metavar="N",
        help="worker processes of the local Dask cluster, one thread each (default 2)",
    )
    s.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="use an existing Dask scheduler (e.g. tcp://host:8786) instead",
    )
    s.add_argument("--out", default="sweep", metavar="DIR", help="output folder (default ./sweep)")
    s.add_argument(
        "--skip-failed", action="store_true", help="on a rerun, do not try failed runs again"
    )
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _progress_bar(enabled: bool, total: float, unit: str) -> Any:
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit=unit,
        dynamic_ncols=True,
        file=sys.stderr,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} {unit} [{elapsed}<{remaining}]{postfix}",
    )


def cmd_explore(a: argparse.Namespace) -> int:
    from .config import ExplorationConfig, LaserConfig, MapConfig
    from .sim import explore
    from .world import World

    size = tuple(a.size) if a.size else None
    world = World.load(a.world, size=size, resolution=a.resolution)
    cfg = ExplorationConfig(
        map=MapConfig(cell_size=a.cell_size, grid_cells=a.grid_cells),
        laser=LaserConfig(max_range=a.laser_range, noise_sigma=a.noise, dropout=a.dropout),
        mapper=a.mapper,
        max_sim_time=a.max_sim_time,
    )
    out = Path(a.out)
    _check_out(out)
    recorder = None
    if a.record is not None:
        from .record import RunRecorder, check_record_path

        recorder = RunRecorder(check_record_path(a.record))
    bar = _progress_bar(not a.no_progress, cfg.max_sim_time, "sim s")

    def progress(info: dict[str, Any]) -> None:
        if bar is not None:
            bar.n = min(info["sim_time"], cfg.max_sim_time)
            bar.set_postfix(
                coverage=f"{info['coverage']:.3f}",
                grids=info["grids"],
                nodes=info["nodes"],
                refresh=False,
            )
            bar.refresh()

    try:
        result = explore(
            world,
            cfg,
            seed=a.seed,
            start=tuple(a.start) if a.start else None,
            progress=progress,
            record_scans=True,  # scans.npz in the run folder: `hybridmap animate` replays it
            recorder=recorder,
        )
    finally:
        if bar is not None:
            bar.close()
    if bar is not None:  # the bar stopped at its last update: say where the run really ended
        print(
            f"{PROG}: exploration ended ({result.stats['termination']}) at {result.stats['sim_time_s']:.0f} s simulated",
            file=sys.stderr,
        )
    if a.reference == "octomap":
        from .reference import attach_octomap_reference

        attach_octomap_reference(result, out)
    result.save(out)
    if recorder is not None:
        recorder.write(result)
    s = result.stats
    print(
        f"{s['world']}: {s['termination']} after {s['sim_time_s']:.0f} s simulated "
        f"({s['wall_time_s']:.1f} s wall), coverage {s['coverage']:.3f}, path {s['path_length_m']:.1f} m, "
        f"{s['collisions']} collisions, {s['grids']} grids, {s['area_nodes']} area / "
        f"{s['gateway_nodes']} gateway nodes -> {out}/"
    )
    if a.print_log:
        print(result.print_log())
    return 0


def _check_out(out: Path) -> None:
    """Fail before the (long) run, not after it: --out must be a folder we can create."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out = '{out}' is a file; accepted: a folder (created if missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(
            f"--out = '{out}' cannot be created ({e.strerror or e}); accepted: a folder path that can "
            "be created or written"
        ) from None


def cmd_map_log(a: argparse.Namespace) -> int:
    from .config import ExplorationConfig, LaserConfig, MapConfig
    from .logmap import _check_range, map_log

    # The parameters are checked before the (possibly long) log is read.
    _check_range("--max-range", a.max_range, a.cell_size, "the cell size, in metres")
    ExplorationConfig(
        map=MapConfig(cell_size=a.cell_size, grid_cells=a.grid_cells),
        laser=LaserConfig(max_range=a.max_range, noise_sigma=0.0),
    )
    out = Path(a.out)
    _check_out(out)
    result = map_log(
        a.log,
        cell_size=a.cell_size,
        grid_cells=a.grid_cells,
        max_range=a.max_range,
        progress=not a.no_progress,
        reference=a.reference,
        out=out,
    )
    result.save(out)
    s = result.stats
    print(
        f"{s['world']}: {s['scans']} scans, {s['grids']} grids, {s['area_nodes']} area / "
        f"{s['gateway_nodes']} gateway nodes -> {out}/"
    )
    return 0


def cmd_sweep(a: argparse.Namespace) -> int:
    from .sweep import run_sweep, summary_table

    out = Path(a.out)
    _check_out(out)
    sw = run_sweep(
        worlds=a.worlds, mappers=a.mappers, seeds=a.seeds, grid_cells=a.grid_cells,
        size=tuple(a.size) if a.size else None, max_sim_time=a.max_sim_time,
        workers=a.workers, scheduler=a.scheduler, out=out, progress=not a.no_progress,
        retry_failed=not a.skip_failed,
    )  # fmt: skip
    rows = sw.grid_rows
    print(summary_table(rows))
    print(
        f"{len(rows)} runs: {sw.executed} run now, {sw.skipped} already done, "
        f"{sw.failed} failed -> {sw.csv}"
    )
    for r in rows:
        if r["status"] == "failed":
            print(
                f"{PROG}: failed: {r['world']} {r['mapper']} grid {r['grid_cells']} "
                f"seed {r['seed']}: {r['error']}",
                file=sys.stderr,
            )
    return 1 if sw.failed else 0


_OS_ACCEPTED = {
    FileNotFoundError: "an existing file",
    IsADirectoryError: "a file, not a folder",
    NotADirectoryError: "a path whose parents are folders",
    PermissionError: "a path you may read and write",
}


def _os_error(e: OSError) -> str:
    """One line naming the path, the reason and what is accepted."""
    accepted = next((v for k, v in _OS_ACCEPTED.items() if isinstance(e, k)), "a usable path")
    if e.filename is not None:
        return f"'{e.filename}': {e.strerror or e}; accepted: {accepted}"
    text = str(e).strip().splitlines()
    return f"{text[0] if text else type(e).__name__}; accepted: {accepted}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
        if a.version:
            from .sim import _version

            print(f"{PROG} {_version()}")
            return 0
        if a.command is None:
            parser.print_help()
            return 0
        from . import animate
        from .rosbag import mapbag

        handler = {
            "explore": cmd_explore,
            "map-log": cmd_map_log,
            "map-bag": mapbag.run,
            "animate": animate.run,
            "sweep": cmd_sweep,
        }[a.command]
        return handler(a)
    except UsageError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        # Every user-facing error of the package is a ValueError subclass naming the value.
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        print(f"{PROG}: error: {msg}", file=sys.stderr)
        return 2
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError) as e:
        print(f"{PROG}: error: {_os_error(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
