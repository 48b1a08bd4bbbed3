"""Tests of the pictures: they are written, complete, of the promised size, and show the map."""

from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image

from hybridmap.topology import GatewayInfo, TopologicalMap
from hybridmap.viz import DPI, FIGSIZE, plot_map, plot_topology

N = 49
CS = 0.07
EXPECTED_SIZE = (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))  # 1500 x 1200


def two_rooms():
    """A 2 x 1 grid map: two rooms split by a wall with a door, the right end unexplored."""
    h, w = N, 2 * N
    world = np.zeros((h, w), dtype=bool)
    world[[0, -1], :] = True
    world[:, [0, -1]] = True
    world[:, N - 1 : N + 1] = True
    world[18:32, N - 1 : N + 1] = False  # the door, on the grid boundary
    lo = np.where(world, 2.0, -2.0).astype(np.float32)
    lo[:, 80:] = 0.0  # not yet seen
    tm = TopologicalMap()
    left, right = (0, 0), (1, 0)
    y = (18 + 32) / 2 * CS
    tm.update_gateways(left, [GatewayInfo(left, "E", 18, 31, (N * CS, y), 14 * CS)])
    tm.update_gateways(right, [GatewayInfo(right, "W", 18, 31, (N * CS, y), 14 * CS)])
    a = tm.enter_grid(left, (1.0, 1.5), None, tm.gateways_in(left))
    tm.set_frontiers(a, False)
    tm.enter_grid(right, (4.5, 1.7), tm.gateways_in(left)[0], [])
    traj = np.column_stack([np.linspace(1.0, 4.5, 50), 1.5 + 0.2 * np.sin(np.linspace(0, 3, 50))])
    return lo, world, tm, traj


def open_png(path):
    assert os.path.getsize(path) > 0
    with Image.open(path) as im:
        im.load()
        return im.format, im.size, np.asarray(im.convert("RGB"))


def test_map_png_is_complete_and_of_the_expected_size(tmp_path):
    lo, world, tm, traj = two_rooms()
    out = tmp_path / "map.png"
    plot_map(out, lo, (0, 0), CS, N, tm, trajectory=traj, world_occupancy=world)
    fmt, size, rgb = open_png(out)
    assert fmt == "PNG" and size == EXPECTED_SIZE
    assert os.listdir(tmp_path) == ["map.png"]  # the temporary file was renamed, not left


def test_map_shows_free_occupied_and_unknown_cells(tmp_path):
    lo, _, tm, _ = two_rooms()
    out = tmp_path / "map.png"
    plot_map(out, lo, (0, 0), CS, N, None)
    _, _, rgb = open_png(out)
    colours = {tuple(c) for c in rgb.reshape(-1, 3)[::7]}
    assert (255, 255, 255) in colours  # free
    assert (0, 0, 0) in colours  # occupied
    assert (153, 153, 153) in colours  # unknown, mid-grey (0.6)


def test_map_with_an_empty_graph_and_no_trajectory(tmp_path):
    lo, _, _, _ = two_rooms()
    out = tmp_path / "map.png"
    plot_map(out, lo, (0, 0), CS, N, TopologicalMap(), trajectory=np.zeros((0, 2)))
    assert open_png(out)[1] == EXPECTED_SIZE


def test_map_of_nothing_still_draws(tmp_path):
    out = tmp_path / "map.png"
    plot_map(out, np.zeros((0, 0), dtype=np.float32), (0, 0), CS, N, None, title="empty")
    assert open_png(out)[1] == EXPECTED_SIZE


def test_map_with_a_negative_origin_and_a_world_raster_of_its_own_resolution(tmp_path):
    lo = np.full((60, 80), -1.0, dtype=np.float32)
    lo[10:20, 10:70] = 3.0
    world = np.zeros((30, 40), dtype=bool)
    world[5:10, 5:35] = True
    out = tmp_path / "map.png"
    plot_map(
        out, lo, (-70, -30), CS, N, None, world_occupancy=(world, (-4.9, 0.7, -2.1, 2.1)), dpi=50
    )
    assert open_png(out)[1] == (500, 400)


def test_topology_png_is_complete_and_of_the_expected_size(tmp_path):
    _, _, tm, _ = two_rooms()
    out = tmp_path / "topology.png"
    plot_topology(out, tm, grid_size_m=N * CS)
    fmt, size, rgb = open_png(out)
    assert fmt == "PNG" and size == EXPECTED_SIZE
    assert len({tuple(c) for c in rgb.reshape(-1, 3)[::5]}) > 10  # more than a blank page


def test_topology_accepts_a_networkx_graph_and_an_empty_one(tmp_path):
    _, _, tm, _ = two_rooms()
    plot_topology(tmp_path / "a.png", tm.graph, title="graph")
    plot_topology(tmp_path / "b.png", TopologicalMap())
    assert open_png(tmp_path / "a.png")[1] == EXPECTED_SIZE
    assert open_png(tmp_path / "b.png")[1] == EXPECTED_SIZE


def test_an_existing_picture_is_replaced(tmp_path):
    _, _, tm, _ = two_rooms()
    out = tmp_path / "topology.png"
    out.write_bytes(b"old")
    plot_topology(out, tm)
    assert open_png(out)[0] == "PNG"


def test_bad_inputs_are_rejected_with_the_accepted_values(tmp_path):
    lo, _, _, _ = two_rooms()
    with pytest.raises(ValueError, match="grid_cells = 2 is invalid; accepted: an integer >= 3"):
        plot_map(tmp_path / "m.png", lo, (0, 0), CS, 2, None)
    with pytest.raises(ValueError, match="trajectory shape"):
        plot_map(tmp_path / "m.png", lo, (0, 0), CS, N, None, trajectory=np.zeros((4, 1)))
    with pytest.raises(ValueError, match="world_occupancy shape"):
        plot_map(tmp_path / "m.png", lo, (0, 0), CS, N, None, world_occupancy=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="graph"):
        plot_topology(tmp_path / "t.png", object())
    assert os.listdir(tmp_path) == []


def bluish_pixels(rgb: np.ndarray) -> int:
    """Pixels where blue exceeds red by more than 30 levels: the grid outlines (#3f6fb5 at
    alpha 0.55) on a map of grey, white and black cells without a trajectory or a graph."""
    return int((rgb[:, :, 2].astype(int) - rgb[:, :, 0].astype(int) > 30).sum())


def test_grids_are_outlined_only_for_a_map_made_of_grids(tmp_path):
    lo = np.full((2 * N, 2 * N), -2.0, dtype=np.float32)  # four grids, all free
    plot_map(tmp_path / "grids.png", lo, (0, 0), CS, N, None)
    plot_map(tmp_path / "dense.png", lo, (0, 0), CS, None, None)
    assert bluish_pixels(open_png(tmp_path / "grids.png")[2]) > 1000
    assert bluish_pixels(open_png(tmp_path / "dense.png")[2]) == 0


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_only_the_hybrid_mappers_map_png_outlines_grids(tmp_path, monkeypatch, mapper):
    from hybridmap import ExplorationConfig, World, explore, viz

    outlined: list[int] = []
    draw = viz._draw_grids
    monkeypatch.setattr(
        viz,
        "_draw_grids",
        lambda ax, keys, *a, **k: (outlined.append(len(keys)), draw(ax, keys, *a, **k)),
    )
    result = explore(World.builtin("office"), ExplorationConfig(mapper=mapper, max_sim_time=20.0))
    result.save(tmp_path / "run")
    map_calls = outlined[:1]  # map.png is drawn first, then topology.png
    assert (sum(map_calls) > 0) == (mapper == "hybrid")
