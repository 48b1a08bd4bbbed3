"""Builds a corpus world from its entry (generator, seed, parameters)."""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from ..world import World, WorldError
from . import damage, floorplan, sources, transforms

__all__ = ["GENERATORS", "build_raster", "build_world", "describe"]

GENERATORS: tuple[str, ...] = ("floorplan", "shared", "map-log")


def build_raster(entry: dict[str, Any]) -> transforms.Raster:
    """(occupancy, res_x, res_y) of a corpus entry, rows bottom-up, True = obstacle."""
    gen, seed, p = entry["generator"], int(entry["seed"]), entry["parameters"]
    if gen == "floorplan":
        res = float(p["res"])
        occ, _ = floorplan.generate(seed, res=res, **p["plan"])
        raster: transforms.Raster = (occ, res, res)
    elif gen == "shared":
        raster = sources.shared_raster(p["source"])
    elif gen == "map-log":
        raster = sources.log_map_raster(float(p["cell_size"]))
    else:
        raise WorldError(
            f"generator {gen!r} of corpus world {entry.get('name')!r} is not known; accepted: "
            + ", ".join(GENERATORS)
        )
    raster = transforms.apply(raster, p.get("transforms", []))
    if p.get("damage"):
        occ, rx, ry = raster
        raster = (damage.apply(occ, min(rx, ry), seed, p["damage"]), rx, ry)
    occ, rx, ry = raster
    return np.ascontiguousarray(occ, dtype=bool), rx, ry


def build_world(entry: dict[str, Any]) -> World:
    occ, rx, ry = build_raster(entry)
    return World.from_array(occ, res_x=rx, res_y=ry, name=str(entry["name"]))


def digest(occ: np.ndarray) -> str:
    """SHA-1 of the raster's shape and bits: equal digests, identical rasters."""
    h = hashlib.sha1(np.asarray(occ.shape, dtype=np.int64).tobytes())
    h.update(np.packbits(np.asarray(occ, dtype=bool)).tobytes())
    return h.hexdigest()


def describe(entry: dict[str, Any]) -> dict[str, Any]:
    """The entry with its raster's facts: pixels, pixel size, size in metres, free share, digest."""
    occ, rx, ry = build_raster(entry)
    h, w = occ.shape
    return {
        **entry,
        "shape": [h, w],
        "resolution": [round(rx, 6), round(ry, 6)],
        "size_m": [round(w * rx, 3), round(h * ry, 3)],
        "free_share": round(float(1.0 - occ.mean()), 4),
        "digest": digest(occ),
    }
