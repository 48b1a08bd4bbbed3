"""The tour solver (DESIGN §7, strategy `tour`): every candidate once, optimal on small sets,
deterministic, re-solved only when the candidate set changes, with hysteresis."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from hybridmap.config import ConfigError
from hybridmap.tour import (
    TourParams,
    TourSolver,
    brute_force_order,
    cheapest_insertion,
    path_cost,
    prepare,
)

BACKENDS = ["ortools", "lkh"]


def euclidean_instance(seed: int, n: int, asymmetric: bool = False):
    """Robot at point 0, candidates at points 1..n (metres); optionally a random asymmetric part."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 30.0, (n + 1, 2))
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    if asymmetric:
        d = d + rng.uniform(0.0, 5.0, d.shape)
        np.fill_diagonal(d, 0.0)
    return d[0, 1:].copy(), d[1:, 1:].copy()


def rounding_slack(n: int, scale: float = 1000.0) -> float:
    """Solvers see costs rounded to 1 / scale: an order optimal for them is within this of the
    true optimum (n + 1 arcs, each off by at most half a unit)."""
    return (n + 1) / scale


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(0, 30), asym=st.booleans())
def test_tour_visits_every_candidate_exactly_once(backend, seed, n, asym):
    s, c = euclidean_instance(seed, n, asym)
    ids = [f"c{i}" for i in range(n)]
    tour = TourSolver(TourParams(backend=backend)).solve(ids, s, c)
    assert sorted(tour.order) == sorted(ids)


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(1, 8), asym=st.booleans())
@example(seed=262143, n=6, asym=False)  # LKH with one run missed the optimum here
def test_tour_cost_equals_the_brute_force_optimum_on_small_sets(backend, seed, n, asym):
    s, c = euclidean_instance(seed, n, asym)
    tour = TourSolver(TourParams(backend=backend)).solve(list(range(n)), s, c)
    best = path_cost(brute_force_order(s, c), s, c)
    assert tour.cost == pytest.approx(path_cost(list(tour.order), s, c))
    assert tour.cost <= best + rounding_slack(n)


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_candidate_is_the_tour_and_two_need_no_solver(backend):
    solver = TourSolver(TourParams(backend=backend))
    assert solver.solve(["a"], np.array([4.0]), np.zeros((1, 1))).order == ("a",)
    assert solver.solve([], np.zeros(0), np.zeros((0, 0))).order == ()
    two = solver.solve(["a", "b"], np.array([5.0, 1.0]), np.array([[0.0, 3.0], [3.0, 0.0]]))
    assert two.order == ("b", "a")
    assert solver.solver_calls == 0


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 40))
def test_the_same_input_gives_the_same_order(backend, seed, n):
    s, c = euclidean_instance(seed, n, asymmetric=seed % 2 == 1)
    ids = list(range(n))
    a = TourSolver(TourParams(backend=backend)).solve(ids, s, c)
    b = TourSolver(TourParams(backend=backend)).solve(ids, s, c)
    assert a.order == b.order


def test_an_unchanged_set_keeps_the_order_without_calling_the_solver():
    s, c = euclidean_instance(3, 12)
    ids = [f"f{i}" for i in range(12)]
    solver = TourSolver()
    first = solver.update(ids, s, c)
    assert solver.solver_calls == 1 and first.solved
    # The robot moved: new start costs, the same candidates (given in another order).
    rng = np.random.default_rng(0)
    perm = rng.permutation(12)
    again = solver.update([ids[i] for i in perm], rng.uniform(0, 40, 12), c[np.ix_(perm, perm)])
    assert again.order == first.order
    assert again.kept and not again.solved
    assert solver.solver_calls == 1


def test_removed_candidates_disappear_and_the_rest_keep_their_order():
    s, c = euclidean_instance(5, 10)
    ids = list(range(10))
    solver = TourSolver(TourParams(improve_factor=1e-9))  # never replace the kept order
    first = solver.update(ids, s, c)
    gone = {first.order[0], first.order[4]}
    left = [i for i in ids if i not in gone]
    tour = solver.update(left, s[left], c[np.ix_(left, left)])
    assert tour.kept
    assert tour.order == tuple(v for v in first.order if v not in gone)


def test_a_new_candidate_goes_to_its_cheapest_position_under_hysteresis():
    # On a line: robot at 0, candidates at 1, 2, 4; a new one at 3 belongs between 2 and 4.
    x = {"a": 1.0, "b": 2.0, "d": 4.0, "c": 3.0}

    def costs(names):
        p = np.array([x[v] for v in names])
        return p.copy(), np.abs(p[:, None] - p[None, :])

    solver = TourSolver(TourParams(improve_factor=1e-9))
    assert solver.update(["a", "b", "d"], *costs(["a", "b", "d"])).order == ("a", "b", "d")
    tour = solver.update(["a", "b", "d", "c"], *costs(["a", "b", "d", "c"]))
    assert tour.order == ("a", "b", "c", "d")


def test_a_clearly_shorter_fresh_tour_replaces_the_kept_one():
    # On a line: b -> a was solved with the robot at 20; back at 0, c at 30 appears. Inserting c
    # gives c, b, a (50 m); a fresh solve gives a, b, c (30 m) and replaces it when 30 < f * 50.
    x = {"a": 10.0, "b": 20.0, "c": 30.0}

    def costs(names, robot):
        p = np.array([x[v] for v in names])
        return np.abs(p - robot), np.abs(p[:, None] - p[None, :])

    for factor, expect_kept, expect in (
        (0.9, False, ("a", "b", "c")),
        (0.5, True, ("c", "b", "a")),
    ):
        solver = TourSolver(TourParams(improve_factor=factor))
        assert solver.update(["a", "b"], *costs(["a", "b"], 20.0)).order == ("b", "a")
        tour = solver.update(["a", "b", "c"], *costs(["a", "b", "c"], 0.0))
        assert (tour.kept, tour.order) == (expect_kept, expect)
        assert solver.order == expect


def test_candidates_unreachable_from_the_start_are_dropped():
    s = np.array([1.0, np.inf, 2.0, 3.0])
    c = np.full((4, 4), 1.0)
    np.fill_diagonal(c, 0.0)
    tour = TourSolver().solve(["a", "b", "c", "d"], s, c)
    assert "b" not in tour.order and tour.dropped == ("b",)
    assert sorted(tour.order) == ["a", "c", "d"]


def test_inf_between_reachable_candidates_goes_back_by_the_robot():
    s = np.array([1.0, 2.0])
    c = np.array([[0.0, np.inf], [5.0, 0.0]])
    _, _, m, _ = prepare(["a", "b"], s, c)
    assert m[0, 1] == 3.0 and m[1, 0] == 5.0


def test_low_gain_candidates_are_pruned():
    s, c = euclidean_instance(2, 5)
    tour = TourSolver(TourParams(min_gain=1.0)).solve(
        list("abcde"), s, c, gains=np.array([2.0, 0.5, 1.0, 0.0, 3.0])
    )
    assert sorted(tour.order) == ["a", "c", "e"] and sorted(tour.dropped) == ["b", "d"]


def test_cheapest_insertion_adds_where_the_path_grows_least():
    p = np.array([0.0, 10.0, 5.0])  # candidate positions on a line, robot at 0
    s, c = np.abs(p), np.abs(p[:, None] - p[None])
    assert cheapest_insertion([0, 1], [2], s, c) == [0, 2, 1]


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="shape"):
        TourSolver().solve(["a", "b"], np.zeros(3), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="repeat"):
        TourSolver().solve(["a", "a"], np.zeros(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="NaN or a negative"):
        TourSolver().solve(["a"], np.array([-1.0]), np.zeros((1, 1)))
    with pytest.raises(ConfigError, match="improve_factor"):
        TourSolver(TourParams(improve_factor=0.0))
    with pytest.raises(ConfigError, match="backend"):
        TourSolver(TourParams(backend="greedy"))
