"""A corpus of worlds nobody tunes the explorer to one by one (DESIGN §7, issue 15).

Worlds are written by project code from seeds: procedural floor plans (:mod:`.floorplan`), the
same with SLAM-like damage (:mod:`.damage`), the shared worlds scaled, turned and mirrored
(:mod:`.transforms`) and maps built by ``map-log`` from the real log (:mod:`.sources`). The list
(:mod:`.catalogue`) is kept as data in ``v1.json`` with each raster's size and digest.

>>> from hybridmap import corpus
>>> world = corpus.load("floorplan-07")          # a hybridmap.World
>>> corpus.names(family="damaged")[:2]
['damaged-00', 'damaged-01']

``hybridmap explore corpus:floorplan-07`` loads the same world (:meth:`hybridmap.World.load`).
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

from ..world import World, WorldError
from .build import build_world

__all__ = ["FAMILIES", "entries", "entry", "load", "load_spec", "names"]

FAMILIES: tuple[str, ...] = ("floorplan", "damaged", "shared", "maplog")
LIST_FILE = "v1.json"


@cache
def _listed() -> tuple[dict[str, Any], ...]:
    text = resources.files(__name__).joinpath(LIST_FILE).read_text()
    return tuple(json.loads(text)["worlds"])


def entries(family: str | None = None) -> list[dict[str, Any]]:
    """The corpus's entries as kept in ``v1.json`` (optionally one family's)."""
    if family is not None and family not in FAMILIES:
        raise WorldError(f"family {family!r} does not exist; accepted: {', '.join(FAMILIES)}")
    return [dict(e) for e in _listed() if family is None or e["family"] == family]


def names(family: str | None = None) -> list[str]:
    return [e["name"] for e in entries(family)]


def entry(name: str) -> dict[str, Any]:
    for e in _listed():
        if e["name"] == name:
            return dict(e)
    raise WorldError(
        f"corpus world {name!r} does not exist; accepted: one of the {len(_listed())} names of "
        f"hybridmap.corpus.names(), e.g. {_listed()[0]['name']}"
    )


def load_spec(name: str, size: Any = None, resolution: Any = None) -> World:
    """:func:`load` for ``World.load("corpus:NAME")``: refuses an image's size/resolution."""
    if size is not None or resolution is not None:
        raise WorldError(
            f"size/resolution were given for corpus world {name!r}; accepted: them only with an "
            "image world (a corpus world sets its own size)"
        )
    return load(name)


@cache
def load(name: str) -> World:
    """The corpus world ``name`` (built on first use, then cached; worlds are immutable)."""
    return build_world(entry(name))
