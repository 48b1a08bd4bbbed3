"""hybridmap.stats.RunStats: one typed stats.json for explore and map-log alike."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hybridmap import ExplorationConfig, World, explore
from hybridmap.logmap import map_log
from hybridmap.sim import Result
from hybridmap.stats import RunStats

# The keys stats.json has always had, in order (before RunStats existed), with those added since:
# coverage_reachable, strategy, the frontiers a run left (abandoned, unreachable, looked at) and
# the goals held without a decision, the passages a probe did not pass, measured.
EXPLORE_KEYS = [
    "world", "mapper", "start", "termination", "sim_time_s", "wall_time_s", "real_time_factor",
    "path_length_m", "coverage", "coverage_reachable", "collisions", "grids", "area_nodes", "gateway_nodes",
    "area_gateway_edges", "passage_edges", "map_memory_bytes", "steps", "scans", "planning_cpu_s",
    "plans", "held_goals", "goals_reached", "recoveries", "fallback_plans", "blacklisted_goals", "blacklist",
    "strategy", "abandoned_frontiers", "unreachable_frontiers", "looked_at_frontiers", "closed_passages", "measured_passages", "state_transitions", "timings_s", "seed", "parameters", "version", "topology_events",
]  # fmt: skip
LOG_KEYS = [
    "world", "mapper", "start", "scans", "beams", "beams_per_scan", "beams_used",
    "no_return_beams", "sim_time_s", "wall_time_s", "path_length_m", "grids", "area_nodes",
    "gateway_nodes", "area_gateway_edges", "passage_edges", "grid_changes", "final_graph",
    "map_memory_bytes", "timings_s", "topology_events", "parameters", "version",
]  # fmt: skip


@pytest.fixture(scope="module", params=["hybrid", "global"])
def run(request: pytest.FixtureRequest, worlds_dir: Path) -> Result:
    world = World.from_image(worlds_dir / "autolab.png", resolution=0.05)
    cfg = ExplorationConfig(mapper=request.param, max_sim_time=10.0)
    return explore(world, cfg, seed=1)


@pytest.fixture(scope="module")
def logged(data_dir: Path) -> Result:
    return map_log(data_dir / "aces-corrected.log.gz", progress=False, max_range=4.0)


def test_explore_writes_the_historical_keys_in_order(run: Result) -> None:
    """explore's stats keep their keys and order (the baseline has no topology events)."""
    want = EXPLORE_KEYS if run.config.mapper == "hybrid" else EXPLORE_KEYS[:-1]
    assert list(run.stats) == want


def test_map_log_writes_the_historical_keys_in_order(logged: Result) -> None:
    """map_log's stats keep their keys and order."""
    assert list(logged.stats) == LOG_KEYS


def test_from_dict_reads_back_what_to_dict_wrote(run: Result, logged: Result) -> None:
    """RunStats.from_dict(d).to_dict() is d, keys in the same order, for both kinds of run."""
    for stats in (run.stats, logged.stats):
        back = RunStats.from_dict(stats).to_dict()
        assert back == stats and list(back) == list(stats)
    assert RunStats.from_dict(run.stats).exploration is not None
    assert RunStats.from_dict(logged.stats).log is not None


def test_optional_fields_sit_where_stats_json_expects_them(run: Result) -> None:
    """coverage_reachable follows coverage; extra keys come last, in insertion order."""
    rs = RunStats.from_dict(run.stats)
    assert rs.exploration is not None
    rs.exploration.coverage_reachable = 0.5
    rs.extra.update({"reference": {"kind": "octomap"}, "recording": "run.mcap"})
    keys = list(rs.to_dict())
    assert keys[keys.index("coverage") + 1] == "coverage_reachable"
    assert keys[-2:] == ["reference", "recording"]


def test_write_is_the_json_of_to_dict_and_leaves_no_temporary(
    logged: Result, tmp_path: Path
) -> None:
    """write(path) writes to_dict() as JSON, with nothing else left in the folder."""
    rs = RunStats.from_dict(logged.stats)
    path = rs.write(tmp_path / "stats.json")
    assert json.loads(path.read_text()) == json.loads(json.dumps(rs.to_dict()))
    assert [p.name for p in tmp_path.iterdir()] == ["stats.json"]


def test_the_common_fields_agree_with_the_map(run: Result) -> None:
    """grids, graph counts and memory in the stats are the map's own."""
    s = run.stats
    assert s["grids"] == run.map.grid_count()
    assert s["map_memory_bytes"] == run.map.memory_bytes()
    if run.map.graph is not None:
        assert s["area_nodes"] == run.map.graph.counts()["area_nodes"]
