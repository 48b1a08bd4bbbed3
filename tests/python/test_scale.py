"""Kilometre-scale support (issue 14): the raster at image resolution, streamed clearance queries
equal to the cached ones, the default start as the region search defines it, PGM export streamed
with the same bytes, pictures cropped to the explored box, the campus generator."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hybridmap import _core, io, viz
from hybridmap.config import ExplorationConfig
from hybridmap.mapping import HybridMap
from hybridmap.sim import explore
from hybridmap.world import World
from hybridmap.worlds_large import CampusLayout, campus_occupancy, write_campus_png

DATA = Path(__file__).resolve().parents[1] / "data"
AUTOLAB = DATA / "worlds" / "autolab.png"


def _region_search_start(world: World, radius: float) -> tuple[float, float]:
    """The default start as first defined: one flood fill per region, largest clearance first,
    the largest region's pixel of greatest clearance (numpy over a cached clearance)."""
    clear = np.asarray(world.raster.clearance())
    masked = np.where(clear > radius, clear, -1.0)
    best_area, best_mask = 0, None
    remaining = int((clear > radius).sum())
    while remaining > best_area:
        k = int(np.argmax(masked))
        py, px = divmod(k, clear.shape[1])
        x = world.origin[0] + (px + 0.5) * world.res_x
        y = world.origin[1] + (py + 0.5) * world.res_y
        region = np.asarray(world.raster.reachable_mask(x, y, radius), dtype=bool)
        if region.sum() > best_area:
            best_area, best_mask = int(region.sum()), region
        masked[region] = -1.0
        remaining -= int(region.sum())
    assert best_mask is not None
    k = int(np.argmax(np.where(best_mask, clear, -1.0)))
    py, px = divmod(k, clear.shape[1])
    return (
        world.origin[0] + (px + 0.5) * world.res_x,
        world.origin[1] + (py + 0.5) * world.res_y,
    )


def test_an_image_world_keeps_the_image_resolution(tmp_path: Path) -> None:
    img = np.full((30, 40), 255, dtype=np.uint8)
    img[[0, -1], :] = 0
    path = tmp_path / "w.png"
    Image.fromarray(img).save(path)
    world = World.load(path, size=(400.0, 300.0))  # 10 m pixels, 143 times the map's cell
    assert (world.raster.width, world.raster.height) == (40, 30)
    assert world.occupancy.shape == (30, 40)
    assert world.res_x == world.res_y == 10.0


def test_laser_ranges_are_those_cast_before_the_streamed_transform() -> None:
    ref = np.load(DATA / "laser_autolab_reference.npz")
    world = World.load(AUTOLAB, size=(25, 20))
    laser = _core.LaserSimulator(181, math.pi, 4.0, 0.0, 0.0, 0)
    got = np.array([np.asarray(laser.scan(world.raster, tuple(p))) for p in ref["poses"]])
    # Ranges and beam angles are float32 values now (as a LaserScan keeps them): equal to the
    # float64 casts of before within float32 precision (a few ulps at 4 m, 1e-8 rad of angle).
    assert np.array_equal(got, got.astype(np.float32).astype(np.float64))
    np.testing.assert_allclose(got, ref["ranges"], rtol=0, atol=5e-6)


@pytest.mark.parametrize("radius", [0.0, 0.05, 0.25, 0.3])
def test_streamed_clear_of_equals_the_cached_clearance_threshold(radius: float) -> None:
    fresh = World.load(AUTOLAB, size=(31, 17))  # anisotropic pixels, clearance never cached
    streamed = np.asarray(fresh.raster.clear_of(radius))
    cached = World.load(AUTOLAB, size=(31, 17)).raster.clearance() > radius
    assert np.array_equal(streamed.astype(bool), cached)


@pytest.mark.parametrize(
    "name", ["office", "caves", "autolab", "autolab_stretched", "two_equal_rooms", "hollow"]
)
def test_default_start_is_the_region_search_answer(name: str) -> None:
    if name in ("office", "caves"):
        world = World.builtin(name)
    elif name.startswith("autolab"):
        world = World.load(AUTOLAB, size=(25, 20) if name == "autolab" else (31, 17))
    elif name == "two_equal_rooms":
        occ = np.zeros((60, 121), dtype=bool)
        occ[:, 60] = True
        world = World.from_array(occ, 0.05)
    else:
        occ = np.zeros((40, 40), dtype=bool)
        occ[10:30, 10:30] = True
        world = World.from_array(occ, 0.1)
    for radius in (0.05, 0.25):
        fresh = World.from_array(world.occupancy, res_x=world.res_x, res_y=world.res_y)
        assert fresh.default_start(radius)[:2] == _region_search_start(world, radius)
        # and the same once the clearance is cached (the other code path)
        assert world.default_start(radius)[:2] == _region_search_start(world, radius)


def test_reachable_free_is_unchanged_by_streaming() -> None:
    world = World.builtin("caves")
    x, y, _ = world.default_start()
    centres = np.asarray(world.raster.disc_reachable_mask(x, y, 0.25))
    d = np.asarray(_core.distance_transform(centres, world.res_x, world.res_y, False))
    expected = (d <= 0.25 + 0.5 * math.hypot(world.res_x, world.res_y)) & ~world.occupancy
    assert np.array_equal(world.reachable_free((x, y), 0.25), expected)


def _explored_office() -> HybridMap:
    res = explore(World.builtin("office"), ExplorationConfig(max_sim_time=60.0), seed=0)
    assert isinstance(res.map, HybridMap)
    return res.map


def test_streamed_pgm_is_byte_identical_to_the_dense_conversion(tmp_path: Path) -> None:
    m = _explored_office()
    m.write_map_server(tmp_path / "streamed")
    arr, origin = m.dense()
    c = m.config.cell_size
    img = io.trinary(arr, m.model.free_threshold, m.model.occupied_threshold)[::-1]
    h, w = img.shape
    header = f"P5\n# hybridmap\n{w} {h}\n255\n".encode("ascii")
    assert (tmp_path / "streamed.pgm").read_bytes() == header + img.tobytes()
    io.write_map_server(tmp_path / "dense", arr, (origin[0] * c, origin[1] * c), c,
                        m.model.free_threshold, m.model.occupied_threshold)  # fmt: skip
    assert (tmp_path / "dense.pgm").read_bytes() == (tmp_path / "streamed.pgm").read_bytes()
    dense_yaml = (tmp_path / "dense.yaml").read_text().replace("dense.pgm", "streamed.pgm")
    assert dense_yaml == (tmp_path / "streamed.yaml").read_text()


def test_pgm_blocks_of_the_wrong_shape_or_count_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"accepted: \(rows, 4\) uint8"):
        io.write_map_server_blocks(tmp_path / "a", 4, 2, [np.zeros((2, 5), np.uint8)], (0, 0), 1)
    with pytest.raises(ValueError, match="accepted: exactly 3"):
        io.write_map_server_blocks(tmp_path / "b", 4, 3, [np.zeros((2, 4), np.uint8)], (0, 0), 1)
    assert not (tmp_path / "b.pgm").exists()  # atomic: nothing left behind


def _limits(monkeypatch: pytest.MonkeyPatch, draw: object) -> tuple[tuple[float, float], ...]:
    """The axes limits of the figure a viz function would save."""
    seen: list[tuple[tuple[float, float], ...]] = []

    def capture(fig: object, path: object, dpi: int) -> None:
        ax = fig.axes[0]  # type: ignore[attr-defined]
        seen.append((ax.get_xlim(), ax.get_ylim()))

    monkeypatch.setattr(viz, "_save", capture)
    draw()  # type: ignore[operator]
    return seen[0]


def test_map_of_a_small_part_of_a_kilometre_world_is_framed_on_the_explored_box(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    world = np.zeros((6000, 12000), dtype=bool)  # 1 200 x 600 m at 0.1 m/px
    world[[0, -1], :] = True
    lo = np.zeros((300, 400), dtype=np.float32)  # 28 x 21 m explored, at (700, 400) m
    lo[10:-10, 10:-10] = -2.0
    origin = (10000, 5714)
    (x0, x1), (y0, y1) = _limits(
        monkeypatch,
        lambda: viz.plot_map(
            "unused.png", lo, origin, 0.07, 49, world_occupancy=(world, (0.0, 1200.0, 0.0, 600.0))
        ),  # fmt: skip
    )
    assert 690 < x0 < 700 and 728 < x1 < 740  # the map's box, a margin, not [0, 1200]
    assert 390 < y0 < 400 and 421 < y1 < 431


def test_crop_and_reduction_leave_a_small_world_alone() -> None:
    world = World.builtin("office")
    ext = world.extent
    occ, extent = viz._crop_world(world.occupancy, ext, (-1.0, 27.0, -1.0, 21.0), 3.43)
    assert extent == ext and np.array_equal(occ, world.occupancy)
    assert viz._extent_scale((0.0, 27.4, 0.0, 24.0)) == 1.0


def test_crop_of_a_large_world_is_bounded_in_pixels_and_keeps_its_walls() -> None:
    world = np.zeros((6000, 12000), dtype=bool)
    world[3000, :] = True  # one wall, one pixel thick, across the whole campus
    occ, (x0, x1, y0, y1) = viz._crop_world(world, (0.0, 1200.0, 0.0, 600.0), None, 3.43)
    assert max(occ.shape) <= viz.MAX_RASTER_SIDE
    assert occ.any(axis=1).sum() == 1  # the wall survives the block reduction
    assert (x0, y0) == (0.0, 0.0) and x1 >= 1200.0 and y1 >= 600.0
    assert viz._extent_scale((0.0, 1200.0, 0.0, 600.0)) == pytest.approx(0.05)


def test_kilometre_pictures_are_of_the_promised_size(tmp_path: Path) -> None:
    world = np.zeros((6000, 12000), dtype=bool)
    world[[0, -1], :] = True
    lo = np.where(np.random.default_rng(1).random((3000, 5000)) < 0.1, 2.0, -2.0)
    viz.plot_map(tmp_path / "map.png", lo.astype(np.float32), (0, 0), 0.07, 49,
                 world_occupancy=(world, (0.0, 1200.0, 0.0, 600.0)))  # fmt: skip
    with Image.open(tmp_path / "map.png") as im:
        assert im.size == (round(viz.FIGSIZE[0] * viz.DPI), round(viz.FIGSIZE[1] * viz.DPI))


def test_campus_has_the_layout_size_a_closed_fence_and_its_start_in_the_plaza(
    tmp_path: Path,
) -> None:
    lay = CampusLayout(width=300.0, height=160.0, blocks_x=3, blocks_y=1)
    occ = campus_occupancy(0.2, lay)
    assert occ.shape == (800, 1500)
    assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
    size = write_campus_png(tmp_path / "campus.png", 0.2, lay)
    world = World.load(tmp_path / "campus.png", size=size)
    assert np.array_equal(world.occupancy, occ)
    x, y, _ = world.default_start()
    bw = (lay.width - 4 * lay.road) / 3
    assert lay.road + bw + lay.road <= x <= lay.road + 2 * (bw + lay.road)  # the middle block
    with pytest.raises(ValueError, match="resolution = 0 is invalid"):
        campus_occupancy(0)
