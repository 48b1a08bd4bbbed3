"""Bad input, where it enters (issue 7.1): the CLI, the Python API and the C++ core.

Every bad value gets an error naming it and what would be accepted. On the command line that is
exit status 2 and exactly one stderr line ``hybridmap: error: ...``, never a traceback; in Python
it is a ValueError subclass (ConfigError, WorldError, MapFileError, LogFormatError), and the C++
core's InvalidArgument arrives as ValueError, never a crash.
"""

from __future__ import annotations

import gzip
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

import hybridmap
from hybridmap import (
    ConfigError,
    ExplorationConfig,
    HybridMap,
    LaserConfig,
    MapConfig,
    MapFileError,
    World,
    WorldError,
    _core,
    cli,
    explore,
    limits,
)
from hybridmap.logs import LogFormatError, read_carmen

PREFIX = "hybridmap: error: "
RES = 0.05  # metres per pixel of the drawn test images


# ------------------------------------------------------------------------------------ files


def _room(w_px: int = 160, h_px: int = 120) -> np.ndarray:
    """An 8 x 6 m room at 0.05 m/pixel: white inside, a black border 2 pixels thick."""
    img = np.full((h_px, w_px), 255, np.uint8)
    img[:2, :] = img[-2:, :] = 0
    img[:, :2] = img[:, -2:] = 0
    return img


FLASER_OK = "FLASER 3 1.0 1.5 2.0 0.0 0.0 0.0 0.0 0.0 0.0 12.5 host 12.6\n"


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of bad (and a few good) inputs, created once."""
    d = tmp_path_factory.mktemp("bad_input")
    Image.fromarray(_room()).save(d / "room.png")
    Image.fromarray(np.zeros((120, 160), np.uint8)).save(d / "black.png")
    Image.fromarray(np.full((1, 1), 255, np.uint8)).save(d / "one.png")
    (d / "empty.png").write_bytes(b"")
    (d / "text.png").write_text("this is not an image\n")
    (d / "bomb.pgm").write_bytes(b"P5\n30000 30000\n255\n" + b"\xff" * 64)
    (d / "afile").write_text("a file, not a folder\n")
    (d / "world.txt").write_text("not a world\n")
    (d / "missing_keys.yaml").write_text("image: room.png\nresolution: 0.05\n")
    (d / "no_image.yaml").write_text(
        "image: nothere.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    (d / "empty.log").write_text("")
    (d / "comments.log").write_text(
        "# a CARMEN log without laser lines\nODOM 0 0 0 0 0 0 1.0 host 1.0\n"
    )
    (d / "tokens.log").write_text("FLASER 3 1 2 3 0 0 0\n")
    (d / "nan_range.log").write_text(FLASER_OK.replace("1.5", "abc"))
    (d / "neg_range.log").write_text(FLASER_OK.replace("1.5", "-1.5"))
    (d / "good.log").write_text(FLASER_OK * 3)
    (d / "broken.log.gz").write_bytes(gzip.compress((FLASER_OK * 50).encode())[:40])
    return d


# ------------------------------------------------------------------------------ CLI table
#
# (case id, argv with {d} for the files folder, fragments the one error line must contain)

CLI_CASES: list[tuple[str, list[str], list[str]]] = [
    (
        "size-1e6",
        ["explore", "{d}/room.png", "--size", "1e6", "1e6"],
        ["world size = 1e+06 x 1e+06 m", "accepted: at most"],
    ),
    (
        "missing-image",
        ["explore", "{d}/nothere.png", "--size", "8", "6"],
        ["nothere.png", "does not exist", "accepted"],
    ),
    (
        "not-an-image",
        ["explore", "{d}/text.png", "--size", "8", "6"],
        ["text.png", "not a readable image", "accepted"],
    ),
    (
        "empty-image-file",
        ["explore", "{d}/empty.png", "--size", "8", "6"],
        ["empty.png", "not a readable image"],
    ),
    (
        "image-1x1",
        ["explore", "{d}/one.png", "--size", "8", "6"],
        ["one.png", "1 x 1 pixels", "accepted: at least 8 x 8"],
    ),
    (
        "decompression-bomb",
        ["explore", "{d}/bomb.pgm", "--size", "8", "6"],
        ["bomb.pgm", "not a readable image"],
    ),
    (
        "all-black-world",
        ["explore", "{d}/black.png", "--size", "8", "6"],
        ["black.png", "no free space", "accepted"],
    ),
    ("unknown-suffix", ["explore", "{d}/world.txt"], ["world.txt", "not understood", "accepted"]),
    ("unknown-builtin", ["explore", "nosuchworld"], ["'nosuchworld'", "accepted: office, caves"]),
    ("size-for-builtin", ["explore", "office", "--size", "8", "6"], ["'office'", "accepted"]),
    (
        "size-zero",
        ["explore", "{d}/room.png", "--size", "0", "6"],
        ["size = (0.0, 6.0)", "accepted", "> 0"],
    ),
    (
        "size-negative",
        ["explore", "{d}/room.png", "--size", "-8", "6"],
        ["size = (-8.0, 6.0)", "> 0"],
    ),
    (
        "size-nan",
        ["explore", "{d}/room.png", "--size", "nan", "6"],
        ["--size = 'nan'", "accepted: a finite number"],
    ),
    (
        "size-one-value",
        ["explore", "{d}/room.png", "--size", "8"],
        ["--size", "expected 2 arguments"],
    ),
    (
        "resolution-zero",
        ["explore", "{d}/room.png", "--resolution", "0"],
        ["resolution = 0.0", "accepted", "> 0"],
    ),
    (
        "no-size-nor-resolution",
        ["explore", "{d}/room.png"],
        ["neither of size and resolution", "accepted: exactly one"],
    ),
    (
        "start-outside",
        ["explore", "{d}/room.png", "--size", "8", "6", "--start", "100", "1", "0"],
        ["start = (100, 1)", "outside the world", "accepted: x in [0, 8]"],
    ),
    (
        "start-in-obstacle",
        ["explore", "{d}/room.png", "--size", "8", "6", "--start", "0.05", "0.05", "0"],
        ["start = (0.05, 0.05)", "inside an obstacle", "accepted"],
    ),
    (
        "start-nan",
        ["explore", "{d}/room.png", "--size", "8", "6", "--start", "nan", "1", "0"],
        ["--start = 'nan'", "finite"],
    ),
    (
        "cell-size-zero",
        ["explore", "{d}/room.png", "--size", "8", "6", "--cell-size", "0"],
        ["cell_size = 0.0", "accepted: a finite number > 0"],
    ),
    (
        "cell-size-negative",
        ["explore", "{d}/room.png", "--size", "8", "6", "--cell-size", "-0.1"],
        ["cell_size = -0.1", "> 0"],
    ),
    (
        "cell-size-text",
        ["explore", "{d}/room.png", "--size", "8", "6", "--cell-size", "abc"],
        ["--cell-size = 'abc'", "accepted: a number"],
    ),
    (
        "cell-size-above-robot",
        ["explore", "{d}/room.png", "--size", "8", "6", "--cell-size", "1"],
        ["cell_size = 1.0", "robot radius"],
    ),
    (
        "cell-size-above-range",
        ["explore", "{d}/room.png", "--size", "8", "6", "--cell-size", "5", "--grid-cells", "3"],
        ["cell_size = 5.0", "smaller than the laser range"],
    ),
    (
        "grid-cells-2",
        ["explore", "{d}/room.png", "--size", "8", "6", "--grid-cells", "2"],
        ["grid_cells = 2", "accepted: an integer >= 3"],
    ),
    (
        "grid-cells-below-gateway",
        ["explore", "{d}/room.png", "--size", "8", "6", "--grid-cells", "5"],
        ["grid_cells = 5", "accepted: grid_cells >= 8"],
    ),
    (
        "grid-cells-float",
        ["explore", "{d}/room.png", "--size", "8", "6", "--grid-cells", "1.5"],
        ["--grid-cells = '1.5'", "accepted: an integer"],
    ),
    (
        "grid-cells-text",
        ["explore", "{d}/room.png", "--size", "8", "6", "--grid-cells", "x"],
        ["--grid-cells = 'x'", "an integer"],
    ),
    (
        "laser-range-zero",
        ["explore", "{d}/room.png", "--size", "8", "6", "--laser-range", "0"],
        ["laser_range = 0.0", "> 0"],
    ),
    (
        "laser-range-negative",
        ["explore", "{d}/room.png", "--size", "8", "6", "--laser-range", "-1"],
        ["laser_range = -1.0", "> 0"],
    ),
    (
        "seed-negative",
        ["explore", "{d}/room.png", "--size", "8", "6", "--seed", "-1"],
        ["seed = -1", "accepted: an integer >= 0"],
    ),
    (
        "seed-text",
        ["explore", "{d}/room.png", "--size", "8", "6", "--seed", "abc"],
        ["--seed = 'abc'", "an integer"],
    ),
    (
        "seed-float",
        ["explore", "{d}/room.png", "--size", "8", "6", "--seed", "1.5"],
        ["--seed = '1.5'", "an integer"],
    ),
    (
        "max-sim-time-zero",
        ["explore", "{d}/room.png", "--size", "8", "6", "--max-sim-time", "0"],
        ["max_sim_time = 0.0", "> 0"],
    ),
    (
        "noise-negative",
        ["explore", "{d}/room.png", "--size", "8", "6", "--noise", "-1"],
        ["noise_sigma = -1.0", ">= 0"],
    ),
    (
        "hit-depth-negative",
        ["explore", "{d}/room.png", "--size", "8", "6", "--hit-depth", "-0.01"],
        ["hit_depth = -0.01", "[0, 1)"],
    ),
    (
        "dropout-above-one",
        ["explore", "{d}/room.png", "--size", "8", "6", "--dropout", "1.5"],
        ["dropout = 1.5", "[0, 1)"],
    ),
    ("mapper-unknown", ["explore", "--mapper", "foo"], ["'foo'", "choose from"]),
    (
        "out-is-file",
        ["explore", "{d}/room.png", "--size", "8", "6", "--out", "{d}/afile"],
        ["--out = '", "afile", "is a file", "accepted: a folder"],
    ),
    (
        "out-below-file",
        ["explore", "{d}/room.png", "--size", "8", "6", "--out", "{d}/afile/sub"],
        ["afile/sub", "cannot be created", "accepted"],
    ),
    (
        "yaml-missing-keys",
        ["explore", "{d}/missing_keys.yaml"],
        ["missing_keys.yaml", "lacks key(s) origin", "accepted"],
    ),
    (
        "yaml-missing-image",
        ["explore", "{d}/no_image.yaml"],
        ["nothere.png", "does not exist", "accepted"],
    ),
    ("log-missing", ["map-log", "{d}/nothere.log"], ["nothere.log", "accepted: an existing file"]),
    ("log-empty", ["map-log", "{d}/empty.log"], ["empty.log", "no FLASER lines"]),
    ("log-without-laser", ["map-log", "{d}/comments.log"], ["comments.log", "no FLASER lines"]),
    (
        "log-token-count",
        ["map-log", "{d}/tokens.log"],
        ["tokens.log:1", "has 8 fields", "expected 14 for n = 3"],
    ),
    (
        "log-range-text",
        ["map-log", "{d}/nan_range.log"],
        ["nan_range.log:1", "r_2", "'abc'", "not a number"],
    ),
    (
        "log-range-negative",
        ["map-log", "{d}/neg_range.log"],
        ["neg_range.log:1", "r_2", "'-1.5'", "accepted"],
    ),
    (
        "log-truncated-gzip",
        ["map-log", "{d}/broken.log.gz"],
        ["broken.log.gz", "corrupt or truncated gzip"],
    ),
    (
        "log-grid-cells-2",
        ["map-log", "{d}/good.log", "--grid-cells", "2"],
        ["grid_cells = 2", "accepted: an integer >= 3"],
    ),
    (
        "log-cell-size-zero",
        ["map-log", "{d}/good.log", "--cell-size", "0"],
        ["cell_size = 0.0", "> 0"],
    ),
    (
        "log-max-range-zero",
        ["map-log", "{d}/good.log", "--max-range", "0"],
        ["--max-range = 0.0", "accepted"],
    ),
    (
        "grid-cells-100001",
        ["explore", "{d}/room.png", "--size", "8", "6", "--grid-cells", "100001"],
        ["grid_cells = 100001", "accepted: grid_cells <="],
    ),
    (
        "log-grid-cells-100001",
        ["map-log", "{d}/good.log", "--grid-cells", "100001"],
        ["grid_cells = 100001", "accepted: grid_cells <="],
    ),
    ("unknown-command", ["bogus"], ["'bogus'", "choose from"]),
]


def _argv(template: list[str], d: Path, out: Path) -> list[str]:
    argv = [a.replace("{d}", str(d)) for a in template]
    if argv[0] in ("explore", "map-log"):
        if "--out" not in argv:
            argv += ["--out", str(out)]  # never write into the working folder
        argv.append("--no-progress")
    return argv


def _assert_one_error_line(stderr: str, fragments: list[str]) -> str:
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, f"expected one stderr line, got {lines!r}"
    line = lines[0]
    assert line.startswith(PREFIX), line
    for frag in fragments:
        assert frag in line, f"{frag!r} not in {line!r}"
    return line


@pytest.mark.parametrize(
    ("argv", "fragments"), [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES]
)
def test_cli_bad_value_exits_2_with_one_line_naming_it(
    argv: list[str],
    fragments: list[str],
    files: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """Each bad command line exits 2 with one 'hybridmap: error:' line naming the value."""
    rc = cli.main(_argv(argv, files, tmp_path / "out"))
    captured = capsys.readouterr()
    assert rc == 2
    _assert_one_error_line(captured.err, fragments)
    assert captured.out == ""


def test_cli_table_has_at_least_30_cases() -> None:
    """The table covers at least 30 distinct bad inputs."""
    assert len({c[0] for c in CLI_CASES}) == len(CLI_CASES) >= 30


def _package_env() -> dict[str, str]:
    """The environment of a child interpreter that imports the very package under test."""
    env = dict(os.environ)
    root = str(Path(hybridmap.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    return env


SUBPROCESS_CASES = [
    "missing-image",
    "grid-cells-2",
    "grid-cells-100001",
    "start-in-obstacle",
    "log-token-count",
    "out-is-file",
]


@pytest.mark.parametrize("case", SUBPROCESS_CASES)
def test_python_m_hybridmap_exits_2_without_traceback(
    case: str, files: Path, tmp_path: Path
) -> None:
    """`python -m hybridmap` (the real entry point) gives status 2 and one error line."""
    _, argv, fragments = next(c for c in CLI_CASES if c[0] == case)
    p = subprocess.run(
        [sys.executable, "-m", "hybridmap", *_argv(argv, files, tmp_path / "out")],
        capture_output=True,
        text=True,
        env=_package_env(),
        cwd=tmp_path,
        timeout=120,
    )
    assert p.returncode == 2, p.stderr
    _assert_one_error_line(p.stderr, fragments)


# -------------------------------------------------------------------------- Python API table


def _world(files: Path) -> World:
    return World.from_image(files / "room.png", size=(8.0, 6.0))


def _integrate(ranges: Any = None, pose: Any = (1.0, 1.0, 0.0), **kw: Any) -> int:
    m = HybridMap()
    r = np.full(181, 2.0) if ranges is None else ranges
    return m.integrate(r, pose, **kw)


def _with(index: int, value: float) -> np.ndarray:
    r = np.full(181, 2.0)
    r[index] = value
    return r


# (case id, call taking the files folder, exception type, fragments of the message)
API_CASES: list[tuple[str, Callable[[Path], Any], type[Exception], list[str]]] = [
    (
        "map-grid-cells-2",
        lambda d: MapConfig(grid_cells=2),
        ConfigError,
        ["grid_cells = 2", "accepted: an integer >= 3"],
    ),
    (
        "core-grid-cells-100001",
        lambda d: _core.SuperGrid(100001, 0.07),
        ValueError,
        ["grid_cells = 100001", "accepted: an integer in [3, 46340]"],
    ),
    (
        "core-window-side-huge",
        lambda d: _core.Window(46343, 0.07),
        ValueError,
        ["window side = 46343", "accepted: an odd integer in [3, 46340]"],
    ),
    (
        "map-grid-cells-100001",
        lambda d: HybridMap(MapConfig(grid_cells=100001)),
        ConfigError,
        ["grid_cells = 100001 needs about", "accepted: grid_cells <="],
    ),
    (
        "world-1e6-m-at-7-cm",
        lambda d: limits.check_world_cells(1e6, 1e6, 0.07),
        ConfigError,
        ["world size = 1e+06 x 1e+06 m", "cell_size = 0.07 m", "accepted: at most"],
    ),
    (
        "map-grid-cells-float",
        lambda d: MapConfig(grid_cells=4.0),
        ConfigError,
        ["grid_cells = 4.0", "an integer"],
    ),
    (
        "map-grid-too-small",
        lambda d: MapConfig(grid_cells=4),
        ConfigError,
        ["grid_cells = 4", "grid_cells >= 8"],
    ),
    (
        "map-cell-size-nan",
        lambda d: MapConfig(cell_size=math.nan),
        ConfigError,
        ["cell_size = nan", "finite"],
    ),
    (
        "map-cell-size-text",
        lambda d: MapConfig(cell_size="0.1"),
        ConfigError,
        ["cell_size = '0.1'", "a number"],
    ),
    ("map-p-hit", lambda d: MapConfig(p_hit=0.3), ConfigError, ["p_hit = 0.3", "(0.5, 1)"]),
    (
        "laser-range-zero",
        lambda d: LaserConfig(max_range=0.0),
        ConfigError,
        ["laser_range = 0.0", "> 0"],
    ),
    (
        "laser-range-inf",
        lambda d: LaserConfig(max_range=math.inf),
        ConfigError,
        ["laser_range = inf", "finite"],
    ),
    ("laser-beams-1", lambda d: LaserConfig(beams=1), ConfigError, ["beams = 1", ">= 2"]),
    (
        "laser-dropout-1",
        lambda d: LaserConfig(dropout=1.0),
        ConfigError,
        ["dropout = 1.0", "[0, 1)"],
    ),
    (
        "config-section-type",
        lambda d: ExplorationConfig(map=3),
        ConfigError,
        ["map = 3", "accepted: a MapConfig"],
    ),
    (
        "config-unknown-key",
        lambda d: ExplorationConfig.from_dict({"bogus": 1}),
        ConfigError,
        ["'bogus'", "accepted:"],
    ),
    (
        "config-unknown-sub-key",
        lambda d: ExplorationConfig.from_dict({"map": {"cells": 3}}),
        ConfigError,
        ["map", "'cells'", "grid_cells"],
    ),
    (
        "config-max-sim-time-nan",
        lambda d: ExplorationConfig(max_sim_time=math.nan),
        ConfigError,
        ["max_sim_time = nan"],
    ),
    (
        "config-vfh-memory-not-bool",
        lambda d: ExplorationConfig(vfh_memory="yes"),  # type: ignore[arg-type]
        ConfigError,
        ["vfh_memory = 'yes'", "True or False"],
    ),
    (
        "config-cell-above-range",
        lambda d: ExplorationConfig(map=MapConfig(cell_size=0.2), laser=LaserConfig(max_range=0.1)),
        ConfigError,
        ["cell_size = 0.2", "smaller than the laser range"],
    ),
    (
        "world-missing-file",
        lambda d: World.from_image(d / "nothere.png", size=(8, 6)),
        WorldError,
        ["nothere.png", "does not exist"],
    ),
    (
        "world-not-image",
        lambda d: World.from_image(d / "text.png", size=(8, 6)),
        WorldError,
        ["not a readable image"],
    ),
    (
        "world-1x1",
        lambda d: World.from_image(d / "one.png", size=(8, 6)),
        WorldError,
        ["1 x 1 pixels"],
    ),
    (
        "world-all-black",
        lambda d: World.from_image(d / "black.png", size=(8, 6)),
        WorldError,
        ["no free space"],
    ),
    (
        "world-array-all-black",
        lambda d: World.from_array(np.ones((10, 10)), resolution=0.1),
        WorldError,
        ["no free space"],
    ),
    (
        "world-size-nan",
        lambda d: World.from_image(d / "room.png", size=(math.nan, 6)),
        WorldError,
        ["size = (nan, 6)", "> 0"],
    ),
    (
        "world-resolution-negative",
        lambda d: World.from_image(d / "room.png", resolution=-0.05),
        WorldError,
        ["resolution = -0.05"],
    ),
    (
        "world-yaml-missing-keys",
        lambda d: World.from_yaml(d / "missing_keys.yaml"),
        WorldError,
        ["lacks key(s)", "origin"],
    ),
    (
        "world-yaml-missing-image",
        lambda d: World.from_yaml(d / "no_image.yaml"),
        WorldError,
        ["nothere.png", "does not exist"],
    ),
    ("world-load-int", lambda d: World.load(3), WorldError, ["world 3 is invalid", "accepted"]),
    (
        "explore-start-obstacle",
        lambda d: explore(_world(d), ExplorationConfig(max_sim_time=1), start=(0.05, 0.05, 0.0)),
        ConfigError,
        ["start = (0.05, 0.05)", "inside an obstacle"],
    ),
    (
        "explore-start-outside",
        lambda d: explore(_world(d), ExplorationConfig(max_sim_time=1), start=(-3.0, 1.0, 0.0)),
        ConfigError,
        ["start = (-3, 1)", "outside the world"],
    ),
    (
        "explore-start-nan",
        lambda d: explore(_world(d), ExplorationConfig(max_sim_time=1), start=(1.0, math.nan, 0.0)),
        ConfigError,
        ["start = (1.0, nan, 0.0)", "finite"],
    ),
    (
        "explore-seed-negative",
        lambda d: explore(_world(d), ExplorationConfig(max_sim_time=1), seed=-2),
        ConfigError,
        ["seed = -2"],
    ),
    (
        "scan-nan-range",
        lambda d: _integrate(_with(5, math.nan)),
        ValueError,
        ["beam 5 range = nan", "accepted: a finite range > 0"],
    ),
    (
        "scan-inf-range",
        lambda d: _integrate(_with(7, math.inf)),
        ValueError,
        ["beam 7 range = inf", "accepted"],
    ),
    (
        "scan-negative-range",
        lambda d: _integrate(_with(0, -1.0)),
        ValueError,
        ["beam 0 range = -1", "accepted"],
    ),
    (
        "scan-zero-range",
        lambda d: _integrate(_with(180, 0.0)),
        ValueError,
        ["beam 180 range = 0", "accepted"],
    ),
    (
        "scan-length-mismatch",
        lambda d: _integrate(np.full(10, 2.0)),
        ValueError,
        ["10 ranges for 181 beam angles", "one range per beam"],
    ),
    ("scan-2d-ranges", lambda d: _integrate(np.ones((2, 181))), ValueError, ["1-D arrays", "2-D"]),
    (
        "scan-nan-angle",
        lambda d: _integrate(np.ones(3), angles=np.array([0.0, math.nan, 1.0])),
        ValueError,
        ["beam 1 angle = nan"],
    ),
    (
        "pose-nan",
        lambda d: _integrate(pose=(math.nan, 0.0, 0.0)),
        ValueError,
        ["pose = (nan, 0, 0)", "accepted: finite"],
    ),
    (
        "pose-inf-theta",
        lambda d: _integrate(pose=(0.0, 0.0, math.inf)),
        ValueError,
        ["pose = (0, 0, inf)", "accepted"],
    ),
    (
        "pose-two-values",
        lambda d: _integrate(pose=(0.0, 0.0)),
        ValueError,
        ["pose has 2 values", "(x, y, theta)"],
    ),
    (
        "pose-far-outside",
        lambda d: _integrate(pose=(1e300, 0.0, 0.0)),
        ValueError,
        ["pose = (1e+300, 0)", "outside the map", "accepted"],
    ),
    (
        "max-range-huge",
        lambda d: _integrate(np.full(181, 100.0), max_range=1e12),
        ValueError,
        ["max_range = 1e+12", "accepted"],
    ),
    (
        "max-range-zero",
        lambda d: _integrate(max_range=0.0),
        ValueError,
        ["max_range = 0", "accepted"],
    ),
    (
        "dense-pose-far",
        lambda d: _core.DenseGrid().integrate((0.0, -1e18, 0.0), np.ones(3), np.zeros(3), 4.0),
        ValueError,
        ["outside the map"],
    ),
    (
        "core-supergrid-2",
        lambda d: _core.SuperGrid(2, 0.07),
        ValueError,
        ["grid_cells = 2", "accepted: an integer in [3, 46340]"],
    ),
    (
        "core-window-even",
        lambda d: _core.Window(4, 0.07),
        ValueError,
        ["window side = 4", "odd integer"],
    ),
    (
        "core-min-side-huge",
        lambda d: _core.Window.min_side(1e300, 0.07),
        ValueError,
        ["max_range = 1e+300", "accepted"],
    ),
    (
        "core-sensor-model",
        lambda d: _core.SensorModel(0.3),
        ValueError,
        ["p_hit = 0.3", "accepted"],
    ),
    (
        "map-file-missing",
        lambda d: HybridMap.load(d / "nothere.hmap"),
        MapFileError,
        ["nothere.hmap", "does not exist"],
    ),
    (
        "map-file-not-a-map",
        lambda d: HybridMap.load(d / "room.png"),
        MapFileError,
        ["room.png", "not a hybridmap file"],
    ),
    (
        "log-empty",
        lambda d: read_carmen(d / "empty.log"),
        LogFormatError,
        ["empty.log", "no FLASER lines"],
    ),
    (
        "log-token-count",
        lambda d: read_carmen(d / "tokens.log"),
        LogFormatError,
        ["tokens.log:1", "expected 14 for n = 3"],
    ),
]


@pytest.mark.parametrize(
    ("call", "exc", "fragments"), [c[1:] for c in API_CASES], ids=[c[0] for c in API_CASES]
)
def test_api_bad_value_raises_typed_error_naming_it(
    call: Callable[[Path], Any], exc: type[Exception], fragments: list[str], files: Path
) -> None:
    """Each bad argument raises the documented ValueError subclass, naming the value."""
    with pytest.raises(exc) as info:
        call(files)
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"


def test_api_table_has_at_least_30_cases() -> None:
    """The Python/C++ table covers at least 30 distinct bad inputs."""
    assert len({c[0] for c in API_CASES}) == len(API_CASES) >= 30


def test_invalid_ranges_are_dropped_when_asked() -> None:
    """With drop_invalid=True, NaN/inf/zero/negative beams are skipped and the rest are used."""
    r = np.full(181, 2.0)
    r[[3, 50, 100, 170]] = [math.nan, math.inf, 0.0, -1.0]
    m = HybridMap()
    assert m.integrate(r, (1.0, 1.0, 0.0), drop_invalid=True) == 177
    ref = HybridMap()
    ok = np.ones(181, bool)
    ok[[3, 50, 100, 170]] = False
    ref.integrate(r[ok], (1.0, 1.0, 0.0), angles=ref.angles[ok])
    assert np.array_equal(m.dense()[0], ref.dense()[0])


def test_rejected_scan_leaves_the_map_unchanged() -> None:
    """A scan rejected for a bad beam changes no cell (validation precedes any update)."""
    m = HybridMap()
    m.integrate(np.full(181, 2.0), (1.0, 1.0, 0.0))
    before = {k: m.grid_array(k).copy() for k in m.supergrid.keys()}
    with pytest.raises(ValueError):
        m.integrate(_with(90, math.nan), (3.0, 3.0, 1.0))
    assert sorted(before) == m.supergrid.keys()
    assert all(np.array_equal(before[k], m.grid_array(k)) for k in before)


# ------------------------------------------------------------------------------ memory caps


def test_a_run_that_fits_in_memory_passes_the_caps() -> None:
    """The caps refuse only what cannot fit: a 25 x 20 m world and 49-cell grids pass."""
    limits.check_world_cells(25.0, 20.0, 0.07)
    limits.check_grid(49, _core.Window.min_side(4.0, 0.07))
    assert limits.available_memory() > 0


def test_the_world_cap_names_the_largest_world_that_fits() -> None:
    """With 1 GB free, a world of 1 GB / 96 B cells fits and the message says so."""
    gb = 10**9
    side_m = math.sqrt(gb // limits.MAP_BYTES_PER_CELL) * 0.07
    limits.check_world_cells(side_m * 0.9, side_m * 0.9, 0.07, available=gb)
    with pytest.raises(
        ConfigError, match=rf"accepted: at most 1.04e\+07 cells \(e.g. {side_m:.0f} x"
    ):
        limits.check_world_cells(side_m * 1.1, side_m * 1.1, 0.07, available=gb)


def test_a_raster_beyond_free_memory_is_refused_before_it_is_decoded(
    files: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A world image of more pixels than the free memory holds is a WorldError naming its
    size and the most pixels accepted (here 10 kB free: 416 pixels)."""
    monkeypatch.setattr(limits, "available_memory", lambda: 10_000)
    with pytest.raises(WorldError, match=r"is 160 x 120 pixels .* accepted: at most 416 pixels"):
        World.from_image(files / "room.png", size=(8.0, 6.0))
    with pytest.raises(WorldError, match=r"occupancy is 30 x 20 pixels"):
        World.from_array(np.zeros((20, 30), dtype=bool), resolution=0.05)


def test_cli_refuses_a_raster_beyond_free_memory_with_one_line(
    files: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """On the command line the raster cap is exit 2 and one error line."""
    monkeypatch.setattr(limits, "available_memory", lambda: 10_000)
    rc = cli.main(_argv(["explore", "{d}/room.png", "--size", "8", "6"], files, tmp_path / "out"))
    assert rc == 2
    _assert_one_error_line(capsys.readouterr().err, ["160 x 120 pixels", "accepted: at most"])
