"""The package keeps its functions short (STYLE: at most 80 lines each).

The allowlist names the functions still over the limit in the modules being refactored; an entry
goes when its function is split, and a new long function anywhere fails this test.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "hybridmap"
MAX_LINES = 80

#: (file, qualified function name) over MAX_LINES today, in files under refactoring.
ALLOWED: set[tuple[str, str]] = set()


def _functions(tree: ast.AST, prefix: str = "") -> list[tuple[str, ast.AST]]:
    out: list[tuple[str, ast.AST]] = []
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            name = f"{prefix}{node.name}"
            out.append((name, node))
            out += _functions(node, f"{name}.")
        elif isinstance(node, ast.ClassDef):
            out += _functions(node, f"{prefix}{node.name}.")
    return out


def _long_functions() -> dict[tuple[str, str], int]:
    """(file, qualified name) -> lines, for every function longer than MAX_LINES (decorators
    and docstring included)."""
    found: dict[tuple[str, str], int] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for name, node in _functions(tree):
            first = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
            length = int(getattr(node, "end_lineno", node.lineno)) - first + 1
            if length > MAX_LINES:
                found[(path.relative_to(PACKAGE).as_posix(), name)] = length
    return found


def test_the_package_is_found() -> None:
    """The scan reads the real package (a wrong path would pass vacuously)."""
    assert (PACKAGE / "__init__.py").is_file() and len(list(PACKAGE.glob("*.py"))) > 10


def test_no_function_is_longer_than_80_lines_outside_the_allowlist() -> None:
    """Every function of python/hybridmap is at most 80 lines, except the allowlisted ones."""
    over = {k: n for k, n in _long_functions().items() if k not in ALLOWED}
    assert over == {}, f"functions over {MAX_LINES} lines: {over}"


def test_the_allowlist_holds_only_functions_that_are_still_long() -> None:
    """An allowlist entry whose function got short (or was removed) must be dropped."""
    stale = ALLOWED - set(_long_functions())
    assert stale == set(), f"drop these from ALLOWED: {sorted(stale)}"
