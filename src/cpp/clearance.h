// clearance.h
// -----------
// Exact Euclidean distance (cell units) from points, segments and polylines to the
// nearest obstacle square, capped at max_dist. border: cells outside the grid count
// as obstacles (otherwise they are ignored).
//
// A segment's value is min(max_dist, its smallest distance to an obstacle square), the
// distance to a square being 0 where they meet (Liang-Barsky) and otherwise the smallest of
// the endpoints' distances to the square and the corners' distances to the segment. The
// search scans a swath around the segment as wide as the bound; the endpoints' ring searches
// (shared by the two segments of a vertex, and skipped once the bound is small) only narrow
// it, and squares that a lower bound puts beyond the best so far are skipped: none of that
// changes the value, which tests/test_metrics.py compares with a brute-force reference.

#ifndef OMPL_IMPROVED_ASTAR_CLEARANCE_
#define OMPL_IMPROVED_ASTAR_CLEARANCE_

#include "grid_view.h"

#include <cstdint>

namespace oia
{
    double point_clearance(const GridView &g, double x, double y, double max_dist, bool border);

    double segment_clearance(const GridView &g, double x0, double y0, double x1, double y1, double max_dist,
                             bool border);

    /// pts (n, 2) -> out: the n - 1 segment clearances (n == 1: the point's clearance).
    /// Returns the number of values written (n - 1, or n when n < 2).
    int64_t polyline_clearance(const GridView &g, const double *pts, int64_t n, double max_dist, bool border,
                               double *out);

    /// The polyline's smallest clearance: each segment is searched only up to the best
    /// distance found so far, so far-off segments stay cheap (the minimum of polyline_clearance,
    /// exactly).
    double polyline_min_clearance(const GridView &g, const double *pts, int64_t n, double max_dist, bool border);

    /// How many values polyline_clearance writes for n points.
    inline int64_t polyline_clearance_count(int64_t n) { return n >= 2 ? n - 1 : n; }
}  // namespace oia

#endif
