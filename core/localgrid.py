"""The local occupancy grid of the gradient method: a robot-centred window of cells.

The window is aligned with the world axes and snapped to one global lattice of cells, so that
the known map -- every segment of the world, including the table tops the sensors cannot see --
is rasterised once per world and simply cut out each cycle. Laser and sonar obstacles are
written into the same lattice as the simulated time they were seen ("hit time"):

- a sonar echo is marked only where the map and the laser do not explain it, and fades unless
  re-confirmed (:mod:`core.sonarmodel`): the sonar is fast and coarse, and what it sees is
  seen again next cycle;
- a bumper contact or an added point stays for a short memory (``GridConfig.memory_s``);
- a laser return stays until a later scan sees through its cell (its beam passes the cell and
  hits something farther away), or ``laser_memory_s`` at most. The laser is slow and looks
  ahead only: a person who walked up beside or behind the robot must not vanish from the grid
  as soon as the robot turns away, or the robot turns back and forth for ever.

Arrays are indexed ``[ix, iy]`` (x first). The lattice has its cell *centres* at the multiples
of the resolution (world lattice cell ``k`` spans ``(k - 1/2) * res`` to ``(k + 1/2) * res``):
walls drawn on the map's 100 mm raster then lie on cell centres rather than on cell borders,
where rounding would put them on one side or the other. Cell ``(i, j)`` of a window is world
lattice cell ``cell0 + (i, j)``. Everything is in metres, radians and seconds.

Examples
--------
>>> from core.world import parse_world
>>> from core.geometry import Pose
>>> w = parse_world("width 4000\\nheight 4000\\n1000 1000 3000 1000")
>>> grid = LocalGrid(w, GridConfig(size_m=2.0, resolution=0.1))
>>> win = grid.window((2.0, 1.5), time=0.0)
>>> win.shape, win.cell0, win.centre(0, 0)
((20, 20), (10, 5), (1.0, 0.5))
>>> bool(win.map_occ[5, 5]), bool(win.map_occ[5, 6])   # the wall y = 1.0 lies in row iy = 5
(True, False)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from core import gridkernels as gk
from core.contacts import contact_marks
from core.frames import LASER_ANGLES, LASER_MAX_RANGE, SensorFrame
from core.geometry import Pose
from core.sonarmodel import SonarLayer, sonar_arcs
from core.world import World

_EPS = 1e-9
_BEAM_COS, _BEAM_SIN = np.cos(LASER_ANGLES), np.sin(LASER_ANGLES)
_BEAM_COS.setflags(write=False)
_BEAM_SIN.setflags(write=False)
_LAYERS = {"all": 0, "map": 1, "sensor": 2}
"""The layers of :meth:`LocalGrid.occupied_near` as :func:`core.gridkernels.near_square_d2`
numbers them."""


@dataclass(frozen=True, slots=True)
class GridConfig:
    """Parameters of the local grid.

    Attributes
    ----------
    size_m : float
        Side of the square window (m); the window has ``round(size_m / resolution)`` cells a side.
    resolution : float
        Cell side (m).
    memory_s : float
        How long an added point stays in the grid after it was seen (s). A point added at
        ``t`` is used at time ``now`` while ``now - t < memory_s``.
    laser_memory_s : float
        How long a laser return stays when no later scan sees through its cell (s).
    laser_clear_range : float
        A scan clears the cells its beams pass through up to this range (m).
    laser_clear_margin : float
        ... stopping this short of each return (m), so that its own cell stays occupied.
    laser_offset : float
        Forward distance of the laser from the robot centre (m).
    laser_max_range : float
        Returns at or beyond this range (m) are "no return" and ignored.
    sonar_box_m : float
        Sonar readings are used only when shorter than this (m): the "sonar box" around the
        robot.
    sonar_map_gate : float
        A reading whose cone arc passes this close (m) to a map wall is explained by the map
        and dropped. A cone reports its nearest echo, wherever in the cone: an oblique wall or
        a door jamb seen at the cone's edge would otherwise be marked in free space (in the
        door opening, closing it).
    sonar_ring_radius : float
        Distance of the transducers from the robot centre (m); ranges are measured from them.
    sonar_cone_half_angle_deg : float
        Half the opening of the sonar cone (deg), for the map and laser tests: a reading whose
        cone arc passes through or beside (one cell) a live laser return is that return's
        obstacle, already in the grid, and is dropped.
    sonar_cone_samples : int
        Points sampled along the cone's arc for those tests.
    sonar_half_angle_deg : float
        Half the arc marked at the range of an unexplained reading (deg).
    sonar_arc_samples : int
        Points sampled along each arc (odd, so the axis is one of them).
    sonar_free_memory_s : float
        Cells a laser beam crossed this recently (s) are not marked by a sonar arc (unless the
        laser saw the whole arc free: then the echo is of something it cannot see).
    sonar_clear_margin : float
        A sonar cone erases the marks inside it (``sonar_half_angle_deg`` either side of its
        axis) up to this short (m) of its echo.
    sonar_half_life_s : float
        A sonar mark's evidence halves in this time (s); one echo lasts one half-life.
    sonar_confirm_cap : float
        Most evidence a cell gathers (echoes); a cell echoed every cycle stays
        ``sonar_half_life_s * log2(2 * sonar_confirm_cap)`` after the last echo.
    contact_memory_s : float
        How long a bumper contact stays an obstacle (s): what the bumpers feel may be
        invisible to every other sensor.
    """

    size_m: float = 10.0
    resolution: float = 0.1
    memory_s: float = 1.0
    laser_memory_s: float = 4.0
    laser_clear_range: float = 5.0
    laser_clear_margin: float = 0.15
    laser_offset: float = 0.0
    laser_max_range: float = LASER_MAX_RANGE
    sonar_box_m: float = 1.5
    sonar_map_gate: float = 0.2
    sonar_ring_radius: float = 0.2
    sonar_cone_half_angle_deg: float = 15.0
    sonar_half_angle_deg: float = 7.5
    sonar_arc_samples: int = 9
    sonar_cone_samples: int = 9
    sonar_free_memory_s: float = 0.5
    sonar_clear_margin: float = 0.15
    sonar_half_life_s: float = 0.5
    sonar_confirm_cap: float = 8.0
    contact_memory_s: float = 30.0

    def __post_init__(self) -> None:
        if not (self.resolution > 0 and self.size_m >= 2 * self.resolution):
            raise ValueError("GridConfig: resolution must be > 0 and size_m at least two cells")
        if self.memory_s < 0 or self.sonar_box_m < 0 or self.sonar_arc_samples < 1 or \
                self.sonar_cone_samples < 1:
            raise ValueError("GridConfig: memory_s, sonar_box_m must be >= 0, arc samples >= 1")
        if not (self.sonar_half_life_s > 0 and self.sonar_confirm_cap >= 1):
            raise ValueError("GridConfig: sonar_half_life_s must be > 0, sonar_confirm_cap >= 1")

    @property
    def cells(self) -> int:
        """Cells along a side of the window."""
        return int(round(self.size_m / self.resolution))


@dataclass(frozen=True, eq=False, slots=True)
class Window:
    """One cycle's cut of the local grid, centred on the robot's cell.

    Attributes
    ----------
    occ : np.ndarray
        ``(n, n)`` bool, read-only: ``map_occ | sensor_occ``.
    map_occ, sensor_occ : np.ndarray
        The known map's cells and the cells seen occupied by laser or sonar within the memory.
    origin : tuple[float, float]
        World coordinates (m) of the lower-left corner of cell ``(0, 0)``, half a cell below
        and left of its centre ``cell0 * resolution``.
    resolution : float
        Cell side (m).
    cell0 : tuple[int, int]
        Index of cell ``(0, 0)`` in the world lattice, whose cell ``(0, 0)`` is centred on the
        world origin (equal windows have equal ``cell0``).
    time : float
        Simulated time (s) the window was cut at.
    """

    occ: np.ndarray
    map_occ: np.ndarray
    sensor_occ: np.ndarray
    origin: tuple[float, float]
    resolution: float
    cell0: tuple[int, int]
    time: float

    @property
    def shape(self) -> tuple[int, int]:
        return self.occ.shape

    def to_cell(self, x: float, y: float) -> tuple[float, float]:
        """Continuous cell coordinates of a world point: cell centres are at integers."""
        return (x / self.resolution - self.cell0[0], y / self.resolution - self.cell0[1])

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """Index of the cell containing world point ``(x, y)`` (may lie outside the window)."""
        return (math.floor(x / self.resolution + 0.5) - self.cell0[0],
                math.floor(y / self.resolution + 0.5) - self.cell0[1])

    def centre(self, i: float, j: float) -> tuple[float, float]:
        """World coordinates of the centre of cell ``(i, j)``."""
        return ((self.cell0[0] + i) * self.resolution, (self.cell0[1] + j) * self.resolution)

    def inside(self, i: int, j: int) -> bool:
        return 0 <= i < self.occ.shape[0] and 0 <= j < self.occ.shape[1]

    def _layer(self, which: str) -> np.ndarray:
        try:
            return {"all": self.occ, "map": self.map_occ, "sensor": self.sensor_occ}[which]
        except KeyError:
            raise ValueError(f"which must be 'all', 'map' or 'sensor', got {which!r}") from None

    def nearest_obstacle(self, x: float, y: float, which: str = "all") -> float:
        """Distance (m) from ``(x, y)`` to the nearest occupied cell (to its square, not centre).

        ``inf`` when no cell of the chosen layer is occupied in the window.
        """
        d2 = gk.nearest_square_d2(self._layer(which), self.cell0[0], self.cell0[1],
                                  self.resolution, float(x), float(y))
        return math.sqrt(d2)

    def circle_occupied(self, x: float, y: float, radius: float, which: str = "all") -> bool:
        """Whether any occupied cell touches the circle of ``radius`` (m) around ``(x, y)``.

        This is the blocked-waypoint test: a waypoint is blocked when its clearance circle is
        occupied. ``which`` selects the layer: ``"all"``, ``"map"`` or ``"sensor"``.
        """
        return self.nearest_obstacle(x, y, which) <= radius


def rasterize_segments(segments: np.ndarray, origin: tuple[float, float], shape: tuple[int, int],
                       resolution: float) -> np.ndarray:
    """Mark the cells that the segments pass through.

    Each segment is sampled every quarter cell (both end points included); the cells holding a
    sample are occupied. Parts outside the grid are dropped.

    Parameters
    ----------
    segments : np.ndarray
        ``(N, 4)`` of ``x1 y1 x2 y2`` (m).
    origin : tuple[float, float]
        Lower-left corner of cell ``(0, 0)`` (m).
    shape : tuple[int, int]
        Cells along x and y.
    resolution : float
        Cell side (m).

    Returns
    -------
    np.ndarray
        ``shape`` bool array indexed ``[ix, iy]``.

    Examples
    --------
    >>> occ = rasterize_segments(np.array([[0.05, 0.05, 0.35, 0.05]]), (0.0, 0.0), (5, 2), 0.1)
    >>> occ[:, 0].astype(int).tolist(), int(occ[:, 1].sum())
    ([1, 1, 1, 1, 0], 0)
    """
    occ = np.zeros(shape, dtype=bool)
    _mark(occ, _sample_segments(segments, resolution), origin, resolution)
    return occ


def _samples_per_segment(segs: np.ndarray, resolution: float) -> np.ndarray:
    """How many points ``(N,)`` sample each segment ``(N, 4)`` every quarter cell, both end
    points included."""
    a, b = segs[:, :2], segs[:, 2:]
    length = np.hypot(*(b - a).T)
    return np.ceil(length / (0.25 * resolution)).astype(np.int64) + 1


def lattice_walls(segments: np.ndarray, resolution: float, pad: int, shape: tuple[int, int]
                  ) -> np.ndarray:
    """The cells of a world lattice (cell centres at the multiples of ``resolution``, shifted
    by ``pad`` cells) that the segments ``(N, 4)`` (m) pass through: a ``shape`` bool array.

    Each segment is sampled every quarter cell (as :func:`rasterize_segments` samples); the
    cells holding a sample are occupied, samples outside the array are dropped.

    >>> lattice_walls(np.array([[0.0, 0.0, 0.3, 0.0]]), 0.1, 1, (6, 3))[:, 1].astype(int).tolist()
    [0, 1, 1, 1, 1, 0]
    """
    segs = np.ascontiguousarray(np.asarray(segments, dtype=float).reshape(-1, 4))
    occ = np.zeros(shape, dtype=bool)
    if segs.shape[0]:
        gk.mark_segments(segs[:, 0].copy(), segs[:, 1].copy(), segs[:, 2].copy(),
                         segs[:, 3].copy(), _samples_per_segment(segs, resolution),
                         float(resolution), int(pad), occ)
    return occ


def near_walls(occ: np.ndarray, resolution: float, gate: float) -> np.ndarray:
    """Whether each cell lies within ``gate`` (m) of an occupied cell of ``occ`` (distance
    between cell centres): SciPy's ``distance_transform_edt(~occ) * resolution <= gate``,
    bit for bit, without the transform of the whole array (compiled:
    :func:`core.gridkernels.within_gate`).

    >>> occ = np.zeros((1, 7), dtype=bool); occ[0, 0] = True
    >>> near_walls(occ, 0.1, 0.2).astype(int).tolist()
    [[1, 1, 1, 0, 0, 0, 0]]
    """
    k = max(int(math.ceil(gate / resolution)), 0) + 1
    out = np.empty(occ.shape, dtype=bool)
    gk.within_gate(np.ascontiguousarray(occ, dtype=bool), k, float(resolution), float(gate),
                   out)
    return out


def _sample_segments(segments: np.ndarray, resolution: float) -> np.ndarray:
    """Points ``(K, 2)`` every quarter cell along each segment, end points included."""
    segs = np.asarray(segments, dtype=float).reshape(-1, 4)
    if segs.shape[0] == 0:
        return np.zeros((0, 2))
    a, b = segs[:, :2], segs[:, 2:]
    k = _samples_per_segment(segs, resolution)
    seg = np.repeat(np.arange(segs.shape[0]), k)
    first = np.repeat(np.cumsum(k) - k, k)
    t = (np.arange(seg.size) - first) / np.maximum(k[seg] - 1, 1)
    return a[seg] + t[:, None] * (b - a)[seg]


def _cells(pts: np.ndarray, origin: tuple[float, float], resolution: float, shape):
    ix = np.floor((pts[:, 0] - origin[0]) / resolution).astype(np.int64)
    iy = np.floor((pts[:, 1] - origin[1]) / resolution).astype(np.int64)
    ok = (ix >= 0) & (ix < shape[0]) & (iy >= 0) & (iy < shape[1])
    return ix[ok], iy[ok]


def _mark(occ: np.ndarray, pts: np.ndarray, origin, resolution) -> None:
    ix, iy = _cells(pts, origin, resolution, occ.shape)
    occ[ix, iy] = True


def laser_points(ranges: np.ndarray, pose: Pose, offset: float = 0.0,
                 max_range: float = LASER_MAX_RANGE) -> np.ndarray:
    """World coordinates ``(K, 2)`` of the laser returns (``inf``/beyond ``max_range`` dropped).

    ``ranges[i]`` is measured along ``LASER_ANGLES[i]`` from the laser, which sits ``offset``
    metres ahead of the robot centre at ``pose``.

    >>> laser_points(np.array([1.0] + [np.inf] * 360), Pose(1.0, 2.0, np.pi / 2)).round(6).tolist()
    [[2.0, 2.0]]
    """
    r = np.asarray(ranges, dtype=float)
    if r.shape != LASER_ANGLES.shape:
        raise ValueError(f"laser: expected {LASER_ANGLES.size} ranges, got shape {r.shape}")
    ok = np.isfinite(r) & (r < max_range) & (r > 0)
    r, ang = r[ok], LASER_ANGLES[ok]
    return _to_world(pose, offset + r * np.cos(ang), r * np.sin(ang))


def sonar_points(ranges: np.ndarray, pose: Pose, config: GridConfig = GridConfig()) -> np.ndarray:
    """World coordinates ``(K, 2)`` of the sonar arcs of the readings inside the sonar box.

    Transducer ``k`` sits on a ring of ``config.sonar_ring_radius`` at ``SONAR_ANGLES_DEG[k]``
    and measures along that direction; a reading ``r < config.sonar_box_m`` marks the arc of
    radius ``r`` around the transducer, ``config.sonar_half_angle_deg`` either side of the axis
    (no map gate here: see :meth:`LocalGrid.add_sonar`).

    >>> pts = sonar_points(np.array([1.0] + [np.inf] * 15), Pose(0.0, 0.0, 0.0),
    ...                    GridConfig(sonar_arc_samples=1))
    >>> pts.round(6).tolist()
    [[0.0, 1.2]]
    """
    arcs = sonar_arcs(ranges, pose, config.sonar_ring_radius, config.sonar_box_m,
                      config.sonar_half_angle_deg, config.sonar_arc_samples)
    return arcs.reshape(-1, 2)


def _to_world(pose: Pose, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Robot-frame points ``px, py`` (m) in world coordinates, as a ``(K, 2)`` array."""
    return np.column_stack(pose.to_world(px, py))


class LocalGrid:
    """The occupancy memory of one world: the rasterised map plus recent sensor obstacles.

    Parameters
    ----------
    world : World
        Its segments (all of them, visible or not) are rasterised once; cells outside the
        world rectangle count as occupied.
    config : GridConfig
        Window size, resolution, sensor memory and sensor geometry.

    Notes
    -----
    Feed readings with :meth:`add_laser`, :meth:`add_sonar` (or a whole frame with
    :meth:`update`) in the map frame, i.e. with the *pose estimate*, then cut the cycle's
    :meth:`window`. The state is the map raster, three times per cell (laser return, sonar
    mark's end, contact or point) and the last laser scans (for the sonar); the same calls
    give bit-identical windows.
    """

    def __init__(self, world: World, config: GridConfig = GridConfig()) -> None:
        self.config = config
        self.world = world
        res = config.resolution
        pad = config.cells // 2 + 2
        self._pad = pad
        self._origin = ((-pad - 0.5) * res, (-pad - 0.5) * res)
        shape = (int(math.ceil(world.width / res)) + 2 * pad,
                 int(math.ceil(world.height / res)) + 2 * pad)
        occ = lattice_walls(world.segments, res, pad, shape)
        cx = (np.arange(shape[0]) - pad) * res
        cy = (np.arange(shape[1]) - pad) * res
        outside_x = (cx < -_EPS) | (cx > world.width + _EPS)
        outside_y = (cy < -_EPS) | (cy > world.height + _EPS)
        occ |= outside_x[:, None] | outside_y[None, :]
        occ.setflags(write=False)
        self._map = occ
        self._map_near = near_walls(occ, res, config.sonar_map_gate)   # the sonar's map gate
        self._hit = np.full(shape, -np.inf)          # contacts, added points
        self._hit_latest = -np.inf                   # the latest time written to _hit
        self._seen = np.full(shape, -np.inf)         # laser returns
        self._seen_live = np.zeros(shape, dtype=np.uint8)   # 0: _seen is -inf there
        self._sonar = SonarLayer(shape, res, pad)    # sonar marks (core.sonarmodel)
        # every other beam: 1 deg apart, 8.7 cm at 5 m, so a 10 cm cell is still crossed
        step = 0.75 * res
        self._laser_steps = np.arange(step, config.laser_clear_range + step, step)
        self.time = 0.0
        """Simulated time (s) of the last :meth:`update`: the time :meth:`window` is cut at
        when the planner is handed the grid itself."""

    def clear_sensors(self) -> None:
        """Forget every sensor obstacle (e.g. after a large pose correction)."""
        self._hit.fill(-np.inf)
        self._hit_latest = -np.inf
        self._seen.fill(-np.inf)
        self._seen_live.fill(0)
        self._sonar.clear()

    def add_points(self, xy: np.ndarray, time: float) -> None:
        """Mark world points ``(K, 2)`` (m) as seen occupied at simulated ``time`` (s).

        They last ``memory_s``; laser scans do not clear them.
        """
        pts = np.asarray(xy, dtype=float).reshape(-1, 2)
        gk.mark_points(pts[:, 0], pts[:, 1], self.config.resolution, self._pad, self._hit,
                       float(time))
        if pts.shape[0]:
            self._hit_latest = max(self._hit_latest, float(time))

    def add_laser(self, ranges: np.ndarray, pose: Pose, time: float) -> None:
        """Add a laser scan taken at ``pose`` (map frame) and simulated ``time``.

        First the cells the beams pass through (up to ``laser_clear_range``, stopping
        ``laser_clear_margin`` short of each return) forget their laser returns, then the
        cells of this scan's returns are marked.
        """
        cfg = self.config
        r = np.asarray(ranges, dtype=float)
        if r.shape != LASER_ANGLES.shape:
            raise ValueError(f"laser: expected {LASER_ANGLES.size} ranges, got shape {r.shape}")
        # the loops are compiled (core.gridkernels); the trigonometry is NumPy's, as before
        # (the beams' own angles: computed once, NumPy's cosines element by element)
        ang = pose.theta + LASER_ANGLES[::2]
        gk.laser_scan(r, _BEAM_COS, _BEAM_SIN, np.cos(ang), np.sin(ang), pose.x, pose.y,
                      math.cos(pose.theta), math.sin(pose.theta), cfg.laser_offset,
                      cfg.laser_clear_margin, cfg.laser_clear_range, cfg.laser_max_range,
                      self._laser_steps, cfg.resolution, self._pad, self._seen, float(time),
                      self._seen_live)
        self._sonar.note_laser(r, pose, time, cfg)

    def add_sonar(self, ranges: np.ndarray, pose: Pose, time: float) -> None:
        """Add 16 sonar ranges read at ``pose`` (map frame) at simulated ``time`` (s).

        Only readings inside the sonar box count, and only where the map and the laser do not
        explain them (:class:`core.sonarmodel.SonarLayer`); the marks fade unless echoed again.
        """
        self._sonar.add(ranges, pose, time, self.config, self._map_near, self._seen)

    def update(self, frame: SensorFrame, estimate_at: Callable[[Pose], Pose]) -> None:
        """Add a frame's readings and advance :attr:`time` to ``frame.time``.

        ``estimate_at`` maps an odometric pose to the pose estimate in the map frame; the scan
        is placed with the estimate at its own (older) odometric pose, the sonar with the
        frame's. A missing laser (``laser_ok`` False) or sonar (``None``) adds nothing.
        """
        if frame.laser is not None and frame.laser_ok:
            self.add_laser(frame.laser.ranges, estimate_at(frame.laser.pose), frame.laser.stamp)
        if frame.sonar is not None:
            self.add_sonar(frame.sonar, estimate_at(frame.odometry), frame.time)
        self.time = frame.time

    def mark_contact(self, pose: Pose, bumpers: tuple[bool, ...], robot_radius: float,
                     time: float | None = None) -> None:
        """Mark what the pressed bumpers touch where they felt it
        (:func:`core.contacts.contact_marks`: their arcs a quarter of a cell inside the
        robot's circle of ``robot_radius``, m) for ``contact_memory_s`` from ``time``
        (default :attr:`time`)."""
        t = self.time if time is None else time
        marks = contact_marks(pose, bumpers, robot_radius, self.config.resolution)
        if marks.shape[0]:
            self.add_points(marks, t + max(self.config.contact_memory_s - self.config.memory_s,
                                           0.0))

    def occupied_near(self, x: float, y: float, radius: float, which: str = "all") -> bool:
        """Whether an occupied cell (now, see :attr:`time`) touches the circle around ``(x, y)``.

        The blocked-waypoint test on the whole grid, not only the current window.
        """
        res = self.config.resolution
        k = int(math.ceil(radius / res)) + 1
        n = 2 * k + 1
        layer = _LAYERS.get(which)
        if layer is None:
            raise ValueError(f"which must be 'all', 'map' or 'sensor', got {which!r}")
        # the window's circle_occupied, computed on the lattice without cutting the window
        i0, j0 = self._index(x) - n // 2, self._index(y) - n // 2
        t, cfg = self.time, self.config
        d2 = gk.near_square_d2(self._map, self._hit, self._seen, self._sonar.until, i0, j0, n,
                               float(t), cfg.memory_s - _EPS, cfg.laser_memory_s - _EPS,
                               t + _EPS, layer, i0 - self._pad, j0 - self._pad, res, float(x),
                               float(y))
        return math.sqrt(d2) <= radius

    def window(self, centre: tuple[float, float], time: float) -> Window:
        """Cut the window of ``config.cells`` cells a side around the cell holding ``centre``.

        Sensor cells are the laser returns of the last ``laser_memory_s`` that no later scan
        saw through, the sonar marks whose evidence has not faded (:mod:`core.sonarmodel`), and
        the points of the last ``memory_s`` (contacts are dated ahead so that they last
        ``contact_memory_s``).
        """
        return self._cut_window(self._index(centre[0]), self._index(centre[1]),
                                self.config.cells, time)

    def _index(self, x: float) -> int:
        return math.floor(x / self.config.resolution + 0.5) + self._pad

    def _cut_window(self, ci: int, cj: int, n: int, time: float) -> Window:
        res = self.config.resolution
        i0, j0 = ci - n // 2, cj - n // 2
        map_occ, sensor, occ = np.empty((3, n, n), dtype=bool)
        memory, live = self.config.memory_s - _EPS, time + _EPS
        # no hit is young when the latest is not, no mark live after the latest "until"
        # (the same comparisons: the kernel then reads neither layer)
        gk.cut_window_sonar(self._map, self._hit, self._seen, self._sonar.until, i0, j0,
                            float(time), memory, self.config.laser_memory_s - _EPS, live,
                            map_occ, sensor, occ, (time - self._hit_latest) < memory,
                            self._sonar.last_until > live)
        for a in (map_occ, sensor, occ):
            a.setflags(write=False)
        return Window(occ=occ, map_occ=map_occ, sensor_occ=sensor,
                      origin=((i0 - self._pad - 0.5) * res, (j0 - self._pad - 0.5) * res),
                      resolution=res, cell0=(i0 - self._pad, j0 - self._pad), time=time)

