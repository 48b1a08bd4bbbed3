"""Command-line flags generated from the config dataclasses (every default written once).

Each leaf field of a config dataclass (:class:`~hybridmap.config.ExplorationConfig` and its nested
sections) becomes one argparse option whose default, help, metavar and choices come from the
field (:func:`hybridmap.config.option`). The option's ``dest`` is the field's dotted path
(``"laser.max_range"``; ``"mapper"`` at the top level), which :func:`config_from_args` reads back
into a validated config.

Flag names:

* top-level fields and fields of a ``"flat"`` section: ``--FIELD`` with dashes for underscores
  (``map.cell_size`` -> ``--cell-size``), unless the field names its own flag
  (``laser.max_range`` -> ``--laser-range``, with ``--max-range`` accepted as an alias);
* fields of a ``"prefixed"`` section -- the default for a nested dataclass whose field carries no
  ``"flags"`` metadata, e.g. expert tuning constants -- get ``--SECTION.FIELD``
  (``tuning.stuck_budget`` -> ``--tuning.stuck-budget``), so they never collide with the everyday
  flags; nested prefixed sections chain their names (``--tuning.inner.field``);
* a ``"none"`` section, and a field with ``cli=False``, have no flag.

Types follow the default: bool -> ``--NAME`` / ``--no-NAME``; int and float -> a parser whose
error names the flag and what it accepts; str -> the string, limited to the field's choices.
A default of any other type needs ``cli=False`` (a TypeError says so when the parser is built).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .config import SECTION_FLAG_MODES, ExplorationConfig

__all__ = [
    "ConfigFlag",
    "add_config_arguments",
    "config_flags",
    "config_from_args",
    "finite_float",
    "flag_used",
    "integer",
]

# The namespace attribute where the spelling a user typed for each config flag is kept.
_TYPED = "_config_flags_typed"


@dataclass(frozen=True)
class ConfigFlag:
    """One config field's command-line option."""

    path: str  # dotted field path, also the argparse dest: "laser.max_range"
    flag: str  # "--laser-range"
    aliases: tuple[str, ...]
    default: Any
    help: str
    metavar: str | None
    choices: tuple[str, ...] | None
    section: str  # dotted section path, "" for a top-level field


def finite_float(name: str) -> Callable[[str], float]:
    """An argparse type: a finite float, else an error naming ``name`` and what is accepted."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: a number"
            ) from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: a finite number"
            )
        return v

    return parse


def integer(name: str) -> Callable[[str], int]:
    """An argparse type: an integer, else an error naming ``name``."""

    def parse(text: str) -> int:
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} is invalid; accepted: an integer"
            ) from None

    return parse


def config_flags(
    base: Any = None,
    *,
    sections: Sequence[str] | None = None,
    only: Sequence[str] | None = None,
) -> list[ConfigFlag]:
    """The flags of ``base`` (a config dataclass instance, default ``ExplorationConfig()``), in
    field order, sections where they sit. With ``sections`` (dotted section paths, ``""`` for the
    top-level fields) and/or ``only`` (dotted field paths), just the flags they select."""
    root = ExplorationConfig() if base is None else base
    out: list[ConfigFlag] = []
    _walk(root, "", "flat", out)
    if sections is None and only is None:
        return out
    want_sections, want_paths = set(sections or ()), set(only or ())
    known = {f.path for f in out} | {f.section for f in out}
    unknown = sorted((want_sections | want_paths) - known)
    if unknown:
        raise ValueError(f"unknown config section(s) or field(s): {', '.join(unknown)}")
    return [f for f in out if f.section in want_sections or f.path in want_paths]


def _walk(obj: Any, prefix: str, mode: str, out: list[ConfigFlag]) -> None:
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        path = f"{prefix}.{f.name}" if prefix else f.name
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            sub_mode = f.metadata.get("flags", "prefixed")
            if sub_mode not in SECTION_FLAG_MODES:
                raise ValueError(f"section {path!r} has flags = {sub_mode!r}")
            if sub_mode != "none":
                _walk(value, path, sub_mode, out)
            continue
        if not f.metadata.get("cli", True):
            continue
        if not isinstance(value, (bool, int, float, str)):
            raise TypeError(
                f"config field {path!r} has a default of type {type(value).__name__}; a flag "
                "needs bool, int, float or str: give the field cli=False"
            )
        dashed = f.name.replace("_", "-")
        name = f.metadata.get("flag") or (
            f"--{prefix}.{dashed}" if mode == "prefixed" else f"--{dashed}"
        )
        out.append(
            ConfigFlag(
                path=path,
                flag=name,
                aliases=tuple(f.metadata.get("aliases", ())),
                default=value,
                help=f.metadata.get("help", f.name.replace("_", " ")),
                metavar=f.metadata.get("metavar"),
                choices=f.metadata.get("choices"),
                section=prefix,
            )
        )


class _StoreTyped(argparse.Action):
    """Convert and store the value, remembering the spelling used (``--max-range`` or
    ``--laser-range``), so errors name the flag as the user typed it."""

    def __init__(
        self, *args: Any, parse: Callable[[str], Callable[[str], Any]] | None = None, **kw: Any
    ) -> None:
        super().__init__(*args, **kw)
        self.parse = parse  # flag name -> converter whose error names that flag

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        typed = option_string or self.option_strings[0]
        if self.parse is not None:
            try:
                values = self.parse(typed)(values)
            except argparse.ArgumentTypeError as e:
                raise argparse.ArgumentError(self, str(e)) from None
        setattr(namespace, self.dest, values)
        vars(namespace).setdefault(_TYPED, {})[self.dest] = typed


def add_config_arguments(
    parser: argparse.ArgumentParser,
    base: Any = None,
    *,
    sections: Sequence[str] | None = None,
    only: Sequence[str] | None = None,
) -> list[ConfigFlag]:
    """Add the config flags (see :func:`config_flags`) to ``parser``, one argument group per
    section; their defaults are ``base``'s values. Returns the flags added."""
    flags = config_flags(base, sections=sections, only=only)
    groups: dict[str, Any] = {}
    for f in flags:
        if f.section not in groups:
            title = f"{f.section} options" if f.section else "exploration options"
            groups[f.section] = parser.add_argument_group(title)
        _add_one(groups[f.section], f)
    return flags


def _add_one(group: Any, f: ConfigFlag) -> None:
    names = (f.flag, *f.aliases)
    if isinstance(f.default, bool):
        action = group.add_argument(
            *names, dest=f.path, action=argparse.BooleanOptionalAction, default=f.default,
            help=f.help,
        )  # fmt: skip
    else:
        parse: Callable[[str], Callable[[str], Any]] | None
        if isinstance(f.default, int):
            parse, metavar = integer, f.metavar or "N"
        elif isinstance(f.default, float):
            parse, metavar = finite_float, f.metavar or "X"
        else:
            parse, metavar = None, f.metavar or ("|".join(f.choices) if f.choices else "TEXT")
        action = group.add_argument(
            *names, dest=f.path, default=f.default, choices=f.choices,
            metavar=None if f.choices and not f.metavar else metavar, help=f.help,
            action=_StoreTyped, parse=parse,
        )  # fmt: skip
    if action.help is not None and "%(default)" not in action.help:
        action.help += " (default: %(default)s)"


def config_from_args(ns: argparse.Namespace, base: Any = None) -> Any:
    """``base`` (default ``ExplorationConfig()``) with every config flag present in ``ns``
    applied, built section by section so each dataclass validates itself (ConfigError)."""
    root = ExplorationConfig() if base is None else base
    changes = {f.path: getattr(ns, f.path) for f in config_flags(root) if hasattr(ns, f.path)}
    return _replace_nested(root, changes)


def _replace_nested(obj: Any, changes: dict[str, Any]) -> Any:
    direct: dict[str, Any] = {}
    nested: dict[str, dict[str, Any]] = {}
    for path, value in changes.items():
        head, _, rest = path.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            direct[head] = value
    for name, sub in nested.items():
        direct[name] = _replace_nested(getattr(obj, name), sub)
    return dataclasses.replace(obj, **direct) if direct else obj


def flag_used(ns: argparse.Namespace, flag: ConfigFlag | str) -> str:
    """The spelling the user typed for a config flag (``--max-range`` for the alias), else its
    primary name. ``flag`` is a ConfigFlag or a dotted field path."""
    path = flag.path if isinstance(flag, ConfigFlag) else flag
    typed = vars(ns).get(_TYPED, {})
    if path in typed:
        return str(typed[path])
    if isinstance(flag, ConfigFlag):
        return flag.flag
    for f in config_flags():
        if f.path == path:
            return f.flag
    raise ValueError(f"{path!r} is not a config field with a flag")
