"""``hybridmap explore ... --record run.mcap``: the run as a ROS 2 bag (MCAP) that ``ros2 bag play``
and Foxglove open.

Topics: /scan (sensor_msgs/LaserScan, every scan the map integrated), /odom (nav_msgs/Odometry)
and /tf (odom -> base_link) at each scan's pose, /tf_static (map -> odom, base_link -> laser:
both identity, the simulated laser sits at the robot's centre and odometry is perfect), /map
(nav_msgs/OccupancyGrid of the super grid, when it changed, at most once per simulated second),
/hybridmap/topology (visualization_msgs/MarkerArray: area nodes, gateway nodes, their edges, when
the graph changed) and /plan (nav_msgs/Path, each new path).

Stamps are simulated time: scan i at i * dt, exactly in nanoseconds; the map and graph taken
after scan i carry scan i's stamp. Headings are written as the quaternion that reads back as the
very float the run used (:func:`~hybridmap.rosbag.transforms.quaternion_of_yaw`), so ``map-bag``
of the recording integrates every scan at the pose the run integrated it; the ranges and beam
angles go through LaserScan's float32 fields.

The simulation calls :meth:`RunRecorder.on_map` whenever its loop hands control back (at least
once per simulated second while recording) and :meth:`RunRecorder.on_path` when it sets or
clears a path; the bag is written at the end (:meth:`RunRecorder.write`), in time order, to a
temporary file renamed into place.
"""

from __future__ import annotations

import math
import zlib
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .rosbag.transforms import quaternion_of_yaw
from .rosbag.write import BagWriter, header, message
from .topology import AREA_GATEWAY, PASSAGE

__all__ = ["MAP_PERIOD_S", "RunRecorder", "check_record_path", "occupancy_values", "stamp_ns"]

#: Simulated seconds between two /map (and /hybridmap/topology) messages at most.
MAP_PERIOD_S = 1.0
FIXED, ODOM, BASE, LASER = "map", "odom", "base_link", "laser"


def occupancy_values(logodds: np.ndarray) -> np.ndarray:
    """nav_msgs/OccupancyGrid cell values: -1 unknown (never observed), else the occupancy
    probability in percent."""
    p = 100.0 / (1.0 + np.exp(-logodds.astype(np.float64)))
    out = np.rint(p).astype(np.int8)
    out[logodds == 0] = -1
    return out


@dataclass
class _MapSnapshot:
    scan: int  # index of the last scan it holds
    cell: float
    origin: tuple[float, float]
    shape: tuple[int, int]
    data: bytes  # zlib of the int8 values (rows = y)


@dataclass
class _GraphSnapshot:
    scan: int
    areas: list[tuple[float, float]]
    gateways: list[tuple[float, float]]
    edges: list[tuple[tuple[float, float], tuple[float, float], str]]


class RunRecorder:
    """Collects the map, graph and plan snapshots of a run; writes the bag at the end."""

    period_s = MAP_PERIOD_S

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.maps: list[_MapSnapshot] = []
        self.graphs: list[_GraphSnapshot] = []
        self.plans: list[tuple[int, np.ndarray]] = []
        self._last_scan = -(10**9)
        self._dt = 0.1
        self._prev_map: np.ndarray | None = None
        self._prev_key: Any = None
        self._prev_graph: Any = None

    # ------------------------------------------------------------------ during the run

    def on_map(self, scans: int, hmap: Any, dt: float) -> None:
        """The map after ``scans`` scans; kept when it changed and a period has passed."""
        self._dt = dt
        if scans <= 0 or (scans - 1 - self._last_scan) * dt < self.period_s - 1e-9:
            return
        self._snapshot(scans - 1, hmap)

    def on_path(self, scans: int, path: np.ndarray | None) -> None:
        """A new path (k x 2 world points), or None when the robot has none."""
        xy = np.zeros((0, 2)) if path is None else np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if not len(xy) and (not self.plans or not len(self.plans[-1][1])):
            return  # still no path: nothing new to show
        self.plans.append((max(0, scans - 1), xy.copy()))

    def _snapshot(self, scan: int, hmap: Any) -> None:
        self._last_scan = scan
        arr, origin = hmap.dense()
        values = occupancy_values(np.asarray(arr))
        key = (origin, values.shape)
        if (
            self._prev_map is None
            or key != self._prev_key
            or not np.array_equal(values, self._prev_map)
        ):
            c = float(hmap.config.cell_size)
            self.maps.append(
                _MapSnapshot(
                    scan, c, (origin[0] * c, origin[1] * c), values.shape,
                    zlib.compress(values.tobytes(), 1),
                )
            )  # fmt: skip
            self._prev_map, self._prev_key = values, key
        g = getattr(hmap, "graph", None)
        if g is not None:
            snap = _graph_snapshot(scan, g)
            if (
                self._prev_graph is None
                or (snap.areas, snap.gateways, snap.edges) != self._prev_graph
            ):
                self.graphs.append(snap)
                self._prev_graph = (snap.areas, snap.gateways, snap.edges)

    # ------------------------------------------------------------------ at the end

    def _final_snapshot(self, last: int, hmap: Any, dt: float) -> None:
        """The final map and graph; a snapshot less than a period before it gives way, so the
        bag ends with the run's map and /map stays at most 1 Hz."""
        for snaps in (self.maps, self.graphs):
            while snaps and (last - snaps[-1].scan) * dt < self.period_s - 1e-9:
                snaps.pop()
        self._prev_map = self._prev_graph = None
        self._snapshot(last, hmap)

    def write(self, result: Any) -> Path:
        """Write the bag of a finished run (``result.scans`` recorded) to ``self.path``."""
        if not result.scans:
            raise ValueError("the run recorded no scans; accepted: explore(..., record_scans=True)")
        dt = float(result.config.dt)
        self._final_snapshot(len(result.scans) - 1, result.map, dt)
        with BagWriter(self.path, "mcap") as bag:
            _write_static(bag)
            events = deque(_events(self.maps, self.graphs, self.plans))
            prev = None
            for i, (pose, ranges) in enumerate(result.scans):
                ns = stamp_ns(i, dt)
                _write_pose(bag, ns, pose, prev, dt)
                _write_scan(bag, ns, ranges, result.config.laser, dt)
                prev = pose
                while events and events[0][0] == i:
                    _, kind, item = events.popleft()
                    _WRITERS[kind](bag, ns, item)
        return self.path


def check_record_path(text: str) -> Path:
    """The --record path: a .mcap file in a folder that exists or can be created."""
    path = Path(text)
    if path.suffix != ".mcap":
        raise ValueError(
            f"--record = '{text}' has the suffix {path.suffix!r}; accepted: a file name ending in "
            ".mcap (a ROS 2 bag in MCAP storage)"
        )
    if path.is_dir():
        raise ValueError(f"--record = '{text}' is a folder; accepted: a .mcap file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(
            f"--record = '{text}': its folder cannot be created ({e.strerror or e}); accepted: a "
            "path whose folder can be created"
        ) from None
    return path


def stamp_ns(i: int, dt: float) -> int:
    """The stamp of scan i: simulated time i * dt in whole nanoseconds."""
    return int(round(i * dt * 1e9))


def _graph_snapshot(scan: int, g: Any) -> _GraphSnapshot:
    pos = {n: g.position(n) for n in g.graph.nodes}
    areas = sorted(pos[n] for n in g.graph.nodes if g.is_area(n))
    gateways = sorted(pos[n] for n in g.graph.nodes if not g.is_area(n))
    edges = sorted((pos[a], pos[b], str(d.get("kind", ""))) for a, b, d in g.graph.edges(data=True))
    return _GraphSnapshot(scan, areas, gateways, edges)


def _events(maps: list[Any], graphs: list[Any], plans: list[Any]) -> list[tuple[int, str, Any]]:
    ev = [(m.scan, "map", m) for m in maps] + [(g.scan, "graph", g) for g in graphs]
    ev += [(s, "plan", xy) for s, xy in plans]
    order = {"map": 0, "graph": 1, "plan": 2}
    return sorted(ev, key=lambda e: (e[0], order[e[1]]))


def _transform(bag: BagWriter, ns: int, parent: str, child: str, pose: Any) -> Any:
    ts = bag.ts
    q = quaternion_of_yaw(float(pose[2]))
    return message(
        ts, "geometry_msgs/msg/TransformStamped", header=header(ts, ns, parent), child_frame_id=child,
        transform=message(
            ts, "geometry_msgs/msg/Transform",
            translation=message(ts, "geometry_msgs/msg/Vector3", x=float(pose[0]), y=float(pose[1])),
            rotation=message(ts, "geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3]),
        ),
    )  # fmt: skip


def _write_static(bag: BagWriter) -> None:
    tfs = [
        _transform(bag, 0, FIXED, ODOM, (0.0, 0.0, 0.0)),
        _transform(bag, 0, BASE, LASER, (0.0, 0.0, 0.0)),
    ]
    msg = message(bag.ts, "tf2_msgs/msg/TFMessage", transforms=tfs)
    bag.write("/tf_static", "tf2_msgs/msg/TFMessage", 0, msg, latched=True)


def _pose_msg(ts: Any, x: float, y: float, theta: float) -> Any:
    q = quaternion_of_yaw(theta)
    return message(
        ts, "geometry_msgs/msg/Pose",
        position=message(ts, "geometry_msgs/msg/Point", x=x, y=y, z=0.0),
        orientation=message(ts, "geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3]),
    )  # fmt: skip


def _write_pose(bag: BagWriter, ns: int, pose: Any, prev: Any, dt: float) -> None:
    ts = bag.ts
    tf = message(ts, "tf2_msgs/msg/TFMessage", transforms=[_transform(bag, ns, ODOM, BASE, pose)])
    bag.write("/tf", "tf2_msgs/msg/TFMessage", ns, tf)
    v = w = 0.0
    if prev is not None:  # velocities over the last step, in the robot frame
        v = math.hypot(pose[0] - prev[0], pose[1] - prev[1]) / dt
        w = math.remainder(pose[2] - prev[2], 2 * math.pi) / dt
    twist = message(
        ts, "geometry_msgs/msg/Twist",
        linear=message(ts, "geometry_msgs/msg/Vector3", x=v),
        angular=message(ts, "geometry_msgs/msg/Vector3", z=w),
    )  # fmt: skip
    odom = message(
        ts, "nav_msgs/msg/Odometry", header=header(ts, ns, ODOM), child_frame_id=BASE,
        pose=message(ts, "geometry_msgs/msg/PoseWithCovariance", pose=_pose_msg(ts, *map(float, pose))),
        twist=message(ts, "geometry_msgs/msg/TwistWithCovariance", twist=twist),
    )  # fmt: skip
    bag.write("/odom", "nav_msgs/msg/Odometry", ns, odom)


#: Range of a dropped beam in the bag: below range_min, i.e. invalid (the run's map dropped it).
DROPPED = 0.0
RANGE_MIN = 0.01


def _write_scan(bag: BagWriter, ns: int, ranges: np.ndarray, laser: Any, dt: float) -> None:
    fov = math.radians(laser.fov_deg)
    r = np.asarray(ranges, dtype=np.float64)
    # A no-return is exactly the cap in the simulation, +inf in ROS (REP 117).
    out = np.where(r >= laser.max_range, np.inf, np.where(np.isnan(r), DROPPED, r))
    msg = message(
        bag.ts, "sensor_msgs/msg/LaserScan", header=header(bag.ts, ns, LASER),
        angle_min=-fov / 2, angle_max=fov / 2, angle_increment=fov / (laser.beams - 1),
        scan_time=dt, range_min=RANGE_MIN, range_max=laser.max_range,
        ranges=out.astype(np.float32),
    )  # fmt: skip
    bag.write("/scan", "sensor_msgs/msg/LaserScan", ns, msg)


def _write_map(bag: BagWriter, ns: int, snap: _MapSnapshot) -> None:
    ts = bag.ts
    h, w = snap.shape
    data = np.frombuffer(zlib.decompress(snap.data), dtype=np.int8)
    info = message(
        ts, "nav_msgs/msg/MapMetaData", map_load_time=header(ts, ns, "").stamp,
        resolution=snap.cell, width=w, height=h,
        origin=_pose_msg(ts, snap.origin[0], snap.origin[1], 0.0),
    )  # fmt: skip
    msg = message(
        ts, "nav_msgs/msg/OccupancyGrid", header=header(ts, ns, FIXED), info=info, data=data
    )
    bag.write("/map", "nav_msgs/msg/OccupancyGrid", ns, msg, latched=True)


_COLOURS = {
    "area": (0.1, 0.4, 1.0, 1.0),
    "gateway": (1.0, 0.5, 0.0, 1.0),
    "area_gateway": (0.3, 0.3, 0.3, 0.8),
    "passage": (0.8, 0.1, 0.1, 0.9),
}


def _marker(
    ts: Any, ns: int, name: str, mid: int, kind: int, size: float, points: list[Any], colour: str
) -> Any:
    r, g, b, a = _COLOURS[colour]
    return message(
        ts, "visualization_msgs/msg/Marker", header=header(ts, ns, FIXED), ns=name, id=mid,
        type=kind, action=0, pose=_pose_msg(ts, 0.0, 0.0, 0.0),
        scale=message(ts, "geometry_msgs/msg/Vector3", x=size, y=size, z=size),
        color=message(ts, "std_msgs/msg/ColorRGBA", r=r, g=g, b=b, a=a),
        points=[message(ts, "geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0) for x, y in points],
    )  # fmt: skip


def _write_graph(bag: BagWriter, ns: int, snap: _GraphSnapshot) -> None:
    """Area nodes (spheres), gateway nodes (cubes), area-gateway edges and passages (lines),
    after a DELETEALL so that nodes gone from the graph vanish from the display."""
    ts = bag.ts
    sphere, cube, lines, delete_all = 7, 6, 5, 3
    clear = message(
        ts, "visualization_msgs/msg/Marker", header=header(ts, ns, FIXED), action=delete_all
    )
    markers = [clear]
    markers.append(_marker(ts, ns, "areas", 0, sphere, 0.3, snap.areas, "area"))
    markers.append(_marker(ts, ns, "gateways", 1, cube, 0.2, snap.gateways, "gateway"))
    for mid, kind in ((2, AREA_GATEWAY), (3, PASSAGE)):
        name = kind.replace("-", "_")
        pts = [p for a, b, k in snap.edges if k == kind for p in (a, b)]
        markers.append(_marker(ts, ns, f"{name}_edges", mid, lines, 0.04, pts, name))
    msg = message(ts, "visualization_msgs/msg/MarkerArray", markers=markers)
    bag.write("/hybridmap/topology", "visualization_msgs/msg/MarkerArray", ns, msg)


def _write_plan(bag: BagWriter, ns: int, xy: np.ndarray) -> None:
    ts = bag.ts
    poses = []
    for k, (x, y) in enumerate(xy.tolist()):
        nx, ny = xy[min(k + 1, len(xy) - 1)] if len(xy) > 1 else (x, y)
        heading = math.atan2(ny - y, nx - x) if (nx, ny) != (x, y) else 0.0
        poses.append(
            message(ts, "geometry_msgs/msg/PoseStamped", header=header(ts, ns, FIXED),
                    pose=_pose_msg(ts, float(x), float(y), heading))
        )  # fmt: skip
    msg = message(ts, "nav_msgs/msg/Path", header=header(ts, ns, FIXED), poses=poses)
    bag.write("/plan", "nav_msgs/msg/Path", ns, msg)


_WRITERS: dict[str, Callable[[BagWriter, int, Any], None]] = {
    "map": _write_map,
    "graph": _write_graph,
    "plan": _write_plan,
}
