"""Faults during exploration (issue 7.3): noisy ranges, dropped beams, unreachable frontiers, a
boxed-in robot, a time limit. Each run ends cleanly, with the right termination and a usable map.

The worlds are small rooms (8 x 6 m at 0.05 m/pixel) drawn here with numpy and Pillow, so a run
takes well under a second.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hybridmap import ExplorationConfig, HybridMap, LaserConfig, Result, World, _core, explore

RES = 0.05
W, H = 8.0, 6.0
TERMINATIONS = {"complete", "time_limit", "stuck"}

# Rectangles (x0, x1, y0, y1) in metres; 0 paints an obstacle, 255 clears it again.
BORDER = [(0, W, 0, 0.1, 0), (0, W, H - 0.1, H, 0), (0, 0.1, 0, H, 0), (W - 0.1, W, 0, H, 0)]
WORLDS = {
    # an open room with a 1 x 1 m pillar in the middle
    "pillar": BORDER + [(3.5, 4.5, 2.5, 3.5, 0)],
    # a wall at x = 5 with a 0.3 m slit: the laser sees the chamber behind it, the robot
    # (0.5 m wide) cannot get in
    "slit": BORDER + [(5.0, 5.1, 0, H, 0), (5.0, 5.1, 2.85, 3.15, 255)],
    # a closed 1.2 x 1.2 m box (inside) in the middle of the room
    "box": BORDER + [(3.3, 4.7, 2.3, 3.7, 0), (3.4, 4.6, 2.4, 3.6, 255)],
    # the same box with a 0.6 m door: wider than the robot (0.5 m), narrower than its safety
    # envelope (0.7 m with safety_distance 0.1)
    "box_door": BORDER
    + [(3.3, 4.7, 2.3, 3.7, 0), (3.4, 4.6, 2.4, 3.6, 255), (4.6, 4.7, 2.7, 3.3, 255)],
}
BOX_START = (4.0, 3.0, 0.0)


def _draw(path: Path, rects: list[tuple[float, float, float, float, int]]) -> Path:
    h_px, w_px = round(H / RES), round(W / RES)
    img = np.full((h_px, w_px), 255, np.uint8)
    for x0, x1, y0, y1, v in rects:  # image row 0 is the top (largest y)
        img[h_px - round(y1 / RES) : h_px - round(y0 / RES), round(x0 / RES) : round(x1 / RES)] = v
    Image.fromarray(img).save(path)
    return path


@pytest.fixture(scope="module")
def worlds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, World]:
    d = tmp_path_factory.mktemp("fault_worlds")
    return {
        name: World.from_image(_draw(d / f"{name}.png", rects), size=(W, H))
        for name, rects in WORLDS.items()
    }


def _run(
    world: World, seed: int = 1, start: tuple[float, float, float] | None = None, **cfg: object
) -> Result:
    cfg.setdefault("max_sim_time", 300.0)
    result = explore(world, ExplorationConfig(**cfg), seed=seed, start=start)  # type: ignore[arg-type]
    s = result.stats
    assert s["termination"] in TERMINATIONS
    assert 0.0 <= s["sim_time_s"] <= float(cfg["max_sim_time"]) + 0.11  # type: ignore[arg-type]
    return result


def _false_free_share(result: Result) -> float:
    """Share of the cells the map marks free whose centre lies in an obstacle of the world."""
    states, (ox, oy) = result.map.states()
    ys, xs = np.nonzero(states == 1)
    if len(xs) == 0:
        return 0.0
    c = result.map.config.cell_size
    world = result.world
    occ = np.asarray(world.occupancy)
    px = np.floor(((ox + xs + 0.5) * c - world.origin[0]) / world.res_x).astype(int)
    py = np.floor(((oy + ys + 0.5) * c - world.origin[1]) / world.res_y).astype(int)
    inside = (px >= 0) & (py >= 0) & (px < occ.shape[1]) & (py < occ.shape[0])
    wrong = ~inside | occ[np.clip(py, 0, occ.shape[0] - 1), np.clip(px, 0, occ.shape[1] - 1)]
    return float(wrong.mean())


def _assert_usable(result: Result, out: Path) -> None:
    """The run's outputs are all written and load again: stats, map_server files, hybrid map."""
    result.save(out)
    stats = json.loads((out / "stats.json").read_text())
    assert stats["termination"] == result.stats["termination"]
    for name in ("map.png", "map.pgm", "map.yaml"):
        assert (out / name).stat().st_size > 0
    exported = World.from_yaml(out / "map.yaml")  # the exported map is itself a world again
    assert not np.asarray(exported.occupancy).all()
    if result.config.mapper == "hybrid":
        assert HybridMap.load(out).same_as(result.map)
        assert (out / "topology.graphml").stat().st_size > 0
    assert _false_free_share(result) < 0.01
    assert np.isfinite(result.trajectory).all()


# ------------------------------------------------------------------------ sensor faults


def test_noise_sigma_is_what_was_asked(worlds: dict[str, World]) -> None:
    """LaserConfig(noise_sigma=0.05) scans differ from the noise-free ranges by ~N(0, 0.05)."""
    raster = worlds["pillar"].raster
    clean = _core.LaserSimulator(181, math.pi, 4.0, 0.0, 0.0, 0).scan(raster, (1.5, 3.0, 0.0))
    noisy = _core.LaserSimulator(181, math.pi, 4.0, 0.05, 0.0, 3)
    diffs = []
    for _ in range(40):
        r = np.asarray(noisy.scan(raster, (1.5, 3.0, 0.0)))
        ok = (np.asarray(clean) < 3.8) & (r < 4.0)
        diffs.append(r[ok] - np.asarray(clean)[ok])
    d = np.concatenate(diffs)
    assert abs(d.mean()) < 0.01 and 0.04 < d.std() < 0.06


def test_dropout_gives_nan_readings_that_strict_integration_rejects(
    worlds: dict[str, World],
) -> None:
    """LaserConfig(dropout=0.1) drops ~10% of beams as NaN; integrate refuses them unless
    drop_invalid=True, which uses exactly the other beams."""
    laser = _core.LaserSimulator(181, math.pi, 4.0, 0.01, 0.1, 5)
    scans = [np.asarray(laser.scan(worlds["pillar"].raster, (1.5, 3.0, 0.0))) for _ in range(50)]
    share = np.mean([np.isnan(s).mean() for s in scans])
    assert 0.07 < share < 0.13
    scan = next(s for s in scans if np.isnan(s).any())
    m = HybridMap()
    with pytest.raises(ValueError, match=r"beam \d+ range = nan is invalid"):
        m.integrate(scan, (1.5, 3.0, 0.0))
    assert m.integrate(scan, (1.5, 3.0, 0.0), drop_invalid=True) == int(np.isfinite(scan).sum())


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
@pytest.mark.parametrize(
    "laser",
    [
        LaserConfig(noise_sigma=0.05),
        LaserConfig(dropout=0.1),
        LaserConfig(noise_sigma=0.05, dropout=0.1),
    ],
    ids=["noise-0.05", "dropout-0.1", "noise-and-dropout"],
)
def test_sensor_faults_still_complete(
    worlds: dict[str, World], tmp_path: Path, laser: LaserConfig, mapper: str
) -> None:
    """With σ = 0.05 m noise and/or 10% dropped beams the room is still explored: termination
    complete, no collision, coverage >= 0.95, and a usable map without phantom free space."""
    r = _run(worlds["pillar"], seed=3, laser=laser, mapper=mapper)
    s = r.stats
    assert s["termination"] == "complete"
    assert s["collisions"] == 0
    assert s["coverage"] >= 0.95
    _assert_usable(r, tmp_path)


# ----------------------------------------------------------------------- planning faults


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_unreachable_frontiers_are_reported_and_exploration_completes(
    worlds: dict[str, World], tmp_path: Path, mapper: str
) -> None:
    """Frontiers seen through a slit too narrow for the robot are reported as unreachable (no
    search from the robot reaches them), none is abandoned, so the run completes (not
    time_limit) with the reachable part explored and the robot never entering."""
    r = _run(worlds["slit"], start=(2.0, 3.0, 0.0), mapper=mapper)
    s = r.stats
    assert s["termination"] == "complete"
    assert s["sim_time_s"] < 300.0
    assert s["unreachable_frontiers"] and s["abandoned_frontiers"] == []
    assert all(f["x"] >= 5.0 - 0.25 for f in s["unreachable_frontiers"])  # behind the slit
    assert {f["reason"] for f in s["unreachable_frontiers"]} == {
        "unreachable: no passage the robot fits through"
    }
    assert s["collisions"] == 0
    assert s["coverage"] >= 0.95
    assert r.trajectory[:, 0].max() < 5.0 - 0.25  # never in the chamber behind the slit
    _assert_usable(r, tmp_path)


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_boxed_in_robot_ends_cleanly(worlds: dict[str, World], tmp_path: Path, mapper: str) -> None:
    """A robot in a closed box ends by itself (complete or stuck, long before the time limit),
    without a collision, without leaving the box, with a usable map."""
    r = _run(worlds["box"], start=BOX_START, mapper=mapper)
    s = r.stats
    assert s["termination"] in ("complete", "stuck")
    assert s["sim_time_s"] < 300.0
    assert s["collisions"] == 0
    xy = r.trajectory[:, :2]
    assert ((xy >= (3.4, 2.4)) & (xy <= (4.6, 3.6))).all()
    _assert_usable(r, tmp_path)


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_boxed_in_robot_looks_around_before_complete(worlds: dict[str, World], mapper: str) -> None:
    """A robot in a closed box maps the box before it ends, however it ends: it turns through
    at least 180° to see the half behind it (the laser covers 180°), and the coverage is >= 0.9."""
    r = _run(worlds["box"], start=BOX_START, mapper=mapper)
    heading = np.unwrap(r.trajectory[:, 2])
    assert heading.max() - heading.min() >= np.pi
    assert r.stats["coverage"] >= 0.9


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_boxed_in_behind_narrow_door_ends_without_collisions(
    worlds: dict[str, World], tmp_path: Path, mapper: str
) -> None:
    """A door barely wider than the robot: whether the explorer tries it (and fails, and recovers)
    or refuses it, the run ends by itself before the time limit, with zero collisions and a
    usable map."""
    r = _run(worlds["box_door"], start=BOX_START, mapper=mapper)
    s = r.stats
    assert s["termination"] in ("complete", "stuck")
    assert s["sim_time_s"] < 300.0
    assert s["collisions"] == 0
    _assert_usable(r, tmp_path)


# ---------------------------------------------------------------------------- time limit


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_time_limit_stops_at_the_limit_with_a_usable_map(tmp_path: Path, mapper: str) -> None:
    """In the (25 x 20 m) office a 15 s limit ends the run as time_limit at 15 s, and the map
    built so far is written and loads again."""
    r = _run(World.load("office"), seed=0, max_sim_time=15.0, mapper=mapper)
    s = r.stats
    assert s["termination"] == "time_limit"
    assert s["sim_time_s"] == pytest.approx(15.0, abs=0.11)
    assert s["collisions"] == 0
    assert 0.0 < s["coverage"] < 0.9
    assert len(r.trajectory) >= 2
    _assert_usable(r, tmp_path)
