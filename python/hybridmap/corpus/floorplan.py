"""Procedural floor plans: rooms off corridors and around halls, drawn from a seed.

A building is a stack of horizontal bands, bottom to top. A *corridor* band is one long free
slot; a *strip* band is cut into slots by dividing walls (some slanted): rooms, cross passages that
join two corridors (loops) and stubs that open on one side only (dead ends); a *hall* band holds
one large hall with rooms on either side. Walls separate the bands. Every room gets at least one
door to a neighbour: to a corridor or hall where it touches one, else to a room; more doors join
neighbouring rooms. Doors are 0.6-1.2 m wide, and a share of them narrower than the robot
(0.30-0.48 m, the robot's diameter being 0.5 m). Rooms hold furniture (tables, some rotated, and
pillars), corridors some clutter along their walls, halls pillars; a building corner may be cut by
a slanted outer wall.

:func:`plan` builds the geometry (metres) from a seed, :func:`draw` rasterises it, and
:func:`generate` does both. The same seed and parameters always give the same raster (numpy's
PCG64 generator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .canvas import Canvas

__all__ = ["LAYOUTS", "Door", "FloorPlan", "Slot", "draw", "generate", "plan"]

#: Layouts: one corridor between two strips of rooms; two corridors joined by cross passages
#: (loops); a corridor beside a hall band.
LAYOUTS: tuple[str, ...] = ("corridor", "loop", "hall")
#: Door widths: ordinary doors, and the doors narrower than the robot (diameter 0.5 m).
DOOR_WIDTH = (0.6, 1.2)
NARROW_DOOR_WIDTH = (0.30, 0.48)
#: Shortest main corridor, metres.
MIN_CORRIDOR = 30.0
_SIDE_MARGIN = 0.2  # door edge to the nearest crossing wall face, metres
_FURNITURE_DOOR_GAP = 1.0  # furniture keeps this far from every door centre, metres


@dataclass
class Slot:
    """A free region of a band between two dividing walls. The left wall runs from x = l0 at the
    band's bottom to l1 at its top, the right one from r0 to r1."""

    kind: str  # room | corridor | hall | passage | stub
    band: int
    l0: float
    l1: float
    r0: float
    r1: float
    open_up: bool = False  # a stub opens to the band above (else below)

    def span(self, top: bool) -> tuple[float, float]:
        return (self.l1, self.r1) if top else (self.l0, self.r0)


@dataclass
class Door:
    """A door: its centre, width (metres), the wall's direction (unit vector) and what it joins."""

    x: float
    y: float
    width: float
    direction: tuple[float, float]
    kind: str  # room (room <-> corridor/hall), link (room <-> room), opening (wide)

    @property
    def narrow(self) -> bool:
        return self.width < 2 * 0.25


@dataclass
class FloorPlan:
    """A floor plan in metres: the building is [0, width] x [0, height]."""

    width: float
    height: float
    wall: float
    outer: float
    bands: list[tuple[str, float, float]] = field(default_factory=list)
    slots: list[Slot] = field(default_factory=list)
    walls: list[tuple[tuple[float, float], tuple[float, float], float]] = field(
        default_factory=list
    )
    doors: list[Door] = field(default_factory=list)
    openings: list[tuple[tuple[float, float], tuple[float, float], float]] = field(
        default_factory=list
    )
    boxes: list[list[tuple[float, float]]] = field(default_factory=list)  # convex polygons
    discs: list[tuple[float, float, float]] = field(default_factory=list)
    cut: list[tuple[float, float]] | None = None  # a solid corner triangle

    def corridor_lengths(self) -> list[float]:
        """Lengths of the corridor bands (the free run along x), metres."""
        return [s.r0 - s.l0 for s in self.slots if s.kind == "corridor"]


# ------------------------------------------------------------------------------------ bands


def _bands(rng: np.random.Generator, layout: str) -> list[tuple[str, float]]:
    """(kind, height) of each band, bottom to top."""
    cw = float(rng.uniform(1.5, 2.5))

    def depth() -> float:
        return float(rng.uniform(3.5, 6.5))

    if layout == "corridor":
        return [("strip", depth()), ("corridor", cw), ("strip", depth())]
    if layout == "loop":
        cw2 = float(rng.uniform(1.5, 2.5))
        return [
            ("strip", depth()),
            ("corridor", cw),
            ("strip", depth()),
            ("corridor", cw2),
            ("strip", depth()),
        ]
    return [("strip", depth()), ("corridor", cw), ("hall", float(rng.uniform(7.0, 10.0))),
            ("strip", depth())]  # fmt: skip


def _strip_slots(
    rng: np.random.Generator, band: int, x0: float, x1: float, sides: tuple[bool, bool],
    p_slant: float, cw: float,
) -> list[Slot]:  # fmt: skip
    """Cuts [x0, x1] into rooms 3-7 m wide, with a cross passage (the band lies between two
    corridors: ``sides`` = (corridor below, corridor above)) or a dead-end stub opening to a
    corridor now and then; some dividing walls slanted."""
    joins = all(sides)
    edges = [x0]
    kinds: list[str] = []
    x = x0
    while x1 - x > 3.0:
        roll = rng.random()
        if joins and roll < 0.22 and x1 - x > cw + 3.0:
            kind, w = "passage", cw
        elif roll > 0.9 and any(sides) and x1 - x > cw + 3.0:
            kind, w = "stub", cw
        else:
            kind, w = "room", float(rng.uniform(3.0, 7.0))
        if x1 - (x + w) < 3.0:
            w = x1 - x
        x += w
        edges.append(x)
        kinds.append(kind)
    edges[-1] = x1
    # Slant: the dividing wall's top end moves sideways, never into a neighbouring slot.
    tops = list(edges)
    for i in range(1, len(edges) - 1):
        if "room" == kinds[i - 1] == kinds[i] and rng.random() < p_slant:
            room = min(edges[i] - edges[i - 1], edges[i + 1] - edges[i])
            tops[i] = edges[i] + float(rng.uniform(-0.35, 0.35)) * room
    up = sides[1] if not all(sides) else bool(rng.random() < 0.5)
    return [
        Slot(k, band, edges[i], tops[i], edges[i + 1], tops[i + 1], open_up=up)
        for i, k in enumerate(kinds)
    ]


def _hall_slots(rng: np.random.Generator, band: int, x0: float, x1: float) -> list[Slot]:
    """A hall 12-18 m wide somewhere along the band, rooms on both sides."""
    hw = float(rng.uniform(12.0, 18.0))
    hx0 = x0 + float(rng.uniform(0.2, 0.8)) * (x1 - x0 - hw)
    slots: list[Slot] = []
    for a, b in ((x0, hx0), (hx0 + hw, x1)):
        x = a
        while b - x > 2.5:
            w = float(rng.uniform(3.0, 6.0))
            if b - (x + w) < 3.0:
                w = b - x
            slots.append(Slot("room", band, x, x, x + w, x + w))
            x += w
    slots.append(Slot("hall", band, hx0, hx0, hx0 + hw, hx0 + hw))
    return sorted(slots, key=lambda s: s.l0)


# ------------------------------------------------------------------------------------ doors


def _door_width(rng: np.random.Generator, p_narrow: float) -> float:
    lo, hi = NARROW_DOOR_WIDTH if rng.random() < p_narrow else DOOR_WIDTH
    return round(float(rng.uniform(lo, hi)), 3)


def _overlap(a: Slot, b: Slot, margin: float) -> tuple[float, float] | None:
    """The x interval where slot a (below) meets slot b (above), shrunk by margin at each end."""
    lo = max(a.span(True)[0], b.span(False)[0]) + margin
    hi = min(a.span(True)[1], b.span(False)[1]) - margin
    return (lo, hi) if hi > lo else None


def _vertical_pairs(fp: FloorPlan) -> list[tuple[Slot, Slot, float]]:
    """(slot below, slot above, wall y) of every pair of slots across a band boundary."""
    pairs = []
    for i in range(len(fp.bands) - 1):
        y = fp.bands[i][2]
        below = [s for s in fp.slots if s.band == i]
        above = [s for s in fp.slots if s.band == i + 1]
        for a in below:
            for b in above:
                if _overlap(a, b, 0.0) is not None:
                    pairs.append((a, b, y))
    return pairs


def _add_door(
    fp: FloorPlan, rng: np.random.Generator, lo: float, hi: float, y: float, width: float,
    kind: str,
) -> bool:  # fmt: skip
    """A door in the horizontal wall at y, somewhere in [lo, hi]; False if it does not fit."""
    if hi - lo < width:
        return False
    xc = float(rng.uniform(lo + width / 2, hi - width / 2))
    fp.doors.append(Door(round(xc, 4), y, width, (1.0, 0.0), kind))
    return True


def _open_vertical(fp: FloorPlan, rng: np.random.Generator, p_narrow: float) -> set[int]:
    """Doors and openings across band boundaries; returns the ids of the rooms given a door."""
    margin = 0.5 * fp.wall + _SIDE_MARGIN
    served: set[int] = set()
    open_kinds = {"corridor", "hall"}
    pairs = _vertical_pairs(fp)
    # Rooms with no corridor or hall above or below get a door to a room there instead.
    touching = {
        id(s) for a, b, _ in pairs for s, o in ((a, b), (b, a)) if o.kind in open_kinds
        and _overlap(a, b, margin + 0.5 * DOOR_WIDTH[1]) is not None
    }  # fmt: skip
    for a, b, y in pairs:
        ov = _overlap(a, b, margin)
        if ov is None:
            continue
        kinds = {a.kind, b.kind}
        lo, hi = ov
        if (
            ("passage" in kinds and kinds & {"corridor"})
            or (a.kind == "stub" and a.open_up or b.kind == "stub" and not b.open_up)
            and kinds & {"corridor"}
        ):
            fp.openings.append(((lo, y), (hi, y), fp.wall))
        elif kinds == {"hall", "corridor"}:
            for part in (0, 1):  # two wide openings, one in each half of the overlap
                mid = lo + (hi - lo) * (0.5 * part)
                _add_door(fp, rng, mid, mid + 0.5 * (hi - lo), y,
                          round(float(rng.uniform(1.6, 2.4)), 3), "opening")  # fmt: skip
        elif "room" in kinds and kinds & open_kinds:
            room = a if a.kind == "room" else b
            if _add_door(fp, rng, lo, hi, y, _door_width(rng, p_narrow), "room"):
                served.add(id(room))
        elif kinds == {"room"} and (rng.random() < 0.35 or {id(a), id(b)} - touching - served):
            if _add_door(fp, rng, lo, hi, y, _door_width(rng, p_narrow), "link"):
                served.update((id(a), id(b)))
    return served


def _link_door(fp: FloorPlan, left: Slot, p_narrow: float, rng: np.random.Generator) -> bool:
    """A door in the (possibly slanted) dividing wall on the right of ``left``."""
    _, y0, y1 = fp.bands[left.band]
    p, q = (left.r0, y0), (left.r1, y1)
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    width = _door_width(rng, p_narrow)
    margin = 0.5 * fp.wall + _SIDE_MARGIN + 0.5 * width
    if length < 2 * margin:
        return False
    t = float(rng.uniform(margin, length - margin)) / length
    ux, uy = (q[0] - p[0]) / length, (q[1] - p[1]) / length
    fp.doors.append(
        Door(round(p[0] + t * (q[0] - p[0]), 4), round(p[1] + t * (q[1] - p[1]), 4), width,
             (ux, uy), "link")
    )  # fmt: skip
    return True


def _open_horizontal(
    fp: FloorPlan, rng: np.random.Generator, p_narrow: float, p_link: float, served: set[int]
) -> None:
    """Doors through dividing walls: between rooms now and then, from a hall to its neighbours,
    and for every room still without a door."""
    for band in range(len(fp.bands)):
        row = sorted((s for s in fp.slots if s.band == band), key=lambda s: s.l0)
        for left, right in zip(row, row[1:]):
            kinds = {left.kind, right.kind}
            need = kinds == {"room"} and (id(left) not in served or id(right) not in served)
            if (
                "hall" in kinds
                and "room" in kinds
                or need
                or (kinds == {"room"} and rng.random() < p_link)
            ):
                if _link_door(fp, left, p_narrow, rng):
                    served.update((id(left), id(right)))


# -------------------------------------------------------------------------------- furniture


def _clear_of_doors(fp: FloorPlan, x: float, y: float, r: float) -> bool:
    gap = _FURNITURE_DOOR_GAP + r
    return all(math.hypot(d.x - x, d.y - y) > gap + 0.5 * d.width for d in fp.doors)


def _room_box(fp: FloorPlan, s: Slot) -> tuple[float, float, float, float]:
    """The largest axis-aligned box inside a slot, inside its walls."""
    _, y0, y1 = fp.bands[s.band]
    inset = 0.5 * fp.wall + 0.05
    return (max(s.l0, s.l1) + inset, y0 + inset, min(s.r0, s.r1) - inset, y1 - inset)


def _furnish_room(fp: FloorPlan, s: Slot, rng: np.random.Generator) -> None:
    x0, y0, x1, y1 = _room_box(fp, s)
    for _ in range(int(rng.integers(0, 4))):
        if rng.random() < 0.3:
            r = float(rng.uniform(0.1, 0.3))
            cx, cy = float(rng.uniform(x0 + r, x1 - r)), float(rng.uniform(y0 + r, y1 - r))
            if x1 - x0 > 2 * r and _clear_of_doors(fp, cx, cy, r):
                fp.discs.append((cx, cy, r))
            continue
        a, b = float(rng.uniform(0.6, 1.6)), float(rng.uniform(0.5, 1.0))
        angle = float(rng.uniform(0, math.pi)) if rng.random() < 0.4 else 0.0
        r = 0.5 * math.hypot(a, b)
        if x1 - x0 < 2 * r + 0.1 or y1 - y0 < 2 * r + 0.1:
            continue
        cx, cy = float(rng.uniform(x0 + r, x1 - r)), float(rng.uniform(y0 + r, y1 - r))
        if not _clear_of_doors(fp, cx, cy, r):
            continue
        ca, sa = math.cos(angle), math.sin(angle)
        fp.boxes.append(
            [(cx + ca * u - sa * v, cy + sa * u + ca * v)
             for u, v in ((-a / 2, -b / 2), (a / 2, -b / 2), (a / 2, b / 2), (-a / 2, b / 2))]
        )  # fmt: skip


def _clutter(fp: FloorPlan, s: Slot, rng: np.random.Generator) -> None:
    """Boxes against a corridor's walls (at most 0.35 m deep) or pillars in a hall."""
    x0, y0, x1, y1 = _room_box(fp, s)
    if s.kind == "hall":
        for _ in range(int(rng.integers(2, 7))):
            r = float(rng.uniform(0.15, 0.35))
            cx, cy = float(rng.uniform(x0 + 1.5, x1 - 1.5)), float(rng.uniform(y0 + 1.5, y1 - 1.5))
            if _clear_of_doors(fp, cx, cy, r):
                fp.discs.append((cx, cy, r))
        return
    for _ in range(int(rng.integers(0, 5))):
        w, d = float(rng.uniform(0.4, 1.2)), float(rng.uniform(0.2, 0.35))
        cx = float(rng.uniform(x0 + w, x1 - w))
        low = rng.random() < 0.5
        cy = y0 + d / 2 if low else y1 - d / 2
        if _clear_of_doors(fp, cx, cy, 0.5 * w):
            fp.boxes.append([(cx - w / 2, cy - d / 2), (cx + w / 2, cy - d / 2),
                             (cx + w / 2, cy + d / 2), (cx - w / 2, cy + d / 2)])  # fmt: skip


# ------------------------------------------------------------------------------------ plan


def _walls(fp: FloorPlan) -> None:
    """Outer walls, band boundaries and dividing walls."""
    w, h, t = fp.width, fp.height, fp.outer
    half = 0.5 * t
    for p, q in (
        ((half, half), (w - half, half)),
        ((half, h - half), (w - half, h - half)),
        ((half, half), (half, h - half)),
        ((w - half, half), (w - half, h - half)),
    ):
        fp.walls.append((p, q, t))  # fmt: skip
    for _, _, y1 in fp.bands[:-1]:
        fp.walls.append(((half, y1), (w - half, y1), fp.wall))
    for s in fp.slots:
        _, y0, y1 = fp.bands[s.band]
        if s.r0 < w - t - 0.01:  # not the outer wall
            fp.walls.append(((s.r0, y0), (s.r1, y1), fp.wall))


def _corner_cut(fp: FloorPlan, rng: np.random.Generator) -> None:
    """A slanted outer wall across one corner, shorter than the corner band is deep."""
    corner = int(rng.integers(0, 4))
    depth = fp.bands[0][2] - fp.bands[0][1] if corner < 2 else fp.bands[-1][2] - fp.bands[-1][1]
    a, b = float(rng.uniform(2.0, 5.0)), float(rng.uniform(0.4, 0.8)) * depth
    cx = 0.0 if corner in (0, 2) else fp.width
    cy = 0.0 if corner < 2 else fp.height
    sx, sy = (1.0 if cx == 0.0 else -1.0), (1.0 if cy == 0.0 else -1.0)
    p, q = (cx + sx * a, cy), (cx, cy + sy * b)
    fp.cut = [(cx, cy), p, q]
    fp.walls.append((p, q, fp.outer))


def plan(
    seed: int,
    layout: str = "corridor",
    wall: float = 0.15,
    p_narrow: float = 0.12,
    p_slant: float = 0.25,
    p_link: float = 0.3,
    furniture: bool = True,
    corner_cut: bool | None = None,
    length: float | None = None,
) -> FloorPlan:
    """The floor plan of ``seed``: a building ``length`` m long (default 34-56 m, drawn from the
    seed) whose main corridor runs at least :data:`MIN_CORRIDOR` m."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout = {layout!r} is invalid; accepted: {', '.join(LAYOUTS)}")
    rng = np.random.default_rng(seed)
    width = float(length) if length is not None else float(rng.uniform(34.0, 56.0))
    outer = max(wall, 0.2)
    fp = FloorPlan(width=width, height=0.0, wall=wall, outer=outer)
    y = 0.0
    for kind, hgt in _bands(rng, layout):
        fp.bands.append((kind, y, y + hgt))
        y += hgt
    fp.height = y
    x0, x1 = outer, width - outer
    cw = min(b[2] - b[1] for b in fp.bands if b[0] == "corridor")
    for i, (kind, _, _) in enumerate(fp.bands):
        if kind == "corridor":
            fp.slots.append(Slot("corridor", i, x0, x0, x1, x1))
        elif kind == "hall":
            fp.slots += _hall_slots(rng, i, x0, x1)
        else:
            sides = (
                i > 0 and fp.bands[i - 1][0] == "corridor",
                i + 1 < len(fp.bands) and fp.bands[i + 1][0] == "corridor",
            )
            fp.slots += _strip_slots(rng, i, x0, x1, sides, p_slant, cw)
    served = _open_vertical(fp, rng, p_narrow)
    _open_horizontal(fp, rng, p_narrow, p_link, served)
    _walls(fp)
    if corner_cut if corner_cut is not None else rng.random() < 0.4:
        _corner_cut(fp, rng)
    if furniture:
        for s in fp.slots:
            if s.kind == "room":
                _furnish_room(fp, s, rng)
            elif s.kind in ("corridor", "hall"):
                _clutter(fp, s, rng)
    return fp


def draw(fp: FloorPlan, res: float) -> np.ndarray:
    """The plan as an occupancy raster (True = obstacle, rows bottom-up) of ``res`` m pixels."""
    canvas = Canvas(fp.width, fp.height, res)
    for p, q, t in fp.walls:
        canvas.wall(p, q, t)
    cut = max(fp.wall, 1.5 * res) + 2 * res
    for d in fp.doors:
        ux, uy = d.direction
        hw = 0.5 * d.width
        canvas.box((d.x - ux * hw, d.y - uy * hw), (d.x + ux * hw, d.y + uy * hw), cut, False)
    for p, q, t in fp.openings:
        canvas.box(p, q, max(t, 1.5 * res) + 2 * res, False)
    for poly in fp.boxes:
        canvas.polygon(poly)
    for cx, cy, r in fp.discs:
        canvas.disc((cx, cy), r)
    if fp.cut is not None:
        canvas.polygon(fp.cut)
    # The outer wall frames the raster whatever the rounding of its size.
    occ = canvas.occ
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    return occ


def generate(seed: int, res: float = 0.05, **params: Any) -> tuple[np.ndarray, FloorPlan]:
    """(occupancy raster, plan) of ``plan(seed, **params)`` at ``res`` m/pixel."""
    fp = plan(seed, **params)
    return draw(fp, res), fp
