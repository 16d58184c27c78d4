// prune.h
// -------
// The paper's one-way and two-way pruning over exact line of sight (line_of_sight.h),
// with an exact early rejection for paths that come from an optimal grid search.
//
// Early rejection. Let phi(X) be the optimal grid distance from the search's start
// cell to cell X. Every move model of the search has the 4-neighbour moves at cost 1,
// so |phi(X) - phi(Y)| <= (number of 4-moves between X and Y). If the closed segment
// u -> v is free, its cells form a 4-connected chain of free cells with at most
// 1.5 M(u, v) + 8 moves (M: Manhattan distance; the factor 1.5 covers segments lying
// on a grid line, the constant the cell ends and junctions), so
//     |phi(X_u) - phi(X_v)| <= 1.5 M(u, v) + 8
// for any free cells X_u, X_v whose closures contain u and v. Given per-point bounds
// phi(X_t) in [lo_t, hi_t], a candidate with lo_d - hi_s > 1.5 M(s, d) + 8 is blocked
// without walking it. On an optimal path phi is the path length up to +-4; a point on
// a free segment inherits the bounds of the segment's ends widened by the same rule.
// Rejections only skip candidates whose segment is certainly blocked, so the kept
// points are exactly those of the plain loop.
//
// Blocking runs. Each walk that finds a candidate blocked yields an obstacle cell; the
// horizontal and vertical runs of obstacle cells through it are kept (4, most recently
// useful first, across anchors and, in prune_two_way, from the forward pass into the
// backward one). A segment that meets a run's box shrunk by 1e-6 is blocked (that open
// box lies in the blocked set), so later candidates are rejected without a walk.
//
// Probes. Before a walk, a segment of 4 or more cells (Manhattan) is probed at t = 1/2,
// 1/4, 3/4, ... (up to 15 points, >= 1 cell apart, 12 on segments of 48 or more): a probe
// 1e-6 inside an obstacle cell proves it blocked, and that cell's runs are kept as above.
//
// Buffers. The per-call arrays (bisections, bounds, intervals, blocks, end-point states)
// are per-thread buffers reused from call to call (no allocation once grown); the end
// points of candidates are tested for being blocked when a candidate first needs them.
//
// Blocks. The candidates are also grouped in aligned blocks of 16, 32, 64, ... points (a binary
// hierarchy up to one block for all). Each block keeps, per sign pair (sx, sy), the minimum of
// lo_x - 1.5 (sx x + sy y) and of ilo_x - e_x - (sx x + sy y) over its points: as M(s, x) is the
// largest of sx (x - x_s) + sy (y - y_s) over the four pairs, the smallest of the four minima
// plus 1.5 (sx x_s + sy y_s) (resp. sx x_s + sy y_s) is exactly the minimum over the block of
// lo_x - 1.5 M(s, x) (resp. ilo_x - e_x - M(s, x)), up to rounding far inside the tolerances.
// So a block is skipped at once when that minimum proves every point rejected by the bound
// rule, or by the interval rule (no point of the block on a grid line of s, a box test), or
// (blocks of at most 32 points) when the corners of its bounding box are all behind one run
// (the points whose segment from s meets a convex set form a convex set). The largest block
// ending at d is tried first (block_rules: the two bound rules, for tests). A pass of fewer than 129 points
// builds no quadrant forms (there they cost more than the skips they give): its blocks get the run test only;
// such a pass without any bounds (plain) has no blocks at all, and its tight loops behind a run go on to the anchor.
//
// Short paths. prune_two_way sets up the bounds of an optimal path only when its forward pass has 129 points or
// more (BOUNDS_MIN): on shorter ones the plain loop with the run cache, probes and walks is faster than setting them
// up (measured on random-32/64, arena, Paris_1_256, 64room_005), and the kept points are the same.
// After a candidate falls to the interval test or to a run, the next candidates of its
// smallest block are tried with that test alone in a tight loop (the same test, with a
// tolerance at least as wide). The bound, interval and run tests prove a segment blocked
// whatever its end points; the ends are tested (once per point) just before a walk.
//
// Backward pass. Its input is the bisected forward result: the forward vertices are points
// of the optimal path and keep their potential intervals; a bisection point q on a forward
// segment a -> b (walked free by the forward pass) lies on the free segment a -> q, so unless
// a -> b lies on one grid line the interval lemma (prune_one_way) bounds phi(X_q) by
// [ilo_a - m_aq, ihi_a + m_aq], m_aq = M(a, q) + e_a + e_q + 1, and the same from b; the
// intersection is q's interval (unknown when empty through rounding).
//
// Re-used walks. The forward pass walked each kept vertex v -> v + 1 free; in the backward pass the
// candidate from vertex v + 1 to vertex v is that segment reversed. When it is a lattice segment
// (line_of_sight.h: ends on the 1/16 lattice, so its walk decides every test as exact arithmetic does,
// the same in both directions) it is taken free without a walk, before the other tests (which only ever
// prove a segment blocked), and still counted as the check it replaces: the kept points, the checks and
// the blocking runs are those of the plain walk.

#ifndef OMPL_IMPROVED_ASTAR_PRUNE_
#define OMPL_IMPROVED_ASTAR_PRUNE_

#include "deadline.h"
#include "grid_view.h"
#include "line_of_sight.h"

#include <cstdint>
#include <vector>

namespace oia
{
    struct PruneResult
    {
        std::vector<int64_t> kept;  ///< increasing indices, starting with 0
        int64_t checks = 0;         ///< segments walked
        bool complete = true;       ///< false: kept.back() has no free successor (the input collides there)
        bool stopped = false;       ///< the deadline passed: kept ends with the current anchor (a valid prefix)
    };

    /// Points (n, 2) in cell units, row-major. Keep point 0; from the current point s,
    /// test s->d for d = n-1, n-2, ... and keep the first free d. Stops at the first s
    /// with no free successor (complete = false; then kept ends with s).
    /// lo, hi (n each, or null): bounds of a potential along the path for the early
    /// rejection above (the potential must grow along the path).
    /// fr (optional): the grid's free radii, to walk long segments faster (same result).
    /// phi (optional, NaN = unknown): the exact potential (up to one common offset) of
    /// points that are cell centres of an optimal search path; a free segment between two
    /// such centres gives a chain of exactly M(s, d) 4-moves, so |phi_d - phi_s| > M(s, d)
    /// proves it blocked.
    /// dl (optional): polled once per candidate; when it expires the call returns with
    /// stopped = true and kept = the points kept so far (ending with the current anchor).
    /// ilo, ihi (optional, NaN = unknown): phi(X) in [ilo_t, ihi_t] (same offset as phi) for
    /// every free cell X whose closure holds point t. A free segment s -> d that does not lie
    /// on a grid line crosses a 4-connected chain of free cells with |dc| + |dr| moves between
    /// such cells, at most M(s, d) + e_s + e_d (e_t = |frac(x_t) - 1/2| + |frac(y_t) - 1/2|),
    /// each move changing phi by at most 1; one move of slack covers the 1e-9 snapping.
    PruneResult prune_one_way(const GridView &g, const double *pts, int64_t n, const double *lo = nullptr,
                              const double *hi = nullptr, const FreeRadius *fr = nullptr,
                              const double *phi = nullptr, DeadlinePoll *dl = nullptr,
                              const double *ilo = nullptr, const double *ihi = nullptr);

    struct TwoWayResult
    {
        std::vector<double> points;  ///< (m, 2) world units, start first
        int64_t checks = 0;
        bool complete = true;  ///< false: a pass got stuck; points is empty
        /// the deadline passed: points is the progress so far (the current pass's kept points, then
        /// the rest of that pass's input from its anchor on): as free as the input, never longer
        bool stopped = false;
        /// with check_input: false when a segment of the input collides (then complete is false, points empty)
        bool input_free = true;
    };

    /// The paper's two-way round on a world path (n, 2): bisect (k) -> prune forward ->
    /// bisect (k) -> prune backward, with the same arithmetic as the NumPy layer (cell
    /// units are (p - origin) / resolution). optimal: the path is an optimal grid
    /// search path (start point, cell centres, goal point), which enables the rejection.
    /// check_input: first test every segment of the input (segment_free on the same cell units);
    /// if one collides, return at once with input_free = complete = false.
    TwoWayResult prune_two_way(const GridView &g, const double *world, int64_t n, double ox, double oy,
                               double resolution, int k, bool optimal, const FreeRadius *fr = nullptr,
                               Clock::time_point deadline = NO_DEADLINE, bool check_input = false);

    struct BlockRules
    {
        bool coarse = false, interval = false;
    };

    /// For tests: the two bound rules of prune_one_way's blocks, with the points (n, 2) and their lo, ilo, ihi
    /// (n each; NaN = no interval) as one block, for an anchor (sx, sy) with hi_s, ihi_s and e_s (centre offset).
    /// coarse: the block's quadrant forms prove lo_x - hi_s - 1.5 M(s, x) > margin for every point x;
    /// interval: they prove ilo_x - ihi_s - (M(s, x) + e_s + e_x + 1) > 1e-7 (1 + max |ihi_x| + |ihi_s|) for every x
    /// (the interval rule's grid-line exception is the caller's). The pruning uses the same functions.
    BlockRules block_rules(const double *pts, const double *lo, const double *ilo, const double *ihi, int64_t n,
                           double sx, double sy, double hi_s, double margin, double ihi_s, double eoff_s);

    /// bisect(points, k) of the NumPy layer: (n - 1) k + 1 points.
    std::vector<double> bisect(const double *pts, int64_t n, int k);
}  // namespace oia

#endif
