"""VFH+'s approach points: a robot that reached a narrow door beside its path (VFH+ cut the
corner towards the carrot beyond it) gets onto the path in front of the door and through it."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, corpus, explore

# floorplan-12: a room whose 0.6 m door (x 15.2 - 15.8 m in a wall at y 6.40 - 6.55 m) is its
# only way out; the start lies inside it, 0.2 m left of the door's axis, facing away.
START = (15.29, 7.2, 2.59)


def _first_step_out(
    seed: int, approach: bool = True, via: float = 0.0, allowance: float = 0.0
) -> int | None:
    """The first step the robot is out of the room. By default the plan of the run that found
    it (no allowance for the cells: with the default allowance the planner's path differs and
    the robot gets out without approach or via points too) and no via points. No looks (they
    average the noise away and get it out on their own) and no probes."""
    cfg = ExplorationConfig(
        max_sim_time=300.0, vfh_approach=approach, vfh_via=via, plan_cell_allowance=allowance,
        vfh_look_scans=0, probe_passages=False,
    )  # fmt: skip
    r = explore(corpus.load("floorplan-12"), cfg, seed=seed, start=START)
    assert r.stats["collisions"] == 0
    out = np.nonzero(r.trajectory[:, 1] < 6.3)[0]
    return int(out[0]) if len(out) else None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_robot_gets_out_of_a_room_through_a_door_a_few_centimetres_wider_than_it(
    seed: int,
) -> None:
    """Approach points alone (no via points) get it out, and so do the defaults."""
    assert _first_step_out(seed, approach=True) is not None
    d = ExplorationConfig()
    assert _first_step_out(seed, True, d.vfh_via, d.plan_cell_allowance) is not None


def test_without_approach_points_the_robot_stays_in_front_of_the_door() -> None:
    """Seed 1 (the run that found it): without approach points (and via points) the robot turns
    back and forth beside the door for the whole 300 s."""
    assert _first_step_out(1, approach=False) is None


def test_via_points_alone_get_the_robot_out_too() -> None:
    """The default two-segment ways find the way onto the door's axis without the path's points."""
    assert _first_step_out(1, approach=False, via=1.0) is not None
