"""``hybridmap map-bag``: build the hybrid map from the LaserScan messages of a ROS bag.

Each scan's sensor pose is the transform from the fixed frame to the scan's frame_id at the
scan's stamp: the chain of /tf and /tf_static links (fixed frame ``map`` if the chain reaches
it, else ``odom``), or with ``--odom-topic`` the Odometry topic's link (its header.frame_id is
the fixed frame) plus the static links below it. A scan with no transform near its stamp is
skipped and counted. Scans then go through the very mapping and topology code of ``map-log``
(:func:`hybridmap.logmap.map_scans`), each with its own beam angles.

Beams follow ROS (REP 117) and the usual mapping practice: a range in [range_min, range_max] is
a hit; NaN, +inf and ranges above range_max are no-returns (free space up to the cap); -inf and
ranges below range_min carry no information and are dropped. The cap is the smaller of
``--max-range`` and the scans' range_max. A laser mounted upside down (its z axis down in the
fixed frame) sweeps its beams the other way round: their angles are mirrored.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from ..config import RECORDED_MAX_RANGE, ExplorationConfig, LaserConfig, MapConfig
from ..logmap import REEVALUATE_EVERY, LogResult, Scan, check_parameters, map_scans, scans_result
from .read import Bag, BagError, RawScan, open_bag, read_scans, read_tree, scan_topic
from .transforms import TransformTree, planar_pose

__all__ = ["FIXED_FRAMES", "POSE_TOLERANCE_S", "add_parser", "map_bag", "run"]

#: Fixed frames looked for, best first (map: corrected by SLAM; odom: dead reckoning).
FIXED_FRAMES = ("map", "odom")
#: A scan's pose is interpolated between the two samples of each link around its stamp, both
#: no further than this from it; otherwise the scan is skipped.
POSE_TOLERANCE_S = 0.25


def _fixed_frame(tree: TransformTree, frame: str, odom_frame: str | None, looked: list[str]) -> str:
    """The fixed frame the scans are mapped in: the Odometry topic's frame, else the first of
    FIXED_FRAMES on the scan frame's chain."""
    chain = tree.ancestors(frame)
    wanted = [odom_frame] if odom_frame is not None else list(FIXED_FRAMES)
    for f in wanted:
        if f in chain:
            return f
    where = ", ".join(looked)
    names = " or ".join(f"'{f}'" for f in wanted)
    if not tree.links:
        what = f"no transforms in {where}" if where else "no /tf, /tf_static or Odometry topic"
        raise BagError(
            f"no poses: the bag has {what} (looked for {names} -> '{frame}'); accepted: a bag "
            "with /tf (and /tf_static), or --odom-topic naming a nav_msgs/Odometry topic"
        )
    raise BagError(
        f"scan frame '{frame}' is not connected to the fixed frame {names}: its chain in {where} "
        f"is {' -> '.join(chain)} (the bag's frames: {', '.join(tree.frames())}); accepted: "
        f"transforms linking {names} to '{frame}'"
    )


def _ranges(s: RawScan, cap: float) -> np.ndarray:
    r = s.ranges.astype(np.float64)
    out = np.where(np.isnan(r) | (r > s.range_max), cap, r)  # +inf is > range_max
    out = np.where(out < s.range_min, np.nan, out)  # -inf too: dropped by the window
    return np.minimum(out, cap)


def _angles(s: RawScan, mirrored: bool) -> np.ndarray:
    a = s.angle_min + np.arange(len(s.ranges), dtype=np.float64) * s.angle_increment
    return -a if mirrored else a


def _cap(scans: list[RawScan], max_range: float, cell_size: float) -> float:
    limits = [s.range_max for s in scans if math.isfinite(s.range_max) and s.range_max > 0]
    cap = min([max_range, *limits])
    if cap <= cell_size:
        raise BagError(
            f"the scans' range_max = {cap:g} m is at most the cell size ({cell_size:g} m); "
            "accepted: scans whose range_max exceeds the cell size"
        )
    return cap


def bag_scans(
    scans: list[RawScan], tree: TransformTree, fixed: str, cap: float, tolerance_s: float
) -> tuple[list[Scan], list[int], int]:
    """(scans with their poses in the fixed frame, their stamps, number skipped)."""
    tol = int(round(tolerance_s * 1e9))
    out: list[Scan] = []
    stamps: list[int] = []
    skipped = 0
    for s in scans:
        if not len(s.ranges):
            skipped += 1
            continue
        tf = tree.lookup(fixed, s.frame_id, s.stamp, tol)
        if tf is None:
            skipped += 1
            continue
        pose, mirrored = planar_pose(tf)
        out.append((pose, _ranges(s, cap), _angles(s, mirrored)))
        stamps.append(s.stamp)
    return out, stamps, skipped


def _laser_config(scans: list[RawScan], cap: float) -> LaserConfig:
    """The laser of the most common scan shape (beam count, angular step)."""
    shape = Counter((len(s.ranges), abs(s.angle_increment)) for s in scans).most_common(1)[0][0]
    beams, step = max(2, shape[0]), shape[1]
    fov = min(360.0, max(1e-6, math.degrees(step * (beams - 1))))
    return LaserConfig(beams=beams, fov_deg=fov, max_range=cap, noise_sigma=0.0)


def _read(bag: Bag, topic: str | None, odom: str | None) -> tuple[str, list[RawScan], Any]:
    name = scan_topic(bag, topic)
    raw = read_scans(bag, name)
    if not raw:
        raise BagError(f"topic {name!r} of bag '{bag.path}' holds no messages; accepted: a bag "
                       "with LaserScan messages")  # fmt: skip
    tree, looked, odom_frame = read_tree(bag, odom)
    if odom is not None and odom_frame is None:
        raise BagError(f"no poses: --odom-topic = {odom!r} holds no messages in bag '{bag.path}'; "
                       "accepted: an Odometry topic with messages")  # fmt: skip
    return name, raw, (tree, looked, odom_frame)


def map_bag(
    path: str | os.PathLike[str],
    scan_topic: str | None = None,
    odom_topic: str | None = None,
    cell_size: float = 0.07,
    grid_cells: int = 49,
    max_range: float = 8.0,
    progress: bool = True,
    reference: str | None = None,
    out: str | os.PathLike[str] | None = None,
    *,
    tolerance_s: float = POSE_TOLERANCE_S,
    reevaluate_every: int = REEVALUATE_EVERY,
) -> LogResult:
    """Build the hybrid map (super grid + topological graph) from a bag's laser scans.

    Args:
        path: ROS 1 .bag, ROS 2 .mcap / .db3, or a ROS 2 bag folder.
        scan_topic: sensor_msgs/LaserScan topic (default: the bag's only one).
        odom_topic: nav_msgs/Odometry topic for the poses (default: /tf).
        cell_size, grid_cells, max_range, progress, reference, out, reevaluate_every: as for
            :func:`hybridmap.logmap.map_log`.
        tolerance_s: the largest distance in time between a scan and the transform samples its
            pose is interpolated from.

    Returns:
        A LogResult, as map_log's (``stats['skipped_scans']``: scans with no pose).

    Raises:
        BagError (a ValueError): missing, unsupported or damaged bag, missing topic, no poses,
        scan frame not linked to the fixed frame. ConfigError: a bad parameter.
    """
    wall0 = time.perf_counter()
    max_range = check_parameters(cell_size, max_range, reference, reevaluate_every)
    cfg = ExplorationConfig(map=MapConfig(cell_size=cell_size, grid_cells=grid_cells))
    a = time.perf_counter()
    bag = open_bag(path)
    try:
        topic, raw, (tree, looked, odom_frame) = _read(bag, scan_topic, odom_topic)
    finally:
        bag.close()
    t_read = time.perf_counter() - a
    frame = raw[0].frame_id
    fixed = _fixed_frame(tree, frame, odom_frame, looked)
    cap = _cap(raw, max_range, cell_size)
    scans, stamps, skipped = bag_scans(raw, tree, fixed, cap, tolerance_s)
    if fixed == "map" and skipped > len(raw) // 2 and "odom" in tree.ancestors(frame):
        # map -> odom published too rarely to cover the scans (a localiser's correction at a
        # low rate): the odometry frame maps more of them.
        alt = bag_scans(raw, tree, "odom", cap, tolerance_s)
        if alt[2] < skipped:
            fixed, (scans, stamps, skipped) = "odom", alt
    if not scans:
        raise BagError(
            f"bag '{path}' has no poses for its {len(raw)} scans: no transform {fixed} -> "
            f"'{frame}' in {', '.join(looked)} within {tolerance_s:g} s of a scan stamp; "
            "accepted: a bag whose transforms cover the scans' stamps"
        )
    cfg = cfg.replace(laser=_laser_config(raw, cap))
    run = map_scans(cfg, scans, len(scans), progress=progress, desc="map-bag",
                    reevaluate_every=reevaluate_every)  # fmt: skip
    params = {
        "path": str(path), "scan_topic": topic, "pose_source": odom_topic or "tf",
        "fixed_frame": fixed, "scan_frame": frame, "max_range": max_range, "range_cap": cap,
        "tolerance_s": tolerance_s, "reevaluate_every": reevaluate_every, "drop_invalid": True,
    }  # fmt: skip
    extra = {"skipped_scans": skipped, "scans_in_bag": len(raw)}
    return scans_result(
        run, cfg, name=Path(path).name, stamps=np.asarray(stamps, dtype=np.float64) * 1e-9,
        source=("bag", params), timings={"read": t_read}, wall0=wall0, extra=extra,
        reference=reference, out=out,
    )  # fmt: skip


def add_parser(sub: Any) -> None:
    """Register ``map-bag`` on the CLI's subparsers."""
    from ..cli_common import add_output_arguments, add_reference_argument
    from ..flags import finite_float, integer

    m = sub.add_parser(
        "map-bag",
        help="build the hybrid map from the laser scans of a ROS bag (ROS 1, MCAP, sqlite3)",
        description="Map the sensor_msgs/LaserScan messages of BAG (a ROS 1 .bag, a ROS 2 .mcap "
        "or .db3 file, or a ROS 2 bag folder) at the poses of /tf (fixed frame map or odom -> "
        "the scan's frame) or of an Odometry topic. Writes the outputs of map-log.",
    )
    m.add_argument("bag", metavar="BAG", help="ROS 1 .bag, ROS 2 .mcap / .db3 or bag folder")
    m.add_argument("--scan-topic", default=None, metavar="T",
                   help="LaserScan topic (default: the bag's only one)")  # fmt: skip
    m.add_argument("--odom-topic", default=None, metavar="T",
                   help="take the poses from this nav_msgs/Odometry topic (default: /tf)")  # fmt: skip
    m.add_argument("--cell-size", type=finite_float("--cell-size"),
                   default=MapConfig.cell_size, metavar="M")  # fmt: skip
    m.add_argument("--grid-cells", type=integer("--grid-cells"),
                   default=MapConfig.grid_cells, metavar="N")  # fmt: skip
    m.add_argument("--laser-range", "--max-range", dest="max_range",
                   type=finite_float("--laser-range"), default=RECORDED_MAX_RANGE, metavar="M",
                   help="range cap in metres (default 8; the scans' range_max if smaller)")  # fmt: skip
    add_reference_argument(m)
    add_output_arguments(m)
    m.set_defaults(handler=run)


def run(a: argparse.Namespace) -> int:
    """The ``map-bag`` command."""
    from ..cli_common import check_out_dir

    check_parameters(a.cell_size, a.max_range, a.reference, REEVALUATE_EVERY)
    MapConfig(cell_size=a.cell_size, grid_cells=a.grid_cells)
    out = Path(a.out)
    check_out_dir(out)
    result = map_bag(
        a.bag, scan_topic=a.scan_topic, odom_topic=a.odom_topic, cell_size=a.cell_size,
        grid_cells=a.grid_cells, max_range=a.max_range, progress=not a.no_progress,
        reference=a.reference, out=out,
    )  # fmt: skip
    result.save(out)
    s = result.stats
    print(
        f"{s['world']}: {s['scans']} scans mapped ({s['skipped_scans']} without a pose "
        f"skipped), {s['grids']} grids, {s['area_nodes']} area / {s['gateway_nodes']} gateway "
        f"nodes -> {out}/"
    )
    return 0
