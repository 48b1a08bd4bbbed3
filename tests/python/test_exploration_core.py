"""Bindings of frontier extraction and VFH+ (mirrors tests/cpp/FrontierTest.cpp and VfhTest.cpp)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridmap import _core

FREE = -1.0
OCC = 2.0
BEAMS = np.radians(np.arange(-90, 91, dtype=np.float64))
MAX_RANGE = 4.0


def square_patch() -> np.ndarray:
    p = np.zeros((20, 20), np.float32)
    p[5:15, 5:15] = FREE  # rows 5..14 (y), columns 5..14 (x)
    return p


# ------------------------------------------------------------------------------------- frontiers


def test_free_square_in_unknown_gives_one_ring_group_of_global_cells():
    groups = _core.extract_frontiers(square_patch(), (-100, 40))
    assert len(groups) == 1
    g = groups[0]
    assert len(g) == g.size == 36
    assert g.cells.dtype == np.int64 and g.cells.shape == (36, 2)
    x, y = g.cells[:, 0] + 100, g.cells[:, 1] - 40
    assert np.all((x == 5) | (x == 14) | (y == 5) | (y == 14))
    assert g.mean == pytest.approx((-100 + 9.5, 40 + 9.5))
    assert g.representatives.shape == (1, 2)


def test_cells_come_in_row_major_order():
    cells = _core.extract_frontiers(square_patch())[0].cells
    order = np.lexsort((cells[:, 0], cells[:, 1]))
    assert np.array_equal(order, np.arange(len(cells)))


def test_single_representative_is_the_group_cell_nearest_its_mean():
    p = np.zeros((20, 30), np.float32)
    p[2:7, 2:21] = FREE
    p[2:17, 2:8] = FREE
    (g,) = _core.extract_frontiers(p)
    d = np.hypot(g.cells[:, 0] - g.mean[0], g.cells[:, 1] - g.mean[1])
    assert tuple(g.representatives[0]) == tuple(g.cells[int(np.argmin(d))])


def test_the_sensor_model_decides_which_cells_are_free():
    # (patch, origin, region, min_size, k, model), as the explorer calls it.
    p = np.zeros((12, 12), np.float32)
    p[3:9, 3:9] = -0.3  # p = 0.43: free below p_free = 0.45, not below 0.40
    default, strict = _core.SensorModel(), _core.SensorModel(p_free=0.40)
    assert len(_core.extract_frontiers(p, (0, 0), None, 3, 1, default)) == 1
    assert _core.extract_frontiers(p, (0, 0), None, 3, 1, strict) == []
    assert _core.frontier_mask(p, None, strict).sum() == 0
    assert _core.frontier_mask(p, None, default).sum() > 0
    with pytest.raises(TypeError):  # a threshold float is no sensor model
        _core.extract_frontiers(p, (0, 0), None, 3, 1, 0.45)


def test_small_groups_are_dropped_and_separate_blobs_are_separate_groups():
    p = np.zeros((20, 30), np.float32)
    p[2:7, 18:23] = FREE
    p[10:15, 2:7] = FREE
    p[18, 25:27] = FREE  # two cells
    groups = _core.extract_frontiers(p, min_size=3)
    assert [len(g) for g in groups] == [16, 16]
    assert tuple(groups[0].cells[0]) == (18, 2) and tuple(groups[1].cells[0]) == (2, 10)
    assert len(_core.extract_frontiers(p, min_size=2)) == 3


def test_region_restricts_cells_and_reads_neighbours_from_the_halo():
    p = square_patch()
    (g,) = _core.extract_frontiers(p, (0, 0), (5, 5, 10, 10))
    assert len(g) == 36  # the block's border sees unknown cells in the halo
    (half,) = _core.extract_frontiers(p, (0, 0), (0, 0, 10, 20))
    assert half.cells[:, 0].max() < 10


def test_free_halo_cells_next_to_unknown_are_not_frontier_cells():
    p = np.full((12, 12), FREE, np.float32)
    p[:, 0] = 0.0
    assert _core.extract_frontiers(p, (0, 0), (2, 0, 10, 12), min_size=1) == []
    (g,) = _core.extract_frontiers(p, (0, 0), (1, 0, 11, 12), min_size=1)
    assert np.all(g.cells[:, 0] == 1)


def test_patch_border_is_not_unknown():
    assert _core.extract_frontiers(np.full((10, 10), FREE, np.float32)) == []


def test_params_overload_and_k_representatives():
    p = np.zeros((5, 24), np.float32)
    p[2, 1:21] = FREE
    (g,) = _core.extract_frontiers(p, (0, 0), None, _core.FrontierParams(min_size=3, k=2))
    assert sorted(g.representatives[:, 0].tolist()) == [5, 15]


def test_any_float_array_is_accepted():
    p64 = square_patch().astype(np.float64)
    strided = np.asfortranarray(square_patch())
    assert len(_core.extract_frontiers(p64)[0]) == 36
    assert len(_core.extract_frontiers(strided)[0]) == 36


def test_frontier_mask_marks_the_ring():
    m = _core.frontier_mask(square_patch())
    assert m.dtype == np.uint8 and m.shape == (20, 20)
    assert int(m.sum()) == 36
    assert _core.frontier_mask(square_patch(), (5, 5, 3, 4)).shape == (4, 3)


def test_grid_frontiers_see_unobserved_neighbour_grids():
    sg = _core.SuperGrid(9, 0.1)
    for y in range(9):
        for x in range(9):
            sg.set((x, y), FREE)
    (g,) = _core.extract_grid_frontiers(sg, (0, 0))
    assert len(g) == 32
    assert g.cells.min() >= 0 and g.cells.max() < 9


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(min_size=0),
        dict(k=0),
        dict(kmeans_iterations=-1),
        dict(region=(5, 0, 30, 5)),
    ],
)
def test_invalid_frontier_arguments_raise_value_error(kwargs):
    with pytest.raises(ValueError):
        _core.extract_frontiers(square_patch(), (0, 0), **kwargs)


def test_non_2d_patch_raises_value_error():
    with pytest.raises(ValueError, match="2-D"):
        _core.extract_frontiers(np.zeros((2, 3, 4), np.float32))


# ------------------------------------------------------------------------------------------ VFH+


def open_scan() -> np.ndarray:
    return np.full(len(BEAMS), MAX_RANGE)


def test_open_space_heads_to_the_target():
    vfh = _core.VfhPlus()
    cmd = vfh.compute(
        (1.0, 2.0, 0.0), open_scan(), BEAMS, MAX_RANGE, (4.0, 2.0 + 3.0 * math.tan(0.4))
    )
    assert not cmd.blocked
    assert cmd.direction == pytest.approx(0.4)
    assert cmd.v > 0 and cmd.w > 0
    assert cmd.obstacle_distance == math.inf


def test_pose_may_be_an_object_with_x_y_theta():
    class P:
        x, y, theta = 0.0, 0.0, 0.0

    cmd = _core.VfhPlus().compute(P(), open_scan(), BEAMS, MAX_RANGE, (3.0, 0.0))
    assert cmd.v == pytest.approx(0.5) and cmd.w == 0.0


def test_surrounded_robot_is_blocked_and_turns_toward_the_target():
    ring = np.full(len(BEAMS), 0.3)
    vfh = _core.VfhPlus()
    left = vfh.compute((0, 0, 0), ring, BEAMS, MAX_RANGE, (1.0, 3.0))
    assert left.blocked and left.v == 0.0 and left.w > 0
    right = vfh.compute((0, 0, 0), ring, BEAMS, MAX_RANGE, (1.0, -3.0))
    assert right.blocked and right.w < 0


def test_histograms_are_arrays_over_sectors():
    vfh = _core.VfhPlus(_core.VfhParams(sector_deg=10.0))
    scan = open_scan()
    scan[90] = 0.9  # one return straight ahead: magnitude a - b * 0.81 > tau_high
    vfh.compute((0, 0, 0), scan, BEAMS, MAX_RANGE, (5.0, 0.0))
    assert vfh.sectors == 36
    h = vfh.primary_histogram
    assert h.shape == (36,) and h.dtype == np.float64
    assert h[vfh.sector_of(0.0)] == pytest.approx(vfh.params.a - vfh.params.b * 0.81)
    assert vfh.binary_histogram[vfh.sector_of(0.0)] == 1
    assert vfh.masked_histogram.dtype == np.uint8
    vfh.reset()
    assert not vfh.binary_histogram.any()


def test_params_are_keyword_arguments_and_validated():
    p = _core.VfhParams(robot_radius=0.2, safety_distance=0.05)
    assert p.robot_radius == 0.2 and p.sector_deg == 5.0
    p.v_max = 0.3
    assert _core.VfhPlus(p).params.v_max == 0.3
    with pytest.raises(ValueError, match="mu1"):
        _core.VfhParams(mu1=1.0)
    bad = _core.VfhParams()
    bad.sector_deg = 7.0
    with pytest.raises(ValueError, match="sector_deg"):
        _core.VfhPlus(bad)


def test_invalid_scan_raises_value_error():
    vfh = _core.VfhPlus()
    with pytest.raises(ValueError):
        vfh.compute((0, 0, 0), open_scan()[:-1], BEAMS, MAX_RANGE, (1, 0))
    with pytest.raises(ValueError):
        vfh.compute((0, 0, 0), open_scan(), BEAMS, MAX_RANGE, (math.nan, 0))
    with pytest.raises(ValueError):
        vfh.compute((0, 0), open_scan(), BEAMS, MAX_RANGE, (1, 0))


def wall_scan(pose: tuple[float, float, float], wall_x: float) -> np.ndarray:
    """Ranges to the infinite vertical wall x = wall_x."""
    c = np.cos(pose[2] + BEAMS)
    with np.errstate(divide="ignore"):
        t = np.where(c > 1e-9, (wall_x - pose[0]) / c, np.inf)
    return np.minimum(t, MAX_RANGE)


def test_closed_loop_never_drives_into_a_wall_ahead():
    vfh = _core.VfhPlus()
    x, y, th = 0.0, 0.0, 0.0
    for _ in range(60):
        cmd = vfh.compute((x, y, th), wall_scan((x, y, th), 0.8), BEAMS, MAX_RANGE, (3.0, 0.0))
        for _sub in range(10):  # Euler sub-steps of the unicycle over 0.1 s
            x += cmd.v * 0.01 * math.cos(th)
            y += cmd.v * 0.01 * math.sin(th)
            th += cmd.w * 0.01
            assert 0.8 - x > vfh.params.robot_radius
