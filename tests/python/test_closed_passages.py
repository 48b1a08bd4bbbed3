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


class _Dense:
    """A fixed log-odds array with the read API the global explorer uses (origin (0, 0))."""

    def __init__(self, arr: np.ndarray) -> None:
        self.arr = arr
        self.origin = (0, 0)

    def array(self) -> np.ndarray:
        return self.arr

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        return (int(np.floor(x / CELL)), int(np.floor(y / CELL)))

    def patch(self, origin: tuple[int, int], w: int, h: int) -> np.ndarray:
        out = np.zeros((h, w), np.float32)
        x0, y0 = origin
        sx0, sy0 = max(x0, 0), max(y0, 0)
        sx1, sy1 = min(x0 + w, self.arr.shape[1]), min(y0 + h, self.arr.shape[0])
        if sx0 < sx1 and sy0 < sy1:
            out[sy0 - y0 : sy1 - y0, sx0 - x0 : sx1 - x0] = self.arr[sy0:sy1, sx0:sx1]
        return out


def _explorer_before(door_cols: tuple[int, int], other_door: bool, robot_y: float):
    """A global explorer whose goal leads from below a wall (rows 29-30) up through a door of
    `door_cols` at column 15, the robot at (15.5 cells, robot_y) on the path."""
    from hybridmap.exploration import GlobalExplorer
    from hybridmap.exploration.goals import Goal, GoalKind

    p = np.full((60, 60), FREE, np.float32)
    p[29:31, :] = OCC
    p[29:31, door_cols[0] : door_cols[1]] = FREE
    if other_door:
        p[29:31, 40:52] = FREE
    ex = GlobalExplorer(_Dense(p), MODEL, CFG, lambda: 0.0)
    x = 15.5 * CELL
    path = np.array([(x, y) for y in np.arange(robot_y, 50 * CELL, CELL / 2)])
    ex.goal = Goal.along(GoalKind.FRONTIER, path, look_at=(x, 50 * CELL))
    return ex, (x, robot_y, np.pi / 2)


def test_a_door_the_robot_stalls_before_is_closed_when_there_is_a_way_round() -> None:
    """A 7-cell (0.49 m) door 0.45 m ahead, another door elsewhere: closed, at the door."""
    ex, pose = _explorer_before((12, 19), True, 23.0 * CELL)
    assert ex.close_bottleneck(pose)
    (bx, by) = ex.closed.points[0]
    assert abs(by - 30 * CELL) <= 2 * CELL and abs(bx - pose[0]) < CELL


def test_the_only_way_stays_open_the_first_time() -> None:
    """The same door with no other: the goal would become unreachable, so it stays open."""
    ex, pose = _explorer_before((12, 19), False, 23.0 * CELL)
    assert not ex.close_bottleneck(pose)
    assert ex.closed.points == []


def test_the_only_way_is_closed_when_the_robot_fails_there_again() -> None:
    """A second stall at the only door closes it (until the final sweep): a robot that cannot get
    through does not try the same door again and again until the run ends stuck."""
    ex, pose = _explorer_before((12, 19), False, 23.0 * CELL)
    assert not ex.close_bottleneck(pose)
    assert ex.close_bottleneck(pose)
    assert len(ex.closed.points) == 1
    ex.closed.reopen_all()
    assert not ex.close_bottleneck(pose)  # reopened by the final sweep: never closed again


def test_a_wide_opening_is_not_a_bottleneck() -> None:
    """A 24-cell (1.7 m) opening has clearance to spare: a stall there is no passage's fault."""
    ex, pose = _explorer_before((4, 28), True, 23.0 * CELL)
    assert not ex.close_bottleneck(pose)


def test_a_door_the_robot_stands_in_is_not_closed() -> None:
    """Closing the door the robot is in would wall it in."""
    ex, pose = _explorer_before((12, 19), True, 29.5 * CELL)
    assert not ex.close_bottleneck(pose)


def test_a_passage_is_closed_once() -> None:
    """A second stall at the same door does not close it again (the goal is then set aside)."""
    ex, pose = _explorer_before((12, 19), True, 23.0 * CELL)
    assert ex.close_bottleneck(pose)
    assert not ex.close_bottleneck(pose)
    assert len(ex.closed.points) == 1


def test_every_change_of_the_closed_set_moves_its_version() -> None:
    """The planners' caches are keyed on the version: a passage closed after the final sweep
    reopened as many must not look like the set before."""
    from hybridmap.planning.patch import ClosedPassages

    c = ClosedPassages()
    c.add((1.0, 1.0))
    seen = c.version
    c.reopen_all()
    c.add((5.0, 5.0))
    assert len(c.points) == 1 and c.version != seen
    assert c.seen_near((1.1, 1.0), 0.3) and c.seen_near((5.0, 5.1), 0.3)
    assert [r["reopened"] for r in c.records()] == [False, True]
