"""CARMEN log reader: counts, fields, angles, compression, and the errors of malformed logs."""

from __future__ import annotations

import gzip
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from hybridmap.logs import (
    NO_RETURN_RANGE,
    LaserLog,
    LogFormatError,
    beam_angles,
    iter_carmen,
    read_carmen,
)


@pytest.fixture(scope="module")
def aces_path(data_dir: Path) -> Path:
    return data_dir / "aces-corrected.log.gz"


@pytest.fixture(scope="module")
def aces(aces_path: Path) -> LaserLog:
    return read_carmen(aces_path)


@pytest.fixture(scope="module")
def aces_lines(aces_path: Path) -> list[str]:
    with gzip.open(aces_path, "rt", encoding="latin-1") as f:
        return f.read().splitlines()


def flaser(
    ranges: list[str] | list[float], pose: str = "1.0 2.0 0.5 1.1 2.1 0.4", stamp: str = "3.25"
) -> str:
    r = " ".join(str(x) for x in ranges)
    return f"FLASER {len(ranges)} {r} {pose} {stamp} host 3.5"


def write_log(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


HEADER = ["# message formats defined: PARAM SYNC ODOM FLASER", "PARAM robot_use_laser on nohost 0"]


def test_scan_count_equals_number_of_flaser_lines(aces: LaserLog, aces_lines: list[str]) -> None:
    expected = sum(1 for line in aces_lines if line.startswith("FLASER "))
    assert expected > 0
    assert len(aces) == expected


def test_each_scan_has_as_many_beams_as_its_n_field(aces: LaserLog, aces_lines: list[str]) -> None:
    n_fields = [int(line.split()[1]) for line in aces_lines if line.startswith("FLASER ")]
    assert [r.num_beams for r in aces] == n_fields
    assert all(r.ranges.shape == r.angles.shape == r.no_return.shape for r in aces)
    assert aces.num_beams == 180
    assert aces.beam_counts.tolist() == n_fields


def test_records_hold_the_fields_of_their_line(aces: LaserLog, aces_lines: list[str]) -> None:
    numbers = [i + 1 for i, line in enumerate(aces_lines) if line.startswith("FLASER ")]
    assert [r.line_number for r in aces] == numbers
    for record in (aces[0], aces[len(aces) // 2], aces[-1]):
        tokens = aces_lines[record.line_number - 1].split()
        n = int(tokens[1])
        assert record.ranges.dtype == np.float64
        assert record.ranges.tolist() == [float(t) for t in tokens[2 : 2 + n]]
        assert record.pose == tuple(float(t) for t in tokens[2 + n : 5 + n])
        assert record.odom == tuple(float(t) for t in tokens[5 + n : 8 + n])
        assert record.timestamp == float(tokens[8 + n])
        assert record.host == tokens[9 + n]
        assert record.logger_timestamp == float(tokens[10 + n])


def test_angles_span_the_half_circle_from_minus_ninety_degrees(aces: LaserLog) -> None:
    angles = aces[0].angles
    steps = np.diff(angles)
    assert angles[0] == pytest.approx(-math.pi / 2)
    assert np.allclose(steps, steps[0])
    # 180 beams of one degree each cover the 180 degree field of view.
    assert len(angles) * steps[0] == pytest.approx(math.pi)
    assert math.degrees(angles[-1] - angles[0] + steps[0]) == pytest.approx(180.0)


@pytest.mark.parametrize("n", [180, 360])
def test_even_beam_counts_use_pi_over_n(n: int) -> None:
    a = beam_angles(n)
    assert a[0] == pytest.approx(-math.pi / 2)
    assert a[1] - a[0] == pytest.approx(math.pi / n)
    assert a[-1] == pytest.approx(math.pi / 2 - math.pi / n)


@pytest.mark.parametrize("n", [181, 361])
def test_odd_beam_counts_reach_both_ends_of_the_half_circle(n: int) -> None:
    a = beam_angles(n)
    assert a[0] == pytest.approx(-math.pi / 2)
    assert a[-1] == pytest.approx(math.pi / 2)
    assert a[1] - a[0] == pytest.approx(math.pi / (n - 1))


def test_beam_angles_rejects_fewer_than_two_beams() -> None:
    with pytest.raises(ValueError, match="n = 1 is invalid"):
        beam_angles(1)


def test_plain_and_gzip_logs_give_identical_records(
    aces: LaserLog, aces_path: Path, tmp_path: Path
) -> None:
    plain = tmp_path / "aces.log"
    with gzip.open(aces_path, "rb") as src, open(plain, "wb") as dst:
        shutil.copyfileobj(src, dst)
    # Compression is detected from the bytes: a gzip file named .txt still reads as gzip.
    misnamed = tmp_path / "aces.txt"
    shutil.copyfile(aces_path, misnamed)
    from_plain = read_carmen(plain)
    from_misnamed = read_carmen(misnamed)
    assert len(from_plain) == len(aces) == len(from_misnamed)
    assert list(from_plain) == list(aces)
    assert list(from_misnamed) == list(aces)


def test_iterating_yields_the_same_records_as_reading(aces: LaserLog, aces_path: Path) -> None:
    assert list(iter_carmen(aces_path)) == list(aces)


def test_no_return_flags_ranges_at_or_beyond_the_threshold(
    aces_path: Path, aces_lines: list[str]
) -> None:
    ranges = [
        float(t)
        for line in aces_lines
        if line.startswith("FLASER ")
        for t in line.split()[2 : 2 + int(line.split()[1])]
    ]
    log80 = read_carmen(aces_path)
    assert log80.no_return_range == NO_RETURN_RANGE == 80.0
    assert sum(int(r.no_return.sum()) for r in log80) == sum(r >= 80.0 for r in ranges)
    # This log saturates at 50 m: with that threshold its saturated beams are the no-returns.
    log50 = read_carmen(aces_path, no_return_range=50.0)
    flagged = sum(int(r.no_return.sum()) for r in log50)
    assert flagged == sum(r >= 50.0 for r in ranges) > 0
    for record in log50:
        assert np.array_equal(record.no_return, record.ranges >= 50.0)


def test_log_exposes_poses_length_and_bounds(aces: LaserLog) -> None:
    poses = aces.poses
    assert poses.shape == (len(aces), 3)
    assert poses.dtype == np.float64
    assert poses[0].tolist() == list(aces[0].pose)
    assert aces.odom.shape == (len(aces), 3)
    assert np.all(np.diff(aces.timestamps) >= 0)
    x0, y0, x1, y1 = aces.bounds()
    assert (x0, y0, x1, y1) == (
        poses[:, 0].min(),
        poses[:, 1].min(),
        poses[:, 0].max(),
        poses[:, 1].max(),
    )
    ex0, ey0, ex1, ey1 = aces.bounds(include_endpoints=True, max_range=4.0)
    assert ex0 <= x0 and ey0 <= y0 and ex1 >= x1 and ey1 >= y1
    assert ex1 - ex0 <= (x1 - x0) + 8.0 and ey1 - ey0 <= (y1 - y0) + 8.0
    part = aces[10:20]
    assert isinstance(part, LaserLog)
    assert len(part) == 10
    assert part[0] == aces[10]


def test_record_arrays_are_read_only(aces: LaserLog) -> None:
    record = aces[0]
    with pytest.raises(ValueError):
        record.ranges[0] = 1.0
    with pytest.raises(ValueError):
        record.angles[0] = 1.0


def test_endpoints_lie_at_their_range_from_the_pose(aces: LaserLog) -> None:
    record = aces[0]
    ends = record.endpoints(max_range=4.0)
    dist = np.hypot(ends[:, 0] - record.pose[0], ends[:, 1] - record.pose[1])
    keep = record.ranges < 4.0
    assert ends.shape == (int(keep.sum()), 2)
    assert np.allclose(dist, record.ranges[keep])


def test_other_line_types_are_skipped(tmp_path: Path) -> None:
    lines = [
        *HEADER,
        "ODOM 0 0 0 0 0 0 0.11 pippo 0.11",
        "",
        flaser([1.0, 2.0, 3.0, 4.0]),
        "RLASER 2 1.0 1.0 0 0 0 0 0 0 1.0 host 1.0",
        "TRUEPOS 0 0 0 0 0 0 1.0 host 1.0",
        "SYNC tag 1.0 host 1.0",
        "NEFF 30",
        "ROBOTLASER1 0 -1.57 3.14 0.01 80 0.1 0 2 1.0 1.0 0",
        "   # an indented comment",
        flaser([5.0, 6.0, 7.0]),
    ]
    log = read_carmen(write_log(tmp_path / "mixed.log", lines))
    assert [r.line_number for r in log] == [5, 12]
    assert [r.num_beams for r in log] == [4, 3]
    assert log[1].ranges.tolist() == [5.0, 6.0, 7.0]
    assert log[1].angles.tolist() == pytest.approx([-math.pi / 2, 0.0, math.pi / 2])
    assert log[0].pose == (1.0, 2.0, 0.5)
    assert log[0].odom == (1.1, 2.1, 0.4)
    assert log[0].timestamp == 3.25


def test_wrong_token_count_names_the_line_and_the_expected_count(tmp_path: Path) -> None:
    bad = flaser([1.0, 2.0, 3.0, 4.0]).replace("FLASER 4", "FLASER 5")
    path = write_log(tmp_path / "short.log", [*HEADER, flaser([1.0, 2.0]), bad, flaser([1.0, 2.0])])
    with pytest.raises(LogFormatError) as info:
        read_carmen(path)
    err = info.value
    assert err.line_number == 4
    assert err.path == str(path)
    assert f"{path}:4:" in str(err)
    assert "expected 16" in str(err) and "n = 5" in str(err)
    assert isinstance(err, ValueError)


def test_non_numeric_range_names_the_line_and_the_beam(tmp_path: Path) -> None:
    path = write_log(
        tmp_path / "text.log", [*HEADER, flaser([1.0, 2.0, 3.0]), flaser([1.0, 2.0, "x7", 4.0])]
    )
    with pytest.raises(
        LogFormatError, match=r":4: range r_3 \(field 5\) = 'x7' is not a number"
    ) as info:
        read_carmen(path)
    assert info.value.line_number == 4


@pytest.mark.parametrize(
    ("pose", "field"),
    [
        ("1.0 abc 0.5 1.1 2.1 0.4", "y = 'abc' is not a number"),
        ("1.0 2.0 nan 1.1 2.1 0.4", "theta = 'nan'"),
    ],
)
def test_bad_pose_fields_are_reported(tmp_path: Path, pose: str, field: str) -> None:
    path = write_log(tmp_path / "pose.log", [*HEADER, flaser([1.0, 2.0], pose=pose)])
    with pytest.raises(LogFormatError, match=field) as info:
        read_carmen(path)
    assert info.value.line_number == 3


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("FLASER", "no beam count"),
        ("FLASER two 1.0 2.0 0 0 0 0 0 0 1.0 host 1.0", "n = 'two' is not an integer"),
        ("FLASER 1 1.0 0 0 0 0 0 0 1.0 host 1.0", "n = 1 is invalid"),
        (flaser([1.0, "nan"]), "range r_2 .* is invalid"),
        (flaser([1.0, -2.0]), "range r_2 .* is invalid"),
        (flaser([1.0, 2.0], stamp="later"), "timestamp = 'later' is not a number"),
    ],
)
def test_other_malformed_flaser_lines_raise(tmp_path: Path, line: str, message: str) -> None:
    path = write_log(tmp_path / "bad.log", [*HEADER, "ODOM 0 0 0 0 0 0 0.1 h 0.1", line])
    with pytest.raises(LogFormatError, match=message) as info:
        read_carmen(path)
    assert info.value.line_number == 4


def test_a_log_without_laser_scans_raises(tmp_path: Path) -> None:
    path = write_log(
        tmp_path / "odom_only.log", [*HEADER, "ODOM 0 0 0 0 0 0 0.11 pippo 0.11", "NEFF 30"]
    )
    with pytest.raises(LogFormatError, match="no FLASER lines") as info:
        read_carmen(path)
    assert info.value.line_number is None
    empty = tmp_path / "empty.log.gz"
    with gzip.open(empty, "wb"):
        pass
    with pytest.raises(LogFormatError, match="no FLASER lines"):
        read_carmen(empty)


def test_a_missing_file_raises_file_not_found(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.log"
    with pytest.raises(FileNotFoundError, match="CARMEN log not found") as info:
        read_carmen(missing)
    assert info.value.filename == str(missing)
    with pytest.raises(IsADirectoryError):
        read_carmen(tmp_path)


def test_truncated_gzip_raises_log_format_error(aces_path: Path, tmp_path: Path) -> None:
    truncated = tmp_path / "truncated.log.gz"
    truncated.write_bytes(aces_path.read_bytes()[:5000])
    with pytest.raises(LogFormatError, match="corrupt or truncated gzip"):
        read_carmen(truncated)


@pytest.mark.parametrize("value", [0.0, -1.0, math.inf, math.nan])
def test_bad_no_return_range_is_rejected(aces_path: Path, value: float) -> None:
    with pytest.raises(ValueError, match="no_return_range"):
        read_carmen(aces_path, no_return_range=value)
