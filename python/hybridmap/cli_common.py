"""What every ``hybridmap`` subcommand shares: one-line usage errors, the output folder check,
the progress bar and the hand-written arguments that are not config fields.

A subcommand module registers itself with ``add_parser(sub)`` (``sub`` from
:func:`hybridmap.cli.build_parser`), adds its config flags with
:func:`hybridmap.flags.add_config_arguments` and sets ``handler=`` via ``set_defaults``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .config import RECORDED_MAX_RANGE, ExplorationConfig, LaserConfig
from .flags import finite_float

PROG = "hybridmap"

#: The config fields a subcommand that maps a recording (map-log, map-bag) takes: no robot,
#: planner or exploration; pass to :func:`hybridmap.flags.add_config_arguments` as ``only``.
RECORDED_FIELDS = ("map.cell_size", "map.grid_cells", "laser.max_range")

__all__ = [
    "PROG",
    "RECORDED_FIELDS",
    "Parser",
    "UsageError",
    "add_output_arguments",
    "add_reference_argument",
    "add_world_arguments",
    "check_out_dir",
    "progress_bar",
    "recorded_base_config",
]


class UsageError(Exception):
    """A user mistake: reported as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors become :class:`UsageError` (one line, exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def add_world_arguments(p: argparse.ArgumentParser) -> None:
    """WORLD, --size W H | --resolution R, --start X Y THETA."""
    p.add_argument(
        "world", nargs="?", default="office", metavar="WORLD",
        help="built-in name (office, caves), image (.png/.pgm) or ROS map_server .yaml",
    )  # fmt: skip
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--size", nargs=2, type=finite_float("--size"), metavar=("W", "H"),
        help="image world size in metres",
    )  # fmt: skip
    g.add_argument(
        "--resolution", type=finite_float("--resolution"), metavar="R",
        help="image world metres per pixel",
    )  # fmt: skip
    p.add_argument(
        "--start", nargs=3, type=finite_float("--start"), metavar=("X", "Y", "THETA"),
        help="start pose in the world frame (m, m, rad); default: the point of greatest clearance",
    )  # fmt: skip


def add_output_arguments(p: argparse.ArgumentParser, default_out: str = "out") -> None:
    """--out DIR and --no-progress."""
    p.add_argument(
        "--out", default=default_out, metavar="DIR",
        help=f"output folder (default ./{default_out})",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_reference_argument(p: argparse.ArgumentParser) -> None:
    """--reference octomap."""
    p.add_argument(
        "--reference", choices=("octomap",), default=None,
        help="also build an OctoMap from the same scans and compare",
    )  # fmt: skip


def check_out_dir(out: Path) -> None:
    """Fail before the (long) run, not after it: --out must be a folder we can create."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out = '{out}' is a file; accepted: a folder (created if missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(
            f"--out = '{out}' cannot be created ({e.strerror or e}); accepted: a folder path that can "
            "be created or written"
        ) from None


def recorded_base_config() -> ExplorationConfig:
    """The config whose values are the defaults when mapping a recording: the recorded laser's
    8 m range (:data:`~hybridmap.config.RECORDED_MAX_RANGE`), no added noise."""
    return ExplorationConfig(laser=LaserConfig(max_range=RECORDED_MAX_RANGE, noise_sigma=0.0))


def progress_bar(enabled: bool, total: float, unit: str) -> Any:
    """A tqdm bar on stderr, or None when disabled or stderr is not a terminal."""
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit=unit,
        dynamic_ncols=True,
        file=sys.stderr,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} {unit} [{elapsed}<{remaining}]{postfix}",
    )
