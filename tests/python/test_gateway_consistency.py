"""The saved topological graph is one piece, and grid_array names the grids there are.

A gateway detection reads cells on both sides of its edge, and a grid's gateways are detected
only when the robot enters or leaves it. A side detected while the grid across was still unknown
comes out too short and stays so; the two sides then never pair into a passage (autolab, seed 0,
saved two gateway nodes without any edge: G74 of grid (0, 4), north [16, 48], facing [4, 48],
and G85 of (3, 4), north [0, 22], facing [0, 29]). Re-detected on the final map both sides agree.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

import hybridmap
from hybridmap import HybridMap

N = 49
DATA = Path(__file__).resolve().parents[1] / "data" / "worlds"


def test_saved_graph_of_autolab_seed_0_is_connected(tmp_path: Path) -> None:
    out = tmp_path / "autolab"
    argv = [str(DATA / "autolab.png"), "--size", "25", "20", "--seed", "0"]
    subprocess.run(
        [sys.executable, "-m", "hybridmap", "explore", *argv, "--out", str(out), "--no-progress"],
        check=True,
        capture_output=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(Path(hybridmap.__file__).resolve().parents[1])},
        timeout=600,
    )
    g = nx.read_graphml(out / "topology.graphml")
    assert g.number_of_nodes() > 100
    isolated = sorted(nx.isolates(g))
    assert not isolated, f"gateway nodes without any edge: {isolated}"
    assert nx.is_connected(g)


def test_grid_array_of_a_grid_never_seen_names_the_grids_there_are() -> None:
    m = HybridMap()
    m.supergrid.add_block((2 * N, N), np.full((N, N), -2.0, dtype=np.float32))  # grid (2, 1) only
    assert m.keys() == [(2, 1)]
    with pytest.raises(
        KeyError,
        match=r"no grid at key \(0, 0\); accepted: one of the 1 allocated grids \(\(2, 1\)\)",
    ):
        m.grid_array((0, 0))
    assert m.grid_array((2, 1)).shape == (N, N)
