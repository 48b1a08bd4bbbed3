"""Property tests with random input (issue 7.5).

* Bindings: random poses, scans and grids never crash the core; only ValueError comes out; the
  log-odds stay within the clamp; the window + block transfer onto the super grid equals the
  dense reference (_core.DenseGrid) exactly, cell for cell.
* The world loader and the CARMEN parser, fed random bytes, raise nothing but WorldError,
  LogFormatError or ValueError.
"""

from __future__ import annotations

import gzip
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from hybridmap import HybridMap, World, WorldError, _core
from hybridmap.logs import LogFormatError, read_carmen

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
MODEL = _core.SensorModel()

wild = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, -0.0, 1e-300, 1e300, -1e300]
)


@st.composite
def scans(draw: st.DrawFn, max_beams: int = 200) -> tuple[np.ndarray, np.ndarray, float]:
    """(ranges, angles, max_range): mostly plausible ranges with some invalid readings mixed in."""
    n = draw(st.integers(min_value=0, max_value=max_beams))
    max_range = draw(st.floats(min_value=0.2, max_value=6.0))
    ranges = np.asarray(
        draw(
            st.lists(
                st.floats(min_value=0.01, max_value=8.0)
                | st.sampled_from([math.nan, math.inf, -1.0, 0.0]),
                min_size=n,
                max_size=n,
            )
        ),
        dtype=np.float64,
    )
    if draw(st.booleans()):
        angles = np.linspace(-math.pi / 2, math.pi / 2, n)
    else:
        angles = np.asarray(
            draw(st.lists(st.floats(min_value=-10.0, max_value=10.0), min_size=n, max_size=n)),
            np.float64,
        )
    return ranges, angles, max_range


# Within +-20 m: DenseGrid is one dense array over everything it has seen, so poses far apart
# would make the reference, not the code under test, allocate gigabytes.
near = st.floats(min_value=-20.0, max_value=20.0)
poses = st.tuples(near, near, st.floats(min_value=-20.0, max_value=20.0))


def _aligned(
    arr: np.ndarray, origin: tuple[int, int], lo: tuple[int, int], shape: tuple[int, int]
) -> np.ndarray:
    """arr (rows = y) with its origin cell placed into a zero array of `shape` starting at `lo`."""
    out = np.zeros(shape, np.float32)
    dy, dx = origin[1] - lo[1], origin[0] - lo[0]
    out[dy : dy + arr.shape[0], dx : dx + arr.shape[1]] = arr
    return out


# ------------------------------------------------------------------------- bindings


@FAST
@given(
    cell=st.sampled_from([0.03, 0.05, 0.07, 0.1, 0.25]),
    grid_cells=st.integers(min_value=3, max_value=64),
    extra=st.integers(min_value=0, max_value=5),
    seq=st.lists(st.tuples(poses, scans()), min_size=1, max_size=3),
)
# A beam along a cell boundary, a hair below it: the window's walk left the end points' rows.
@example(
    cell=0.03,
    grid_cells=3,
    extra=0,
    seq=[((0.0, -2.5443893493302856e-144, 0.0), (np.array([1.0]), np.array([0.0]), 1.0))],
)
def test_window_transfer_equals_dense_reference(
    cell: float, grid_cells: int, extra: int, seq: list
) -> None:
    """For any scans (invalid beams dropped), super grid == DenseGrid cell for cell, every value
    is 0 (unknown) or within [clamp_min, clamp_max], and both report the same beams used."""
    sg = _core.SuperGrid(grid_cells, cell, MODEL)
    dense = _core.DenseGrid(cell, MODEL)
    for pose, (ranges, angles, max_range) in seq:
        win = _core.Window(_core.Window.min_side(max_range, cell) + 2 * extra, cell, MODEL)
        used = win.insert(sg, pose, ranges, angles, max_range, True)
        assert used == dense.integrate(pose, ranges, angles, max_range, True)
        assert used == int(np.count_nonzero(np.isfinite(ranges) & (ranges > 0)))
    a, ao = sg.export_dense() if sg.grid_count else (np.zeros((0, 0), np.float32), (0, 0))
    b, bo = np.asarray(dense.array()), dense.origin
    if a.size == 0 or b.size == 0:
        assert not a.any() and not b.any()
        return
    lo = (min(ao[0], bo[0]), min(ao[1], bo[1]))
    hi = (max(ao[0] + a.shape[1], bo[0] + b.shape[1]), max(ao[1] + a.shape[0], bo[1] + b.shape[0]))
    shape = (hi[1] - lo[1], hi[0] - lo[0])
    A, B = _aligned(a, ao, lo, shape), _aligned(b, bo, lo, shape)
    assert A.tobytes() == B.tobytes()
    known = A[A != 0]
    assert np.isfinite(A).all()
    assert ((known >= MODEL.clamp_min) & (known <= MODEL.clamp_max)).all()


@pytest.mark.parametrize("cell", [0.05, 0.1, 0.07])
@pytest.mark.parametrize("offset", [-9.34e-271, -1e-17, 0.0, 1e-17])
def test_beams_ending_on_a_cell_boundary_stay_in_the_window(cell: float, offset: float) -> None:
    """A sensor a hair off a cell boundary and beams of exactly max_range along the axes (the end
    point rounds onto the next cell when max_range / cell is an integer): the window still holds
    every cell and equals the dense reference (this once wrote past the window's buffer)."""
    angles = np.array([0.0, math.pi / 2, math.pi, -math.pi / 2, math.pi / 4])
    ranges = np.full(5, 4.0)
    for pose in [
        (offset, offset, 0.0),
        (3 * cell + offset, -7 * cell + offset, 0.0),
        (offset, 2.0 + offset, math.pi),
    ]:
        sg = _core.SuperGrid(49, cell, MODEL)
        win = _core.Window(_core.Window.min_side(4.0, cell), cell, MODEL)
        dense = _core.DenseGrid(cell, MODEL)
        win.insert(sg, pose, ranges, angles, 4.0, False)
        dense.integrate(pose, ranges, angles, 4.0, False)
        a, ao = sg.export_dense()
        b, bo = np.asarray(dense.array()), dense.origin
        lo = (min(ao[0], bo[0]), min(ao[1], bo[1]))
        hi = (
            max(ao[0] + a.shape[1], bo[0] + b.shape[1]),
            max(ao[1] + a.shape[0], bo[1] + b.shape[0]),
        )
        shape = (hi[1] - lo[1], hi[0] - lo[0])
        assert _aligned(a, ao, lo, shape).tobytes() == _aligned(b, bo, lo, shape).tobytes()


@FAST
@given(
    pose=st.tuples(wild, wild, wild),
    ranges=st.lists(wild, max_size=40),
    n_angles=st.integers(0, 41),
    max_range=wild,
    drop=st.booleans(),
)
def test_any_scan_input_gives_a_map_or_value_error(
    pose: tuple, ranges: list, n_angles: int, max_range: float, drop: bool
) -> None:
    """Arbitrary floats (NaN, inf, ±1e300, zero, mismatched lengths) as pose, ranges, angles or
    max range: integration succeeds or raises ValueError; it never crashes."""
    m = HybridMap()
    angles = np.linspace(-1.5, 1.5, n_angles)
    try:
        m.integrate(
            np.asarray(ranges, np.float64),
            pose,
            angles=angles,
            max_range=max_range,
            drop_invalid=drop,
        )
    except ValueError:
        return
    for k in m.supergrid.keys():
        g = m.grid_array(k)
        assert np.isfinite(g).all()
        assert ((g == 0) | ((g >= MODEL.clamp_min) & (g <= MODEL.clamp_max))).all()


@FAST
@given(
    grid_cells=st.integers(min_value=3, max_value=40),
    ops=st.lists(
        st.tuples(
            st.integers(-200, 200),
            st.integers(-200, 200),
            st.floats(min_value=-50.0, max_value=50.0),
        ),
        min_size=1,
        max_size=60,
    ),
    block=st.tuples(
        st.integers(-60, 60),
        st.integers(-60, 60),
        st.integers(1, 30),
        st.integers(1, 30),
        st.floats(min_value=-5.0, max_value=5.0),
    ),
)
def test_random_grid_updates_stay_clamped_and_consistent(
    grid_cells: int, ops: list, block: tuple
) -> None:
    """Random cell updates and block additions: every cell stays within the clamp, get() agrees
    with patch() and with the zero-copy grid views, and each grid's key is floor(cell / N)."""
    sg = _core.SuperGrid(grid_cells, 0.07, MODEL)
    ref: dict[tuple[int, int], float] = {}
    for x, y, d in ops:
        sg.update((x, y), d)
        v = np.float32(ref.get((x, y), 0.0)) + np.float32(d)
        ref[(x, y)] = float(np.clip(v, np.float32(MODEL.clamp_min), np.float32(MODEL.clamp_max)))
    for (x, y), v in ref.items():
        assert sg.get((x, y)) == np.float32(v)
        assert sg.key_of((x, y)) == (x // grid_cells, y // grid_cells)
    bx, by, bw, bh, bv = block
    sg.add_block((bx, by), np.full((bh, bw), bv, np.float32))
    lo, hi = sg.bounding_box()
    p = sg.patch(lo, hi[0] - lo[0] + 1, hi[1] - lo[1] + 1)
    assert ((p == 0) | ((p >= MODEL.clamp_min) & (p <= MODEL.clamp_max))).all()
    for k in sg.keys():
        gx0, gy0 = sg.grid_origin(k)
        view = sg.grid_array(k)
        assert np.array_equal(
            view, p[gy0 - lo[1] : gy0 - lo[1] + grid_cells, gx0 - lo[0] : gx0 - lo[0] + grid_cells]
        )
    for x, y in list(ref)[:10]:
        assert sg.get((x, y)) == p[y - lo[1], x - lo[0]]


@FAST
@given(
    keys=st.sets(st.tuples(st.integers(-1000, 1000), st.integers(-1000, 1000)), max_size=6),
    data=st.data(),
)
def test_random_grids_save_and_load_bit_exact(keys: set, data: st.DataObject) -> None:
    """Any grid contents (clamped log-odds, signed zeros) save and load back bit for bit."""
    m = HybridMap()
    vals = st.sampled_from([0.0, -0.0, MODEL.clamp_min, MODEL.clamp_max]) | st.floats(
        min_value=MODEL.clamp_min, max_value=MODEL.clamp_max, width=32
    )
    n = m.config.grid_cells
    for k in keys:
        m.supergrid.grid_array(k, True)[:] = np.asarray(
            data.draw(st.lists(vals, min_size=n, max_size=n)), np.float32
        )[None, :]
    with tempfile.TemporaryDirectory() as d:
        back = HybridMap.load(m.save(Path(d) / "m.hmap"))
    assert back.supergrid.keys() == m.supergrid.keys()
    for k in m.supergrid.keys():
        assert back.grid_array(k).tobytes() == m.grid_array(k).tobytes()


# --------------------------------------------------------------- loaders and parsers

PNG_SIG = b"\x89PNG\r\n\x1a\n"


@st.composite
def image_bytes(draw: st.DrawFn) -> bytes:
    """Random bytes, some behind a real PNG signature or a (possibly lying) PGM header."""
    body = draw(st.binary(max_size=400))
    kind = draw(st.sampled_from(["raw", "png", "pgm", "pgm-ascii"]))
    if kind == "png":
        return PNG_SIG + body
    if kind.startswith("pgm"):
        w, h = draw(st.integers(-5, 40000)), draw(st.integers(-5, 40000))
        maxval = draw(st.sampled_from([0, 1, 255, 65535, 70000]))
        magic = b"P5" if kind == "pgm" else b"P2"
        return magic + f"\n{w} {h}\n{maxval}\n".encode() + body
    return body


def _only_value_errors(fn, *args, **kw) -> None:  # type: ignore[no-untyped-def]
    try:
        fn(*args, **kw)
    except ValueError:
        pass


# Pillow warns (and the test configuration turns warnings into errors) for headers claiming more
# than 89 M pixels; beyond 179 M pixels it refuses them, which the loader reports as WorldError.
@pytest.mark.filterwarnings("ignore::PIL.Image.DecompressionBombWarning")
@FAST
@given(content=image_bytes(), suffix=st.sampled_from([".png", ".pgm"]), by_size=st.booleans())
def test_world_loader_on_random_image_bytes_raises_only_world_errors(
    content: bytes, suffix: str, by_size: bool
) -> None:
    """Any bytes in an image file: World.load returns a world or raises WorldError."""
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"w{suffix}"
        p.write_bytes(content)
        try:
            World.load(str(p), **({"size": (8.0, 6.0)} if by_size else {"resolution": 0.05}))
        except WorldError:
            pass


KEYS = ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode", "x"]
yaml_values = (
    st.none()
    | st.booleans()
    | st.integers(-10, 10)
    | st.floats(allow_nan=True)
    | st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
    | st.lists(st.floats(allow_nan=False, width=32), max_size=4)
)


@FAST
@given(
    meta=st.dictionaries(
        st.sampled_from(KEYS),
        yaml_values,
        max_size=8,
    ),
    raw=st.binary(max_size=200),
    use_raw=st.booleans(),
    with_image=st.booleans(),
)
def test_world_loader_on_random_yaml_raises_only_world_errors(
    meta: dict, raw: bytes, use_raw: bool, with_image: bool
) -> None:
    """Random map_server yaml (random bytes, or random values for the keys map_server reads):
    World.load returns a world or raises WorldError."""
    import yaml
    from PIL import Image

    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        if with_image:
            img = np.full((20, 20), 254, np.uint8)
            img[0, :] = 0
            Image.fromarray(img).save(folder / "m.pgm")
            meta = {
                "image": "m.pgm",
                "resolution": 0.05,
                "origin": [0.0, 0.0, 0.0],
                "negate": 0,
                "occupied_thresh": 0.65,
                "free_thresh": 0.196,
                **meta,
            }
        p = folder / "m.yaml"
        p.write_bytes(raw if use_raw else yaml.safe_dump(meta).encode())
        try:
            World.load(str(p))
        except WorldError:
            pass


FLASER = "FLASER 3 1.0 1.5 2.0 0.1 0.2 0.3 0.1 0.2 0.3 12.5 host 12.6\n"
token = st.sampled_from(
    [
        "FLASER",
        "3",
        "0",
        "-1",
        "1e400",
        "nan",
        "inf",
        "1.5",
        "abc",
        "",
        "host",
        "1_0",
        "99999999999999999999",
    ]
) | st.text(max_size=6)


@st.composite
def log_bytes(draw: st.DrawFn) -> bytes:
    """Random bytes, random token lines after FLASER, damaged copies of a good line, gzip of any
    of those, or a truncated gzip."""
    kind = draw(st.sampled_from(["raw", "tokens", "mutated", "gzip", "gzip-cut"]))
    if kind == "raw":
        return draw(st.binary(max_size=500))
    if kind == "tokens":
        lines = draw(st.lists(st.lists(token, max_size=20), max_size=5))
        return "".join("FLASER " + " ".join(t) + "\n" for t in lines).encode(
            "utf-8", "surrogatepass"
        )
    good = (FLASER * draw(st.integers(1, 4))).encode()
    if kind == "mutated":
        b = bytearray(good)
        for _ in range(draw(st.integers(1, 5))):
            i = draw(st.integers(0, len(b) - 1))
            b[i] = draw(st.integers(0, 255))
        return bytes(b)
    z = gzip.compress(good + draw(st.binary(max_size=100)))
    if kind == "gzip-cut":
        return z[: draw(st.integers(0, len(z) - 1))]
    return z


@FAST
@given(content=log_bytes())
def test_carmen_parser_on_random_bytes_raises_only_log_format_errors(content: bytes) -> None:
    """Any bytes as a CARMEN log: read_carmen returns scans or raises LogFormatError/ValueError;
    every scan it returns has finite ranges >= 0, one angle per range, and a finite pose."""
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "x.log"
        p.write_bytes(content)
        try:
            log = read_carmen(p)
        except (LogFormatError, ValueError):
            return
    assert len(log) >= 1
    for rec in log:
        assert rec.ranges.shape == rec.angles.shape and rec.num_beams >= 2
        assert np.isfinite(rec.ranges).all() and (rec.ranges >= 0).all()
        assert all(math.isfinite(v) for v in (*rec.pose, *rec.odom, rec.timestamp))


@FAST
@given(
    cell=st.sampled_from([0.05, 0.07]),
    ranges=st.lists(st.floats(min_value=0.05, max_value=5.0), min_size=181, max_size=181),
    pose=poses,
)
def test_hybrid_map_integrate_equals_dense_reference(
    cell: float, ranges: list, pose: tuple
) -> None:
    """The HybridMap facade (laser config, default window) agrees with DenseGrid exactly."""
    from hybridmap import MapConfig

    m = HybridMap(MapConfig(cell_size=cell))
    r = np.asarray(ranges)
    m.integrate(r, pose)
    dense = _core.DenseGrid(cell, m.model)
    dense.integrate(pose, r, m.angles, m.laser.max_range)
    a, ao = m.dense()
    b, bo = np.asarray(dense.array()), dense.origin
    assume(a.size > 0)
    lo = (min(ao[0], bo[0]), min(ao[1], bo[1]))
    hi = (max(ao[0] + a.shape[1], bo[0] + b.shape[1]), max(ao[1] + a.shape[0], bo[1] + b.shape[0]))
    shape = (hi[1] - lo[1], hi[0] - lo[0])
    assert _aligned(a, ao, lo, shape).tobytes() == _aligned(b, bo, lo, shape).tobytes()
