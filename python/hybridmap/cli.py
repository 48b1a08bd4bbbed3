"""The ``hybridmap`` command line (DESIGN §5).

hybridmap explore [WORLD] [options]      explore a world with a simulated robot
hybridmap map-log LOG --out DIR          build the hybrid map along a CARMEN laser log
hybridmap map-bag BAG --out DIR          build the hybrid map from a ROS bag's laser scans
hybridmap animate RUN_DIR --out run.mp4  a video of a run (map, trajectory, graph)
hybridmap sweep ...                      run an experiment grid on Dask

The options that set a config field are generated from the config dataclasses
(:mod:`hybridmap.flags`); the others (world, seed, output) are written here. Each subcommand
registers its parser with ``add_*_parser(sub)`` and its handler with ``set_defaults(handler=...)``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from . import animate
from ._version import package_version
from .cli_common import (
    PROG,
    RECORDED_FIELDS,
    Parser,
    UsageError,
    add_output_arguments,
    add_reference_argument,
    add_world_arguments,
    check_out_dir,
    progress_bar,
    recorded_base_config,
)
from .config import MAPPERS, ExplorationConfig, check_above
from .exploration.explorer import MAYBE_PASSABLE
from .flags import add_config_arguments, config_from_args, finite_float, flag_used, integer
from .rosbag import mapbag

__all__ = ["PROG", "UsageError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    p = Parser(
        prog=PROG, description="Hybrid metric-topological mapping and exploration for 2D robots."
    )
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    add_explore_parser(sub)
    add_map_log_parser(sub)
    mapbag.add_parser(sub)
    animate.add_parser(sub)
    add_sweep_parser(sub)
    return p


def add_explore_parser(sub: Any) -> None:
    e = sub.add_parser(
        "explore",
        help="explore a world with a simulated robot and write the maps",
        description="Explore WORLD (a built-in name, an image or a map_server .yaml; default: "
        "office). Every config field is an option; see the groups below.",
    )
    add_world_arguments(e)
    e.add_argument(
        "--seed", type=integer("--seed"), default=0, metavar="S", help="random seed (default 0)"
    )
    add_reference_argument(e)
    add_output_arguments(e)
    e.add_argument(
        "--print-log", action="store_true", help="print the state-machine log at the end"
    )
    e.add_argument(
        "--record", default=None, metavar="RUN.mcap",
        help="also write the run as a ROS 2 bag (MCAP): /scan /odom /tf /map /plan ...",
    )  # fmt: skip
    add_config_arguments(e)
    e.set_defaults(handler=cmd_explore)


def add_map_log_parser(sub: Any) -> None:
    m = sub.add_parser("map-log", help="build the hybrid map along a recorded CARMEN laser log")
    m.add_argument("log", metavar="LOG", help="CARMEN log (FLASER lines), plain or gzip")
    add_output_arguments(m)
    add_reference_argument(m)
    add_config_arguments(m, recorded_base_config(), only=RECORDED_FIELDS)
    m.set_defaults(handler=cmd_map_log)


def add_sweep_parser(sub: Any) -> None:
    defaults = ExplorationConfig()
    s = sub.add_parser(
        "sweep",
        help="run worlds x mappers x parameters x seeds on Dask, one CSV row per run",
        description="Run every world x mapper x grid size x seed on Dask (a LocalCluster of "
        "--workers processes, or the cluster of --scheduler ADDRESS) and write DIR/results.csv "
        "(one row per run, rewritten after each run) and plots. A rerun with the same --out "
        "skips the runs already done; failed runs are rows with status 'failed', tried again.",
    )
    s.add_argument(
        "--worlds", nargs="+", default=["office"], metavar="WORLD",
        help="built-in names, images (.png/.pgm, with --size) or map_server .yaml "
        "files (default: office)",
    )  # fmt: skip
    s.add_argument("--mappers", nargs="+", default=list(MAPPERS), choices=MAPPERS)
    s.add_argument("--seeds", nargs="+", type=integer("--seeds"), default=[0], metavar="S")
    s.add_argument(
        "--grid-cells", nargs="+", type=integer("--grid-cells"),
        default=[defaults.map.grid_cells], metavar="N",
    )  # fmt: skip
    s.add_argument(
        "--size", nargs=2, type=finite_float("--size"), metavar=("W", "H"),
        help="size in metres of the image worlds (built-in and yaml worlds ignore it)",
    )  # fmt: skip
    s.add_argument(
        "--max-sim-time", type=finite_float("--max-sim-time"), default=defaults.max_sim_time,
        metavar="S", help="simulated seconds per run before giving up (default %(default)s)",
    )  # fmt: skip
    s.add_argument(
        "--workers", type=integer("--workers"), default=2, metavar="N",
        help="worker processes of the local Dask cluster, one thread each (default 2)",
    )  # fmt: skip
    s.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="use an existing Dask scheduler (e.g. tcp://host:8786) instead",
    )  # fmt: skip
    add_output_arguments(s, default_out="sweep")
    s.add_argument(
        "--skip-failed", action="store_true", help="on a rerun, do not try failed runs again"
    )
    s.set_defaults(handler=cmd_sweep)


def cmd_explore(a: argparse.Namespace) -> int:
    from .sim import explore
    from .world import World

    size = tuple(a.size) if a.size else None
    world = World.load(a.world, size=size, resolution=a.resolution)
    cfg: ExplorationConfig = config_from_args(a)
    out = Path(a.out)
    check_out_dir(out)
    recorder = None
    if a.record is not None:
        from .record import RunRecorder, check_record_path

        recorder = RunRecorder(check_record_path(a.record))
    bar = progress_bar(not a.no_progress, cfg.max_sim_time, "sim s")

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
            # No bar (--no-progress, or not a terminal): no coverage computed for one.
            progress=progress if bar is not None else None,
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
        f"{s['world']}: {s['termination']}{_abandoned_note(s)} after {s['sim_time_s']:.0f} s simulated "
        f"({s['wall_time_s']:.1f} s wall), coverage {s['coverage']:.3f}, path {s['path_length_m']:.1f} m, "
        f"{s['collisions']} collisions, {s['grids']} grids, {s['area_nodes']} area / "
        f"{s['gateway_nodes']} gateway nodes -> {out}/"
    )
    if a.print_log:
        print(result.print_log())
    return 0


def _abandoned_note(s: dict[str, Any]) -> str:
    """ " (3 frontiers abandoned, 1 unreachable through a passage the map may draw too narrow)"
    for a run that left frontiers it should have explored, else ""."""
    n = len(s.get("abandoned_frontiers", []))
    k = sum(f["reason"] == MAYBE_PASSABLE for f in s.get("unreachable_frontiers", []))
    parts = [f"{n} reachable frontier{'s' if n != 1 else ''} abandoned"] if n else []
    if k:
        parts.append(f"{k} unreachable through a passage the map may draw too narrow")
    return f" ({', '.join(parts)})" if parts else ""


def cmd_map_log(a: argparse.Namespace) -> int:
    from .logmap import map_log

    # The parameters are checked before the (possibly long) log is read; the range error names
    # the flag as typed (--laser-range, or its alias --max-range).
    check_above(
        flag_used(a, "laser.max_range"), getattr(a, "laser.max_range"),
        getattr(a, "map.cell_size"), "the cell size, in metres",
    )  # fmt: skip
    cfg = config_from_args(a, recorded_base_config())
    out = Path(a.out)
    check_out_dir(out)
    result = map_log(
        a.log,
        cell_size=cfg.map.cell_size,
        grid_cells=cfg.map.grid_cells,
        max_range=cfg.laser.max_range,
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
    check_out_dir(out)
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
            print(f"{PROG} {package_version()}")
            return 0
        if a.command is None:
            parser.print_help()
            return 0
        return int(a.handler(a))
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
