"""The ground-truth scorer (hybridmap.score): the C++ reachable reference equals the reference
coverage has always used, and the score and the unseen mask follow from it."""

from __future__ import annotations

import numpy as np
import pytest

from hybridmap import ExplorationConfig, World, _core
from hybridmap.score import (
    coverage_reachable,
    reachable_reference,
    reachable_share,
    reference_by_state,
    score_map,
    score_result,
    unseen_in_window,
    unseen_reachable,
)
from hybridmap.sim import coverage, explore, reference_free

SHARED = {
    "autolab": ("autolab.png", (25.0, 20.0)),
    "cave": ("cave.png", (25.0, 20.0)),
    "mbicp": ("mbicp.png", (28.0, 10.0)),
    "building_31": ("building_31.yaml", None),
    "tb3_sandbox": ("tb3_sandbox.yaml", None),
}


def _shared(worlds_dir, name: str) -> World:
    file, size = SHARED[name]
    path = worlds_dir / file
    return World.from_yaml(path) if size is None else World.from_image(path, size=size)


def _random_map(ref_shape: tuple[int, int], seed: int) -> np.ndarray:
    """A map larger than the world on every side, states 0-3 at random."""
    rng = np.random.default_rng(seed)
    h, w = ref_shape
    return rng.integers(0, 4, size=(h + 7, w + 11)).astype(np.uint8)


@pytest.mark.parametrize("name", sorted(SHARED))
def test_reference_equals_the_old_reference_on_shared_worlds(worlds_dir, name) -> None:
    """On every shared world the C++ reference mask is the old reference_free mask, cell for cell,
    and both give the same coverage (to 1e-3) of the same map."""
    world = _shared(worlds_dir, name)
    start = world.default_start()[:2]
    old, old_origin = reference_free(world, 0.07, 0.25, start)
    ref = reachable_reference(world, 0.07, 0.25, start)
    assert ref.origin == old_origin
    assert ref.mask.shape == old.shape
    assert np.array_equal(ref.mask, old)
    assert ref.count == int(old.sum()) > 0
    states = _random_map(old.shape, 1)
    origin = (old_origin[0] - 3, old_origin[1] - 5)
    assert coverage_reachable(states, origin, ref) == pytest.approx(
        coverage(states, origin, old, old_origin), abs=1e-3
    )


@pytest.mark.parametrize("cell, radius", [(0.05, 0.25), (0.1, 0.3), (0.07, 0.0)])
def test_reference_equals_the_old_reference_for_other_cells_and_radii(cell, radius) -> None:
    """The two computations agree for other cell sizes and radii, on a world off the origin."""
    base = World.builtin("office")
    world = World.from_array(base.occupancy, 0.05, origin=(-3.3, 1.7))
    start = world.default_start(radius)[:2]
    old, old_origin = reference_free(world, cell, radius, start)
    ref = reachable_reference(world, cell, radius, start)
    assert ref.origin == old_origin
    assert np.array_equal(ref.mask, old)


def _two_rooms(door_px: int, res: float = 0.07) -> World:
    """Two 3 m rooms side by side, joined by a door `door_px` pixels high in the wall between."""
    occ = np.zeros((44, 90), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[:, 45] = True
    occ[22 - door_px // 2 : 22 - door_px // 2 + door_px, 45] = False
    return World.from_array(occ, res)


@pytest.mark.parametrize("door_px, open_", [(7, False), (8, True)])
def test_the_reference_counts_a_room_only_behind_a_door_the_disc_fits_through(
    door_px: int, open_: bool
) -> None:
    """At 0.07 m pixels a 7-pixel door is 0.49 m, narrower than the 0.5 m disc, although its
    middle pixel's centre lies 4 pixels (0.28 m) from the jambs' pixel centres: the flood over
    clearance between pixel centres (`raster.reachable_mask`) goes through it, the reference does
    not. An 8-pixel door (0.56 m) passes both, although no pixel centre lies 0.25 m from both
    jambs (the door's middle is a pixel edge): the reference's lattice is a third of a pixel."""
    world = _two_rooms(door_px)
    start = (1.5, 1.5)
    far = (4.6, 1.5)  # the middle of the other room
    r, c = int(far[1] / 0.07), int(far[0] / 0.07)
    assert bool(np.asarray(world.raster.reachable_mask(*start, 0.25))[r, c])  # the loose flood
    assert bool(world.reachable_mask(start, 0.25)[r, c]) is open_
    ref = reachable_reference(world, 0.07, 0.25, start)
    gx, gy = int(far[0] / 0.07) - ref.origin[0], int(far[1] / 0.07) - ref.origin[1]
    assert bool(ref.mask[gy, gx]) is open_
    # Every pixel the reference's flood reached is one where the simulator's collision test lets
    # the disc stand at one of the pixel's samples.
    centres = world.reachable_mask(start, 0.25)
    fits = np.asarray(world.raster.disc_fits(0.25), dtype=bool)
    assert not (centres & ~fits).any()
    third = 0.07 / 3
    rows, cols = np.nonzero(centres)
    for rr, cc in zip(rows[::11], cols[::11]):
        x, y = (cc + 0.5) * 0.07, (rr + 0.5) * 0.07
        assert any(
            world.raster.disc_free(x + a * third, y + b * third, 0.25)
            for a in (-1, 0, 1)
            for b in (-1, 0, 1)
        )


def test_full_and_empty_maps_score_one_and_zero() -> None:
    """A map marking every cell free scores 1 and leaves nothing unseen; an unknown map scores 0
    and leaves every reference cell unseen."""
    world = World.builtin("office")
    ref = reachable_reference(world, 0.07, 0.25, world.default_start()[:2])
    full = np.ones(ref.mask.shape, dtype=np.uint8)
    assert coverage_reachable(full, ref.origin, ref) == 1.0
    assert not unseen_reachable(full, ref.origin, ref).any()
    empty = np.zeros_like(full)
    assert coverage_reachable(empty, ref.origin, ref) == 0.0
    assert np.array_equal(unseen_reachable(empty, ref.origin, ref), ref.mask)


def test_score_and_unseen_mask_add_up_and_follow_the_map_origin() -> None:
    """Seen + unseen = every reference cell, and a map shifted by a cell with its origin shifted
    the same way scores the same."""
    world = World.builtin("caves")
    ref = reachable_reference(world, 0.07, 0.25, world.default_start()[:2])
    states = _random_map(ref.mask.shape, 2)
    origin = (ref.origin[0] - 4, ref.origin[1] - 2)
    cov = coverage_reachable(states, origin, ref)
    unseen = unseen_reachable(states, origin, ref)
    assert int(unseen.sum()) == ref.count - round(cov * ref.count)
    shifted = np.zeros((states.shape[0] + 1, states.shape[1] + 1), dtype=np.uint8)
    shifted[1:, 1:] = states
    assert coverage_reachable(shifted, (origin[0] - 1, origin[1] - 1), ref) == cov
    assert coverage_reachable(states, (origin[0] + 10**6, origin[1]), ref) == 0.0


def test_reference_cells_by_map_state_match_a_cell_by_cell_count() -> None:
    """The counts by state add up to the reference, agree with counting the map's state at every
    reference cell, and a map that misses part of the reference counts the rest as unknown."""
    world = World.builtin("caves")
    ref = reachable_reference(world, 0.07, 0.25, world.default_start()[:2])
    states = _random_map(ref.mask.shape, 5)
    origin = (ref.origin[0] - 4, ref.origin[1] - 2)
    counts = reference_by_state(states, origin, ref)
    rows, cols = np.nonzero(ref.mask)
    at = states[rows + ref.origin[1] - origin[1], cols + ref.origin[0] - origin[0]]
    assert counts.tolist() == np.bincount(at, minlength=4).tolist()
    assert int(counts.sum()) == ref.count
    assert ref.count - counts[1] == int(unseen_reachable(states, origin, ref).sum())
    cut = states[:, : states.shape[1] // 2]  # the right half of the reference is off the map
    half = reference_by_state(cut, origin, ref)
    assert int(half.sum()) == ref.count and half[0] > counts[0]
    assert reference_by_state(states, (origin[0] + 10**6, origin[1]), ref).tolist() == [
        ref.count, 0, 0, 0,
    ]  # fmt: skip


@pytest.mark.parametrize(
    "window", [(10, 5, 40, 30), (-50, -50, 80, 70), (10**6, 0, 5, 5), (0, 0, 10**4, 10**4)]
)
def test_the_unseen_mask_of_a_window_is_the_whole_mask_cut_to_it(window) -> None:
    """A window's unseen mask is the whole one's cells inside it (clipped to the reference, the
    origin it reports is its first cell's), and the score counts every unseen cell either way."""
    world = World.builtin("caves")
    start = world.default_start()[:2]
    ref = reachable_reference(world, 0.07, 0.25, start)
    states = _random_map(ref.mask.shape, 3)
    origin = (ref.origin[0] - 2, ref.origin[1] - 3)
    whole = unseen_reachable(states, origin, ref)
    part, (px, py) = unseen_in_window(states, origin, ref, window)
    gx0, gy0, w, h = window
    c0, r0 = px - ref.origin[0], py - ref.origin[1]
    assert part.shape[1] <= w and part.shape[0] <= h
    if part.size:
        assert px >= gx0 and py >= gy0
    assert np.array_equal(part, whole[r0 : r0 + part.shape[0], c0 : c0 + part.shape[1]])
    if 0 < part.size < whole.size:  # the window does not hold every cell of the reference
        assert part.shape != whole.shape
    full = score_map(world, states, origin, 0.07, 0.25, start)
    cut = score_map(world, states, origin, 0.07, 0.25, start, window)
    assert cut.unseen_cells == full.unseen_cells == int(whole.sum())
    assert cut.coverage_reachable == full.coverage_reachable


def test_exploration_stats_carry_coverage_reachable_and_score_result_reproduces_it() -> None:
    """A run's stats.json value equals score_result of the run, and its unseen cells are the
    reference cells the final map does not mark free."""
    world = World.builtin("office")
    result = explore(world, ExplorationConfig(max_sim_time=60.0), seed=0)
    value = result.stats["coverage_reachable"]
    assert 0.0 < value < 1.0
    assert value == pytest.approx(result.stats["coverage"], abs=1e-3)
    score = score_result(result)
    assert round(score.coverage_reachable, 5) == value
    ref = reachable_reference(world, 0.07, 0.25, result.stats["start"])
    assert score.unseen_cells == ref.count - round(score.coverage_reachable * ref.count)


def test_map_png_draws_the_unseen_cells(tmp_path) -> None:
    """map.png of an unfinished run differs from the same picture drawn without the unseen
    layer (and the run's output folder holds it)."""
    from hybridmap import viz

    world = World.builtin("office")
    result = explore(world, ExplorationConfig(max_sim_time=30.0), seed=0)
    score = score_result(result)
    assert score.unseen_cells > 0
    arr, origin = result.map.dense()
    kw = {"trajectory": result.trajectory[:, :2], "figsize": (4.0, 3.0), "dpi": 60}
    viz.plot_map(tmp_path / "a.png", arr, origin, 0.07, 49, **kw)
    viz.plot_map(
        tmp_path / "b.png", arr, origin, 0.07, 49, unseen=(score.unseen, score.origin), **kw
    )
    assert (tmp_path / "a.png").read_bytes() != (tmp_path / "b.png").read_bytes()
    result.save(tmp_path / "run")
    assert (tmp_path / "run" / "map.png").is_file()


def test_bad_cell_and_start_are_refused() -> None:
    """A non-positive cell or a start outside the world is a ValueError naming the value."""
    world = World.builtin("office")
    with pytest.raises(ValueError, match="cell = 0 is invalid"):
        _core.reachable_reference(world.raster, 0.0, 0.25, 1.0, 1.0)
    with pytest.raises(ValueError, match="start .* is invalid"):
        reachable_reference(world, 0.07, 0.25, (100.0, 1.0))


def _rooms_with_door(door: float) -> World:
    """Two 1.5 x 1.5 m rooms side by side at 0.01 m pixels, a 0.1 m wall between them with a
    door ``door`` metres wide in its middle."""
    px = 0.01
    h, w = 170, 330  # 1.5 m rooms inside a 0.1 m outer wall
    occ = np.zeros((h, w), bool)
    occ[:10], occ[-10:], occ[:, :10], occ[:, -10:] = True, True, True, True
    occ[:, 160:170] = True
    half = round(door / px / 2)
    occ[85 - half : 85 + half, 160:170] = False
    return World.from_array(occ, px)


def test_reachable_share_cuts_the_room_behind_a_door_with_one_centimetre_to_spare() -> None:
    """A 0.52 m door leaves 1 cm each side of the 0.25 m disc: a disc 0.5 cm larger still passes
    it (nearly all of both rooms), one 1.5 cm larger does not: it reaches about half the space and
    nothing of the second room beyond the doorway its front pokes into. Here the share never
    grows with the margin; it is 1 at margin 0."""
    world = _rooms_with_door(0.52)
    start = (0.85, 0.85)
    shares = [reachable_share(world, 0.07, 0.25, start, m) for m in (0.0, 0.005, 0.015, 0.03)]
    assert shares[0] == 1.0
    assert shares[1] > 0.98
    assert 0.4 < shares[2] < 0.6
    assert all(a >= b for a, b in zip(shares, shares[1:], strict=False))
    wider = reachable_reference(world, 0.07, 0.265, start)
    xs = (np.nonzero(wider.mask)[1] + wider.origin[0] + 0.5) * 0.07
    # The wall spans x 1.6 - 1.7 m; a disc of 0.265 m touching the jambs of the 0.52 m door
    # from the first room stands at x = 1.549 and reaches x = 1.814.
    assert xs.max() < 1.85


def test_reachable_share_refuses_a_bad_margin_and_is_zero_where_the_wider_disc_cannot_stand() -> (
    None
):
    world = _rooms_with_door(0.52)
    for bad in (-0.01, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="margin"):
            reachable_share(world, 0.07, 0.25, (0.85, 0.85), bad)
    assert reachable_share(world, 0.07, 0.25, (0.85, 0.85), 0.6) == 0.0
