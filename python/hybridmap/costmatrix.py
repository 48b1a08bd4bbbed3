"""Travel costs among tour candidates on one dense map (DESIGN §7: the global tour, FUEL-like).

A tour needs the robot -> candidate costs and the candidate x candidate matrix. The first is one
search from the robot; the matrix costs one search per candidate (C++ ``cost_matrix``: each
Dijkstra stops once every candidate's cost is final). As FUEL (Zhou et al., RA-L 2021) does with
its frontier viewpoints, :class:`CostCache` keeps each candidate's row by id and searches again
only from candidates that are new, moved, flagged as changed, or older than ``max_age`` updates.

Kept rows were measured on an older map: a wall seen since may make them too cheap (FUEL accepts
the same). A pair of candidates is read from the fresher of its two rows, as if costs were
symmetric (they nearly are: a step is charged by the cell it enters, and a search's start has no
heading); pairs whose rows were both searched in the same update keep both directions exactly.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from . import _core


def pairwise_costs(
    planner: _core.LocalPlanner, sources: np.ndarray, targets: np.ndarray | None = None
) -> np.ndarray:
    """(len(sources), len(targets)) least costs from each source cell to each target cell (global
    cells (k, 2); targets default to the sources); inf where unreachable or outside the patch.
    The planner's last search is left as it was."""
    src = np.asarray(sources, dtype=np.int64).reshape(-1, 2)
    tgt = src if targets is None else np.asarray(targets, dtype=np.int64).reshape(-1, 2)
    return np.asarray(_core.cost_matrix(planner, src, tgt), dtype=np.float64)


@dataclass(frozen=True)
class CandidateCosts:
    """What a tour solver needs, for the candidates in the order they were given."""

    ids: list[Hashable]
    cells: np.ndarray  #: (k, 2) the cells the costs are measured at (snapped to traversable)
    found: np.ndarray  #: (k,) bool: a traversable cell was found near the candidate
    start: np.ndarray  #: (k,) robot -> candidate
    matrix: np.ndarray  #: (k, k) candidate -> candidate, 0 on the diagonal


@dataclass
class _Row:
    cell: tuple[int, int]  # the candidate's cell as given (the key for "moved")
    tick: int  # the update that searched it
    costs: dict[Hashable, float] = field(default_factory=dict)


class CostCache:
    """Candidate x candidate travel costs kept by candidate id between updates.

    ``snap_radius``: cells within which a candidate moves to a traversable cell (0 = as given).
    ``max_age``: a row is searched again after this many updates (None = only when it changes).
    ``tolerance``: a candidate counts as moved when its cell is more than this many cells (in x
    or y) from the one its row was searched at.
    ``searches`` counts the Dijkstra searches run from candidates (the robot's not included)."""

    def __init__(
        self, snap_radius: int = 3, max_age: int | None = None, tolerance: int = 0
    ) -> None:
        if snap_radius < 0:
            raise ValueError(f"snap_radius = {snap_radius!r} is invalid; accepted: >= 0 cells")
        if max_age is not None and max_age < 1:
            raise ValueError(f"max_age = {max_age!r} is invalid; accepted: None or >= 1")
        if tolerance < 0:
            raise ValueError(f"tolerance = {tolerance!r} is invalid; accepted: >= 0 cells")
        self.snap_radius = snap_radius
        self.max_age = max_age
        self.tolerance = tolerance
        self.rows: dict[Hashable, _Row] = {}
        self.tick = 0
        self.searches = 0

    def _stale(
        self, ids: list[Hashable], raw: np.ndarray, found: np.ndarray, changed: set[Hashable]
    ) -> list[int]:
        """Candidates to search from: new, moved, flagged, too old, or newly traversable."""
        out = []
        for i, v in enumerate(ids):
            row = self.rows.get(v)
            cell = (int(raw[i, 0]), int(raw[i, 1]))
            old = (
                self.max_age is not None
                and row is not None
                and self.tick - row.tick >= self.max_age
            )
            moved = row is not None and (
                max(abs(row.cell[0] - cell[0]), abs(row.cell[1] - cell[1])) > self.tolerance
            )
            if row is None or moved or v in changed or old:
                out.append(i)
            elif found[i] and not row.costs:
                out.append(i)
        return out

    def update(
        self,
        planner: _core.LocalPlanner,
        robot_cell: tuple[int, int],
        candidates: Mapping[Hashable, tuple[int, int]],
        changed: Iterable[Hashable] = (),
        robot_costs: np.ndarray | None = None,
    ) -> CandidateCosts:
        """Costs for `candidates` (id -> global cell) on the planner's current map, searching
        only from stale rows. The planner's last search is left as it was.

        robot_costs: the costs of a search from the robot over the same patch (e.g.
        ``PatchPlanner.costs``), read at the candidates instead of searching once more."""
        self.tick += 1
        ids = list(candidates)
        raw = np.asarray([candidates[v] for v in ids], dtype=np.int64).reshape(-1, 2)
        cells, found = _core.snap_to_traversable(planner, raw, self.snap_radius)
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        found = np.asarray(found, dtype=bool)
        self.rows = {v: r for v, r in self.rows.items() if v in candidates}
        stale = self._stale(ids, raw, found, set(changed))
        searched = [i for i in stale if found[i]]
        block = pairwise_costs(planner, cells[searched], cells)
        self.searches += len(searched)
        for i in stale:
            self.rows[ids[i]] = _Row((int(raw[i, 0]), int(raw[i, 1])), self.tick)
        for r, i in enumerate(searched):
            self.rows[ids[i]].costs = dict(zip(ids, block[r].tolist()))
        start = self._start(planner, robot_cell, cells, robot_costs)
        start[~found] = np.inf
        return CandidateCosts(ids, cells, found, start, self._matrix(ids))

    @staticmethod
    def _start(
        planner: _core.LocalPlanner,
        robot_cell: tuple[int, int],
        cells: np.ndarray,
        robot_costs: np.ndarray | None,
    ) -> np.ndarray:
        if robot_costs is None:
            row: np.ndarray = pairwise_costs(planner, np.asarray([robot_cell]), cells)[0]
            return row
        ox, oy = planner.origin
        cx, cy = cells[:, 0] - ox, cells[:, 1] - oy
        h, w = robot_costs.shape
        ok = (cx >= 0) & (cy >= 0) & (cx < w) & (cy < h)
        out = np.full(len(cells), np.inf)
        out[ok] = robot_costs[cy[ok], cx[ok]]
        return out

    def _matrix(self, ids: list[Hashable]) -> np.ndarray:
        """Each pair from the fresher of its two rows (a tie: each direction from its own row);
        inf for pairs with no searched row (candidates without a traversable cell)."""
        k = len(ids)
        m = np.full((k, k), np.inf)
        rows = [self.rows[v] for v in ids]
        for i, a in enumerate(rows):
            for j, b in enumerate(rows):
                if i == j:
                    m[i, j] = 0.0
                elif ids[j] in a.costs and (a.tick >= b.tick or ids[i] not in b.costs):
                    m[i, j] = a.costs[ids[j]]
                elif ids[i] in b.costs:
                    m[i, j] = b.costs[ids[i]]
        return m
