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

namespace oia
{
    constexpr double SNAP_EPS = 1e-9;

    /// True iff the point (x, y) (cell units) lies in the blocked set X.
    bool point_blocked(const GridView &g, double x, double y);

    /// True iff the closed segment (x0, y0)-(x1, y1) avoids the blocked set X.
    bool segment_free(const GridView &g, double x0, double y0, double x1, double y1);

    /// segs: m rows of [x0, y0, x1, y1]; out[i] = segment_free(segment i).
    void segments_free(const GridView &g, const double *segs, int64_t m, bool *out);
}  // namespace oia

#endif
