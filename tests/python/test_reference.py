"""Comparison with the OctoMap reference, and the OctomapReference binding."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hybridmap import _core
from hybridmap.logs import read_carmen
from hybridmap.reference import (
    FREE,
    LABELS,
    OCCUPIED,
    UNKNOWN,
    classify,
    compare_maps,
    plot_difference,
)

CELL = 0.07
# Log-odds standing for each state (p_free 0.45 -> -0.2007, p_occupied 0.55 -> +0.2007).
FR, OC, UN, UC = -1.0, 1.5, 0.0, 0.1  # free, occupied, never observed, uncertain


def constructed_pair() -> tuple[np.ndarray, np.ndarray, list[list[int]]]:
    """Two 6 x 7 maps holding known numbers of every (hybrid, octomap) state pair."""
    pairs = {
        (FR, FR): 9, (OC, OC): 4, (FR, OC): 3, (OC, FR): 2, (FR, UN): 5, (UN, FR): 6,
        (OC, UN): 1, (UN, OC): 2, (UC, UC): 1, (UC, UN): 2, (UN, UC): 1, (UC, FR): 1, (OC, UC): 1,
        (UN, UN): 4,
    }  # fmt: skip
    h = np.concatenate([np.full(n, a, dtype=np.float32) for (a, _), n in pairs.items()])
    o = np.concatenate([np.full(n, b, dtype=np.float32) for (_, b), n in pairs.items()])
    assert h.size == 42
    perm = np.random.default_rng(3).permutation(h.size)
    # rows: hybrid free / occupied / unknown(+uncertain); columns: octomap, same order
    expected = [
        [9, 3, 5],
        [2, 4, 1 + 1],
        [6 + 1, 2, 1 + 2 + 1],  # (U,U) cells were never observed by either: left out
    ]
    return h[perm].reshape(6, 7), o[perm].reshape(6, 7), expected


def test_confusion_matrix_counts_every_state_pair_of_the_observed_cells() -> None:
    hybrid, octo, expected = constructed_pair()
    result = compare_maps(hybrid, octo)
    assert result["labels"] == list(LABELS) == ["free", "occupied", "unknown"]
    assert result["confusion"] == expected
    assert result["cells_total"] == 42
    assert result["cells_compared"] == 42 - 4
    assert result["cells_observed_both"] == 9 + 4 + 3 + 2 + 1 + 1 + 1
    assert result["agreements"] == 9 + 4 + 4
    assert result["disagreements"] == 38 - 17
    assert result["agreement"] == pytest.approx(17 / 38)
    assert result["counts"]["hybrid"] == {
        "free": 17,
        "occupied": 8,
        "never_observed": 13,
        "uncertain": 4,
    }
    assert result["counts"]["octomap"] == {
        "free": 18,
        "occupied": 9,
        "never_observed": 12,
        "uncertain": 3,
    }


def test_cohen_kappa_is_chance_corrected_agreement() -> None:
    hybrid, octo, expected = constructed_pair()
    m = np.array(expected, dtype=float)
    n = m.sum()
    po = np.trace(m) / n
    pe = (m.sum(axis=1) * m.sum(axis=0)).sum() / n**2
    assert compare_maps(hybrid, octo)["cohen_kappa"] == pytest.approx((po - pe) / (1 - pe))


def test_result_is_json_serialisable() -> None:
    hybrid, octo, _ = constructed_pair()
    result = compare_maps(hybrid, octo)
    assert json.loads(json.dumps(result)) == result


def test_identical_maps_agree_everywhere_and_empty_maps_have_no_rate() -> None:
    hybrid, _, _ = constructed_pair()
    same = compare_maps(hybrid, hybrid.copy())
    assert same["agreement"] == 1.0 and same["disagreements"] == 0
    empty = compare_maps(np.zeros((3, 4), np.float32), np.zeros((3, 4), np.float32))
    assert empty["cells_compared"] == 0
    assert empty["agreement"] is None and empty["cohen_kappa"] is None
    assert empty["confusion"] == [[0, 0, 0], [0, 0, 0], [0, 0, 0]]


def test_classification_matches_the_core_sensor_model_at_the_thresholds() -> None:
    model = _core.SensorModel()
    f, o = np.float32(model.free_threshold), np.float32(model.occupied_threshold)
    values = np.array(
        [0.0, -0.0, f, np.nextafter(f, np.float32(-1)), np.nextafter(f, np.float32(1)), o,
         np.nextafter(o, np.float32(1)), np.nextafter(o, np.float32(-1)), -3.0, 3.0, 1e-30, -1e-30],
        dtype=np.float32,
    )  # fmt: skip
    ours = classify(values.reshape(1, -1), model=model).ravel()
    core_to_three = {0: UNKNOWN, 1: FREE, 2: OCCUPIED, 3: UNKNOWN}
    assert ours.tolist() == [core_to_three[model.classify(float(v))] for v in values]


def test_thresholds_come_from_the_model_when_given() -> None:
    lenient = _core.SensorModel(p_free=0.3, p_occupied=0.8)
    values = np.array(
        [[-0.5, 0.5]], dtype=np.float32
    )  # free / occupied at 0.45 / 0.55, not at 0.3 / 0.8
    assert classify(values).tolist() == [[FREE, OCCUPIED]]
    assert classify(values, model=lenient).tolist() == [[UNKNOWN, UNKNOWN]]
    assert compare_maps(values, values, model=lenient)["thresholds"]["p_free"] == pytest.approx(0.3)


@pytest.mark.parametrize(
    ("hybrid", "octo", "message"),
    [
        (np.zeros((3, 3)), np.zeros((3, 4)), "same rectangle"),
        (np.zeros(3), np.zeros(3), "2-D"),
        (np.full((2, 2), np.nan), np.zeros((2, 2)), "NaN"),
    ],
)
def test_bad_arrays_are_rejected(hybrid: np.ndarray, octo: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        compare_maps(hybrid, octo)


def test_only_a_sensor_model_sets_the_thresholds() -> None:
    z = np.zeros((2, 2), np.float32)
    with pytest.raises(ValueError, match="model = 0.6 is invalid"):
        compare_maps(z, z, 0.6)
    with pytest.raises(ValueError, match="p_occupied = 0.4"):
        _core.SensorModel(p_occupied=0.4)


def test_plot_difference_writes_an_image_of_the_rectangle(tmp_path: Path) -> None:
    import matplotlib.image

    hybrid, octo, _ = constructed_pair()
    out = plot_difference(tmp_path / "diff.png", hybrid, octo, origin=(-3, 5), cell=CELL)
    assert out == tmp_path / "diff.png"
    image = matplotlib.image.imread(out)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    with pytest.raises(ValueError, match="cell = 0"):
        plot_difference(tmp_path / "bad.png", hybrid, octo, origin=(0, 0), cell=0)


# --- the OctomapReference binding ---


def test_single_beam_marks_free_cells_along_it_and_its_end_cell_occupied() -> None:
    ref = _core.OctomapReference(CELL)
    assert ref.resolution == CELL
    assert ref.insert_scan((0.035, 0.035, 0.0), np.array([1.0]), np.array([0.0]), 4.0) == 1
    s = ref.slice((-2, -1), 20, 3)  # rows y = -1, 0, 1; columns x = -2 .. 17
    assert s.dtype == np.float32 and s.shape == (3, 20)
    row = s[1]
    model = _core.SensorModel()
    assert np.all(row[2:16] == np.float32(model.miss))  # cells 0..13
    assert row[16] == np.float32(model.hit)  # cell 14 holds x = 1.035
    assert np.count_nonzero(s) == 15
    assert ref.bounds() == ((0, 0), (14, 0))
    assert ref.leaf_count() == 15
    assert ref.state((14, 0)) == 2 and ref.state((3, 0)) == 1 and ref.state((3, 1)) == 0


def test_a_full_scan_frees_the_cells_halfway_along_every_beam() -> None:
    ref = _core.OctomapReference(CELL)
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    ranges = 1.0 + 2.5 * (0.5 + 0.5 * np.sin(3 * angles))  # 1 .. 3.5 m, all hits below 4 m
    pose = (0.4, -0.3, 0.6)
    assert ref.insert_scan(pose, ranges, angles, max_range=4.0) == 181
    origin = (-70, -70)
    states = ref.states(origin, 140, 140)
    heading = pose[2] + angles
    for fraction, state in ((0.5, 1), (1.0, 2)):
        d = ranges * fraction
        gx = np.floor((pose[0] + d * np.cos(heading)) / CELL).astype(int) - origin[0]
        gy = np.floor((pose[1] + d * np.sin(heading)) / CELL).astype(int) - origin[1]
        assert np.all(states[gy, gx] == state)


def test_no_return_beams_through_the_binding_create_no_occupied_cell(tmp_path: Path) -> None:
    ref = _core.OctomapReference(CELL)
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    ranges = np.full(181, 4.0)
    ranges[::2] = 60.0
    ref.insert_scan((0.0, 0.0, 0.0), ranges, angles, 4.0)
    states = ref.states((-70, -70), 140, 140)
    assert np.count_nonzero(states == 2) == 0
    assert np.count_nonzero(states == 1) > 3000
    path = tmp_path / "scan.bt"
    ref.write_bt(path)
    assert path.read_bytes().startswith(b"# Octomap OcTree binary file")
    assert ref.memory_bytes() > 0 and ref.node_count() >= ref.leaf_count() > 0


def test_binding_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="resolution = 0"):
        _core.OctomapReference(0.0)
    with pytest.raises(ValueError, match="p_hit"):
        _core.OctomapReference(CELL, _core.SensorModel(p_hit=0.3))
    ref = _core.OctomapReference(CELL)
    with pytest.raises(ValueError):
        ref.insert_scan((0.0, 0.0, 0.0), np.ones(3), np.zeros(4), 4.0)
    with pytest.raises(ValueError, match="max_range"):
        ref.insert_scan((0.0, 0.0, 0.0), np.ones(3), np.zeros(3), -1.0)
    with pytest.raises(RuntimeError, match="/no/such/dir/x.bt"):
        ref.write_bt("/no/such/dir/x.bt")
    assert ref.bounds() is None


def test_real_log_scans_give_nearly_the_same_states_in_the_hybrid_map_and_octomap(
    data_dir: Path,
) -> None:
    log = read_carmen(data_dir / "aces-corrected.log.gz")[:150]
    model = _core.SensorModel()
    ref = _core.OctomapReference(CELL, model=model)
    grid = _core.SuperGrid(49, CELL, model)
    window = _core.Window(_core.Window.min_side(4.0, CELL), CELL, model)
    for scan in log:
        window.insert(grid, scan.pose, scan.ranges, scan.angles, 4.0)
        ref.insert_scan(scan.pose, scan.ranges, scan.angles, 4.0)
    (gx0, gy0), (gx1, gy1) = ref.bounds()
    shape = (gx1 - gx0 + 1, gy1 - gy0 + 1)
    hybrid = grid.patch((gx0, gy0), *shape)
    octo = ref.slice((gx0, gy0), *shape)
    result = compare_maps(hybrid, octo, model=model)
    assert result["cells_compared"] > 10000
    # The same rays, but the hybrid map walks them 8-connected (one cell per major-axis step)
    # while OctoMap visits every cell a ray touches: the cells a beam only grazes at a corner
    # stay unknown here and turn free there (measured 0.983 on these scans). A frame or angle
    # mistake drops agreement below 0.93 (beams 0.5 degree off: 0.92), so 0.975 still tells.
    assert result["agreement"] > 0.975
