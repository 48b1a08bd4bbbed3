"""Shared fixtures: where the test data lives (tests/data, copied into the repository with its
source and licence in tests/data/README.md; nothing is read from outside the clone)."""

from __future__ import annotations

from pathlib import Path

import pytest

DATA_DIR = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="session")
def worlds_dir() -> Path:
    """Test worlds (see tests/data/README.md)."""
    return DATA_DIR / "worlds"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """Real sensor data, e.g. aces-corrected.log.gz."""
    return DATA_DIR / "logs"
