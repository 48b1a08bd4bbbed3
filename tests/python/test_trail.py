"""The trail: the cells the robot's centre has been in stay open to the planners, so a robot
that got through a gap the map later draws too narrow for its disc can plan its way back."""

from __future__ import annotations

import numpy as np

from hybridmap import ExplorationConfig, World, explore
from hybridmap.mapping import sensor_model
from hybridmap.planning.patch import PatchPlanner, Trail

CFG = ExplorationConfig()
MODEL = sensor_model(CFG.map)
CELL = CFG.map.cell_size
FREE, OCC = -2.0, 3.5


def _narrow_door() -> np.ndarray:
    """A 60 x 60 patch cut by a wall at rows 29-30 with one 6-cell door (columns 27-32): its
    centre lies 3.5 cells = 0.245 m from the jambs' centres, below the planner's limit."""
    p = np.full((60, 60), FREE, np.float32)
    p[29:31, :] = OCC
    p[29:31, 27:33] = FREE
    return p


def test_trail_keeps_each_cell_once_in_the_order_first_entered() -> None:
    t = Trail(CELL)
    assert t.cells() is None and len(t) == 0
    xs = np.array([0.01, 0.02, 0.08, 0.09, 0.01, 0.15, 0.08])  # cells 0, 0, 1, 1, 0, 2, 1
    t.extend(np.c_[xs, np.full(len(xs), 0.03), np.zeros(len(xs))])
    cells = t.cells()
    assert cells is not None
    assert cells.tolist() == [[0, 0], [1, 0], [2, 0]]
    t.extend(np.zeros((0, 3)))
    t.extend(np.array([[-0.01, -0.2]]))  # negative coordinates floor down
    assert t.cells().tolist()[-1] == [-1, -3]  # type: ignore[union-attr]
    for i in range(1000):  # the buffer grows
        t.extend(np.array([[i * CELL + 1e-3, 5.0]]))
    assert len(t) == len({tuple(c) for c in t.cells().tolist()})  # type: ignore[union-attr]


def test_a_trail_through_a_door_too_narrow_for_the_planner_opens_it() -> None:
    """Without the trail the far side is unreachable; with the robot's trail through the door it
    is reached, through the door; a trail beside the door does not open the wall."""
    p = _narrow_door()
    start, goal = (30, 10), (30, 50)
    pl = PatchPlanner(p, (0, 0), CELL, CFG, MODEL, None, start, turn_penalty=False)
    assert not np.isfinite(pl.cost_at(np.array([goal]))[0])

    through = np.array([[30, y] for y in range(20, 40)], dtype=np.int64)
    pl = PatchPlanner(p, (0, 0), CELL, CFG, MODEL, None, start, turn_penalty=False, passed=through)
    assert np.isfinite(pl.cost_at(np.array([goal]))[0])
    path = pl.path_world(goal) / CELL
    crossing = path[(path[:, 1] > 29) & (path[:, 1] < 31)]
    assert len(crossing) and np.all((crossing[:, 0] > 27) & (crossing[:, 0] < 33))

    beside = np.array([[10, y] for y in range(20, 40)], dtype=np.int64)
    pl = PatchPlanner(p, (0, 0), CELL, CFG, MODEL, None, start, turn_penalty=False, passed=beside)
    assert not np.isfinite(pl.cost_at(np.array([goal]))[0])


def test_a_closed_passage_wins_over_the_trail() -> None:
    """A passage the robot failed to get through is closed even where the robot has been."""
    p = _narrow_door()
    start, goal = (30, 10), (30, 50)
    through = np.array([[30, y] for y in range(20, 40)], dtype=np.int64)
    closed = np.array([[30.5 * CELL, 30.0 * CELL]])
    pl = PatchPlanner(
        p, (0, 0), CELL, CFG, MODEL, None, start, turn_penalty=False, closed=closed, passed=through
    )
    assert not np.isfinite(pl.cost_at(np.array([goal]))[0])


def test_an_exploration_feeds_the_whole_trajectory_into_the_trail() -> None:
    """Every cell of the trajectory up to the explorer's last reaction is in its trail, each
    once, and nothing else is."""
    world = World.builtin("office")
    cfg = ExplorationConfig(max_sim_time=60.0)
    from hybridmap.sim import _checked_start, _Run

    session = _Run(world, cfg, 0, _checked_start(world, cfg, 0, None), None, 5.0, None)
    session.drive()
    traj = session.loop.trajectory()[: session.trail_from]
    assert len(traj) > 100
    cells = {tuple(c) for c in np.floor(traj[:, :2] / CELL).astype(np.int64).tolist()}
    trail = session.explorer.trail.cells()
    assert trail is not None
    assert {tuple(c) for c in trail.tolist()} == cells
    assert len(trail) == len(cells)
    assert len(session.loop.trajectory(len(session.loop.trajectory()))) == 0
    r = explore(world, cfg, seed=0)
    assert r.stats["collisions"] == 0
