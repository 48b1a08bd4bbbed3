"""Ordering exploration candidates as an open travelling-salesman path (DESIGN §7, strategy
``tour``), with a real solver, re-solved only when the candidate set changes and with hysteresis.

The problem: the robot stands at a start node; candidates (frontier clusters, unexplored gateways)
are visited once each, in the order of least total travel cost, and the path ends at the last
candidate (no return). Costs come as a start -> candidate vector and a candidate x candidate matrix
(metres, symmetric or not).

* **Solvers.** OR-Tools routing (default): one vehicle from the start node to a dummy end node
  that every candidate reaches at zero cost, PATH_CHEAPEST_ARC then a greedy descent of local
  search, with the TSP-opt operator (dynamic programming over sub-chains) on small sets. Or LKH-3
  through elkai (the ``lkh`` extra; LKH is licensed for non-commercial use only): the same open
  path as an asymmetric tour over start, candidates and the dummy.
  Neither uses a clock: the same input always gives the same order.
* **Unreachable.** A candidate whose start cost is +inf is dropped (listed in ``Tour.dropped``).
  An +inf between two kept candidates becomes start[i] + start[j]: the trip back by the robot's
  position and on, exact when costs are symmetric, an upper bound when they obey the triangle
  inequality.
* **Information gain.** The objective stays a pure path length, as in TARE's and FUEL's tours:
  weighting it by gain would make it a prize-collecting problem whose tour changes with every
  gain estimate. Gains only prune: candidates with gain below ``min_gain`` are dropped.
* **Hysteresis.** :meth:`TourSolver.update` keeps the previous order while the set of candidate
  ids is unchanged (no solver call). When it changes, the previous order minus the removed ids,
  with each new id put at its cheapest position, is kept unless a fresh solve is shorter than
  ``improve_factor`` times it.
"""

from __future__ import annotations

import importlib.util
import itertools
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np

from .config import ConfigError

_BOOL_FALSE, _BOOL_TRUE = 2, 3  # ortools.util.optional_boolean_pb2.OptionalBoolean
# OR-Tools operators for pickups, optional nodes, several routes and time-limited LNS: none apply
# to one mandatory path, and the LNS ones stop on a clock, which would break determinism.
_UNUSED_OPERATORS = (
    "use_relocate_pair",
    "use_light_relocate_pair",
    "use_exchange_pair",
    "use_relocate_subtrip",
    "use_exchange_subtrip",
    "use_make_active",
    "use_make_inactive",
    "use_make_chain_inactive",
    "use_swap_active",
    "use_shortest_path_swap_active",
    "use_swap_active_chain",
    "use_shortest_path_two_opt",
    "use_cross",
    "use_global_cheapest_insertion_path_lns",
    "use_local_cheapest_insertion_path_lns",
    "use_relocate_path_global_cheapest_insertion_insert_unperformed",
    "use_global_cheapest_insertion_visit_types_lns",
    "use_local_cheapest_insertion_visit_types_lns",
)


@dataclass(frozen=True)
class TourParams:
    """How tours are solved and when a new one replaces the previous one."""

    #: A fresh order replaces the kept one only if it costs < improve_factor * the kept one's
    #: cost (0 < f <= 1; 1 = any shorter one, 0.9 = at least 10 % shorter).
    improve_factor: float = 0.9
    #: "ortools" (routing library) or "lkh" (LKH-3 through elkai).
    backend: str = "ortools"
    #: Integer solver units per cost unit: metres to millimetres. Orders are optimal for the
    #: rounded costs, so within (n + 1) / (2 * scale) of the optimum of the given ones.
    scale: float = 1000.0
    #: OR-Tools: sets of up to this many candidates add the TSP-opt operator (exact on
    #: sub-chains; with it every set of <= 8 matched brute force, see bench/bench_tour.py).
    tsp_opt_max: int = 16
    #: OR-Tools: > 0 continues with guided local search for this many solutions (a count, not
    #: a clock, so results stay deterministic); 0 stops at the first local optimum.
    gls_solutions: int = 0
    #: LKH: independent runs (more = better tours, linearly slower). 10, elkai's own default: with
    #: one run, 2 of 2 408 random sets of 5 - 8 candidates got a longer path than brute force
    #: (the forbidden arcs of the open-path transform); with 10, none.
    lkh_runs: int = 10
    #: With gains given, candidates of gain below this are dropped.
    min_gain: float = 0.0

    def validate(self) -> None:
        if not 0.0 < self.improve_factor <= 1.0:
            raise ConfigError(
                f"improve_factor = {self.improve_factor!r} is invalid; accepted: 0 < f <= 1"
            )
        if self.backend not in ("ortools", "lkh"):
            raise ConfigError(f"backend = {self.backend!r} is invalid; accepted: ortools, lkh")
        if not self.scale > 0.0 or not np.isfinite(self.scale):
            raise ConfigError(f"scale = {self.scale!r} is invalid; accepted: a finite number > 0")
        for name in ("tsp_opt_max", "gls_solutions"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} = {getattr(self, name)!r} is invalid; accepted: >= 0")
        if self.lkh_runs < 1:
            raise ConfigError(f"lkh_runs = {self.lkh_runs!r} is invalid; accepted: >= 1")
        if self.backend == "lkh" and importlib.util.find_spec("elkai") is None:
            raise ConfigError(
                "backend = 'lkh' needs the elkai package (pip install 'hybridmap[lkh]'); "
                "accepted without it: ortools"
            )


@dataclass(frozen=True)
class Tour:
    """An open path from the robot through candidates, and how it was obtained."""

    order: tuple[Hashable, ...]  #: candidate ids in visiting order
    cost: float  #: start -> order[0] plus the steps between them (after the inf rule)
    dropped: tuple[Hashable, ...] = ()  #: ids left out: unreachable from the start or low gain
    solved: bool = False  #: the solver ran in this call
    kept: bool = False  #: the previous order (adapted to the new set) was kept


def path_cost(order: Sequence[int], start: np.ndarray, costs: np.ndarray) -> float:
    """start[order[0]] + sum of costs[a, b] along consecutive pairs; 0 for an empty order."""
    if len(order) == 0:
        return 0.0
    idx = np.asarray(order, dtype=np.int64)
    return float(start[idx[0]] + costs[idx[:-1], idx[1:]].sum())


def brute_force_order(start: np.ndarray, costs: np.ndarray) -> list[int]:
    """The least-cost open path by enumeration (n! orders; a reference for small n only)."""
    n = len(start)
    best: tuple[float, tuple[int, ...]] = (np.inf, tuple(range(n)))
    for perm in itertools.permutations(range(n)):
        c = path_cost(perm, start, costs)
        if c < best[0]:
            best = (c, perm)
    return list(best[1])


def nearest_neighbour_order(start: np.ndarray, costs: np.ndarray) -> list[int]:
    """Greedy order: always the cheapest unvisited candidate next (what a greedy explorer does)."""
    n = len(start)
    left = np.ones(n, dtype=bool)
    order: list[int] = []
    row = start
    for _ in range(n):
        k = int(np.argmin(np.where(left, row, np.inf)))
        order.append(k)
        left[k] = False
        row = costs[k]
    return order


def _check_inputs(
    ids: Sequence[Hashable], start: np.ndarray, costs: np.ndarray, gains: np.ndarray | None
) -> None:
    n = len(ids)
    if len(set(ids)) != n:
        raise ValueError(f"candidate ids {list(ids)!r} repeat; accepted: distinct ids")
    if start.shape != (n,):
        raise ValueError(f"start costs have shape {start.shape}; accepted: ({n},) for {n} ids")
    if costs.shape != (n, n):
        raise ValueError(f"cost matrix has shape {costs.shape}; accepted: ({n}, {n})")
    if gains is not None and gains.shape != (n,):
        raise ValueError(f"gains have shape {gains.shape}; accepted: ({n},)")
    if np.isnan(start).any() or np.isnan(costs).any() or (start < 0).any() or (costs < 0).any():
        raise ValueError("costs must be >= 0 or +inf; got NaN or a negative value")


def prepare(
    ids: Sequence[Hashable],
    start_costs: np.ndarray,
    costs: np.ndarray,
    gains: np.ndarray | None = None,
    min_gain: float = 0.0,
) -> tuple[list[Hashable], np.ndarray, np.ndarray, list[Hashable]]:
    """(kept ids, their start costs, their finite cost matrix, dropped ids) under the module's
    rules for +inf and for gains."""
    start = np.asarray(start_costs, dtype=np.float64).reshape(-1)
    mat = np.asarray(costs, dtype=np.float64)
    gain = None if gains is None else np.asarray(gains, dtype=np.float64).reshape(-1)
    _check_inputs(ids, start, mat, gain)
    keep = np.isfinite(start)
    if gain is not None:
        keep &= gain >= min_gain
    idx = np.flatnonzero(keep)
    s = start[idx]
    c = mat[np.ix_(idx, idx)]
    c = np.where(np.isfinite(c), c, s[:, None] + s[None, :])
    np.fill_diagonal(c, 0.0)
    return [ids[i] for i in idx.tolist()], s, c, [ids[i] for i in np.flatnonzero(~keep).tolist()]


def _integer_costs(start: np.ndarray, costs: np.ndarray, scale: float) -> np.ndarray:
    """(n + 2)-node integer matrix: node 0 = the robot, 1..n = candidates, n + 1 = the end.
    Every candidate reaches the end at zero cost; arcs into the robot are never used."""
    n = len(start)
    cap = float(2**50 // (n + 2))  # any path's sum stays far inside int64
    a = np.zeros((n + 2, n + 2), dtype=np.int64)
    a[0, 1 : n + 1] = np.minimum(np.rint(start * scale), cap)
    a[1 : n + 1, 1 : n + 1] = np.minimum(np.rint(costs * scale), cap)
    return a


def solve_ortools(start: np.ndarray, costs: np.ndarray, params: TourParams) -> list[int]:
    """Open path over all candidates by OR-Tools routing (see the module's notes)."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = len(start)
    manager = pywrapcp.RoutingIndexManager(n + 2, 1, [0], [n + 1])
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix(_integer_costs(start, costs, params.scale).tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    search = pywrapcp.DefaultRoutingSearchParameters()
    search.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    meta = routing_enums_pb2.LocalSearchMetaheuristic
    if params.gls_solutions > 0:
        search.local_search_metaheuristic = meta.GUIDED_LOCAL_SEARCH
        search.solution_limit = params.gls_solutions
    else:
        search.local_search_metaheuristic = meta.GREEDY_DESCENT
    ops = search.local_search_operators
    for name in _UNUSED_OPERATORS:
        setattr(ops, name, _BOOL_FALSE)
    ops.use_tsp_opt = _BOOL_TRUE if n <= params.tsp_opt_max else _BOOL_FALSE
    solution = routing.SolveWithParameters(search)
    if solution is None:
        raise RuntimeError(
            f"OR-Tools found no path over {n} candidates (status {routing.status()})"
        )
    order: list[int] = []
    node = solution.Value(routing.NextVar(routing.Start(0)))
    while not routing.IsEnd(node):
        order.append(manager.IndexToNode(node) - 1)
        node = solution.Value(routing.NextVar(node))
    return order


# LKH keeps costs in C ints after multiplying them by its PRECISION (100): the forbidding cost
# must stay below this, or its gains overflow (an assertion aborts the process).
_LKH_MAX_COST = 10**7


def solve_lkh(start: np.ndarray, costs: np.ndarray, params: TourParams) -> list[int]:
    """Open path by LKH-3 (elkai): an asymmetric tour robot -> candidates -> end -> robot where
    every other arc out of the end and into the robot is forbidden by a cost no tour pays.

    Costs are scaled down from ``params.scale`` where needed to keep that cost below
    _LKH_MAX_COST (coarser rounding on large maps: 1 km arcs with 80 candidates, 8 mm)."""
    import elkai

    n = len(start)
    longest = max(float(start.max()), float(costs.max()), 1e-9)
    scale = min(params.scale, (_LKH_MAX_COST - 1) / ((n + 1) * longest))
    a = _integer_costs(start, costs, scale)
    forbid = (n + 1) * int(a.max()) + 1  # more than any path of n + 1 allowed arcs
    a[n + 1, :] = forbid
    a[:, 0] = forbid
    a[n + 1, 0] = 0
    a[0, n + 1] = forbid
    np.fill_diagonal(a, 0)
    tour = elkai.DistanceMatrix(a.tolist()).solve_tsp(runs=params.lkh_runs)[:-1]
    k = tour.index(0)
    tour = tour[k:] + tour[:k]
    return [v - 1 for v in tour[1:] if v != n + 1]


def cheapest_insertion(
    order: list[int], new: Sequence[int], start: np.ndarray, costs: np.ndarray
) -> list[int]:
    """`order` with each of `new` (in turn) put where it adds the least cost to the open path;
    the earliest such position on ties."""
    out = list(order)
    for v in new:
        if not out:
            out = [v]
            continue
        o = np.asarray(out, dtype=np.int64)
        first = start[v] + costs[v, o[0]] - start[o[0]]
        middle = costs[o[:-1], v] + costs[v, o[1:]] - costs[o[:-1], o[1:]]
        last = costs[o[-1], v]
        deltas = np.concatenate(([first], middle, [last]))
        out.insert(int(np.argmin(deltas)), v)
    return out


class TourSolver:
    """Keeps a tour over the current candidates; re-solves only when their set changes.

    ``solver_calls`` counts the calls to the backend (sets of 0-2 candidates need none)."""

    def __init__(self, params: TourParams | None = None) -> None:
        self.params = params if params is not None else TourParams()
        self.params.validate()
        self.order: tuple[Hashable, ...] = ()
        self.solver_calls = 0

    def reset(self) -> None:
        """Forget the previous order (the next update solves afresh)."""
        self.order = ()

    def _order(self, start: np.ndarray, costs: np.ndarray) -> list[int]:
        n = len(start)
        if n <= 1:
            return list(range(n))
        if n == 2:
            two = (start[0] + costs[0, 1], start[1] + costs[1, 0])
            return [0, 1] if two[0] <= two[1] else [1, 0]
        self.solver_calls += 1
        if self.params.backend == "lkh":
            return solve_lkh(start, costs, self.params)
        return solve_ortools(start, costs, self.params)

    def solve(
        self,
        ids: Sequence[Hashable],
        start_costs: np.ndarray,
        costs: np.ndarray,
        gains: np.ndarray | None = None,
    ) -> Tour:
        """A fresh tour, ignoring and not changing the kept order."""
        kept, s, c, dropped = prepare(ids, start_costs, costs, gains, self.params.min_gain)
        order = self._order(s, c)
        return Tour(
            tuple(kept[i] for i in order), path_cost(order, s, c), tuple(dropped), len(kept) > 2
        )

    def update(
        self,
        ids: Sequence[Hashable],
        start_costs: np.ndarray,
        costs: np.ndarray,
        gains: np.ndarray | None = None,
    ) -> Tour:
        """The tour over the current candidates, with hysteresis (see the module's notes).

        ids: distinct candidate ids; start_costs[i]: robot -> ids[i]; costs[i, j]: ids[i] -> ids[j];
        gains[i] (optional): ids[i]'s information gain, only for ``min_gain``."""
        kept, s, c, dropped = prepare(ids, start_costs, costs, gains, self.params.min_gain)
        pos = {v: i for i, v in enumerate(kept)}
        previous = [pos[v] for v in self.order if v in pos]
        if len(previous) == len(kept) and len(self.order) == len(kept):
            self.order = tuple(kept[i] for i in previous)
            return Tour(self.order, path_cost(previous, s, c), tuple(dropped), kept=True)
        was = set(previous)
        carried = cheapest_insertion(previous, [i for i in range(len(kept)) if i not in was], s, c)
        fresh = self._order(s, c)
        solved = len(kept) > 2
        fresh_cost, carried_cost = path_cost(fresh, s, c), path_cost(carried, s, c)
        keep_old = bool(previous) and not fresh_cost < self.params.improve_factor * carried_cost
        chosen, cost = (carried, carried_cost) if keep_old else (fresh, fresh_cost)
        self.order = tuple(kept[i] for i in chosen)
        return Tour(self.order, cost, tuple(dropped), solved, keep_old)
