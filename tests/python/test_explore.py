"""End-to-end exploration on small worlds: the state machine, the topology it builds, outputs."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import yaml
from PIL import Image

import hybridmap as hm
from hybridmap.exploration import State


def two_rooms() -> hm.World:
    """8 x 5 m, 0.05 m pixels: two rooms joined by a 1.2 m door, spanning several 3.43 m grids."""
    occ = np.zeros((100, 160), dtype=bool)
    occ[:3, :] = occ[-3:, :] = True
    occ[:, :3] = occ[:, -3:] = True
    occ[:, 78:82] = True  # the dividing wall at x = 3.9..4.1 m
    occ[40:64, 78:82] = False  # the door: y = 2.0..3.2 m
    return hm.World.from_array(occ, resolution=0.05, name="two_rooms")


@pytest.fixture(scope="module")
def run() -> hm.Result:
    # the paper's rule: its local level ends in the global one even in two rooms
    return hm.explore(two_rooms(), hm.ExplorationConfig(max_sim_time=600, strategy="paper"), seed=1)


def test_two_rooms_are_explored_completely_without_collisions(run: hm.Result) -> None:
    s = run.stats
    assert s["termination"] == "complete"
    assert s["coverage"] >= 0.98
    assert s["collisions"] == 0
    # the robot had to go through the door: it visited both sides of the wall
    xs = run.trajectory[:, 0]
    assert xs.min() < 3.9 and xs.max() > 4.1


def test_every_state_change_is_logged_and_counted(run: hm.Result) -> None:
    counts = run.stats["state_transitions"]
    assert sum(counts.values()) == len(run.log)
    assert run.log[0][1] == State.START.value
    assert run.log[-1][2] == State.DONE.value
    assert "LOCAL_EXPLORATION->GLOBAL_EXPLORATION" in counts


def test_the_graph_spans_every_grid_the_robot_entered_and_connects_its_areas(
    run: hm.Result,
) -> None:
    g = run.map.graph
    c = run.config.map.grid_size_m
    entered = {(int(np.floor(x / c)), int(np.floor(y / c))) for x, y in run.trajectory[:, :2]}
    assert entered <= {g.grid_of(a) for a in g.area_nodes()}
    # every area can reach every other over the graph (isolated gateway nodes, seen but reached
    # by no area, may exist)
    component = nx.node_connected_component(g.graph, g.area_nodes()[0])
    assert set(g.area_nodes()) <= component
    assert run.stats["area_nodes"] == len(g.area_nodes())
    assert run.stats["gateway_nodes"] == len(g.gateway_nodes())


def test_stats_name_every_parameter_and_the_stage_timings(run: hm.Result) -> None:
    s = run.stats
    assert s["parameters"]["map"]["grid_cells"] == 49
    assert s["parameters"]["laser"]["max_range"] == 4.0
    assert set(s["timings_s"]) >= {"laser", "mapping", "vfh", "robot", "planning", "topology"}
    assert s["sim_time_s"] == pytest.approx(0.1 * (len(run.trajectory) - 1))
    assert s["steps"] == len(run.trajectory) - 1


def test_outputs_are_written_and_load_back(run: hm.Result, tmp_path: Path) -> None:
    out = run.save(tmp_path / "out")
    stats = json.loads((out / "stats.json").read_text())
    for f in (
        "stats.json",
        "map.png",
        "topology.png",
        "topology.graphml",
        "map.pgm",
        "map.yaml",
        "map.hmap",
    ):
        assert (out / f).is_file(), f
        assert f in stats["files"]
    # map_server files: PGM trinary values, yaml origin in the world frame at the map's corner
    img = np.asarray(Image.open(out / "map.pgm"))
    assert set(np.unique(img)) <= {0, 205, 254}
    meta = yaml.safe_load((out / "map.yaml").read_text())
    arr, origin = run.map.dense()
    assert img.shape == arr.shape
    assert meta["origin"][:2] == pytest.approx([origin[0] * 0.07, origin[1] * 0.07])
    assert meta["resolution"] == pytest.approx(0.07)
    # the PGM's top row is the map's highest row (map_server reads images top-down)
    assert np.array_equal(img[::-1] == 254, (arr != 0) & (arr < run.map.model.free_threshold))
    loaded = hm.HybridMap.load(out)
    assert loaded.same_as(run.map)
    g = nx.read_graphml(out / "topology.graphml")
    assert g.number_of_nodes() == run.map.graph.graph.number_of_nodes()


def test_global_baseline_explores_the_same_world(tmp_path: Path) -> None:
    r = hm.explore(two_rooms(), hm.ExplorationConfig(max_sim_time=600, mapper="global"), seed=1)
    assert r.stats["termination"] == "complete"
    assert r.stats["coverage"] >= 0.98
    assert r.stats["collisions"] == 0
    assert r.stats["grids"] == 0 and r.stats["area_nodes"] == 0
    out = r.save(tmp_path / "g")
    assert (out / "map.pgm").is_file() and (out / "map.png").is_file()


def test_a_time_limit_ends_the_run_as_time_limit() -> None:
    r = hm.explore(two_rooms(), hm.ExplorationConfig(max_sim_time=5), seed=0)
    assert r.stats["termination"] == "time_limit"
    assert r.stats["sim_time_s"] == pytest.approx(5.0)


def test_progress_reports_sim_time_coverage_grids_and_nodes() -> None:
    seen: list[dict[str, float]] = []
    r = hm.explore(
        two_rooms(), hm.ExplorationConfig(max_sim_time=120), seed=1, progress=seen.append
    )
    assert len(seen) >= 2
    assert all({"sim_time", "coverage", "grids", "nodes"} <= set(s) for s in seen)
    times = [s["sim_time"] for s in seen]
    assert (
        times == sorted(times) and times[-1] <= r.stats["sim_time_s"] + 1e-6
    )  # stats round to 1 µs
    assert 0.0 < seen[-1]["coverage"] <= r.stats["coverage"] + 1e-9
