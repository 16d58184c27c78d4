// taut.h
// ------
// A free polyline pulled taut: the shortest path homotopic to it, bending only at
// obstacle corners (the path pulled tight like a string).
//
// Method (linear in the number of cells the polyline visits):
//  1. corridor: the 4-connected chain of free cells the polyline passes through
//     (a diagonal step through a lattice point goes via a free side cell; a piece
//     running along a grid line uses a free cell beside it); cells visited twice
//     close a loop, which is cut out (a path never gets longer for it);
//  2. funnel: the shortest path through the chain's portals (the edges between
//     consecutive cells), by the deque funnel of Lee and Preparata, O(chain);
//  3. a bend at a lattice point that is not a convex obstacle corner (the cell the
//     path wraps around is free) shows the corridor took the wrong side of that
//     point: the chain is rerouted around the other side and the funnel rerun.
//     Every reroute shortens the path; a path whose every bend wraps a blocked cell
//     is the shortest in its homotopy class.
//
// Blocked set: the one of line_of_sight.h (touching an obstacle edge or corner from
// outside is free, diagonal pinch points are blocked, outside the grid is obstacle).
// The result's segments are checked with segment_free before it is returned.
// Points are in cell units (x = col, y = row).

#ifndef OMPL_IMPROVED_ASTAR_TAUT_
#define OMPL_IMPROVED_ASTAR_TAUT_

#include "grid_view.h"

#include <cstdint>
#include <vector>

namespace oia
{
    /// Counters of one taut pull.
    struct TautStats
    {
        int64_t corridor_cells = 0;  ///< cells of the final corridor
        int iterations = 0;          ///< funnel runs (1 + reroutes rounds)
        int reroutes = 0;            ///< corridor reroutes around non-corner bends
    };

    /// Why a pull gave no path.
    enum class TautStatus
    {
        Ok = 0,
        Blocked = 1,    ///< the input polyline is not free (its corridor meets a blocked cell)
        Degenerate = 2, ///< fewer than 2 points, non-finite input
        Unchecked = 3,  ///< the result failed the final exact check (numerical trouble)
    };

    /// Pull the free polyline `pts` (n rows of x, y; cell units) taut. On Ok, `out`
    /// holds the taut path (k rows of x, y), first and last point equal to the input's.
    TautStatus taut_polyline(const GridView &g, const double *pts, int64_t n, std::vector<double> &out,
                             TautStats &stats);

    /// The 4-connected corridor (cells as col, row pairs) of the polyline; false if it
    /// meets a blocked cell. Exposed for tests.
    bool polyline_corridor(const GridView &g, const double *pts, int64_t n, std::vector<int32_t> &cells);
}  // namespace oia

#endif
