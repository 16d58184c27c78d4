// jps.h
// -----
// Jump point search (Harabor & Grastien 2011) with the no-corner-cutting rules:
// the scans and the pruned successor directions. AStarSearch (astar.h) runs the
// open list; these functions only look at the grid.

#ifndef OMPL_IMPROVED_ASTAR_JPS_
#define OMPL_IMPROVED_ASTAR_JPS_

#include "grid_view.h"

#include <cstdint>

namespace oia
{
    /// Straight scan from (c, r) in (dc, dr) (one of them 0): the first jump point's
    /// cell index (the goal counts as one), or -1.
    int64_t jump_straight(const PaddedGrid &g, int64_t goal, int64_t c, int64_t r, int dc, int dr);

    /// Diagonal scan: each step needs both side cells free; a cell is a jump point when a
    /// straight scan along either component finds one. The jump point's index, or -1.
    int64_t jump_diagonal(const PaddedGrid &g, int64_t goal, int64_t c, int64_t r, int dc, int dr);

    /// The pruned directions to scan from cell u reached from jump point `parent`
    /// (-1: the start, all 8 directions). Writes (dc, dr) pairs, returns their count.
    int jps_directions(const PaddedGrid &g, int64_t u, int64_t parent, int dirs[8][2]);
}  // namespace oia

#endif
