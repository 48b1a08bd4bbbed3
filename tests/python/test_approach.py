"""VFH+'s approach points: a robot that reached a narrow door beside its path (VFH+ cut the
corner towards the carrot beyond it) gets onto the path in front of the door and through it."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, corpus, explore

# floorplan-12: a room whose 0.6 m door (x 15.2 - 15.8 m in a wall at y 6.40 - 6.55 m) is its
# only way out; the start lies inside it, 0.2 m left of the door's axis, facing away.
START = (15.29, 7.2, 2.59)


def _first_step_out(seed: int, approach: bool) -> int | None:
    cfg = ExplorationConfig(max_sim_time=300.0, vfh_approach=approach)
    r = explore(corpus.load("floorplan-12"), cfg, seed=seed, start=START)
    assert r.stats["collisions"] == 0
    out = np.nonzero(r.trajectory[:, 1] < 6.3)[0]
    return int(out[0]) if len(out) else None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_robot_gets_out_of_a_room_through_a_door_a_few_centimetres_wider_than_it(
    seed: int,
) -> None:
    assert _first_step_out(seed, approach=True) is not None


def test_without_approach_points_the_robot_stays_in_front_of_the_door() -> None:
    """Seed 1 (the run that found it): without approach points the robot turns back and forth
    beside the door for the whole 300 s."""
    assert _first_step_out(1, approach=False) is None
