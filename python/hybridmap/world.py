"""Worlds to explore: binary rasters with a solid border, loaded as Stage and map_server do.

A :class:`World` wraps the C++ :class:`hybridmap._core.WorldRaster` that the laser simulator and
the robot run on. Three sources:

* an image (``.png``/``.pgm``), read as Stage reads a bitmap: dark pixels (< 128 after conversion
  to 8-bit grey) are obstacles, the image is stretched to ``size=(W, H)`` metres (or scaled by
  ``resolution`` m/pixel), its bottom-left corner is the world origin and y points up;
* a ROS map_server ``.yaml`` (resolution, origin, negate, thresholds; unknown pixels are solid);
* a built-in world drawn by our own code: ``office`` (rooms, doors and hallways like Stage's
  autolab) and ``caves`` (an open area with irregular rocks), both 25 x 20 m at 0.05 m/pixel.

Everything outside the raster is occupied. Occupancy arrays have row 0 at the bottom (lowest y),
columns along x, as every grid of the core.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator, Sequence
from functools import cache
from pathlib import Path
from typing import Any, Union

import numpy as np

from hybridmap import _core, limits

__all__ = ["BUILTIN_WORLDS", "World", "WorldError"]

PathLike = Union[str, "os.PathLike[str]"]

#: Names accepted by :meth:`World.builtin`.
BUILTIN_WORLDS: tuple[str, ...] = ("office", "caves")
#: ``corpus:NAME`` names a world of :mod:`hybridmap.corpus` in :meth:`World.load`.
CORPUS_PREFIX = "corpus:"
IMAGE_SUFFIXES: tuple[str, ...] = (".png", ".pgm")
YAML_SUFFIXES: tuple[str, ...] = (".yaml", ".yml")
#: Smallest image accepted on either side, pixels.
MIN_IMAGE_SIDE = 8
#: Grey level below which an image pixel is an obstacle (Stage: "dark pixels").
DARK_THRESHOLD = 128
#: Robot radius used when none is given (Pioneer 2DX as a disc, DESIGN §2).
DEFAULT_RADIUS = 0.25

_ACCEPTED_WORLDS = (
    f"a built-in name ({', '.join(BUILTIN_WORLDS)}), a .png/.pgm image, a map_server .yaml or "
    "corpus:NAME"
)
_BUILTIN_RES = 0.05
_BUILTIN_SIZE = (25.0, 20.0)


class WorldError(ValueError):
    """A world could not be built from the given input; the message names the value and what is
    accepted."""


class World:
    """A world: a name and a :class:`hybridmap._core.WorldRaster` with a solid border.

    Build one with :meth:`load`, :meth:`from_image`, :meth:`from_yaml`, :meth:`builtin` or
    :meth:`from_array`. Immutable.
    """

    __slots__ = ("_name", "_raster", "_source")

    def __init__(self, name: str, raster: _core.WorldRaster, source: str = "") -> None:
        if not isinstance(raster, _core.WorldRaster):
            raise WorldError(
                f"raster = {raster!r} is invalid; accepted: a hybridmap._core.WorldRaster"
            )
        if raster.occupied_count == raster.width * raster.height:
            raise WorldError(
                f"world {name!r} has no free space (every pixel is an obstacle); accepted: a map "
                "with at least one free pixel"
            )
        self._name = str(name)
        self._raster = raster
        self._source = str(source)

    # ----------------------------------------------------------------------------- construction

    @classmethod
    def from_array(
        cls,
        occupancy: Any,
        resolution: float | None = None,
        *,
        res_x: float | None = None,
        res_y: float | None = None,
        origin: Sequence[float] = (0.0, 0.0),
        name: str = "array",
    ) -> World:
        """A world from a 2-D array, rows bottom-up (row 0 = lowest y), nonzero/True = obstacle.

        Give either ``resolution`` (square pixels, metres) or both ``res_x`` and ``res_y``.
        """
        arr = np.asarray(occupancy)
        if arr.ndim != 2 or arr.size == 0:
            raise WorldError(
                f"occupancy of shape {arr.shape} is invalid; accepted: a non-empty 2-D array"
            )
        if arr.dtype.kind not in "biuf":
            raise WorldError(
                f"occupancy of dtype {arr.dtype} is invalid; accepted: a boolean or numeric array"
            )
        _check_raster_memory(arr.shape[1], arr.shape[0], "occupancy")
        if resolution is not None:
            if res_x is not None or res_y is not None:
                raise WorldError(
                    "resolution and res_x/res_y were both given; accepted: one of resolution or "
                    "(res_x, res_y)"
                )
            res_x = res_y = _positive_number("resolution", resolution)
        elif res_x is None or res_y is None:
            raise WorldError(
                "no pixel size was given; accepted: resolution=R or res_x=RX, res_y=RY (metres)"
            )
        rx = _positive_number("res_x", res_x)
        ry = _positive_number("res_y", res_y)
        x0, y0 = _finite_pair("origin", origin)
        occ = np.ascontiguousarray(arr != 0)
        return cls(name, _core.WorldRaster(occ, rx, ry, x0, y0), source="array")

    @classmethod
    def from_image(
        cls,
        path: PathLike,
        size: Sequence[float] | None = None,
        resolution: float | None = None,
    ) -> World:
        """A world from a ``.png``/``.pgm`` bitmap, read as Stage does.

        Dark pixels (grey < 128) are obstacles. Exactly one of ``size=(W, H)`` in metres (the
        bitmap is stretched to it, pixels may become anisotropic) or ``resolution`` in m/pixel.
        The image's bottom-left corner is the world origin, y up: the world spans [0, W] x [0, H].
        """
        p = _existing_file(path, "world image")
        if p.suffix.lower() not in IMAGE_SUFFIXES:
            raise WorldError(
                f"world image '{p}' has suffix {p.suffix!r}; accepted: " + ", ".join(IMAGE_SUFFIXES)
            )
        if (size is None) == (resolution is None):
            given = "both" if size is not None else "neither"
            raise WorldError(
                f"{given} of size and resolution were given for image '{p}'; accepted: exactly "
                "one, size=(W, H) in metres or resolution in m/pixel"
            )
        grey = _read_grey(p)
        h_px, w_px = grey.shape
        if size is not None:
            width_m, height_m = _size_pair(size)
            rx, ry = width_m / w_px, height_m / h_px
        else:
            rx = ry = _positive_number("resolution", resolution)
        occ = np.ascontiguousarray(grey[::-1] < DARK_THRESHOLD)  # one pass, one array
        del grey
        _require_free(occ, f"image '{p}'")
        return cls(p.stem, _core.WorldRaster(occ, rx, ry, 0.0, 0.0), source=str(p))

    @classmethod
    def from_yaml(cls, path: PathLike) -> World:
        """A world from a ROS map_server ``.yaml`` (image, resolution, origin, negate,
        occupied_thresh, free_thresh; optional mode trinary/scale).

        A pixel of value v has occupancy p = (255 - v) / 255 (v / 255 with negate); it is free if
        p < free_thresh, occupied if p > occupied_thresh, else unknown. Unknown is solid. The
        image path is relative to the yaml; origin [x, y, yaw] places the bottom-left pixel (yaw
        must be 0).
        """
        p = _existing_file(path, "map yaml")
        meta = _read_map_yaml(p)
        res = _positive_number(f"resolution in '{p}'", meta["resolution"])
        origin = meta["origin"]
        if not isinstance(origin, (list, tuple)) or len(origin) != 3:
            raise WorldError(
                f"origin = {origin!r} in '{p}' is invalid; accepted: a list [x, y, yaw] of 3 "
                "numbers"
            )
        x0, y0 = _finite_pair(f"origin in '{p}'", origin[:2])
        yaw = _finite_number(f"origin yaw in '{p}'", origin[2])
        if yaw != 0.0:
            raise WorldError(
                f"origin yaw = {origin[2]!r} in '{p}' is not supported; accepted: 0 (unrotated "
                "maps)"
            )
        negate = meta["negate"]
        if isinstance(negate, bool):
            negate = int(negate)
        if negate not in (0, 1):
            raise WorldError(f"negate = {negate!r} in '{p}' is invalid; accepted: 0 or 1")
        occ_t = _finite_number(f"occupied_thresh in '{p}'", meta["occupied_thresh"])
        free_t = _finite_number(f"free_thresh in '{p}'", meta["free_thresh"])
        if not (0.0 <= free_t <= 1.0 and 0.0 <= occ_t <= 1.0 and free_t < occ_t):
            raise WorldError(
                f"free_thresh = {meta['free_thresh']!r}, "
                f"occupied_thresh = {meta['occupied_thresh']!r} in '{p}' are invalid; "
                "accepted: 0 <= free_thresh < occupied_thresh <= 1"
            )
        mode = meta.get("mode", "trinary")
        if mode not in ("trinary", "scale"):
            raise WorldError(
                f"mode = {mode!r} in '{p}' is not supported; accepted: trinary or scale"
            )
        image = meta["image"]
        if not isinstance(image, str) or not image:
            raise WorldError(
                f"image = {image!r} in '{p}' is invalid; accepted: a path to the map image"
            )
        image_path = Path(image)
        if not image_path.is_absolute():
            image_path = p.parent / image_path
        if not image_path.is_file():
            raise WorldError(
                f"image '{image}' named in '{p}' does not exist (looked for '{image_path}'); "
                "accepted: an image path relative to the yaml or absolute"
            )
        values = _read_map_values(image_path)
        occupancy = (values / 255.0) if negate else ((255.0 - values) / 255.0)
        # Free pixels are below free_thresh; occupied and unknown ones are both solid here.
        occ = np.ascontiguousarray(~(occupancy < free_t)[::-1])
        _require_free(occ, f"map '{p}'")
        return cls(p.stem, _core.WorldRaster(occ, res, res, x0, y0), source=str(p))

    @classmethod
    def builtin(cls, name: str) -> World:
        """A built-in world: ``office`` or ``caves``, 25 x 20 m at 0.05 m/pixel, origin (0, 0)."""
        if not isinstance(name, str) or name not in BUILTIN_WORLDS:
            raise WorldError(
                f"built-in world {name!r} does not exist; accepted: " + ", ".join(BUILTIN_WORLDS)
            )
        occ = _builtin_occupancy(name)
        raster = _core.WorldRaster(occ, _BUILTIN_RES, _BUILTIN_RES, 0.0, 0.0)
        return cls(name, raster, source=f"builtin:{name}")

    @classmethod
    def load(
        cls,
        spec: PathLike | World | None = None,
        size: Sequence[float] | None = None,
        resolution: float | None = None,
    ) -> World:
        """A world from what a user typed: a built-in name, a ``.yaml`` map, an image path or
        ``corpus:NAME`` (a world of :mod:`hybridmap.corpus`).

        ``None`` gives the built-in office (the CLI default). ``size``/``resolution`` apply to
        images only.
        """
        if isinstance(spec, World):
            return spec
        if spec is None:
            spec = "office"
        if not isinstance(spec, (str, os.PathLike)):
            raise WorldError(f"world {spec!r} is invalid; accepted: {_ACCEPTED_WORLDS}")
        text = os.fspath(spec)
        if isinstance(spec, str) and text.startswith(CORPUS_PREFIX):
            from . import corpus  # local: the corpus imports this module

            return corpus.load_spec(text[len(CORPUS_PREFIX) :], size, resolution)
        if text in BUILTIN_WORLDS and (isinstance(spec, str) or not Path(text).exists()):
            if size is not None or resolution is not None:
                raise WorldError(
                    f"size/resolution were given for built-in world {text!r}; accepted: them only "
                    "with an image world (built-in worlds are 25 x 20 m)"
                )
            return cls.builtin(text)
        suffix = Path(text).suffix.lower()
        if suffix in YAML_SUFFIXES:
            if size is not None or resolution is not None:
                raise WorldError(
                    f"size/resolution were given for map yaml '{text}'; accepted: them only with "
                    "an image world (a yaml sets its own resolution and origin)"
                )
            return cls.from_yaml(text)
        if suffix in IMAGE_SUFFIXES:
            return cls.from_image(text, size=size, resolution=resolution)
        if suffix == "" and not Path(text).exists():
            raise WorldError(
                f"built-in world {text!r} does not exist; accepted: "
                + ", ".join(BUILTIN_WORLDS)
                + ", or a .png/.pgm image or .yaml map path"
            )
        raise WorldError(f"world '{text}' is not understood; accepted: {_ACCEPTED_WORLDS}")

    # -------------------------------------------------------------------------------- properties

    @property
    def name(self) -> str:
        return self._name

    @property
    def source(self) -> str:
        """Where the world came from: a file path, ``builtin:<name>`` or ``array``."""
        return self._source

    @property
    def raster(self) -> _core.WorldRaster:
        """The C++ raster the laser and the robot use."""
        return self._raster

    @property
    def occupancy(self) -> np.ndarray:
        """Read-only boolean view (True = obstacle), shape (height, width), row 0 = lowest y."""
        return self._raster.occupancy.view(np.bool_)

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) in pixels."""
        return (self._raster.height, self._raster.width)

    @property
    def res_x(self) -> float:
        return self._raster.res_x

    @property
    def res_y(self) -> float:
        return self._raster.res_y

    @property
    def width_m(self) -> float:
        return self._raster.width_m

    @property
    def height_m(self) -> float:
        return self._raster.height_m

    @property
    def origin(self) -> tuple[float, float]:
        """World coordinates (x0, y0) of the bottom-left corner of pixel (0, 0)."""
        x0, y0 = self._raster.origin
        return (x0, y0)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the raster in metres."""
        x0, y0 = self.origin
        return (x0, y0, x0 + self.width_m, y0 + self.height_m)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max), as matplotlib's ``imshow(origin='lower', extent=...)``."""
        x0, y0, x1, y1 = self.bounds
        return (x0, x1, y0, y1)

    # ---------------------------------------------------------------------------------- queries

    def is_free(self, x: float, y: float) -> bool:
        """True if the world point lies in a free pixel inside the raster."""
        return not self._raster.occupied_at(float(x), float(y))

    def clearance(self) -> np.ndarray:
        """Metres from each pixel centre to the nearest obstacle pixel centre (border included).

        Float64, cached on first call: 8 bytes a pixel, 590 MB for a kilometre world at 0.1 m.
        The start and reachability queries do not need it (they stream the distances)."""
        return self._raster.clearance()

    def default_start(self, radius: float = DEFAULT_RADIUS) -> tuple[float, float, float]:
        """(x, y, 0.0) at the free pixel of greatest clearance within the largest region a robot
        of ``radius`` can move in.

        A Stage bitmap often has free space outside the building too (autolab's corners); the
        largest connected region is the environment, so the start is chosen there. Computed in
        C++ from the streamed clearance (no whole-world array of doubles)."""
        r = _finite_number("radius", radius)
        if r < 0:
            raise WorldError(f"radius = {radius!r} is invalid; accepted: a finite number >= 0")
        x, y = self._raster.default_start(r)
        return (x, y, 0.0)

    def reachable_mask(
        self, start_xy: Sequence[float] | None = None, radius: float = DEFAULT_RADIUS
    ) -> np.ndarray:
        """Boolean mask of the pixels a disc of ``radius`` can reach from ``start_xy`` (default:
        :meth:`default_start`): 8-connected over the pixels where the disc fits, by the exact
        footprint test of the simulator's collisions, at the pixel's centre or a point a third
        of a pixel from it (``raster.disc_fits``): only through gaps at least 2 ``radius`` wide.
        ``raster.reachable_mask`` is the looser flood over clearance measured between pixel
        centres, the explorer's convention on map cells."""
        x, y, r = self._check_start(start_xy, radius)
        return self._raster.disc_reachable_mask(x, y, r).view(np.bool_)

    def reachable_free(
        self, start_xy: Sequence[float] | None = None, radius: float = DEFAULT_RADIUS
    ) -> np.ndarray:
        """Boolean mask of the free space a disc robot of ``radius`` starting at ``start_xy``
        (default: :meth:`default_start`) can sweep with its footprint: the denominator of coverage.
        """
        x, y, r = self._check_start(start_xy, radius)
        return self._raster.reachable_free(x, y, r).view(np.bool_)

    def _check_start(
        self, start_xy: Sequence[float] | None, radius: float
    ) -> tuple[float, float, float]:
        if start_xy is None:
            x, y, _ = self.default_start()
        else:
            bad = WorldError(f"start = {start_xy!r} is invalid; accepted: (x, y) in metres")
            if isinstance(start_xy, (str, bytes)):
                raise bad
            try:
                seq = list(start_xy)
            except TypeError:
                raise bad from None
            if len(seq) not in (2, 3):  # a pose (x, y, theta) is fine too
                raise bad
            try:
                x, y = _finite_pair("start", seq[:2])
            except WorldError:
                raise bad from None
        r = _finite_number("radius", radius)
        if r < 0:
            raise WorldError(f"radius = {radius!r} is invalid; accepted: a finite number >= 0")
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x < x1 and y0 <= y < y1):
            raise WorldError(
                f"start ({x}, {y}) is outside world {self._name!r}; accepted: a point in "
                f"[{x0}, {x1}) x [{y0}, {y1})"
            )
        return x, y, r

    def __repr__(self) -> str:
        return (
            f"World({self._name!r}, {self.width_m:g} x {self.height_m:g} m, "
            f"{self._raster.width} x {self._raster.height} px, origin {self.origin})"
        )


# ------------------------------------------------------------------------------ input checking


def _finite_number(name: str, value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise WorldError(f"{name} = {value!r} is invalid; accepted: a finite number")
    v = float(value)
    if not math.isfinite(v):
        raise WorldError(f"{name} = {value!r} is invalid; accepted: a finite number")
    return v


def _positive_number(name: str, value: Any) -> float:
    try:
        v = _finite_number(name, value)
    except WorldError:
        v = -1.0
    if v <= 0:
        raise WorldError(f"{name} = {value!r} is invalid; accepted: a finite number > 0")
    return v


def _finite_pair(name: str, value: Any) -> tuple[float, float]:
    try:
        seq = list(value)
    except TypeError:
        seq = []
    if len(seq) != 2:
        raise WorldError(f"{name} = {value!r} is invalid; accepted: two finite numbers")
    try:
        return (_finite_number(name, seq[0]), _finite_number(name, seq[1]))
    except WorldError:
        raise WorldError(f"{name} = {value!r} is invalid; accepted: two finite numbers") from None


def _size_pair(size: Any) -> tuple[float, float]:
    try:
        seq = list(size)
    except TypeError:
        seq = []
    ok = len(seq) == 2
    if ok:
        try:
            w, h = _positive_number("size", seq[0]), _positive_number("size", seq[1])
        except WorldError:
            ok = False
    if not ok:
        raise WorldError(
            f"size = {size!r} is invalid; accepted: (W, H), two finite numbers > 0 in metres"
        )
    return w, h


def _read_map_yaml(p: Path) -> dict[str, Any]:
    """The mapping of a map_server yaml, with every required key present (WorldError else)."""
    import yaml  # local: only map files need PyYAML

    try:
        meta = yaml.safe_load(p.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise WorldError(
            f"map yaml '{p}' is not valid YAML ({exc}); accepted: a map_server yaml"
        ) from exc
    if not isinstance(meta, dict):
        raise WorldError(
            f"map yaml '{p}' holds {type(meta).__name__}, not a mapping; accepted: a "
            "map_server yaml with keys image, resolution, origin, negate, occupied_thresh, "
            "free_thresh"
        )
    required = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
    missing = [k for k in required if k not in meta]
    if missing:
        raise WorldError(
            f"map yaml '{p}' lacks key(s) {', '.join(missing)}; accepted: a map_server yaml "
            f"with keys {', '.join(required)}"
        )
    return meta


def _existing_file(path: Any, what: str) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise WorldError(f"{what} path = {path!r} is invalid; accepted: a file path")
    p = Path(os.fspath(path))
    if not p.exists():
        raise WorldError(f"{what} '{p}' does not exist; accepted: an existing file")
    if not p.is_file():
        raise WorldError(f"{what} '{p}' is not a file; accepted: an existing file")
    return p


def _open_image(path: Path) -> Any:
    from PIL import Image, UnidentifiedImageError

    im = None
    try:
        im = Image.open(path)
        _check_raster_memory(im.size[0], im.size[1], f"image '{path}'")  # before decoding it
        im.load()
    except WorldError:
        if im is not None:
            im.close()
        raise
    except (
        UnidentifiedImageError,
        OSError,
        ValueError,
        SyntaxError,
        Image.DecompressionBombError,
    ) as exc:
        if im is not None:
            im.close()  # a header that opened but data that did not load: release the file
        raise WorldError(
            f"'{path}' is not a readable image ({exc}); accepted: a PNG or PGM image"
        ) from exc
    w, h = im.size
    if w < MIN_IMAGE_SIDE or h < MIN_IMAGE_SIDE:
        im.close()
        raise WorldError(
            f"image '{path}' is {w} x {h} pixels; accepted: at least {MIN_IMAGE_SIDE} x "
            f"{MIN_IMAGE_SIDE} pixels"
        )
    return im


def _check_raster_memory(width_px: int, height_px: int, what: str) -> None:
    """Refuses a raster of more pixels than the free memory holds (limits.raster_bytes)."""
    free = limits.available_memory()
    need = limits.raster_bytes(width_px, height_px)
    if need > free:
        raise WorldError(
            f"{what} is {width_px} x {height_px} pixels and needs about "
            f"{limits.format_bytes(need)}; accepted: at most {limits.max_raster_pixels(free):.3g} "
            f"pixels with the {limits.format_bytes(free)} of memory available"
        )


def _grey_of(im: Any) -> np.ndarray:
    """8-bit grey levels of any Pillow image (16-bit grey scaled down)."""
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        wide = np.asarray(im, dtype=np.float64)
        return np.clip(wide / 257.0, 0, 255).astype(np.uint8)
    return np.asarray(im.convert("L"), dtype=np.uint8)


def _read_grey(path: Path) -> np.ndarray:
    im = _open_image(path)
    try:
        return _grey_of(im)
    finally:
        im.close()


def _read_map_values(path: Path) -> np.ndarray:
    """Pixel values as map_server reads them: the mean of the colour channels, float64."""
    im = _open_image(path)
    try:
        if im.mode in ("RGB", "RGBA", "RGBX", "RGBa", "P", "PA", "CMYK", "YCbCr", "LAB", "HSV"):
            grey: np.ndarray = np.asarray(im.convert("RGB"), dtype=np.float64).mean(axis=2)
            return grey
        return _grey_of(im).astype(np.float64)
    finally:
        im.close()


def _require_free(occ: np.ndarray, what: str) -> None:
    if bool(occ.all()):
        raise WorldError(
            f"{what} has no free space (every pixel is an obstacle); accepted: a map with free "
            "(light) pixels"
        )


# -------------------------------------------------------------------------------- built-ins


@cache
def _builtin_cached(name: str) -> np.ndarray:
    occ = _draw_office() if name == "office" else _draw_caves()
    occ.setflags(write=False)
    return occ


def _builtin_occupancy(name: str) -> np.ndarray:
    return _builtin_cached(name)


def _canvas() -> np.ndarray:
    w, h = _BUILTIN_SIZE
    return np.zeros((round(h / _BUILTIN_RES), round(w / _BUILTIN_RES)), dtype=bool)


def _fill(occ: np.ndarray, x0: float, x1: float, y0: float, y1: float, value: bool) -> None:
    """Sets the pixels of the world rectangle [x0, x1] x [y0, y1] (rows bottom-up)."""
    c0, c1 = round(x0 / _BUILTIN_RES), round(x1 / _BUILTIN_RES)
    r0, r1 = round(y0 / _BUILTIN_RES), round(y1 / _BUILTIN_RES)
    occ[max(r0, 0) : r1, max(c0, 0) : c1] = value


# Office: an autolab-like floor plan, in metres (x0, x1, y0, y1). A 2 m hallway runs across the
# middle (y 8.5-10.5) and a 2 m hallway up the middle (x 11.5-13.5); the four quadrants hold 12
# rooms, each with a door to a hallway and several with doors to a neighbour, so the graph has
# loops. Outer walls are 0.15 m thick, inner walls 0.1 m, doors 1.0-1.1 m wide.
_OFFICE_WALLS: tuple[tuple[float, float, float, float], ...] = (
    # outer walls
    (0.0, 25.0, 0.0, 0.15),
    (0.0, 25.0, 19.85, 20.0),
    (0.0, 0.15, 0.0, 20.0),
    (24.85, 25.0, 0.0, 20.0),
    # hallway walls
    (0.0, 11.5, 8.4, 8.5),
    (13.5, 25.0, 8.4, 8.5),
    (0.0, 11.5, 10.5, 10.6),
    (13.5, 25.0, 10.5, 10.6),
    (11.4, 11.5, 0.0, 8.5),
    (11.4, 11.5, 10.5, 20.0),
    (13.5, 13.6, 0.0, 8.5),
    (13.5, 13.6, 10.5, 20.0),
    # bottom-left: two rooms on the left, one large on the right
    (5.55, 5.65, 0.0, 8.5),
    (0.0, 5.6, 4.15, 4.25),
    # bottom-right: three rooms
    (17.35, 17.45, 0.0, 8.5),
    (21.15, 21.25, 0.0, 8.5),
    # top-left: a tall room on the left, two on the right
    (5.95, 6.05, 10.5, 20.0),
    (6.0, 11.5, 15.45, 15.55),
    # top-right: two rooms along the hallway, a wide lab above them
    (13.5, 25.0, 15.15, 15.25),
    (18.95, 19.05, 10.5, 15.2),
    # furniture: a table in the tall room, two pillars in the lab
    (2.0, 3.5, 14.0, 15.0),
    (17.75, 18.25, 17.25, 17.75),
    (21.25, 21.75, 17.25, 17.75),
)
_OFFICE_DOORS: tuple[tuple[float, float, float, float], ...] = (
    (2.0, 3.0, 8.4, 8.5),  # bottom-left upper room -> hallway
    (3.5, 4.5, 4.15, 4.25),  # bottom-left lower room <-> upper room
    (5.55, 5.65, 1.5, 2.5),  # bottom-left lower room <-> large room
    (8.0, 9.1, 8.4, 8.5),  # bottom-left large room -> hallway
    (11.4, 11.5, 3.0, 4.0),  # bottom-left large room -> vertical hallway
    (13.5, 13.6, 5.5, 6.5),  # bottom-right first room -> vertical hallway
    (15.0, 16.0, 8.4, 8.5),  # bottom-right first room -> hallway
    (18.8, 19.9, 8.4, 8.5),  # bottom-right second room -> hallway
    (22.5, 23.5, 8.4, 8.5),  # bottom-right third room -> hallway
    (21.15, 21.25, 2.0, 3.0),  # bottom-right second <-> third room
    (2.5, 3.6, 10.5, 10.6),  # top-left tall room -> hallway
    (8.0, 9.0, 10.5, 10.6),  # top-left lower room -> hallway
    (9.5, 10.5, 15.45, 15.55),  # top-left lower <-> upper room
    (11.4, 11.5, 17.5, 18.5),  # top-left upper room -> vertical hallway
    (5.95, 6.05, 17.0, 18.0),  # top-left tall room <-> upper room
    (15.5, 16.5, 10.5, 10.6),  # top-right first room -> hallway
    (21.5, 22.6, 10.5, 10.6),  # top-right second room -> hallway
    (16.5, 17.5, 15.15, 15.25),  # top-right first room <-> lab
    (13.5, 13.6, 17.0, 18.1),  # lab -> vertical hallway
    (23.0, 24.0, 15.15, 15.25),  # top-right second room <-> lab
)


def _draw_office() -> np.ndarray:
    occ = _canvas()
    for x0, x1, y0, y1 in _OFFICE_WALLS:
        _fill(occ, x0, x1, y0, y1, True)
    for x0, x1, y0, y1 in _OFFICE_DOORS:
        _fill(occ, x0, x1, y0, y1, False)
    return occ


def _unit_floats(seed: int) -> Iterator[float]:
    """SplitMix64 stream of floats in [0, 1): the caves' parameters are the same on every
    platform and numpy version."""
    mask = (1 << 64) - 1
    state = seed & mask
    while True:
        state = (state + 0x9E3779B97F4A7C15) & mask
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        z ^= z >> 31
        yield (z >> 11) / float(1 << 53)


# Caves: an irregular rock border (0.2-1.8 m thick) and star-shaped rocks with wavy outlines,
# placed so that the circles bounding them stay >= 1.2 m from one another and from the border:
# every passage is wider than 1 m and the free space is one connected region.
_CAVES_SEED = 20100503
_CAVES_GAP = 1.2
_CAVES_BORDER = (0.2, 1.8)
_CAVES_ROCKS = 40


def _smooth_profile(rand: Iterator[float], s: np.ndarray, period: float) -> np.ndarray:
    """A smooth profile in [0, 1] along s (a sum of a few low harmonics)."""
    total = np.zeros_like(s)
    norm = 0.0
    for k in range(1, 7):
        amp = next(rand) / k
        phase = 2 * math.pi * next(rand)
        total += amp * np.sin(2 * math.pi * k * s / period + phase)
        norm += amp
    return 0.5 + 0.5 * total / max(norm, 1e-9)


def _draw_caves() -> np.ndarray:
    occ = _canvas()
    h_px, w_px = occ.shape
    res = _BUILTIN_RES
    width, height = _BUILTIN_SIZE
    rand = _unit_floats(_CAVES_SEED)
    xs = (np.arange(w_px) + 0.5) * res
    ys = (np.arange(h_px) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)  # gy grows with the row: rows bottom-up
    lo, hi = _CAVES_BORDER

    def thickness(s: np.ndarray, period: float) -> np.ndarray:
        return lo + (hi - lo) * _smooth_profile(rand, s, period)

    occ |= gy < thickness(xs, width)[None, :]
    occ |= gy > height - thickness(xs, width)[None, :]
    occ |= gx < thickness(ys, height)[:, None]
    occ |= gx > width - thickness(ys, height)[:, None]
    border = occ.copy()

    rocks: list[tuple[float, float, float]] = []  # centre x, y, bounding radius
    attempts = 0
    while len(rocks) < _CAVES_ROCKS and attempts < 5000:
        attempts += 1
        r0 = 0.5 + 1.3 * next(rand)
        stretch = 1.0 + 0.8 * next(rand)
        angle = math.pi * next(rand)
        harmonics = [(k, 0.3 * next(rand) / k, 2 * math.pi * next(rand)) for k in range(2, 6)]
        bound = r0 * (1.0 + sum(a for _, a, _ in harmonics)) * stretch
        cx = lo + bound + _CAVES_GAP + next(rand) * (width - 2 * (lo + bound + _CAVES_GAP))
        cy = lo + bound + _CAVES_GAP + next(rand) * (height - 2 * (lo + bound + _CAVES_GAP))
        if any(math.hypot(cx - x, cy - y) < bound + b + _CAVES_GAP for x, y, b in rocks):
            continue
        # The rock's bounding box, grown by the gap (never past the raster: cx, cy keep it inside).
        reach = bound + _CAVES_GAP
        c0, c1 = max(int((cx - reach) / res), 0), min(int((cx + reach) / res) + 2, w_px)
        r0_px, r1_px = max(int((cy - reach) / res), 0), min(int((cy + reach) / res) + 2, h_px)
        dx = gx[r0_px:r1_px, c0:c1] - cx
        dy = gy[r0_px:r1_px, c0:c1] - cy
        if bool(border[r0_px:r1_px, c0:c1][np.hypot(dx, dy) < reach].any()):
            continue
        rocks.append((cx, cy, bound))
        ca, sa = math.cos(angle), math.sin(angle)
        u = (ca * dx + sa * dy) / stretch
        v = -sa * dx + ca * dy
        phi = np.arctan2(v, u)
        radius = np.full_like(phi, r0)
        for k, a, ph in harmonics:
            radius += r0 * a * np.cos(k * phi + ph)
        occ[r0_px:r1_px, c0:c1] |= np.hypot(u, v) <= radius
    return occ
