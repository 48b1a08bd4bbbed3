"""Saved maps lose nothing and damage is always detected (issue 7.2).

The format (io.py): MAGIC, u32 version, u64 header length, JSON header, float32 grids, SHA-256 of
all of it. Written atomically (temporary file beside the target, then os.replace).
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from PIL import Image

from hybridmap import ExplorationConfig, HybridMap, MapFileError, World, explore, io
from hybridmap.io import FORMAT_VERSION, MAGIC, atomic_write, load_hybrid_map, save_hybrid_map

PREFIX_LEN = len(MAGIC) + 12  # magic, u32 version, u64 header length


@pytest.fixture(scope="module")
def explored(tmp_path_factory: pytest.TempPathFactory) -> HybridMap:
    """A hybrid map with several grids and a topological graph: 60 s of exploring an 8 x 6 m
    room with a pillar."""
    d = tmp_path_factory.mktemp("persist_world")
    img = np.full((120, 160), 255, np.uint8)
    img[:2, :] = img[-2:, :] = img[:, :2] = img[:, -2:] = 0
    img[50:70, 70:90] = 0  # a 1 x 1 m pillar in the middle
    Image.fromarray(img).save(d / "pillar.png")
    world = World.from_image(d / "pillar.png", size=(8.0, 6.0))
    result = explore(world, ExplorationConfig(max_sim_time=60.0), seed=4)
    m = result.map
    assert m.supergrid.grid_count >= 4 and m.graph.graph.number_of_nodes() >= 3
    return m


@pytest.fixture()
def saved(explored: HybridMap, tmp_path: Path) -> tuple[Path, bytes]:
    path = explored.save(tmp_path / "map.hmap")
    return path, path.read_bytes()


def _header_len(data: bytes) -> int:
    return struct.unpack_from("<Q", data, len(MAGIC) + 4)[0]


def _rewrite(data: bytes, head_change: dict | None = None, version: int | None = None) -> bytes:
    """The file with a changed header or version, re-checksummed (a well-formed but wrong file)."""
    hlen = _header_len(data)
    head = json.loads(data[PREFIX_LEN : PREFIX_LEN + hlen])
    head.update(head_change or {})
    blob = json.dumps(head, sort_keys=True).encode()
    body = (
        MAGIC
        + struct.pack("<IQ", FORMAT_VERSION if version is None else version, len(blob))
        + blob
        + data[PREFIX_LEN + hlen : -32]
    )
    return body + hashlib.sha256(body).digest()


# ------------------------------------------------------------------------------ round trip


def test_round_trip_is_exact(explored: HybridMap, saved: tuple[Path, bytes]) -> None:
    """Loading a saved map gives bit-identical grids and the same graph with every attribute."""
    path, _ = saved
    back = HybridMap.load(path)
    assert back.same_as(explored)
    assert back.supergrid.keys() == explored.supergrid.keys()
    for k in explored.supergrid.keys():
        assert back.grid_array(k).tobytes() == explored.grid_array(k).tobytes()
    a, b = explored.graph.graph, back.graph.graph
    assert dict(a.nodes(data=True)) == dict(b.nodes(data=True))
    assert {(u, v): d for u, v, d in a.edges(data=True)} == {
        (u, v): d for u, v, d in b.edges(data=True)
    }
    assert nx.utils.graphs_equal(a, b)
    assert back.config == explored.config and back.laser == explored.laser
    assert back.graph.current_area == explored.graph.current_area
    assert back.scans == explored.scans


def test_saving_a_loaded_map_gives_the_same_bytes(
    saved: tuple[Path, bytes], tmp_path: Path
) -> None:
    """save(load(f)) reproduces f byte for byte: nothing is lost or reordered."""
    path, data = saved
    again = HybridMap.load(path).save(tmp_path / "again.hmap")
    assert again.read_bytes() == data


def test_loaded_map_keeps_mapping(tmp_path: Path) -> None:
    """A loaded map integrates further scans exactly as the map it was saved from."""
    m = HybridMap()
    ranges = np.linspace(0.5, 3.9, 181)
    for x in (0.0, 1.0, 2.5):
        m.integrate(ranges, (x, 0.5 * x, 0.2 * x))
    back = HybridMap.load(m.save(tmp_path / "m.hmap"))
    for mm in (m, back):
        mm.integrate(ranges[::-1], (3.0, 2.0, 2.0))
    assert back.same_as(m) and back.scans == m.scans == 4


def test_special_float_values_round_trip_bitwise(tmp_path: Path) -> None:
    """Grid values, signed zeros and the clamp limits included, come back bit for bit."""
    rng = np.random.default_rng(7)
    m = HybridMap()
    vals = np.array(
        [0.0, -0.0, m.model.clamp_min, m.model.clamp_max, m.model.hit, m.model.miss], np.float32
    )
    for key in [(0, 0), (-3, 2), (5, -7)]:
        g = m.supergrid.grid_array(key, True)
        g[:] = rng.choice(vals, size=g.shape)
        g[0, 0] = np.float32(1.0) / np.float32(3.0)
    back = HybridMap.load(m.save(tmp_path / "m.hmap"))
    for key in m.supergrid.keys():
        assert back.grid_array(key).tobytes() == m.grid_array(key).tobytes()


def test_empty_map_round_trips(tmp_path: Path) -> None:
    """A map without any grid saves and loads."""
    m = HybridMap()
    back = HybridMap.load(m.save(tmp_path))
    assert back.same_as(m) and back.supergrid.grid_count == 0


def test_result_save_folder_loads_again(explored: HybridMap, tmp_path: Path) -> None:
    """HybridMap.load accepts the folder a map (or a run) was saved into."""
    explored.save(tmp_path)
    assert (tmp_path / "map.hmap").is_file()
    assert HybridMap.load(tmp_path).same_as(explored)


# ------------------------------------------------------------------------ damage detection


def _positions(n: int, data: bytes) -> list[int]:
    """Byte offsets covering every region: magic, version, header length, header, grids, digest."""
    hlen = _header_len(data)
    fixed = [
        0,
        len(MAGIC) - 1,
        len(MAGIC),
        len(MAGIC) + 4,
        len(MAGIC) + 11,
        PREFIX_LEN,
        PREFIX_LEN + hlen // 2,
        PREFIX_LEN + hlen - 1,
        PREFIX_LEN + hlen,
        n - 33,
        n - 32,
        n - 1,
    ]
    spread = np.linspace(0, n - 1, 80).astype(int).tolist()
    return sorted(set(fixed + spread))


@pytest.mark.parametrize("mask", [0x01, 0x80, 0xFF])
def test_any_flipped_byte_is_detected(saved: tuple[Path, bytes], tmp_path: Path, mask: int) -> None:
    """Altering one byte anywhere in the file raises MapFileError (never a silently wrong map)."""
    _, data = saved
    bad = tmp_path / "bad.hmap"
    for pos in _positions(len(data), data):
        b = bytearray(data)
        b[pos] ^= mask
        bad.write_bytes(bytes(b))
        with pytest.raises(MapFileError):
            HybridMap.load(bad)


def test_truncation_anywhere_is_detected(saved: tuple[Path, bytes], tmp_path: Path) -> None:
    """A file cut at any of many points raises MapFileError."""
    _, data = saved
    bad = tmp_path / "short.hmap"
    for cut in _positions(len(data), data):
        bad.write_bytes(data[:cut])
        with pytest.raises(MapFileError, match=r"truncated|not a hybridmap file"):
            HybridMap.load(bad)


def test_appended_bytes_are_detected(saved: tuple[Path, bytes], tmp_path: Path) -> None:
    """Extra bytes after the digest are damage too."""
    _, data = saved
    for extra in (b"\x00", b"garbage", data[-32:]):
        p = tmp_path / "long.hmap"
        p.write_bytes(data + extra)
        with pytest.raises(MapFileError):
            HybridMap.load(p)


def test_other_format_version_is_refused(saved: tuple[Path, bytes], tmp_path: Path) -> None:
    """A checksummed file of another format version is refused, naming both versions."""
    p = tmp_path / "v2.hmap"
    p.write_bytes(_rewrite(saved[1], version=FORMAT_VERSION + 1))
    with pytest.raises(
        MapFileError, match=f"format version {FORMAT_VERSION + 1}; accepted: {FORMAT_VERSION}"
    ):
        HybridMap.load(p)


@pytest.mark.parametrize(
    "change",
    [
        {"grid_cells_stored": 48},
        {"grid_cells_stored": "49"},
        {"grid_cells_stored": -1},
        {"grids": [[0, 0]]},
        {"grids": "all"},
        {"grids": [[0, 0], [0, 0]]},
        {"grids": [[0, "x"]]},
    ],
    ids=[
        "cells",
        "cells-text",
        "cells-negative",
        "too-few-grids",
        "grids-text",
        "duplicate-keys",
        "key-text",
    ],
)
def test_inconsistent_header_is_refused(
    saved: tuple[Path, bytes], tmp_path: Path, change: dict
) -> None:
    """A checksummed file whose header disagrees with its data raises MapFileError."""
    p = tmp_path / "inconsistent.hmap"
    p.write_bytes(_rewrite(saved[1], change))
    with pytest.raises(MapFileError):
        HybridMap.load(p)


def test_header_without_map_fields_is_refused(saved: tuple[Path, bytes], tmp_path: Path) -> None:
    """A checksummed file whose header lacks the map configuration raises MapFileError."""
    data = saved[1]
    hlen = _header_len(data)
    head = json.loads(data[PREFIX_LEN : PREFIX_LEN + hlen])
    del head["map_config"]
    grids, _ = load_hybrid_map(saved[0])
    p = save_hybrid_map(
        tmp_path / "nocfg.hmap",
        grids,
        {k: v for k, v in head.items() if k not in ("grids", "format_version")},
    )
    with pytest.raises(MapFileError, match="incomplete header"):
        HybridMap.load(p)


@pytest.mark.parametrize(
    "content",
    [b"", b"HYBRIDMAP", b"\x89PNG\r\n\x1a\n" + bytes(100)],
    ids=["empty", "magic-only", "png"],
)
def test_files_that_are_not_maps_are_refused(tmp_path: Path, content: bytes) -> None:
    """Empty files, bare magic and other formats raise MapFileError."""
    p = tmp_path / "x.hmap"
    p.write_bytes(content)
    with pytest.raises(MapFileError, match="not a hybridmap file"):
        HybridMap.load(p)


def test_folder_without_map_is_refused(tmp_path: Path) -> None:
    """Loading a folder that holds no map.hmap raises MapFileError naming the path."""
    with pytest.raises(MapFileError, match="does not exist"):
        HybridMap.load(tmp_path)


# ------------------------------------------------------------------------- atomic writes


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


class Boom(RuntimeError):
    pass


def _raise(*_a: object, **_k: object) -> None:
    raise Boom("simulated failure")


@pytest.mark.parametrize("where", ["sha256", "fsync", "replace"])
def test_failed_save_keeps_previous_file(
    explored: HybridMap, saved: tuple[Path, bytes], monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    """A save that fails mid-way (after the grids were written, before the digest; at fsync; at
    the rename) leaves the previous file byte-identical and no temporary file behind."""
    path, data = saved
    other = HybridMap()
    other.integrate(np.full(181, 1.0), (0.0, 0.0, 0.0))
    if where == "sha256":
        monkeypatch.setattr(io.hashlib, "sha256", _raise)
    elif where == "fsync":
        monkeypatch.setattr(io.os, "fsync", _raise)
    else:
        monkeypatch.setattr(io.os, "replace", _raise)
    with pytest.raises(Boom):
        other.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == data
    assert _leftovers(path.parent) == []
    assert HybridMap.load(path).same_as(explored)


def test_failed_write_midway_keeps_previous_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A write interrupted after half the bytes leaves the old content and no temporary file."""
    target = tmp_path / "f.bin"
    target.write_bytes(b"old content")
    with pytest.raises(Boom):
        with atomic_write(target) as f:
            f.write(b"new con")
            raise Boom("disk full")
    assert target.read_bytes() == b"old content"
    assert _leftovers(tmp_path) == []


def test_save_into_missing_folder_creates_it(explored: HybridMap, tmp_path: Path) -> None:
    """Saving to a path in a folder that does not exist yet creates the folder."""
    p = explored.save(tmp_path / "a" / "b" / "map.hmap")
    assert HybridMap.load(p).same_as(explored)


def test_map_server_export_is_atomic_and_readable(explored: HybridMap, tmp_path: Path) -> None:
    """The exported PGM + YAML load back as a world whose free cells the map marks free."""
    pgm, yml = explored.write_map_server(tmp_path / "map")
    assert _leftovers(tmp_path) == []
    world = World.from_yaml(yml)
    arr, origin = explored.dense()
    free = (arr != 0) & (arr < explored.model.free_threshold)
    occ = np.asarray(world.occupancy)
    assert occ.shape == arr.shape
    assert np.array_equal(~occ, free)
    c = explored.config.cell_size
    assert world.origin == pytest.approx((origin[0] * c, origin[1] * c))
    assert os.path.getsize(pgm) > arr.size
