"""Looking before a tight passage and probing passages the map may draw too narrow (issue 15;
opt-in: `--vfh-look-scans`, `--probe-passages`; probes' measurements: test_measure.py).

With 1 cm of range noise VFH+'s crawl check (radius + 4 mm from every scan point) shuts a
door with 1 cm to spare each side of the disc; 25 scans averaged from one pose (2 mm) open it.
And a door 1.25 cm wider than the disc whose jambs reach a centimetre into the cells beside it
is drawn a cell narrower than the disc on the 7 cm map: no plan goes through it until a probe,
planned with a disc a cell smaller, drives up to it and VFH+ decides on the laser."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, World, sim
from hybridmap.config import ConfigError
from hybridmap.sim import vfh_params


def _two_rooms(res: float, lo: float, hi: float) -> World:
    """An 8 x 4 m room split at x = 4 - 4.05 m by a wall with one door, from y = lo to hi."""
    w, h = int(round(8 / res)), int(round(4 / res))
    occ = np.zeros((h, w), dtype=bool)
    occ[:, :2] = occ[:, -2:] = occ[:2, :] = occ[-2:, :] = True
    x0, x1 = int(round(4.0 / res)), int(round(4.05 / res))
    occ[: int(round(lo / res)), x0:x1] = True
    occ[int(round(hi / res)) :, x0:x1] = True
    return World.from_array(occ, res, name="two rooms")


START = (2.0, 2.0, 0.0)


#: Neither looks nor probes (the defaults until 2026-12-24).
NO_LOOKS = ExplorationConfig(vfh_look_scans=0, probe_passages=False)


@pytest.mark.parametrize("seed", [0, 1])
def test_looks_take_the_robot_through_a_door_with_a_centimetre_to_spare(seed: int) -> None:
    world = _two_rooms(0.01, 1.74, 2.26)  # 0.52 m: 1 cm each side of the 0.5 m disc
    looked = sim.explore(world, ExplorationConfig(vfh_look_scans=25), seed=seed, start=START)
    assert looked.stats["collisions"] == 0
    assert looked.stats["coverage_reachable"] >= 0.98
    assert looked.stats["termination"] == "complete"
    raw = sim.explore(world, NO_LOOKS, seed=seed, start=START)
    assert raw.stats["collisions"] == 0
    assert raw.stats["coverage_reachable"] < 0.95  # the second room stays unseen
    assert raw.stats["termination"] != "complete"


def test_a_probe_reaches_a_room_behind_a_door_the_map_draws_a_cell_too_narrow() -> None:
    # 0.525 m, jambs 1 cm and 2.5 cm into the cells beside the door (7 cm cells from y = 0):
    # six free cells between them on the map, 0.42 m.
    world = _two_rooms(0.005, 1.76, 2.285)
    cfg = ExplorationConfig(vfh_look_scans=25, probe_passages=True)
    probed = sim.explore(world, cfg, seed=0, start=START)
    assert probed.stats["collisions"] == 0
    # in the second room (what it leaves unseen there: BENCHMARKS, "honest termination")
    assert probed.stats["coverage_reachable"] > 0.9
    cfg = ExplorationConfig(vfh_look_scans=25, probe_passages=False)
    unprobed = sim.explore(world, cfg, seed=0, start=START)
    assert unprobed.stats["coverage_reachable"] < 0.6  # the first room and what the door shows


def test_the_options_reach_the_loop_and_bad_values_are_refused_naming_them() -> None:
    assert vfh_params(NO_LOOKS).near_miss == 0.0  # off: VFH+ as before
    assert vfh_params(ExplorationConfig()).near_miss == pytest.approx(0.03)  # on by default
    # with looks, a crawl check failed by less than 3 sigma of the range noise is a near miss
    assert vfh_params(ExplorationConfig(vfh_look_scans=25)).near_miss == pytest.approx(0.03)
    with pytest.raises(ConfigError, match="vfh_look_scans = -1 is invalid"):
        ExplorationConfig(vfh_look_scans=-1)
    with pytest.raises(ConfigError, match="vfh_look_hop = 0.0 is invalid"):
        ExplorationConfig(vfh_look_hop=0.0)
    with pytest.raises(ConfigError, match="probe_passages = 1 is invalid"):
        ExplorationConfig(probe_passages=1)  # type: ignore[arg-type]
