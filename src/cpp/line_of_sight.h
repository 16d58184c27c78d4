// line_of_sight.h
// ---------------
// Exact point and segment tests against the blocked set of a grid.
//
// The blocked set X is the interior of the union of the obstacle squares plus every
// lattice point shared by two diagonally touching obstacle cells. A point or segment
// is free iff it does not meet X, so touching an obstacle edge from outside is free.
// Coordinates within SNAP_EPS of an integer are treated as that integer.

#ifndef OMPL_IMPROVED_ASTAR_LINE_OF_SIGHT_
#define OMPL_IMPROVED_ASTAR_LINE_OF_SIGHT_

#include "grid_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace oia
{
    constexpr double SNAP_EPS = 1e-9;

    /// The snapped coordinate of v, without a libm call: k = floor(snap(v)) and on = (snap(v) is
    /// an integer), snap(v) = the nearest integer n when |v - n| <= SNAP_EPS, else v. False (k, on
    /// unset) when |v| >= 1e15 or v is not finite (then far outside any grid).
    /// Exact: t = floor(v) by the truncating cast, and the differences v - t and (t + 1) - v are
    /// computed exactly whenever they are <= 0.5 (Sterbenz; t = 0 and t + 1 = 0 trivially), so the
    /// tests against SNAP_EPS decide as |v - nearbyint(v)| <= SNAP_EPS does.
    inline void snap_axis_near(double v, int64_t &k, bool &on);

    inline bool snap_axis(double v, int64_t &k, bool &on)
    {
        if (!(std::fabs(v) < 1e15))
            return false;
        snap_axis_near(v, k, on);
        return true;
    }

    /// snap_axis for a v known to satisfy |v| < 1e15 (no range test).
    inline void snap_axis_near(double v, int64_t &k, bool &on)
    {
        int64_t t = static_cast<int64_t>(v);
        t -= static_cast<double>(t) > v;
        if (v - static_cast<double>(t) <= SNAP_EPS)
        {
            k = t;
            on = true;
        }
        else if (static_cast<double>(t + 1) - v <= SNAP_EPS)
        {
            k = t + 1;
            on = true;
        }
        else
        {
            k = t;
            on = false;
        }
    }

    /// The blocked-set test of a snapped point: (c, r) = the floors of its snapped coordinates,
    /// on_x / on_y: the snapped x / y is an integer (on a vertical / horizontal grid line).
    inline bool snapped_blocked(const GridView &g, int64_t c, bool on_x, int64_t r, bool on_y)
    {
        if (!on_y)  // a cell interior, or a vertical edge: interior of the union iff both sides are obstacles
            return on_x ? (g.blocked(c - 1, r) && g.blocked(c, r)) : g.blocked(c, r);
        if (!on_x)  // on a horizontal edge
            return g.blocked(c, r - 1) && g.blocked(c, r);
        // lattice point: blocked iff a diagonal pair of the four cells around it are obstacles
        return (g.blocked(c - 1, r - 1) && g.blocked(c, r)) || (g.blocked(c, r - 1) && g.blocked(c - 1, r));
    }

    /// True iff the point (x, y) (cell units) lies in the blocked set X. A point with a coordinate
    /// of magnitude >= 1e15, infinite or NaN is blocked: every cell around it is outside the grid.
    inline bool point_blocked(const GridView &g, double x, double y)
    {
        int64_t c, r;
        bool on_x, on_y;
        if (!snap_axis(x, c, on_x) || !snap_axis(y, r, on_y))
            return true;
        return snapped_blocked(g, c, on_x, r, on_y);
    }

    /// True iff the closed segment (x0, y0)-(x1, y1) avoids the blocked set X.
    bool segment_free(const GridView &g, double x0, double y0, double x1, double y1);

    /// A coordinate on the 1/16 lattice within 2^20 of the origin (NaN and infinities are not).
    inline bool on_lattice16(double v)
    {
        const double y = v * 16.0;
        return std::fabs(v) <= 1048576.0 && y == static_cast<double>(static_cast<int64_t>(y));
    }

    /// A lattice segment: both ends on the 1/16 lattice (|coordinate| <= 2^20) and |dx|, |dy| <= 1024.
    /// Its walk (segment_free_between_free_points) decides every test as exact arithmetic does. With
    /// X = 16 x integers, a crossing's parameter is t = (16 k - X0) / DX (|DX| <= 2^14), so a crossing's
    /// other coordinate is an integer or >= 2^-18 (3.8e-6) from every integer; two different crossing
    /// parameters differ by >= 2^-28, so a piece between two events spans >= 2^-18 along each axis it
    /// moves on and its midpoint lies >= 2^-19 inside its cell there. The computed values (two roundings
    /// of values below 2^21: < 4e-10 off; the parameters by one ulp of 1) thus fall on the same side of
    /// every SNAP_EPS band, cell side and of each other as the exact ones. Consequences: the walk gives the
    /// same answer in both directions (the same points are tested), and a piece's midpoint lies in the
    /// cell before the next grid lines, on no grid line of an axis the segment moves along.
    inline bool lattice_segment(double x0, double y0, double x1, double y1)
    {
        return on_lattice16(x0) && on_lattice16(y0) && on_lattice16(x1) && on_lattice16(y1) &&
               std::fabs(x1 - x0) <= 1024.0 && std::fabs(y1 - y0) <= 1024.0;
    }

    /// Per free cell, the radius k of the largest free block around it: every cell within
    /// Chebyshev distance k is free and inside the grid (0 next to an obstacle or the border).
    /// Lets a walk jump over open space; the answer of the walk does not change.
    struct FreeRadius
    {
        std::vector<uint16_t> radius;  ///< rows x cols
        int64_t cols = 0, rows = 0;

        explicit FreeRadius(const GridView &g);

        int64_t at(int64_t c, int64_t r) const
        {
            const bool in = (static_cast<uint64_t>(c) < static_cast<uint64_t>(cols)) &
                            (static_cast<uint64_t>(r) < static_cast<uint64_t>(rows));
            return in ? radius[static_cast<size_t>(r * cols + c)] : 0;
        }
    };

    /// segment_free for a segment whose two end points are known to be free (the walk only;
    /// a short segment inside a block of free cells is answered without a walk).
    /// With fr, crossings inside a free block are skipped (same result, fewer steps in open space).
    /// hit (optional, 2 values): when blocked, an obstacle cell (col, row) that blocks it
    /// (possibly outside the grid).
    bool segment_free_between_free_points(const GridView &g, double x0, double y0, double x1, double y1,
                                          const FreeRadius *fr = nullptr, int64_t *hit = nullptr);

    /// The separating-axis test on the segment's normal, from the products P1 = dx (ly - y0), P2 = dx (hy - y0),
    /// Q1 = dy (lx - x0), Q2 = dy (hx - x0): the four corners' cross products are a = P - Q (each pair), all > 0
    /// (the box above the line) or all < 0 (below). The sign of a rounded difference of two finite doubles is the
    /// sign of the exact one (zero only when they are equal), so "all P - Q > 0" is min P > max Q and "all < 0" is
    /// max P < min Q: the same decisions as the four differences, with fewer operations.
    inline bool straddle_free(double p1, double p2, double q1, double q2)
    {
        return (std::min(p1, p2) > std::max(q1, q2)) | (std::max(p1, p2) < std::min(q1, q2));
    }

    /// True iff the segment meets the square [c + 1e-6, c + 1 - 1e-6] x [r + ..]. For an
    /// obstacle cell (c, r) that proves segment_free false: the segment's piece in that cell
    /// then has its midpoint at least 5e-7 inside it (distance to a convex boundary is
    /// concave along a chord), and the walk tests that midpoint.
    /// Whether segment (x0, y0) -> (x1, y1) meets the closed box [lx, hx] x [ly, hy]: separating axes of a
    /// segment and a box, the box's two axes, then the segment's normal (no divisions).
    inline bool segment_meets_box(double x0, double y0, double x1, double y1, double lx, double hx, double ly,
                                  double hy)
    {
        // every test evaluated and combined bitwise: the outcome is the short-circuit one, without the
        // branches (which the callers' mixed hits and misses make unpredictable)
        if ((std::max(x0, x1) < lx) | (std::min(x0, x1) > hx) | (std::max(y0, y1) < ly) | (std::min(y0, y1) > hy))
            return false;
        const double dx = x1 - x0, dy = y1 - y0;
        return !straddle_free(dx * (ly - y0), dx * (hy - y0), dy * (lx - x0), dy * (hx - x0));
    }

    inline bool crosses_cell_core(double x0, double y0, double x1, double y1, int64_t c, int64_t r)
    {
        // the cell's core: a rounding slip of 1e-16 in the test is harmless, the core lies 1e-6 inside the cell
        constexpr double MU = 1e-6;
        return segment_meets_box(x0, y0, x1, y1, static_cast<double>(c) + MU, static_cast<double>(c + 1) - MU,
                                 static_cast<double>(r) + MU, static_cast<double>(r + 1) - MU);
    }

    /// segs: m rows of [x0, y0, x1, y1]; out[i] = segment_free(segment i).
    void segments_free(const GridView &g, const double *segs, int64_t m, bool *out);
}  // namespace oia

#endif
