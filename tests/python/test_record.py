"""``hybridmap explore --record run.mcap``: the run as a ROS 2 bag, and map-bag of it (issue 13)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_bags import same_grids

from hybridmap.cli import main
from hybridmap.config import ExplorationConfig
from hybridmap.mapping import HybridMap
from hybridmap.record import RunRecorder, occupancy_values
from hybridmap.rosbag.mapbag import map_bag
from hybridmap.rosbag.read import open_bag
from hybridmap.scanfile import read_scans
from hybridmap.sim import explore
from hybridmap.world import World

SIM_S = 90


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("rec")
    bag = out / "run.mcap"
    args = ["explore", "office", "--max-sim-time", str(SIM_S), "--out", str(out)]
    assert main([*args, "--no-progress", "--record", str(bag)]) == 0
    return out, bag, json.loads((out / "stats.json").read_text())


@pytest.fixture(scope="module")
def messages(recorded: tuple[Path, Path, dict[str, Any]]) -> dict[str, list[tuple[int, Any]]]:
    bag = open_bag(recorded[1])
    try:
        out: dict[str, list[tuple[int, Any]]] = {}
        for topic, _, t, m in bag.messages(list(bag.topics())):
            out.setdefault(topic, []).append((t, m))
        return out
    finally:
        bag.close()


def test_bag_has_the_topics_of_a_ros_robot(recorded: tuple[Path, Path, dict[str, Any]]) -> None:
    bag = open_bag(recorded[1])
    try:
        topics = bag.topics()
    finally:
        bag.close()
    assert topics == {
        "/scan": "sensor_msgs/msg/LaserScan",
        "/odom": "nav_msgs/msg/Odometry",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/tf_static": "tf2_msgs/msg/TFMessage",
        "/map": "nav_msgs/msg/OccupancyGrid",
        "/hybridmap/topology": "visualization_msgs/msg/MarkerArray",
        "/plan": "nav_msgs/msg/Path",
    }


def test_one_scan_odometry_and_tf_per_integrated_scan(
    recorded: tuple[Path, Path, dict[str, Any]], messages: dict[str, list[tuple[int, Any]]]
) -> None:
    n = recorded[2]["scans"]
    assert len(messages["/scan"]) == len(messages["/odom"]) == len(messages["/tf"]) == n
    stamps = [t for t, _ in messages["/scan"]]
    assert stamps == sorted(stamps) and stamps[1] - stamps[0] == 10**8  # 10 Hz simulated time
    static = {
        (t.header.frame_id, t.child_frame_id) for t in messages["/tf_static"][0][1].transforms
    }
    assert static == {("map", "odom"), ("base_link", "laser")}


def test_map_is_at_most_1_hz_and_ends_with_the_runs_map(
    recorded: tuple[Path, Path, dict[str, Any]], messages: dict[str, list[tuple[int, Any]]]
) -> None:
    stamps = np.array([t for t, _ in messages["/map"]])
    assert len(stamps) >= SIM_S // 2 and np.diff(stamps).min() >= 10**9
    last = messages["/map"][-1][1]
    run = HybridMap.load(recorded[0])
    arr, origin = run.dense()
    assert (last.info.width, last.info.height) == (arr.shape[1], arr.shape[0])
    assert last.info.origin.position.x == pytest.approx(origin[0] * run.config.cell_size)
    assert np.array_equal(np.asarray(last.data, dtype=np.int8), occupancy_values(arr).ravel())


def test_topology_markers_hold_the_final_graph(
    recorded: tuple[Path, Path, dict[str, Any]], messages: dict[str, list[tuple[int, Any]]]
) -> None:
    stats = recorded[2]
    markers = {m.ns: m for m in messages["/hybridmap/topology"][-1][1].markers if m.ns}
    assert len(markers["areas"].points) == stats["area_nodes"]
    assert len(markers["gateways"].points) == stats["gateway_nodes"]
    assert len(markers["area_gateway_edges"].points) == 2 * stats["area_gateway_edges"]
    assert len(markers["passage_edges"].points) == 2 * stats["passage_edges"]


def test_plans_are_paths_the_robot_followed(
    messages: dict[str, list[tuple[int, Any]]],
) -> None:
    plans = [m for _, m in messages["/plan"] if len(m.poses)]
    assert len(plans) >= 3
    ends = [(p.poses[-1].pose.position.x, p.poses[-1].pose.position.y) for p in plans]
    assert len(set(ends)) >= 3  # goals change as the exploration goes on


def test_round_trip_map_bag_of_the_recording_is_the_runs_map(
    recorded: tuple[Path, Path, dict[str, Any]],
) -> None:
    out, bag, stats = recorded
    res = map_bag(bag, progress=False)
    run = HybridMap.load(out)
    assert res.stats["scans"] == stats["scans"] and res.stats["skipped_scans"] == 0
    assert res.stats["parameters"]["bag"]["fixed_frame"] == "map"
    # Every pose comes back bit for bit: the map equals the run's scans replayed at the run's
    # poses with the ranges and beam angles LaserScan stores (float32).
    scans = read_scans(out / "scans.npz")
    cfg = ExplorationConfig.from_dict(stats["parameters"])
    n, fov = cfg.laser.beams, math.radians(cfg.laser.fov_deg)
    angles = np.float64(np.float32(-fov / 2)) + np.arange(n) * np.float64(np.float32(fov / (n - 1)))
    replay = HybridMap(cfg.map, cfg.laser)
    for pose, (r, _) in zip(scans.poses, (scans.scan(i) for i in range(len(scans)))):
        replay.integrate(r, tuple(pose), angles=angles, drop_invalid=True)
    assert same_grids(res.map, replay)
    # The laser simulator's ranges and angles are float32 values (LaserScan's): the map-bag map
    # equals the run's own map cell for cell, log-odds included.
    assert same_grids(res.map, run)


def test_recording_changes_nothing_in_the_run(tmp_path: Path) -> None:
    world = World.builtin("office")
    cfg = ExplorationConfig(max_sim_time=40.0)
    plain = explore(world, cfg, record_scans=True)
    rec = RunRecorder(tmp_path / "r.mcap")
    recorded = explore(world, cfg, record_scans=True, recorder=rec)
    assert plain.map.same_as(recorded.map)
    assert np.array_equal(plain.trajectory, recorded.trajectory)
    assert rec.write(recorded).is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.mcap"]  # no temporary left


def test_scans_file_replays_the_run(recorded: tuple[Path, Path, dict[str, Any]]) -> None:
    out, _, stats = recorded
    scans = read_scans(out / "scans.npz")
    assert len(scans) == stats["scans"] and scans.ranges.dtype == np.float32
    assert scans.dt == pytest.approx(0.1) and scans.poses[0].tolist() == pytest.approx(
        stats["start"]
    )


@pytest.mark.parametrize("name", ["run.bag", "run.db3", "run"])
def test_record_needs_an_mcap_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    args = ["explore", "office", "--max-sim-time", "5", "--out", str(tmp_path / "o")]
    assert main([*args, "--no-progress", "--record", str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: --record") and err.count("\n") == 1
    assert ".mcap" in err


def test_foxglove_mcap_library_decodes_every_message_in_time_order(
    recorded: tuple[Path, Path, dict[str, Any]],
) -> None:
    # The reference MCAP reader (Foxglove's `mcap` + `mcap-ros2-support`), independent of rosbags:
    # a ROS 2 profile, ros2msg schemas, every message decodable from the file's own schemas.
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with recorded[1].open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        times, topics = [], set()
        for _, channel, msg, decoded in reader.iter_decoded_messages(log_time_order=False):
            times.append(msg.log_time)
            topics.add(channel.topic)
            assert decoded is not None
    assert times == sorted(times) and len(times) == summary.statistics.message_count
    assert "/scan" in topics and "/map" in topics
