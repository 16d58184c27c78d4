// clearance.h
// -----------
// Exact Euclidean distance (cell units) from points, segments and polylines to the
// nearest obstacle square, capped at max_dist. border: cells outside the grid count
// as obstacles (otherwise they are ignored).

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
    /// distance found so far, so far-off segments stay cheap.
    double polyline_min_clearance(const GridView &g, const double *pts, int64_t n, double max_dist, bool border);

    /// How many values polyline_clearance writes for n points.
    inline int64_t polyline_clearance_count(int64_t n) { return n >= 2 ? n - 1 : n; }
}  // namespace oia

#endif
