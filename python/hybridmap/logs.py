"""Reader of CARMEN laser logs (the ``FLASER`` lines), plain or gzip-compressed.

A front-laser line reads::

    FLASER n r_1 ... r_n x y theta odom_x odom_y odom_theta timestamp host logger_timestamp

``x y theta`` is the (corrected) pose of the laser, ``odom_*`` the raw odometry. The scan covers
180 degrees: beam ``i`` (0-based) points at ``theta - pi/2 + i * step`` with ``step = pi / n`` for
an even ``n`` (180, 360: n beams of one step each over the half circle) and
``step = pi / (n - 1)`` for an odd ``n`` (181, 361: both ends of the half circle included).
Ranges at or beyond ``no_return_range`` (80 m by default, as CARMEN's SICK driver reports a
missing echo) are no-returns: they are kept as read and flagged in ``no_return``.

Every other line (``ODOM``, ``PARAM``, ``NEFF``, ``RLASER``, ``TRUEPOS``, ``SYNC``, ``ROBOTLASER*``,
``#`` comments, blank lines) is skipped. Compression is detected from the gzip magic bytes, not
from the file name.
"""

from __future__ import annotations

import errno
import gzip
import math
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from numbers import Real
from os import PathLike
from pathlib import Path
from typing import Any, Union, overload

import numpy as np

__all__ = [
    "NO_RETURN_RANGE",
    "LaserLog",
    "LaserScanRecord",
    "LogFormatError",
    "beam_angles",
    "iter_carmen",
    "read_carmen",
]

#: Ranges at or beyond this many metres mean "no return" (CARMEN's convention for the SICK LMS).
NO_RETURN_RANGE = 80.0

_GZIP_MAGIC = b"\x1f\x8b"
_FLASER_LAYOUT = (
    "FLASER n r_1 ... r_n x y theta odom_x odom_y odom_theta timestamp host logger_timestamp"
)
_POSE_FIELDS = ("x", "y", "theta", "odom_x", "odom_y", "odom_theta")

PathArg = Union[str, "PathLike[str]"]


class LogFormatError(ValueError):
    """A laser log that cannot be read: names the file, the line and what was expected."""

    def __init__(self, path: PathArg, line_number: int | None, message: str) -> None:
        self.path = str(path)
        self.line_number = line_number
        self.reason = message
        where = self.path if line_number is None else f"{self.path}:{line_number}"
        super().__init__(f"{where}: {message}")


@lru_cache(maxsize=16)
def _cached_angles(n: int) -> np.ndarray:
    step = math.pi / n if n % 2 == 0 else math.pi / (n - 1)
    angles = -0.5 * math.pi + np.arange(n, dtype=np.float64) * step
    angles.flags.writeable = False
    return angles


def beam_angles(n: int) -> np.ndarray:
    """Beam angles of an n-beam FLASER scan, relative to the heading, in radians.

    ``-pi/2 + i * pi / n`` for even n, ``-pi/2 + i * pi / (n - 1)`` for odd n (i = 0 .. n-1).
    The array is shared and read-only.

    Raises:
        ValueError: n is not an integer >= 2.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n = {n!r} is invalid; accepted: an integer >= 2")
    return _cached_angles(int(n))


@dataclass(frozen=True, eq=False)
class LaserScanRecord:
    """One FLASER line.

    Attributes:
        ranges: float64 (n,) ranges in metres, as read (read-only).
        angles: float64 (n,) beam angles relative to the heading, radians (read-only, shared).
        no_return: bool (n,) True where the range is >= the log's no-return range (read-only).
        pose: corrected laser pose (x, y, theta), metres and radians.
        odom: odometry pose (odom_x, odom_y, odom_theta).
        timestamp: the line's timestamp (seconds).
        line_number: 1-based line of the file the record came from.
        host: the host field.
        logger_timestamp: the logger's timestamp (seconds).
    """

    ranges: np.ndarray
    angles: np.ndarray
    no_return: np.ndarray
    pose: tuple[float, float, float]
    odom: tuple[float, float, float]
    timestamp: float
    line_number: int
    host: str = ""
    logger_timestamp: float = float("nan")

    @property
    def num_beams(self) -> int:
        """Number of beams n."""
        return int(self.ranges.shape[0])

    def endpoints(self, max_range: float | None = None) -> np.ndarray:
        """World (x, y) end points of the beams that returned, shape (k, 2).

        Args:
            max_range: if given, beams with range >= max_range are left out as well.
        """
        keep = ~self.no_return & (self.ranges > 0.0)
        if max_range is not None:
            keep &= self.ranges < max_range
        r = self.ranges[keep]
        heading = self.pose[2] + self.angles[keep]
        return np.column_stack(
            (self.pose[0] + r * np.cos(heading), self.pose[1] + r * np.sin(heading))
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, LaserScanRecord):
            return NotImplemented
        return (
            self.pose == other.pose
            and self.odom == other.odom
            and self.timestamp == other.timestamp
            and self.line_number == other.line_number
            and self.host == other.host
            and _same_float(self.logger_timestamp, other.logger_timestamp)
            and np.array_equal(self.ranges, other.ranges)
            and np.array_equal(self.angles, other.angles)
            and np.array_equal(self.no_return, other.no_return)
        )

    __hash__ = None  # type: ignore[assignment]


def _same_float(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


class LaserLog(Sequence[LaserScanRecord]):
    """The FLASER scans of one log, in file order."""

    def __init__(
        self,
        records: Sequence[LaserScanRecord],
        path: PathArg | None = None,
        no_return_range: float = NO_RETURN_RANGE,
    ) -> None:
        self._records: tuple[LaserScanRecord, ...] = tuple(records)
        self.path: Path | None = None if path is None else Path(path)
        self.no_return_range = float(no_return_range)

    def __len__(self) -> int:
        return len(self._records)

    @overload
    def __getitem__(self, index: int) -> LaserScanRecord: ...

    @overload
    def __getitem__(self, index: slice) -> LaserLog: ...

    def __getitem__(self, index: int | slice) -> LaserScanRecord | LaserLog:
        if isinstance(index, slice):
            return LaserLog(self._records[index], self.path, self.no_return_range)
        return self._records[index]

    def __iter__(self) -> Iterator[LaserScanRecord]:
        return iter(self._records)

    def __repr__(self) -> str:
        return f"LaserLog({len(self)} scans from {str(self.path)!r})"

    @property
    def records(self) -> tuple[LaserScanRecord, ...]:
        return self._records

    @property
    def poses(self) -> np.ndarray:
        """(N, 3) float64 corrected poses (x, y, theta)."""
        return np.array([r.pose for r in self._records], dtype=np.float64).reshape(-1, 3)

    @property
    def odom(self) -> np.ndarray:
        """(N, 3) float64 odometry poses."""
        return np.array([r.odom for r in self._records], dtype=np.float64).reshape(-1, 3)

    @property
    def timestamps(self) -> np.ndarray:
        """(N,) float64 timestamps."""
        return np.array([r.timestamp for r in self._records], dtype=np.float64)

    @property
    def beam_counts(self) -> np.ndarray:
        """(N,) int64 number of beams of every scan."""
        return np.array([r.num_beams for r in self._records], dtype=np.int64)

    @property
    def num_beams(self) -> int:
        """The number of beams shared by all scans.

        Raises:
            ValueError: the scans differ in beam count (see ``beam_counts``).
        """
        counts = np.unique(self.beam_counts)
        if counts.size != 1:
            raise ValueError(
                f"the log's scans have {counts.size} different beam counts "
                f"({', '.join(map(str, counts[:5]))}); see beam_counts"
            )
        return int(counts[0])

    def bounds(
        self, include_endpoints: bool = False, max_range: float | None = None
    ) -> tuple[float, float, float, float]:
        """Bounding box (x_min, y_min, x_max, y_max) of the poses, in metres.

        Args:
            include_endpoints: also cover the end points of every beam that returned.
            max_range: with include_endpoints, leave out beams with range >= max_range.

        Raises:
            ValueError: the log holds no scans.
        """
        if not self._records:
            raise ValueError("an empty LaserLog has no bounds")
        xy = self.poses[:, :2]
        if include_endpoints:
            xy = np.concatenate([xy, *(r.endpoints(max_range) for r in self._records)])
        lo = xy.min(axis=0)
        hi = xy.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def _open_text(path: Path) -> Any:
    with open(path, "rb") as raw:
        magic = raw.read(2)
    if magic == _GZIP_MAGIC:
        return gzip.open(path, "rt", encoding="latin-1")
    return open(path, encoding="latin-1")


def _parse_number(path: Path, line_number: int, token: str, what: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise LogFormatError(path, line_number, f"{what} = {token!r} is not a number") from None
    if not math.isfinite(value):
        raise LogFormatError(
            path, line_number, f"{what} = {token!r} is invalid; accepted: a finite number"
        )
    return value


def _parse_flaser(
    path: Path, line_number: int, tokens: list[str], no_return_range: float
) -> LaserScanRecord:
    if len(tokens) < 2:
        raise LogFormatError(
            path, line_number, f"FLASER line has no beam count; expected {_FLASER_LAYOUT}"
        )
    try:
        n = int(tokens[1])
    except ValueError:
        raise LogFormatError(
            path,
            line_number,
            f"beam count n = {tokens[1]!r} is not an integer; expected {_FLASER_LAYOUT}",
        ) from None
    if n < 2:
        raise LogFormatError(
            path, line_number, f"beam count n = {n} is invalid; accepted: an integer >= 2"
        )
    expected = n + 11
    if len(tokens) != expected:
        raise LogFormatError(
            path,
            line_number,
            f"FLASER line has {len(tokens)} fields; expected {expected} for n = {n}: "
            f"{_FLASER_LAYOUT}",
        )
    range_tokens = tokens[2 : 2 + n]
    try:
        ranges = np.array(range_tokens, dtype=np.float64)
    except ValueError:
        for i, token in enumerate(range_tokens):
            try:
                float(token)
            except ValueError:
                raise LogFormatError(
                    path,
                    line_number,
                    f"range r_{i + 1} (field {i + 3}) = {token!r} is not a number",
                ) from None
        raise  # numpy refused a token that float() accepts: report numpy's reason
    bad = ~np.isfinite(ranges) | (ranges < 0.0)
    if bad.any():
        i = int(np.argmax(bad))
        raise LogFormatError(
            path,
            line_number,
            f"range r_{i + 1} (field {i + 3}) = {range_tokens[i]!r} is invalid; accepted: "
            f"a finite range >= 0 (>= {no_return_range:g} m means no return)",
        )
    values = [
        _parse_number(path, line_number, tokens[2 + n + k], name)
        for k, name in enumerate(_POSE_FIELDS)
    ]
    timestamp = _parse_number(path, line_number, tokens[n + 8], "timestamp")
    logger_timestamp = _parse_number(path, line_number, tokens[n + 10], "logger_timestamp")
    ranges.flags.writeable = False
    no_return = ranges >= no_return_range
    no_return.flags.writeable = False
    return LaserScanRecord(
        ranges=ranges,
        angles=_cached_angles(n),
        no_return=no_return,
        pose=(values[0], values[1], values[2]),
        odom=(values[3], values[4], values[5]),
        timestamp=timestamp,
        line_number=line_number,
        host=tokens[n + 9],
        logger_timestamp=logger_timestamp,
    )


def iter_carmen(
    path: PathArg, no_return_range: float = NO_RETURN_RANGE
) -> Iterator[LaserScanRecord]:
    """Yields the FLASER records of a CARMEN log one by one, in file order.

    The arguments and the file's existence are checked at once; the lines as they are read.

    Args:
        path: the log, plain text or gzip (detected from its first bytes).
        no_return_range: ranges >= this (metres) are flagged as no-returns.

    Raises:
        FileNotFoundError: the file does not exist.
        IsADirectoryError: the path is a directory.
        ValueError: no_return_range is not a finite number > 0.
        LogFormatError: (while iterating) a malformed FLASER line, with file and line number;
            corrupt gzip data; a log without any FLASER line.
    """
    if (
        isinstance(no_return_range, bool)
        or not isinstance(no_return_range, Real)
        or not math.isfinite(no_return_range)
        or no_return_range <= 0
    ):
        raise ValueError(
            f"no_return_range = {no_return_range!r} is invalid; "
            "accepted: a finite range in metres > 0"
        )
    file = Path(path)
    if not file.exists():
        raise FileNotFoundError(errno.ENOENT, "CARMEN log not found", str(file))
    if file.is_dir():
        raise IsADirectoryError(
            errno.EISDIR, "CARMEN log path is a directory, not a file", str(file)
        )
    return _records(file, float(no_return_range))


def _records(file: Path, no_return_range: float) -> Iterator[LaserScanRecord]:
    count = 0
    line_number = 0
    with _open_text(file) as stream:
        try:
            for line_number, line in enumerate(stream, start=1):
                if not line.lstrip().startswith("FLASER"):
                    continue
                tokens = line.split()
                if tokens[0] != "FLASER":
                    continue  # another line type that merely starts with these letters
                count += 1
                yield _parse_flaser(file, line_number, tokens, no_return_range)
        except (EOFError, zlib.error, gzip.BadGzipFile) as exc:
            raise LogFormatError(
                file, line_number + 1, f"corrupt or truncated gzip data ({exc})"
            ) from exc
    if count == 0:
        raise LogFormatError(
            file,
            None,
            f"no FLASER lines found in {line_number} lines: the log holds no laser scans",
        )


def read_carmen(path: PathArg, no_return_range: float = NO_RETURN_RANGE) -> LaserLog:
    """Reads every FLASER scan of a CARMEN log (see ``iter_carmen`` for arguments and errors)."""
    return LaserLog(list(iter_carmen(path, no_return_range)), path, no_return_range)
