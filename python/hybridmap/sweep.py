"""Experiment grids on Dask: worlds x mappers x parameters x seeds, one CSV row per run.

    >>> from hybridmap.sweep import run_sweep
    >>> s = run_sweep(worlds=["office", "caves"], mappers=["hybrid", "global"], seeds=[0, 1],
    ...               out="sweep")                                   # doctest: +SKIP
    >>> s.executed, s.skipped, s.csv                                 # doctest: +SKIP

Each run is one :func:`hybridmap.explore` call in a Dask worker: a :class:`LocalCluster` of
``workers`` processes (one thread each) by default, or the cluster behind ``scheduler`` (an
address such as ``tcp://10.0.0.5:8786``; its workers must be able to import ``hybridmap`` and
see world files at the absolute paths the client resolves them to). The world is loaded inside
the worker from its spec (a built-in name, an image path or a map_server yaml); ``size`` applies
to image worlds only, so one sweep can mix built-in, yaml and image worlds.

``out/results.csv`` holds one row per run (:data:`COLUMNS`) and is rewritten atomically after
every completed run, so an interrupted sweep loses nothing that finished. A run that raises is a
row with ``status = failed`` and the error, never lost. A rerun with the same ``out`` skips the
runs whose key (:data:`KEY_COLUMNS`) already has an ``ok`` row; failed runs are tried again
unless ``retry_failed=False``. The plots (``out/by_world.png``, and ``out/by_grid_cells.png``
when the CSV holds several grid sizes) are redrawn from the whole CSV at the end.
"""

from __future__ import annotations

import csv
import io
import logging
import math
import os
import platform
import statistics
import sys
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .config import MAPPERS, ExplorationConfig, MapConfig

__all__ = [
    "COLUMNS",
    "KEY_COLUMNS",
    "METRICS",
    "Sweep",
    "machine_info",
    "markdown_table",
    "plot_by_grid_cells",
    "plot_by_world",
    "read_results",
    "run_one",
    "run_sweep",
    "summarize",
    "summary_table",
]

#: What identifies a run: a rerun skips a key that already has an ``ok`` row. ``size`` is
#: ``WxH`` for image worlds and empty otherwise.
KEY_COLUMNS: tuple[str, ...] = ("world", "mapper", "grid_cells", "seed", "size", "max_sim_time")
#: Copied from ``Result.stats``.
STAT_COLUMNS: tuple[str, ...] = (
    "termination",
    "coverage",
    "path_length_m",
    "sim_time_s",
    "wall_time_s",
    "planning_cpu_s",
    "map_memory_bytes",
    "grids",
    "area_nodes",
    "gateway_nodes",
    "collisions",
)
#: Every column of ``results.csv``, in order. ``world`` is the spec as given, ``world_name`` the
#: world's own name (``autolab`` for ``.../autolab.png``).
COLUMNS: tuple[str, ...] = (
    ("world", "mapper", "grid_cells", "seed")
    + STAT_COLUMNS
    + ("status", "error", "world_name", "size", "max_sim_time")
)
#: Numeric columns :func:`summarize` averages.
METRICS: tuple[str, ...] = (
    "coverage",
    "path_length_m",
    "sim_time_s",
    "wall_time_s",
    "planning_cpu_s",
    "map_memory_bytes",
    "grids",
    "area_nodes",
    "gateway_nodes",
    "collisions",
)
_INT_COLUMNS = frozenset(
    {"grid_cells", "seed", "map_memory_bytes", "grids", "area_nodes", "gateway_nodes", "collisions"}
)
_FLOAT_COLUMNS = frozenset(
    {"coverage", "path_length_m", "sim_time_s", "wall_time_s", "planning_cpu_s", "max_sim_time"}
)
RESULTS_CSV = "results.csv"
_ERROR_CHARS = 500
_LABELS = {
    "coverage": "coverage",
    "path_length_m": "path length [m]",
    "sim_time_s": "simulated time [s]",
    "wall_time_s": "wall time [s]",
    "planning_cpu_s": "planning CPU [s]",
    "map_memory_bytes": "map memory [bytes]",
    "grids": "grids",
    "collisions": "collisions",
}


@dataclass
class Sweep:
    """What :func:`run_sweep` did.

    ``rows`` are every row of the CSV after the sweep (typed as by :func:`read_results`, this
    grid's runs first in grid order); ``executed`` counts the runs this call ran (ok or failed),
    ``skipped`` those found done, ``failed`` the failed rows of this grid."""

    rows: list[dict[str, Any]]
    executed: int
    skipped: int
    failed: int
    csv: Path
    plots: list[Path] = field(default_factory=list)

    @property
    def grid_rows(self) -> list[dict[str, Any]]:
        """The rows of this sweep's grid (the first ``executed + skipped`` rows)."""
        return self.rows[: self.executed + self.skipped]


# ----------------------------------------------------------------------------------- tasks


def _is_image(spec: str) -> bool:
    from .world import IMAGE_SUFFIXES

    return Path(spec).suffix.lower() in IMAGE_SUFFIXES


def _size_text(size: tuple[float, float] | None) -> str:
    return "" if size is None else f"{size[0]:g}x{size[1]:g}"


def _key(row: dict[str, Any]) -> tuple[str, ...]:
    """The run key as text, the same for a task and for a row read back from the CSV."""
    out = []
    for k in KEY_COLUMNS:
        v = row.get(k)
        if v is None or v == "":
            out.append("")
        elif k in _INT_COLUMNS:
            out.append(str(int(float(v))))
        elif k in _FLOAT_COLUMNS:
            out.append(f"{float(v):g}")
        else:
            out.append(str(v))
    return tuple(out)


def _config(task: dict[str, Any]) -> Any:
    """The ExplorationConfig of one task (the swept parameters over the defaults)."""
    from .config import ExplorationConfig, MapConfig

    return ExplorationConfig(
        map=MapConfig(grid_cells=int(task["grid_cells"])),
        mapper=str(task["mapper"]),
        max_sim_time=float(task["max_sim_time"]),
        strategy=str(task.get("strategy", "default")),
    )


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    msg = f"{type(e).__name__}: {text}" if text else type(e).__name__
    return msg if len(msg) <= _ERROR_CHARS else msg[: _ERROR_CHARS - 3] + "..."


def _world_label(spec: str) -> str:
    from .world import BUILTIN_WORLDS

    return spec if spec in BUILTIN_WORLDS else (Path(spec).stem or spec)


def run_one(task: dict[str, Any]) -> dict[str, Any]:
    """Run one exploration (in a worker) and return its CSV row; never raises for a bad run.

    ``task`` holds the key columns plus ``path`` (the spec to load: an absolute path when the
    world is a local file) and ``size_wh`` (image size in metres, or None)."""
    from .sim import explore
    from .world import World

    row: dict[str, Any] = {k: task.get(k) for k in KEY_COLUMNS}
    row["world_name"] = _world_label(str(task["world"]))
    try:
        size = task.get("size_wh")
        spec = str(task.get("path") or task["world"])
        world = World.load(spec, size=tuple(size) if size is not None and _is_image(spec) else None)
        row["world_name"] = world.name
        result = explore(world, _config(task), seed=int(task["seed"]))
        stats = result.stats
        for k in STAT_COLUMNS:
            row[k] = stats.get(k)
        row["status"], row["error"] = "ok", ""
    except Exception as e:  # noqa: BLE001 - every failure becomes a row
        row["status"], row["error"] = "failed", _one_line(e)
    return row


def _tasks(
    worlds: Sequence[str],
    mappers: Sequence[str],
    grid_cells: Sequence[int],
    seeds: Sequence[int],
    size: tuple[float, float] | None,
    max_sim_time: float,
) -> list[dict[str, Any]]:
    tasks = []
    for w in worlds:
        spec = os.fspath(w)
        local = Path(spec)
        path = str(local.resolve()) if local.is_file() else spec
        image = _is_image(spec)
        for m in mappers:
            for n in grid_cells:
                for s in seeds:
                    tasks.append(
                        {
                            "world": spec,
                            "mapper": m,
                            "grid_cells": int(n),
                            "seed": int(s),
                            "size": _size_text(size) if image else "",
                            "max_sim_time": float(max_sim_time),
                            "path": path,
                            "size_wh": tuple(size) if (image and size is not None) else None,
                        }
                    )
    return tasks


def _check(
    worlds: Sequence[str],
    mappers: Sequence[str],
    grid_cells: Sequence[int],
    seeds: Sequence[int],
    size: tuple[float, float] | None,
    max_sim_time: float,
    workers: int,
) -> None:
    """User mistakes in the parameters fail before any cluster starts (worlds fail per run)."""
    from .config import ConfigError

    for name, seq in (
        ("worlds", worlds),
        ("mappers", mappers),
        ("grid_cells", grid_cells),
        ("seeds", seeds),
    ):
        if isinstance(seq, (str, bytes)) or len(seq) == 0:
            raise ConfigError(f"{name} = {seq!r} is invalid; accepted: a non-empty list")
    for w in worlds:
        if not isinstance(w, (str, os.PathLike)):
            raise ConfigError(f"world = {w!r} is invalid; accepted: a world spec (name or path)")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise ConfigError(f"seed = {s!r} is invalid; accepted: an integer >= 0")
    for m in mappers:
        for n in grid_cells:
            _config({"mapper": m, "grid_cells": n, "max_sim_time": max_sim_time})
    if size is not None:
        ok = len(size) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
            for v in size
        )
        if not ok:
            raise ConfigError(
                f"size = {size!r} is invalid; accepted: (W, H), two numbers > 0 in metres"
            )
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers = {workers!r} is invalid; accepted: an integer >= 1")


# ------------------------------------------------------------------------------------- CSV


def _text(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def _read_raw(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        missing = [c for c in KEY_COLUMNS + ("status",) if c not in header]
        if missing:
            raise ValueError(
                f"'{path}' lacks column(s) {', '.join(missing)}; accepted: a results.csv "
                "written by hybridmap sweep, or an --out folder without one"
            )
        return [{c: (r.get(c) or "") for c in COLUMNS} for r in reader]


def _write_raw(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    from .io import atomic_write

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _text(r.get(c)) for c in COLUMNS})
    with atomic_write(path, "wb") as f:
        f.write(buf.getvalue().encode("utf-8"))
    _plain_mode(path)


def _plain_mode(path: Path) -> None:
    """atomic_write's temporary file is private (mkstemp: 0600); give the file the mode that a
    plain open() would, so results are readable by whoever reads the folder."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def _typed(raw: dict[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for c in COLUMNS:
        v = raw.get(c, "")
        if v == "" and c not in (
            "error",
            "size",
            "status",
            "world",
            "mapper",
            "world_name",
            "termination",
        ):
            out[c] = None
        elif c in _INT_COLUMNS:
            out[c] = int(float(v))
        elif c in _FLOAT_COLUMNS:
            out[c] = float(v)
        else:
            out[c] = v
    return out


def read_results(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a ``results.csv`` (a file, or the sweep folder holding one), typed: ints for
    counts, floats for measures, None for a missing value (a failed run's measures)."""
    p = Path(path)
    if p.is_dir():
        p = p / RESULTS_CSV
    return [_typed(r) for r in _read_raw(p)]


# ---------------------------------------------------------------------------------- summary


def summarize(
    rows: Iterable[dict[str, Any]],
    by: Sequence[str] = ("world_name", "mapper", "grid_cells"),
    metrics: Sequence[str] = METRICS,
) -> list[dict[str, Any]]:
    """Mean and sample standard deviation (``<metric>_std``; 0 for one run) of the ``ok`` runs
    per group, plus ``runs`` (ok runs), ``failed`` and ``complete`` (runs that ended complete).
    Groups keep the order in which they first appear."""
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by), []).append(r)
    out = []
    for key, rs in groups.items():
        ok = [r for r in rs if r.get("status") == "ok"]
        s: dict[str, Any] = dict(zip(by, key))
        s["runs"] = len(ok)
        s["failed"] = len(rs) - len(ok)
        s["complete"] = sum(1 for r in ok if r.get("termination") == "complete")
        for m in metrics:
            vals = [float(r[m]) for r in ok if r.get(m) is not None]
            s[m] = statistics.fmean(vals) if vals else None
            s[f"{m}_std"] = statistics.stdev(vals) if len(vals) > 1 else (0.0 if vals else None)
        out.append(s)
    return out


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence[Any]], digits: int = 3) -> str:
    """A GitHub markdown table; floats to ``digits`` significant digits (at least one decimal
    place below 1000), None as an empty cell."""

    def fmt(v: Any) -> str:
        if v is None:
            return ""
        if isinstance(v, float):
            if math.isnan(v):
                return "nan"
            if abs(v) >= 1000:
                return f"{v:,.0f}"
            return (
                f"{v:.{digits}g}"
                if abs(v) < 1
                else f"{v:.{max(1, digits - len(str(int(abs(v)))))}f}"
            )
        return str(v)

    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(fmt(v) for v in r) + " |")
    return "\n".join(lines)


def summary_table(rows: list[dict[str, Any]]) -> str:
    """The markdown table `hybridmap sweep` prints: means per world, mapper and grid side."""
    cols = (
        "coverage",
        "path_length_m",
        "sim_time_s",
        "wall_time_s",
        "planning_cpu_s",
        "map_memory_bytes",
    )
    table = [
        [s["world_name"], s["mapper"], s["grid_cells"], s["runs"], s["failed"], s["complete"]]
        + [s[c] for c in cols]
        for s in summarize(rows)
    ]
    return markdown_table(
        ["world", "mapper", "grid", "ok", "failed", "complete"] + list(cols), table
    )


def machine_info() -> dict[str, Any]:
    """Where a benchmark ran: cores, CPU model, Python, platform, UTC date."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


# ------------------------------------------------------------------------------------ plots


def _canvas(ncols: int, width: float = 4.2, height: float = 3.4) -> tuple[Any, list[Any]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    return fig, axes


def _save(fig: Any, path: Path) -> Path:
    from .io import atomic_write

    with atomic_write(path, "wb") as f:
        fig.savefig(f, format="png", dpi=110)
    _plain_mode(path)
    return path


def plot_by_world(
    rows: Iterable[dict[str, Any]],
    path: str | os.PathLike[str],
    metrics: Sequence[str] = ("path_length_m", "planning_cpu_s", "wall_time_s", "coverage"),
    title: str | None = None,
) -> Path:
    """Grouped bars (mean, whiskers = std over seeds) per world, one bar per mapper (per mapper
    and grid size when several grid sizes are present), one panel per metric."""
    summary = summarize(rows)
    worlds = list(dict.fromkeys(s["world_name"] for s in summary))
    several = len({s["grid_cells"] for s in summary}) > 1
    order = {"hybrid": 0, "global": 1}
    series = sorted(
        {(s["mapper"], s["grid_cells"]) for s in summary},
        key=lambda t: (order.get(t[0], 2), t[0], t[1]),
    )
    fig, axes = _canvas(len(metrics))
    width = 0.8 / max(1, len(series))
    for ax, m in zip(axes, metrics):
        for j, (mapper, n) in enumerate(series):
            xs, ys, es = [], [], []
            for i, w in enumerate(worlds):
                s = next(
                    (
                        s
                        for s in summary
                        if s["world_name"] == w and s["mapper"] == mapper and s["grid_cells"] == n
                    ),
                    None,
                )
                if s is not None and s[m] is not None:
                    xs.append(i + (j - (len(series) - 1) / 2) * width)
                    ys.append(s[m])
                    es.append(s[f"{m}_std"] or 0.0)
            label = f"{mapper} {n}" if several else mapper
            ax.bar(xs, ys, width, yerr=es, capsize=2, label=label)
        ax.set_xticks(range(len(worlds)), worlds, rotation=20)
        ax.set_ylabel(_LABELS.get(m, m))
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return _save(fig, Path(path))


def plot_by_grid_cells(
    rows: Iterable[dict[str, Any]],
    path: str | os.PathLike[str],
    metrics: Sequence[str] = ("path_length_m", "planning_cpu_s"),
    title: str | None = None,
) -> Path:
    """One line per (world, mapper) against the grid side in cells (mean, whiskers = std)."""
    summary = summarize(rows)
    lines = list(dict.fromkeys((s["world_name"], s["mapper"]) for s in summary))
    sides: dict[tuple[Any, Any], int] = {}
    for s in summary:
        sides[(s["world_name"], s["mapper"])] = sides.get((s["world_name"], s["mapper"]), 0) + 1
    if any(n > 1 for n in sides.values()):  # lines over several sides only
        lines = [ln for ln in lines if sides[ln] > 1]
    fig, axes = _canvas(len(metrics))
    for ax, m in zip(axes, metrics):
        for w, mapper in lines:
            pts = sorted(
                (s["grid_cells"], s[m], s[f"{m}_std"] or 0.0)
                for s in summary
                if s["world_name"] == w and s["mapper"] == mapper and s[m] is not None
            )
            if pts:
                xs, ys, es = zip(*pts)
                ax.errorbar(xs, ys, yerr=es, marker="o", capsize=3, label=f"{w} ({mapper})")
        ax.set_xlabel("grid side [cells]")
        ax.set_ylabel(_LABELS.get(m, m))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return _save(fig, Path(path))


def _plots(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        return []
    made = [plot_by_world(ok, out / "by_world.png")]
    if len({r["grid_cells"] for r in ok}) > 1:
        made.append(plot_by_grid_cells(ok, out / "by_grid_cells.png"))
    return made


# ------------------------------------------------------------------------------------ sweep


class MissingDependencyError(ValueError):
    """An optional dependency a command needs is not installed; the message says how to get it."""


def _distributed() -> Any:
    """Dask's ``distributed`` module, an optional extra: ``pip install 'hybridmap[distributed]'``."""
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError(
            "sweep needs Dask's distributed scheduler, which is not installed; accepted: "
            "pip install 'hybridmap[distributed]' (or pip install 'dask[distributed]')"
        ) from None
    return distributed


def _client(scheduler: str | None, workers: int) -> tuple[Any, Any]:
    dist = _distributed()
    Client, LocalCluster = dist.Client, dist.LocalCluster

    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        return cluster, Client(cluster)
    try:
        return None, Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as e:
        raise ValueError(
            f"scheduler = {scheduler!r} cannot be reached ({_one_line(e)}); accepted: the "
            "address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786"
        ) from None


def _rows_by_key(csv_path: Path) -> dict[tuple[str, ...], dict[str, Any]]:
    """The raw rows of an earlier results.csv by run key (a later row for a key wins)."""
    raw = _read_raw(csv_path) if csv_path.exists() else []
    return {_key(r): r for r in raw}


def _execute(
    pending: list[dict[str, Any]], scheduler: str | None, workers: int, progress: bool
) -> Iterator[tuple[dict[str, Any], dict[str, Any]]]:
    """Run the pending tasks on Dask; yield (task, row) as each finishes (a failed row for a
    worker that died or a cancelled task). Nothing starts when nothing is pending."""
    if not pending:
        return
    cluster, client = _client(scheduler, workers)
    bar = None
    try:
        as_completed = _distributed().as_completed

        if progress and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=len(pending), unit="run", dynamic_ncols=True, file=sys.stderr)
        futures = {client.submit(run_one, t, pure=False): t for t in pending}
        failed_now = 0
        for fut in as_completed(list(futures)):
            task = futures[fut]
            try:
                row = fut.result()
            except Exception as e:  # noqa: BLE001 - a worker that died, a cancelled task
                row = {k: task.get(k) for k in KEY_COLUMNS}
                row.update(
                    world_name=_world_label(task["world"]), status="failed", error=_one_line(e)
                )
            failed_now += row.get("status") != "ok"
            yield task, row
            if bar is not None:
                bar.set_postfix(failed=failed_now, refresh=False)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(
    worlds: Sequence[str] = ("office",),
    mappers: Sequence[str] = MAPPERS,
    seeds: Sequence[int] = (0,),
    grid_cells: Sequence[int] = (MapConfig.grid_cells,),
    size: tuple[float, float] | None = None,
    max_sim_time: float = ExplorationConfig.max_sim_time,
    workers: int = 2,
    scheduler: str | None = None,
    out: str | os.PathLike[str] = "sweep",
    progress: bool = True,
    retry_failed: bool = True,
    plots: bool = True,
    strategy: str = "default",
) -> Sweep:
    """Run every (world, mapper, grid_cells, seed) on Dask and write ``out/results.csv``.

    Args:
        worlds: world specs as ``hybridmap explore`` takes them (built-in name, image, yaml).
        mappers: ``hybrid`` and/or ``global``.
        seeds: integers >= 0.
        grid_cells: grid sides in cells.
        size: (W, H) in metres for image worlds (ignored for built-in and yaml worlds).
        max_sim_time: simulated seconds per run.
        workers: processes of the LocalCluster (one thread each); ignored with ``scheduler``.
        scheduler: address of an existing Dask scheduler to use instead of a LocalCluster.
        out: folder for results.csv and the plots (created if missing).
        progress: a tqdm bar on stderr (only when stderr is a terminal).
        retry_failed: run keys whose row is ``failed`` again (else they count as done).
        plots: redraw the plots from the whole CSV at the end.
        strategy: every run's (``default``: each mapper's own); not a key column: sweeps of
            different strategies belong in different ``out`` folders.

    Raises:
        ConfigError / ValueError: a bad parameter, an unusable ``out`` or ``results.csv``, or an
            unreachable scheduler; a bad world is a failed row instead.
        MissingDependencyError (a ValueError): Dask's ``distributed`` is not installed.
    """
    _distributed()  # before anything is written: without Dask no run can be made
    size = None if size is None else tuple(size)  # type: ignore[assignment]
    _check(list(worlds), list(mappers), list(grid_cells), list(seeds), size, max_sim_time, workers)
    if size is not None:
        size = (float(size[0]), float(size[1]))
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out = '{out}' is a file; accepted: a folder (created if missing)")
    out.mkdir(parents=True, exist_ok=True)
    by_key = _rows_by_key(csv_path := out / RESULTS_CSV)
    grid = _tasks(list(worlds), list(mappers), list(grid_cells), list(seeds), size, max_sim_time)
    tasks = list({_key(t): {**t, "strategy": strategy} for t in grid}.values())  # one per key
    task_keys = [_key(t) for t in tasks]
    in_grid = set(task_keys)

    def done(k: tuple[str, ...]) -> bool:
        r = by_key.get(k)
        return r is not None and (
            r.get("status") == "ok" or (r.get("status") == "failed" and not retry_failed)
        )

    pending = [t for t, k in zip(tasks, task_keys) if not done(k)]
    skipped = len(tasks) - len(pending)
    # Order: this grid's runs in grid order, then rows of earlier sweeps that are not in it.
    extra = [r for k, r in by_key.items() if k not in in_grid]

    def ordered() -> list[dict[str, Any]]:
        rows = [by_key[k] for k in task_keys if k in by_key]
        return rows + extra

    executed = 0
    for task, row in _execute(pending, scheduler, workers, progress):
        executed += 1
        by_key[_key(task)] = {c: _text(row.get(c)) for c in COLUMNS}
        _write_raw(csv_path, ordered())
    rows = [_typed(r) for r in ordered()]
    failed = sum(1 for k in task_keys if by_key.get(k, {}).get("status") == "failed")
    made = _plots(rows, out) if plots else []
    return Sweep(
        rows=rows, executed=executed, skipped=skipped, failed=failed, csv=csv_path, plots=made
    )
