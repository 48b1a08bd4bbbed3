"""Passages the robot failed to get through are closed to the planners (issue 15): a door the
7 cm map draws a few millimetres wider than the robot can stop it for good, and the frontiers
beyond are then reached the long way round instead of being given up."""

from __future__ import annotations

import numpy as np

from hybridmap import ExplorationConfig
from hybridmap.mapping import sensor_model
from hybridmap.planning.patch import PatchPlanner, close_cells

CFG = ExplorationConfig()
MODEL = sensor_model(CFG.map)
CELL = CFG.map.cell_size
FREE, OCC = -2.0, 3.5


def _two_doors() -> np.ndarray:
    """A 60 x 60 patch cut by a wall at rows 29-30 with two 12-cell doors, at columns 10-21 and
    40-51 (each 0.84 m, wide enough for the robot)."""
    p = np.full((60, 60), FREE, np.float32)
    p[29:31, :] = OCC
    p[29:31, 10:22] = FREE
    p[29:31, 40:52] = FREE
    return p


def _door_point(col: float) -> np.ndarray:
    return np.array([[(col + 0.5) * CELL, 30.5 * CELL]])  # the centre of cell (col, 30)


def test_close_cells_sets_a_3x3_block_in_a_copy() -> None:
    """The 3 x 3 cells round the point read the most occupied log-odds; the patch given is not
    changed, and a point beyond the patch returns it as it is."""
    p = _two_doors()
    out = close_cells(p, (0, 0), CELL, _door_point(15), MODEL)
    assert out is not p
    assert (out[29:32, 14:17] == MODEL.clamp_max).all()
    assert np.count_nonzero(out != p) == 9  # all in the open door
    assert (p == _two_doors()).all()
    assert close_cells(p, (0, 0), CELL, np.array([[100.0, 100.0]]), MODEL) is p


def test_a_closed_door_sends_the_plan_through_the_other() -> None:
    """From below the wall to above it, the search takes the near door; with that door closed
    it goes through the far one (a longer path), and with both closed the goal is unreachable."""
    p = _two_doors()
    start, goal = (15, 10), (15, 50)
    cost = {}
    for name, closed in (
        ("open", None),
        ("near closed", _door_point(15)),
        ("both closed", np.vstack([_door_point(15), _door_point(45)])),
    ):
        pl = PatchPlanner(
            p, (0, 0), CELL, CFG, MODEL, None, start, turn_penalty=False, closed=closed
        )
        cost[name] = float(pl.cost_at(np.array([goal]))[0])
        if name == "near closed":
            xs = pl.path_world(goal)[:, 0] / CELL
            assert xs.max() > 40  # through the far door
    assert np.isfinite(cost["open"]) and np.isfinite(cost["near closed"])
    assert cost["near closed"] > cost["open"]
    assert not np.isfinite(cost["both closed"])


def test_the_search_reads_the_closed_copy_and_keeps_the_patch() -> None:
    """The planner's own patch (read for frontiers) is the map's, not the closed copy."""
    p = _two_doors()
    pl = PatchPlanner(p, (0, 0), CELL, CFG, MODEL, None, (15, 10), closed=_door_point(15))
    assert pl.patch is p
    assert pl.grid is not p
