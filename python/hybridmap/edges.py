"""Grid-edge geometry, written once for the Python side (the C++ side's is ``Edge`` in types.hpp).

A grid of the super grid has four edges. They are spelled by letter, in the C++ detector's order:
``N`` is the +y edge (local row N-1), ``E`` the +x edge (local column N-1), ``S`` the -y edge
(local row 0) and ``W`` the -x edge (local column 0). Crossing edge ``e`` of grid (ix, iy) leads
to grid (ix, iy) + ``edge_step(e)``, whose edge ``opposite_edge(e)`` faces it.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "EDGES",
    "along_axis",
    "as_grid_key",
    "edge_between",
    "edge_letter",
    "edge_step",
    "neighbour_key",
    "opposite_edge",
]

#: Edge letters in the detector's order: North (+y, local row N-1), East (+x), South, West.
EDGES: tuple[str, ...] = ("N", "E", "S", "W")
_EDGE_NAMES = {
    "N": "N", "NORTH": "N",
    "E": "E", "EAST": "E",
    "S": "S", "SOUTH": "S",
    "W": "W", "WEST": "W",
}  # fmt: skip
_OPPOSITE = {"N": "S", "S": "N", "E": "W", "W": "E"}
_STEP = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}
_EDGE_OF_STEP = {step: edge for edge, step in _STEP.items()}


def edge_letter(edge: Any) -> str:
    """Normalises an edge given as 'N'/'north'/'NORTH', an enum with ``.name``, or 'Edge.NORTH'.

    Raises ``ValueError`` naming the value and the accepted spellings otherwise.
    """
    name = getattr(edge, "name", edge)
    if isinstance(name, str):
        letter = _EDGE_NAMES.get(name.rsplit(".", 1)[-1].strip().upper())
        if letter is not None:
            return letter
    raise ValueError(
        f"edge = {edge!r} is invalid; accepted: one of N, E, S, W (or NORTH, EAST, SOUTH, WEST)"
    )


def opposite_edge(edge: Any) -> str:
    """The edge of the adjacent grid that faces ``edge`` (N <-> S, E <-> W)."""
    return _OPPOSITE[edge_letter(edge)]


def edge_step(edge: Any) -> tuple[int, int]:
    """(dx, dy) across ``edge``, in grid keys and in cells: N (0, 1), E (1, 0), S (0, -1), W (-1, 0).

    It is also the edge's outward unit normal in the world frame.
    """
    return _STEP[edge_letter(edge)]


def along_axis(edge: Any) -> int:
    """The axis a gateway's ``first``/``last`` run along: 0 (x) for N/S, 1 (y) for E/W."""
    return 0 if edge_letter(edge) in ("N", "S") else 1


def as_grid_key(key: Any) -> tuple[int, int]:
    """A grid key as a tuple of two Python ints (accepts tuples, lists, objects with ix/iy)."""
    if hasattr(key, "ix") and hasattr(key, "iy"):
        return (int(key.ix), int(key.iy))
    try:
        ix, iy = key
        if int(ix) != ix or int(iy) != iy:
            raise TypeError
        return (int(ix), int(iy))
    except (TypeError, ValueError):
        raise ValueError(
            f"grid key = {key!r} is invalid; accepted: a pair of integers (ix, iy)"
        ) from None


def neighbour_key(key: Any, edge: Any) -> tuple[int, int]:
    """The grid across ``edge`` of grid ``key``: North of (ix, iy) is (ix, iy + 1), etc."""
    ix, iy = as_grid_key(key)
    dx, dy = edge_step(edge)
    return (ix + dx, iy + dy)


def edge_between(key: Any, other: Any) -> str:
    """The edge of grid ``key`` that grid ``other`` lies across.

    Raises ``ValueError`` unless the two grids share an edge.
    """
    (ix, iy), (jx, jy) = as_grid_key(key), as_grid_key(other)
    edge = _EDGE_OF_STEP.get((jx - ix, jy - iy))
    if edge is None:
        raise ValueError(
            f"grids {key!r} and {other!r} are invalid; accepted: two grids sharing an edge"
        )
    return edge
