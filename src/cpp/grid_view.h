// grid_view.h
// -----------
// A read-only view of an occupancy grid, the one input every unit of the core shares.
//
// Contract (the Python layer in search.py / grid.py owns validation):
//   occ : (rows, cols) uint8, C-contiguous, nonzero = obstacle, indexed [row, col].
//   Points are in *cell units*: x = col, y = row; cell (c, r) is the closed square
//   [c, c+1] x [r, r+1]. Cells outside the grid count as obstacles.

#ifndef OMPL_IMPROVED_ASTAR_GRID_VIEW_
#define OMPL_IMPROVED_ASTAR_GRID_VIEW_

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace oia
{
    /// The largest grid (in cells) the search can index: cell indices are int32.
    constexpr int64_t MAX_SEARCH_CELLS = std::numeric_limits<int32_t>::max();

    /// Neighbour order: E, W, N, S, NE, NW, SE, SW (dx, dy in cells).
    constexpr int DX[8] = {1, -1, 0, 0, 1, -1, 1, -1};
    constexpr int DY[8] = {0, 0, 1, -1, 1, 1, -1, -1};

    constexpr double SQRT2 = 1.41421356237309504880;

    /// A read-only (rows, cols) occupancy grid; out-of-range cells are obstacles.
    struct GridView
    {
        const uint8_t *occ;
        int64_t cols, rows;

        GridView(const uint8_t *o, int64_t c, int64_t r) : occ(o), cols(c), rows(r) {}

        bool contains(int64_t c, int64_t r) const
        {  // 0 <= c < cols and 0 <= r < rows in two unsigned comparisons (cols, rows >= 0)
            return (static_cast<uint64_t>(c) < static_cast<uint64_t>(cols)) &
                   (static_cast<uint64_t>(r) < static_cast<uint64_t>(rows));
        }

        bool blocked(int64_t c, int64_t r) const { return !contains(c, r) || occ[r * cols + c] != 0; }

        bool free(int64_t c, int64_t r) const { return contains(c, r) && occ[r * cols + c] == 0; }

        int64_t cells() const { return rows * cols; }
    };

    /// A copy of a grid with a one-cell obstacle border, for the search's inner loops:
    /// free(c, r) needs no range test for -1 <= c <= cols, -1 <= r <= rows.
    struct PaddedGrid
    {
        std::vector<uint8_t> occ;  ///< (rows + 2) x (cols + 2), nonzero = obstacle
        int64_t cols = 0, rows = 0, stride = 2;

        PaddedGrid() = default;
        PaddedGrid(const uint8_t *o, int64_t c, int64_t r) : occ(static_cast<size_t>((r + 2) * (c + 2)), 1), cols(c), rows(r), stride(c + 2)
        {
            for (int64_t y = 0; y < r; ++y)
                for (int64_t x = 0; x < c; ++x)
                    occ[static_cast<size_t>((y + 1) * stride + x + 1)] = o[y * c + x] != 0;
        }

        bool contains(int64_t c, int64_t r) const { return c >= 0 && r >= 0 && c < cols && r < rows; }

        bool free(int64_t c, int64_t r) const { return occ[static_cast<size_t>((r + 1) * stride + c + 1)] == 0; }
    };

    /// True iff a (rows, cols) grid can be searched (its cell indices fit the index type).
    bool fits_search_index(int64_t rows, int64_t cols);
}  // namespace oia

#endif
