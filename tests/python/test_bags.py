"""``hybridmap map-bag``: the hybrid map from ROS bags the tests write with ``rosbags`` (issue 13).

The scans come from the simulated laser along a short exploration of the built-in office, so the
true sensor poses are known; the bags carry them as /tf (or Odometry) of base_link plus a static
base_link -> laser link, as a robot would.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hybridmap import _core
from hybridmap.cli import main
from hybridmap.config import ExplorationConfig
from hybridmap.logmap import map_log
from hybridmap.logs import read_carmen
from hybridmap.mapping import HybridMap
from hybridmap.rosbag.mapbag import map_bag
from hybridmap.rosbag.transforms import (
    Transform,
    TransformTree,
    quaternion_of_yaw,
    yaw_of_quaternion,
)
from hybridmap.rosbag.write import header, message, typestore
from hybridmap.sim import explore
from hybridmap.world import World

CFG = ExplorationConfig(max_sim_time=40.0)
N = CFG.laser.beams
FOV = math.radians(CFG.laser.fov_deg)
MAX_RANGE = CFG.laser.max_range
#: The bag's beam angles, as map-bag reads them: float32 fields, summed in float64.
BAG_ANGLES = np.float64(np.float32(-FOV / 2)) + np.arange(N) * np.float64(np.float32(FOV / (N - 1)))
OFFSET = 0.2  # m: the laser ahead of base_link


@pytest.fixture(scope="module")
def office() -> World:
    return World.builtin("office")


@pytest.fixture(scope="module")
def trajectory(office: World) -> np.ndarray:
    """Base poses along a short exploration, one per scan (10 Hz)."""
    run = explore(office, CFG, record_scans=True)
    assert run.scans is not None
    return np.array([p for p, _ in run.scans], dtype=np.float64)


def laser_pose(base: np.ndarray, offset: float) -> tuple[float, float, float]:
    x, y, th = (float(v) for v in base)
    return (x + offset * math.cos(th), y + offset * math.sin(th), th)


def simulate(world: World, poses: list[tuple[float, float, float]]) -> list[np.ndarray]:
    laser = _core.LaserSimulator(N, FOV, MAX_RANGE, 0.0, 0.0, 0)
    return [np.asarray(laser.scan(world.raster, p), dtype=np.float64) for p in poses]


def as_bag_ranges(ranges: np.ndarray) -> np.ndarray:
    """A no-return (exactly the cap) as +inf (REP 117), hits as float32."""
    return np.where(ranges >= MAX_RANGE, np.inf, ranges).astype(np.float32)


def replay(
    poses: list[tuple[float, float, float]],
    scans: list[np.ndarray],
    angles: np.ndarray = BAG_ANGLES,
) -> HybridMap:
    """The map of the scans as the bag stores them, integrated at the given sensor poses."""
    m = HybridMap(CFG.map, CFG.laser)
    for pose, r in zip(poses, scans):
        rr = np.minimum(as_bag_ranges(r).astype(np.float64), MAX_RANGE)
        m.integrate(rr, pose, angles=angles, drop_invalid=True)
    return m


# --------------------------------------------------------------------------- writing test bags


def _tf(
    ts: Any, ns: int, parent: str, child: str, t: tuple[float, ...], q: tuple[float, ...]
) -> Any:
    v = message(ts, "geometry_msgs/msg/Vector3", x=t[0], y=t[1], z=t[2])
    r = message(ts, "geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3])
    return message(
        ts, "geometry_msgs/msg/TransformStamped", header=header(ts, ns, parent),
        child_frame_id=child, transform=message(ts, "geometry_msgs/msg/Transform", translation=v, rotation=r),
    )  # fmt: skip


def _odometry(ts: Any, ns: int, pose: np.ndarray) -> Any:
    q = quaternion_of_yaw(float(pose[2]))
    p = message(
        ts, "geometry_msgs/msg/Pose",
        position=message(ts, "geometry_msgs/msg/Point", x=float(pose[0]), y=float(pose[1]), z=0.0),
        orientation=message(ts, "geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3]),
    )  # fmt: skip
    return message(
        ts, "nav_msgs/msg/Odometry", header=header(ts, ns, "odom"), child_frame_id="base_link",
        pose=message(ts, "geometry_msgs/msg/PoseWithCovariance", pose=p),
    )  # fmt: skip


def _scan(ts: Any, ns: int, frame: str, ranges: np.ndarray, flip: bool = False) -> Any:
    """A LaserScan; ``flip`` writes it as a laser sweeping clockwise (negative increment)."""
    amin, inc = (FOV / 2, -FOV / (N - 1)) if flip else (-FOV / 2, FOV / (N - 1))
    r = np.ascontiguousarray(as_bag_ranges(ranges)[::-1] if flip else as_bag_ranges(ranges))
    return message(
        ts, "sensor_msgs/msg/LaserScan", header=header(ts, ns, frame), angle_min=amin,
        angle_max=-amin, angle_increment=inc, range_min=0.02, range_max=MAX_RANGE, ranges=r,
    )  # fmt: skip


class _Out:
    """A bag being written with rosbags: ROS 1 for a .bag path, else ROS 2 (MCAP; sqlite3 for
    .db3)."""

    def __init__(self, path: Path, sqlite: bool = False) -> None:
        from rosbags.rosbag1 import Writer as Writer1
        from rosbags.rosbag2 import StoragePlugin
        from rosbags.rosbag2 import Writer as Writer2

        self.ros1 = path.suffix == ".bag"
        self.ts = typestore(self.ros1)
        plugin = StoragePlugin.SQLITE3 if sqlite or path.suffix == ".db3" else StoragePlugin.MCAP
        self.w: Any = (
            Writer1(path) if self.ros1 else Writer2(path, version=9, storage_plugin=plugin)
        )
        self.conns: dict[str, Any] = {}
        self.w.open()

    def put(self, topic: str, msgtype: str, ns: int, msg: Any) -> None:
        if topic not in self.conns:
            self.conns[topic] = self.w.add_connection(topic, msgtype, typestore=self.ts)
        ts = self.ts
        data = ts.serialize_ros1(msg, msgtype) if self.ros1 else ts.serialize_cdr(msg, msgtype)
        self.w.write(self.conns[topic], ns, data)


def write_bag(
    path: Path,
    base: np.ndarray,
    scans: list[np.ndarray],
    *,
    link: tuple[tuple[float, float, float], tuple[float, ...]] = (
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, 1.0),
    ),
    pose_topic: str = "/tf",
    scan_frame: str = "laser",
    static: bool = True,
    flip: bool = False,
    skip_tf: range = range(0),
    tf_delay_ns: int = 0,
    link_on_tf: bool = False,
    map_odom_every: int = 0,
) -> Path:
    """A bag of /scan, base_link poses on /tf or /odom, and the static base_link -> laser link.
    The storage follows the suffix: .bag (ROS 1), .mcap, .db3, or a folder (ROS 2, MCAP)."""
    ros1 = path.suffix == ".bag"
    inner = path if ros1 or not path.suffix else path.with_suffix("")
    out = _Out(inner, sqlite=path.suffix == ".db3")
    ts, put = out.ts, out.put
    tfm = "tf2_msgs/msg/TFMessage"
    if static and not link_on_tf:
        put(
            "/tf_static",
            tfm,
            0,
            message(ts, tfm, transforms=[_tf(ts, 0, "base_link", "laser", *link)]),
        )
    for i, (pose, r) in enumerate(zip(base, scans)):
        ns = 10**9 + i * 10**8
        if i not in skip_tf:
            ns += tf_delay_ns
            if pose_topic == "/tf":
                q = quaternion_of_yaw(float(pose[2]))
                t = (float(pose[0]), float(pose[1]), 0.0)
                tfs = [_tf(ts, ns, "odom", "base_link", t, q)]
                if link_on_tf:  # as ROS 1's static_transform_publisher does, every 100 ms
                    tfs.append(_tf(ts, ns, "base_link", "laser", *link))
                if map_odom_every and i % map_odom_every == 0:  # a localiser's slow correction
                    drift = (1e-3 * i, 0.0, 0.0)
                    tfs.append(_tf(ts, ns, "map", "odom", drift, (0.0, 0.0, 0.0, 1.0)))
                put("/tf", tfm, ns, message(ts, tfm, transforms=tfs))
            elif pose_topic:
                put(pose_topic, "nav_msgs/msg/Odometry", ns, _odometry(ts, ns, pose))
            ns -= tf_delay_ns
        put("/scan", "sensor_msgs/msg/LaserScan", ns, _scan(ts, ns, scan_frame, r, flip))
    out.w.close()
    if not ros1 and path.suffix:  # a single storage file, as `ros2 bag record` users share them
        (inner / next(p.name for p in inner.iterdir() if p.suffix == path.suffix)).rename(path)
    return path


def states_agreement(a: Any, b: Any) -> float:
    """Share of the cells either map observed that both classify alike."""
    sa, oa = a.states()
    sb, ob = b.states()
    x0, y0 = min(oa[0], ob[0]), min(oa[1], ob[1])
    x1 = max(oa[0] + sa.shape[1], ob[0] + sb.shape[1])
    y1 = max(oa[1] + sa.shape[0], ob[1] + sb.shape[0])
    A = np.zeros((y1 - y0, x1 - x0), np.uint8)
    B = np.zeros_like(A)
    A[oa[1] - y0 : oa[1] - y0 + sa.shape[0], oa[0] - x0 : oa[0] - x0 + sa.shape[1]] = sa
    B[ob[1] - y0 : ob[1] - y0 + sb.shape[0], ob[0] - x0 : ob[0] - x0 + sb.shape[1]] = sb
    seen = (A > 0) | (B > 0)
    return float((A[seen] == B[seen]).mean())


def same_grids(a: Any, b: Any) -> bool:
    if sorted(a.supergrid.keys()) != sorted(b.supergrid.keys()):
        return False
    return all(np.array_equal(a.grid_array(k), b.grid_array(k)) for k in a.supergrid.keys())


@pytest.fixture(scope="module")
def centred(office: World, trajectory: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """Scans of a laser at base_link."""
    poses = [laser_pose(p, 0.0) for p in trajectory]
    return trajectory, simulate(office, poses)


# --------------------------------------------------------------------------- transforms


def test_a_heading_written_as_a_quaternion_reads_back_bit_for_bit() -> None:
    rng = np.random.default_rng(1)
    thetas = [*rng.uniform(-math.pi, math.pi, 5000).tolist(), 0.0, math.pi, -math.pi / 2, 1e-12]
    assert all(yaw_of_quaternion(quaternion_of_yaw(t)) == t for t in thetas)


def test_lookup_interpolates_between_samples_and_refuses_far_stamps() -> None:
    tree = TransformTree()
    tree.add("odom", "base_link", 0, Transform((0.0, 0.0, 0.0), quaternion_of_yaw(0.0)), False)
    tree.add("odom", "base_link", 10**8, Transform((1.0, 0.0, 0.0), quaternion_of_yaw(1.0)), False)
    mid = tree.lookup("odom", "base_link", 5 * 10**7, 10**8)
    assert mid is not None
    assert mid.t[0] == pytest.approx(0.5) and yaw_of_quaternion(mid.q) == pytest.approx(0.5)
    assert tree.lookup("odom", "base_link", 5 * 10**7, 10**7) is None  # samples too far
    assert tree.lookup("odom", "base_link", 2 * 10**8, 10**9) is None  # no extrapolation
    assert tree.lookup("odom", "camera", 0, 10**9) is None  # not linked to odom


@pytest.mark.parametrize("name", ["w.bag", "w.mcap", "w.db3", "w_folder"])
def test_bag_writer_output_reads_back_in_each_format(tmp_path: Path, name: str) -> None:
    from hybridmap.rosbag.read import open_bag
    from hybridmap.rosbag.write import BagWriter

    path = tmp_path / name
    with BagWriter(path) as bag:
        for i in range(5):
            msg = _scan(bag.ts, i * 10**8, "laser", np.full(N, 1.0 + 0.5 * i))
            bag.write("/scan", "sensor_msgs/msg/LaserScan", i * 10**8, msg, latched=i == 0)
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # nothing but the bag
    reader = open_bag(path)
    try:
        got = [(t, float(m.ranges[0])) for _, _, t, m in reader.messages(["/scan"])]
    finally:
        reader.close()
    assert got == [(i * 10**8, 1.0 + 0.5 * i) for i in range(5)]


# --------------------------------------------------------------------------- storage formats


@pytest.mark.parametrize("name", ["run.bag", "run.mcap", "run.db3", "run_folder"])
def test_each_storage_format_gives_the_map_of_the_scans_at_their_poses(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]], name: str
) -> None:
    base, scans = centred
    bag = write_bag(tmp_path / name, base, scans)
    res = map_bag(bag, progress=False)
    want = replay([laser_pose(p, 0.0) for p in base], scans)
    assert res.stats["scans"] == len(scans) and res.stats["skipped_scans"] == 0
    assert same_grids(res.map, want)  # bit for bit: poses and stamps come back exactly


# --------------------------------------------------------------------------- the tf chain


@pytest.fixture(scope="module")
def offset_scans(office: World, trajectory: np.ndarray) -> list[np.ndarray]:
    return simulate(office, [laser_pose(p, OFFSET) for p in trajectory])


def test_laser_ahead_of_base_link_is_mapped_at_its_own_pose(
    tmp_path: Path, trajectory: np.ndarray, offset_scans: list[np.ndarray]
) -> None:
    link = ((OFFSET, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    res = map_bag(
        write_bag(tmp_path / "o.mcap", trajectory, offset_scans, link=link), progress=False
    )
    true = replay([laser_pose(p, OFFSET) for p in trajectory], offset_scans)
    at_base = replay([laser_pose(p, 0.0) for p in trajectory], offset_scans)
    assert states_agreement(res.map, true) >= 0.999
    assert states_agreement(res.map, at_base) < 0.97  # the link matters: ignoring it is wrong


def test_upside_down_laser_mirrors_its_beams(
    tmp_path: Path, trajectory: np.ndarray, offset_scans: list[np.ndarray]
) -> None:
    # Rolled by pi about its x axis: the laser's beams sweep clockwise seen from above, so the
    # bag holds the counter-clockwise scan in reverse beam order.
    link = ((OFFSET, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    reversed_scans = [r[::-1].copy() for r in offset_scans]
    bag = write_bag(tmp_path / "u.mcap", trajectory, reversed_scans, link=link)
    res = map_bag(bag, progress=False)
    # At the true laser poses, beam i of the bag at -(angle_min + i * increment): the same scan,
    # up to the float32 rounding of the angles, which moves a grazing beam's cells.
    true = replay([laser_pose(p, OFFSET) for p in trajectory], reversed_scans, -BAG_ANGLES)
    assert states_agreement(res.map, true) >= 0.999
    ccw = replay([laser_pose(p, OFFSET) for p in trajectory], offset_scans)
    assert states_agreement(res.map, ccw) >= 0.98
    level = ((OFFSET, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))  # the same bag, the roll forgotten
    wrong = map_bag(
        write_bag(tmp_path / "w.mcap", trajectory, reversed_scans, link=level), progress=False
    )
    assert states_agreement(wrong.map, true) < 0.97


def test_negative_angle_increment_places_each_beam_at_its_angle(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]]
) -> None:
    base, scans = centred
    cw = map_bag(write_bag(tmp_path / "b.mcap", base, scans, flip=True), progress=False)
    angles = np.float64(np.float32(FOV / 2)) + np.arange(N) * np.float64(np.float32(-FOV / (N - 1)))
    want = replay([laser_pose(p, 0.0) for p in base], [r[::-1].copy() for r in scans], angles)
    assert same_grids(cw.map, want)


def test_odometry_topic_gives_the_poses_of_tf(
    tmp_path: Path, trajectory: np.ndarray, offset_scans: list[np.ndarray]
) -> None:
    link = ((OFFSET, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    via_tf = map_bag(
        write_bag(tmp_path / "t.mcap", trajectory, offset_scans, link=link), progress=False
    )
    bag = write_bag(tmp_path / "d.mcap", trajectory, offset_scans, link=link, pose_topic="/odom")
    via_odom = map_bag(bag, odom_topic="/odom", progress=False)
    assert via_odom.stats["parameters"]["bag"]["pose_source"] == "/odom"
    assert same_grids(via_odom.map, via_tf.map)


def test_laser_link_repeated_on_tf_is_a_static_link(
    tmp_path: Path, trajectory: np.ndarray, offset_scans: list[np.ndarray]
) -> None:
    link = ((OFFSET, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    static = map_bag(
        write_bag(tmp_path / "s.bag", trajectory, offset_scans, link=link), progress=False
    )
    bag = write_bag(tmp_path / "d.bag", trajectory, offset_scans, link=link, link_on_tf=True)
    on_tf = map_bag(bag, progress=False)
    assert on_tf.stats["skipped_scans"] == 0 and same_grids(on_tf.map, static.map)


def test_map_frame_preferred_and_odom_when_map_is_too_sparse(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]]
) -> None:
    base, scans = centred
    dense = map_bag(write_bag(tmp_path / "m.mcap", base, scans, map_odom_every=1), progress=False)
    assert dense.stats["parameters"]["bag"]["fixed_frame"] == "map"
    assert dense.stats["skipped_scans"] == 0
    sparse = map_bag(write_bag(tmp_path / "s.mcap", base, scans, map_odom_every=50), progress=False)
    assert sparse.stats["parameters"]["bag"]["fixed_frame"] == "odom"
    odom = map_bag(write_bag(tmp_path / "o.mcap", base, scans), progress=False)
    assert sparse.stats["skipped_scans"] == 0 and same_grids(sparse.map, odom.map)


def test_scans_without_a_pose_nearby_are_skipped_and_counted(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]]
) -> None:
    base, scans = centred
    gap = range(100, 130)  # 3 s without /tf: each of these scans is > 0.25 s from a sample after it
    res = map_bag(write_bag(tmp_path / "g.mcap", base, scans, skip_tf=gap), progress=False)
    assert res.stats["skipped_scans"] == len(gap)
    assert res.stats["scans"] == len(scans) - res.stats["skipped_scans"]


def test_ranges_outside_the_limits_follow_rep_117(tmp_path: Path) -> None:
    # One pose, one scan: NaN and +inf and beyond range_max clear to the cap, below range_min
    # and -inf are dropped.
    base = np.array([[0.0, 0.0, 0.0]])
    r = np.full(N, 2.0)
    r[0:10], r[10:20], r[20:30], r[30:40], r[40:50] = np.nan, np.inf, 9.0, 0.01, -np.inf
    path = write_bag(tmp_path / "r.mcap", base, [r])
    res = map_bag(path, progress=False)
    assert res.stats["no_return_beams"] == 30
    assert res.stats["beams_used"] == N - 20


# --------------------------------------------------------------------------- bad input


def _fails(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.fixture
def good_bag(tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]]) -> Path:
    base, scans = centred
    return write_bag(tmp_path / "good.mcap", base[:50], scans[:50])


def test_missing_scan_topic_lists_the_bag_topics(
    good_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails(
        ["map-bag", str(good_bag), "--scan-topic", "/base_scan", "--out", str(tmp_path / "o")],
        capsys,
    )
    assert (
        "'/base_scan'" in err and "/scan (sensor_msgs/msg/LaserScan)" in err and "/tf_static" in err
    )


def test_bag_without_laserscan_topics_lists_its_topics(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = typestore(False)
    with Writer(tmp_path / "b", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
        w.write(c, 1, ts.serialize_cdr(_odometry(ts, 1, centred[0][0]), "nav_msgs/msg/Odometry"))
    err = _fails(["map-bag", str(tmp_path / "b"), "--out", str(tmp_path / "o")], capsys)
    assert "no sensor_msgs/LaserScan topics" in err and "/odom (nav_msgs/msg/Odometry)" in err


def test_missing_odometry_topic_lists_the_bag_topics(
    good_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails(
        ["map-bag", str(good_bag), "--odom-topic", "/odom", "--out", str(tmp_path / "o")], capsys
    )
    assert "'/odom'" in err and "/tf (tf2_msgs/msg/TFMessage)" in err


def test_bag_without_poses_says_what_it_looked_for(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    base, scans = centred
    bag = write_bag(tmp_path / "n.mcap", base[:20], scans[:20], pose_topic="", static=False)
    err = _fails(["map-bag", str(bag), "--out", str(tmp_path / "o")], capsys)
    assert "no poses" in err and "'map' or 'odom' -> 'laser'" in err


def test_tf_not_covering_the_scan_stamps_is_no_poses(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    base, scans = centred
    bag = write_bag(tmp_path / "n.mcap", base[:20], scans[:20], tf_delay_ns=10 * 10**9)
    err = _fails(["map-bag", str(bag), "--out", str(tmp_path / "o")], capsys)
    assert "no poses for its 20 scans" in err and "odom -> 'laser'" in err and "/tf" in err


def test_scan_frame_not_connected_to_the_fixed_frame(
    tmp_path: Path, centred: tuple[np.ndarray, list[np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    base, scans = centred
    bag = write_bag(tmp_path / "c.mcap", base[:20], scans[:20], scan_frame="front_laser")
    err = _fails(["map-bag", str(bag), "--out", str(tmp_path / "o")], capsys)
    assert "scan frame 'front_laser' is not connected" in err and "'map' or 'odom'" in err
    assert "the bag's frames: base_link, laser, odom" in err


@pytest.mark.parametrize("name", ["t.bag", "t.mcap", "t.db3"])
def test_truncated_bag_is_one_line(
    tmp_path: Path,
    centred: tuple[np.ndarray, list[np.ndarray]],
    capsys: pytest.CaptureFixture[str],
    name: str,
) -> None:
    base, scans = centred
    bag = write_bag(tmp_path / name, base[:50], scans[:50])
    data = bag.read_bytes()
    bag.write_bytes(data[: len(data) // 2])
    err = _fails(["map-bag", str(bag), "--out", str(tmp_path / "o")], capsys)
    assert f"'{bag}'" in err and "cannot be read" in err


def test_garbage_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "noise.mcap"
    bag.write_bytes(np.random.default_rng(0).bytes(5000))
    err = _fails(["map-bag", str(bag), "--out", str(tmp_path / "o")], capsys)
    assert "cannot be read" in err


def test_nonexistent_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _fails(["map-bag", str(tmp_path / "nope.bag"), "--out", str(tmp_path / "o")], capsys)
    assert "does not exist" in err and "nope.bag" in err


def test_unsupported_extension(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "scans.csv"
    f.write_text("1,2,3\n")
    err = _fails(["map-bag", str(f), "--out", str(tmp_path / "o")], capsys)
    assert "unsupported extension '.csv'" in err and ".mcap" in err


# --------------------------------------------------------------------------- the CLI


def test_cli_writes_the_outputs_of_map_log(good_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["map-bag", str(good_bag), "--out", str(out), "--no-progress"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    for f in ("map.png", "map.pgm", "map.yaml", "topology.png", "topology.graphml", "map.hmap"):
        assert (out / f).is_file() and f in stats["files"]
    assert stats["scans"] == 50 and stats["parameters"]["bag"]["fixed_frame"] == "odom"
    assert HybridMap.load(out).supergrid.grid_count == stats["grids"]


def test_cli_reference_octomap_compares_the_same_scans(good_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "ref"
    args = ["map-bag", str(good_bag), "--out", str(out), "--no-progress", "--reference", "octomap"]
    assert main(args) == 0
    stats = json.loads((out / "stats.json").read_text())
    assert (out / "octomap.bt").is_file() and "octomap.bt" in stats["files"]
    assert stats["reference"]["agreement"] >= 0.9


# --------------------------------------------------------------------------- the real log


@pytest.fixture(scope="module")
def aces_map_log(data_dir: Path) -> Any:
    return map_log(data_dir / "aces-corrected.log.gz", progress=False)


#: A laser 0.3 m ahead of base_link, 0.12 m to its right, turned 0.1 rad left (its pose in base_link).
MOUNT = (0.3, -0.12, 0.1)


@pytest.mark.parametrize(
    ("name", "mounted"), [("aces", False), ("aces.bag", True), ("aces.db3", True)]
)
def test_real_log_as_a_bag_agrees_with_map_log(
    data_dir: Path, tmp_path: Path, aces_map_log: Any, name: str, mounted: bool
) -> None:
    """The CARMEN log's laser poses as /tf: odom -> laser directly, or odom -> base_link with
    the laser off the robot's centre (base pose = laser pose * mount^-1, the mount on /tf_static)."""
    log = read_carmen(data_dir / "aces-corrected.log.gz")
    stamps = np.round(log.timestamps * 1e9).astype(np.int64)
    assert len(np.unique(stamps)) == len(stamps)
    out = _Out(tmp_path / name)
    ts, tfm = out.ts, "tf2_msgs/msg/TFMessage"
    mx, my, myaw = MOUNT
    if mounted:
        mount = _tf(ts, 0, "base_link", "laser", (mx, my, 0.0), quaternion_of_yaw(myaw))
        out.put("/tf_static", tfm, int(stamps[0]), message(ts, tfm, transforms=[mount]))
    for rec, ns in zip(log, stamps.tolist()):
        x, y, th = (float(v) for v in rec.pose)
        if mounted:
            bth = th - myaw
            x, y, th = (
                x - (mx * math.cos(bth) - my * math.sin(bth)),
                y - (mx * math.sin(bth) + my * math.cos(bth)),
                bth,
            )
        child = "base_link" if mounted else "laser"
        tf = _tf(
            ts, ns, "odom", child, (x, y, 0.0), quaternion_of_yaw(math.remainder(th, 2 * math.pi))
        )
        out.put("/tf", tfm, ns, message(ts, tfm, transforms=[tf]))
        a = rec.angles
        scan = message(
            ts, "sensor_msgs/msg/LaserScan", header=header(ts, ns, "laser"),
            angle_min=float(a[0]), angle_max=float(a[-1]), angle_increment=float(a[1] - a[0]),
            range_min=0.0, range_max=80.0,
            ranges=np.where(rec.no_return, np.inf, rec.ranges).astype(np.float32),
        )  # fmt: skip
        out.put("/scan", "sensor_msgs/msg/LaserScan", ns, scan)
    out.w.close()
    from_bag = map_bag(tmp_path / name, progress=False)
    agreement = states_agreement(from_bag.map, aces_map_log.map)
    per_scan = from_bag.stats["timings_s"]["mapping"] / from_bag.stats["scans"]
    print(
        f"aces {name}: map-bag vs map-log agreement {agreement:.6f}, mapping {per_scan * 1e3:.3f} ms/scan"
    )
    assert from_bag.stats["scans"] == len(log) and from_bag.stats["skipped_scans"] == 0
    assert agreement >= 0.999
