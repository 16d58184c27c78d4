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
#include <cstdint>
#include <vector>

namespace oia
{
    constexpr double SNAP_EPS = 1e-9;

    /// True iff the point (x, y) (cell units) lies in the blocked set X.
    bool point_blocked(const GridView &g, double x, double y);

    /// True iff the closed segment (x0, y0)-(x1, y1) avoids the blocked set X.
    bool segment_free(const GridView &g, double x0, double y0, double x1, double y1);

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
            return (c < 0 || r < 0 || c >= cols || r >= rows) ? 0 : radius[static_cast<size_t>(r * cols + c)];
        }
    };

    /// segment_free for a segment whose two end points are known to be free (the walk only;
    /// a short segment inside a block of free cells is answered without a walk).
    /// With fr, crossings inside a free block are skipped (same result, fewer steps in open space).
    /// hit (optional, 2 values): when blocked, an obstacle cell (col, row) that blocks it
    /// (possibly outside the grid).
    bool segment_free_between_free_points(const GridView &g, double x0, double y0, double x1, double y1,
                                          const FreeRadius *fr = nullptr, int64_t *hit = nullptr);

    /// True iff the segment meets the square [c + 1e-6, c + 1 - 1e-6] x [r + ..]. For an
    /// obstacle cell (c, r) that proves segment_free false: the segment's piece in that cell
    /// then has its midpoint at least 5e-7 inside it (distance to a convex boundary is
    /// concave along a chord), and the walk tests that midpoint.
    inline bool crosses_cell_core(double x0, double y0, double x1, double y1, int64_t c, int64_t r)
    {
        // separating axes of a segment and a box: the box's two axes, then the segment's normal
        // (no divisions; a rounding slip of 1e-16 is harmless, the core lies 1e-6 inside the cell)
        constexpr double MU = 1e-6;
        const double lx = static_cast<double>(c) + MU, hx = static_cast<double>(c + 1) - MU;
        const double ly = static_cast<double>(r) + MU, hy = static_cast<double>(r + 1) - MU;
        if (std::max(x0, x1) < lx || std::min(x0, x1) > hx || std::max(y0, y1) < ly || std::min(y0, y1) > hy)
            return false;
        const double dx = x1 - x0, dy = y1 - y0;
        const double a1 = dx * (ly - y0) - dy * (lx - x0), a2 = dx * (ly - y0) - dy * (hx - x0);
        const double a3 = dx * (hy - y0) - dy * (lx - x0), a4 = dx * (hy - y0) - dy * (hx - x0);
        return !((a1 > 0.0 && a2 > 0.0 && a3 > 0.0 && a4 > 0.0) || (a1 < 0.0 && a2 < 0.0 && a3 < 0.0 && a4 < 0.0));
    }

    /// segs: m rows of [x0, y0, x1, y1]; out[i] = segment_free(segment i).
    void segments_free(const GridView &g, const double *segs, int64_t m, bool *out);
}  // namespace oia

#endif
