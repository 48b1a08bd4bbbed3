"""Rigid transforms of ROS (translation + unit quaternion x, y, z, w) and the transform tree of a
bag (/tf, /tf_static, or an Odometry topic standing in for one link), looked up at a stamp.

Lookups compose the links from a frame up to an ancestor. A stamp that a link's samples hold
exactly gives that sample untouched (no interpolation, so a recording's poses come back bit for
bit); between two samples the translation is interpolated linearly and the rotation by slerp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Transform",
    "TransformTree",
    "compose",
    "planar_pose",
    "quaternion_of_yaw",
    "yaw_of_quaternion",
]

IDENTITY_Q = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Transform:
    """Pose of a child frame in its parent: translation (x, y, z) and quaternion (x, y, z, w)."""

    t: tuple[float, float, float] = (0.0, 0.0, 0.0)
    q: tuple[float, float, float, float] = IDENTITY_Q


def _qmul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def _rotate(q: tuple[float, ...], v: tuple[float, float, float]) -> tuple[float, float, float]:
    if v == (0.0, 0.0, 0.0):  # exact: a frame at its parent's origin keeps the parent's position
        return (0.0, 0.0, 0.0)
    r = rotation_matrix(q)
    out = r @ np.asarray(v, dtype=np.float64)
    return (float(out[0]), float(out[1]), float(out[2]))


def rotation_matrix(q: tuple[float, ...]) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def compose(a: Transform, b: Transform) -> Transform:
    """a * b: the pose of b's child in a's parent (b is given in a's child frame)."""
    r = _rotate(a.q, b.t)
    t = (a.t[0] + r[0], a.t[1] + r[1], a.t[2] + r[2])
    q = a.q if b.q == IDENTITY_Q else _qmul(a.q, b.q)
    return Transform(t, q)


def yaw_of_quaternion(q: tuple[float, ...]) -> float:
    """Heading of the frame's x axis projected on the ground plane.

    The x component is written w² + x² - y² - z² rather than 1 - 2(y² + z²): equal for a unit
    quaternion, but without the cancellation near ±90° that makes every other heading there
    unreachable from a float quaternion (see :func:`quaternion_of_yaw`)."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), (w * w + x * x) - (y * y + z * z))


def quaternion_of_yaw(theta: float) -> tuple[float, float, float, float]:
    """The rotation about z by theta, as the unit quaternion whose :func:`yaw_of_quaternion` is
    theta exactly (searched over the last bits of z and w), so that a pose written to a bag and
    read back is the very pose that was written (theta in (-pi, pi])."""
    z, w = math.sin(theta / 2.0), math.cos(theta / 2.0)
    if yaw_of_quaternion((0.0, 0.0, z, w)) == theta:
        return (0.0, 0.0, z, w)
    for zz in _ulps(z, 8):
        for ww in _ulps(w, 8):
            if yaw_of_quaternion((0.0, 0.0, zz, ww)) == theta:
                return (0.0, 0.0, zz, ww)
    return (0.0, 0.0, z, w)


def _ulps(v: float, n: int) -> list[float]:
    """v and its n float neighbours on each side, nearest first."""
    out = [v]
    up = down = v
    for _ in range(n):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        out += [up, down]
    return out


def planar_pose(tf: Transform) -> tuple[tuple[float, float, float], bool]:
    """((x, y, yaw), mirrored) of a sensor frame in the fixed frame.

    ``mirrored`` is True when the sensor's z axis points down (a laser mounted upside down): its
    beams then sweep clockwise seen from above, so a beam at angle a in the sensor frame lies at
    -a from the heading.
    """
    x, y, z, w = tf.q
    z_up = 1.0 - 2.0 * (x * x + y * y)  # z component of the sensor's z axis
    mirrored = z_up < 0.0
    yaw = yaw_of_quaternion(tf.q)
    return (float(tf.t[0]), float(tf.t[1]), yaw), mirrored


def _slerp(
    a: tuple[float, ...], b: tuple[float, ...], s: float
) -> tuple[float, float, float, float]:
    qa, qb = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = float(qa @ qb)
    if d < 0.0:  # the short way round
        qb, d = -qb, -d
    if d > 0.9995:
        q = qa + s * (qb - qa)
    else:
        th = math.acos(min(1.0, d))
        q = (math.sin((1 - s) * th) * qa + math.sin(s * th) * qb) / math.sin(th)
    q /= np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


@dataclass
class _Link:
    """One child frame's transform in its parent over time (a static link has one sample)."""

    parent: str
    static: bool
    stamps: list[int] = field(default_factory=list)
    transforms: list[Transform] = field(default_factory=list)
    _order: np.ndarray | None = None

    def add(self, stamp: int, tf: Transform) -> None:
        self.stamps.append(stamp)
        self.transforms.append(tf)
        self._order = None

    def at(self, stamp: int, tolerance_ns: int) -> Transform | None:
        if self.static:
            return self.transforms[-1]
        if self._order is None:
            # A link on /tf that never moves (ROS 1's static_transform_publisher, a driver
            # publishing its mount) holds at every stamp, like a /tf_static one.
            self._constant = all(t == self.transforms[0] for t in self.transforms)
            self._order = np.argsort(np.asarray(self.stamps, dtype=np.int64), kind="stable")
            self._sorted = np.asarray(self.stamps, dtype=np.int64)[self._order]
        if self._constant:
            return self.transforms[0]
        s = self._sorted
        i = int(np.searchsorted(s, stamp, side="left"))
        if i < len(s) and s[i] == stamp:
            return self.transforms[int(self._order[i])]
        if i == 0 or i == len(s):
            return None  # no sample on one side: no extrapolation
        t0, t1 = int(s[i - 1]), int(s[i])
        if stamp - t0 > tolerance_ns or t1 - stamp > tolerance_ns:
            return None
        a, b = self.transforms[int(self._order[i - 1])], self.transforms[int(self._order[i])]
        f = (stamp - t0) / (t1 - t0)
        t = tuple(a.t[k] + f * (b.t[k] - a.t[k]) for k in range(3))
        return Transform((t[0], t[1], t[2]), _slerp(a.q, b.q, f))


class TransformTree:
    """The frames of a bag: each child frame with its parent link (ROS tf is a tree)."""

    def __init__(self) -> None:
        self.links: dict[str, _Link] = {}

    def add(self, parent: str, child: str, stamp: int, tf: Transform, static: bool) -> None:
        parent, child = parent.lstrip("/"), child.lstrip("/")
        link = self.links.get(child)
        if link is None or link.parent != parent or (static and not link.static):
            link = self.links[child] = _Link(parent, static)
        link.add(stamp, tf)

    def ancestors(self, frame: str) -> list[str]:
        """frame, its parent, ..., up to the root of its tree."""
        out = [frame.lstrip("/")]
        while out[-1] in self.links and len(out) <= len(self.links):
            out.append(self.links[out[-1]].parent)
        return out

    def lookup(self, fixed: str, frame: str, stamp: int, tolerance_ns: int) -> Transform | None:
        """Pose of ``frame`` in ``fixed`` at ``stamp``; None when a link has no sample near it or
        ``fixed`` is not an ancestor of ``frame``."""
        tf = Transform()
        node = frame.lstrip("/")
        for _ in range(len(self.links) + 1):
            if node == fixed:
                return tf
            link = self.links.get(node)
            if link is None:
                return None
            step = link.at(stamp, tolerance_ns)
            if step is None:
                return None
            tf = compose(step, tf)
            node = link.parent
        return None  # a cycle in the bag's transforms

    def frames(self) -> list[str]:
        return sorted(set(self.links) | {ln.parent for ln in self.links.values()})
