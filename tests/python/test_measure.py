"""Honest termination at passages the map cannot tell apart (issue 15; with the opt-in probes,
`--probe-passages`): on 7 cm cells a door a centimetre narrower than the robot and one a
centimetre wider can both be six free cells. With probes the end-of-run check samples the disc
at half cells, so both count as "a passage the map may draw too narrow" until a probe drives up
to the door and, where it does not get through, the robot stands before it and measures it on
25 averaged scans: a door narrower than the robot is closed and the run is complete; one it
fits through keeps the run incomplete."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_look import START, _two_rooms

from hybridmap import ExplorationConfig, sim
from hybridmap.exploration.explorer import MAYBE_PASSABLE, NO_PASSAGE
from hybridmap.exploration.frontiers import (
    MEASURED_NARROW,
    MEASURED_TIGHT,
    MEASURED_UNSEEN,
    MEASURED_WIDE,
    averaged_points,
    passable_clearance_verdict,
    passage_clearance,
)

RADIUS = ExplorationConfig().robot.radius


def _jambs(gap: float, one_side: bool = False) -> np.ndarray:
    """Points every 5 mm on a wall along x = 0 (y in [-1, 1]) with a door `gap` wide centred
    on y = 0, its jambs 5 cm deep; only the y > 0 jamb with `one_side`."""
    ys = np.arange(-1.0, 1.0, 0.005)
    pts = [(0.0, y) for y in ys if abs(y) >= gap / 2]
    for x in np.arange(0.0, 0.05, 0.005):
        pts += [(x, gap / 2), (x, -gap / 2)]
    a = np.asarray(pts)
    return a[a[:, 1] > 0] if one_side else a


@pytest.mark.parametrize("gap", [0.46, 0.48, 0.5, 0.525, 0.6])
def test_a_passage_clearance_is_half_the_door_to_within_the_centres_step(gap: float) -> None:
    c = passage_clearance(_jambs(gap), (0.025, 0.0), 0.0, RADIUS)
    assert c is not None and gap / 2 - 0.0025 <= c <= gap / 2 + 1e-9


def test_a_passage_with_one_side_out_of_view_is_not_measured() -> None:
    assert passage_clearance(_jambs(0.5, one_side=True), (0.025, 0.0), 0.0, RADIUS) is None


def test_a_passage_is_narrower_only_beyond_what_the_averaged_noise_explains() -> None:
    # 25 scans with 1 cm of noise: 3 standard errors (6 mm) and half the 5 mm step
    assert passable_clearance_verdict(0.24, RADIUS, 0.01, 25) == MEASURED_NARROW
    assert passable_clearance_verdict(0.2420, RADIUS, 0.01, 25) == MEASURED_TIGHT
    assert passable_clearance_verdict(RADIUS - 1e-4, RADIUS, 0.01, 25) == MEASURED_TIGHT
    assert passable_clearance_verdict(RADIUS, RADIUS, 0.01, 25) == MEASURED_WIDE
    assert passable_clearance_verdict(None, RADIUS, 0.01, 25) == MEASURED_UNSEEN
    assert passable_clearance_verdict(0.1, RADIUS, 0.01, 0) == MEASURED_UNSEEN


def test_averaged_points_keep_each_beam_on_its_nearest_surface() -> None:
    """A beam that returns from 1 m and from 3 m in turn (grazing an edge) is placed at 1 m,
    not between; a beam that never returns gives no point; scans from two poses give None."""
    angles = np.array([-0.1, 0.0, 0.1])
    poses = np.zeros((4, 3))
    ranges = np.array(
        [[2.0, 1.00, np.inf], [2.0, 3.0, np.inf], [2.0, 1.02, np.inf], [2.0, 0.98, np.inf]]
    )
    pts = averaged_points(poses, ranges, angles, 4.0, 0.01)
    assert pts is not None and pts.shape == (2, 2)
    assert pts[1] == pytest.approx([1.0, 0.0])  # (1.00 + 1.02 + 0.98) / 3, the 3 m left out
    assert pts[0] == pytest.approx([2.0 * math.cos(-0.1), 2.0 * math.sin(-0.1)])
    poses[2, 0] = 0.01
    assert averaged_points(poses, ranges, angles, 4.0, 0.01) is None


#: Probes, with the measurement of a passage a probe does not pass, and no looks: with looks
#: (the default) the robot gets through the 0.525 m door, and no measurement is made there.
PROBES = ExplorationConfig(probe_passages=True, vfh_look_scans=0)
#: Neither probes nor looks (the defaults until 2026-12-24).
NEITHER = ExplorationConfig(probe_passages=False, vfh_look_scans=0)


def _reasons(stats: dict) -> set[str]:
    return {f["reason"] for f in stats["unreachable_frontiers"]}


@pytest.mark.parametrize("seed", [0, 1])
def test_a_door_narrower_than_the_robot_is_measured_and_the_run_is_complete(seed: int) -> None:
    world = _two_rooms(0.005, 1.76, 2.24)  # 0.48 m: six 7 cm free cells on the map, like 0.525
    r = sim.explore(world, PROBES, seed=seed, start=START)
    s = r.stats
    assert s["collisions"] == 0 and s["coverage_reachable"] >= 0.98
    assert s["termination"] == "complete"
    assert _reasons(s) == {NO_PASSAGE}
    verdicts = {m["verdict"] for m in s["measured_passages"]}
    # narrower at least once (a probe from another side may measure it within the error first)
    assert MEASURED_NARROW in verdicts and MEASURED_WIDE not in verdicts
    assert any(c.get("measured") for c in s["closed_passages"])


@pytest.mark.parametrize("seed", [0, 1])
def test_a_door_the_robot_fits_through_but_does_not_pass_leaves_the_run_incomplete(
    seed: int,
) -> None:
    # 0.525 m, jambs 1 cm and 2.5 cm into the cells beside the door: six free cells, as above
    world = _two_rooms(0.005, 1.76, 2.285)
    r = sim.explore(world, PROBES, seed=seed, start=START)
    s = r.stats
    assert s["collisions"] == 0
    assert s["coverage_reachable"] < 0.95  # VFH+ keeps 4 mm more than the 1.25 cm it has
    assert s["termination"] == "incomplete"
    assert MAYBE_PASSABLE in _reasons(s)
    assert s["measured_passages"] and all(
        m["verdict"] == MEASURED_WIDE for m in s["measured_passages"]
    )


@pytest.mark.parametrize("seed", [0, 1])
def test_with_the_defaults_the_robot_passes_the_door_it_fits_through_with_a_centimetre(
    seed: int,
) -> None:
    """The 0.525 m door (1.25 cm to spare each side), which the map draws like the 0.48 m one:
    the probe goes there, and the looks (100 scans averaged, 1 mm of noise) take the robot
    through. The run covers the second room and says `complete`; the 0.48 m door stays shut."""
    s = sim.explore(
        _two_rooms(0.005, 1.76, 2.285), ExplorationConfig(), seed=seed, start=START
    ).stats
    assert s["collisions"] == 0
    assert s["coverage_reachable"] >= 0.98
    assert s["termination"] == "complete"
    shut = sim.explore(_two_rooms(0.005, 1.76, 2.24), ExplorationConfig(), seed=seed, start=START)
    assert shut.stats["collisions"] == 0 and shut.stats["coverage_reachable"] >= 0.98
    assert shut.stats["termination"] == "complete"  # the second room is not reachable


def test_without_probes_the_map_tells_neither_door_apart_and_nothing_is_measured() -> None:
    """Without probes the end-of-run check puts the disc's centre at cell centres only: six
    free cells are no passage, whichever door drew them (the hole the probes close:
    BENCHMARKS.md, "Probes that measure")."""
    for lo, hi in ((1.76, 2.24), (1.76, 2.285)):
        s = sim.explore(_two_rooms(0.005, lo, hi), NEITHER, seed=0, start=START).stats
        assert _reasons(s) == {NO_PASSAGE}
        assert s["measured_passages"] == []
        assert not any(c.get("measured") for c in s["closed_passages"])


def test_the_loop_hands_back_the_scans_recorded_from_an_index_on() -> None:
    from hybridmap import _core

    world = _two_rooms(0.05, 1.5, 2.5)
    cfg = ExplorationConfig()
    laser = _core.LaserSimulator(181, math.pi, 4.0, 0.01, 0.0, 0)
    robot = _core.Robot(START, cfg.robot.radius, cfg.robot.v_max, 1.0)
    loop = _core.Simulation(world.raster, laser, robot, _core.VfhPlus(_core.VfhParams()), 0.1)
    loop.recording = True
    loop.set_command(0.0, 0.0, 1.0)
    loop.run(100)
    n = loop.recorded_count
    assert n >= 10
    poses, ranges = loop.recorded_scans(n - 3)
    assert poses.shape == (3, 3) and ranges.shape == (3, 181)
    all_poses, all_ranges = loop.recorded_scans()
    assert np.array_equal(all_ranges[n - 3 :], ranges)
    with pytest.raises(ValueError, match=f"start = {n + 1} is invalid"):
        loop.recorded_scans(n + 1)
