"""The final sweep's tries and the planner's allowance for the map's cells (issue 15).

A sweep goal far away is re-planned on the way there, and each re-plan hands back to the sweep:
counted as tries, those re-plans abandoned a frontier the robot was still driving to (floorplan-17
seed 1 left a 30 m^2 room unseen 40 m away). A choice the robot got nearer to is no new try."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridmap import ExplorationConfig
from hybridmap.config import ConfigError
from hybridmap.exploration.goals import Visits
from hybridmap.mapping import sensor_model
from hybridmap.planning.patch import PatchPlanner

CELL = 0.07


def test_a_choice_is_nearer_only_when_its_cost_fell_by_the_margin_since_last_noted() -> None:
    v = Visits(CELL, 4)
    goal = (3.0, 4.0)
    assert v.nearer(goal, 40.0, 0.3)  # first noted
    assert not v.nearer(goal, 40.0, 0.3)  # no nearer
    assert not v.nearer(goal, 39.8, 0.3)  # nearer by less than the margin (noted: 39.8)
    assert v.nearer(goal, 39.4, 0.3)  # 0.4 below the least noted
    assert not v.nearer((3.05, 4.05), 39.4, 0.3)  # the same block: the same place
    assert v.nearer((9.0, 9.0), 50.0, 0.3)  # another place has its own


def test_the_sweep_counts_a_choice_only_when_the_robot_got_no_nearer() -> None:
    """Explorer.sweep_nearer reads the choice's cost from the sweep's search."""
    from hybridmap.exploration.explorer import Explorer

    class _Planner:
        def __init__(self, cost: float) -> None:
            self.cost = cost

        def cost_at(self, cells: np.ndarray) -> np.ndarray:
            return np.full(len(cells), self.cost)

    ex = Explorer.__new__(Explorer)
    ex.sweep_visits = Visits(CELL, 4)
    ex.tuning = ExplorationConfig().tuning
    choice = ((10, 10), (0.7, 0.7))
    assert ex.sweep_nearer(_Planner(30.0), choice)  # type: ignore[arg-type]
    assert not ex.sweep_nearer(_Planner(30.0), choice)  # type: ignore[arg-type]
    assert ex.sweep_nearer(_Planner(20.0), choice)  # type: ignore[arg-type]


def _traversable(allowance: float) -> np.ndarray:
    cfg = ExplorationConfig(plan_cell_allowance=allowance)
    patch = np.full((24, 24), -2.0, np.float32)
    patch[10, 10] = 3.5  # one occupied cell
    pl = PatchPlanner(patch, (0, 0), CELL, cfg, sensor_model(cfg.map), None, (20, 20))
    return np.asarray(pl.planner.traversable)


def test_the_planner_allows_for_part_of_a_cell_between_cell_centres() -> None:
    """Cell (13, 12) lies sqrt(13) cells = 0.252 m from the occupied cell's centre: within the
    radius + VFH+'s clearance (0.27 m) but beyond it less 0.3 of a cell (0.249 m). Its disc may
    fit (the wall lies anywhere in its cell); VFH+ decides on the laser's points."""
    cfg = ExplorationConfig()
    assert math.isclose(cfg.robot.radius + cfg.vfh_safety, 0.27)
    strict, allowing = _traversable(0.0), _traversable(0.3)
    assert not strict[12, 13] and allowing[12, 13]
    assert not strict[12, 12] and not allowing[12, 12]  # sqrt(8) cells = 0.198 m: never
    assert strict[14, 14] and allowing[14, 14]  # 0.28 m: always


def test_bad_allowance_and_via_distance_are_refused_naming_the_value() -> None:
    with pytest.raises(
        ConfigError, match=r"plan_cell_allowance = 0.7 is invalid; accepted: .*\[0, 0.5\]"
    ):
        ExplorationConfig(plan_cell_allowance=0.7)
    with pytest.raises(ConfigError, match="vfh_via = -1.0 is invalid"):
        ExplorationConfig(vfh_via=-1.0)
