"""Reading ROS bags with ``rosbags`` (ROS 1 ``.bag``; ROS 2 ``.mcap``, ``.db3`` or a bag folder):
the LaserScan messages of one topic and the transform tree (/tf, /tf_static, or an Odometry
topic standing in for the link it describes).

Every failure of the file itself (truncated, corrupt, not a bag) becomes a :class:`BagError`
naming the file and what is accepted; the CLI prints it as one line.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .transforms import Transform, TransformTree

__all__ = ["ACCEPTED", "BagError", "RawScan", "open_bag", "read_scans", "read_tree"]

ACCEPTED = "a ROS 1 .bag, a ROS 2 .mcap or .db3 file, or a ROS 2 bag folder"
LASER_SCAN = ("sensor_msgs/msg/LaserScan", "sensor_msgs/LaserScan")
ODOMETRY = ("nav_msgs/msg/Odometry", "nav_msgs/Odometry")
TF_MESSAGE = ("tf2_msgs/msg/TFMessage", "tf2_msgs/TFMessage", "tf/msg/tfMessage")


class BagError(ValueError):
    """A bag that cannot be used: the message names the file and what is accepted."""


@dataclass
class RawScan:
    """One LaserScan as recorded (ranges float32, angles in the laser frame)."""

    stamp: int  # ns
    frame_id: str
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray


def _read_errors() -> tuple[type[BaseException], ...]:
    """What ``rosbags`` raises on a damaged file (its own errors, and the decoding errors of
    truncated records that surface before its checks)."""
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error
    from rosbags.serde import SerdeError

    errors: list[type[BaseException]] = [AnyReaderError, Reader1Error, Reader2Error, SerdeError]
    try:
        from sqlite3 import DatabaseError

        errors.append(DatabaseError)
    except ImportError:  # pragma: no cover - sqlite3 is part of CPython
        pass
    errors += [struct.error, EOFError, UnicodeDecodeError, IndexError, KeyError, AssertionError]
    errors += [ValueError, TypeError, OverflowError, MemoryError]
    return tuple(errors)


class Bag:
    """An open bag: its topics, and the messages of some topics, decoded."""

    def __init__(self, path: Path, reader: Any) -> None:
        self.path = path
        self.reader = reader
        self.errors = _read_errors()

    def topics(self) -> dict[str, str]:
        """topic -> message type."""
        return {c.topic: c.msgtype for c in self.reader.connections}

    def describe(self) -> str:
        t = self.topics()
        return ", ".join(f"{k} ({v})" for k, v in sorted(t.items())) or "none"

    def messages(self, topics: list[str]) -> Iterator[tuple[str, str, int, Any]]:
        """(topic, msgtype, receive time ns, decoded message) in time order."""
        conns = [c for c in self.reader.connections if c.topic in topics]
        if not conns:
            return
        try:
            for conn, t, raw in self.reader.messages(connections=conns):
                yield conn.topic, conn.msgtype, int(t), self.reader.deserialize(raw, conn.msgtype)
        except self.errors as e:
            raise _damaged(self.path, e) from None

    def close(self) -> None:
        try:
            self.reader.close()
        except self.errors:
            pass


def _damaged(path: Path, e: BaseException) -> BagError:
    why = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
    return BagError(f"bag '{path}' cannot be read ({why}); accepted: an undamaged bag ({ACCEPTED})")


def open_bag(path: str | os.PathLike[str]) -> Bag:
    """Open a bag for reading, or raise BagError (missing, unsupported, damaged)."""
    from rosbags.highlevel import AnyReader

    from .write import typestore

    p = Path(path)
    if not p.exists():
        raise BagError(f"bag '{p}' does not exist; accepted: {ACCEPTED}")
    if p.is_dir():
        if not (p / "metadata.yaml").is_file():
            raise BagError(f"'{p}' is a folder without metadata.yaml; accepted: {ACCEPTED}")
    elif p.suffix not in (".bag", ".mcap", ".db3"):
        raise BagError(
            f"bag '{p}' has the unsupported extension {p.suffix!r}; accepted: {ACCEPTED}"
        )
    errors = _read_errors()
    try:
        reader = AnyReader([p], default_typestore=typestore(p.suffix == ".bag"))
        reader.open()
    except errors as e:
        raise _damaged(p, e) from None
    return Bag(p, reader)


def _stamp(header: Any) -> int:
    return int(header.stamp.sec) * 10**9 + int(header.stamp.nanosec)


def _topics_of(bag: Bag, types: tuple[str, ...]) -> list[str]:
    return sorted(t for t, m in bag.topics().items() if m in types)


def scan_topic(bag: Bag, requested: str | None) -> str:
    """The requested LaserScan topic, or the bag's only one; BagError listing the topics."""
    scans = _topics_of(bag, LASER_SCAN)
    if requested is not None:
        if requested not in bag.topics():
            raise BagError(
                f"--scan-topic = {requested!r} is not in bag '{bag.path}'; accepted: one of its "
                f"topics: {bag.describe()}"
            )
        if requested not in scans:
            raise BagError(
                f"--scan-topic = {requested!r} carries {bag.topics()[requested]}; accepted: a "
                f"sensor_msgs/LaserScan topic of the bag: {', '.join(scans) or 'none'}"
            )
        return requested
    if len(scans) != 1:
        what = "no" if not scans else f"{len(scans)}"
        raise BagError(
            f"bag '{bag.path}' has {what} sensor_msgs/LaserScan topics; accepted: a bag with "
            f"one, or --scan-topic naming one (its topics: {bag.describe()})"
        )
    return scans[0]


def read_scans(bag: Bag, topic: str) -> list[RawScan]:
    out = []
    for _, _, _, m in bag.messages([topic]):
        out.append(
            RawScan(
                _stamp(m.header), str(m.header.frame_id).lstrip("/"), float(m.angle_min),
                float(m.angle_increment), float(m.range_min), float(m.range_max),
                np.asarray(m.ranges, dtype=np.float32),
            )
        )  # fmt: skip
    return out


def _transform(pose: Any, translation: bool) -> Transform:
    v = pose.translation if translation else pose.position
    r = pose.rotation if translation else pose.orientation
    return Transform(
        (float(v.x), float(v.y), float(v.z)), (float(r.x), float(r.y), float(r.z), float(r.w))
    )


def read_tree(bag: Bag, odom_topic: str | None) -> tuple[TransformTree, list[str], str | None]:
    """The transform tree of /tf and /tf_static (each TFMessage topic of the bag), with the
    Odometry topic's link (header.frame_id -> child_frame_id) replacing the /tf one when given.
    Returns (tree, the topics read, the Odometry's frame or None)."""
    tf_topics = _topics_of(bag, TF_MESSAGE)
    topics = list(tf_topics)
    if odom_topic is not None:
        if odom_topic not in bag.topics():
            raise BagError(
                f"--odom-topic = {odom_topic!r} is not in bag '{bag.path}'; accepted: one of its "
                f"topics: {bag.describe()}"
            )
        if bag.topics()[odom_topic] not in ODOMETRY:
            raise BagError(
                f"--odom-topic = {odom_topic!r} carries {bag.topics()[odom_topic]}; accepted: a "
                f"nav_msgs/Odometry topic of the bag: {', '.join(_topics_of(bag, ODOMETRY)) or 'none'}"
            )
        topics.append(odom_topic)
    tree = TransformTree()
    odom_links: set[str] = set()
    odom_frame: str | None = None
    if odom_topic is not None:  # first, so that its links win over /tf's whatever the order
        for _, _, _, m in bag.messages([odom_topic]):
            child = str(m.child_frame_id).lstrip("/") or "base_link"
            odom_links.add(child)
            odom_frame = str(m.header.frame_id).lstrip("/")
            pose = _transform(m.pose.pose, False)
            tree.add(m.header.frame_id, child, _stamp(m.header), pose, False)
    for topic, _, _, m in bag.messages(tf_topics):
        static = topic.endswith("tf_static")
        for t in m.transforms:
            child = str(t.child_frame_id).lstrip("/")
            if child in odom_links:
                continue  # the Odometry topic is the source of this link
            pose = _transform(t.transform, True)
            tree.add(t.header.frame_id, child, _stamp(t.header), pose, static)
    return tree, topics, odom_frame
