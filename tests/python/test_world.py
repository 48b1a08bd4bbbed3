"""World loading (images as Stage reads them, map_server yaml, built-ins) and the sensing and
motion bindings that run on a world."""

from __future__ import annotations

import math
import pickle
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hybridmap import _core
from hybridmap.world import BUILTIN_WORLDS, World, WorldError

RADIUS = 0.25


def _grey(path: Path) -> np.ndarray:
    """The image as 8-bit grey, top row first, read independently of hybridmap."""
    with Image.open(path) as im:
        return np.asarray(im.convert("L"))


def _save(path: Path, grey: np.ndarray) -> Path:
    Image.fromarray(grey.astype(np.uint8), mode="L").save(path)
    return path


def _room_image(h: int = 40, w: int = 60) -> np.ndarray:
    """A white image with a black frame and one black block near the top-left corner."""
    img = np.full((h, w), 255, np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = 0
    img[2:6, 3:9] = 0
    return img


def _write_yaml(path: Path, **fields: object) -> Path:
    lines = [f"{k}: {v}" for k, v in fields.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def _yaml_fields(image: str = "map.png") -> dict[str, object]:
    return {
        "image": image,
        "resolution": 0.1,
        "origin": "[-1.0, 2.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }


# ----------------------------------------------------------------------------- shared worlds


@pytest.mark.parametrize("filename", ["autolab.png", "cave.png"])
def test_stage_bitmap_is_stretched_to_the_given_size_with_y_up(
    worlds_dir: Path, filename: str
) -> None:
    path = worlds_dir / filename
    world = World.from_image(path, size=(25, 20))
    img = _grey(path)
    h, w = img.shape
    assert world.bounds == pytest.approx((0.0, 0.0, 25.0, 20.0))
    assert (world.width_m, world.height_m) == pytest.approx((25.0, 20.0))
    assert world.shape == (h, w)
    assert (world.res_x, world.res_y) == pytest.approx((25.0 / w, 20.0 / h))
    assert world.origin == (0.0, 0.0)
    assert world.name == Path(filename).stem
    # Obstacles exactly where the image is dark, with image row 0 at the top (y = 20).
    np.testing.assert_array_equal(world.occupancy, (img < 128)[::-1])


@pytest.mark.parametrize("filename", ["autolab.png", "cave.png"])
def test_black_image_pixels_are_obstacles_at_their_world_position(
    worlds_dir: Path, filename: str
) -> None:
    path = worlds_dir / filename
    world = World.from_image(path, size=(25, 20))
    img = _grey(path)
    h, w = img.shape
    rows, cols = np.nonzero(img < 128)
    white_rows, white_cols = np.nonzero(img >= 128)
    rng = np.random.default_rng(1)
    picks = [(rows[0], cols[0]), (rows[-1], cols[-1])]  # the top-most and bottom-most black pixels
    picks += [(rows[i], cols[i]) for i in rng.choice(len(rows), 20, replace=False)]
    for r, c in picks:
        x = (c + 0.5) * 25.0 / w
        y = 20.0 - (r + 0.5) * 20.0 / h  # image row r counts down from the top edge
        assert not world.is_free(x, y), f"image pixel (row {r}, col {c}) is black"
    for i in rng.choice(len(white_rows), 20, replace=False):
        r, c = white_rows[i], white_cols[i]
        assert world.is_free((c + 0.5) * 25.0 / w, 20.0 - (r + 0.5) * 20.0 / h)


def test_autolab_outer_wall_is_at_the_top_of_the_world(worlds_dir: Path) -> None:
    # autolab's top image rows hold a long wall but its bottom rows only the small bottom room:
    # after the flip, the long wall is at high y.
    world = World.from_image(worlds_dir / "autolab.png", size=(25, 20))
    img = _grey(worlds_dir / "autolab.png") < 128
    top_row_with_wall = int(np.nonzero(img.any(axis=1))[0][0])
    assert (
        world.occupancy[world.shape[0] - 1 - top_row_with_wall].sum()
        == img[top_row_with_wall].sum()
    )
    assert world.occupancy[world.shape[0] - 1 - top_row_with_wall].sum() > img.shape[1] // 2


def test_map_server_yaml_uses_its_resolution_origin_and_thresholds(worlds_dir: Path) -> None:
    world = World.from_yaml(worlds_dir / "building_31.yaml")
    img = _grey(worlds_dir / "building_31.png")
    assert world.shape == (648, 693)
    assert (world.res_x, world.res_y) == (0.05, 0.05)
    assert world.origin == (-26.0, -11.0)
    assert world.bounds == pytest.approx((-26.0, -11.0, -26.0 + 693 * 0.05, -11.0 + 648 * 0.05))
    # p = (255 - v) / 255: only light pixels (p < 0.196) are free; grey (unknown), black solid.
    p = (255.0 - img) / 255.0
    np.testing.assert_array_equal(world.occupancy, ~(p < 0.196)[::-1])
    h = img.shape[0]
    for value in (0, 64, 128, 191, 255):
        rows, cols = np.nonzero(img == value)
        r, c = rows[len(rows) // 2], cols[len(cols) // 2]
        x = -26.0 + (c + 0.5) * 0.05
        y = -11.0 + (h - 1 - r + 0.5) * 0.05
        assert world.is_free(x, y) == (value == 255), f"grey level {value}"


def test_load_dispatches_on_what_it_is_given(worlds_dir: Path) -> None:
    assert World.load("office").name == "office"
    assert World.load(None).name == "office"
    assert World.load(worlds_dir / "building_31.yaml").origin == (-26.0, -11.0)
    cave = World.load(str(worlds_dir / "cave.png"), size=(25, 20))
    assert cave.bounds == pytest.approx((0.0, 0.0, 25.0, 20.0))
    fine = World.load(worlds_dir / "cave.png", resolution=0.02)
    assert (fine.width_m, fine.height_m) == pytest.approx((500 * 0.02, 500 * 0.02))
    assert World.load(cave) is cave


# ------------------------------------------------------------------------------- built-ins


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_world_is_25_by_20_metres_and_deterministic(name: str) -> None:
    world = World.builtin(name)
    assert world.bounds == pytest.approx((0.0, 0.0, 25.0, 20.0))
    assert (world.res_x, world.res_y) == (0.05, 0.05)
    assert world.shape == (400, 500)
    np.testing.assert_array_equal(world.occupancy, World.builtin(name).occupancy)
    assert 0.02 < world.occupancy.mean() < 0.4


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_world_is_one_component_explorable_by_the_robot(name: str) -> None:
    world = World.builtin(name)
    start = world.default_start()
    centres = world.reachable_mask(start[:2], RADIUS)
    # Every pixel where the disc fits is reachable from the start: no unreachable pockets.
    assert centres.sum() >= 0.99 * np.asarray(world.raster.disc_fits(RADIUS)).sum()
    # Nearly all free space can be swept by the footprint (all but room corners).
    free = ~world.occupancy
    swept = world.reachable_free(start[:2], RADIUS)
    assert not (swept & world.occupancy).any()
    assert swept.sum() > 0.95 * free.sum()


def test_office_has_rooms_joined_by_doors_of_about_a_metre() -> None:
    world = World.builtin("office")
    # Close every door (1.0-1.1 m: centre clearance <= 0.575 m) but not the 2 m hallways: the
    # free space falls apart into the rooms and the hallway cross.
    threshold = 0.6
    remaining = world.clearance() > threshold
    pieces = []
    while remaining.any():
        row, col = np.unravel_index(int(np.argmax(remaining)), remaining.shape)
        x = world.origin[0] + (col + 0.5) * world.res_x
        y = world.origin[1] + (row + 0.5) * world.res_y
        piece = world.raster.reachable_mask(x, y, threshold).astype(bool)
        pieces.append(piece.sum() * world.res_x * world.res_y)
        remaining &= ~piece
    rooms = [a for a in pieces if a > 2.0]
    assert 9 <= len(rooms) <= 13  # 8-12 rooms and the hallways
    assert len(rooms) == len(pieces)  # no slivers: walls and doors are clean


@pytest.mark.parametrize("spec", ["office", "caves", "autolab"])
def test_default_start_is_free_with_the_greatest_clearance_of_the_largest_region(
    worlds_dir: Path, spec: str
) -> None:
    world = (
        World.from_image(worlds_dir / "autolab.png", size=(25, 20))
        if spec == "autolab"
        else World.builtin(spec)
    )
    x, y, theta = world.default_start()
    assert theta == 0.0
    assert world.is_free(x, y)
    clearance = world.clearance()
    row = int(math.floor((y - world.origin[1]) / world.res_y))
    col = int(math.floor((x - world.origin[0]) / world.res_x))
    # the largest region a robot of the default radius can move in (autolab's outside corners
    # are free too, but smaller than the building)
    region = np.asarray(world.reachable_mask((x, y), 0.25), dtype=bool)
    eligible = clearance > 0.25
    assert region.sum() >= 0.5 * eligible.sum()
    assert clearance[row, col] == clearance[region].max()
    assert world.raster.disc_free(x, y, RADIUS)


# ------------------------------------------------------------------------------ bad inputs


def test_missing_files_are_named(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.png"
    with pytest.raises(WorldError, match=re.escape(str(missing))):
        World.from_image(missing, size=(1, 1))
    with pytest.raises(WorldError, match="does not exist"):
        World.load(missing, size=(1, 1))
    with pytest.raises(WorldError, match=re.escape(str(tmp_path / "nowhere.yaml"))):
        World.from_yaml(tmp_path / "nowhere.yaml")


def test_a_file_that_is_not_an_image_is_rejected(tmp_path: Path) -> None:
    fake = tmp_path / "fake.png"
    fake.write_text("this is not a PNG")
    with pytest.raises(WorldError, match=r"fake\.png' is not a readable image"):
        World.from_image(fake, size=(5, 5))
    empty = tmp_path / "empty.pgm"
    empty.write_bytes(b"")
    with pytest.raises(WorldError, match="not a readable image"):
        World.from_image(empty, size=(5, 5))
    other = _save(tmp_path / "room.bmp", _room_image())
    with pytest.raises(WorldError, match=r"suffix '\.bmp'.*\.png, \.pgm"):
        World.from_image(other, size=(5, 5))
    with pytest.raises(WorldError, match=r"room\.bmp' is not understood"):
        World.load(other)


@pytest.mark.parametrize("shape", [(1, 1), (7, 30), (30, 7)])
def test_tiny_images_are_rejected_with_their_size(tmp_path: Path, shape: tuple[int, int]) -> None:
    path = _save(tmp_path / "tiny.png", np.full(shape, 255))
    with pytest.raises(
        WorldError, match=f"{shape[1]} x {shape[0]} pixels; accepted: at least 8 x 8"
    ):
        World.from_image(path, size=(5, 5))


def test_an_all_black_world_has_no_free_space(tmp_path: Path) -> None:
    path = _save(tmp_path / "black.png", np.zeros((20, 20)))
    with pytest.raises(WorldError, match="no free space"):
        World.from_image(path, size=(5, 5))
    with pytest.raises(WorldError, match="no free space"):
        World.from_array(np.ones((10, 10), bool), resolution=0.1)


@pytest.mark.parametrize(
    "size",
    [(0, 5), (5, -1), (float("nan"), 5), (5, float("inf")), (5,), (1, 2, 3), "big", 7, (True, 5)],
)
def test_bad_sizes_are_named(tmp_path: Path, size: object) -> None:
    path = _save(tmp_path / "room.png", _room_image())
    with pytest.raises(WorldError, match=re.escape(f"size = {size!r} is invalid")):
        World.from_image(path, size=size)  # type: ignore[arg-type]


@pytest.mark.parametrize("resolution", [0, -0.05, float("nan"), float("inf"), "0.05"])
def test_bad_resolutions_are_named(tmp_path: Path, resolution: object) -> None:
    path = _save(tmp_path / "room.png", _room_image())
    with pytest.raises(WorldError, match=re.escape(f"resolution = {resolution!r} is invalid")):
        World.from_image(path, resolution=resolution)  # type: ignore[arg-type]


def test_an_image_needs_exactly_one_of_size_and_resolution(tmp_path: Path) -> None:
    path = _save(tmp_path / "room.png", _room_image())
    with pytest.raises(WorldError, match="neither of size and resolution"):
        World.from_image(path)
    with pytest.raises(WorldError, match="both of size and resolution"):
        World.from_image(path, size=(6, 4), resolution=0.1)
    with pytest.raises(WorldError, match="neither of size and resolution"):
        World.load(path)


def test_a_small_image_loads_in_the_stage_frame(tmp_path: Path) -> None:
    img = _room_image()
    world = World.from_image(_save(tmp_path / "room.pgm", img), resolution=0.1)
    assert world.bounds == pytest.approx((0.0, 0.0, 6.0, 4.0))
    # The block sits at image rows 2..5 (near the top), columns 3..8: world y in [3.4, 3.8].
    assert not world.is_free(0.5, 3.5)
    assert world.is_free(0.5, 0.5)


def test_yaml_missing_keys_are_listed(tmp_path: Path) -> None:
    _save(tmp_path / "map.png", _room_image())
    fields = _yaml_fields()
    del fields["resolution"], fields["free_thresh"]
    path = _write_yaml(tmp_path / "map.yaml", **fields)
    with pytest.raises(WorldError, match="lacks key\\(s\\) resolution, free_thresh"):
        World.from_yaml(path)


def test_yaml_pointing_at_a_missing_image_names_it(tmp_path: Path) -> None:
    path = _write_yaml(tmp_path / "map.yaml", **_yaml_fields("gone.pgm"))
    with pytest.raises(WorldError, match=r"image 'gone\.pgm' named in .* does not exist"):
        World.from_yaml(path)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("free_thresh", 0.7, "free_thresh = 0.7, occupied_thresh = 0.65"),
        ("occupied_thresh", 1.5, "occupied_thresh = 1.5"),
        ("free_thresh", "low", "free_thresh in"),
        ("origin", "[1.0, 2.0, 0.5]", "origin yaw = 0.5"),
        ("origin", "[1.0, 2.0]", "origin = [1.0, 2.0]"),
        ("resolution", -0.1, "resolution in"),
        ("negate", 3, "negate = 3"),
        ("mode", "raw", "mode = 'raw'"),
    ],
)
def test_bad_yaml_values_are_named(tmp_path: Path, key: str, value: object, message: str) -> None:
    _save(tmp_path / "map.png", _room_image())
    fields = _yaml_fields()
    fields[key] = value
    path = _write_yaml(tmp_path / "map.yaml", **fields)
    with pytest.raises(WorldError, match=re.escape(message)):
        World.from_yaml(path)


def test_yaml_that_is_not_a_mapping_or_not_yaml_is_rejected(tmp_path: Path) -> None:
    listing = tmp_path / "list.yaml"
    listing.write_text("- 1\n- 2\n")
    with pytest.raises(WorldError, match="not a mapping"):
        World.from_yaml(listing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("image: [unclosed\n")
    with pytest.raises(WorldError, match="not valid YAML"):
        World.from_yaml(broken)


def test_a_small_yaml_map_places_its_pixels_at_the_origin(tmp_path: Path) -> None:
    img = _room_image()
    img[20, 30] = 128  # unknown (p = 0.498): solid
    _save(tmp_path / "map.png", img)
    world = World.from_yaml(_write_yaml(tmp_path / "map.yaml", **_yaml_fields()))
    assert world.bounds == pytest.approx((-1.0, 2.0, 5.0, 6.0))
    assert not world.is_free(-1.0 + 30.5 * 0.1, 2.0 + (39 - 20 + 0.5) * 0.1)
    assert world.is_free(-1.0 + 29.5 * 0.1, 2.0 + (39 - 20 + 0.5) * 0.1)
    negated = _yaml_fields()
    negated["negate"] = 1  # now dark is free: the frame is free, the white interior solid
    world_n = World.from_yaml(_write_yaml(tmp_path / "neg.yaml", **negated))
    np.testing.assert_array_equal(world_n.occupancy, ~(img / 255.0 < 0.196)[::-1])


def test_unknown_builtin_names_list_the_accepted_ones() -> None:
    with pytest.raises(WorldError, match="'warehouse' does not exist; accepted: office, caves"):
        World.builtin("warehouse")
    with pytest.raises(WorldError, match="'warehouse' does not exist; accepted: office, caves"):
        World.load("warehouse")
    with pytest.raises(WorldError, match="size/resolution were given for built-in world 'office'"):
        World.load("office", size=(25, 20))


def test_bad_starts_and_radii_are_named() -> None:
    world = World.builtin("office")
    with pytest.raises(WorldError, match=r"start \(30.0, 5.0\) is outside"):
        world.reachable_free((30.0, 5.0))
    with pytest.raises(WorldError, match="radius = -1 is invalid"):
        world.reachable_free((5.0, 5.0), radius=-1)
    with pytest.raises(WorldError, match="start = 'here' is invalid"):
        world.reachable_mask("here")  # type: ignore[arg-type]


def test_from_array_validates_shape_and_pixel_size() -> None:
    with pytest.raises(WorldError, match=re.escape("shape (0, 4)")):
        World.from_array(np.zeros((0, 4)), resolution=0.1)
    with pytest.raises(WorldError, match="no pixel size"):
        World.from_array(np.zeros((4, 4)))
    with pytest.raises(WorldError, match="res_y = 0 is invalid"):
        World.from_array(np.zeros((4, 4)), res_x=0.1, res_y=0)
    world = World.from_array(np.eye(10, dtype=np.uint8), res_x=0.2, res_y=0.1, origin=(1.0, -1.0))
    assert world.bounds == pytest.approx((1.0, -1.0, 3.0, 0.0))
    assert world.occupancy.dtype == np.bool_


# -------------------------------------------------------------------- sensing and motion core


def test_raster_views_are_read_only_and_zero_copy() -> None:
    world = World.builtin("office")
    occ = world.raster.occupancy
    assert occ.dtype == np.uint8
    assert not occ.flags.writeable
    assert np.shares_memory(occ, world.raster.occupancy)
    assert np.shares_memory(world.occupancy, occ)
    cl = world.raster.clearance()
    assert cl.dtype == np.float64 and cl.shape == world.shape
    assert np.shares_memory(cl, world.raster.clearance())  # cached


def test_world_raster_rejects_non_binary_dtypes() -> None:
    with pytest.raises(ValueError, match="dtype float64 is invalid; accepted: uint8 or bool"):
        _core.WorldRaster(np.zeros((4, 4)), 0.1, 0.1)
    with pytest.raises(ValueError, match="res_x = 0 is invalid"):
        _core.WorldRaster(np.zeros((4, 4), np.uint8), 0.0, 0.1)


def test_laser_scan_in_a_world_is_a_reproducible_float64_array() -> None:
    world = World.builtin("office")
    x, y, theta = world.default_start()
    laser = _core.LaserSimulator(seed=7)
    ranges = laser.scan(world.raster, _core.Pose2D(x, y, theta))
    assert ranges.dtype == np.float64 and ranges.shape == (181,)
    assert np.all((ranges >= 0) & (ranges <= 4.0))
    assert (ranges < 4.0).any()
    np.testing.assert_array_equal(
        ranges, _core.LaserSimulator(seed=7).scan(world.raster, (x, y, theta))
    )
    assert not np.array_equal(
        ranges, _core.LaserSimulator(seed=8).scan(world.raster, (x, y, theta))
    )
    # float32 first angle and step, as a LaserScan keeps them: 1e-7 rad of the exact spacing
    np.testing.assert_allclose(laser.angles, np.linspace(-math.pi / 2, math.pi / 2, 181), atol=1e-6)
    first, step = np.float32(-math.pi / 2), np.float32(math.pi / 180)
    np.testing.assert_array_equal(laser.angles, float(first) + np.arange(181) * float(step))
    with pytest.raises(ValueError, match="n_beams = 1 is invalid"):
        _core.LaserSimulator(n_beams=1)


def test_laser_range_to_a_wall_is_distance_over_cosine() -> None:
    occ = np.zeros((100, 200), bool)
    occ[:, 150:] = True  # wall face at x = 150 * 0.04 = 6.0 (pixels 0.04 x 0.05 m)
    raster = _core.WorldRaster(occ, 0.04, 0.05)
    laser = _core.LaserSimulator(noise_sigma=0.0, n_beams=31, fov=1.0, max_range=8.0)
    ranges = laser.scan(raster, (3.0, 2.5, 0.0))
    np.testing.assert_allclose(ranges, 3.0 / np.cos(laser.angles), atol=1e-9)


def test_robot_moves_and_refuses_walls_in_a_world() -> None:
    world = World.builtin("office")
    x, y, _ = world.default_start()
    robot = _core.Robot(_core.Pose2D(x, y, 0.0))
    assert robot.step(world.raster, 0.5, 0.0, 0.1)
    assert robot.pose.x == pytest.approx(x + 0.05)
    assert robot.path_length == pytest.approx(0.05)
    # Outer wall at x in [0, 0.15]: a robot at x = 0.41 facing it cannot advance 0.05 m.
    robot.set_pose((0.41, y, math.pi))
    assert not robot.step(world.raster, 0.5, 0.0, 0.1)
    assert robot.collisions == 1
    assert robot.pose.x == pytest.approx(0.41)
    with pytest.raises(ValueError, match="pose"):
        robot.set_pose((float("nan"), 1.0, 0.0))


def test_pose2d_is_a_small_value_class() -> None:
    pose = _core.Pose2D(1.0, 2.0, 0.5)
    assert repr(pose) == "Pose2D(x=1.0, y=2.0, theta=0.5)"
    assert tuple(pose) == (1.0, 2.0, 0.5)
    assert pose == _core.Pose2D(1.0, 2.0, 0.5)
    assert pickle.loads(pickle.dumps(pose)) == pose
    pose.x = 3.0
    assert pose[0] == 3.0


def test_worlds_survive_pickling_for_worker_processes() -> None:
    world = World.builtin("caves")
    again = pickle.loads(pickle.dumps(world))
    assert again.name == "caves"
    assert again.bounds == world.bounds
    np.testing.assert_array_equal(again.occupancy, world.occupancy)
    assert again.default_start() == world.default_start()


def test_block_traversal_matches_the_pixel_walk_in_a_real_world(worlds_dir: Path) -> None:
    world = World.from_image(worlds_dir / "autolab.png", size=(25, 20))
    x, y, _ = world.default_start()
    angles = np.linspace(-math.pi, math.pi, 721)
    fast = [_core.LaserSimulator.cast(world.raster, x, y, a, 4.0) for a in angles]
    slow = [_core.LaserSimulator.cast_pixelwise(world.raster, x, y, a, 4.0) for a in angles]
    np.testing.assert_allclose(fast, slow, atol=1e-9)
