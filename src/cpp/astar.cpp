// astar.cpp

#include "astar.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace oia
{
    AStarSearch::AStarSearch(const uint8_t *occ, int64_t rows, int64_t cols)
      : grid_(occ, cols, rows), div_cols_(cols)
    {
        const size_t n = static_cast<size_t>(rows * cols);
        g_.reset(new double[n]);
        parent_.reset(new int8_t[n]);
        seen_.resize(n);
        closed_.resize(n);
    }

    void AStarSearch::begin(int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity, Heuristic heuristic,
                            bool corner_cutting, double heuristic_weight, Algorithm algorithm)
    {
        const int64_t cols = grid_.cols;
        q_ = Query{sc, sr, gc, gr, sr * cols + sc, gr * cols + gc, connectivity == 4 ? 4 : 8, heuristic,
                   corner_cutting, heuristic_weight, algorithm == Algorithm::JPS};
        if (q_.jps && !jparent_)
            jparent_.reset(new int32_t[static_cast<size_t>(grid_.rows * grid_.cols)]);
        open_.clear();
        top_spent_ = false;
        closed_.clear();
        seen_.clear();
        expansions_ = 0;
        g_[q_.start] = 0.0;
        parent_[q_.start] = -1;
        if (q_.jps)
            jparent_[q_.start] = -1;
        set_seen(q_.start);
        push({q_.w * heuristic_value(q_.heuristic, sc, sr, gc, gr), 0.0, static_cast<int32_t>(q_.start)});
        state_ = SearchState::Running;
    }

    void AStarSearch::prepare_jps()
    {
        if (bits_.empty())
            bits_ = JumpBits(grid_);
    }

    SearchState AStarSearch::step(int64_t budget)
    {
        if (state_ != SearchState::Running)
            return state_;
        const bool reference = reference_scanner_;
        if (q_.jps && !reference)
            prepare_jps();
        const int64_t stop_at = budget > 0 ? expansions_ + budget : std::numeric_limits<int64_t>::max();
        while (state_ == SearchState::Running && expansions_ < stop_at)
        {
            if (open_.empty())
            {
                state_ = SearchState::NoPath;
                break;
            }
            const HeapItem top = open_.front();
            const int64_t u = top.idx;
            if (is_closed(u) || top.g > g_[u])
            {
                pop();
                continue;  // stale heap entry
            }
            set_closed(u);
            ++expansions_;
            if (u == q_.goal)
            {
                pop();
                state_ = SearchState::Found;
                break;
            }
            // the top stays in place while u expands: its first successor takes its slot
            // (one sift-down instead of a pop and a push)
            top_spent_ = true;
            if (q_.jps)
                reference ? expand_jps_reference(u) : expand_jps(u);
            else
                expand(u);
            if (top_spent_)
            {
                top_spent_ = false;
                pop();
            }
        }
        return state_;
    }

    double AStarSearch::path(std::vector<int32_t> &cells) const
    {
        cells.clear();
        if (state_ != SearchState::Found)
            return std::numeric_limits<double>::infinity();
        return q_.jps ? trace_jps(cells) : trace(cells);
    }

    // A 4-ary min-heap (heap4.h; push and sift_down in astar.h). HeapOrder is a strict total
    // order on the items (a cell is pushed again only with a smaller g), so the pop sequence
    // is the same as with any other correct heap.
    AStarSearch::HeapItem AStarSearch::pop() { return heap4_pop(open_, HeapOrder()); }

    void AStarSearch::expand(int64_t u)
    {
        const int64_t cols = grid_.cols;
        const int64_t uc = u % cols, ur = u / cols;
        const double gu = g_[u];
        for (int d = 0; d < q_.ndir; ++d)
        {
            const int64_t vc = uc + DX[d], vr = ur + DY[d];
            if (!grid_.free(vc, vr))
                continue;
            double step_cost = 1.0;
            if (d >= 4)
            {
                const bool side_a = grid_.free(uc + DX[d], ur), side_b = grid_.free(uc, ur + DY[d]);
                if (q_.corner_cutting ? !(side_a || side_b) : !(side_a && side_b))
                    continue;
                step_cost = SQRT2;
            }
            const int64_t v = vr * cols + vc;
            if (is_closed(v))
                continue;
            const double gv = gu + step_cost;
            if (is_seen(v) && gv >= g_[v])
                continue;
            set_seen(v);
            g_[v] = gv;
            parent_[v] = static_cast<int8_t>(d);
            push({gv + q_.w * heuristic_value(q_.heuristic, vc, vr, q_.gc, q_.gr), gv, static_cast<int32_t>(v)});
        }
    }

    // walk back from the goal, counting straight and diagonal moves for an exact cost
    double AStarSearch::trace(std::vector<int32_t> &cells) const
    {
        int64_t straight = 0, diagonal = 0;
        int64_t c = q_.gc, r = q_.gr;
        std::vector<int32_t> rev{static_cast<int32_t>(c), static_cast<int32_t>(r)};
        while (!(c == q_.sc && r == q_.sr))
        {
            const int d = parent_[r * grid_.cols + c];
            (d >= 4 ? diagonal : straight) += 1;
            c -= DX[d];
            r -= DY[d];
            rev.push_back(static_cast<int32_t>(c));
            rev.push_back(static_cast<int32_t>(r));
        }
        const size_t n = rev.size() / 2;
        cells.resize(rev.size());
        for (size_t i = 0; i < n; ++i)
        {
            cells[2 * i] = rev[2 * (n - 1 - i)];
            cells[2 * i + 1] = rev[2 * (n - 1 - i) + 1];
        }
        return static_cast<double>(straight) + SQRT2 * static_cast<double>(diagonal);
    }
}  // namespace oia
