"""
Compiled core of ompl_improved_astar (grid A* and JPS, exact line of sight, pruning, inflation, clearance). Points are in cell units (x = col, y = row); values are validated by the Python layer.
"""

import enum
from typing import Annotated

import numpy
import numpy.typing
from numpy.typing import NDArray


taut_array_fields: bool = True

taut_array_new: bool = True

class SearchState(enum.IntEnum):
    """State of an AStarSearch query."""

    IDLE = 0
    """no query begun"""

    RUNNING = 1
    """begun, not finished"""

    FOUND = 2
    """the goal was reached"""

    NO_PATH = 3
    """no path exists"""

class Algorithm(enum.IntEnum):
    """Search algorithm of AStarSearch.begin()."""

    ASTAR = 0
    """plain A*"""

    JPS = 1
    """jump point search (8-connected, no corner cutting)"""

class SmoothStatus(enum.IntEnum):
    """Outcome of LineOfSight.smooth()."""

    OK = 0
    """a collision-free sampled B-spline"""

    POLYGON_COLLIDES = 1
    """the control polygon collides"""

    MAX_REPAIRS = 2
    """still colliding after max_repairs rounds"""

    CANNOT_REFINE = 3
    """no control edge to split nor corner to sharpen"""

    TOO_MANY_SAMPLES = 4
    """the spacing is too small for the curve"""

    STOPPED = 5
    """the time limit passed before the curve was free"""

class Heuristic(enum.IntEnum):
    """A* heuristic (index into HEURISTICS)."""

    EUCLIDEAN = 0

    OCTILE = 1

    MANHATTAN = 2

class AStarSearch:
    """Reusable A*/JPS workspace over one occupancy grid (copied)."""

    def __init__(self, occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> None:
        """
        Raises ValueError when the grid has more cells than the search can index.
        """

    def search(self, start_col: int, start_row: int, goal_col: int, goal_row: int, connectivity: int = 8, heuristic: Heuristic = Heuristic.EUCLIDEAN, corner_cutting: bool = False, heuristic_weight: float = 1.0) -> tuple[Annotated[NDArray[numpy.int32], dict(shape=(None, None))] | None, int, float]:
        """Returns (cells (n, 2) int32 [col, row] or None, expansions, cost)."""

    def search_jps(self, start_col: int, start_row: int, goal_col: int, goal_row: int, heuristic: Heuristic = Heuristic.OCTILE) -> tuple[Annotated[NDArray[numpy.int32], dict(shape=(None, None))] | None, int, float]:
        """Jump point search (8-connected, no corner cutting); same optimal cost."""

    def prepare_jps(self) -> None:
        """
        Build the jump scanner's bit rows now (the first JPS query does otherwise; 2 bits per cell).
        """

    def begin(self, start_col: int, start_row: int, goal_col: int, goal_row: int, connectivity: int, heuristic: Heuristic, corner_cutting: bool, heuristic_weight: float, algorithm: Algorithm) -> None:
        """
        Begin a query, then step() and result(). Raises IndexError for a cell outside the grid.
        """

    def step(self, budget: int) -> SearchState:
        """
        Expand up to `budget` nodes (<= 0: until done); returns the SearchState.
        """

    def result(self) -> tuple[Annotated[NDArray[numpy.int32], dict(shape=(None, None))] | None, int, float]:
        """(cells or None, expansions, cost) of the last query."""

    @property
    def expansions(self) -> int: ...

    @property
    def state(self) -> SearchState: ...

    @property
    def rows(self) -> int: ...

    @property
    def cols(self) -> int: ...

class LineOfSight:
    """
    Exact line of sight over a grid copy with its free radii (long segments in open space are walked in jumps; the answers are those of segment_free).
    """

    def __init__(self, occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> None: ...

    def segment_free(self, x0: float, y0: float, x1: float, y1: float) -> bool: ...

    def prune_two_way(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, origin_y: float, resolution: float, k: int, optimal: bool, time_limit: float = float('inf'), check_input: bool = False) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None, int, bool, bool]:
        """
        prune_two_way() on this grid: (points or None, checks, complete, stopped). time_limit: seconds from the call; when it passes, stopped is True and points the valid progress so far. check_input: first test every input segment; when one collides, return (None, 0, False, False).
        """

    def smooth(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, origin_y: float, resolution: float, spacing: float, min_edge: float, max_repairs: int, max_samples: float, time_limit: float = float('inf')) -> tuple:
        """
        smoothing.smooth's B-spline loop on this grid: (status, points, control, repairs, sharp corners, inserted control points, colliding input segments, chords checked).
        """

    @property
    def rows(self) -> int: ...

    @property
    def cols(self) -> int: ...

def segment_free(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], x0: float, y0: float, x1: float, y1: float) -> bool:
    """
    Exact test: the closed segment avoids obstacle interiors and diagonal pinch corners.
    """

def point_free(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], x: float, y: float) -> bool: ...

def segments_free(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], segments: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> Annotated[NDArray[numpy.bool_], dict(shape=(None,))]:
    """Vectorised segment_free over (m, 4) [x0, y0, x1, y1]."""

def prune(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> tuple[list[int], int, bool]:
    """
    The paper's one-way pruning; returns (kept indices, segment checks, complete). complete is False when the point kept last has no collision-free successor.
    """

def prune_two_way(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, origin_y: float, resolution: float, k: int, optimal: bool) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None, int, bool]:
    """
    The paper's two-way round (bisect, prune forward, bisect, prune backward) on a world path, bit-identical to the NumPy layer; optimal=True (an optimal grid search path) enables the exact early rejection. Returns (points or None, segments walked, complete).
    """

def bspline_sample(control: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], spacing: float, extra_u: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], max_samples: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))], Annotated[NDArray[numpy.float64], dict(shape=(None,))]] | None:
    """
    Cubic uniform B-spline of the control sequence sampled at even arc length (plus the parameters extra_u); returns (points, u), or None when the curve needs more than max_samples samples.
    """

def inflate(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], offsets: Annotated[NDArray[numpy.int32], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> Annotated[NDArray[numpy.uint8], dict(shape=(None, None))]:
    """
    Stamp the (m, 2) [dcol, drow] structuring element at every boundary obstacle cell.
    """

def polyline_clearance(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], max_dist: float, border: bool) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
    """
    Exact per-segment distance to the nearest obstacle square, capped at max_dist.
    """

def polyline_min_clearance(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], max_dist: float, border: bool) -> float:
    """
    Exact smallest distance of the polyline to the nearest obstacle square, capped at max_dist.
    """

def dedup_indices(points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> Annotated[NDArray[numpy.int64], dict(shape=(None,))]:
    """
    metrics._dedup: indices of the points kept when every point within 1e-9 * max(1, extent) of the last kept one is dropped (the last point is kept).
    """

def reduce_indices(points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], tol_rad: float) -> Annotated[NDArray[numpy.int64], dict(shape=(None,))]:
    """
    metrics._reduce: dedup_indices, then greedily only the interior vertices whose heading change from the last kept vertex exceeds tol_rad (atan2, remainder(., 2 pi)).
    """

def densify(points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], spacing: float, max_points: int) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None:
    """
    metrics._densify: every segment split into max(1, ceil(length / spacing - 1e-6)) equal parts (bit-identical to the NumPy expression); None when none is split. ValueError beyond max_points.
    """

def path_min_clearance(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], max_dist: float, border: bool) -> float:
    """
    polyline_min_clearance's value, found coarse to fine (a first pass over ~64 spread segments bounds the search of every segment): fast on long curves through open space.
    """

def path_min_clearance_los(line_of_sight: LineOfSight, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], max_dist: float, border: bool) -> float:
    """
    path_min_clearance's value on the line of sight's grid, segments whose box grown by the bound holds no blocked cell (its summed-area table) not searched.
    """

def polyline_free_los(line_of_sight: LineOfSight, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> bool:
    """
    segment_free of every chord (cell units): chords whose grown box holds no blocked cell need no test.
    """

def curve_turns(points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], noise_coef: float, kmin: float) -> int:
    """
    metrics._curve_turns: the turns (maximal runs of samples turning the same way) of a sampled curve (libm atan2 / hypot, a +-2 pi wrap), or -1 when a heading change is too near a threshold or pi to decide it as NumPy's definition would.
    """

def numpy_sum(a: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> float:
    """
    np.sum of a contiguous float64 array, by NumPy's pairwise summation (the same float).
    """

class MetricPass:
    """
    metrics.path_metrics around NumPy's arctan2 and complex exponential: metric_parts at construction, then sizes(), chords(qx, qy, dx, dy) -> headings -> turns(hq, hd, tiny, z) -> wraps -> finish(w). One per call (not shared between threads).
    """

    def __init__(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], tol_rad: float, spacing: float, max_points: int) -> None: ...

    def sizes(self) -> tuple:
        """
        (chords of the reduced path; headings asked of its resampling (equal parts of a chord share one) or 0).
        """

    def chords(self, qx: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')], qy: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')], dx: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')] | None, dy: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')] | None) -> None:
        """Write the chords' components (the resampling's when it differs)."""

    def turns(self, hq: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], hd: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)] | None, tiny: float, z: Annotated[NDArray[numpy.complex128], dict(shape=(None,), order='C', device='cpu')]) -> int:
        """
        Write the heading changes still to wrap into z as complex 0 + 1j x (below tiny: their own wrap); returns their number.
        """

    def finish(self, w: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> tuple:
        """
        (length, turns, turning angle, smoothness, max curvature) given the wraps of turns()' values.
        """

def taut_polyline(occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None, int, int, int]:
    """
    The free polyline pulled taut (shortest homotopic path): (path or None, status, cells, runs).
    """

class TautMap:
    """Per-grid data of the taut stage (read-only once built; share it)."""

    def __init__(self, occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> None: ...

    def stage(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, origin_y: float, resolution: float, k: int, optimal: bool, max_flips: int, reference: bool = False) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None, int, int, float, float, float, float, float, int, int]:
        """
        The whole taut stage on a world path: (path or None, status, source, length, astar, paper, pruned, runs lengths, flips, checks). reference: the plain ways (no run look-ups in the map, sorted hulls, every run candidate pulled, a binary heap as the run searches' queue): the same result, slower (for tests).
        """

    def stage_path(self, points: Annotated[numpy.typing.NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, origin_y: float, resolution: float, k: int, optimal: bool, max_flips: int) -> tuple[Annotated[numpy.typing.NDArray[numpy.float64], dict(shape=(None, None))] | None, int]:
        """The stage's path and checks only: (path or None, checks)."""

    def word(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> Annotated[NDArray[numpy.int64], dict(shape=(None,))] | None:
        """
        Homotopy word of a polyline (cell units): signed crossings of the islands' cut pieces, reduced (equal words and end points: homotopic), or None when a crossing is not free.
        """

    def islands(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None, None))]:
        """Boxes [c0, r0, c1, r1] of the obstacle islands."""

class NavMesh:
    """
    Navigation mesh of a grid's free space (rectangles sharing exact edges; read-only, thread-safe) with the exact any-angle shortest-path search over it.
    """

    def __init__(self, occupied: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu', writable=False)], landmarks: int = 4, pass_through: bool = True, chords: bool = True) -> None:
        """
        landmarks: exact distance fields from that many far-apart points (0 to 8; each costs one one-to-all search at construction), giving the search a goal-distance lower bound stronger than the straight line where paths detour. pass_through: False turns off the strip step's pass-through (a cone crossing a strip strictly inside its far side's one portal; the same search nodes either way, for tests). chords: False turns off the staircase-corner rule (no turn at a corner inside a regular staircase unless an end of the query lies beside it; the same lengths either way, for tests).
        """

    def shortest_path(self, sx: float, sy: float, tx: float, ty: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None))] | None, float, int, int, int, bool]:
        """
        Exact Euclidean shortest path between two free points (cell units): (path (n, 2) or None, length, expanded nodes, generated nodes, turns, every segment free by the grid's exact segment check).
        """

    def rectangles(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None, None))]:
        """The polygons as (k, 4) int32 [x0, y0, x1, y1]."""

    @property
    def polygons(self) -> int: ...

    @property
    def vertices(self) -> int: ...

    @property
    def corners(self) -> int: ...

    @property
    def chord_corners(self) -> int: ...

    @property
    def landmarks(self) -> int: ...

HEURISTICS: tuple = ('euclidean', 'octile', 'manhattan')

MAX_SEARCH_CELLS: int = 2147483647
