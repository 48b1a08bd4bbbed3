"""How a run's last frontiers are accounted for (issue 15, honest termination): a frontier whose
unknown has no room for the robot leads nowhere (`leads_to_room`), and an unreachable frontier
makes the run incomplete only when a disc half a cell thinner than the robot could get to it over
every cell not marked occupied (`passable_mask`)."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, _core
from hybridmap.exploration.frontiers import leads_to_room, passable_mask
from hybridmap.mapping import sensor_model

CFG = ExplorationConfig()
MODEL = sensor_model(CFG.map)
CELL = CFG.map.cell_size
FREE, OCC, UNKNOWN = -2.0, 3.5, 0.0
#: The room test's threshold as the explorer uses it: the robot's radius less half a cell.
ROOM = (CFG.robot.radius - 0.5 * CELL) / CELL


def _groups(patch: np.ndarray, origin: tuple[int, int] = (0, 0)) -> list[np.ndarray]:
    groups = _core.extract_frontiers(patch, origin, None, 1, 1, MODEL)
    return [np.asarray(g.cells, dtype=np.int64).reshape(-1, 2) for g in groups]


def _reader(patch: np.ndarray, origin: tuple[int, int]):  # type: ignore[no-untyped-def]
    """`Explorer.map_patch` over `patch`: a square of log-odds, unknown beyond the patch."""

    def read(at: tuple[int, int], side: int) -> np.ndarray:
        out = np.zeros((side, side), np.float32)
        x0, y0 = at[0] - origin[0], at[1] - origin[1]
        sx0, sy0 = max(x0, 0), max(y0, 0)
        sx1, sy1 = min(x0 + side, patch.shape[1]), min(y0 + side, patch.shape[0])
        if sx0 < sx1 and sy0 < sy1:
            out[sy0 - y0 : sy1 - y0, sx0 - x0 : sx1 - x0] = patch[sy0:sy1, sx0:sx1]
        return out

    return read


def _pocket(inner: int) -> np.ndarray:
    """Free space round a block of `inner` x `inner` unknown cells whose occupied outline lacks
    its right side: the unseen inside of a piece of furniture whose face the map drew free."""
    p = np.full((40, 40), FREE, np.float32)
    p[10 : 12 + inner, 10 : 12 + inner] = OCC
    p[11 : 11 + inner, 11 : 12 + inner] = UNKNOWN
    p[11 : 11 + inner, 12 + inner] = FREE  # the face the laser never hit
    return p


@pytest.mark.parametrize("origin", [(0, 0), (-37, 120)])
def test_a_pocket_the_disc_cannot_fit_in_leads_nowhere(origin: tuple[int, int]) -> None:
    """The frontier along the open side of a 4-cell (0.28 m) unknown pocket: no unknown cell
    beside it is the robot's radius (less half a cell) from the outline, so it has no room. A
    pocket three times as wide has room: the unknown beside the middle of its open side is clear
    of the outline, so only looking at it can tell."""
    small = _pocket(4)
    groups = _groups(small, origin)
    assert len(groups) == 1
    assert not leads_to_room(_reader(small, origin), groups[0], MODEL, ROOM)
    big = _pocket(12)
    (cells,) = _groups(big, origin)
    assert leads_to_room(_reader(big, origin), cells, MODEL, ROOM)


def test_open_unknown_beyond_a_frontier_has_room() -> None:
    """Free space that ends in unknown with no obstacle near: the frontier leads somewhere."""
    p = np.full((40, 40), FREE, np.float32)
    p[:, 25:] = UNKNOWN
    (cells,) = _groups(p)
    assert leads_to_room(_reader(p, (0, 0)), cells, MODEL, ROOM)


def test_a_frontier_on_the_patch_edge_reads_unknown_beyond() -> None:
    """The window round a group may reach past the patch: cells there read unknown (room)."""
    p = np.full((20, 20), FREE, np.float32)
    p[:, 18:] = UNKNOWN
    (cells,) = _groups(p)
    assert leads_to_room(_reader(p, (0, 0)), cells, MODEL, ROOM)


def _wall_with_gap(gap: int, fill: float = FREE) -> np.ndarray:
    """A vertical wall at column 30 across a 60 x 60 patch with a `gap`-cell opening of `fill`."""
    p = np.full((60, 60), FREE, np.float32)
    p[:, 30] = OCC
    p[:, 29] = OCC
    lo = 30 - gap // 2
    p[lo : lo + gap, 29:31] = fill
    return p


def test_passage_wider_than_the_thinner_disc_is_passable() -> None:
    """A 9-cell (0.63 m) gap passes a disc of the radius less half a cell: the far side is in
    the mask, as is the start side."""
    m = passable_mask(
        _wall_with_gap(9), (0, 0), MODEL, [(10, 30)], CFG.robot.radius - CELL / 2, CELL
    )
    assert m[30, 10] and m[30, 50]


def test_passage_narrower_than_the_thinner_disc_is_not() -> None:
    """A 5-cell (0.35 m) gap does not: even a disc half a cell thinner than the robot (0.43 m
    across) would not get through, so a frontier beyond it is a door too narrow for the robot."""
    m = passable_mask(
        _wall_with_gap(5), (0, 0), MODEL, [(10, 30)], CFG.robot.radius - CELL / 2, CELL
    )
    assert m[30, 10] and not m[30, 50]


def test_unknown_cells_count_as_passable() -> None:
    """A gap the map has not seen yet (unknown cells) is no obstacle to the optimistic disc."""
    m = passable_mask(
        _wall_with_gap(9, UNKNOWN), (0, 0), MODEL, [(10, 30)], CFG.robot.radius - CELL / 2, CELL
    )
    assert m[30, 50]


def test_global_origin_is_honoured() -> None:
    """The start is a global cell; the mask is in the patch's frame."""
    origin = (-100, 40)
    m = passable_mask(
        _wall_with_gap(9), origin, MODEL, [(origin[0] + 10, origin[1] + 30)],
        CFG.robot.radius - CELL / 2, CELL,
    )  # fmt: skip
    assert m.shape == (60, 60) and m[30, 50]


def test_a_robot_shut_in_a_pocket_does_not_call_the_rest_unreachable() -> None:
    """The robot ends in a pocket whose only way out the map draws 0.28 m wide (narrower than
    even the thinner disc); a frontier lies on the other side, where the run started. Seen from
    the robot alone it would be 'no passage' and the run complete; reached from the start it
    is a frontier the map may draw out of reach: the run is incomplete."""
    from hybridmap.exploration import GlobalExplorer
    from hybridmap.exploration.explorer import MAYBE_PASSABLE
    from hybridmap.planning.patch import PatchPlanner

    p = np.full((60, 80), FREE, np.float32)
    p[:, 50:52] = OCC
    p[28:32, 50:52] = FREE  # the 4-cell gap
    p[20:40, 0:8] = UNKNOWN  # unexplored, where the run began

    class _Dense:
        origin = (0, 0)

        def array(self) -> np.ndarray:
            return p

        def patch(self, at: tuple[int, int], w: int, h: int) -> np.ndarray:
            return _reader(p, (0, 0))(at, w)

    ex = GlobalExplorer(_Dense(), MODEL, CFG, lambda: 0.0)
    ex.first_xy = (20.5 * CELL, 30.5 * CELL)
    robot = (65, 30)
    planner = PatchPlanner(p, (0, 0), CELL, CFG, MODEL, None, robot, turn_penalty=False)
    ex.account_for_frontiers(planner, p, (0, 0))
    assert ex.unreachable and {f["reason"] for f in ex.unreachable} == {MAYBE_PASSABLE}
    assert ex.outcome == "incomplete"
    ex.first_xy = None  # the same, judged from the robot only
    ex.account_for_frontiers(planner, p, (0, 0))
    assert ex.outcome == "complete"
