"""Command-line flags generated from the config dataclasses (hybridmap.flags)."""

from __future__ import annotations

import argparse
import dataclasses
import re
from pathlib import Path
from typing import Any

import pytest

from hybridmap import __version__
from hybridmap._version import package_version
from hybridmap.cli import build_parser, main
from hybridmap.cli_common import recorded_base_config
from hybridmap.config import (
    RECORDED_MAX_RANGE,
    ConfigError,
    ExplorationConfig,
    option,
    section,
)
from hybridmap.flags import (
    add_config_arguments,
    config_flags,
    config_from_args,
    flag_used,
)

REPO = Path(__file__).resolve().parents[2]


def _parse(*argv: str) -> argparse.Namespace:
    return build_parser().parse_args(list(argv))


def _leaf_paths(obj: Any, prefix: str = "") -> list[str]:
    out: list[str] = []
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            out += _leaf_paths(v, f"{path}.")
        else:
            out.append(path)
    return out


def _get(cfg: Any, path: str) -> Any:
    for part in path.split("."):
        cfg = getattr(cfg, part)
    return cfg


def test_every_config_field_has_an_explore_flag() -> None:
    """Each leaf field of ExplorationConfig is one flag of `explore`, with a help text."""
    flags = config_flags()
    assert [f.path for f in flags] == _leaf_paths(ExplorationConfig())
    assert all(f.help and f.help != f.path.replace("_", " ") for f in flags)


def test_flag_names_are_unique() -> None:
    """No two config fields share a flag or an alias."""
    names = [n for f in config_flags() for n in (f.flag, *f.aliases)]
    assert len(names) == len(set(names))


def test_explore_defaults_are_the_dataclass_defaults() -> None:
    """`explore` with no option builds exactly ExplorationConfig()."""
    assert config_from_args(_parse("explore")) == ExplorationConfig()


def test_the_historical_flags_keep_their_meaning() -> None:
    """The hand-written flags of before set the same fields."""
    a = _parse(
        "explore", "--mapper", "global", "--grid-cells", "31", "--cell-size", "0.1",
        "--laser-range", "5", "--noise", "0.02", "--dropout", "0.1", "--max-sim-time", "60",
    )  # fmt: skip
    cfg = config_from_args(a)
    assert (cfg.mapper, cfg.map.grid_cells, cfg.map.cell_size) == ("global", 31, 0.1)
    assert (cfg.laser.max_range, cfg.laser.noise_sigma, cfg.laser.dropout) == (5.0, 0.02, 0.1)
    assert cfg.max_sim_time == 60.0


def _candidates(default: Any) -> list[Any]:
    if isinstance(default, bool):
        return [not default]
    if isinstance(default, int):
        return [default + 1, default + 2]
    if isinstance(default, float):
        return [default * 0.9, default * 1.1, 0.05] if default else [0.05]
    return []


@pytest.mark.parametrize("flag", config_flags(), ids=lambda f: f.flag)
def test_each_flag_sets_its_field_and_nothing_else(flag: Any) -> None:
    """A flag's value lands in its own field; every other field keeps its default."""
    base = ExplorationConfig()
    values = [c for c in (flag.choices or ()) if c != flag.default] or _candidates(flag.default)
    for value in values:
        if isinstance(value, bool):
            argv = [flag.flag if value else "--no-" + flag.flag[2:]]
        else:
            argv = [flag.flag, repr(value) if isinstance(value, float) else str(value)]
        try:
            cfg = config_from_args(_parse("explore", *argv))
        except ConfigError:
            continue  # not a valid value for this field: try the next one
        assert _get(cfg, flag.path) == value
        changed = [p for p in _leaf_paths(base) if _get(cfg, p) != _get(base, p)]
        assert changed == [flag.path]
        return
    pytest.fail(f"no candidate value was accepted for {flag.flag}: {values}")


def test_map_log_takes_the_range_by_both_names_with_its_own_default() -> None:
    """map-log: --laser-range and --max-range set the same field; default 8 m, explore 4 m."""
    assert getattr(_parse("map-log", "x.log"), "laser.max_range") == RECORDED_MAX_RANGE
    assert getattr(_parse("explore"), "laser.max_range") == ExplorationConfig().laser.max_range
    for name in ("--laser-range", "--max-range"):
        a = _parse("map-log", "x.log", name, "3")
        cfg = config_from_args(a, recorded_base_config())
        assert cfg.laser.max_range == 3.0 and flag_used(a, "laser.max_range") == name
    assert flag_used(_parse("map-log", "x.log"), "laser.max_range") == "--laser-range"


def _help(command: str, capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    assert e.value.code == 0
    return " ".join(capsys.readouterr().out.split())


def test_map_log_has_only_its_config_flags(capsys: pytest.CaptureFixture[str]) -> None:
    """map-log offers the cell size, grid cells and range, no robot or exploration flags."""
    text = _help("map-log", capsys)
    assert "--cell-size" in text and "--grid-cells" in text and "--max-range" in text
    assert "--robot-radius" not in text and "--mapper" not in text


def test_help_shows_every_default(capsys: pytest.CaptureFixture[str]) -> None:
    """`explore --help` names each config flag with its default."""
    text = _help("explore", capsys)
    for f in config_flags():
        assert f.flag in text and f"{f.help} (default: {f.default})" in text


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--p-hit", "2"], "p_hit = 2.0"),
        (["--beams", "x"], "--beams = 'x'"),
        (["--planner-algorithm", "bfs"], "'bfs'"),
        (["--frontier-min-size", "0"], "frontier_min_size = 0"),
    ],
)
def test_a_bad_generated_flag_exits_2_with_one_line(
    argv: list[str], fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A bad value of a generated flag: exit 2, one line naming it."""
    assert main(["explore", *argv, "--out", str(tmp_path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and fragment in err and err.count("\n") == 1


# ------------------------------------------------------------------ nested sections, generically


@dataclasses.dataclass(frozen=True)
class _Inner:
    depth: int = option(2, "an inner constant")


@dataclasses.dataclass(frozen=True)
class _Tuning:
    stuck_budget: int = option(6, "a budget")
    turn_fraction: float = dataclasses.field(default=0.8)  # no metadata at all
    inner: _Inner = dataclasses.field(default_factory=_Inner)
    hidden: float = option(1.0, "not on the command line", cli=False)

    def __post_init__(self) -> None:
        if self.stuck_budget < 1:
            raise ConfigError(f"stuck_budget = {self.stuck_budget} is invalid; accepted: >= 1")


@dataclasses.dataclass(frozen=True)
class _Flat:
    width: float = option(1.5, "a width", metavar="M")


@dataclasses.dataclass(frozen=True)
class _Config:
    tuning: _Tuning = dataclasses.field(default_factory=_Tuning)  # no metadata: prefixed
    flat: _Flat = section(_Flat, flags="flat")
    secret: _Flat = section(_Flat, flags="none")
    mode: str = option("a", "a mode", choices=("a", "b"))


def test_a_nested_section_without_metadata_gets_prefixed_flags() -> None:
    """Fields of an undecorated section are --SECTION.FIELD (nested ones chained); flat
    sections --FIELD; 'none' sections and cli=False fields have none."""
    names = {f.path: f.flag for f in config_flags(_Config())}
    assert names == {
        "tuning.stuck_budget": "--tuning.stuck-budget",
        "tuning.turn_fraction": "--tuning.turn-fraction",
        "tuning.inner.depth": "--tuning.inner.depth",
        "flat.width": "--width",
        "mode": "--mode",
    }


def test_nested_sections_are_built_and_validated_from_the_arguments() -> None:
    """config_from_args rebuilds each nested dataclass; its own check raises ConfigError."""
    p = argparse.ArgumentParser()
    add_config_arguments(p, _Config())
    cfg = config_from_args(
        p.parse_args(["--tuning.stuck-budget", "9", "--tuning.inner.depth", "4", "--width", "2"]),
        _Config(),
    )
    assert cfg == _Config(tuning=_Tuning(stuck_budget=9, inner=_Inner(depth=4)), flat=_Flat(2.0))
    with pytest.raises(ConfigError, match="stuck_budget = 0"):
        config_from_args(p.parse_args(["--tuning.stuck-budget", "0"]), _Config())


def test_a_section_selection_adds_only_its_flags() -> None:
    """sections= and only= select flags by section and by field path."""
    assert [f.path for f in config_flags(sections=["laser"])] == [
        "laser.beams", "laser.fov_deg", "laser.max_range", "laser.noise_sigma", "laser.dropout",
    ]  # fmt: skip
    assert [f.path for f in config_flags(only=["dt"], sections=["robot"])] == [
        "robot.radius", "robot.v_max", "robot.w_max_deg", "dt",
    ]  # fmt: skip
    with pytest.raises(ValueError, match="nosuch"):
        config_flags(sections=["nosuch"])


def test_a_field_type_without_a_flag_form_is_refused() -> None:
    """A default that is not bool/int/float/str needs cli=False: the generator says so."""

    @dataclasses.dataclass(frozen=True)
    class Bad:
        pair: tuple[int, int] = (1, 2)

    with pytest.raises(TypeError, match="pair.*cli=False"):
        config_flags(Bad())


# ------------------------------------------------------------------ version


def test_the_version_is_the_one_in_cmakelists(capsys: pytest.CaptureFixture[str]) -> None:
    """hybridmap --version, __version__, the metadata and _core all say CMakeLists' version."""
    from hybridmap import _core

    text = (REPO / "CMakeLists.txt").read_text()
    m = re.search(r"project\(hybridmap VERSION ([0-9][0-9.]*)", text)
    assert m is not None
    assert package_version() == __version__ == _core.__version__ == m.group(1)
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"hybridmap {m.group(1)}\n"


@pytest.mark.parametrize("name", ["--laser-range", "--max-range"])
def test_a_bad_range_names_the_spelling_typed(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """map-log: a bad range (text, or not above the cell size) names the flag as typed."""
    for value, fragment in (("abc", f"{name} = 'abc'"), ("0.05", f"{name} = 0.05")):
        assert main(["map-log", "x.log", name, value, "--out", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("hybridmap: error: ") and fragment in err and err.count("\n") == 1
