"""The README's Python code blocks run as written (from a clone's root, writing under tmp_path)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"^```python\n(.*?)^```$", README.read_text(encoding="utf-8"), re.S | re.M)


def test_the_readme_has_python_blocks() -> None:
    assert python_blocks(), "README.md has no ```python block"


@pytest.mark.parametrize("index", range(len(python_blocks())))
def test_readme_python_block_runs(
    index: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The examples name data as a clone has it (tests/data/...) and write relative paths: run
    # them with the data paths made absolute and the working directory in tmp_path.
    code = python_blocks()[index].replace('"tests/data/', f'"{ROOT.as_posix()}/tests/data/')
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "__readme__"}
    exec(compile(code, f"README.md python block {index}", "exec"), namespace)
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    if "result.save(" in code:
        assert written, "the example saved nothing"
