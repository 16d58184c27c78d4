// jps.h
// -----
// Jump point search (Harabor & Grastien 2011) with the no-corner-cutting rules:
// the scans and the pruned successor directions. AStarSearch (astar.h) runs the
// open list; these functions only look at the grid.
//
// Two scanners with the same answers: the byte scanner (jump_straight / jump_diagonal,
// one cell per step on the padded grid; kept as the reference the tests compare
// against) and the block scanner (JumpBits, Harabor & Grastien 2014 "Improving jump
// point search"): a straight scan reads 64 cells of its row and of the two side rows
// per step and finds the first blocked cell or forced neighbour with bit operations;
// vertical scans run on a transposed copy.

#ifndef OMPL_IMPROVED_ASTAR_JPS_
#define OMPL_IMPROVED_ASTAR_JPS_

#include "grid_view.h"

#include <cstdint>
#include <vector>

namespace oia
{
    // Cells are padded indices here: (r + 1) * g.stride + c + 1 (no divisions in the scans).

    /// Straight scan from padded index p in (dc, dr) (one of them 0): the first jump
    /// point's padded index (the goal, padded index goal, counts as one), or -1.
    int64_t jump_straight(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr);

    /// Diagonal scan: each step needs both side cells free; a cell is a jump point when a
    /// straight scan along either component finds one. The jump point's padded index, or -1.
    int64_t jump_diagonal(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr);

    /// The padded grid as bits (1 = blocked), read-only once built: per padded row (for
    /// horizontal scans) and per padded column (the transposed grid, for vertical scans).
    /// Each line has a guard word of ones on both sides, and the bits past its end are ones.
    struct JumpBits
    {
        std::vector<uint64_t> rows, cols;
        int64_t row_words = 0, col_words = 0;  // words per line, guards included

        JumpBits() = default;
        explicit JumpBits(const PaddedGrid &g);

        bool empty() const { return rows.empty(); }
        /// Padded row y; bit x at [x >> 6], bit x & 63 ([-1] is the leading guard).
        const uint64_t *row(int64_t y) const { return rows.data() + y * row_words + 1; }
        /// Padded column x; bit y at [y >> 6], bit y & 63.
        const uint64_t *col(int64_t x) const { return cols.data() + x * col_words + 1; }
    };

    /// Block scan along one line from position p0 (exclusive) in direction dir (+1 or -1):
    /// line is the scanned line's bits, side_a / side_b the two neighbouring lines; goal
    /// the goal's position on this line or -1. The first jump point's position (the goal,
    /// a free cell with a forced neighbour), or -1 when a blocked cell comes first.
    int64_t block_scan(const uint64_t *line, const uint64_t *side_a, const uint64_t *side_b, int64_t p0, int dir,
                       int64_t goal);

    /// Diagonal scan with block straight scans, from padded (x, y) in (dc, dr); goal in
    /// padded coordinates. The number of diagonal steps to the jump point, or -1.
    int64_t block_jump_diagonal(const PaddedGrid &g, const JumpBits &b, int64_t gx, int64_t gy, int64_t x, int64_t y,
                                int dc, int dr);

    /// The pruned directions to scan from cell (uc, ur) reached from the jump point
    /// (pc, pr) (has_parent false: the start, all 8 directions). Writes (dc, dr) pairs,
    /// returns their count.
    int jps_directions(const PaddedGrid &g, int64_t uc, int64_t ur, int64_t pc, int64_t pr, bool has_parent,
                       int dirs[8][2]);
}  // namespace oia

#endif
