"""hybridmap.logmap.map_log: the hybrid map built along a recorded CARMEN log (issue 5)."""

from __future__ import annotations

import gzip
import json
import math
import re
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import pytest

from hybridmap import HybridMap
from hybridmap.cli import main
from hybridmap.config import ConfigError
from hybridmap.logmap import LogResult, grid_steps, map_log
from hybridmap.logs import read_carmen

LOG = "aces-corrected.log.gz"
MAX_RANGE = 8.0  # the map-log default


@pytest.fixture(scope="module")
def aces(data_dir: Path) -> LogResult:
    return map_log(data_dir / LOG, progress=False)


@pytest.fixture(scope="module")
def saved(aces: LogResult, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("aces")
    aces.save(out)
    return out


def _states(result: LogResult) -> tuple[np.ndarray, tuple[int, int]]:
    return result.map.states()


def _write_log(path: Path, scans: list[tuple[list[float], tuple[float, float, float]]]) -> Path:
    lines = ["# a synthetic CARMEN log", "PARAM robot_use_laser on nohost 0"]
    for k, (ranges, (x, y, th)) in enumerate(scans):
        rs = " ".join(f"{r:g}" for r in ranges)
        lines.append(
            f"FLASER {len(ranges)} {rs} {x} {y} {th} {x} {y} {th} {k * 0.5} host {k * 0.5}"
        )
    path.write_text("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------- the real log


def test_scan_and_beam_counts_match_the_file(aces: LogResult, data_dir: Path) -> None:
    scans = beams = 0
    with gzip.open(data_dir / LOG, "rt", encoding="latin-1") as f:
        for line in f:
            tok = line.split()
            if tok and tok[0] == "FLASER":
                scans += 1
                beams += int(tok[1])
    assert aces.stats["scans"] == scans == 440
    assert aces.stats["beams"] == beams
    assert len(aces.scans) == scans and len(aces.trajectory) == scans


def test_free_space_covers_the_building_seen_from_the_trajectory(aces: LogResult) -> None:
    st, (ox, oy) = _states(aces)
    c = aces.map.config.cell_size
    fy, fx = np.nonzero(st == 1)
    free = (
        (fx.min() + ox) * c,
        (fy.min() + oy) * c,
        (fx.max() + ox + 1) * c,
        (fy.max() + oy + 1) * c,
    )
    p = aces.trajectory
    reach = (
        p[:, 0].min() - MAX_RANGE,
        p[:, 1].min() - MAX_RANGE,
        p[:, 0].max() + MAX_RANGE,
        p[:, 1].max() + MAX_RANGE,
    )
    # Nothing is free beyond the laser's reach from the poses ...
    assert free[0] >= reach[0] - c and free[1] >= reach[1] - c
    assert free[2] <= reach[2] + c and free[3] <= reach[3] + c
    # ... and the free space spans most of it (measured 0.91: the walls stop the beams short of
    # the reach box only at its outer margin).
    ix = max(0.0, min(free[2], reach[2]) - max(free[0], reach[0]))
    iy = max(0.0, min(free[3], reach[3]) - max(free[1], reach[1]))
    assert ix * iy >= 0.8 * (reach[2] - reach[0]) * (reach[3] - reach[1])
    # ACES' corridors: a loop of about 255 m of ~2 m wide corridor gives >= 500 m^2 (820 measured).
    assert len(fx) * c * c > 500.0


def test_every_recorded_pose_lies_in_free_space(aces: LogResult) -> None:
    st, (ox, oy) = _states(aces)
    c = aces.map.config.cell_size
    cx = np.floor(aces.trajectory[:, 0] / c).astype(int) - ox
    cy = np.floor(aces.trajectory[:, 1] / c).astype(int) - oy
    assert np.all(st[cy, cx] == 1)


def test_walls_are_sharp(aces: LogResult) -> None:
    st, _ = _states(aces)
    occ = st == 2
    interior = occ[1:-1, 1:-1] & occ[:-2, 1:-1] & occ[2:, 1:-1] & occ[1:-1, :-2] & occ[1:-1, 2:]
    # Walls are lines one or two cells thick: few occupied cells are surrounded by occupied ones,
    # and few cells got conflicting evidence (uncertain). Measured with the corrected poses:
    # 1.7 % and 6.9 %; adding 1 degree of heading noise to the poses already gives 3.8 % and 15 %.
    assert interior.sum() < 0.03 * occ.sum()
    assert (st == 3).sum() < 0.10 * occ.sum()


def test_graph_is_connected_with_an_area_in_every_grid_the_trajectory_enters(
    aces: LogResult,
) -> None:
    g = aces.map.graph
    assert g.graph.number_of_nodes() > 0
    assert nx.is_connected(g.graph)
    assert aces.stats["area_nodes"] > 0 and aces.stats["gateway_nodes"] > 0
    entered = {aces.map.key_at(x, y) for x, y in aces.trajectory[:, :2]}
    with_area = {g.grid_of(a) for a in g.area_nodes()}
    assert entered <= with_area
    assert g.current_area in g.graph


def test_every_gateway_is_reached_from_an_area_or_through_a_passage(aces: LogResult) -> None:
    g = aces.map.graph
    for n in g.gateway_nodes():
        assert g.linked_areas(n) or g.counterpart(n) is not None, n


def test_stats_describe_the_log(aces: LogResult, data_dir: Path) -> None:
    s = aces.stats
    assert s["world"] == LOG and s["mapper"] == "hybrid"
    log = read_carmen(data_dir / LOG)
    assert s["sim_time_s"] == pytest.approx(log.timestamps[-1] - log.timestamps[0], abs=1e-5)
    steps = np.hypot(*np.diff(log.poses[:, :2], axis=0).T)
    assert s["path_length_m"] == pytest.approx(float(steps.sum()), abs=1e-3)
    assert s["grids"] == aces.map.supergrid.grid_count
    assert s["area_nodes"] == len(aces.map.graph.area_nodes())
    assert s["gateway_nodes"] == len(aces.map.graph.gateway_nodes())
    assert s["wall_time_s"] > 0
    assert {"read", "mapping", "topology"} <= set(s["timings_s"])
    assert s["parameters"]["map"]["cell_size"] == 0.07
    assert s["parameters"]["laser"]["max_range"] == MAX_RANGE
    assert s["parameters"]["log"]["max_range"] == MAX_RANGE
    assert isinstance(s["version"], str) and s["version"]
    json.dumps(s)


def test_result_has_no_world(aces: LogResult) -> None:
    assert aces.world is None


def test_saves_every_output_and_the_map_reloads_unchanged(aces: LogResult, saved: Path) -> None:
    for f in (
        "stats.json",
        "map.png",
        "topology.png",
        "topology.graphml",
        "map.pgm",
        "map.yaml",
        "map.hmap",
    ):
        assert (saved / f).is_file(), f
    stats = json.loads((saved / "stats.json").read_text())
    assert stats["files"] == sorted(
        [
            "stats.json",
            "map.png",
            "topology.png",
            "topology.graphml",
            "map.pgm",
            "map.yaml",
            "map.hmap",
        ]
    )
    assert "reference" not in stats
    assert HybridMap.load(saved).same_as(aces.map)


def test_exported_map_is_in_the_log_frame(aces: LogResult, saved: Path) -> None:
    import yaml

    meta = yaml.safe_load((saved / "map.yaml").read_text())
    res = float(meta["resolution"])
    ox, oy = float(meta["origin"][0]), float(meta["origin"][1])
    from PIL import Image

    with Image.open(saved / "map.pgm") as im:
        img = np.asarray(im)  # rows from the top (highest y), as map_server reads them
    h = img.shape[0]
    col = np.floor((aces.trajectory[:, 0] - ox) / res).astype(int)
    row = h - 1 - np.floor((aces.trajectory[:, 1] - oy) / res).astype(int)
    assert np.all(img[row, col] == 254)  # every recorded pose on a free pixel


# --------------------------------------------------------------------------- beam handling


def test_ranges_at_or_beyond_the_cap_are_free_space_only(tmp_path: Path) -> None:
    # One scan in an open space: half the beams end at 2 m, half read 5 m with a 3 m cap.
    ranges = [2.0] * 90 + [5.0] * 90
    log = _write_log(tmp_path / "cap.log", [(ranges, (0.0, 0.0, 0.0))])
    r = map_log(log, max_range=3.0, progress=False)
    st, (ox, oy) = r.map.states()
    c = r.map.config.cell_size
    yy, xx = np.nonzero(st == 2)
    d = np.hypot((xx + ox + 0.5) * c, (yy + oy + 0.5) * c)
    assert len(d) > 0 and d.max() < 2.0 + 2 * c  # only the 2 m returns left obstacles
    fy, fx = np.nonzero(st == 1)
    df = np.hypot((fx + ox + 0.5) * c, (fy + oy + 0.5) * c)
    assert df.max() > 3.0 - 2 * c and df.max() < 3.0 + 2 * c  # free space reaches the cap
    assert r.stats["no_return_beams"] == 90


def test_the_logs_no_return_value_is_free_space_only_even_below_the_cap(tmp_path: Path) -> None:
    # With no_return_range = 4 m, a 6 m reading is a no-return although the cap is 8 m.
    log = _write_log(tmp_path / "noret.log", [([6.0] * 180, (0.0, 0.0, 0.0))])
    r = map_log(log, max_range=8.0, progress=False, no_return_range=4.0)
    st, _ = r.map.states()
    assert not np.any(st == 2)
    assert np.count_nonzero(st == 1) > 0


def test_invalid_beams_are_dropped(tmp_path: Path) -> None:
    ranges = [0.0] * 10 + [2.0] * 170
    log = _write_log(tmp_path / "zeros.log", [(ranges, (0.0, 0.0, 0.0)), (ranges, (0.1, 0.0, 0.0))])
    r = map_log(log, progress=False)
    assert r.stats["beams"] == 360
    assert r.stats["beams_used"] == 340


def test_progress_bar_is_silent_when_stderr_is_not_a_terminal(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    log = _write_log(tmp_path / "one.log", [([2.0] * 180, (0.0, 0.0, 0.0))])
    map_log(log, progress=True)
    assert capfd.readouterr().err == ""


def test_log_frame_poses_far_from_the_origin_map_where_they_are(tmp_path: Path) -> None:
    log = _write_log(tmp_path / "far.log", [([1.5] * 180, (-40.0, 25.0, math.pi / 2))])
    r = map_log(log, progress=False)
    assert r.map.key_at(-40.0, 25.0) in r.map.supergrid.keys()
    st, (ox, oy) = r.map.states()
    c = r.map.config.cell_size
    assert st[int(math.floor(25.0 / c)) - oy, int(math.floor(-40.0 / c)) - ox] == 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"max_range": -1.0}, "max_range = -1.0"),
        ({"max_range": float("nan")}, "max_range = nan"),
        ({"max_range": 0.05}, "max_range = 0.05"),
        ({"reference": "gmapping"}, "reference = 'gmapping'"),
        ({"grid_cells": 2}, "grid_cells = 2"),
        ({"cell_size": 0.0}, "cell_size"),
    ],
)
def test_bad_parameters_are_rejected_naming_the_value(
    tmp_path: Path, kwargs: dict[str, Any], message: str
) -> None:
    log = _write_log(tmp_path / "one.log", [([2.0] * 180, (0.0, 0.0, 0.0))])
    with pytest.raises(ConfigError, match=re.escape(message)):
        map_log(log, progress=False, **kwargs)


# --------------------------------------------------------------------------- grid changes


def test_grid_steps_walk_edge_neighbours_into_the_end_grid() -> None:
    g = 3.43
    steps = grid_steps((0.5, 0.5), (7.5, 4.0), g)  # from grid (0, 0) to (2, 1)
    keys = [k for k, _, _ in steps]
    assert keys[-1] == (2, 1)
    prev = (0, 0)
    for k, inside, at in steps:
        assert abs(k[0] - prev[0]) + abs(k[1] - prev[1]) == 1  # edge neighbours only
        assert math.floor(inside[0] / g) == k[0] and math.floor(inside[1] / g) == k[1]
        on_x = abs(at[0] / g - round(at[0] / g)) < 1e-9
        on_y = abs(at[1] / g - round(at[1] / g)) < 1e-9
        assert on_x or on_y  # the crossing point lies on a grid line
        prev = k
    assert len(steps) == 3
    assert grid_steps((0.5, 0.5), (1.0, 3.0), g) == []


def test_grid_steps_through_a_corner_steps_via_a_side_grid() -> None:
    steps = grid_steps((1.0, 1.0), (3.0, 3.0), 2.0)  # exactly through the corner (2, 2)
    assert [k for k, _, _ in steps] in ([(1, 0), (1, 1)], [(0, 1), (1, 1)])


# --------------------------------------------------------------------------- CLI


def test_cli_map_log_writes_the_outputs(
    data_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert (
        main(
            ["map-log", str(data_dir / LOG), "--out", str(out), "--no-progress", "--max-range", "4"]
        )
        == 0
    )
    stats = json.loads((out / "stats.json").read_text())
    assert stats["scans"] == 440 and stats["parameters"]["log"]["max_range"] == 4.0
    assert (out / "map.png").is_file() and (out / "map.hmap").is_file()
    assert "440 scans" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--max-range", "-1"], "--max-range = -1"),
        (["--cell-size", "abc"], "--cell-size = 'abc'"),
    ],
)
def test_cli_map_log_bad_values_exit_2_with_one_line(
    data_dir: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    message: str,
) -> None:
    assert main(["map-log", str(data_dir / LOG), "--out", str(tmp_path / "o"), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and message in err and err.count("\n") == 1


def test_cli_map_log_missing_log_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map-log", str(tmp_path / "nope.log"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and "nope.log" in err and err.count("\n") == 1
