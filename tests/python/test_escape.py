"""VFH+'s escape from a wedge (issue 15): a robot inside the safety band with scan points on both
sides has no opening in the histogram; when no segment onward is clear it drove nowhere until
its goal was given up, and the global baseline ended three corpus runs `stuck` that way
(damaged-00 seeds 0 and 1, building_31-2 seed 1). It now leaves along a segment that gets no
nearer to any point than it already is."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridmap import ExplorationConfig, World, _core
from hybridmap.config import ConfigError
from hybridmap.sim import vfh_params

RES = 0.01


def _dead_end() -> World:
    """A 6 x 3 m room (x 0 - 6, y 0 - 3) with a dead-end corridor 0.52 m wide (1 cm to spare each
    side of the 0.5 m disc) from x = 2 to its end wall at x = 4.6, centred on y = 1.5."""
    occ = np.zeros((300, 600), dtype=bool)
    occ[:, :2] = occ[:, -2:] = occ[:2, :] = occ[-2:, :] = True
    occ[100:124, 200:460] = True  # lower wall, y 1.00 - 1.24
    occ[176:200, 200:460] = True  # upper wall, y 1.76 - 2.00
    occ[100:200, 460:470] = True  # end wall, x 4.60 - 4.70
    return World.from_array(occ, RES, name="dead end")


def _drive(escape: float, steps: int = 900) -> tuple[float, int]:
    """The robot at (3.9, 1.5) facing the end wall follows a path through it; the least x it
    reached and the collisions. The laser has no range noise: with a centimetre of noise on
    points a centimetre beyond the crawl clearance, every way out passes nearer one of them."""
    world = _dead_end()
    cfg = ExplorationConfig(vfh_escape=escape)
    laser = _core.LaserSimulator(181, math.pi, 4.0, 0.0, 0.0, 0)
    robot = _core.Robot((3.9, 1.5, 0.0), cfg.robot.radius, cfg.robot.v_max, math.pi / 2)
    loop = _core.Simulation(world.raster, laser, robot, _core.VfhPlus(vfh_params(cfg)), cfg.dt)
    params = _core.FollowParams(cfg.goal_tolerance, 0.6, 0.0, 1e9, 1e9)
    loop.set_path(np.array([[3.9, 1.5], [5.5, 1.5]]), params, False)
    least = 3.9
    for _ in range(steps // 10):
        loop.run(10)
        least = min(least, float(loop.pose[0]))
    return least, int(loop.collisions)


def test_a_wedged_robot_backs_out_of_a_dead_end_without_touching_a_wall() -> None:
    least, collisions = _drive(ExplorationConfig().vfh_escape)
    assert collisions == 0
    assert least < 2.0  # out of the corridor, the way it came


def test_without_the_escape_the_wedged_robot_stays_in_the_corridor() -> None:
    least, collisions = _drive(0.0)
    assert collisions == 0
    assert least > 3.5


def test_the_escape_distance_reaches_vfh_and_a_bad_one_is_refused_naming_it() -> None:
    assert vfh_params(ExplorationConfig()).escape_distance == pytest.approx(0.2)
    assert vfh_params(ExplorationConfig(vfh_escape=0.0)).escape_distance == 0.0
    # half a second of 0.1 s steps in a row without a way before the escape
    assert vfh_params(ExplorationConfig()).escape_after == 5
    assert vfh_params(ExplorationConfig(vfh_escape_after=1e300)).escape_after == 2**31 - 1
    with pytest.raises(ConfigError, match="vfh_escape_after = -1.0 is invalid"):
        ExplorationConfig(vfh_escape_after=-1.0)
    with pytest.raises(ConfigError, match="vfh_escape = -0.1 is invalid"):
        ExplorationConfig(vfh_escape=-0.1)
