"""The Python edge helpers agree with the C++ Edge (types.hpp) they mirror."""

from __future__ import annotations

import pytest

from hybridmap import _core
from hybridmap.edges import (
    EDGES,
    along_axis,
    edge_between,
    edge_letter,
    edge_step,
    neighbour_key,
    opposite_edge,
)


def test_letters_steps_and_opposites_match_the_core() -> None:
    for letter, name in zip(EDGES, ("NORTH", "EAST", "SOUTH", "WEST")):
        core = getattr(_core.Edge, name)
        assert int(core) == EDGES.index(letter)  # the detector's order
        assert edge_letter(core) == letter
        assert edge_step(letter) == tuple(core.step)
        assert opposite_edge(letter) == edge_letter(core.opposite)


def test_stepping_across_an_edge_and_back_returns_to_the_grid() -> None:
    for e in EDGES:
        other = neighbour_key((3, -2), e)
        assert edge_between((3, -2), other) == e
        assert neighbour_key(other, opposite_edge(e)) == (3, -2)
        assert edge_between(other, (3, -2)) == opposite_edge(e)


def test_gateways_run_along_x_on_north_and_south_edges() -> None:
    assert [along_axis(e) for e in EDGES] == [0, 1, 0, 1]


def test_bad_edges_and_non_adjacent_grids_are_refused() -> None:
    with pytest.raises(ValueError, match="edge = 'up' is invalid; accepted: one of N, E, S, W"):
        edge_letter("up")
    with pytest.raises(ValueError, match=r"accepted: two grids sharing an edge"):
        edge_between((0, 0), (1, 1))
