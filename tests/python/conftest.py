"""Shared fixtures: where the test data of ../shared lives."""

from __future__ import annotations

from pathlib import Path

import pytest

SHARED_DIR = Path(__file__).resolve().parents[3] / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The project's shared folder (worlds, data, paper)."""
    return SHARED_DIR


@pytest.fixture(scope="session")
def worlds_dir(shared_dir: Path) -> Path:
    """Test worlds (see worlds/README.md)."""
    return shared_dir / "worlds"


@pytest.fixture(scope="session")
def data_dir(shared_dir: Path) -> Path:
    """Real sensor data, e.g. aces-corrected.log.gz."""
    return shared_dir / "data"
