"""The world corpus (hybridmap.corpus): the kept list matches the generator, worlds are rebuilt
bit for bit from their seeds, each has a start in its largest region, and the floor plans keep
their spec (door widths, corridor lengths)."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest
from scipy import ndimage

from hybridmap import World, corpus
from hybridmap.corpus import catalogue, damage, floorplan, transforms
from hybridmap.corpus.build import build_raster, digest
from hybridmap.world import WorldError

RADIUS = 0.25
#: A 10-world slice across the four families (every layout, pixel size and transform kind).
SLICE = (
    "floorplan-00", "floorplan-07", "floorplan-11", "damaged-00", "damaged-03", "damaged-06",
    "shared-autolab-2", "shared-cave-1", "shared-building_31-0", "maplog-00",
)  # fmt: skip


def _kept() -> dict:
    return json.loads(resources.files("hybridmap.corpus").joinpath("v1.json").read_text())


def test_the_kept_list_is_the_catalogue_and_covers_every_family() -> None:
    """v1.json lists at least 60 uniquely named worlds, the catalogue's entries in order, from
    all four families, with pixels from 0.025 to 0.1 m and shared worlds scaled 0.7-1.5x."""
    kept = _kept()
    assert kept["version"] == catalogue.VERSION
    worlds = kept["worlds"]
    assert len(worlds) >= 60
    assert len({w["name"] for w in worlds}) == len(worlds)
    keys = ("name", "family", "generator", "seed", "parameters")
    assert [{k: w[k] for k in keys} for w in worlds] == catalogue.entries()
    assert {w["family"] for w in worlds} == set(corpus.FAMILIES)
    pixels = {w["parameters"]["res"] for w in worlds if w["family"] == "damaged"}
    assert min(pixels) == 0.025 and max(pixels) == 0.1
    scales = [s[1] for w in worlds if w["family"] == "shared" for s in w["parameters"]["transforms"] if s[0] == "scale"]  # fmt: skip
    assert min(scales) == 0.7 and max(scales) == 1.5


@pytest.mark.parametrize("name", SLICE)
def test_slice_worlds_are_rebuilt_bit_for_bit_with_a_start_in_the_largest_region(name) -> None:
    """Each world of the slice, built twice from its entry, has the kept digest, shape and pixel
    size; its default start is free for the robot's disc and lies in the largest region the disc
    can move in (8-connected pixels of clearance > radius)."""
    e = corpus.entry(name)
    occ, rx, ry = build_raster(e)
    again, _, _ = build_raster(e)
    assert np.array_equal(occ, again)
    assert digest(occ) == e["digest"]
    assert list(occ.shape) == e["shape"]
    assert [round(rx, 6), round(ry, 6)] == e["resolution"]
    world = corpus.load(name)
    x, y, _ = world.default_start(RADIUS)
    assert world.raster.disc_free(x, y, RADIUS)
    labels, n = ndimage.label(world.clearance() > RADIUS, structure=np.ones((3, 3)))
    sizes = np.bincount(labels.ravel())[1:]
    px, py = int((x - world.origin[0]) / world.res_x), int((y - world.origin[1]) / world.res_y)
    assert labels[py, px] > 0
    assert sizes[labels[py, px] - 1] == sizes.max()


def test_floorplan_doors_and_corridors_keep_the_spec() -> None:
    """Across the floorplan family doors are 0.6-1.2 m wide, or 0.30-0.48 m (some of them: narrower
    than the robot), or 1.6-2.4 m openings into halls; the raster is free at every door centre;
    every corridor is at least 30 m long and free along its centre line for that length."""
    narrow = 0
    for e in corpus.entries("floorplan"):
        p = e["parameters"]
        fp = floorplan.plan(e["seed"], **p["plan"])
        occ = floorplan.draw(fp, p["res"])
        res = p["res"]
        for d in fp.doors:
            lo, hi = {"opening": (1.6, 2.4)}.get(d.kind, floorplan.DOOR_WIDTH)
            assert lo <= d.width <= hi or (d.kind != "opening" and 0.30 <= d.width <= 0.48), d
            narrow += d.narrow
            assert not occ[int(d.y / res), int(d.x / res)], (e["name"], d)
        corridors = [s for s in fp.slots if s.kind == "corridor"]
        assert corridors and min(fp.corridor_lengths()) >= floorplan.MIN_CORRIDOR
        for s in corridors:
            _, y0, y1 = fp.bands[s.band]
            row = occ[int(0.5 * (y0 + y1) / res), int(s.l0 / res) + 3 : int(s.r0 / res) - 3]
            assert not row.any(), e["name"]
    assert narrow >= 10


def test_door_raster_width_matches_the_plan() -> None:
    """A door in a horizontal wall is as wide in the raster as in the plan, within two pixels."""
    fp = floorplan.plan(5, layout="corridor", furniture=False)
    res = 0.05
    occ = floorplan.draw(fp, res)
    checked = 0
    for d in fp.doors:
        if d.direction != (1.0, 0.0):
            continue
        row = occ[int(d.y / res)]
        c = int(d.x / res)
        left = c - np.argmax(row[c::-1])  # the wall pixels either side of the door
        right = c + np.argmax(row[c:])
        assert abs((right - left - 1) * res - d.width) <= 2 * res + 1e-9, d
        checked += 1
    assert checked >= 5


def test_same_seed_same_plan_other_seed_other_plan() -> None:
    """A plan is a function of its seed and parameters."""
    a, _ = floorplan.generate(3, layout="loop")
    b, _ = floorplan.generate(3, layout="loop")
    c, _ = floorplan.generate(4, layout="loop")
    assert np.array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_transforms_are_exact_where_they_should_be() -> None:
    """Four quarter turns and two mirrors give the raster back; a quarter turn swaps the pixel
    sides; scaling changes only the pixel size; a turn by 0 degrees keeps every pixel."""
    occ = np.random.default_rng(0).random((30, 50)) < 0.3
    r = (occ, 0.03, 0.05)
    turned = transforms.apply(r, [["rot90", 1]])
    assert turned[0].shape == (50, 30) and (turned[1], turned[2]) == (0.05, 0.03)
    back = transforms.apply(r, [["rot90", 1]] * 4)
    assert np.array_equal(back[0], occ) and back[1:] == r[1:]
    assert np.array_equal(transforms.apply(r, [["mirror"], ["mirror"]])[0], occ)
    scaled = transforms.apply(r, [["scale", 1.5]])
    assert scaled[0] is occ and scaled[1:] == pytest.approx((0.045, 0.075))
    square = (occ, 0.05, 0.05)
    same = transforms.rotate(square, 0.0)
    assert np.array_equal(same[0], occ)
    with pytest.raises(ValueError, match="'shear' is not known"):
        transforms.apply(r, [["shear", 1]])


def test_damage_cuts_gaps_narrower_than_the_robot_and_speckles_at_the_asked_density() -> None:
    """Wall gaps never exceed 0.45 m (wider ones are refused); speckle sets about the asked
    number of pixels per square metre."""
    with pytest.raises(ValueError, match="gap widths"):
        damage.wall_gaps(np.zeros((10, 10), bool), 0.05, np.random.default_rng(0), 3, (0.1, 0.6))
    free = np.zeros((400, 400), dtype=bool)
    out = damage.speckle(free, 0.05, np.random.default_rng(1), density=2.0, edge_density=0.0)
    area = 400 * 400 * 0.05**2
    assert abs(out.sum() / area - 2.0) < 0.3


def test_world_load_resolves_corpus_names() -> None:
    """``corpus:NAME`` loads the corpus world; an unknown name is refused naming it."""
    w = World.load("corpus:floorplan-07")
    assert w.name == "floorplan-07"
    assert np.array_equal(w.occupancy, corpus.load("floorplan-07").occupancy)
    with pytest.raises(WorldError, match="corpus world 'nope-1' does not exist; accepted"):
        World.load("corpus:nope-1")
    with pytest.raises(WorldError, match="size/resolution were given for corpus world"):
        World.load("corpus:floorplan-07", size=(10, 10))
