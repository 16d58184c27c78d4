// smooth.h
// --------
// The collision-free cubic B-spline of smoothing.py (sampling, chord checks and the
// repair loop) in one compiled call over the exact grid line of sight. Same rules as
// the NumPy loop: tripled end points, repair by bisecting the control edges of the
// pieces whose chords collide, sharp (tripled) corners when the edges are shorter than
// min_edge, and a status instead of a curve whenever the curve cannot be made free.

#ifndef OMPL_IMPROVED_ASTAR_SMOOTH_
#define OMPL_IMPROVED_ASTAR_SMOOTH_

#include "deadline.h"
#include "grid_view.h"
#include "line_of_sight.h"

#include <cstdint>
#include <vector>

namespace oia
{
    enum class SmoothStatus : int
    {
        Ok = 0,               ///< points is a collision-free sampled B-spline
        PolygonCollides = 1,  ///< the control polygon (input path) collides; bad_segments of them
        MaxRepairs = 2,       ///< still colliding after max_repairs rounds
        CannotRefine = 3,     ///< colliding where no control edge can be split nor corner sharpened
        TooManySamples = 4,   ///< the spacing is too small for the curve
        Stopped = 5           ///< the deadline passed before the curve was found free
    };

    /// Blocked cells of any box of cells in O(1): a summed-area table of the grid (read-only
    /// once built, 4 bytes a cell; shared by every thread).
    struct BlockedCount
    {
        std::vector<uint32_t> sum;  ///< (rows + 1) x (cols + 1): blocked cells with row < r and col < c
        int64_t cols = 0, rows = 0;

        explicit BlockedCount(const GridView &g);

        /// no table (a grid of 2^32 cells or more)
        bool empty() const { return sum.empty(); }

        /// blocked cells of columns c0 .. c1 and rows r0 .. r1 (inside the grid, c0 <= c1, r0 <= r1)
        uint32_t count(int64_t c0, int64_t r0, int64_t c1, int64_t r1) const
        {
            const int64_t W = cols + 1;
            // modulo 2^32 (unsigned): exact, the grid has fewer cells (else the table is empty)
            return sum[static_cast<size_t>((r1 + 1) * W + c1 + 1)] - sum[static_cast<size_t>(r0 * W + c1 + 1)] -
                   sum[static_cast<size_t>((r1 + 1) * W + c0)] + sum[static_cast<size_t>(r0 * W + c0)];
        }

        /// every cell of columns c0 .. c1 and rows r0 .. r1 (inside the grid, c0 <= c1, r0 <= r1) free
        bool box_free(int64_t c0, int64_t r0, int64_t c1, int64_t r1) const { return count(c0, r0, c1, r1) == 0u; }

        /// every cell of that box an obstacle
        bool box_blocked(int64_t c0, int64_t r0, int64_t c1, int64_t r1) const
        {
            return count(c0, r0, c1, r1) == static_cast<uint32_t>((c1 - c0 + 1) * (r1 - r0 + 1));
        }
    };

    struct SmoothOutput
    {
        SmoothStatus status = SmoothStatus::Ok;
        std::vector<double> points;   ///< (n, 2) world units (Ok only), ends bit-exact
        std::vector<double> control;  ///< (N, 2) the final expanded control sequence (Ok only)
        int64_t repairs = 0, sharp = 0, inserted = 0, bad_segments = 0;
        int64_t checks = 0;  ///< chords tested
    };

    /// p (n >= 2, (n, 2) world units, consecutive duplicates allowed, start != goal);
    /// cell units are (p - origin) / resolution; spacing and min_edge in world units.
    /// bc (optional, the grid's BlockedCount): a piece whose Bezier hull box is free needs no
    /// chord checks; without it only small boxes (or boxes inside a free radius) are tested.
    SmoothOutput smooth_bspline(const GridView &g, const FreeRadius *fr, const double *p, int64_t n, double ox,
                                double oy, double resolution, double spacing, double min_edge, int64_t max_repairs,
                                double max_samples, Clock::time_point deadline = NO_DEADLINE,
                                const BlockedCount *bc = nullptr);
}  // namespace oia

#endif
