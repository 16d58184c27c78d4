"""
fcl/broad.py
------------

:class:`BroadPhase`: a conservative planar broad phase over the triangles of an
:class:`~.world.FclWorld`'s BVH, for checking many motions at once
(:meth:`~.world.FclWorld.segments_free_xy`).

Every query probe of the world (the zero-thickness box along a segment, the
capsule, the sphere) projects on the plane into the segment grown by the
robot radius ``r``, and every triangle projects into its planar footprint
(the vertical walls of an extruded outline into the outline edge; other
triangles into a planar triangle). A probe can touch a triangle only if the
planar distance between the segment and the footprint is at most ``r``. So a
motion whose segment stays farther than ``r + margin`` from every footprint
touches no triangle, and FCL would report no contact: it needs no FCL query.
The others (the candidates) are asked to FCL one by one, as before. The
verdicts are FCL's on every motion, provided FCL reports no contact between
shapes more than ``margin`` apart (measured: none on grazing motions down to
the exact distance, ``tests/test_collision.py``; the default margin,
:data:`BROAD_MARGIN`, is 1e-3 internal units, a thousandth of a grid cell).

The footprints are binned in a uniform grid (closed boxes; an overlap of two
boxes always shares a bin, as ``floor`` of a monotone expression is
monotone). For each motion, the (motion, footprint) pairs of the bins its
grown box covers are tested: boxes first, then the exact planar distance
from the segment to an edge footprint; a triangle footprint whose box
overlaps makes the motion a candidate. All vectorised in NumPy.

Immutable after construction: safe to share between threads.
"""

from __future__ import annotations

import math

import numpy as np

from ..typed import NDArray

__all__ = ["BroadPhase", "BROAD_MARGIN"]

#: Distance (internal units, grown by the radius: ``margin * (1 + r)``) beyond which a probe
#: and a footprint are taken as apart without asking FCL; far above rounding and FCL's
#: tolerances, far below the distances at which the smoothed curves pass obstacles.
BROAD_MARGIN = 1e-3

#: at most this many bins along an axis
_MAX_BINS = 512


def _point_segment_d2(
    px: NDArray[np.float64], py: NDArray[np.float64],
    ax: NDArray[np.float64], ay: NDArray[np.float64], bx: NDArray[np.float64], by: NDArray[np.float64],
) -> NDArray[np.float64]:  # fmt: skip
    """Squared distance from points p to segments a-b (elementwise; a == b allowed)."""
    ux, uy = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    uu = ux * ux + uy * uy
    t = np.divide(wx * ux + wy * uy, uu, out=np.zeros_like(uu), where=uu > 0.0)
    np.clip(t, 0.0, 1.0, out=t)
    dx, dy = wx - t * ux, wy - t * uy
    return dx * dx + dy * dy


class BroadPhase:
    """
    The planar footprints of a BVH's triangles (internal units), binned.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (k, 3) int
    """

    def __init__(self, vertices: NDArray[np.float64], faces: NDArray[np.int64]):
        tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces, dtype=np.int64)][:, :, :2]
        p0, p1, p2 = tri[:, 0], tri[:, 1], tri[:, 2]
        cross = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
        flat = cross == 0.0  # a vertical triangle: its footprint is the segment of its farthest pair
        f = tri[flat]
        d01 = np.sum((f[:, 0] - f[:, 1]) ** 2, axis=1)
        d02 = np.sum((f[:, 0] - f[:, 2]) ** 2, axis=1)
        d12 = np.sum((f[:, 1] - f[:, 2]) ** 2, axis=1)
        best = np.argmax(np.column_stack([d01, d02, d12]), axis=1)
        ia = np.array([0, 0, 1])[best]
        ib = np.array([1, 2, 2])[best]
        rows = np.arange(len(f))
        seg = np.hstack([f[rows, ia], f[rows, ib]])  # (s, 4) ax, ay, bx, by
        # one footprint per edge (the two triangles of a wall share it)
        swap = (seg[:, 0] > seg[:, 2]) | ((seg[:, 0] == seg[:, 2]) & (seg[:, 1] > seg[:, 3]))
        seg[swap] = seg[swap][:, [2, 3, 0, 1]]
        seg = np.unique(seg, axis=0) if len(seg) else seg.reshape(0, 4)
        area = tri[~flat]
        lo = np.vstack([np.minimum(seg[:, :2], seg[:, 2:]), area.min(axis=1) if len(area) else np.zeros((0, 2))])
        hi = np.vstack([np.maximum(seg[:, :2], seg[:, 2:]), area.max(axis=1) if len(area) else np.zeros((0, 2))])
        self.segments = seg
        #: footprint k is a planar triangle (not an edge) iff k >= edges
        self.edges = len(seg)
        self.lo, self.hi = lo, hi
        k = len(lo)
        self.size = k
        if k == 0:
            self.origin = np.zeros(2)
            self.cell = 1.0
            self.nx = self.ny = 1
            self.starts = np.zeros(2, dtype=np.int64)
            self.members = np.zeros(0, dtype=np.int64)
            return
        self.origin = lo.min(axis=0)
        ext = np.maximum(hi.max(axis=0) - self.origin, 1e-9)
        cell = max(math.sqrt(float(ext[0] * ext[1]) / k), float(ext.max()) / _MAX_BINS, 1e-9)
        self.cell = cell
        self.nx = int(min(_MAX_BINS, math.floor(ext[0] / cell) + 1))
        self.ny = int(min(_MAX_BINS, math.floor(ext[1] / cell) + 1))
        (c0, r0), (c1, r1) = self._bins(lo), self._bins(hi)
        nxs, nys = c1 - c0 + 1, r1 - r0 + 1
        counts = nxs * nys
        prim = np.repeat(np.arange(k), counts)
        j = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        bins = (np.repeat(r0, counts) + j // np.repeat(nxs, counts)) * self.nx + np.repeat(c0, counts) + j % np.repeat(nxs, counts)
        order = np.argsort(bins, kind="stable")
        self.members = prim[order]
        self.starts = np.searchsorted(bins[order], np.arange(self.nx * self.ny + 1))

    def _bins(self, p: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Bin column and row of points (clipped to the grid: clipping keeps overlaps)."""
        q = np.floor((p - self.origin) / self.cell)
        c = np.clip(q[:, 0], 0, self.nx - 1).astype(np.int64)
        r = np.clip(q[:, 1], 0, self.ny - 1).astype(np.int64)
        return c, r

    def candidates(self, P: NDArray[np.float64], Q: NDArray[np.float64], rho: float) -> NDArray[np.bool_]:
        """
        (m, 2), (m, 2) internal units, distance ``rho`` -> (m,) bool: False = the segment
        P[i]-Q[i] is certainly farther than ``rho`` from every footprint (True: it may not be).
        """
        m = len(P)
        out = np.zeros(m, dtype=bool)
        if m == 0 or self.size == 0:
            return out
        lo = np.minimum(P, Q) - rho
        hi = np.maximum(P, Q) + rho
        (c0, r0), (c1, r1) = self._bins(lo), self._bins(hi)
        nxs = np.maximum(c1 - c0 + 1, 0)
        nb = nxs * np.maximum(r1 - r0 + 1, 0)
        # (motion, bin) pairs
        mi = np.repeat(np.arange(m), nb)
        j = np.arange(len(mi)) - np.repeat(np.cumsum(nb) - nb, nb)
        w = nxs[mi]
        b = (r0[mi] + j // w) * self.nx + c0[mi] + j % w
        s0 = self.starts[b]
        cnt = self.starts[b + 1] - s0
        # (motion, footprint) pairs
        tot = int(cnt.sum())
        if tot == 0:
            return out
        mp = np.repeat(mi, cnt)
        k = self.members[np.repeat(s0 - (np.cumsum(cnt) - cnt), cnt) + np.arange(tot)]
        plo, phi = self.lo[k], self.hi[k]
        ov = np.all((plo <= hi[mp]) & (lo[mp] <= phi), axis=1)
        mp, k = mp[ov], k[ov]
        if len(k) == 0:
            return out
        tri = k >= self.edges
        out[mp[tri]] = True
        e = ~tri & ~out[mp]
        mp, k = mp[e], k[e]
        if len(k) == 0:
            return out
        s = self.segments[k]
        ax, ay, bx, by = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
        px, py = P[mp, 0], P[mp, 1]
        qx, qy = Q[mp, 0], Q[mp, 1]
        d2 = np.minimum.reduce([
            _point_segment_d2(px, py, ax, ay, bx, by),
            _point_segment_d2(qx, qy, ax, ay, bx, by),
            _point_segment_d2(ax, ay, px, py, qx, qy),
            _point_segment_d2(bx, by, px, py, qx, qy),
        ])
        # crossing (or collinear: taken as near); rounding can only misjudge the signs
        # when an end point is within rounding of the other segment, i.e. near it anyway
        ux, uy = qx - px, qy - py
        vx, vy = bx - ax, by - ay
        o1 = ux * (ay - py) - uy * (ax - px)
        o2 = ux * (by - py) - uy * (bx - px)
        o3 = vx * (py - ay) - vy * (px - ax)
        o4 = vx * (qy - ay) - vy * (qx - ax)
        near = (d2 <= rho * rho) | ((o1 * o2 <= 0.0) & (o3 * o4 <= 0.0))
        out[mp[near]] = True
        return out
