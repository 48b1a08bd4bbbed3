"""``hybridmap animate``: a video of a run from the scans its folder saved (issue 13)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hybridmap.animate import frame_scans
from hybridmap.cli import main


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    args = ["explore", "office", "--max-sim-time", "30", "--out", str(out), "--no-progress"]
    assert main(args) == 0
    return out


def test_frames_are_spread_over_the_run_and_end_with_its_last_scan() -> None:
    at = frame_scans(301, 10)
    assert len(at) == 10 and at[-1] == 300 and at == sorted(set(at))
    assert frame_scans(5, 300) == [0, 1, 2, 3, 4]


def test_gif_has_the_frames_and_size_asked_and_shows_the_map_growing(
    run_dir: Path, tmp_path: Path
) -> None:
    gif = tmp_path / "run.gif"
    args = ["animate", str(run_dir), "--out", str(gif), "--max-frames", "12", "--size", "320x240"]
    assert main([*args, "--no-progress"]) == 0
    with Image.open(gif) as im:
        assert im.size == (320, 240) and im.n_frames == 12
        im.seek(0)
        first = np.asarray(im.convert("L"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("L"))
    white = 250  # free cells are drawn white
    assert (last >= white).sum() > 1.5 * (first >= white).sum()


def test_mp4_is_written_with_the_frame_size_asked(run_dir: Path, tmp_path: Path) -> None:
    import imageio_ffmpeg

    mp4 = tmp_path / "run.mp4"
    args = ["animate", str(run_dir), "--out", str(mp4), "--max-frames", "8", "--size", "256x192"]
    assert main([*args, "--no-progress"]) == 0
    # Decoded by ffmpeg itself (imageio's reader leaves its pipes open): H.264 of 256 x 192.
    exe = imageio_ffmpeg.get_ffmpeg_exe()
    cmd = [exe, "-i", str(mp4), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"]
    done = subprocess.run(cmd, capture_output=True, check=True)
    info = done.stderr.decode(errors="replace")
    assert re.search(r"Video: h264.*\b256x192\b", info)
    assert len(done.stdout) == 8 * 256 * 192 * 3


def test_folder_without_scans_is_one_line(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["animate", str(empty), "--out", str(tmp_path / "a.gif")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and "no recorded scans" in err
    assert err.count("\n") == 1


@pytest.mark.parametrize(
    ("flag", "value", "says"),
    [("--out", "run.avi", "'.avi'"), ("--fps", "0", "--fps"), ("--max-frames", "1", "--max-frames"),
     ("--size", "321x240", "--size"), ("--size", "big", "--size")],
)  # fmt: skip
def test_bad_arguments_are_one_line(
    run_dir: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    flag: str,
    value: str,
    says: str,
) -> None:
    args = ["animate", str(run_dir), "--out", str(tmp_path / "a.gif"), flag, value]
    if flag == "--out":
        args = ["animate", str(run_dir), "--out", str(tmp_path / value)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("hybridmap: error: ") and says in err and err.count("\n") == 1
    assert not (tmp_path / "a.gif").exists()
