"""Path following in the C++ step loop: the VFH+ target never lies across a bend of the path."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hybridmap import World, _core
from hybridmap.config import ExplorationConfig
from hybridmap.sim import vfh_params

# building_31, a door in the west wall: the robot in front of it, and the first 45 points of the
# planner's path through it, which turns south-east just past the lower jamb (recorded from an
# exploration, seed 5, at 3642.8 s, before the chord rule; the robot then turned back and forth
# in front of the door until the run ended "stuck").
POSE = (-23.5171, 20.7384, 2.9591)
PATH = np.array(
    [
        (-23.485, 20.755),
        (-23.415, 20.755),
        (-23.345, 20.755),
        (-23.275, 20.755),
        (-23.205, 20.685),
        (-23.135, 20.615),
        (-23.065, 20.545),
        (-22.995, 20.475),
        (-22.925, 20.405),
        (-22.925, 20.335),
        (-22.925, 20.265),
        (-22.925, 20.195),
        (-22.925, 20.125),
        (-22.925, 20.055),
        (-22.925, 19.985),
        (-22.855, 19.915),
        (-22.785, 19.845),
        (-22.715, 19.775),
        (-22.645, 19.705),
        (-22.575, 19.635),
        (-22.505, 19.565),
        (-22.435, 19.495),
        (-22.365, 19.425),
        (-22.295, 19.425),
        (-22.225, 19.425),
        (-22.155, 19.425),
        (-22.085, 19.425),
        (-22.015, 19.425),
        (-21.945, 19.425),
        (-21.875, 19.425),
        (-21.805, 19.425),
        (-21.735, 19.425),
        (-21.665, 19.425),
        (-21.595, 19.425),
        (-21.525, 19.425),
        (-21.455, 19.425),
        (-21.385, 19.425),
        (-21.315, 19.425),
        (-21.245, 19.425),
        (-21.175, 19.425),
        (-21.105, 19.425),
        (-21.035, 19.425),
        (-20.965, 19.425),
        (-20.895, 19.425),
        (-20.825, 19.425),
    ]
)


def follow(
    world: World,
    chord_tolerance: float,
    steps: int = 600,
    approach: bool = True,
    via: float | None = None,
) -> tuple[str, float]:
    """Follow PATH from POSE with the exploration's VFH+ (via points within `via`, default the
    config's); (event, x at the end)."""
    cfg = ExplorationConfig()
    if via is not None:
        cfg = cfg.replace(vfh_via=via)
    laser = _core.LaserSimulator(181, math.pi, 4.0, 0.01, 0.0, 0)
    robot = _core.Robot(POSE, cfg.robot.radius, cfg.robot.v_max, math.radians(cfg.robot.w_max_deg))
    loop = _core.Simulation(world.raster, laser, robot, _core.VfhPlus(vfh_params(cfg)), cfg.dt)
    params = _core.FollowParams(cfg.goal_tolerance, 0.6, 0.0, cfg.stuck_time, 120.0)
    params.chord_tolerance = chord_tolerance
    params.approach = approach
    loop.set_path(PATH, params, False)
    event = loop.run(steps)
    assert loop.collisions == 0
    return event.name.lower(), float(loop.pose[0])


@pytest.fixture(scope="module")
def building(worlds_dir: Path) -> World:
    return World.load(worlds_dir / "building_31.yaml")


def test_the_path_through_a_door_that_turns_past_the_jamb_is_followed(building: World) -> None:
    # The target is pulled back along the path until the segment to it follows the path
    # (FollowParams.chord_tolerance, default 0.07 m): VFH+ is led through the door (the chord
    # rule alone: no approach or via points).
    assert _core.FollowParams().chord_tolerance == pytest.approx(0.07)
    event, x = follow(building, _core.FollowParams().chord_tolerance, approach=False, via=0.0)
    assert event == "arrived"
    assert x > PATH[-1, 0] - 0.3


def test_aiming_at_the_lookahead_point_round_the_jamb_never_gets_through(building: World) -> None:
    # The point 0.6 m ahead lies past the bend: the segment to it passes the jamb closer than
    # radius + safety, VFH+ refuses it and turns back; the robot stays west of the wall
    # (without approach points, which would lead it along the path before the bend, and without
    # via points, which would find a two-segment way round the jamb).
    event, x = follow(building, math.inf, approach=False, via=0.0)
    assert event != "arrived"
    assert x < -23.2


def test_via_points_alone_lead_through_the_door(building: World) -> None:
    # Neither the chord rule nor approach points: a clear segment to a via point in front of the
    # door, from which a clear one leads to the target past the bend.
    event, x = follow(building, math.inf, approach=False)
    assert event == "arrived"
    assert x > PATH[-1, 0] - 0.3


def test_approach_points_lead_through_the_door_without_the_chord_rule(building: World) -> None:
    # With the target past the bend, the clear segment to a path point before it is followed:
    # the robot gets through the door even when the target is not pulled back (no via points).
    event, x = follow(building, math.inf, approach=True, via=0.0)
    assert event == "arrived"
    assert x > PATH[-1, 0] - 0.3


def test_chord_tolerance_must_be_non_negative(building: World) -> None:
    loop = _core.Simulation(
        building.raster,
        _core.LaserSimulator(181, math.pi, 4.0, 0.0, 0.0, 0),
        _core.Robot(POSE, 0.25, 0.5, math.radians(90.0)),
        _core.VfhPlus(_core.VfhParams()),
        0.1,
    )
    bad = _core.FollowParams()
    bad.chord_tolerance = -0.1
    with pytest.raises(ValueError, match="chord_tolerance = -0.1 is invalid"):
        loop.set_path(PATH, bad, False)


def test_a_goal_over_the_whole_map_is_given_time_for_its_whole_path() -> None:
    """A fallback frontier or probe 50 m away gets more time than the robot needs to drive there
    at full speed (a fixed goal_timeout of 60 s gives up any such goal beyond 30 m), and a
    re-plan of the same goal, whose clock the loop keeps, never shortens the time it was given."""
    from hybridmap.sim import whole_map_timeout

    cfg = ExplorationConfig()
    v = cfg.robot.v_max
    far = whole_map_timeout(cfg, 50.0, None)
    assert far > 50.0 / v
    assert far == pytest.approx(cfg.goal_timeout + 100.0 / v)
    assert whole_map_timeout(cfg, 0.0, None) == cfg.goal_timeout
    # half the way driven: the re-planned remaining 25 m keeps the first plan's time
    assert whole_map_timeout(cfg, 25.0, far) == far
    # a re-plan longer than the first (a detour found) gets the longer time
    assert whole_map_timeout(cfg, 80.0, far) > far
