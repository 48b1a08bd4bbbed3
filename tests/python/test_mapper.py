"""The Mapper protocol: the hybrid map and the global grid offer the same interface."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, HybridMap, Mapper, sim
from hybridmap.globalmap import GlobalGridMap
from hybridmap.mapping import beam_angles

CFG = ExplorationConfig()


def _maps() -> list[Mapper]:
    return [HybridMap(CFG.map, CFG.laser), GlobalGridMap(CFG)]


def _scan() -> np.ndarray:
    # A room-like scan: 3 m ahead, falling off to the sides, some beams at the range cap.
    a = beam_angles(CFG.laser)
    r = np.minimum(3.0 / np.maximum(np.cos(a), 0.2), CFG.laser.max_range)
    return np.asarray(r, dtype=np.float64)


def test_both_maps_implement_the_protocol() -> None:
    """HybridMap and GlobalGridMap are Mappers (and the baseline's old import path still works)."""
    assert all(isinstance(m, Mapper) for m in _maps())
    assert sim.GlobalGridMap is GlobalGridMap


@pytest.mark.parametrize("index", [0, 1], ids=["hybrid", "global"])
def test_explicit_angles_and_range_equal_the_laser_defaults(index: int) -> None:
    """integrate(ranges, pose) is integrate with the laser's own angles and range cap."""
    a, b = _maps()[index], _maps()[index]
    pose = (1.0, 2.0, 0.3)
    a.integrate(_scan(), pose)
    b.integrate(_scan(), pose, angles=beam_angles(CFG.laser), max_range=CFG.laser.max_range)
    (da, oa), (db, ob) = a.dense(), b.dense()
    assert oa == ob and np.array_equal(da, db) and a.scans == b.scans == 1


def test_the_two_maps_classify_a_scan_alike() -> None:
    """One scan into each map: the same cells are free and occupied."""
    states = []
    for m in _maps():
        assert m.integrate(_scan(), (1.0, 2.0, 0.3)) > 0
        arr, origin = m.states()
        states.append((arr, origin))
    (h, ho), (g, go) = (_embed(a, o, states) for a, o in states)
    for state in (1, 2):
        assert np.array_equal(h == state, g == state)
    assert (g == 1).sum() > 100 and (g == 2).sum() > 10
    assert ho == go


def _embed(
    arr: np.ndarray, origin: tuple[int, int], all_: list[tuple[np.ndarray, tuple[int, int]]]
) -> tuple[np.ndarray, tuple[int, int]]:
    """arr placed into the union box of all the arrays (0 = unknown outside its own box)."""
    x0 = min(o[0] for _, o in all_)
    y0 = min(o[1] for _, o in all_)
    x1 = max(o[0] + a.shape[1] for a, o in all_)
    y1 = max(o[1] + a.shape[0] for a, o in all_)
    out = np.zeros((y1 - y0, x1 - x0), dtype=arr.dtype)
    dx, dy = origin[0] - x0, origin[1] - y0
    out[dy : dy + arr.shape[0], dx : dx + arr.shape[1]] = arr
    return out, (x0, y0)


def test_grid_count_counts_fixed_size_grids() -> None:
    """The hybrid map allocates grids as a scan touches them; the dense baseline has none."""
    h, g = _maps()
    for m in (h, g):
        m.integrate(_scan(), (1.0, 2.0, 0.3))
    assert h.grid_count() >= 1 and g.grid_count() == 0


def test_both_write_a_map_server_pair(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """write_map_server writes stem.pgm and stem.yaml for both maps."""
    for i, m in enumerate(_maps()):
        m.integrate(_scan(), (1.0, 2.0, 0.3))
        paths = m.write_map_server(tmp_path / f"m{i}")
        assert sorted(p.suffix for p in paths) == [".pgm", ".yaml"]
        assert all(p.is_file() for p in paths)
