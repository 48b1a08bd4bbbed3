"""The installed package: imports, console script, `python -m`, stubs that mirror the core."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import hybridmap
from hybridmap import _core


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(hybridmap.__file__).resolve().parents[1])
    return env


def test_public_api_is_exported() -> None:
    for name in ("World", "ExplorationConfig", "explore", "HybridMap", "Result", "TopologicalMap"):
        assert name in hybridmap.__all__
        assert hasattr(hybridmap, name)


def test_help_lists_the_commands() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hybridmap", "--help"],
        capture_output=True,
        text=True,
        env=_env(),
        check=True,
    ).stdout
    for cmd in ("explore", "map-log", "sweep"):
        assert cmd in out
    explore = subprocess.run(
        [sys.executable, "-m", "hybridmap", "explore", "--help"],
        capture_output=True,
        text=True,
        env=_env(),
        check=True,
    ).stdout
    for flag in (
        "--size",
        "--resolution",
        "--start",
        "--mapper",
        "--grid-cells",
        "--cell-size",
        "--laser-range",
        "--seed",
        "--max-sim-time",
        "--out",
        "--no-progress",
    ):
        assert flag in explore


def test_stubs_mirror_the_compiled_core() -> None:
    stub = Path(hybridmap.__file__).with_name("_core.pyi")
    assert stub.is_file()
    tree = ast.parse(stub.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public <= declared, f"missing from _core.pyi: {sorted(public - declared)}"
    assert Path(hybridmap.__file__).with_name("py.typed").is_file()


def test_grid_arrays_are_zero_copy_views_of_the_map() -> None:
    m = hybridmap.HybridMap()
    m.supergrid.set((3, 4), 1.5)
    view = m.grid_array((0, 0))
    assert view[4, 3] == 1.5
    view[4, 5] = -0.25  # a write through the view is a write to the map
    assert m.supergrid.get((5, 4)) == -0.25
    assert not view.flags.owndata
