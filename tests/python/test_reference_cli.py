"""`--reference octomap` on `explore` and `map-log`: OctoMap fed the same scans (issue 5)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hybridmap.cli import main
from hybridmap.logmap import map_log
from hybridmap.reference import LABELS, attach_octomap_reference

LOG = "aces-corrected.log.gz"
BT_MAGIC = b"# Octomap OcTree binary file"


@pytest.fixture(scope="module")
def log_run(
    data_dir: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("maplog_ref")
    assert (
        main(
            [
                "map-log",
                str(data_dir / LOG),
                "--out",
                str(out),
                "--no-progress",
                "--reference",
                "octomap",
            ]
        )
        == 0
    )
    return out, json.loads((out / "stats.json").read_text())


@pytest.fixture(scope="module")
def explore_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("explore_ref")
    args = [
        "explore",
        "office",
        "--max-sim-time",
        "20",
        "--out",
        str(out),
        "--no-progress",
        "--reference",
        "octomap",
    ]
    assert main(args) == 0
    return out, json.loads((out / "stats.json").read_text())


def _check_block(out: Path, stats: dict[str, Any]) -> dict[str, Any]:
    ref = stats["reference"]
    assert ref["labels"] == list(LABELS) == ["free", "occupied", "unknown"]
    confusion = np.asarray(ref["confusion"])
    assert confusion.shape == (3, 3)
    assert confusion.sum() == ref["cells_compared"] > 0  # the union of what either observed
    assert np.trace(confusion) == ref["agreements"]
    assert ref["agreement"] == pytest.approx(ref["agreements"] / ref["cells_compared"])
    for key in ("time_per_scan_s", "memory_bytes"):
        assert set(ref[key]) == {"hybrid", "octomap"}
        assert all(v > 0 for v in ref[key].values())
    assert ref["scans"] > 0
    assert (out / "octomap.bt").read_bytes().startswith(BT_MAGIC)
    assert (out / "reference.png").stat().st_size > 0
    assert {"octomap.bt", "reference.png"} <= set(stats["files"])
    return ref


def _off_construction_share(ref: dict[str, Any]) -> float:
    """Share of compared cells on which the maps disagree other than by construction.

    The two maps get the very same rays; they differ by construction at the end cell of a
    no-return beam, which the window marks free and OctoMap leaves untouched (hybrid free,
    OctoMap unknown)."""
    c = np.asarray(ref["confusion"])
    return float(ref["disagreements"] - c[0, 2]) / ref["cells_compared"]


def test_map_log_reference_block_files_and_agreement(log_run: tuple[Path, dict[str, Any]]) -> None:
    out, stats = log_run
    ref = _check_block(out, stats)
    assert ref["scans"] == stats["scans"] == 440
    # Same poses, ranges, angles, cap, cell lattice and sensor model: the states differ at
    # no-return end cells and where the hybrid map's 8-connected line walk skips a cell that a
    # long beam only grazes at a corner (OctoMap's exact traversal marks it free). Measured
    # 0.974 on this log at 8 m (those grazed cells are 2.5 % of the compared cells); feeding
    # OctoMap the beams 0.5 degree off, or the poses one cell off, drops it to about 0.92 / 0.89,
    # so 0.96 still tells "the same rays" from any frame or angle mistake.
    assert ref["agreement"] > 0.96
    assert _off_construction_share(ref) < 0.035


def test_explore_reference_block_files_and_agreement(
    explore_run: tuple[Path, dict[str, Any]],
) -> None:
    out, stats = explore_run
    ref = _check_block(out, stats)
    # A 20 s run at a 4 m cap in a large office: most beams are no-returns and the ring of their
    # end cells weighs ~1 % (measured agreement 0.991 after 20 s). Other disagreements are the
    # corner cells a beam only grazes (as on the log below): measured 0.1-0.3 % of the compared
    # cells, depending on the path driven; a frame or angle mistake makes it several per cent.
    assert ref["agreement"] > 0.97
    assert _off_construction_share(ref) < 0.006


def test_without_reference_no_octomap_files_are_written(data_dir: Path, tmp_path: Path) -> None:
    assert (
        main(
            [
                "map-log",
                str(data_dir / LOG),
                "--out",
                str(tmp_path),
                "--no-progress",
                "--max-range",
                "4",
            ]
        )
        == 0
    )
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert "reference" not in stats
    assert not (tmp_path / "octomap.bt").exists() and "octomap.bt" not in stats["files"]


def test_attach_replays_the_scans_map_log_integrated(data_dir: Path) -> None:
    r = map_log(data_dir / LOG, progress=False, max_range=4.0)
    block = attach_octomap_reference(r)  # no folder: the block only
    assert r.stats["reference"] is block and block["files"] == []
    assert block["scans"] == len(r.scans) == 440
    assert block["max_range_m"] == 4.0
    h, w = block["rectangle"]["height"], block["rectangle"]["width"]
    assert block["cells_total"] == h * w
    # The hybrid map's counts cover all its grids' cells inside the rectangle.
    arr, _ = r.map.dense()
    assert (
        block["counts"]["hybrid"]["free"] == int((r.map.states()[0] == 1).sum())
        and arr.size <= h * w
    )


def test_attach_without_recorded_scans_names_what_is_needed() -> None:
    class Bare:
        scans = None

    with pytest.raises(ValueError, match="record_scans=True"):
        attach_octomap_reference(Bare())
