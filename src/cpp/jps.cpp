// jps.cpp

#include "jps.h"

#include "astar.h"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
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

    namespace
    {
        // a 64 x 64 bit matrix in place: bit j of a[i] to bit i of a[j] (Hacker's Delight 7-3)
        void transpose64(uint64_t a[64])
        {
            uint64_t m = 0x00000000FFFFFFFFULL;
            for (int j = 32; j != 0; j >>= 1, m ^= (m << j))
                for (int k = 0; k < 64; k = ((k | j) + 1) & ~j)
                {
                    const uint64_t t = ((a[k] >> j) ^ a[k | j]) & m;
                    a[k] ^= t << j;
                    a[k | j] ^= t;
                }
        }

        // bit k: o[k] != 0, for 64 bytes
        inline uint64_t pack64(const uint8_t *o)
        {
#if defined(__SSE2__)
            const __m128i zero = _mm_setzero_si128();
            uint64_t free = 0;
            for (int q = 0; q < 4; ++q)
            {
                const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i *>(o + 16 * q));
                free |= static_cast<uint64_t>(static_cast<uint16_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero))))
                        << (16 * q);
            }
            return ~free;
#else
            uint64_t word = 0;
            for (int k = 0; k < 64; ++k)
                word |= static_cast<uint64_t>(o[k] != 0) << k;
            return word;
#endif
        }
    }  // namespace

    JumpBits::JumpBits(const PaddedGrid &g)
    {
        const int64_t w = g.stride, h = g.rows + 2;
        row_words = (w + 63) / 64 + 2;
        col_words = (h + 63) / 64 + 2;
        rows.assign(static_cast<size_t>(h * row_words), ~uint64_t(0));
        cols.assign(static_cast<size_t>(w * col_words), ~uint64_t(0));
        const uint8_t *o = g.occ.data();
        // the rows, 64 cells per word; cells past a row's end stay blocked
        for (int64_t y = 0; y < h; ++y)
        {
            uint64_t *r = rows.data() + y * row_words + 1;
            int64_t x0 = 0;
            for (; x0 + 64 <= w; x0 += 64)
                r[x0 >> 6] = pack64(o + y * w + x0);
            if (x0 < w)
            {
                uint64_t word = ~uint64_t(0) << (w - x0);
                for (int64_t k = 0; x0 + k < w; ++k)
                    word |= static_cast<uint64_t>(o[y * w + x0 + k] != 0) << k;
                r[x0 >> 6] = word;
            }
        }
        // the columns: the rows' 64 x 64 blocks transposed (rows past the end are all blocked)
        uint64_t block[64];
        for (int64_t y0 = 0; y0 < h; y0 += 64)
            for (int64_t x0 = 0; x0 < w; x0 += 64)
            {
                for (int64_t k = 0; k < 64; ++k)
                    block[k] = y0 + k < h ? rows[static_cast<size_t>((y0 + k) * row_words + 1 + (x0 >> 6))] : ~uint64_t(0);
                transpose64(block);
                for (int64_t j = 0; j < 64 && x0 + j < w; ++j)
                    cols[static_cast<size_t>((x0 + j) * col_words + 1 + (y0 >> 6))] = block[j];
            }
    }

    int64_t block_scan(const uint64_t *line, const uint64_t *a, const uint64_t *b, int64_t p0, int dir, int64_t goal)
    {
        // a forced neighbour at p: a free side cell at p whose side cell one step back is blocked
        if (dir > 0)
        {
            const int64_t p = p0 + 1;
            int64_t w = p >> 6;
            uint64_t mask = ~uint64_t(0) << (p & 63);
            while (true)
            {
                const uint64_t sa = a[w], sb = b[w];
                const uint64_t forced = (~sa & ((sa << 1) | (a[w - 1] >> 63))) | (~sb & ((sb << 1) | (b[w - 1] >> 63)));
                const uint64_t stop = (line[w] | forced) & mask;
                if (stop)
                {
                    const int64_t q = (w << 6) + __builtin_ctzll(stop);
                    if (goal > p0 && goal <= q)
                        return goal;
                    return ((line[w] >> (q & 63)) & 1) ? -1 : q;
                }
                mask = ~uint64_t(0);
                ++w;
            }
        }
        const int64_t p = p0 - 1;
        int64_t w = p >> 6;
        uint64_t mask = ~uint64_t(0) >> (63 - (p & 63));
        while (true)
        {
            const uint64_t sa = a[w], sb = b[w];
            const uint64_t forced = (~sa & ((sa >> 1) | (a[w + 1] << 63))) | (~sb & ((sb >> 1) | (b[w + 1] << 63)));
            const uint64_t stop = (line[w] | forced) & mask;
            if (stop)
            {
                const int64_t q = (w << 6) + 63 - __builtin_clzll(stop);
                if (goal >= 0 && goal < p0 && goal >= q)
                    return goal;
                return ((line[w] >> (q & 63)) & 1) ? -1 : q;
            }
            mask = ~uint64_t(0);
            --w;
        }
    }

    int64_t block_jump_diagonal(const PaddedGrid &g, const JumpBits &b, int64_t gx, int64_t gy, int64_t x, int64_t y,
                                int dc, int dr)
    {
        const uint8_t *o = g.occ.data();
        const int64_t stride = g.stride, sy = dr * stride;
        int64_t i = y * stride + x;
        for (int64_t k = 1;; ++k)
        {
            if (o[i + dc] || o[i + sy])
                return -1;
            i += dc + sy;
            x += dc;
            y += dr;
            if (o[i])
                return -1;
            if (x == gx && y == gy)
                return k;
            if (block_scan(b.row(y), b.row(y - 1), b.row(y + 1), x, dc, y == gy ? gx : -1) >= 0 ||
                block_scan(b.col(x), b.col(x - 1), b.col(x + 1), y, dr, x == gx ? gy : -1) >= 0)
                return k;
        }
    }

    // -- the JPS half of AStarSearch ------------------------------------------------------

    inline void AStarSearch::relax_jps(int64_t u, double gu, int64_t vc, int64_t vr, double cost)
    {
        const int64_t v = vr * grid_.cols + vc;
        if (is_closed(v))
            return;
        const double gv = gu + cost;
        if (is_seen(v) && gv >= g_[v])
            return;
        set_seen(v);
        g_[v] = gv;
        jparent_[v] = static_cast<int32_t>(u);
        push({gv + heuristic_value(q_.heuristic, vc, vr, q_.gc, q_.gr), gv, static_cast<int32_t>(v)});
    }

    // The successors in jps_directions' order, the pruning rules inline (no direction list).
    __attribute__((flatten)) void AStarSearch::expand_jps(int64_t u)  // the scans inlined
    {
        const int64_t cols = grid_.cols, stride = grid_.stride;
        const uint8_t *o = grid_.occ.data();
        const int64_t ur = div_cols_(u), uc = u - ur * cols;
        const int64_t px = uc + 1, py = ur + 1, gx = q_.gc + 1, gy = q_.gr + 1;  // padded
        const int64_t pu = py * stride + px;
        const double gu = g_[u];
        const auto horizontal = [&](int dc) {
            const int64_t x = block_scan(bits_.row(py), bits_.row(py - 1), bits_.row(py + 1), px, dc, py == gy ? gx : -1);
            if (x >= 0)
                relax_jps(u, gu, x - 1, ur, static_cast<double>(std::llabs(x - px)));
        };
        const auto vertical = [&](int dr) {
            const int64_t y = block_scan(bits_.col(px), bits_.col(px - 1), bits_.col(px + 1), py, dr, px == gx ? gy : -1);
            if (y >= 0)
                relax_jps(u, gu, uc, y - 1, static_cast<double>(std::llabs(y - py)));
        };
        const auto diagonal = [&](int dc, int dr) {
            const int64_t n = block_jump_diagonal(grid_, bits_, gx, gy, px, py, dc, dr);
            if (n >= 0)
                relax_jps(u, gu, uc + n * dc, ur + n * dr, SQRT2 * static_cast<double>(n));
        };
        const int32_t par = jparent_[u];
        if (par < 0)
        {
            for (int d = 0; d < 4; ++d)
                DX[d] != 0 ? horizontal(DX[d]) : vertical(DY[d]);
            for (int d = 4; d < 8; ++d)
                diagonal(DX[d], DY[d]);
            return;
        }
        const int64_t pr = div_cols_(par), pc = par - pr * cols;
        const int dc = (uc > pc) - (uc < pc), dr = (ur > pr) - (ur < pr);
        if (dc != 0 && dr != 0)
        {
            horizontal(dc);
            vertical(dr);
            diagonal(dc, dr);
        }
        else if (dc != 0)
        {
            horizontal(dc);
            for (int s = -1; s <= 1; s += 2)
                if (!o[pu + s * stride] && o[pu + s * stride - dc])  // a forced neighbour
                {
                    vertical(s);
                    diagonal(dc, s);
                }
        }
        else
        {
            vertical(dr);
            for (int s = -1; s <= 1; s += 2)
                if (!o[pu + s] && o[pu + s - dr * stride])
                {
                    horizontal(s);
                    diagonal(s, dr);
                }
        }
    }

    // the byte scanner: the reference the block scanner is tested against
    void AStarSearch::expand_jps_reference(int64_t u)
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
            const double steps = static_cast<double>(std::max(std::llabs(vc - uc), std::llabs(vr - ur)));
            relax_jps(u, gu, vc, vr, diag ? SQRT2 * steps : steps);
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
            int64_t r = div_cols_(chain[i - 1]), c = chain[i - 1] - r * cols;
            const int64_t tr = div_cols_(chain[i]), tc = chain[i] - tr * cols;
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
