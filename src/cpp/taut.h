// taut.h
// ------
// A free polyline pulled taut: the shortest path homotopic to it, bending only at
// obstacle corners (the path pulled tight like a string).
//
// Method (linear in the number of cells the polyline visits, plus the free runs it
// meets):
//  1. corridor: the 4-connected chain of free cells the polyline passes through
//     (a diagonal step through a lattice point goes via a free side cell; a piece
//     running along a grid line uses a free cell beside it), each cell replaced by
//     its *run*, the maximal horizontal stretch of free cells around it. A run
//     visited twice closes a loop, which is cut out (a straight piece inside the
//     run replaces it: never longer, still free);
//  2. funnel: the shortest path through the portals between consecutive runs (the
//     overlap of two runs on the grid line between their rows), by the deque
//     funnel of Lee and Preparata, O(runs).
// A run ends at an obstacle (or the map border), so every reflex vertex of this
// corridor is an obstacle corner: the funnel's path is the shortest path homotopic
// to the polyline in one pass. (Over single cells instead, free lattice points
// would be corridor vertices too, and the funnel would bend at them.)
//
// Blocked set: the one of line_of_sight.h (touching an obstacle edge or corner from
// outside is free, diagonal pinch points are blocked, outside the grid is obstacle).
// The result's segments are checked with segment_free before it is returned.
// Points are in cell units (x = col, y = row).

#ifndef OMPL_IMPROVED_ASTAR_TAUT_
#define OMPL_IMPROVED_ASTAR_TAUT_

#include "grid_view.h"
#include "line_of_sight.h"

#include <cstdint>
#include <vector>

namespace oia
{
    struct TautMap;

    /// Counters of one taut pull.
    struct TautStats
    {
        int64_t corridor_cells = 0;  ///< cells the polyline visits (4-connected chain)
        int64_t corridor_runs = 0;   ///< runs of the corridor (after cutting loops)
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

    /// Bounding boxes of the obstacle *islands*: 8-connected components of blocked cells
    /// that touch no grid border (diagonal neighbours connect: their shared corner is a
    /// blocked pinch point). Four int32 per island: col0, row0, col1, row1 (inclusive).
    /// Without islands every free region is simply connected, so all paths between two
    /// points are homotopic and a taut path is the exact shortest path.
    std::vector<int32_t> obstacle_islands(const GridView &g);

    /// Island labels of every cell (row-major, 0: not an island cell; k >= 1: island k,
    /// whose box is boxes[4 (k - 1) .. 4 k)) and the islands' boxes as obstacle_islands.
    void island_labels(const GridView &g, std::vector<int32_t> &labels, std::vector<int32_t> &boxes);

    /// Improve a taut path (k rows of x, y, cell units; in/out) by passing obstacle islands
    /// on their other side: for each island the path bends around (then for each pair of
    /// neighbouring ones, with their joint box), free detours along the other side of the
    /// box are pulled taut and the shortest kept if it is shorter; repeated (at most
    /// `max_passes` improvements). Returns the improvements made.
    /// hull_start, hull (optional, as TautMap's): the islands' convex hulls, to skip flips that
    /// cannot pay (see taut.cpp).
    /// map (optional): g's TautMap, whose runs the pulls then look up and whose presorted hulls the
    /// bound merges into (the same result, faster).
    int taut_flip_islands(const GridView &g, const int32_t *labels, const int32_t *boxes, int64_t islands,
                          std::vector<double> &path, int max_passes, const int32_t *hull_start = nullptr,
                          const int32_t *hull = nullptr, const struct TautMap *map = nullptr);

    /// Which candidate taut_prune kept.
    enum class TautSource
    {
        AStar = 0,   ///< the input (A*) path pulled taut
        Paper = 1,   ///< the paper's two-way-pruned path pulled taut
        Pruned = 2,  ///< the paper's pruned path itself (no pull succeeded)
        Runs = 3,    ///< the corridor of a search over the free runs (taut_stage) pulled taut
        Straight = 4,  ///< the straight segment start -> goal (free: the global optimum)
    };

    /// The outcome of taut_prune.
    struct TautChoice
    {
        std::vector<double> path;  ///< rows of x, y (cell units)
        TautSource source = TautSource::AStar;
        double astar = -1.0, paper = -1.0, pruned = -1.0;  ///< candidate lengths (-1: not computed)
        int flips = 0;             ///< island flips applied
        bool island_near = false;  ///< an island lies within the input's bounding box
    };

    /// True iff an island box (4 int32 each, as obstacle_islands) meets the box
    /// [x0, x1] x [y0, y1] (cell units). Without one, no shortcut of a path inside that box
    /// can pass an obstacle on another side (a loop of free segments cannot enclose an
    /// obstacle that reaches the border), so pruning never changes its homotopy class.
    bool island_within(const int32_t *boxes, int64_t islands, double x0, double y0, double x1, double y1);

    /// The taut pruning stage on an A* path (n rows of x, y, cell units): the path pulled
    /// taut and, if given, the paper's pruned path (m rows; prune.h's prune_two_way) pulled
    /// taut; the shortest of those and the pruned path itself, then, when an island lies
    /// within the path's bounding box, up to `max_flips` island flips. Blocked: nothing
    /// could be pulled and no paper path was given.
    TautStatus taut_prune(const GridView &g, const int32_t *labels, const int32_t *boxes, int64_t islands,
                          const double *pts, int64_t n, const double *paper, int64_t m, int max_flips,
                          TautChoice &out);

    /// Everything the taut stage reads from one grid, built once (read-only afterwards, so
    /// one instance serves any number of threads): a copy of the grid, its free radii (the
    /// paper pruning's fast line of sight), the islands and the run graph.
    struct TautMap
    {
        explicit TautMap(const uint8_t *occupied, int64_t cols, int64_t rows);
        std::vector<uint8_t> occ;
        GridView grid;
        FreeRadius radius;
        std::vector<int32_t> labels, boxes;    ///< islands (island_labels)
        /// The free runs (maximal horizontal stretches of free cells; three int32 each: row,
        /// first col, last col), the run of every cell (-1: blocked) and the run graph in CSR
        /// form (edges[adj_start[u] .. adj_start[u + 1]): the runs of the rows above and below
        /// sharing a portal of positive width with run u).
        std::vector<int32_t> runs, run_of, adj_start;
        /// An edge of the run graph: the run it leads to and its portal, the grid line y and the
        /// x range [lo, hi] (cells lo .. hi - 1); 16 bytes, so a search touches few cache lines.
        struct Edge
        {
            int32_t to, y, lo, hi;
        };
        std::vector<Edge> edges;
        /// Convex hull of every island (lattice points x, y, sorted by x then y; island k's
        /// are hull[2 hull_start[k - 1] .. 2 hull_start[k])).
        std::vector<int32_t> hull_start, hull;
        /// Cuts for homotopy words (ray_word in taut.cpp): island k's ray runs up from the centre
        /// of its first cell (row-major) at x = col + 1/2, or down from its last cell (ray_down:
        /// the island lies mostly in the lower half); the islands whose ray lies in column c are
        /// ray_id[ray_start[c] .. ray_start[c + 1]) (ascending), their rays start at y = ray_y.
        /// vrun_top: per cell, the top row of its vertical run of free cells (-1: blocked).
        std::vector<int32_t> ray_start, ray_id, vrun_top;
        std::vector<double> ray_y;
        std::vector<uint8_t> ray_down;
        /// Summed-area table of the cells inside some island box ((rows + 1) x (cols + 1): entry
        /// (r, c) counts those in rows < r, cols < c): island_near in O(1).
        std::vector<int32_t> box_cover;
        int64_t islands() const { return static_cast<int64_t>(boxes.size() / 4); }
        /// island_within(boxes, islands(), x0, y0, x1, y1), by the table: an island box meets the box
        /// [x0, x1] x [y0, y1] iff they share a cell (columns ceil(x0) - 1 .. floor(x1), rows the same).
        bool island_near(double x0, double y0, double x1, double y1) const;
    };

    /// The reduced homotopy word of a polyline (n points, cell units) on the map: the sequence of
    /// its crossings of the islands' rays cut into pieces by the obstacles, one signed letter per
    /// (island, piece), adjacent inverse letters cancelled. Two polylines with the same end points
    /// are homotopic iff their words are equal (the rays and obstacles cut the free space into
    /// simply connected parts). False if a crossing lies on no free piece (not a free polyline).
    bool ray_word(const TautMap &map, const double *pts, int64_t n, std::vector<int64_t> &word);

    /// The outcome of taut_stage.
    struct TautStageResult
    {
        std::vector<double> path;  ///< rows of x, y, world units; ends bit-equal to the input's
        double length = 0.0;       ///< of path (world units)
        TautSource source = TautSource::AStar;
        double astar = -1.0, paper = -1.0, pruned = -1.0;  ///< candidate lengths, world units (-1: none)
        double runs = -1.0;  ///< length of the shortest run-search candidate, world units (-1: none; only a winner is checked free)
        int flips = 0;
        int64_t checks = 0;  ///< segments walked by the paper pruning
    };

    /// The whole taut stage in one call on a world path (n rows, world units; cell units are
    /// (p - origin) / resolution). When an island lies within the path's box: the paper's
    /// two-way round (prune.h, bisection k) and a second corridor, from an A* search over
    /// the run graph whose nodes sit at the point of the entry portal nearest to the way to
    /// the goal (Euclidean lengths between those points, so it prefers other routes than
    /// the octile grid search). The shortest of the pulled candidates (and the paper path
    /// itself), then island flips on it, back to world units. When the straight segment from
    /// start to goal is free it is the answer (the global optimum; nothing else is run).
    /// optimal: as prune_two_way. Not Ok: the A* path collides
    /// (the caller falls back to the tolerant paper pruning).
    /// reference: compute everything the plain way (no run look-ups in the map, sorted hulls, every
    /// run candidate pulled): the same result, slower (for tests of the fast ways).
    TautStatus taut_stage(const TautMap &map, const double *world, int64_t n, double ox, double oy, double resolution,
                          int k, bool optimal, int max_flips, TautStageResult &out, bool reference = false);

    /// The 4-connected corridor (cells as col, row pairs) of the polyline; false if it
    /// meets a blocked cell. Exposed for tests.
    bool polyline_corridor(const GridView &g, const double *pts, int64_t n, std::vector<int32_t> &cells);
}  // namespace oia

#endif
