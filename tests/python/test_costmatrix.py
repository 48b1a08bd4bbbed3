"""Costs among tour candidates on a dense map: the C++ cost matrix against the planner's own
searches, and the cache that searches again only from candidates that changed."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import _core
from hybridmap.costmatrix import CostCache, pairwise_costs
from hybridmap.tour import TourSolver

FREE, OCC = -2.0, 3.5  # log-odds well below p_free / above p_occupied
CELL = 0.07


def rooms(seed: int = 0) -> np.ndarray:
    """A 60 x 80 free patch with a wall across it (a door at its middle) and scattered clutter."""
    rng = np.random.default_rng(seed)
    a = np.full((60, 80), FREE, dtype=np.float32)
    a[:, 40] = OCC
    a[25:35, 40] = FREE
    a[rng.random(a.shape) < 0.01] = OCC
    return a


def planner(patch: np.ndarray, origin=(10, -5)) -> _core.LocalPlanner:
    params = _core.PlannerParams()
    params.robot_radius = 0.1
    return _core.LocalPlanner(patch, origin, CELL, params, None, _core.SensorModel())


def exact_row(patch, source, targets) -> np.ndarray:
    """Whole-patch search from `source`, read at `targets` (a fresh planner each time)."""
    pl = planner(patch)
    pl.search(tuple(source))
    return np.array([pl.cost(tuple(t)) for t in targets])


CANDS = {"a": (15, 0), "b": (30, 40), "c": (70, 10), "d": (85, 45), "e": (60, 30)}
ROBOT = (20, 20)


def test_pairwise_costs_equal_the_planners_own_searches():
    patch = rooms()
    pl = planner(patch)
    cells, found = _core.snap_to_traversable(pl, np.array(list(CANDS.values())), 3)
    assert found.all()
    m = pairwise_costs(pl, cells)
    for i, src in enumerate(cells):
        np.testing.assert_allclose(m[i], exact_row(patch, src, cells), rtol=1e-12)
    assert np.isfinite(m).all() and (np.diag(m) == 0).all()


def test_an_unchanged_candidate_set_runs_no_new_searches():
    patch = rooms()
    cache = CostCache()
    first = cache.update(planner(patch), ROBOT, CANDS)
    assert cache.searches == len(CANDS)
    again = cache.update(planner(patch), (22, 21), CANDS)
    assert cache.searches == len(CANDS)
    np.testing.assert_array_equal(first.matrix, again.matrix)
    np.testing.assert_allclose(again.start, exact_row(patch, (22, 21), again.cells))


def test_the_robots_own_search_gives_the_same_start_costs():
    patch = rooms()
    pl = planner(patch)
    pl.search(ROBOT)
    given = CostCache().update(planner(patch), ROBOT, CANDS, robot_costs=np.asarray(pl.costs()))
    searched = CostCache().update(planner(patch), ROBOT, CANDS)
    np.testing.assert_array_equal(given.start, searched.start)
    assert np.isfinite(given.start).sum() >= 4


def test_a_new_candidate_is_one_search_and_reads_both_ways_from_its_row():
    patch = rooms()
    cache = CostCache()
    cache.update(planner(patch), ROBOT, CANDS)
    more = dict(CANDS, f=(50, 50))
    out = cache.update(planner(patch), ROBOT, more)
    assert cache.searches == len(CANDS) + 1
    f = out.ids.index("f")
    row = exact_row(patch, out.cells[f], out.cells)
    np.testing.assert_allclose(out.matrix[f], row)
    np.testing.assert_allclose(out.matrix[:, f], row)


def test_moved_flagged_and_aged_candidates_are_searched_again_removed_ones_forgotten():
    patch = rooms()
    cache = CostCache(max_age=3)
    cache.update(planner(patch), ROBOT, CANDS)
    moved = dict(CANDS, a=(16, 2))
    cache.update(planner(patch), ROBOT, moved, changed=["c"])
    assert cache.searches == len(CANDS) + 2  # a moved, c flagged
    del moved["b"]
    cache.update(planner(patch), ROBOT, moved)
    assert "b" not in cache.rows and cache.searches == len(CANDS) + 2
    cache.update(planner(patch), ROBOT, moved)  # d and e were searched 3 updates ago
    assert cache.searches == len(CANDS) + 4


def test_a_candidate_with_no_traversable_cell_near_is_unreachable_and_dropped_by_the_tour():
    patch = rooms()
    patch[5:26, 52:70] = OCC  # candidate "c" (row 15, column 60) sits deep inside an obstacle
    out = CostCache(snap_radius=2).update(planner(patch), ROBOT, CANDS)
    c = out.ids.index("c")
    assert not out.found[c] and np.isinf(out.start[c])
    tour = TourSolver().solve(out.ids, out.start, out.matrix)
    assert tour.dropped == ("c",) and sorted(tour.order) == ["a", "b", "d", "e"]


def test_a_changed_map_is_seen_by_the_flagged_rows():
    patch = rooms()
    cache = CostCache()
    before = cache.update(planner(patch), ROBOT, CANDS)
    closed = patch.copy()
    closed[:, 40] = OCC  # the door closes: the two sides are cut apart
    after = cache.update(planner(closed), ROBOT, CANDS, changed=CANDS.keys())
    a, d = before.ids.index("a"), before.ids.index("d")
    assert np.isfinite(before.matrix[a, d]) and np.isinf(after.matrix[a, d])


def test_bad_cache_parameters_are_named():
    with pytest.raises(ValueError, match="snap_radius"):
        CostCache(snap_radius=-1)
    with pytest.raises(ValueError, match="max_age"):
        CostCache(max_age=0)
