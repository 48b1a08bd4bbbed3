"""
hybridmap C++ core: occupancy grids, super grid, laser, motion, planning, references
"""

from __future__ import annotations

import collections.abc
import typing

import numpy
import numpy.typing

__all__: list[str] = [
    "DenseGrid",
    "Edge",
    "FollowParams",
    "FrontierGroup",
    "FrontierParams",
    "Gateway",
    "GatewayParams",
    "LaserSimulator",
    "LocalPlanner",
    "LookParams",
    "OctomapReference",
    "PlannerParams",
    "Pose2D",
    "Robot",
    "RouteGraph",
    "SensorModel",
    "SimEvent",
    "Simulation",
    "SuperGrid",
    "VfhCommand",
    "VfhParams",
    "VfhPlus",
    "Window",
    "WorldRaster",
    "cost_matrix",
    "detect_gateways",
    "detect_gateways_patch",
    "distance_transform",
    "extract_frontiers",
    "extract_grid_frontiers",
    "frontier_mask",
    "plan_in_supergrid",
    "reachable_reference",
    "snap_to_traversable",
]

class SensorModel:
    """
    Inverse sensor model: probabilities in, log-odds stored, clamped (OctoMap's defaults).
    """
    @staticmethod
    def logit(arg0: typing.SupportsFloat | typing.SupportsIndex) -> float: ...
    @staticmethod
    def probability(arg0: typing.SupportsFloat | typing.SupportsIndex) -> float: ...
    def __init__(
        self,
        p_hit: typing.SupportsFloat | typing.SupportsIndex = 0.7,
        p_miss: typing.SupportsFloat | typing.SupportsIndex = 0.4,
        p_min: typing.SupportsFloat | typing.SupportsIndex = 0.12,
        p_max: typing.SupportsFloat | typing.SupportsIndex = 0.97,
        p_free: typing.SupportsFloat | typing.SupportsIndex = 0.45,
        p_occupied: typing.SupportsFloat | typing.SupportsIndex = 0.55,
        hit_depth: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None: ...
    def apply(
        self,
        stored: typing.SupportsFloat | typing.SupportsIndex,
        update: typing.SupportsFloat | typing.SupportsIndex,
    ) -> float:
        """
        stored + update, clamped
        """
    def classify(self, log_odds: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        0 unknown, 1 free, 2 occupied, 3 uncertain
        """
    @property
    def clamp_max(self) -> float: ...
    @property
    def clamp_min(self) -> float: ...
    @property
    def free_threshold(self) -> float:
        """
        log-odds below which a cell is free
        """
    @property
    def hit(self) -> float:
        """
        log-odds added by a hit
        """
    @property
    def hit_depth(self) -> float:
        """
        metres beyond a beam's end point where its hit is credited
        """
    @property
    def miss(self) -> float:
        """
        log-odds added by a pass-through
        """
    @property
    def occupied_threshold(self) -> float:
        """
        log-odds above which a cell is occupied
        """
    @property
    def p_free(self) -> float: ...
    @property
    def p_hit(self) -> float: ...
    @property
    def p_max(self) -> float: ...
    @property
    def p_min(self) -> float: ...
    @property
    def p_miss(self) -> float: ...
    @property
    def p_occupied(self) -> float: ...

class SuperGrid:
    """
    Fixed-size occupancy grids in a hash map, created on first write, seen as one global grid.
    """
    def __init__(
        self,
        grid_cells: typing.SupportsInt | typing.SupportsIndex = 49,
        cell_size: typing.SupportsFloat | typing.SupportsIndex = 0.07,
        model: SensorModel = ...,
    ) -> None: ...
    def __len__(self) -> int: ...
    def add_block(
        self, origin: typing.Any, block: typing.Annotated[numpy.typing.ArrayLike, numpy.float32]
    ) -> None:
        """
        add a dense block of log-odds updates with clamping
        """
    def bounding_box(self) -> typing.Any:
        """
        ((min_x, min_y), (max_x, max_y)) inclusive cell bounds of all grids, or None
        """
    def cell_center(self, cell: typing.Any) -> tuple[float, float]: ...
    def clear(self) -> None: ...
    def export_dense(self) -> tuple[numpy.typing.NDArray[numpy.float32], tuple]:
        """
        (array, origin cell) over the bounding box of all grids
        """
    def get(self, cell: typing.Any) -> float:
        """
        log-odds of a cell; 0 where no grid exists (never allocates)
        """
    def grid_array(
        self, key: typing.Any, create: bool = False
    ) -> numpy.typing.NDArray[numpy.float32]:
        """
        zero-copy N x N float32 view (rows = local y) of one grid's log-odds; writes go to the map
        """
    def grid_origin(self, key: typing.Any) -> tuple:
        """
        global cell of a grid's local (0, 0)
        """
    def grid_patch(
        self, key: typing.Any, halo: typing.SupportsInt | typing.SupportsIndex
    ) -> tuple[numpy.typing.NDArray[numpy.float32], tuple]:
        """
        (array, origin) of a grid plus a halo of neighbour cells
        """
    def has_grid(self, key: typing.Any) -> bool: ...
    def key_of(self, cell: typing.Any) -> tuple:
        """
        grid key (floor(gx / N), floor(gy / N)) of a global cell
        """
    def key_of_world(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
    ) -> tuple: ...
    def keys(self) -> list:
        """
        keys of all allocated grids, sorted
        """
    def local_of(self, cell: typing.Any) -> tuple: ...
    def memory_bytes(self) -> int: ...
    def patch(
        self,
        origin: typing.Any,
        width: typing.SupportsInt | typing.SupportsIndex,
        height: typing.SupportsInt | typing.SupportsIndex,
    ) -> numpy.typing.NDArray[numpy.float32]:
        """
        dense copy of a rectangle: element [r, c] is cell origin + (c, r); absent grids read 0
        """
    def set(self, cell: typing.Any, value: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    def state(self, cell: typing.Any) -> int: ...
    def update(self, cell: typing.Any, delta: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        add a log-odds update with clamping
        """
    def world_to_cell(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
    ) -> tuple:
        """
        global cell (floor(x / cell), floor(y / cell))
        """
    @property
    def cell_size(self) -> float: ...
    @property
    def grid_cells(self) -> int: ...
    @property
    def grid_count(self) -> int: ...
    @property
    def model(self) -> SensorModel: ...

class Window:
    """
    Robot-centred window: one scan integrated, then added onto the super grid.
    """
    @staticmethod
    def min_side(
        max_range: typing.SupportsFloat | typing.SupportsIndex,
        cell_size: typing.SupportsFloat | typing.SupportsIndex,
    ) -> int: ...
    def __init__(
        self,
        side: typing.SupportsInt | typing.SupportsIndex,
        cell_size: typing.SupportsFloat | typing.SupportsIndex = 0.07,
        model: SensorModel = ...,
    ) -> None: ...
    def insert(
        self,
        map: SuperGrid,
        pose: typing.Any,
        ranges: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_range: typing.SupportsFloat | typing.SupportsIndex,
        drop_invalid: bool = False,
    ) -> int:
        """
        integrate and transfer in one call
        """
    def integrate(
        self,
        pose: typing.Any,
        ranges: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_range: typing.SupportsFloat | typing.SupportsIndex,
        drop_invalid: bool = False,
    ) -> int:
        """
        integrate one scan (sensor pose, ranges, beam angles relative to the heading); returns beams used
        """
    def marks(self) -> numpy.typing.NDArray[numpy.uint8]:
        """
        zero-copy view of the last scan's marks: 0 untouched, 1 pass-through (miss), 2 or 3 hit
        """
    def transfer(self, map: SuperGrid) -> None:
        """
        add the last scan onto the super grid
        """
    @property
    def origin(self) -> tuple: ...
    @property
    def side(self) -> int: ...

class DenseGrid:
    """
    Global-grid baseline: one dense grid grown over what is observed.
    """
    def __init__(
        self,
        cell_size: typing.SupportsFloat | typing.SupportsIndex = 0.07,
        model: SensorModel = ...,
        growth_cells: typing.SupportsInt | typing.SupportsIndex = 64,
    ) -> None: ...
    def array(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        zero-copy view of the whole grid (rows = y); invalidated when the grid grows
        """
    def get(self, cell: typing.Any) -> float: ...
    def integrate(
        self,
        pose: typing.Any,
        ranges: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_range: typing.SupportsFloat | typing.SupportsIndex,
        drop_invalid: bool = False,
    ) -> int: ...
    def memory_bytes(self) -> int: ...
    def patch(
        self,
        origin: typing.Any,
        width: typing.SupportsInt | typing.SupportsIndex,
        height: typing.SupportsInt | typing.SupportsIndex,
    ) -> numpy.typing.NDArray[numpy.float32]: ...
    def world_to_cell(
        self,
        arg0: typing.SupportsFloat | typing.SupportsIndex,
        arg1: typing.SupportsFloat | typing.SupportsIndex,
    ) -> tuple: ...
    @property
    def cell_size(self) -> float: ...
    @property
    def height(self) -> int: ...
    @property
    def model(self) -> SensorModel: ...
    @property
    def origin(self) -> tuple: ...
    @property
    def width(self) -> int: ...

class WorldRaster:
    """
    Binary world raster with a solid border, as Stage reads a bitmap.

    ``occupancy[py, px]`` nonzero means pixel (px, py) is an obstacle; row 0 is the bottom (lowest y).
    Pixel (px, py) covers [x0 + px*res_x, x0 + (px+1)*res_x) x [y0 + py*res_y, y0 + (py+1)*res_y);
    pixels may be anisotropic (a bitmap stretched to the world size). Everything outside is occupied.
    Immutable.
    """
    def __getstate__(self) -> tuple[typing.Any, float, float, float, float]: ...
    def __init__(
        self,
        occupancy: numpy.ndarray,
        res_x: typing.SupportsFloat | typing.SupportsIndex,
        res_y: typing.SupportsFloat | typing.SupportsIndex,
        x0: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        y0: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None:
        """
        occupancy: 2-D uint8 or bool array, rows bottom-up, nonzero = obstacle (copied). res_x, res_y: pixel size in metres (> 0). x0, y0: world coordinates of the bottom-left corner of pixel (0, 0). Raises ValueError naming a bad value.
        """
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def clear_of(self, radius: typing.SupportsFloat | typing.SupportsIndex) -> numpy.ndarray:
        """
        uint8 mask (height, width), 1 where clearance() > radius, streamed from the distance transform (no whole-world array of doubles)
        """
    def clearance(self) -> numpy.ndarray:
        """
        Read-only float64 array (height, width): Euclidean distance in metres from each pixel centre to the nearest occupied pixel centre, the ring just outside the raster counting as occupied. Cached.
        """
    def default_start(
        self, radius: typing.SupportsFloat | typing.SupportsIndex
    ) -> tuple[float, float]:
        """
        (x, y) world centre of the pixel of greatest clearance within the largest region a disc of this radius can reach (regions as reachable_mask; ties: greatest clearance, then first pixel in row-major order); max_clearance_point() when no pixel has clearance > radius
        """
    def disc_fits(self, radius: typing.SupportsFloat | typing.SupportsIndex) -> numpy.ndarray:
        """
        uint8 mask (height, width), 1 where disc_free(p, radius) at one of the pixel's 3 x 3 samples p (its centre and the points a third of a pixel from it): the exact footprint test on a lattice a third of a pixel apart; clear_of(radius) (clearance between pixel centres) also passes gaps up to half a pixel diagonal narrower than the disc
        """
    def disc_free(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        radius: typing.SupportsFloat | typing.SupportsIndex,
    ) -> bool:
        """
        True iff no occupied pixel (nor the outside) lies strictly inside the disc (exact rectangle test)
        """
    def disc_reachable_mask(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        radius: typing.SupportsFloat | typing.SupportsIndex,
    ) -> numpy.ndarray:
        """
        uint8 mask (height, width) of the pixels a disc of this radius can reach from (x, y) through gaps it truly fits through: 8-connected flood fill over the pixels of disc_fits(radius) (the ground truth of coverage_reachable)
        """
    def max_clearance_point(self) -> tuple[float, float]:
        """
        (x, y) world centre of the free pixel of greatest clearance; ValueError if nothing is free
        """
    def occupied(
        self,
        px: typing.SupportsInt | typing.SupportsIndex,
        py: typing.SupportsInt | typing.SupportsIndex,
    ) -> bool:
        """
        True if pixel (px, py) is occupied or outside the raster
        """
    def occupied_at(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
    ) -> bool:
        """
        True if world point (x, y) is in an occupied pixel or outside the raster
        """
    def reachable_free(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        radius: typing.SupportsFloat | typing.SupportsIndex,
    ) -> numpy.ndarray:
        """
        uint8 mask (height, width) of the free pixels a disc robot starting at (x, y) can sweep: free pixels within radius + half a pixel diagonal of a disc_reachable_mask centre (the coverage denominator)
        """
    def reachable_mask(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        radius: typing.SupportsFloat | typing.SupportsIndex,
    ) -> numpy.ndarray:
        """
        uint8 mask (height, width) of pixels whose centre a disc of this radius can reach from (x, y): 8-connected flood fill over pixels with clearance > radius (the explorer's convention on map cells; the coverage reference uses disc_reachable_mask)
        """
    @property
    def height(self) -> int:
        """
        pixels along y
        """
    @property
    def height_m(self) -> float:
        """
        extent along y, metres
        """
    @property
    def occupancy(self) -> numpy.ndarray:
        """
        read-only uint8 view (0/1) of the raster, shape (height, width), row 0 = lowest y
        """
    @property
    def occupied_count(self) -> int:
        """
        number of occupied pixels
        """
    @property
    def origin(self) -> tuple[float, float]:
        """
        (x0, y0): world coordinates of the raster's bottom-left corner
        """
    @property
    def res_x(self) -> float:
        """
        pixel width, metres
        """
    @property
    def res_y(self) -> float:
        """
        pixel height, metres
        """
    @property
    def shape(self) -> tuple[int, int]:
        """
        (height, width) in pixels, as the occupancy array
        """
    @property
    def width(self) -> int:
        """
        pixels along x
        """
    @property
    def width_m(self) -> float:
        """
        extent along x, metres
        """

class LaserSimulator:
    """
    Simulated 2-D laser (default SICK LMS200: 181 beams over 180 degrees, capped at 4 m, sigma 0.01 m).

    Beam i points at heading - fov/2 + i*fov/(n_beams-1). Each beam is traced exactly (Amanatides-Woo)
    to the first occupied pixel; a beam with no hit within max_range returns exactly max_range ("no
    return"). Hits get seeded Gaussian noise, clamped to [0, max_range); with probability ``dropout`` a
    beam returns NaN.
    """
    @staticmethod
    def cast(
        world: WorldRaster,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        angle: typing.SupportsFloat | typing.SupportsIndex,
        max_range: typing.SupportsFloat | typing.SupportsIndex,
    ) -> float:
        """
        noise-free range of one ray at world angle `angle`, capped at max_range
        """
    @staticmethod
    def cast_pixelwise(
        world: WorldRaster,
        x: typing.SupportsFloat | typing.SupportsIndex,
        y: typing.SupportsFloat | typing.SupportsIndex,
        angle: typing.SupportsFloat | typing.SupportsIndex,
        max_range: typing.SupportsFloat | typing.SupportsIndex,
    ) -> float:
        """
        cast() by a plain pixel-by-pixel walk (reference for tests and benchmarks)
        """
    def __init__(
        self,
        n_beams: typing.SupportsInt | typing.SupportsIndex = 181,
        fov: typing.SupportsFloat | typing.SupportsIndex = 3.141592653589793,
        max_range: typing.SupportsFloat | typing.SupportsIndex = 4.0,
        noise_sigma: typing.SupportsFloat | typing.SupportsIndex = 0.01,
        dropout: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        seed: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> None:
        """
        Raises ValueError naming a bad value (n_beams >= 2, fov in (0, 2*pi], max_range > 0, noise_sigma >= 0, dropout in [0, 1]).
        """
    def __repr__(self) -> str: ...
    def reseed(self, seed: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        restart the noise generator
        """
    def scan(self, world: WorldRaster, pose: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        One whole scan from the sensor pose (Pose2D or (x, y, theta)): float64 array of n_beams ranges
        """
    @property
    def angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        beam angles relative to the heading, radians (float64 array, a copy)
        """
    @property
    def dropout(self) -> float:
        """
        probability that a beam returns NaN
        """
    @property
    def fov(self) -> float:
        """
        field of view, radians
        """
    @property
    def max_range(self) -> float:
        """
        range cap, metres
        """
    @property
    def n_beams(self) -> int: ...
    @property
    def noise_sigma(self) -> float:
        """
        range noise std. dev., metres
        """
    @property
    def seed(self) -> int:
        """
        seed of the last (re)seeding
        """

class Pose2D:
    """
    Planar pose in the world frame: x, y in metres, theta in radians.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: Pose2D) -> bool: ...
    def __getitem__(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> float: ...
    def __getstate__(self) -> tuple[float, float, float]: ...
    def __init__(
        self,
        x: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        y: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        theta: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None: ...
    def __iter__(self) -> collections.abc.Iterator: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    @property
    def theta(self) -> float:
        """
        radians
        """
    @theta.setter
    def theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def x(self) -> float:
        """
        metres
        """
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def y(self) -> float:
        """
        metres
        """
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class Robot:
    """
    Unicycle robot with a disc footprint (Pioneer 2DX: radius 0.25 m, v <= 0.5 m/s, w <= 90 deg/s).

    ``step`` clamps (v, w) to the limits, integrates the arc exactly over dt and checks the footprint
    against the world along the way (at most 0.05 m, half a pixel and half the radius apart, and at
    the end). A colliding move is refused: the pose stays, ``collisions`` grows, step returns False.
    """
    def __init__(
        self,
        pose: typing.Any = None,
        radius: typing.SupportsFloat | typing.SupportsIndex = 0.25,
        v_max: typing.SupportsFloat | typing.SupportsIndex = 0.5,
        w_max: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966,
    ) -> None:
        """
        pose: Pose2D or (x, y, theta) (default origin). Raises ValueError naming a bad value.
        """
    def __repr__(self) -> str: ...
    def in_collision(self, world: WorldRaster) -> bool:
        """
        True if the footprint meets an obstacle now
        """
    def reset_counters(self) -> None:
        """
        zero collisions, path_length and steps
        """
    def set_pose(self, pose: typing.Any) -> None:
        """
        teleport (no collision check, counters kept); theta is wrapped to (-pi, pi]
        """
    def step(
        self,
        world: WorldRaster,
        v: typing.SupportsFloat | typing.SupportsIndex,
        w: typing.SupportsFloat | typing.SupportsIndex,
        dt: typing.SupportsFloat | typing.SupportsIndex,
    ) -> bool:
        """
        apply (v, w) for dt seconds; True if moved, False if refused by a collision
        """
    @property
    def collisions(self) -> int:
        """
        number of refused moves
        """
    @property
    def path_length(self) -> float:
        """
        metres travelled over accepted moves
        """
    @property
    def pose(self) -> Pose2D:
        """
        current pose (a copy); assigning teleports, like set_pose
        """
    @pose.setter
    def pose(self, arg1: typing.Any) -> None: ...
    @property
    def radius(self) -> float:
        """
        footprint radius, metres
        """
    @property
    def steps(self) -> int:
        """
        number of step calls
        """
    @property
    def v_max(self) -> float:
        """
        speed limit, m/s
        """
    @property
    def w_max(self) -> float:
        """
        turn-rate limit, rad/s
        """

class Edge:
    """
    Edge of a grid: NORTH = +y (local row N-1), EAST = +x, SOUTH = -y, WEST = -x.

    Members:

      NORTH

      EAST

      SOUTH

      WEST
    """

    EAST: typing.ClassVar[Edge]
    NORTH: typing.ClassVar[Edge]
    SOUTH: typing.ClassVar[Edge]
    WEST: typing.ClassVar[Edge]
    __members__: typing.ClassVar[dict[str, Edge]]
    @typing.overload
    def __eq__(self, other: Edge) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: Edge) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def opposite(self) -> Edge:
        """
        the facing edge of the adjacent grid
        """
    @property
    def step(self) -> tuple[int, int]:
        """
        (dx, dy) from a grid to the grid across this edge: NORTH (0, 1), EAST (1, 0), ...
        """
    @property
    def value(self) -> int: ...

class Gateway:
    """
    A metric gateway (paper §II-C): a maximal run of edge cells free with clearance on both sides.
    """
    def __eq__(self, other: Gateway) -> bool: ...
    def __hash__(self) -> int: ...
    def __repr__(self) -> str: ...
    @property
    def cells(self) -> int:
        """
        last - first + 1
        """
    @property
    def center(self) -> tuple[float, float]:
        """
        world (x, y) of the run's centre on the line between the two grids
        """
    @property
    def edge(self) -> Edge: ...
    @property
    def first(self) -> int:
        """
        first cell along the edge, local coordinate (x for NORTH/SOUTH, y for EAST/WEST)
        """
    @property
    def key(self) -> tuple[int, int]:
        """
        grid key (ix, iy)
        """
    @property
    def last(self) -> int:
        """
        last cell along the edge (inclusive)
        """
    @property
    def width(self) -> float:
        """
        metres: cells * cell size
        """

class GatewayParams:
    """
    Parameters of gateway detection.
    """
    def __init__(
        self,
        lookahead_cells: typing.SupportsInt | typing.SupportsIndex = 5,
        min_width_cells: typing.SupportsInt | typing.SupportsIndex = 8,
    ) -> None: ...
    def validate(self, grid_cells: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def lookahead_cells(self) -> int:
        """
        cells checked perpendicular to the edge on each side (0.35 m = 5 cells)
        """
    @lookahead_cells.setter
    def lookahead_cells(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def min_width_cells(self) -> int:
        """
        shortest run that is a gateway (8 cells)
        """
    @min_width_cells.setter
    def min_width_cells(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class PlannerParams:
    """
    Cost of the local planner. A step of length s into cell v costs
    s * (1 + w_obstacle * max(0, (obstacle_influence - clearance) / obstacle_influence)
          + w_edge * max(0, (edge_margin - edge_distance) / edge_margin)
          + w_safety * max(0, (robot_radius + safety_margin - clearance) / safety_margin))
    + w_turn * (heading change in 45 degree units). Lengths in metres.
    """

    allow_unknown: bool
    def __init__(
        self,
        robot_radius: typing.SupportsFloat | typing.SupportsIndex = 0.25,
        w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05,
        w_obstacle: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        obstacle_influence: typing.SupportsFloat | typing.SupportsIndex = 0.6,
        w_edge: typing.SupportsFloat | typing.SupportsIndex = 0.5,
        edge_margin: typing.SupportsFloat | typing.SupportsIndex = 0.35,
        allow_unknown: bool = False,
        start_escape_radius: typing.SupportsFloat | typing.SupportsIndex = 0.35,
        bucket_queue: bool = True,
        safety_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        w_safety: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None: ...
    def __repr__(self) -> str: ...
    def validate(self) -> None: ...
    @property
    def bucket_queue(self) -> bool:
        """
        Dijkstra's queue: True = buckets one cell wide (Dial's), False = a binary heap; same costs
        """
    @bucket_queue.setter
    def bucket_queue(self, arg0: bool) -> None: ...
    @property
    def edge_margin(self) -> float:
        """
        m
        """
    @edge_margin.setter
    def edge_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def obstacle_influence(self) -> float:
        """
        m
        """
    @obstacle_influence.setter
    def obstacle_influence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def robot_radius(self) -> float:
        """
        m; cells with clearance <= this are blocked
        """
    @robot_radius.setter
    def robot_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def safety_margin(self) -> float:
        """
        m; band beyond robot_radius whose clearance costs w_safety more (0: none)
        """
    @safety_margin.setter
    def safety_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def start_escape_radius(self) -> float:
        """
        m; non-occupied cells this close to the start are traversable
        """
    @start_escape_radius.setter
    def start_escape_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_edge(self) -> float: ...
    @w_edge.setter
    def w_edge(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_obstacle(self) -> float: ...
    @w_obstacle.setter
    def w_obstacle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_safety(self) -> float: ...
    @w_safety.setter
    def w_safety(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_turn(self) -> float:
        """
        m-equivalent per 45 degrees of heading change; 0 = plain Dijkstra
        """
    @w_turn.setter
    def w_turn(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class LocalPlanner:
    """
    Dijkstra / A* on one patch, 8-connected, no corner cutting past occupied cells.
    Traversable: free (or unknown if allowed) with clearance > robot_radius, plus the
    non-occupied cells within start_escape_radius of the start. Cells are global (gx, gy).
    """
    def __init__(
        self,
        patch: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
        origin: typing.Any,
        cell_size: typing.SupportsFloat | typing.SupportsIndex = 0.07,
        params: PlannerParams = ...,
        grid_rect: typing.Any = None,
        model: SensorModel = ...,
    ) -> None:
        """
        patch: float32 log-odds, element [r, c] = global cell origin + (c, r).
        grid_rect: (x0, y0, width, height) of the grid in patch columns/rows for the edge penalty, or None.
        model: the SensorModel that classifies cells (free below p_free, occupied above p_occupied).
        """
    def best_near(
        self,
        center: typing.Any,
        radius: typing.SupportsInt | typing.SupportsIndex,
        region: typing.Any = None,
    ) -> tuple:
        """
        (score, (gx, gy)) of the cell within `radius` cells of `center` (a disc) and inside `region`
        (x0, y0, width, height in patch columns/rows, or None) that minimises cost + 2 * distance (m);
        the first in row-major order on ties; (inf, None) if none is reachable
        """
    def contains(self, cell: typing.Any) -> bool: ...
    def cost(self, goal: typing.Any) -> float:
        """
        least cost from the last search's start (inf if unreachable)
        """
    def costs(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        float64 array shaped like the patch (rows = y): cost of every cell, inf if unreachable
        """
    def open_cells(self, cells: typing.Any) -> int:
        """
        make the non-occupied cells of (k, 2) global cells traversable whatever their clearance (cells the
        robot's centre has been in); call before search. Returns how many it opened.
        """
    def path(self, goal: typing.Any) -> numpy.typing.NDArray[numpy.int64]:
        """
        int64 (k, 2) global cells from start to goal inclusive; (0, 2) if unreachable
        """
    def path_cost(self, cells: typing.Any) -> float:
        """
        cost of walking a sequence of 8-adjacent cells (inf if a step is illegal)
        """
    def plan_astar(
        self, start: typing.Any, goal: typing.Any
    ) -> tuple[float, numpy.typing.NDArray[numpy.int64]]:
        """
        A* with the octile heuristic: (cost, path) with the same optimal cost as search + cost;
        leaves the last search's results untouched
        """
    def search(self, start: typing.Any, targets: typing.Any = None) -> None:
        """
        Dijkstra from start (gx, gy) to every cell; then query cost / path / costs.
        targets: (k, 2) global cells or None; if given, the search stops once their costs are final
        (exact for them and for every cell no dearer than the dearest reachable one; other cells may read
        inf or more), with the same costs and paths for them as a whole search.
        """
    def search_best(
        self,
        start: typing.Any,
        targets: typing.Any,
        offsets: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex],
    ) -> int:
        """
        Dijkstra from start that stops once the target of least cost + offset is known; returns its first
        index (-1 if no target is reachable). cost / path are exact for it (and for every target tied with
        it); other cells may read more or inf. offsets: one finite value >= 0 per target.
        """
    @property
    def cell_size(self) -> float: ...
    @property
    def clearance(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        read-only float64 view: metres from each cell centre to the nearest occupied cell centre
        """
    @property
    def directional(self) -> bool:
        """
        True when searches carry the heading (w_turn > 0)
        """
    @property
    def height(self) -> int: ...
    @property
    def origin(self) -> tuple[int, int]: ...
    @property
    def params(self) -> PlannerParams: ...
    @property
    def searched(self) -> bool: ...
    @property
    def start(self) -> typing.Any: ...
    @property
    def step_factor(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        per-metre cost factor of entering each cell (>= 1)
        """
    @property
    def traversable(self) -> numpy.typing.NDArray[numpy.uint8]:
        """
        read-only uint8 view: 1 where traversable (without any start escape zone)
        """
    @property
    def width(self) -> int: ...

class RouteGraph:
    """
    Directed graph over gateways (and area hubs) in compressed-row form: node u's out-edges are
    targets[offsets[u]:offsets[u + 1]] with their weights. Searched by astar.
    """
    def __init__(
        self,
        offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64],
        targets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64],
        weights: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> None: ...
    def astar(
        self,
        start_edges: collections.abc.Sequence[
            tuple[
                typing.SupportsInt | typing.SupportsIndex,
                typing.SupportsFloat | typing.SupportsIndex,
            ]
        ],
        goal_edges: collections.abc.Sequence[
            tuple[
                typing.SupportsInt | typing.SupportsIndex,
                typing.SupportsFloat | typing.SupportsIndex,
            ]
        ],
        direct: typing.SupportsFloat | typing.SupportsIndex,
        heuristic: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
    ) -> tuple[list[int], float, int]:
        """
        (nodes, cost, expanded): A* from a virtual start linked to each (node, weight) of start_edges to a
        virtual goal linked from each (node, weight) of goal_edges; `direct` is the start-goal link's cost
        (inf: none). nodes = the route without the virtual ends ([] when the direct link is best, and
        cost inf when the goal is unreachable). Queue order (f, g, node): deterministic.
        """
    def distances(
        self,
        sources: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
        targets: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        float64 (len(sources), len(targets)): least cost from each source node to each target node (inf if
        unreachable); one Dijkstra per source, stopped once every target is settled.
        """
    @property
    def edge_count(self) -> int: ...
    @property
    def node_count(self) -> int: ...

class FrontierParams:
    """
    Parameters of frontier extraction (validated on construction).
    """
    def __init__(
        self,
        min_size: typing.SupportsInt | typing.SupportsIndex = 3,
        k: typing.SupportsInt | typing.SupportsIndex = 1,
        kmeans_iterations: typing.SupportsInt | typing.SupportsIndex = 20,
    ) -> None: ...
    def __repr__(self) -> str: ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first bad field.
        """
    @property
    def k(self) -> int:
        """
        representatives per group (>= 1); a group gets min(k, size)
        """
    @k.setter
    def k(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def kmeans_iterations(self) -> int:
        """
        Lloyd iterations bound (>= 0)
        """
    @kmeans_iterations.setter
    def kmeans_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def min_size(self) -> int:
        """
        groups with fewer cells are dropped (>= 1)
        """
    @min_size.setter
    def min_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class FrontierGroup:
    """
    One frontier: a maximal 8-connected set of frontier cells.
    """
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    @property
    def cells(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (n, 2) int64 array of global cells (gx, gy), row-major order (by y, then x)
        """
    @property
    def mean(self) -> tuple[float, float]:
        """
        mean (x, y) of the cells' global indices; world point = (mean + 0.5) * cell_size
        """
    @property
    def representatives(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (m, 2) int64 array of distinct global cells (m <= k): K-means centres snapped to the group
        """
    @property
    def size(self) -> int:
        """
        number of cells
        """

class VfhParams:
    """
    Parameters of VFH+ (Ulrich & Borenstein 1998); metres, radians, seconds. Validated when a
    VfhPlus is built (or by validate()).
    """
    def __init__(
        self,
        *,
        robot_radius: typing.SupportsFloat | typing.SupportsIndex = 0.25,
        safety_distance: typing.SupportsFloat | typing.SupportsIndex = 0.1,
        window_radius: typing.SupportsFloat | typing.SupportsIndex = 2.0,
        sector_deg: typing.SupportsFloat | typing.SupportsIndex = 5.0,
        a: typing.SupportsFloat | typing.SupportsIndex = 5.0,
        tau_low: typing.SupportsFloat | typing.SupportsIndex = 2.0,
        tau_high: typing.SupportsFloat | typing.SupportsIndex = 4.0,
        wide_valley_sectors: typing.SupportsInt | typing.SupportsIndex = 16,
        mu1: typing.SupportsFloat | typing.SupportsIndex = 5.0,
        mu2: typing.SupportsFloat | typing.SupportsIndex = 2.0,
        mu3: typing.SupportsFloat | typing.SupportsIndex = 2.0,
        v_max: typing.SupportsFloat | typing.SupportsIndex = 0.5,
        w_max: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966,
        turn_gain: typing.SupportsFloat | typing.SupportsIndex = 1.5,
        turn_in_place_angle: typing.SupportsFloat | typing.SupportsIndex = 1.0471975511965979,
        min_turn_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        density_max: typing.SupportsFloat | typing.SupportsIndex = 10.0,
        slow_distance: typing.SupportsFloat | typing.SupportsIndex = 0.5,
        arrival_distance: typing.SupportsFloat | typing.SupportsIndex = 0.3,
        ignore_beyond_target: bool = True,
        remember_unseen: bool = False,
        follow_clear_segment: bool = True,
        narrow_speed: typing.SupportsFloat | typing.SupportsIndex = 0.2,
        segment_deviation: typing.SupportsFloat | typing.SupportsIndex = 0.7853981633974483,
        segment_hold: typing.SupportsFloat | typing.SupportsIndex = 0.5,
        segment_take: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        crawl_speed: typing.SupportsFloat | typing.SupportsIndex = 0.1,
        via_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        escape_distance: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        escape_after: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> None: ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first bad field.
        """
    @property
    def a(self) -> float:
        """
        magnitude a - b d^2 at d = 0; b = (a - 1) / d_max^2 (a >= 1)
        """
    @a.setter
    def a(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def arrival_distance(self) -> float:
        """
        slow-down distance near the target (m)
        """
    @arrival_distance.setter
    def arrival_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def b(self) -> float:
        """
        b = (a - 1) / window_radius^2
        """
    @property
    def crawl_speed(self) -> float:
        """
        speed cap (m/s) on a segment tighter than r_r + d_s
        """
    @crawl_speed.setter
    def crawl_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def density_max(self) -> float:
        """
        h_m: heading-sector density at which v = 0
        """
    @density_max.setter
    def density_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def escape_after(self) -> int:
        """
        the escape starts after this many consecutive steps without an opening or clear segment
        """
    @escape_after.setter
    def escape_after(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def escape_distance(self) -> float:
        """
        wedged (no opening, no clear segment): follow a crawl-checked segment of this length in
        the least-cost direction, getting no nearer to any point than the robot is (m; 0 = off)
        """
    @escape_distance.setter
    def escape_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def follow_clear_segment(self) -> bool:
        """
        follow the segment to a target in view that keeps r_r + d_s from every scan point, even where the histogram blocks its direction
        """
    @follow_clear_segment.setter
    def follow_clear_segment(self, arg0: bool) -> None: ...
    @property
    def ignore_beyond_target(self) -> bool:
        """
        ignore points farther than target distance + r_r + d_s in the histograms
        """
    @ignore_beyond_target.setter
    def ignore_beyond_target(self, arg0: bool) -> None: ...
    @property
    def min_turn_radius(self) -> float:
        """
        smallest turning radius for the mask (m); 0 = turns in place
        """
    @min_turn_radius.setter
    def min_turn_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def mu1(self) -> float:
        """
        cost weight of the target direction (mu1 > mu2 + mu3)
        """
    @mu1.setter
    def mu1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def mu2(self) -> float:
        """
        cost weight of the current heading
        """
    @mu2.setter
    def mu2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def mu3(self) -> float:
        """
        cost weight of the previous direction
        """
    @mu3.setter
    def mu3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def narrow_speed(self) -> float:
        """
        speed cap on such a segment (m/s)
        """
    @narrow_speed.setter
    def narrow_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def near_miss(self) -> float:
        """
        m: a segment failing the crawl check by less than this is reported (VfhCommand.near_miss)
        """
    @near_miss.setter
    def near_miss(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def remember_unseen(self) -> bool:
        """
        remember scan points (within the window) while they are outside the field of view
        """
    @remember_unseen.setter
    def remember_unseen(self, arg0: bool) -> None: ...
    @property
    def robot_radius(self) -> float:
        """
        robot radius r_r (m)
        """
    @robot_radius.setter
    def robot_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def safety_distance(self) -> float:
        """
        d_s; obstacles enlarged by r_r + d_s (m)
        """
    @safety_distance.setter
    def safety_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def sector_deg(self) -> float:
        """
        histogram resolution alpha (deg, divides 360)
        """
    @sector_deg.setter
    def sector_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def segment_deviation(self) -> float:
        """
        follow a clear segment only when the best opening is farther than this from the target (rad)
        """
    @segment_deviation.setter
    def segment_deviation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def segment_hold(self) -> float:
        """
        hysteresis: a followed segment is kept while it keeps r_r + segment_hold * d_s (in [0, 1])
        """
    @segment_hold.setter
    def segment_hold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def segment_take(self) -> float:
        """
        crawling: a segment is taken when it keeps r_r + segment_take * d_s (in [0, 1])
        """
    @segment_take.setter
    def segment_take(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def slow_distance(self) -> float:
        """
        slow-down distance for obstacles straight ahead (m)
        """
    @slow_distance.setter
    def slow_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def tau_high(self) -> float:
        """
        binary hysteresis: blocked above this
        """
    @tau_high.setter
    def tau_high(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def tau_low(self) -> float:
        """
        binary hysteresis: free below this
        """
    @tau_low.setter
    def tau_low(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def turn_gain(self) -> float:
        """
        w = turn_gain * heading error (1/s)
        """
    @turn_gain.setter
    def turn_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def turn_in_place_angle(self) -> float:
        """
        v = 0 above this heading error (rad)
        """
    @turn_in_place_angle.setter
    def turn_in_place_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def v_max(self) -> float:
        """
        speed limit (m/s)
        """
    @v_max.setter
    def v_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def via_radius(self) -> float:
        """
        narrow passages: two-segment ways through a via point within this distance (m; 0 = off)
        """
    @via_radius.setter
    def via_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def w_max(self) -> float:
        """
        turn-rate limit (rad/s)
        """
    @w_max.setter
    def w_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def wide_valley_sectors(self) -> int:
        """
        s_max (sectors)
        """
    @wide_valley_sectors.setter
    def wide_valley_sectors(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def window_radius(self) -> float:
        """
        active region radius d_max (m)
        """
    @window_radius.setter
    def window_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class VfhCommand:
    """
    Output of one VFH+ step.
    """
    def __repr__(self) -> str: ...
    @property
    def blocked(self) -> bool:
        """
        no opening and no escape: v = 0 and turning toward the target side
        """
    @property
    def direction(self) -> float:
        """
        chosen steering direction (world, rad, (-pi, pi]); the target direction when blocked
        """
    @property
    def escaping(self) -> bool:
        """
        no opening, but an escape segment (VfhParams.escape_distance) is followed
        """
    @property
    def near_miss(self) -> bool:
        """
        a segment failed the crawl check by less than VfhParams.near_miss, and none was clear
        """
    @property
    def obstacle_distance(self) -> float:
        """
        nearest scan point (m), inf if none
        """
    @property
    def shut(self) -> bool:
        """
        the way to the target was shut in the histogram
        """
    @property
    def v(self) -> float:
        """
        forward speed (m/s), in [0, v_max]
        """
    @property
    def w(self) -> float:
        """
        turn rate (rad/s), in [-w_max, w_max]; positive = left
        """

class VfhPlus:
    """
    VFH+ obstacle avoidance driven by a laser scan, with state (previous binary histogram,
    direction, speed, and obstacle points remembered while outside the field of view).
    Histograms are in world-fixed sectors; the robot never drives backwards.
    """
    def __init__(self, params: VfhParams = ...) -> None: ...
    def compute(
        self,
        pose: typing.Any,
        ranges: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_range: typing.SupportsFloat | typing.SupportsIndex,
        target: typing.Any,
    ) -> VfhCommand:
        """
        One VFH+ step.

        Args:
            pose: (x, y, theta) or an object with x, y, theta (world frame; laser at the robot centre).
            ranges, angles: 1-D float64 arrays (no copy when float64 contiguous); angles relative to the
                heading. Beams >= max_range, NaN, inf or <= 0 are no obstacle.
            max_range: laser range (m), > 0.
            target: (x, y) in the world frame.

        Returns:
            VfhCommand(v, w, blocked, direction, obstacle_distance).
        """
    def reset(self) -> None:
        """
        Forgets the previous binary histogram, direction, speed and remembered points.
        """
    def sector_angle(self, k: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        world angle of the centre of sector k
        """
    def sector_of(self, angle: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        sector containing a world angle
        """
    @property
    def binary_histogram(self) -> numpy.typing.NDArray[numpy.uint8]:
        """
        uint8 array (sectors,): 1 = blocked
        """
    @property
    def masked_histogram(self) -> numpy.typing.NDArray[numpy.uint8]:
        """
        uint8 array (sectors,): 1 = blocked or beyond the turning limits
        """
    @property
    def memory_size(self) -> int:
        """
        number of remembered obstacle points
        """
    @property
    def params(self) -> VfhParams: ...
    @property
    def primary_histogram(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        float64 array (sectors,) of the last step's primary polar histogram
        """
    @property
    def sectors(self) -> int:
        """
        number of sectors (360 / sector_deg)
        """

class OctomapReference:
    """
    OctoMap reference map: an ``octomap::OcTree`` at resolution = cell size with the same sensor
    model as the hybrid map (hit/miss probabilities, clamping; occupancy threshold = p_occupied).

    Scans are inserted with ``insertPointCloud`` (one update per voxel per scan, an end point wins
    over a pass-through), sensor origin and end points at z = 0. Voxel key floor(x / res) + 2**15
    makes the voxel of the z-layer [0, res) over global cell (gx, gy) coincide with that cell.
    """
    def __init__(
        self,
        resolution: typing.SupportsFloat | typing.SupportsIndex = 0.07,
        model: SensorModel = ...,
    ) -> None:
        """
        resolution: voxel edge in metres (= the cell size); model: the SensorModel whose probabilities configure the tree. Raises ValueError naming a bad value.
        """
    def __repr__(self) -> str: ...
    def bounds(self) -> typing.Any:
        """
        inclusive cell bounds ((gx_min, gy_min), (gx_max, gy_max)) of all voxels, or None when empty
        """
    def clear(self) -> None:
        """
        forget every scan
        """
    def insert_scan(
        self,
        pose: typing.Any,
        ranges: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        max_range: typing.SupportsFloat | typing.SupportsIndex,
    ) -> int:
        """
        Integrate one planar scan.

        pose: sensor pose (x, y, theta) in the world frame. ranges, angles: 1-D arrays of equal length,
        angles relative to theta. A range >= max_range is a no-return: free space up to max_range, no
        occupied voxel (the voxel holding the ray's end stays untouched, as for every OctoMap ray).
        Beams whose range or angle is NaN/inf, or whose range is <= 0, are skipped.
        Returns the number of beams inserted.
        """
    def leaf_count(self) -> int:
        """
        number of leaf voxels
        """
    def log_odds(self, cell: typing.Any) -> float:
        """
        log-odds of global cell (gx, gy) on the z = 0 slice; exactly 0.0 when unknown
        """
    def memory_bytes(self) -> int:
        """
        OctoMap's estimate of the tree's memory (OcTree::memoryUsage)
        """
    def node_count(self) -> int:
        """
        number of nodes, inner ones included
        """
    def slice(
        self,
        origin: typing.Any,
        width: typing.SupportsInt | typing.SupportsIndex,
        height: typing.SupportsInt | typing.SupportsIndex,
    ) -> numpy.typing.NDArray[numpy.float32]:
        """
        float32 array (height, width) of log-odds; element [r, c] is global cell (origin[0] + c, origin[1] + r) (rows = y); unknown cells are exactly 0.0. A copy.
        """
    def state(self, cell: typing.Any) -> int:
        """
        SensorModel.classify of the cell: 0 unknown, 1 free, 2 occupied, 3 uncertain
        """
    def states(
        self,
        origin: typing.Any,
        width: typing.SupportsInt | typing.SupportsIndex,
        height: typing.SupportsInt | typing.SupportsIndex,
    ) -> numpy.typing.NDArray[numpy.uint8]:
        """
        uint8 array (height, width) of SensorModel.classify states (0 unknown, 1 free, 2 occupied, 3 uncertain)
        """
    def write_bt(self, path: typing.Any) -> None:
        """
        Write the maximum-likelihood tree as an OctoMap .bt file (for octovis); the tree is unchanged. Raises RuntimeError naming the path if it cannot be written.
        """
    def write_ot(self, path: typing.Any) -> None:
        """
        Write the full tree with log-odds as an OctoMap .ot file.
        """
    @property
    def model(self) -> SensorModel:
        """
        the SensorModel that configures the tree
        """
    @property
    def resolution(self) -> float:
        """
        voxel edge in metres
        """

class SimEvent:
    """
    Why Simulation.run returned

    Members:

      STEP_LIMIT

      GRID_CHANGED

      ARRIVED

      REPLAN_DUE

      NO_PROGRESS

      TIMEOUT

      BLOCKED

      COMMAND_DONE

      IDLE
    """

    ARRIVED: typing.ClassVar[SimEvent]
    BLOCKED: typing.ClassVar[SimEvent]
    COMMAND_DONE: typing.ClassVar[SimEvent]
    GRID_CHANGED: typing.ClassVar[SimEvent]
    IDLE: typing.ClassVar[SimEvent]
    NO_PROGRESS: typing.ClassVar[SimEvent]
    REPLAN_DUE: typing.ClassVar[SimEvent]
    STEP_LIMIT: typing.ClassVar[SimEvent]
    TIMEOUT: typing.ClassVar[SimEvent]
    __members__: typing.ClassVar[dict[str, SimEvent]]
    @typing.overload
    def __eq__(self, other: SimEvent) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: SimEvent) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class FollowParams:
    """
    Path following: arrival, lookahead and progress budgets
    """
    def __init__(
        self,
        goal_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.25,
        lookahead: typing.SupportsFloat | typing.SupportsIndex = 0.6,
        replan_period: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        stuck_time: typing.SupportsFloat | typing.SupportsIndex = 8.0,
        goal_timeout: typing.SupportsFloat | typing.SupportsIndex = 60.0,
    ) -> None: ...
    @property
    def approach(self) -> bool:
        """
        pass VFH+ the path points between the robot and the target: a clear segment to one of them is
        followed when the target's is not (from beside a narrow passage, onto the path first)
        """
    @approach.setter
    def approach(self, arg0: bool) -> None: ...
    @property
    def chord_tolerance(self) -> float:
        """
        m: the target is pulled back along the path until the segment to it passes within this of
        the path points before it (no aiming across a bend); inf = always the lookahead point
        """
    @chord_tolerance.setter
    def chord_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def goal_timeout(self) -> float: ...
    @goal_timeout.setter
    def goal_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def goal_tolerance(self) -> float: ...
    @goal_tolerance.setter
    def goal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def lookahead(self) -> float: ...
    @lookahead.setter
    def lookahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def replan_period(self) -> float: ...
    @replan_period.setter
    def replan_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def stuck_time(self) -> float: ...
    @stuck_time.setter
    def stuck_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class LookParams:
    """
    Looking before tight passages (Simulation.set_look)
    """
    def __init__(
        self,
        scans: typing.SupportsInt | typing.SupportsIndex = 0,
        hop: typing.SupportsFloat | typing.SupportsIndex = 0.25,
        hop_time: typing.SupportsFloat | typing.SupportsIndex = 4.0,
    ) -> None: ...
    @property
    def hop(self) -> float:
        """
        m driven on one averaged scan
        """
    @hop.setter
    def hop(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def hop_time(self) -> float:
        """
        s at most on one averaged scan
        """
    @hop_time.setter
    def hop_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def scans(self) -> int:
        """
        scans averaged from one pose (0 or 1: off)
        """
    @scans.setter
    def scans(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class Simulation:
    """
    The per-step loop in C++: scan (LaserSimulator) -> map (Window + SuperGrid, or DenseGrid) ->
    path following with VFH+ -> Robot, repeated until an event needs a decision from Python.
    The simulation keeps references to the world and the attached maps.
    """
    def __init__(
        self,
        world: WorldRaster,
        laser: LaserSimulator,
        robot: Robot,
        vfh: VfhPlus,
        dt: typing.SupportsFloat | typing.SupportsIndex = 0.1,
    ) -> None: ...
    def attach_dense(self, map: DenseGrid) -> None: ...
    def attach_supergrid(self, map: SuperGrid, window: Window) -> None: ...
    def clear_path(self) -> None: ...
    def last_ranges(self) -> numpy.typing.NDArray[numpy.float64]: ...
    def recorded_scans(
        self, start: typing.SupportsInt | typing.SupportsIndex = 0
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        (poses (n, 3), ranges (n, beams)) of every recorded scan from index start on
        """
    def run(self, max_steps: typing.SupportsInt | typing.SupportsIndex) -> SimEvent:
        """
        step until an event or max_steps; returns the SimEvent
        """
    def set_command(
        self,
        v: typing.SupportsFloat | typing.SupportsIndex,
        w: typing.SupportsFloat | typing.SupportsIndex,
        duration: typing.SupportsFloat | typing.SupportsIndex,
    ) -> None: ...
    def set_look(self, params: LookParams) -> None:
        """
        where VFH+'s histogram is shut, stand and average scans from one pose, then steer on them
        """
    def set_path(
        self,
        xy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64],
        params: FollowParams,
        keep_progress: bool = False,
    ) -> None:
        """
        follow a (k, 2) path of world points to its end; keep_progress keeps the goal's budgets
        """
    def timings(self) -> dict: ...
    def trajectory(
        self, start: typing.SupportsInt | typing.SupportsIndex = 0
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        (k, 3) poses from index start on: the start pose, then one per step
        """
    @property
    def blocked_steps(self) -> int: ...
    @property
    def collisions(self) -> int: ...
    @property
    def has_path(self) -> bool: ...
    @property
    def key(self) -> tuple[int, int]: ...
    @property
    def look_steps(self) -> int:
        """
        steps spent standing for looks
        """
    @property
    def looks(self) -> int:
        """
        looks taken before tight passages
        """
    @property
    def path_length(self) -> float: ...
    @property
    def pose(self) -> tuple[float, float, float]: ...
    @property
    def recorded_count(self) -> int:
        """
        scans recorded so far
        """
    @property
    def recording(self) -> bool:
        """
        keep every scan fed to the map (write-only switch)
        """
    @recording.setter
    def recording(self, arg1: bool) -> None: ...
    @property
    def scans(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def time(self) -> float: ...

def cost_matrix(
    planner: LocalPlanner, sources: typing.Any, targets: typing.Any
) -> numpy.typing.NDArray[numpy.float64]:
    """
    float64 (len(sources), len(targets)): least planner cost from each source to each target (inf if
    unreachable or outside the patch); one search per source, stopped once every target is final.
    Leaves the planner's last search as it was.
    """

def detect_gateways(
    supergrid: SuperGrid,
    key: typing.Any,
    lookahead_cells: typing.SupportsInt | typing.SupportsIndex = 5,
    min_width_cells: typing.SupportsInt | typing.SupportsIndex = 8,
) -> list:
    """
    Gateways of grid `key` (ix, iy) of a SuperGrid, ordered NORTH, EAST, SOUTH, WEST, then by first.
    An edge cell counts when it and lookahead_cells cells on each side of the edge, perpendicular to
    it, are free; runs of at least min_width_cells such cells are gateways. Absent neighbours are
    unknown and block.
    """

def detect_gateways_patch(
    patch: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    origin: typing.Any,
    key: typing.Any,
    grid_cells: typing.SupportsInt | typing.SupportsIndex = 49,
    cell_size: typing.SupportsFloat | typing.SupportsIndex = 0.07,
    lookahead_cells: typing.SupportsInt | typing.SupportsIndex = 5,
    min_width_cells: typing.SupportsInt | typing.SupportsIndex = 8,
    model: SensorModel = ...,
) -> list:
    """
    detect_gateways on a dense float32 log-odds array whose element [r, c] is global cell origin + (c, r);
    it must cover the grid plus lookahead_cells beyond each edge. model: the SensorModel that classifies cells.
    """

def distance_transform(
    obstacles: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8],
    spacing_x: typing.SupportsFloat | typing.SupportsIndex = 1.0,
    spacing_y: typing.SupportsFloat | typing.SupportsIndex = 1.0,
    border_is_obstacle: bool = False,
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012).

    obstacles: 2-D array, nonzero = obstacle; rows are y, columns x. Returns float64 distances from
    each cell centre to the nearest obstacle centre, with columns spacing_x and rows spacing_y apart;
    0 on obstacles, inf where there is none. border_is_obstacle: the ring just outside counts.
    """

@typing.overload
def extract_frontiers(
    patch: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    origin: typing.Any,
    region: typing.Any,
    params: FrontierParams,
    model: SensorModel = ...,
) -> list[FrontierGroup]:
    """
    Frontiers of a region of a log-odds patch (paper §II-E).

    A frontier cell is a free cell (probability < p_free) inside `region` with at least one unknown
    (log-odds exactly 0) 8-neighbour. Neighbours outside the region are read from the patch (its halo);
    neighbours outside the patch count as NOT unknown, so give the patch a one-cell halo to see unknown
    cells beyond the region's edge. Frontier cells are grouped 8-connected, groups smaller than
    `min_size` are dropped, and each group gets min(k, size) K-means representatives snapped to its
    cells (deterministic).

    Args:
        patch: 2-D float32 array of log-odds, patch[row, col] = global cell (origin + (col, row));
            read without a copy when float32 and C-contiguous.
        origin: global cell (gx, gy) of patch[0, 0].
        region: (x0, y0, width, height) in patch columns/rows, or None for the whole patch.
        min_size, k, kmeans_iterations: see FrontierParams (or pass params=FrontierParams(...)).
        model: the SensorModel that classifies cells; a cell is free when its probability is below
            model.p_free.

    Returns:
        list of FrontierGroup ordered by their first cell in row-major order.
    """

@typing.overload
def extract_frontiers(
    patch: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    origin: typing.Any = (0, 0),
    region: typing.Any = None,
    min_size: typing.SupportsInt | typing.SupportsIndex = 3,
    k: typing.SupportsInt | typing.SupportsIndex = 1,
    model: SensorModel = ...,
    kmeans_iterations: typing.SupportsInt | typing.SupportsIndex = 20,
) -> list[FrontierGroup]:
    """
    Frontiers of a region of a log-odds patch (paper §II-E).

    A frontier cell is a free cell (probability < p_free) inside `region` with at least one unknown
    (log-odds exactly 0) 8-neighbour. Neighbours outside the region are read from the patch (its halo);
    neighbours outside the patch count as NOT unknown, so give the patch a one-cell halo to see unknown
    cells beyond the region's edge. Frontier cells are grouped 8-connected, groups smaller than
    `min_size` are dropped, and each group gets min(k, size) K-means representatives snapped to its
    cells (deterministic).

    Args:
        patch: 2-D float32 array of log-odds, patch[row, col] = global cell (origin + (col, row));
            read without a copy when float32 and C-contiguous.
        origin: global cell (gx, gy) of patch[0, 0].
        region: (x0, y0, width, height) in patch columns/rows, or None for the whole patch.
        min_size, k, kmeans_iterations: see FrontierParams (or pass params=FrontierParams(...)).
        model: the SensorModel that classifies cells; a cell is free when its probability is below
            model.p_free.

    Returns:
        list of FrontierGroup ordered by their first cell in row-major order.
    """

@typing.overload
def extract_grid_frontiers(
    supergrid: SuperGrid, key: typing.Any, params: FrontierParams
) -> list[FrontierGroup]:
    """
    Frontiers of grid `key` of a SuperGrid (the paper's current grid), reading a one-cell halo of its
    neighbours (absent grids read unknown), with the super grid's sensor model.
    """

@typing.overload
def extract_grid_frontiers(
    supergrid: SuperGrid,
    key: typing.Any,
    min_size: typing.SupportsInt | typing.SupportsIndex = 3,
    k: typing.SupportsInt | typing.SupportsIndex = 1,
    kmeans_iterations: typing.SupportsInt | typing.SupportsIndex = 20,
) -> list[FrontierGroup]:
    """
    Frontiers of grid `key` of a SuperGrid (the paper's current grid), reading a one-cell halo of its
    neighbours (absent grids read unknown), with the super grid's sensor model.
    """

def frontier_mask(
    patch: typing.Annotated[numpy.typing.ArrayLike, numpy.float32],
    region: typing.Any = None,
    model: SensorModel = ...,
) -> numpy.typing.NDArray[numpy.uint8]:
    """
    uint8 mask (region height x width) of frontier cells: 1 where a free cell of the region touches an
    unknown 8-neighbour inside the patch. See extract_frontiers.
    """

def plan_in_supergrid(
    supergrid: SuperGrid,
    key: typing.Any,
    halo: typing.SupportsInt | typing.SupportsIndex,
    start: typing.Any,
    goals: typing.Any,
    params: PlannerParams = ...,
) -> list:
    """
    One Dijkstra on grid `key` plus `halo` cells of its neighbours (edge penalty relative to the grid)
    from start (gx, gy); returns [(cost, path), ...] for each goal cell (inf and an empty path if
    unreachable). Start and goals must lie in the patch.
    """

def reachable_reference(
    world: WorldRaster,
    cell: typing.SupportsFloat | typing.SupportsIndex,
    radius: typing.SupportsFloat | typing.SupportsIndex,
    x: typing.SupportsFloat | typing.SupportsIndex,
    y: typing.SupportsFloat | typing.SupportsIndex,
) -> tuple[numpy.ndarray, tuple[int, int], int]:
    """
    Reference cells of coverage for a disc robot of ``radius`` starting at (x, y), at map resolution.

    Returns (mask, (gx0, gy0), count): a uint8 array (rows = y) over the global cells covering the
    raster, 1 where the cell's 3 x 3 sample points (fractions 0.1, 0.5, 0.9) lie in free pixels and
    its centre sample's pixel is within ``radius`` of a pixel centre that the disc's centre reaches
    (WorldRaster.reachable_mask); the global cell of mask[0, 0]; the number of 1s.
    Raises ValueError for a bad cell or radius, or a start outside the raster.
    """

def snap_to_traversable(
    planner: LocalPlanner, cells: typing.Any, radius: typing.SupportsInt | typing.SupportsIndex
) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.bool]]:
    """
    (cells int64 (k, 2), found bool (k,)): each cell moved to the nearest traversable cell of the
    planner's patch within `radius` cells (a disc; row-major first on ties); left as given where none is
    """

__version__: str = "0.1.0"
