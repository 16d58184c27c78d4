// jps.cpp

#include "jps.h"

#include "astar.h"

#include <algorithm>
#include <cstdlib>

namespace oia
{
    namespace
    {
        // Scans on the padded grid by linear index (the border stops every scan): i is the
        // padded index of the scan's origin, step the index offset of one move.
        inline int64_t scan_straight(const uint8_t *o, int64_t stride, int64_t goal, int64_t i, int64_t step,
                                     bool horizontal)
        {
            const int64_t side = horizontal ? stride : 1;  // the two side cells: i - side, i + side
            while (true)
            {
                i += step;
                if (o[i])
                    return -1;
                if (i == goal)
                    return i;
                // a forced neighbour: a free side cell whose cell behind is blocked
                if ((!o[i - side] && o[i - side - step]) || (!o[i + side] && o[i + side - step]))
                    return i;
            }
        }

        inline int64_t scan_diagonal(const uint8_t *o, int64_t stride, int64_t goal, int64_t i, int dc, int dr)
        {
            const int64_t sx = dc, sy = dr * stride;
            while (true)
            {
                if (o[i + sx] || o[i + sy])
                    return -1;
                i += sx + sy;
                if (o[i])
                    return -1;
                if (i == goal)
                    return i;
                if (scan_straight(o, stride, goal, i, sx, true) >= 0 || scan_straight(o, stride, goal, i, sy, false) >= 0)
                    return i;
            }
        }

    }  // namespace

    int64_t jump_straight(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr)
    {
        return scan_straight(g.occ.data(), g.stride, goal, p, dc != 0 ? dc : dr * g.stride, dc != 0);
    }

    int64_t jump_diagonal(const PaddedGrid &g, int64_t goal, int64_t p, int dc, int dr)
    {
        return scan_diagonal(g.occ.data(), g.stride, goal, p, dc, dr);
    }

    int jps_directions(const PaddedGrid &g, int64_t uc, int64_t ur, int64_t pc, int64_t pr, bool has_parent,
                       int dirs[8][2])
    {
        int nd = 0;
        auto add = [&](int dc, int dr) {
            dirs[nd][0] = dc;
            dirs[nd][1] = dr;
            ++nd;
        };
        if (!has_parent)
        {
            for (int d = 0; d < 8; ++d)
                add(DX[d], DY[d]);
            return nd;
        }
        const int dc = (uc > pc) - (uc < pc), dr = (ur > pr) - (ur < pr);
        if (dc != 0 && dr != 0)
        {
            add(dc, 0);
            add(0, dr);
            add(dc, dr);
        }
        else if (dc != 0)
        {
            add(dc, 0);
            for (int s = -1; s <= 1; s += 2)
                if (g.free(uc, ur + s) && !g.free(uc - dc, ur + s))
                {
                    add(0, s);
                    add(dc, s);
                }
        }
        else
        {
            add(0, dr);
            for (int s = -1; s <= 1; s += 2)
                if (g.free(uc + s, ur) && !g.free(uc + s, ur - dr))
                {
                    add(s, 0);
                    add(s, dr);
                }
        }
        return nd;
    }

    // -- the JPS half of AStarSearch ------------------------------------------------------

    void AStarSearch::expand_jps(int64_t u)
    {
        const int64_t cols = grid_.cols, stride = grid_.stride;
        const int64_t uc = u % cols, ur = u / cols;
        const int32_t par = jparent_[u];
        const int64_t pc = par >= 0 ? par % cols : 0, pr = par >= 0 ? par / cols : 0;
        int dirs[8][2];
        const int nd = jps_directions(grid_, uc, ur, pc, pr, par >= 0, dirs);
        const int64_t pu = (ur + 1) * stride + uc + 1;
        const int64_t goal = (q_.gr + 1) * stride + q_.gc + 1;
        const double gu = g_[u];
        for (int k = 0; k < nd; ++k)
        {
            const int dc = dirs[k][0], dr = dirs[k][1];
            const bool diag = dc != 0 && dr != 0;
            const int64_t pv = diag ? jump_diagonal(grid_, goal, pu, dc, dr) : jump_straight(grid_, goal, pu, dc, dr);
            if (pv < 0)
                continue;
            const int64_t vr = pv / stride - 1, vc = pv % stride - 1;
            const int64_t v = vr * cols + vc;
            if (is_closed(v))
                continue;
            const double steps = static_cast<double>(std::max(std::llabs(vc - uc), std::llabs(vr - ur)));
            const double gv = gu + (diag ? SQRT2 * steps : steps);
            if (is_seen(v) && gv >= g_[v])
                continue;
            set_seen(v);
            g_[v] = gv;
            jparent_[v] = static_cast<int32_t>(u);
            push({gv + heuristic_value(q_.heuristic, vc, vr, q_.gc, q_.gr), gv, static_cast<int32_t>(v)});
        }
    }

    // expand the jump-point chain into cells, counting moves for an exact cost
    double AStarSearch::trace_jps(std::vector<int32_t> &cells) const
    {
        const int64_t cols = grid_.cols;
        std::vector<int64_t> chain;
        for (int64_t v = q_.goal; v >= 0; v = jparent_[v])
            chain.push_back(v);
        std::reverse(chain.begin(), chain.end());
        int64_t straight = 0, diagonal = 0;
        cells.assign({static_cast<int32_t>(q_.sc), static_cast<int32_t>(q_.sr)});
        for (size_t i = 1; i < chain.size(); ++i)
        {
            int64_t c = chain[i - 1] % cols, r = chain[i - 1] / cols;
            const int64_t tc = chain[i] % cols, tr = chain[i] / cols;
            const int dc = (tc > c) - (tc < c), dr = (tr > r) - (tr < r);
            while (c != tc || r != tr)
            {
                c += dc;
                r += dr;
                (dc != 0 && dr != 0 ? diagonal : straight) += 1;
                cells.push_back(static_cast<int32_t>(c));
                cells.push_back(static_cast<int32_t>(r));
            }
        }
        return static_cast<double>(straight) + SQRT2 * static_cast<double>(diagonal);
    }
}  // namespace oia
