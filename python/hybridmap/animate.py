"""``hybridmap animate RUN_DIR --out run.mp4|run.gif``: a video of an exploration run.

The run folder's ``scans.npz`` (every scan the run integrated, at its pose) is integrated again,
in order, into a fresh HybridMap with the run's parameters (``stats.json``); a frame is drawn
every few scans: the map so far (unknown grey, free white, occupied black), the grids mapped so
far, the trajectory up to that scan, the robot, and the nodes of the run's final graph (from
``map.hmap``) whose grid has been mapped by then. Frames are drawn with matplotlib (Agg) into
numpy arrays and written with imageio: MP4 (H.264, through imageio-ffmpeg) or GIF (Pillow), to a
temporary file renamed into place.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .config import ExplorationConfig
from .mapping import HybridMap, classify
from .scanfile import SCANS_FILE, RunScans, read_scans

__all__ = ["add_parser", "animate", "frame_scans", "run"]

FORMATS = (".mp4", ".gif")
# RGB of the cell states 0 unknown, 1 free, 2 occupied, 3 uncertain.
_LUT = np.array([[153, 153, 153], [255, 255, 255], [0, 0, 0], [204, 204, 204]], dtype=np.uint8)


def frame_scans(n: int, max_frames: int) -> list[int]:
    """The scan index after which each frame is drawn: evenly spread, the last scan last."""
    f = max(1, min(n, max_frames))
    return sorted({int(math.ceil((k + 1) * n / f)) - 1 for k in range(f)})


def _load_run(run_dir: Path) -> tuple[dict[str, Any], RunScans, HybridMap | None]:
    if not run_dir.is_dir():
        raise ValueError(f"RUN_DIR = '{run_dir}' is not a folder; accepted: a run folder written "
                         "by hybridmap explore")  # fmt: skip
    if not (run_dir / SCANS_FILE).is_file():
        raise ValueError(
            f"RUN_DIR = '{run_dir}' has no recorded scans ({SCANS_FILE}); accepted: a run folder "
            "written by hybridmap explore (which saves its scans)"
        )
    try:
        stats = json.loads((run_dir / "stats.json").read_text())
    except (OSError, ValueError) as e:
        raise ValueError(
            f"RUN_DIR = '{run_dir}' has no readable stats.json ({e}); accepted: a run folder "
            "written by hybridmap explore"
        ) from None
    scans = read_scans(run_dir / SCANS_FILE)
    if len(scans) == 0:
        raise ValueError(f"'{run_dir / SCANS_FILE}' holds no scans; accepted: a run with scans")
    saved = HybridMap.load(run_dir) if (run_dir / "map.hmap").is_file() else None
    return stats, scans, saved


def _config(stats: dict[str, Any]) -> ExplorationConfig:
    params = dict(stats.get("parameters", {}))
    params.pop("log", None)
    params.pop("bag", None)
    if isinstance(params.get("map"), dict):  # a run from before the hit depth: end-point cells
        params["map"] = {"hit_depth": 0.0, **params["map"]}
    return ExplorationConfig.from_dict(params)


class _Canvas:
    """One matplotlib figure, redrawn per frame into an RGB array of exactly (height, width)."""

    def __init__(self, size: tuple[int, int], extent: tuple[float, float, float, float]) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 100
        # Only free cells are white: the margin is light grey, space not mapped yet the grey of
        # unknown cells.
        self.fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, facecolor="#e6e6e6")
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.9), facecolor=tuple(_LUT[0] / 255.0))
        self.ax.set_aspect("equal")
        self.ax.set_xticks([])
        self.ax.set_yticks([])
        self.ax.set_xlim(extent[0], extent[1])
        self.ax.set_ylim(extent[2], extent[3])
        self.size = size

    def rgb(self) -> np.ndarray:
        self.canvas.draw()  # type: ignore[no-untyped-call]
        buf = np.asarray(self.canvas.buffer_rgba())  # type: ignore[no-untyped-call]
        return np.ascontiguousarray(buf[: self.size[1], : self.size[0], :3])


def _extent(
    saved: HybridMap | None, scans: RunScans, cell: float
) -> tuple[float, float, float, float]:
    if saved is not None:
        arr, (ox, oy) = saved.dense()
        x0, y0 = ox * cell, oy * cell
        x1, y1 = x0 + arr.shape[1] * cell, y0 + arr.shape[0] * cell
    else:
        r = scans.max_range
        x0, y0 = scans.poses[:, 0].min() - r, scans.poses[:, 1].min() - r
        x1, y1 = scans.poses[:, 0].max() + r, scans.poses[:, 1].max() + r
    pad = 0.02 * max(x1 - x0, y1 - y0)
    return (x0 - pad, x1 + pad, y0 - pad, y1 + pad)


def _graph_nodes(saved: HybridMap | None) -> list[tuple[tuple[int, int], float, float, bool]]:
    """(grid, x, y, is_area) of every node of the run's final graph."""
    if saved is None:
        return []
    g = saved.graph
    return [(g.grid_of(n), *g.position(n), g.is_area(n)) for n in g.graph.nodes]


class _Frames:
    """The artists of a frame, updated in place from one frame to the next."""

    def __init__(self, canvas: _Canvas, name: str, cell: float, grid_cells: int) -> None:
        from matplotlib.collections import LineCollection

        ax = canvas.ax
        self.canvas, self.name, self.cell, self.n = canvas, name, cell, grid_cells
        self.image = ax.imshow(
            np.zeros((1, 1, 3), np.uint8), origin="lower", interpolation="nearest"
        )
        self.grids = LineCollection([], colors="#3f6fb5", linewidths=0.4, alpha=0.6)
        ax.add_collection(self.grids)
        (self.path,) = ax.plot([], [], color="#1e88e5", linewidth=1.2)
        (self.robot,) = ax.plot([], [], "o", color="#e53935", markersize=6)
        self.gateways = ax.scatter([], [], s=14, c="#2e7d32", marker="s", zorder=4)
        self.areas = ax.scatter([], [], s=40, c="#f57c00", edgecolors="#6d3b00", zorder=5)
        self.title = ax.set_title("", fontsize=10)

    def draw(self, hmap: HybridMap, poses: np.ndarray, t: float, nodes: list[Any]) -> np.ndarray:
        arr, (ox, oy) = hmap.dense()
        c, side = self.cell, self.n * self.cell
        self.image.set_data(_LUT[classify(arr, hmap.model)])
        self.image.set_extent((ox * c, (ox + arr.shape[1]) * c, oy * c, (oy + arr.shape[0]) * c))
        keys = {(int(k[0]), int(k[1])) for k in hmap.supergrid.keys()}
        segs = []
        for kx, ky in keys:
            x, y = kx * side, ky * side
            segs.append([(x, y), (x + side, y), (x + side, y + side), (x, y + side), (x, y)])
        self.grids.set_segments(segs)
        self.path.set_data(poses[:, 0], poses[:, 1])
        self.robot.set_data([poses[-1, 0]], [poses[-1, 1]])
        seen = [(x, y, area) for key, x, y, area in nodes if key in keys]
        for artist, want in ((self.areas, True), (self.gateways, False)):
            pts = [(x, y) for x, y, area in seen if area == want]
            artist.set_offsets(np.array(pts, dtype=np.float64).reshape(-1, 2))
        self.title.set_text(f"{self.name}: t = {t:.0f} s, {len(keys)} grids")
        return self.canvas.rgb()


def _writer(path: Path, fps: float) -> Any:
    if path.suffix == ".mp4":
        import imageio.v2 as imageio

        return imageio.get_writer(
            str(path), format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
            macro_block_size=2, ffmpeg_log_level="error",
        )  # fmt: skip
    return _GifWriter(path, fps)


class _GifWriter:
    """Frames quantised to a 256-colour palette as they come (a GIF holds them all until
    written: 8 bits a pixel instead of 24)."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path, self.fps = path, fps
        self.frames: list[Any] = []

    def append_data(self, rgb: np.ndarray) -> None:
        from PIL import Image

        self.frames.append(Image.fromarray(rgb).quantize(colors=255, dither=Image.Dither.NONE))

    def close(self) -> None:
        first, rest = self.frames[0], self.frames[1:]
        ms = max(20, int(round(1000.0 / self.fps)))
        first.save(self.path, format="GIF", save_all=True, append_images=rest, duration=ms, loop=0)


def _check(out: Path, fps: Any, max_frames: Any, size: Any) -> None:
    if out.suffix not in FORMATS:
        raise ValueError(f"--out = '{out}' has the suffix {out.suffix!r}; accepted: .mp4 or .gif")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 0 < fps <= 120:
        raise ValueError(f"--fps = {fps!r} is invalid; accepted: a number in (0, 120]")
    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 2:
        raise ValueError(f"--max-frames = {max_frames!r} is invalid; accepted: an integer >= 2")
    w, h = size
    if not (16 <= w <= 4096 and 16 <= h <= 4096 and w % 2 == 0 and h % 2 == 0):
        raise ValueError(
            f"--size = {w}x{h} is invalid; accepted: even widths and heights in [16, 4096] pixels"
        )


def animate(
    run_dir: str | os.PathLike[str],
    out: str | os.PathLike[str],
    fps: float = 15.0,
    max_frames: int = 300,
    size: tuple[int, int] = (800, 600),
    progress: bool = True,
) -> dict[str, Any]:
    """Render the run in ``run_dir`` to ``out`` (.mp4 or .gif); returns {frames, scans, size}.

    Raises ValueError naming a bad argument or a folder without recorded scans."""
    out, run_dir = Path(out), Path(run_dir)
    _check(out, fps, max_frames, size)
    stats, scans, saved = _load_run(run_dir)
    cfg = _config(stats)
    hmap = HybridMap(cfg.map, cfg.laser)
    cell = cfg.map.cell_size
    frames = _Frames(_Canvas(size, _extent(saved, scans, cell)), str(stats.get("world", run_dir.name)), cell, cfg.map.grid_cells)  # fmt: skip
    nodes = _graph_nodes(saved)
    at = frame_scans(len(scans), max_frames)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=out.suffix, dir=out.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    bar = _bar(progress, len(at))
    try:
        writer = _writer(tmp, fps)
        i = 0
        for k in at:
            for j in range(i, k + 1):
                r, a = scans.scan(j)
                hmap.integrate(r, tuple(scans.poses[j]), angles=a, max_range=scans.max_range,
                               drop_invalid=True)  # fmt: skip
            i = k + 1
            writer.append_data(frames.draw(hmap, scans.poses[: k + 1], k * scans.dt, nodes))
            if bar is not None:
                bar.update(1)
        writer.close()
        umask = os.umask(0)  # mkstemp made it private; a video gets the usual permissions
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, out)
    finally:
        if bar is not None:
            bar.close()
        tmp.unlink(missing_ok=True)
    return {"frames": len(at), "scans": len(scans), "size": list(size), "out": str(out)}


def _bar(enabled: bool, total: int) -> Any:
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="frame", dynamic_ncols=True, file=sys.stderr, desc="animate")


def _size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--size = {text!r} is invalid; accepted: WIDTHxHEIGHT in pixels, e.g. 800x600"
        ) from None
    return (w, h)


def add_parser(sub: Any) -> None:
    """Register ``animate`` on the CLI's subparsers."""
    from .flags import finite_float, integer

    m = sub.add_parser(
        "animate",
        help="render a run folder as a video (.mp4 or .gif)",
        description="Replay the scans a run saved (RUN_DIR/scans.npz) into a video: the map "
        "growing, the trajectory, the graph's nodes as their grids are mapped.",
    )
    m.add_argument("run_dir", metavar="RUN_DIR", help="folder written by hybridmap explore")
    m.add_argument("--out", required=True, metavar="FILE", help="run.mp4 or run.gif")
    m.add_argument(
        "--fps",
        type=finite_float("--fps"),
        default=15.0,
        metavar="N",
        help="frames per second (default 15)",
    )
    m.add_argument(
        "--max-frames",
        type=integer("--max-frames"),
        default=300,
        metavar="N",
        help="at most this many frames (default 300)",
    )
    m.add_argument(
        "--size",
        type=_size,
        default=(800, 600),
        metavar="WxH",
        help="frame size in pixels (default 800x600)",
    )
    m.add_argument("--no-progress", action="store_true")
    m.set_defaults(handler=run)


def run(a: argparse.Namespace) -> int:
    """The ``animate`` command."""
    info = animate(a.run_dir, a.out, fps=a.fps, max_frames=a.max_frames, size=a.size,
                   progress=not a.no_progress)  # fmt: skip
    print(f"{a.run_dir}: {info['frames']} frames of {info['scans']} scans -> {info['out']}")
    return 0
