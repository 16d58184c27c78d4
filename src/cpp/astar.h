// astar.h
// -------
// A reusable grid search workspace: A* (4/8-connected, optional corner cutting) and
// jump point search (jps.h) over one occupancy grid (copied). A query is begun,
// stepped for a budget of expansions (so callers can poll a termination condition
// between steps, as OMPL planners must), and its result read.

#ifndef OMPL_IMPROVED_ASTAR_ASTAR_
#define OMPL_IMPROVED_ASTAR_ASTAR_

#include "grid_view.h"
#include "heap4.h"
#include "jps.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace oia
{
    /// Admissible for 8-connected grids: Euclidean, Octile; for 4-connected: also Manhattan.
    enum class Heuristic : int
    {
        Euclidean = 0,
        Octile = 1,
        Manhattan = 2
    };

    enum class Algorithm : int
    {
        AStar = 0,  ///< plain A*
        JPS = 1     ///< jump point search (8-connected, no corner cutting)
    };

    enum class SearchState : int
    {
        Idle = 0,     ///< no query begun
        Running = 1,  ///< begun, not finished
        Found = 2,    ///< the goal was expanded
        NoPath = 3    ///< the open list ran empty
    };

    /// h(c, r) towards (gc, gr), in cells (inline: the search's inner loops call it).
    inline double heuristic_value(Heuristic h, int64_t c, int64_t r, int64_t gc, int64_t gr)
    {
        const double ax = std::fabs(static_cast<double>(c - gc));
        const double ay = std::fabs(static_cast<double>(r - gr));
        switch (h)
        {
            case Heuristic::Octile:
                return std::max(ax, ay) + (SQRT2 - 1.0) * std::min(ax, ay);
            case Heuristic::Manhattan:
                return ax + ay;
            default:
                return std::sqrt(ax * ax + ay * ay);
        }
    }


    class AStarSearch
    {
      public:
        /// occ: (rows, cols) uint8, copied. Precondition: fits_search_index(rows, cols).
        AStarSearch(const uint8_t *occ, int64_t rows, int64_t cols);

        /// Begin a query between cells. Precondition: both cells inside the grid;
        /// algorithm JPS implies 8-connectivity without corner cutting.
        void begin(int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity, Heuristic heuristic,
                   bool corner_cutting, double heuristic_weight, Algorithm algorithm);

        /// Expand up to `budget` nodes (budget <= 0: until done). Returns the state.
        SearchState step(int64_t budget);

        /// The cells [col0, row0, col1, row1, ...] from start to goal and their exact cost;
        /// empty and +inf unless state() == Found.
        double path(std::vector<int32_t> &cells) const;

        bool contains(int64_t c, int64_t r) const { return grid_.contains(c, r); }
        int64_t rows() const { return grid_.rows; }
        int64_t cols() const { return grid_.cols; }
        int64_t expansions() const { return expansions_; }
        SearchState state() const { return state_; }

        /// Build the block scanner's bits now (else the first JPS step does; idempotent).
        void prepare_jps();

        /// true: JPS scans cell by cell (the reference scanner; the same answers, slower).
        void set_reference_scanner(bool on) { reference_scanner_ = on; }

      private:
        struct Query
        {
            int64_t sc, sr, gc, gr, start, goal;
            int ndir;
            Heuristic heuristic;
            bool corner_cutting;
            double w;
            bool jps;
        };

        struct HeapItem
        {
            double f, g;
            int32_t idx;
        };

        // priority_queue order inverted so the smallest f pops first, ties broken towards
        // the larger g (deeper node), then the smaller cell index (deterministic).
        struct HeapOrder
        {
            bool operator()(const HeapItem &a, const HeapItem &b) const
            {
                if (a.f != b.f)
                    return a.f > b.f;
                if (a.g != b.g)
                    return a.g < b.g;
                return a.idx > b.idx;
            }
        };

        // n / cols for 0 <= n < 2^32 without a division (Lemire, Kaser & Kurz 2019: exact
        // for 32-bit n and divisor with a 64-bit reciprocal).
        struct DivBy
        {
            uint64_t m = 0;
            int64_t d = 1;

            DivBy() = default;
            explicit DivBy(int64_t divisor) : m(divisor > 1 ? ~uint64_t(0) / static_cast<uint64_t>(divisor) + 1 : 0), d(divisor) {}

            int64_t operator()(int64_t n) const
            {
                if (d == 1)
                    return n;
                return static_cast<int64_t>((static_cast<unsigned __int128>(m) * static_cast<uint64_t>(n)) >> 64);
            }
        };

        PaddedGrid grid_;
        JumpBits bits_;  // built on the first JPS query, then read-only
        DivBy div_cols_;
        bool reference_scanner_ = false;
        // Per-cell values, valid only where seen_ is set: left uninitialised, so that a new
        // workspace costs no pass over them (the pages a query never touches stay unmapped).
        std::unique_ptr<double[]> g_;
        std::unique_ptr<int8_t[]> parent_;    // A*: direction index (0..7) that reached the cell
        std::unique_ptr<int32_t[]> jparent_;  // JPS: index of the parent jump point (on the first JPS query)
        // A bit per cell that a query sets and the next query clears: only the words it
        // touched, so a small query on a big grid stays cheap, and the bits stay in cache.
        struct BitSet
        {
            std::vector<uint64_t> words;
            std::vector<uint32_t> touched;

            void resize(size_t n) { words.assign((n + 63) / 64, 0); }

            bool test(int64_t v) const { return (words[static_cast<size_t>(v) >> 6] >> (v & 63)) & 1u; }

            void set(int64_t v)
            {
                uint64_t &w = words[static_cast<size_t>(v) >> 6];
                if (w == 0)
                    touched.push_back(static_cast<uint32_t>(static_cast<size_t>(v) >> 6));
                w |= uint64_t(1) << (v & 63);
            }

            void clear()
            {
                for (uint32_t i : touched)
                    words[i] = 0;
                touched.clear();
            }
        };
        BitSet seen_;    // g_/parent_ are valid for this query
        BitSet closed_;  // expanded in this query

        bool is_seen(int64_t v) const { return seen_.test(v); }
        void set_seen(int64_t v) { seen_.set(v); }
        bool is_closed(int64_t v) const { return closed_.test(v); }
        void set_closed(int64_t v) { closed_.set(v); }
        std::vector<HeapItem> open_;    // 4-ary heap, HeapOrder: the top pops first
        Query q_{};
        SearchState state_ = SearchState::Idle;
        int64_t expansions_ = 0;

        bool top_spent_ = false;  // the top is being expanded: the next push overwrites it
        void push(const HeapItem &item);
        HeapItem pop();
        void sift_down(const HeapItem &item);
        void expand(int64_t u);      // A* (astar.cpp)
        void expand_jps(int64_t u);            // JPS, block scanner (jps.cpp)
        void expand_jps_reference(int64_t u);  // JPS, byte scanner (jps.cpp)
        void relax_jps(int64_t u, double gu, int64_t vc, int64_t vr, double cost);
        double trace(std::vector<int32_t> &cells) const;
        double trace_jps(std::vector<int32_t> &cells) const;
    };

    // the heap's push and sift-down (heap4.h), inline for the expansions (astar.cpp, jps.cpp)

    inline void AStarSearch::push(const HeapItem &item)
    {
        if (top_spent_)
        {
            top_spent_ = false;
            sift_down(item);
            return;
        }
        heap4_push(open_, item, HeapOrder());
    }

    // item replaces the top
    inline void AStarSearch::sift_down(const HeapItem &item) { heap4_replace_top(open_, item, HeapOrder()); }

}  // namespace oia

#endif
