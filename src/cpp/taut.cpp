// taut.cpp
// --------
// A free polyline pulled taut (see taut.h): corridor of cells -> deque funnel ->
// reroutes around bends that wrap a free cell -> exact check.

#include "taut.h"

#include "line_of_sight.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <unordered_map>

namespace oia
{
    namespace
    {
        struct Cell
        {
            int32_t c, r;
            bool operator==(const Cell &o) const { return c == o.c && r == o.r; }
            bool operator!=(const Cell &o) const { return !(*this == o); }
        };

        struct Pt
        {
            double x, y;
            bool operator==(const Pt &o) const { return x == o.x && y == o.y; }
        };

        inline double cross(const Pt &o, const Pt &a, const Pt &b)
        {
            return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
        }

        inline double snap(double v)
        {
            const double r = std::round(v);
            return std::abs(v - r) <= SNAP_EPS ? r : v;
        }

        inline bool integral(double v) { return v == std::floor(v); }

        inline int64_t key(const Cell &a) { return (static_cast<int64_t>(a.r) << 32) ^ static_cast<uint32_t>(a.c); }

        inline bool free_cell(const GridView &g, const Cell &a) { return g.free(a.c, a.r); }

        // -- 1. the corridor ----------------------------------------------------------------

        class CorridorBuilder
        {
          public:
            explicit CorridorBuilder(const GridView &g) : g_(g) {}

            std::vector<Cell> chain;

            // Append the cells of the segment (x0, y0)-(x1, y1); false if it meets a blocked cell.
            bool segment(double x0, double y0, double x1, double y1)
            {
                x0 = snap(x0), y0 = snap(y0), x1 = snap(x1), y1 = snap(y1);
                const double dx = x1 - x0, dy = y1 - y0;
                if (dx == 0.0 && dy == 0.0)
                {
                    if (!chain.empty())
                        return true;
                    Cell c;
                    if (!locate(x0, y0, 1.0, 1.0, c) && !locate(x0, y0, -1.0, -1.0, c) &&
                        !locate(x0, y0, 1.0, -1.0, c) && !locate(x0, y0, -1.0, 1.0, c))
                        return false;
                    chain.push_back(c);
                    return true;
                }
                Cell cur;
                if (!locate(x0, y0, dx, dy, cur))
                    return false;
                if (chain.empty())
                    chain.push_back(cur);
                else if (!connect(chain.back(), cur))
                    return false;
                const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
                const int sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
                const bool on_x = dx == 0.0 && integral(x0);  // runs along the grid line x = x0
                const bool on_y = dy == 0.0 && integral(y0);
                const double inf = std::numeric_limits<double>::infinity();
                const int64_t guard = static_cast<int64_t>(std::abs(dx) + std::abs(dy)) + 8;
                for (int64_t step = 0; step < guard; ++step)
                {
                    const double tx = sx > 0 ? (cur.c + 1 - x0) / dx : (sx < 0 ? (cur.c - x0) / dx : inf);
                    const double ty = sy > 0 ? (cur.r + 1 - y0) / dy : (sy < 0 ? (cur.r - y0) / dy : inf);
                    if (std::min(tx, ty) >= 1.0)
                        return true;
                    bool corner = false;
                    if (sx != 0 && sy != 0)
                    {
                        if (tx <= ty)
                        {
                            const double y = y0 + tx * dy, line = sy > 0 ? cur.r + 1 : cur.r;
                            corner = std::abs(y - line) <= SNAP_EPS;
                        }
                        else
                        {
                            const double x = x0 + ty * dx, line = sx > 0 ? cur.c + 1 : cur.c;
                            corner = std::abs(x - line) <= SNAP_EPS;
                        }
                    }
                    Cell next;
                    if (corner)
                    {
                        next = {cur.c + sx, cur.r + sy};
                        if (!free_cell(g_, next) || !connect(cur, next))
                            return false;
                    }
                    else if (tx < ty)
                    {
                        next = {cur.c + sx, cur.r};
                        if (!free_cell(g_, next))
                        {
                            // along the line y = y0: change to the free row beside it
                            if (!on_y)
                                return false;
                            const int32_t line = static_cast<int32_t>(y0);
                            const int32_t other = cur.r == line ? line - 1 : line;
                            const Cell side{cur.c, other};
                            next = {cur.c + sx, other};
                            if (!free_cell(g_, side) || !free_cell(g_, next))
                                return false;
                            push(side);
                        }
                        push(next);
                    }
                    else
                    {
                        next = {cur.c, cur.r + sy};
                        if (!free_cell(g_, next))
                        {
                            if (!on_x)
                                return false;
                            const int32_t line = static_cast<int32_t>(x0);
                            const int32_t other = cur.c == line ? line - 1 : line;
                            const Cell side{other, cur.r};
                            next = {other, cur.r + sy};
                            if (!free_cell(g_, side) || !free_cell(g_, next))
                                return false;
                            push(side);
                        }
                        push(next);
                    }
                    cur = next;
                }
                return false;  // pragma: no cover - the guard is never reached
            }

          private:
            const GridView &g_;

            void push(const Cell &a)
            {
                if (chain.empty() || chain.back() != a)
                    chain.push_back(a);
            }

            // A free cell containing (x, y) that the direction (dx, dy) leaves into, preferring
            // the last chain cell or one beside it (a point on a grid line has two candidates).
            bool locate(double x, double y, double dx, double dy, Cell &out) const
            {
                int32_t cs[2], rs[2];
                int nc = 0, nr = 0;
                if (integral(x))
                {
                    const int32_t k = static_cast<int32_t>(x);
                    if (dx > 0)
                        cs[nc++] = k;
                    else if (dx < 0)
                        cs[nc++] = k - 1;
                    else
                        cs[nc++] = k - 1, cs[nc++] = k;
                }
                else
                    cs[nc++] = static_cast<int32_t>(std::floor(x));
                if (integral(y))
                {
                    const int32_t k = static_cast<int32_t>(y);
                    if (dy > 0)
                        rs[nr++] = k;
                    else if (dy < 0)
                        rs[nr++] = k - 1;
                    else
                        rs[nr++] = k - 1, rs[nr++] = k;
                }
                else
                    rs[nr++] = static_cast<int32_t>(std::floor(y));
                int best = -1;
                for (int i = 0; i < nc; ++i)
                    for (int j = 0; j < nr; ++j)
                    {
                        const Cell a{cs[i], rs[j]};
                        if (!free_cell(g_, a))
                            continue;
                        int score = 1;
                        if (!chain.empty())
                        {
                            const Cell &b = chain.back();
                            const int d = std::abs(a.c - b.c) + std::abs(a.r - b.r);
                            score = d == 0 ? 3 : (d == 1 ? 2 : 1);
                        }
                        if (score > best)
                            best = score, out = a;
                    }
                return best >= 0;
            }

            // Append `to` after `from` (two cells sharing a point) through free cells.
            bool connect(const Cell &from, const Cell &to)
            {
                const int dc = to.c - from.c, dr = to.r - from.r;
                if (dc == 0 && dr == 0)
                    return true;
                if (std::abs(dc) + std::abs(dr) == 1)
                {
                    push(to);
                    return true;
                }
                if (std::abs(dc) == 1 && std::abs(dr) == 1)
                {
                    const Cell a{from.c + dc, from.r}, b{from.c, from.r + dr};
                    if (free_cell(g_, a))
                        push(a);
                    else if (free_cell(g_, b))
                        push(b);
                    else
                        return false;  // a pinch point
                    push(to);
                    return true;
                }
                return false;
            }
        };

        // Cut every loop of the chain (a cell visited twice keeps its first visit).
        void cut_loops(std::vector<Cell> &chain)
        {
            std::unordered_map<int64_t, size_t> pos;
            pos.reserve(chain.size() * 2);
            std::vector<Cell> out;
            out.reserve(chain.size());
            for (const Cell &a : chain)
            {
                auto it = pos.find(key(a));
                if (it != pos.end())
                {
                    const size_t j = it->second;
                    while (out.size() > j + 1)
                    {
                        pos.erase(key(out.back()));
                        out.pop_back();
                    }
                    continue;
                }
                pos.emplace(key(a), out.size());
                out.push_back(a);
            }
            chain.swap(out);
        }

        // -- 2. the funnel ------------------------------------------------------------------

        // The portal from cell a to the next cell b (edge-adjacent), as seen moving a -> b.
        void portal(const Cell &a, const Cell &b, Pt &left, Pt &right)
        {
            const double c = a.c, r = a.r;
            if (b.c > a.c)
                left = {c + 1, r + 1}, right = {c + 1, r};
            else if (b.c < a.c)
                left = {c, r}, right = {c, r + 1};
            else if (b.r > a.r)
                left = {c, r + 1}, right = {c + 1, r + 1};
            else
                left = {c + 1, r}, right = {c, r};
        }

        struct Vertex
        {
            Pt p;
            int64_t portal;  // index of the portal the point is an endpoint of (-1: start, -2: goal)
        };

        // Shortest path from `s` to `t` through the portals of `chain` (Lee and Preparata's
        // deque funnel: every portal endpoint enters the deque once and leaves it once).
        std::vector<Vertex> funnel(const std::vector<Cell> &chain, const Pt &s, const Pt &t)
        {
            const int64_t m = static_cast<int64_t>(chain.size()) - 1;  // portals
            std::vector<Vertex> out{{s, -1}};
            if (m <= 0)
            {
                out.push_back({t, -2});
                return out;
            }
            const int64_t size = 2 * m + 8;
            std::vector<Pt> D(size);
            std::vector<int64_t> I(size);
            int64_t head = m + 3, tail = head, apex = head;
            D[apex] = s, I[apex] = -1;

            auto add_left = [&](const Pt &p, int64_t idx) {
                if (p == D[head])
                    return;
                while (head < apex && cross(D[head + 1], D[head], p) <= 0)  // keep strict left turns
                    ++head;
                if (head == apex)
                    while (tail > apex && cross(D[apex], D[apex + 1], p) < 0)
                    {  // p lies beyond the right chain: its first vertex becomes the apex
                        out.push_back({D[apex + 1], I[apex + 1]});
                        head = ++apex;
                    }
                --head;
                D[head] = p, I[head] = idx;
            };
            auto add_right = [&](const Pt &p, int64_t idx) {
                if (p == D[tail])
                    return;
                while (tail > apex && cross(D[tail - 1], D[tail], p) >= 0)  // keep strict right turns
                    --tail;
                if (tail == apex)
                    while (head < apex && cross(D[apex], D[apex - 1], p) > 0)
                    {
                        out.push_back({D[apex - 1], I[apex - 1]});
                        tail = --apex;
                    }
                ++tail;
                D[tail] = p, I[tail] = idx;
            };

            Pt pl{NAN, NAN}, pr{NAN, NAN};
            for (int64_t i = 0; i < m; ++i)
            {
                Pt l, r;
                portal(chain[i], chain[i + 1], l, r);
                if (!(l == pl))
                    add_left(l, i);
                if (!(r == pr))
                    add_right(r, i);
                pl = l, pr = r;
            }
            add_left(t, -2);
            for (int64_t k = apex - 1; k >= head; --k)
                out.push_back({D[k], I[k]});
            if (!(out.back().p == t))
                out.push_back({t, -2});
            return out;
        }

        // -- 3. reroutes --------------------------------------------------------------------

        inline bool has_corner(const Cell &a, const Pt &v)
        {
            return (v.x == a.c || v.x == a.c + 1) && (v.y == a.r || v.y == a.r + 1);
        }

        // Reroute the chain around bends at lattice points that wrap a free cell. Returns the
        // number of reroutes (0: every bend wraps an obstacle corner).
        int reroute(const GridView &g, std::vector<Cell> &chain, const std::vector<Vertex> &path)
        {
            struct Fix
            {
                int64_t j0, j1;
                Cell mid;
                bool has_mid;
            };
            std::vector<Fix> fixes;
            const int64_t m = static_cast<int64_t>(chain.size());
            int64_t last = -1;
            for (size_t k = 1; k + 1 < path.size(); ++k)
            {
                const int64_t i = path[k].portal;
                if (i < 0 || i + 1 >= m)
                    continue;
                const Pt &v = path[k].p;
                if (!has_corner(chain[i], v) || !has_corner(chain[i + 1], v))
                    continue;
                int64_t j0 = i, j1 = i + 1;
                while (j0 > 0 && has_corner(chain[j0 - 1], v))
                    --j0;
                while (j1 + 1 < m && has_corner(chain[j1 + 1], v))
                    ++j1;
                if (j0 <= last)
                    continue;  // overlaps the previous reroute: next round
                const int64_t run = j1 - j0 + 1;
                if (run == 4)
                {
                    fixes.push_back({j0, j1, {0, 0}, false});
                    last = j1;
                }
                else if (run == 3)
                {
                    const int32_t vx = static_cast<int32_t>(v.x), vy = static_cast<int32_t>(v.y);
                    const Cell around[4] = {{vx - 1, vy - 1}, {vx, vy - 1}, {vx, vy}, {vx - 1, vy}};
                    for (const Cell &a : around)
                    {
                        if (a == chain[j0] || a == chain[j0 + 1] || a == chain[j1])
                            continue;
                        if (free_cell(g, a))  // the bend wraps a free cell: not an obstacle corner
                        {
                            fixes.push_back({j0, j1, a, true});
                            last = j1;
                        }
                    }
                }
            }
            if (fixes.empty())
                return 0;
            std::vector<Cell> out;
            out.reserve(chain.size() + fixes.size());
            size_t f = 0;
            for (int64_t j = 0; j < m; ++j)
            {
                if (f < fixes.size() && j == fixes[f].j0)
                {
                    out.push_back(chain[j]);
                    if (fixes[f].has_mid)
                        out.push_back(fixes[f].mid);
                    out.push_back(chain[fixes[f].j1]);
                    j = fixes[f].j1;
                    ++f;
                    continue;
                }
                out.push_back(chain[j]);
            }
            chain.swap(out);
            cut_loops(chain);
            return static_cast<int>(fixes.size());
        }

        // Drop vertices where the path goes straight on.
        void drop_straight(std::vector<Vertex> &path)
        {
            std::vector<Vertex> out;
            out.reserve(path.size());
            for (const Vertex &v : path)
            {
                if (!out.empty() && out.back().p == v.p)
                    continue;
                while (out.size() >= 2)
                {
                    const Pt &a = out[out.size() - 2].p, &b = out.back().p;
                    const double cr = cross(a, b, v.p);
                    const double dot = (b.x - a.x) * (v.p.x - b.x) + (b.y - a.y) * (v.p.y - b.y);
                    if (cr == 0.0 && dot >= 0.0)
                        out.pop_back();
                    else
                        break;
                }
                out.push_back(v);
            }
            path.swap(out);
        }
    }  // namespace

    bool polyline_corridor(const GridView &g, const double *pts, int64_t n, std::vector<int32_t> &cells)
    {
        CorridorBuilder b(g);
        for (int64_t i = 0; i + 1 < n; ++i)
            if (!b.segment(pts[2 * i], pts[2 * i + 1], pts[2 * i + 2], pts[2 * i + 3]))
                return false;
        if (n == 1 && !b.segment(pts[0], pts[1], pts[0], pts[1]))
            return false;
        cut_loops(b.chain);
        cells.clear();
        for (const Cell &a : b.chain)
            cells.push_back(a.c), cells.push_back(a.r);
        return true;
    }

    TautStatus taut_polyline(const GridView &g, const double *pts, int64_t n, std::vector<double> &out,
                             TautStats &stats)
    {
        out.clear();
        stats = TautStats{};
        if (n < 2)
            return TautStatus::Degenerate;
        for (int64_t i = 0; i < 2 * n; ++i)
            if (!std::isfinite(pts[i]))
                return TautStatus::Degenerate;
        CorridorBuilder b(g);
        for (int64_t i = 0; i + 1 < n; ++i)
            if (!b.segment(pts[2 * i], pts[2 * i + 1], pts[2 * i + 2], pts[2 * i + 3]))
                return TautStatus::Blocked;
        if (b.chain.empty())  // every segment has zero length
            return TautStatus::Degenerate;
        std::vector<Cell> &chain = b.chain;
        cut_loops(chain);
        const Pt s{pts[0], pts[1]}, t{pts[2 * n - 2], pts[2 * n - 1]};
        std::vector<Vertex> path;
        constexpr int MAX_ROUNDS = 200;
        for (int round = 0; round < MAX_ROUNDS; ++round)
        {
            path = funnel(chain, s, t);
            ++stats.iterations;
            const int fixed = reroute(g, chain, path);
            if (fixed == 0)
                break;
            stats.reroutes += fixed;
        }
        drop_straight(path);
        stats.corridor_cells = static_cast<int64_t>(chain.size());
        for (size_t k = 0; k + 1 < path.size(); ++k)
            if (!segment_free(g, path[k].p.x, path[k].p.y, path[k + 1].p.x, path[k + 1].p.y))
                return TautStatus::Unchecked;
        out.reserve(2 * path.size());
        for (const Vertex &v : path)
            out.push_back(v.p.x), out.push_back(v.p.y);
        return TautStatus::Ok;
    }
}  // namespace oia
