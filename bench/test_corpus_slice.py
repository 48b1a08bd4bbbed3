"""End to end on a 10-world slice of the corpus (issue 15): each exploration must finish
``complete`` with coverage_reachable >= 0.98 and no collision.

Not collected by the test suite yet (it lives in bench/): on the explorer of 2026-12-15 several
slice worlds end "complete" well below 0.98 (see bench/results/corpus.md). Once the explorer is
fixed, move it to tests/python/test_corpus_slice.py.
"""

from __future__ import annotations

import pytest

from hybridmap import ExplorationConfig, corpus
from hybridmap.sim import explore

#: The same slice as tests/python/test_corpus.py: every family, layout, pixel size and transform.
SLICE = (
    "floorplan-00", "floorplan-07", "floorplan-11", "damaged-00", "damaged-03", "damaged-06",
    "shared-autolab-2", "shared-cave-1", "shared-building_31-0", "maplog-00",
)  # fmt: skip


@pytest.mark.parametrize("name", SLICE)
def test_slice_world_is_explored_completely(name) -> None:
    """The hybrid explorer ends complete, having marked free >= 98 % of the free space its disc
    can reach, without a collision."""
    result = explore(corpus.load(name), ExplorationConfig(max_sim_time=7200.0), seed=0)
    s = result.stats
    assert s["collisions"] == 0
    assert s["coverage_reachable"] >= 0.98, (s["termination"], s["coverage_reachable"])
    assert s["termination"] == "complete"
