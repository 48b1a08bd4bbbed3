"""The corpus's list of worlds, version 1: what :func:`entries` returns is written to
``v1.json`` beside this module (``python -m hybridmap.corpus write``) and kept as data.

Four families, 63 worlds:

* ``floorplan`` (24): procedural plans, the three layouts in turn, 0.05 m pixels, walls 0.1-0.2 m;
* ``damaged`` (18): other plans with SLAM-like damage (speckle, gaps narrower than the robot,
  unknown islands), thin (one pixel) or thick (0.3-0.45 m) walls, pixels of 0.025-0.1 m;
* ``shared`` (15): the five shared worlds, three variants each, scaled 0.7-1.5x, turned by
  quarter turns or an arbitrary angle, some mirrored;
* ``maplog`` (6): the map ``map-log`` builds from the real ACES log, thresholded, as built and in
  five variants (turned, mirrored, scaled, damaged).
"""

from __future__ import annotations

from typing import Any

from .floorplan import LAYOUTS

__all__ = ["VERSION", "entries"]

VERSION = 1

_PIXELS = (0.025, 0.05, 0.075, 0.1)
# Per shared world: three transform chains.
_SHARED_VARIANTS: dict[str, tuple[list[list[Any]], ...]] = {
    "autolab": ([["scale", 0.8], ["rot90", 1]], [["scale", 1.3], ["mirror"]],
                [["scale", 1.0], ["rotate", 30.0]]),
    "cave": ([["scale", 0.7], ["rot90", 2]], [["scale", 1.5], ["mirror"], ["rot90", 1]],
             [["scale", 1.1], ["rotate", 17.0]]),
    "mbicp": ([["scale", 1.2], ["rot90", 3]], [["scale", 0.9], ["mirror"]],
              [["scale", 1.0], ["rotate", 45.0]]),
    "building_31": ([["scale", 0.8], ["rot90", 1], ["mirror"]], [["scale", 1.25]],
                    [["scale", 0.9], ["rotate", 200.0]]),
    "tb3_sandbox": ([["scale", 1.5], ["rot90", 1]], [["scale", 1.2], ["mirror"], ["rot90", 2]],
                    [["scale", 1.4], ["rotate", 33.0]]),
}  # fmt: skip
_MAPLOG_VARIANTS: tuple[tuple[list[list[Any]], dict[str, Any] | None], ...] = (
    ([], None),
    ([["rot90", 1]], None),
    ([["mirror"]], None),
    ([["scale", 1.3]], None),
    ([["rotate", 25.0]], None),
    ([], {"gaps": [40, 0.15, 0.4], "speckle": [0.2, 0.05]}),
)


def _floorplans() -> list[dict[str, Any]]:
    out = []
    for i in range(24):
        plan = {"layout": LAYOUTS[i % 3], "wall": (0.1, 0.15, 0.2)[(i // 3) % 3]}
        out.append(_entry(f"floorplan-{i:02d}", "floorplan", "floorplan", 1000 + i,
                          {"res": 0.05, "plan": plan}))  # fmt: skip
    return out


def _damaged() -> list[dict[str, Any]]:
    out = []
    for i in range(18):
        res = _PIXELS[i % 4]
        thick = i % 2 == 1
        wall = (0.3, 0.35, 0.45)[(i // 2) % 3] if thick else res  # thin: one pixel
        damage: dict[str, Any] = {}
        kind = (i // 4) % 3
        if kind in (0, 2):
            damage["speckle"] = [(0.05, 0.15, 0.3)[i % 3], (0.03, 0.08)[i % 2]]
        if kind in (1, 2) or i % 5 == 0:
            damage["gaps"] = [(25, 50, 80)[i % 3], 0.1, 0.45]
        if kind in (0, 1) or i % 4 == 3:
            damage["islands"] = [(4, 8, 12)[i % 3], 0.3, 1.5]
        plan = {"layout": LAYOUTS[i % 3], "wall": wall}
        out.append(_entry(f"damaged-{i:02d}", "damaged", "floorplan", 2000 + i,
                          {"res": res, "plan": plan, "damage": damage}))  # fmt: skip
    return out


def _shared() -> list[dict[str, Any]]:
    out = []
    for source, variants in _SHARED_VARIANTS.items():
        for k, steps in enumerate(variants):
            out.append(_entry(f"shared-{source}-{k}", "shared", "shared", 0,
                              {"source": source, "transforms": steps}))  # fmt: skip
    return out


def _maplog() -> list[dict[str, Any]]:
    out = []
    for k, (steps, damage) in enumerate(_MAPLOG_VARIANTS):
        params: dict[str, Any] = {"cell_size": 0.07, "transforms": steps}
        if damage is not None:
            params["damage"] = damage
        out.append(_entry(f"maplog-{k:02d}", "maplog", "map-log", 3000 + k, params))
    return out


def _entry(
    name: str, family: str, generator: str, seed: int, parameters: dict[str, Any]
) -> dict[str, Any]:
    return {
        "name": name,
        "family": family,
        "generator": generator,
        "seed": seed,
        "parameters": parameters,
    }


def entries() -> list[dict[str, Any]]:
    """Every world of the corpus: name, family, generator, seed and parameters (no raster facts:
    those are added when the list is written)."""
    return _floorplans() + _damaged() + _shared() + _maplog()
