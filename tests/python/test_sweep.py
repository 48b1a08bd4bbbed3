"""hybridmap sweep: an experiment grid on Dask, one CSV row per run, reruns skip finished runs.

Runs are short (built-in caves, 10-20 simulated seconds), so each takes well under a second; the
clusters are 2 worker processes with one thread each, as the CLI starts them.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from hybridmap import cli
from hybridmap.config import ConfigError
from hybridmap.sweep import COLUMNS, read_results, run_sweep, summarize

# None of these fire with the Dask of our CI image; they are here for other versions, whose comm
# teardown (sockets closed after the test, in garbage collection) or deprecations are not ours.
pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning:distributed.*"),
    pytest.mark.filterwarnings("ignore::DeprecationWarning:tornado.*"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]


@pytest.fixture(scope="module")
def cluster() -> Any:
    """A scheduler on loopback with 2 worker processes, reached by its address only."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        scheduler_port=0,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as c:
        yield c


@pytest.fixture(scope="module")
def cli_sweep(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """`hybridmap sweep` on caves, 2 mappers x 2 seeds, on its own 2-worker LocalCluster."""
    out = tmp_path_factory.mktemp("cli_sweep")
    argv = [
        "sweep",
        "--worlds",
        "caves",
        "--mappers",
        "hybrid",
        "global",
        "--seeds",
        "0",
        "1",
        "--max-sim-time",
        "20",
        "--workers",
        "2",
        "--out",
        str(out),
        "--no-progress",
    ]
    rc = cli.main(argv)
    return {"rc": rc, "out": out, "argv": argv, "bytes": (out / "results.csv").read_bytes()}


def _image_world(path: Path) -> Path:
    """A 100 x 80 pixel room (black border, white inside, one block in the middle)."""
    a = np.full((80, 100), 255, dtype=np.uint8)
    a[:3, :] = a[-3:, :] = 0
    a[:, :3] = a[:, -3:] = 0
    a[35:45, 60:70] = 0
    Image.fromarray(a).save(path)
    return path


def test_cli_sweep_writes_one_ok_row_per_run(cli_sweep: dict[str, Any]) -> None:
    """Every world x mapper x seed of the grid is one 'ok' row of results.csv, with all columns."""
    assert cli_sweep["rc"] == 0
    rows = read_results(cli_sweep["out"])
    assert sorted((r["world"], r["mapper"], r["grid_cells"], r["seed"]) for r in rows) == sorted(
        ("caves", m, 49, s) for m in ("hybrid", "global") for s in (0, 1)
    )
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    assert all(r["sim_time_s"] == pytest.approx(20.0) and r["path_length_m"] > 0 for r in rows)
    header = cli_sweep["bytes"].decode().splitlines()[0].split(",")
    assert header == list(COLUMNS)
    assert (cli_sweep["out"] / "by_world.png").stat().st_size > 0


def test_cli_rerun_skips_finished_runs(
    cli_sweep: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    """A rerun with the same --out runs nothing and leaves results.csv byte for byte as it was."""
    capsys.readouterr()
    assert cli.main(cli_sweep["argv"]) == 0
    assert "4 runs: 0 run now, 4 already done, 0 failed" in capsys.readouterr().out
    assert (cli_sweep["out"] / "results.csv").read_bytes() == cli_sweep["bytes"]


def test_sweep_runs_on_the_scheduler_at_an_address(cluster: Any, tmp_path: Path) -> None:
    """Given a scheduler address, the runs go to that cluster's workers."""
    sw = run_sweep(
        worlds=["caves"],
        mappers=["hybrid"],
        seeds=[0, 1],
        max_sim_time=10.0,
        scheduler=cluster.scheduler_address,
        out=tmp_path,
        progress=False,
    )
    assert (sw.executed, sw.skipped, sw.failed) == (2, 0, 0)
    assert [r["status"] for r in sw.rows] == ["ok", "ok"]
    assert "run_one" in cluster.scheduler.task_prefixes


def test_failed_run_is_a_failed_row_with_its_error(cluster: Any, tmp_path: Path) -> None:
    """A run that raises in its worker is a 'failed' row naming the error; the others are ok."""
    sw = run_sweep(
        worlds=["caves", "atlantis"],
        mappers=["hybrid"],
        seeds=[0],
        max_sim_time=10.0,
        scheduler=cluster.scheduler_address,
        out=tmp_path,
        progress=False,
    )
    rows = {r["world"]: r for r in read_results(tmp_path / "results.csv")}
    assert sw.failed == 1
    assert rows["caves"]["status"] == "ok"
    bad = rows["atlantis"]
    assert bad["status"] == "failed"
    assert bad["error"].startswith("WorldError:") and "'atlantis'" in bad["error"]
    assert bad["path_length_m"] is None and bad["termination"] == ""


def test_rerun_tries_failed_runs_again_unless_told_not_to(cluster: Any, tmp_path: Path) -> None:
    """On a rerun only the failed run executes again; with retry_failed=False nothing does."""
    kw: dict[str, Any] = dict(
        worlds=["caves", "atlantis"],
        mappers=["hybrid"],
        seeds=[0],
        max_sim_time=10.0,
        scheduler=cluster.scheduler_address,
        out=tmp_path,
        progress=False,
    )
    first = run_sweep(**kw)
    again = run_sweep(**kw)
    assert (first.executed, again.executed, again.skipped) == (2, 1, 1)
    assert len(read_results(tmp_path)) == 2
    assert run_sweep(retry_failed=False, **kw).executed == 0


def test_size_applies_to_image_worlds_only(cluster: Any, tmp_path: Path) -> None:
    """One --size serves the image worlds of a sweep; built-in worlds beside them ignore it."""
    image = _image_world(tmp_path / "room.png")
    sw = run_sweep(
        worlds=["caves", str(image)],
        mappers=["hybrid"],
        seeds=[0],
        size=(5.0, 4.0),
        max_sim_time=10.0,
        scheduler=cluster.scheduler_address,
        out=tmp_path / "out",
        progress=False,
    )
    rows = {r["world_name"]: r for r in sw.rows}
    assert [rows[n]["status"] for n in ("caves", "room")] == ["ok", "ok"]
    assert (rows["caves"]["size"], rows["room"]["size"]) == ("", "5x4")


def test_image_world_without_size_is_a_failed_row(cluster: Any, tmp_path: Path) -> None:
    """An image world needs a size, as for `explore`: without one its runs fail (WorldError)."""
    image = _image_world(tmp_path / "room.png")
    sw = run_sweep(
        worlds=[str(image)],
        mappers=["hybrid"],
        seeds=[0],
        max_sim_time=10.0,
        scheduler=cluster.scheduler_address,
        out=tmp_path / "out",
        progress=False,
    )
    assert sw.rows[0]["status"] == "failed" and "size" in sw.rows[0]["error"]


def test_bad_parameter_fails_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A grid side the map does not accept stops the sweep at once with exit status 2 and no CSV."""
    with pytest.raises(ConfigError, match="grid_cells = 2"):
        run_sweep(grid_cells=[2], out=tmp_path)
    assert cli.main(["sweep", "--grid-cells", "2", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "hybridmap: error: grid_cells = 2 is invalid" in capsys.readouterr().err
    assert not (tmp_path / "results.csv").exists()


def test_summary_averages_ok_runs_and_counts_failures() -> None:
    """summarize gives the mean and sample std of the ok runs per group and counts failed runs."""
    base = {"world_name": "w", "mapper": "hybrid", "grid_cells": 49, "termination": "complete"}
    rows = [
        {**base, "status": "ok", "path_length_m": 10.0},
        {**base, "status": "ok", "path_length_m": 14.0},
        {**base, "status": "failed", "path_length_m": None},
    ]
    (s,) = summarize(rows, metrics=("path_length_m",))
    assert (s["runs"], s["failed"], s["complete"]) == (2, 1, 2)
    assert s["path_length_m"] == pytest.approx(12.0)
    assert s["path_length_m_std"] == pytest.approx(2.0**1.5)


def test_sweep_without_dask_exits_2_with_one_line_saying_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Dask is an optional extra: without it `hybridmap sweep` names the extra and runs nothing."""
    monkeypatch.setitem(sys.modules, "distributed", None)  # `import distributed` raises ImportError
    out = tmp_path / "sweep"
    rc = cli.main(["sweep", "--worlds", "caves", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("hybridmap: error: "), err
    assert "pip install 'hybridmap[distributed]'" in err[0]
    assert not (out / "results.csv").exists()
