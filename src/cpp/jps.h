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
    // Cells are padded indices here: (r + 1) * g.stride + c + 1 (no divisions in the scans).

    /// Straight scan from padded index p in (dc, dr) (one of them 0): the first jump
    /// point's padded index (the goal, padded index goal, counts as one), or -1.
    int64_t jump_straight(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr);

    /// Diagonal scan: each step needs both side cells free; a cell is a jump point when a
    /// straight scan along either component finds one. The jump point's padded index, or -1.
    int64_t jump_diagonal(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr);

    /// The pruned directions to scan from cell (uc, ur) reached from the jump point
    /// (pc, pr) (has_parent false: the start, all 8 directions). Writes (dc, dr) pairs,
    /// returns their count.
    int jps_directions(const PaddedGrid &g, int64_t uc, int64_t ur, int64_t pc, int64_t pr, bool has_parent,
                       int dirs[8][2]);
}  // namespace oia

#endif
