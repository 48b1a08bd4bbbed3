"""Writing ROS bags with ``rosbags`` (no ROS install): a ROS 1 ``.bag``, or a ROS 2 bag as one
``.mcap`` or ``.db3`` file (or a bag folder), written atomically.

Messages are built with :func:`message`, which fills every field not given with its zero value
(ROS messages have no optional fields, and ``rosbags`` classes want them all).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

__all__ = ["BagWriter", "header", "message", "stamp", "typestore"]

#: Storage of a bag path, by its suffix (a path without one is a ROS 2 bag folder, MCAP inside).
STORAGE_BY_SUFFIX = {".bag": "ros1", ".mcap": "mcap", ".db3": "sqlite3", "": "mcap"}

_NUMPY = {
    "bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8, "uint8": np.uint8,
    "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
    "int64": np.int64, "uint64": np.uint64, "float32": np.float32, "float64": np.float64,
}  # fmt: skip


def typestore(ros1: bool) -> Any:
    """The message types of ROS 1 Noetic or ROS 2 Humble (ROS 1 with tf2_msgs/TFMessage, which
    the library's Noetic store lacks)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    if "tf2_msgs/msg/TFMessage" not in ts.fielddefs:
        ts.register(
            get_types_from_msg(
                "geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"
            )
        )
    return ts


def _zero(ts: Any, node: tuple[Any, Any]) -> Any:
    from rosbags.interfaces import Nodetype

    kind, detail = node
    if kind == Nodetype.BASE:
        name = detail[0]
        return "" if name == "string" else (False if name == "bool" else _NUMPY[name](0).item())
    if kind == Nodetype.NAME:
        return message(ts, detail)
    sub, size = detail
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY:
        return np.zeros(size if kind == Nodetype.ARRAY else 0, dtype=_NUMPY[sub[1][0]])
    return [_zero(ts, sub) for _ in range(size)] if kind == Nodetype.ARRAY else []


def message(ts: Any, msgtype: str, **fields: Any) -> Any:
    """An instance of ``msgtype`` (e.g. 'sensor_msgs/msg/LaserScan') with the given fields and
    zero values for the others."""
    _, defs = ts.fielddefs[msgtype]
    values = {name: fields[name] if name in fields else _zero(ts, node) for name, node in defs}
    unknown = set(fields) - set(values)
    if unknown:
        raise TypeError(f"{msgtype} has no field(s) {sorted(unknown)}")
    return ts.types[msgtype](**values)


def stamp(ts: Any, ns: int) -> Any:
    return message(ts, "builtin_interfaces/msg/Time", sec=int(ns // 10**9), nanosec=int(ns % 10**9))


def header(ts: Any, ns: int, frame_id: str) -> Any:
    return message(ts, "std_msgs/msg/Header", stamp=stamp(ts, ns), frame_id=frame_id)


class BagWriter:
    """Write messages to a bag at ``path``; the bag appears there only when closed cleanly.

    >>> with BagWriter("run.mcap") as bag:
    ...     bag.write("/scan", "sensor_msgs/msg/LaserScan", t_ns, msg)
    """

    def __init__(self, path: str | os.PathLike[str], storage: str | None = None) -> None:
        self.path = Path(path)
        self.storage = storage or STORAGE_BY_SUFFIX.get(self.path.suffix, "")
        if self.storage not in ("ros1", "mcap", "sqlite3"):
            raise ValueError(
                f"bag path '{self.path}' has the suffix {self.path.suffix!r}; accepted: .bag "
                "(ROS 1), .mcap or .db3 (ROS 2), or a folder name (ROS 2, MCAP)"
            )
        self.ts = typestore(self.storage == "ros1")
        self.connections: dict[str, Any] = {}
        self.count = 0
        self._tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.", dir=self.path.parent))
        self._inner = self._tmp / ("bag.bag" if self.storage == "ros1" else "bag")
        if self.storage == "ros1":
            from rosbags.rosbag1 import Writer as Writer1

            self._writer: Any = Writer1(self._inner)
        else:
            from rosbags.rosbag2 import StoragePlugin
            from rosbags.rosbag2 import Writer as Writer2

            plugin = StoragePlugin.MCAP if self.storage == "mcap" else StoragePlugin.SQLITE3
            self._writer = Writer2(self._inner, version=9, storage_plugin=plugin)
            if self.storage == "mcap":  # zstd chunks, which ros2 bag, Foxglove and rosbags read
                from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()

    def write(self, topic: str, msgtype: str, t_ns: int, msg: Any, latched: bool = False) -> None:
        conn = self.connections.get(topic)
        if conn is None:
            extra: dict[str, Any] = {}
            if latched and self.storage == "ros1":
                extra["latching"] = 1
            elif latched:
                extra["offered_qos_profiles"] = [_latched_qos()]
            conn = self._writer.add_connection(topic, msgtype, typestore=self.ts, **extra)
            self.connections[topic] = conn
        data = (
            self.ts.serialize_ros1(msg, msgtype)
            if self.storage == "ros1"
            else self.ts.serialize_cdr(msg, msgtype)
        )
        self._writer.write(conn, int(t_ns), data)
        self.count += 1

    def close(self) -> Path:
        """Finish the bag and move it into place (a ROS 2 bag's single storage file for a
        ``.mcap`` / ``.db3`` path, else the bag folder)."""
        self._writer.close()
        try:
            if self.storage == "ros1":
                os.replace(self._inner, self.path)
            elif self.path.suffix in (".mcap", ".db3"):
                (inner,) = [p for p in self._inner.iterdir() if p.suffix == self.path.suffix]
                os.replace(inner, self.path)
            else:
                if self.path.exists():
                    shutil.rmtree(self.path)
                os.replace(self._inner, self.path)
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)
        return self.path

    def abort(self) -> None:
        try:
            self._writer.close()
        except Exception:  # the bag is being thrown away: a second failure changes nothing
            pass
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def _latched_qos() -> Any:
    """Transient-local durability: a late subscriber (``ros2 bag play``) still gets /tf_static."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
    from rosbags.interfaces import QosTime as Time

    return Qos(
        QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
        Time(0, 0), Time(0, 0), QosLiveliness.AUTOMATIC, Time(0, 0), False,
    )  # fmt: skip
