"""Determinism (issue 7.6): the same seed gives identical stats (wall-clock fields aside) and a
bit-identical saved map, also in a fresh interpreter with another hash seed; different seeds
give different runs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

import hybridmap
from hybridmap import ExplorationConfig, HybridMap, LaserConfig, Result, World, explore

#: Stats that measure the machine, not the run.
WALL_CLOCK = {"wall_time_s", "real_time_factor", "timings_s", "planning_cpu_s"}
#: Noise and dropout make the seed matter for every scan.
FAULTY = LaserConfig(noise_sigma=0.05, dropout=0.1)


@pytest.fixture(scope="module")
def room(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An 8 x 6 m room with a pillar and an inner wall with a door, as a PNG."""
    img = np.full((120, 160), 255, np.uint8)
    img[:2, :] = img[-2:, :] = img[:, :2] = img[:, -2:] = 0
    img[50:70, 50:70] = 0  # pillar
    img[:, 110:112] = 0  # wall at x = 5.5 m ...
    img[40:70, 110:112] = 255  # ... with a 1.5 m door
    path = tmp_path_factory.mktemp("determinism") / "room.png"
    Image.fromarray(img).save(path)
    return path


def _run(room: Path, seed: int, mapper: str = "hybrid", max_sim_time: float = 90.0) -> Result:
    world = World.from_image(room, size=(8.0, 6.0))
    return explore(
        world, ExplorationConfig(laser=FAULTY, mapper=mapper, max_sim_time=max_sim_time), seed=seed
    )


def _comparable(stats: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in stats.items() if k not in WALL_CLOCK}


def _differing_keys(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    return sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_same_seed_same_stats_and_same_files(room: Path, tmp_path: Path, mapper: str) -> None:
    """Two runs with one seed: equal stats except wall-clock fields, equal trajectories, and
    byte-identical map.hmap, map.pgm, map.yaml and topology.graphml."""
    a, b = _run(room, 7, mapper), _run(room, 7, mapper)
    assert _differing_keys(_comparable(a.stats), _comparable(b.stats)) == []
    assert a.trajectory.tobytes() == b.trajectory.tobytes()
    assert a.log == b.log
    a.save(tmp_path / "a")
    b.save(tmp_path / "b")
    names = ["map.pgm", "map.yaml"] + (
        ["map.hmap", "topology.graphml"] if mapper == "hybrid" else []
    )
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    sa = json.loads((tmp_path / "a" / "stats.json").read_text())
    sb = json.loads((tmp_path / "b" / "stats.json").read_text())
    assert _comparable(sa) == _comparable(sb)


def test_wall_clock_fields_are_the_only_exceptions(room: Path) -> None:
    """The excluded fields exist in the stats (so the comparison above is not vacuous)."""
    s = _run(room, 7, max_sim_time=5.0).stats
    assert WALL_CLOCK <= set(s)
    assert {"termination", "sim_time_s", "path_length_m", "coverage", "grids", "seed"} <= set(s)


@pytest.mark.parametrize("mapper", ["hybrid", "global"])
def test_different_seeds_give_different_runs(room: Path, tmp_path: Path, mapper: str) -> None:
    """With noise and dropout, seeds 7 and 8 give different scans: different saved maps and
    trajectories, and stats that differ at least in the seed."""
    a, b = _run(room, 7, mapper), _run(room, 8, mapper)
    assert a.stats["seed"] == 7 and b.stats["seed"] == 8
    assert a.trajectory.shape != b.trajectory.shape or not np.array_equal(
        a.trajectory, b.trajectory
    )
    a.save(tmp_path / "a")
    b.save(tmp_path / "b")
    name = "map.hmap" if mapper == "hybrid" else "map.pgm"
    assert (tmp_path / "a" / name).read_bytes() != (tmp_path / "b" / name).read_bytes()


def test_same_scans_same_map_bytes(tmp_path: Path) -> None:
    """Integrating the same scans into two maps gives byte-identical saved files."""
    rng = np.random.default_rng(3)
    scans = [
        (rng.uniform(0.2, 5.0, 181), (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)))
        for _ in range(20)
    ]
    paths = []
    for name in ("a", "b"):
        m = HybridMap()
        for ranges, pose in scans:
            m.integrate(ranges, pose)
        paths.append(m.save(tmp_path / f"{name}.hmap"))
    assert paths[0].read_bytes() == paths[1].read_bytes()


CHILD = """
import hashlib, json, sys
from pathlib import Path
from hybridmap import ExplorationConfig, LaserConfig, World, explore
room, out = Path(sys.argv[1]), Path(sys.argv[2])
cfg = ExplorationConfig(laser=LaserConfig(noise_sigma=0.05, dropout=0.1), max_sim_time=90.0)
r = explore(World.from_image(room, size=(8.0, 6.0)), cfg, seed=7)
r.save(out)
wall = {"wall_time_s", "real_time_factor", "timings_s", "planning_cpu_s"}
print(json.dumps({k: v for k, v in r.stats.items() if k not in wall}, sort_keys=True))
"""


def test_same_seed_same_map_in_fresh_interpreters(room: Path, tmp_path: Path) -> None:
    """Runs in two fresh interpreters with different PYTHONHASHSEEDs (set and dict orders differ)
    save byte-identical maps and print identical stats, equal to this process's run."""
    root = str(Path(hybridmap.__file__).resolve().parents[1])
    outs = []
    for hash_seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
        out = tmp_path / f"run{hash_seed}"
        p = subprocess.run(
            [sys.executable, "-c", CHILD, str(room), str(out)],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
            check=False,
        )
        assert p.returncode == 0, p.stderr
        outs.append((out, json.loads(p.stdout.strip().splitlines()[-1])))
    (o1, s1), (o2, s2) = outs
    assert s1 == s2
    assert (o1 / "map.hmap").read_bytes() == (o2 / "map.hmap").read_bytes()
    assert (o1 / "topology.graphml").read_bytes() == (o2 / "topology.graphml").read_bytes()
    here = _run(room, 7)
    here.save(tmp_path / "here")
    assert (tmp_path / "here" / "map.hmap").read_bytes() == (o1 / "map.hmap").read_bytes()
    assert json.loads(json.dumps(_comparable(here.stats), sort_keys=True)) == s1
