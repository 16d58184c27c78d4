"""
fcl/geometry.py
---------------

Planar polygon geometry for the FCL worlds, NumPy only (no FCL, no trimesh):

* a grid's blocked set (open obstacle squares, plus the corners shared by two
  diagonally touching obstacle cells) shrunk by ``eps``, as few rectangles
  (run merging, :func:`grid_rectangles`) or as its outline with collinear
  pieces merged (:func:`grid_outline`);
* point-in-region by the even-odd rule over outline edges (:class:`EvenOdd`);
* convex hulls (:func:`convex_hull`), hulls grown by a disc
  (:func:`grown_hull`), and simple polygons split into convex pieces by ear
  clipping (:func:`convex_pieces`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..typed import ArrayLike, NDArray

__all__ = [
    "GRID_EPS",
    "grid_rectangles",
    "grid_outline",
    "frame_rectangles",
    "EvenOdd",
    "convex_hull",
    "grown_hull",
    "convex_pieces",
]

#: How far (in cells) grid obstacles are shrunk so that touching is never reported.
GRID_EPS = 1e-5


# -- a grid's blocked set -----------------------------------------------------------------

def _refined_blocked(occ: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """
    The grid's blocked set as a refined (2R+5, 2C+5) bool image of a padded grid.

    The grid is padded with one ring of obstacle cells (outside = obstacle).
    Refined index ``2k`` is the grid line ``k`` of the padded grid (an
    ``2 eps`` wide strip), index ``2k+1`` the interior of cell ``k``; so
    element ``[2r+1, 2c+1]`` is a cell, ``[2r+1, 2c]`` a vertical edge,
    ``[2r, 2c+1]`` a horizontal edge and ``[2r, 2c]`` a lattice point. An edge
    is blocked iff both its cells are obstacles, a lattice point iff two
    diagonally opposite cells around it are.
    """
    rows, cols = occ.shape
    pad = np.ones((rows + 2, cols + 2), dtype=bool)
    pad[1:-1, 1:-1] = occ
    f = np.zeros((2 * (rows + 2) + 1, 2 * (cols + 2) + 1), dtype=bool)
    f[1::2, 1::2] = pad
    f[1::2, 2:-1:2] = pad[:, :-1] & pad[:, 1:]
    f[2:-1:2, 1::2] = pad[:-1, :] & pad[1:, :]
    a, b, c, d = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
    f[2:-1:2, 2:-1:2] = (a & d) | (b & c)
    return f


def _merge_runs(image: NDArray[np.bool_]) -> NDArray[np.int64]:
    """
    Cover the True pixels of a bool image by disjoint rectangles (run merging).

    Each row's maximal runs are found with numpy; a run with the same column
    extent as a run of the previous row extends that rectangle.

    Returns
    -------
    (k, 4) int
      Inclusive pixel ranges ``[col0, col1, row0, row1]``.
    """
    rows = image.shape[0]
    out: list[tuple[int, int, int, int]] = []
    open_: dict[tuple[int, int], int] = {}
    padded = np.zeros((rows, image.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = image
    d = np.diff(padded, axis=1)
    starts_r, starts_c = np.nonzero(d == 1)
    ends_r, ends_c = np.nonzero(d == -1)
    # runs come out row-major, so starts and ends pair up in order
    bounds = np.searchsorted(starts_r, np.arange(rows + 1))
    sc, ec = starts_c.tolist(), (ends_c - 1).tolist()
    for r in range(rows):
        new: dict[tuple[int, int], int] = {}
        for i in range(bounds[r], bounds[r + 1]):
            key = (sc[i], ec[i])
            new[key] = open_.pop(key, r)
        for (c0, c1), r0 in open_.items():
            out.append((c0, c1, r0, r - 1))
        open_ = new
    for (c0, c1), r0 in open_.items():
        out.append((c0, c1, r0, rows - 1))
    del ends_r
    return np.array(out, dtype=np.int64).reshape(-1, 4)


def _refined_to_units(idx: NDArray[np.int64], upper: bool, eps: float) -> NDArray[np.float64]:
    """Refined indices -> cell-unit coordinates of the padded grid, minus the 1-cell pad."""
    half = idx // 2
    even = idx % 2 == 0
    if upper:
        v = np.where(even, half + eps, half + 1 - eps)
    else:
        v = np.where(even, half - eps, half + eps)
    return v - 1.0


def grid_rectangles(
    occupied: ArrayLike, eps: float = GRID_EPS, border: bool = True
) -> NDArray[np.float64]:
    """
    Few rectangles whose union is a grid's blocked set shrunk by ``eps``.

    Parameters
    ----------
    occupied : (rows, cols) bool
      Obstacle cells, indexed [row, col].
    eps : float
      Shrink distance in cells, ``0 < eps < 0.25``.
    border : bool
      Include the one-cell obstacle frame around the grid (outside = obstacle).

    Returns
    -------
    (k, 4) float, cell units
      ``[xmin, ymin, xmax, ymax]`` per rectangle (x = col, y = row).
    """
    r = _merge_runs(_blocked_image(occupied, border))
    return np.stack(
        [
            _refined_to_units(r[:, 0], False, eps),
            _refined_to_units(r[:, 2], False, eps),
            _refined_to_units(r[:, 1], True, eps),
            _refined_to_units(r[:, 3], True, eps),
        ],
        axis=1,
    )


def _runs(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], ...]:
    """Maximal runs of True along each row of a 2-D mask: (row, first col, last col)."""
    padded = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    d = np.diff(padded, axis=1)
    rows, c0 = np.nonzero(d == 1)
    _, c1 = np.nonzero(d == -1)
    return rows, c0, c1 - 1


def _blocked_image(occupied: ArrayLike, border: bool) -> NDArray[np.bool_]:
    f = _refined_blocked(np.asarray(occupied, dtype=bool))
    if not border:
        f[:3, :] = False
        f[-3:, :] = False
        f[:, :3] = False
        f[:, -3:] = False
    return f


def grid_outline(
    occupied: ArrayLike, eps: float = GRID_EPS, border: bool = True
) -> NDArray[np.float64]:
    """
    The outline of a grid's blocked set shrunk by ``eps``, as few axis-aligned edges.

    Collinear boundary pieces are merged into one edge, so the edge count is
    the number of straight pieces of the obstacles' outline (independent of
    their area). Parameters as for :func:`grid_rectangles`.

    Returns
    -------
    (m, 2, 2) float, cell units
      Edge end points ``[[x0, y0], [x1, y1]]``.
    """
    f = _blocked_image(occupied, border)
    out = []
    for img, swap in ((f, False), (np.ascontiguousarray(f.T), True)):
        # boundaries between refined rows i and i+1 of img, merged along the row
        r, c0, c1 = _runs(img[:-1, :] != img[1:, :])
        at = _refined_to_units(r, True, eps)
        a = _refined_to_units(c0, False, eps)
        b = _refined_to_units(c1, True, eps)
        e = np.stack([np.column_stack([a, at]), np.column_stack([b, at])], axis=1)
        out.append(e[:, :, ::-1] if swap else e)
    return np.concatenate(out, axis=0)


def frame_rectangles(lo: NDArray[np.float64], hi: NDArray[np.float64], width: float) -> NDArray:
    """Four rectangles framing the box [lo, hi] from outside (touching it)."""
    (x0, y0), (x1, y1), w = lo, hi, width
    return np.array(
        [
            [x0 - w, y0 - w, x1 + w, y0],
            [x0 - w, y1, x1 + w, y1 + w],
            [x0 - w, y0, x0, y1],
            [x1, y0, x1 + w, y1],
        ]
    )


class EvenOdd:
    """Point-in-region by the even-odd rule on a set of closed outline edges, binned by y."""

    def __init__(self, edges: NDArray[np.float64]):
        e = np.asarray(edges, dtype=np.float64).reshape(-1, 2, 2)
        self.ax, self.ay = e[:, 0, 0], e[:, 0, 1]
        self.bx, self.by = e[:, 1, 0], e[:, 1, 1]
        dy = self.by - self.ay
        with np.errstate(divide="ignore", invalid="ignore"):
            self.slope = np.where(dy != 0, (self.bx - self.ax) / dy, 0.0)
        m = len(e)
        if m == 0:
            self.y0, self.h, self.nb = 0.0, 1.0, 0
            return
        ylo, yhi = np.minimum(self.ay, self.by), np.maximum(self.ay, self.by)
        self.y0, self.y1 = float(ylo.min()), float(yhi.max())
        self.nb = max(1, int(math.sqrt(m)))
        self.h = (self.y1 - self.y0) / self.nb or 1.0
        # one bin of slack on each side so rounding at bin borders never drops an edge
        b0 = np.clip(np.floor((ylo - self.y0) / self.h).astype(np.int64) - 1, 0, self.nb - 1)
        b1 = np.clip(np.floor((yhi - self.y0) / self.h).astype(np.int64) + 1, 0, self.nb - 1)
        counts = b1 - b0 + 1
        idx = np.repeat(np.arange(m), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        bins = np.repeat(b0, counts) + offs
        order = np.argsort(bins, kind="stable")
        self.members = idx[order]
        self.starts = np.searchsorted(bins[order], np.arange(self.nb + 1))

    def __call__(self, x: float, y: float) -> bool:
        if self.nb == 0 or not (self.y0 <= y <= self.y1):
            return False
        b = min(int((y - self.y0) / self.h), self.nb - 1)
        e = self.members[self.starts[b] : self.starts[b + 1]]
        ay, by = self.ay[e], self.by[e]
        cross = (ay > y) != (by > y)
        xi = self.ax[e] + (y - ay) * self.slope[e]
        return bool(np.count_nonzero(cross & (x < xi)) % 2)


def convex_hull(points: ArrayLike) -> NDArray[np.float64]:
    """CCW convex hull (monotone chain) of (n, 2) points; 1 or 2 points for degenerate input."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    pts = pts[keep]
    if len(pts) <= 2:
        return pts
    seq = pts.tolist()

    def half(seq: list[list[float]]) -> list[list[float]]:
        out: list = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(seq), half(seq[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return hull if len(hull) >= 2 else pts[[0, -1]]


_OCTAGON = np.array([[math.cos(a), math.sin(a)] for a in np.arange(8) * math.pi / 4])
_OCTAGON /= math.cos(math.pi / 8)  # circumscribes the unit disc


def grown_hull(points: ArrayLike, d: float) -> NDArray[np.float64]:
    """
    A CCW convex polygon containing the convex hull of ``points`` grown by a disc of radius ``d``.

    The hull's edges are pushed out by ``d`` (mitre joins); degenerate hulls
    (a point or a segment) get an octagon circumscribing the disc at each end.
    """
    hull = convex_hull(points)
    if d <= 0.0:
        return hull
    if len(hull) < 3:
        return convex_hull((hull[:, None, :] + d * _OCTAGON[None]).reshape(-1, 2))
    e = np.roll(hull, -1, axis=0) - hull
    # outward normals of a CCW hull
    n = np.column_stack([e[:, 1], -e[:, 0]]) / np.linalg.norm(e, axis=1)[:, None]
    n_prev = np.roll(n, 1, axis=0)
    return hull + d * (n_prev + n) / (1.0 + np.sum(n_prev * n, axis=1))[:, None]


def _signed_area(poly: NDArray[np.float64]) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _crossing_edges(p: NDArray[np.float64]) -> tuple[int, int] | None:
    """The first pair of non-adjacent polygon edges that touch or cross, or None (O(n^2))."""
    n = len(p)

    def orient(a, b, c):
        v = float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        return (v > 0) - (v < 0)

    def on(a, b, c):  # c on segment a-b, given collinear
        return (min(a[0], b[0]) <= c[0] <= max(a[0], b[0])
                and min(a[1], b[1]) <= c[1] <= max(a[1], b[1]))

    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or j == (i + 1) % n:
                continue
            c, d = p[j], p[(j + 1) % n]
            o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
            if (o1 != o2 and o3 != o4) or (o1 == 0 and on(a, b, c)) or (o2 == 0 and on(a, b, d)) \
                    or (o3 == 0 and on(c, d, a)) or (o4 == 0 and on(c, d, b)):
                return i, j
    return None


def convex_pieces(polygon: ArrayLike) -> list[NDArray[np.float64]]:
    """
    Split a simple polygon into convex pieces (itself if convex, else ear-clipped triangles).

    Parameters
    ----------
    polygon : (n, 2) float
      Vertices in order (either orientation), n >= 3, no self-intersections.

    Returns
    -------
    list of (k, 2) float
      CCW convex polygons whose union is the polygon.
    """
    p = np.asarray(polygon, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise InputError(f"a polygon needs (n, 2) vertices with n >= 3, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise InputError("polygon vertices must be finite")
    area = _signed_area(p)
    if area == 0.0:
        raise InputError("polygon has zero area")
    bad = _crossing_edges(p)
    if bad is not None:
        raise InputError(f"polygon is not simple: edges {bad[0]} and {bad[1]} cross")
    if area < 0:
        p = p[::-1]
    e1 = np.roll(p, -1, axis=0) - p
    e2 = np.roll(e1, -1, axis=0)
    turns = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    if np.all(turns >= 0):
        return [p]
    # ear clipping, O(n^2): fine for robot footprints
    idx = list(range(len(p)))
    tris: list[NDArray[np.float64]] = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(p) ** 2:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = p[i0], p[i1], p[i2]
            if cross(a, b, c) <= 0:
                continue
            if any(
                cross(a, b, p[m]) >= 0 and cross(b, c, p[m]) >= 0 and cross(c, a, p[m]) >= 0
                for m in idx if m not in (i0, i1, i2)
            ):
                continue
            tris.append(np.array([a, b, c]))
            idx.pop(k)
            break
        else:
            raise InputError("polygon is not simple (ear clipping found no ear)")
    tris.append(p[idx])
    return tris


