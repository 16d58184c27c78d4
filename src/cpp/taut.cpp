// taut.cpp
// --------
// A free polyline pulled taut (see taut.h): cells it visits -> runs of free cells ->
// deque funnel over the portals between runs -> exact check.

#include "taut.h"

#include "line_of_sight.h"
#include "prune.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <functional>
#include <tuple>

namespace oia
{
    namespace
    {
        // taut_polyline; verify: re-check the result's segments (the flips' local trial
        // pulls skip it: only the path they keep is checked, by a verified pull)
        // map (optional): g's TautMap, whose runs the pull then looks up (the same result, faster)
        TautStatus pull_impl(const GridView &g, const double *pts, int64_t n, std::vector<double> &out,
                             TautStats &stats, bool verify, const TautMap *map = nullptr);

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

        // Euclidean length (no overflow care needed at grid scale: cheaper than std::hypot)
        inline double dist(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

        // std::floor and std::round, bit for bit (signed zeros included), inline: for the build's
        // baseline x86-64 both are calls into libm (no SSE4.1 roundsd), which cost the homotopy words
        // and the corridor walks more than their arithmetic
        constexpr double EXACT_INTEGERS = 4503599627370496.0;  // 2^52: beyond, every double is an integer
        inline double floor_of(double v)
        {
            if (!(std::abs(v) < EXACT_INTEGERS))  // (NaN, infinities, large values)
                return std::floor(v);
            double t = static_cast<double>(static_cast<int64_t>(v));  // v truncated
            if (t > v)
                t -= 1.0;
            return std::copysign(t, v);  // (the result has v's sign: -0.0 stays -0.0)
        }
        inline double round_of(double v)
        {
            if (!(std::abs(v) < EXACT_INTEGERS))
                return std::round(v);
            double t = static_cast<double>(static_cast<int64_t>(v));
            const double d = v - t;  // (exact: the fraction)
            if (d >= 0.5)
                t += 1.0;
            else if (d <= -0.5)
                t -= 1.0;
            return std::copysign(t, v);  // halves away from zero; -0.3 gives -0.0
        }

        inline double snap(double v)
        {
            const double r = round_of(v);
            return std::abs(v - r) <= SNAP_EPS ? r : v;
        }

        inline bool integral(double v) { return v == floor_of(v); }

        inline bool free_cell(const GridView &g, const Cell &a) { return g.free(a.c, a.r); }

        // -- 1. the corridor ----------------------------------------------------------------

        class CorridorBuilder
        {
          public:
            CorridorBuilder(const GridView &g, std::vector<Cell> &cells) : chain(cells), g_(g) { chain.clear(); }

            std::vector<Cell> &chain;

            // (x, y) is a cell's centre (x - 1/2 and y - 1/2 integral, not huge): its cell into c
            static bool centre(double x, double y, Cell &c)
            {
                const double fx = x - 0.5, fy = y - 0.5;
                if (!(std::abs(fx) < 1e9 && std::abs(fy) < 1e9 && fx == static_cast<double>(static_cast<int64_t>(fx)) &&
                      fy == static_cast<double>(static_cast<int64_t>(fy))))
                    return false;
                c = {static_cast<int32_t>(fx), static_cast<int32_t>(fy)};
                return true;
            }

            // Append the cells of the polyline (n points); false if it meets a blocked cell. As
            // segment() for each segment, with each point's centre() test made once.
            bool polyline(const double *pts, int64_t n)
            {
                Cell a{0, 0}, b{0, 0};
                bool ca = centre(pts[0], pts[1], a);
                for (int64_t i = 0; i + 1 < n; ++i, a = b, ca = cb)
                {
                    cb = centre(pts[2 * i + 2], pts[2 * i + 3], b);
                    const double *q = pts + 2 * i;
                    if (!(ca && cb ? step(a, b, q) : walk(q[0], q[1], q[2], q[3])))
                        return false;
                }
                return true;
            }

            // Append the cells of the segment (x0, y0)-(x1, y1); false if it meets a blocked cell.
            bool segment(double x0, double y0, double x1, double y1)
            {
                Cell a, b;
                const double q[4] = {x0, y0, x1, y1};
                if (centre(x0, y0, a) && centre(x1, y1, b))
                    return step(a, b, q);
                return walk(x0, y0, x1, y1);
            }

          private:
            bool cb = false;  // (polyline's)

            // segment() q (x0, y0, x1, y1) between the centres of cells a and b
            bool step(const Cell &a, const Cell &b, const double *q)
            {
                const int dc = b.c - a.c, dr = b.r - a.r;
                if (!(std::abs(dc) <= 1 && std::abs(dr) <= 1 && (dc != 0 || dr != 0)))
                    return walk(q[0], q[1], q[2], q[3]);
                // a search path's step between the centres of two neighbouring cells (most segments
                // of an A* path): the walk gives exactly these cells
                if (!free_cell(g_, a) || !free_cell(g_, b))
                    return false;
                if (chain.empty())
                    chain.push_back(a);
                else if (!connect(chain.back(), a))
                    return false;
                return connect(a, b);  // a diagonal step via a free side cell (none: a pinch)
            }

            // segment()'s general case: the cells the segment passes through, walked
            bool walk(double x0, double y0, double x1, double y1)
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
                    cs[nc++] = static_cast<int32_t>(floor_of(x));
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
                    rs[nr++] = static_cast<int32_t>(floor_of(y));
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

        // -- 2. the corridor's runs ----------------------------------------------------------

        // A maximal horizontal run of free cells: row r, columns a..b (inclusive).
        struct Run
        {
            int32_t r, a, b;
        };

        inline int64_t run_key(const Run &u) { return (static_cast<int64_t>(u.r) << 32) ^ static_cast<uint32_t>(u.a); }

        Run run_of(const GridView &g, const Cell &x)
        {
            const uint8_t *row = g.occ + static_cast<int64_t>(x.r) * g.cols;
            int32_t a = x.c, b = x.c;
            while (a > 0 && row[a - 1] == 0)
                --a;
            while (b + 1 < g.cols && row[b + 1] == 0)
                ++b;
            return {x.r, a, b};
        }

        // A small open-addressing map run key -> chain position (erasable with tombstones);
        // an unordered_map would allocate a node per run, which dominates on short paths.
        class RunIndex
        {
          public:
            // Empty, for up to n keys (reuses the storage of earlier calls).
            void reset(size_t n)
            {
                size_t cap = 16;
                while (cap < 2 * n + 2)
                    cap <<= 1;
                keys_.assign(cap, EMPTY), vals_.assign(cap, 0), mask_ = cap - 1;
            }
            int64_t find(int64_t key) const
            {
                for (size_t h = hash(key);; h = (h + 1) & mask_)
                {
                    if (keys_[h] == EMPTY)
                        return -1;
                    if (keys_[h] == key)
                        return vals_[h];
                }
            }
            void insert(int64_t key, int64_t val)
            {
                size_t h = hash(key);
                while (keys_[h] != EMPTY && keys_[h] != TOMB)
                    h = (h + 1) & mask_;
                keys_[h] = key, vals_[h] = val;
            }
            void erase(int64_t key)
            {
                for (size_t h = hash(key);; h = (h + 1) & mask_)
                {
                    if (keys_[h] == EMPTY)
                        return;
                    if (keys_[h] == key)
                    {
                        keys_[h] = TOMB;
                        return;
                    }
                }
            }

          private:
            static constexpr int64_t EMPTY = std::numeric_limits<int64_t>::min();
            static constexpr int64_t TOMB = std::numeric_limits<int64_t>::min() + 1;
            std::vector<int64_t> keys_, vals_;
            size_t mask_ = 0;
            size_t hash(int64_t key) const
            {
                return static_cast<size_t>(static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull >> 17) & mask_;
            }
        };

        // Chain positions by run id of a TautMap (stamped: no reset per pull): entry = (stamp << 32) | position.
        struct RunPositions
        {
            std::vector<uint64_t> at;
            std::vector<int32_t> ids;  // run id of each chain entry (runs_of_map's erasures)
            uint32_t now = 0;
            // Empty, for run ids below n.
            void reset(size_t n)
            {
                if (at.size() < n || ++now == 0)
                    at.assign(std::max(at.size(), n), 0), now = 1;
            }
            int64_t find(int32_t id) const
            {
                const uint64_t e = at[static_cast<size_t>(id)];
                return static_cast<uint32_t>(e >> 32) == now ? static_cast<int64_t>(e & 0xffffffffu) : -1;
            }
            void insert(int32_t id, int64_t pos) { at[static_cast<size_t>(id)] = (uint64_t(now) << 32) | uint64_t(pos); }
            void erase(int32_t id) { at[static_cast<size_t>(id)] = 0; }
        };

        // runs_of (below) with the map's runs: the run of a cell is looked up, and the positions are
        // indexed by run id (the same runs and the same loop cuts; no row scans, no hashing).
        void runs_of_map(const TautMap &map, const std::vector<Cell> &cells, RunPositions &pos, std::vector<Run> &out)
        {
            out.clear();
            pos.reset(map.runs.size() / 3);
            const int64_t cols = map.grid.cols;
            std::vector<int32_t> &ids = pos.ids;
            ids.clear();
            for (const Cell &x : cells)
            {
                if (!out.empty() && out.back().r == x.r && out.back().a <= x.c && x.c <= out.back().b)
                    continue;
                const int32_t id = map.run_of[static_cast<size_t>(x.r * cols + x.c)];
                const int64_t j = pos.find(id);
                if (j >= 0)
                {  // back in a run visited before: cut the loop (a straight piece inside the run)
                    while (static_cast<int64_t>(out.size()) > j + 1)
                    {
                        pos.erase(ids.back());
                        ids.pop_back(), out.pop_back();
                    }
                    continue;
                }
                pos.insert(id, static_cast<int64_t>(out.size()));
                const int32_t *r = &map.runs[3 * static_cast<size_t>(id)];
                out.push_back({r[0], r[1], r[2]});
                ids.push_back(id);
            }
        }

        // The cell chain as a chain of runs (a horizontal step stays in its run), loops cut.
        void runs_of(const GridView &g, const std::vector<Cell> &cells, RunIndex &pos, std::vector<Run> &out)
        {
            out.clear();
            pos.reset(cells.size());
            for (const Cell &x : cells)
            {
                if (!out.empty() && out.back().r == x.r && out.back().a <= x.c && x.c <= out.back().b)
                    continue;
                const Run u = run_of(g, x);
                const int64_t j = pos.find(run_key(u));
                if (j >= 0)
                {  // back in a run visited before: cut the loop (a straight piece inside the run)
                    while (static_cast<int64_t>(out.size()) > j + 1)
                    {
                        pos.erase(run_key(out.back()));
                        out.pop_back();
                    }
                    continue;
                }
                pos.insert(run_key(u), static_cast<int64_t>(out.size()));
                out.push_back(u);
            }
        }

        // -- 3. the funnel ------------------------------------------------------------------

        struct Portal
        {
            Pt left, right;  // as seen crossing it
        };

        // The portals between consecutive runs (rows differing by one): the overlap of the
        // two runs on the grid line between them. False if two runs only touch at a point.
        bool portals_of(const std::vector<Run> &runs, std::vector<Portal> &out)
        {
            out.clear();
            out.reserve(runs.size());
            for (size_t i = 0; i + 1 < runs.size(); ++i)
            {
                const Run &u = runs[i], &w = runs[i + 1];
                const double lo = std::max(u.a, w.a), hi = std::min(u.b, w.b) + 1.0;
                if (!(hi > lo) || std::abs(u.r - w.r) != 1)
                    return false;
                if (w.r > u.r)
                {
                    const double y = w.r;
                    out.push_back({{lo, y}, {hi, y}});
                }
                else
                {
                    const double y = u.r;
                    out.push_back({{hi, y}, {lo, y}});
                }
            }
            return true;
        }

        // Shortest path from `s` to `t` through `portals` (Lee and Preparata's deque funnel:
        // every portal endpoint enters the deque once and leaves it at most once).
        void funnel(const std::vector<Portal> &portals, const Pt &s, const Pt &t, std::vector<Pt> &D,
                    std::vector<Pt> &out)
        {
            const int64_t m = static_cast<int64_t>(portals.size());
            out.assign(1, s);
            if (m == 0)
            {
                out.push_back(t);
                return;
            }
            const int64_t size = 2 * m + 8;
            D.resize(static_cast<size_t>(size));
            int64_t head = m + 3, tail = head, apex = head;
            D[apex] = s;

            auto add_left = [&](const Pt &p) {
                if (p == D[head])
                    return;
                while (head < apex && cross(D[head + 1], D[head], p) <= 0)  // keep strict left turns
                    ++head;
                if (head == apex)
                    while (tail > apex && cross(D[apex], D[apex + 1], p) < 0)
                    {  // p lies beyond the right chain: its first vertex becomes the apex
                        out.push_back(D[apex + 1]);
                        head = ++apex;
                    }
                D[--head] = p;
            };
            auto add_right = [&](const Pt &p) {
                if (p == D[tail])
                    return;
                while (tail > apex && cross(D[tail - 1], D[tail], p) >= 0)  // keep strict right turns
                    --tail;
                if (tail == apex)
                    while (head < apex && cross(D[apex], D[apex - 1], p) > 0)
                    {
                        out.push_back(D[apex - 1]);
                        tail = --apex;
                    }
                D[++tail] = p;
            };

            for (const Portal &q : portals)
            {
                add_left(q.left);
                add_right(q.right);
            }
            add_left(t);
            for (int64_t k = apex - 1; k >= head; --k)
                out.push_back(D[k]);
            if (!(out.back() == t))
                out.push_back(t);
        }

        // True iff a -> v -> b turns by less than rounding can tell (|sin| <= 1e-12).
        inline bool straight(const Pt &a, const Pt &v, const Pt &b)
        {
            const double la = dist(v.x - a.x, v.y - a.y), lb = dist(b.x - v.x, b.y - v.y);
            const double dot = (v.x - a.x) * (b.x - v.x) + (v.y - a.y) * (b.y - v.y);
            return dot >= 0.0 && std::abs(cross(a, v, b)) <= 1e-12 * la * lb;
        }

        // Drop repeated points and vertices where the path goes straight on.
        // (into `out`)
        void drop_straight(const std::vector<Pt> &path, std::vector<Pt> &out)
        {
            out.clear();
            for (const Pt &v : path)
            {
                if (!out.empty() && out.back() == v)
                    continue;
                while (out.size() >= 2 && straight(out[out.size() - 2], out.back(), v))
                    out.pop_back();
                out.push_back(v);
            }
        }
    }  // namespace

    namespace
    {
        // Buffers of one thread's pulls.
        struct PullWork
        {
            std::vector<Cell> chain;
            RunIndex index;
            RunPositions positions;
            std::vector<Run> runs;
            std::vector<Portal> portals;
            std::vector<Pt> deque, tmp, path;
            std::vector<double> in, res;  // pull()'s flat copies
        };

        // The thread's pull buffers (one TLS look-up per call: in a shared library every access
        // to a thread_local goes through __tls_get_addr, which cost 5 % of the stage).
        // (not inlined: inlined, the compiler re-derived the address with a __tls_get_addr call at
        // every use, ~20 per pull)
        [[gnu::noinline]] PullWork &pull_work()
        {
            thread_local PullWork w;
            return w;
        }
    }  // namespace

    void island_labels(const GridView &g, std::vector<int32_t> &labels, std::vector<int32_t> &boxes)
    {
        const int64_t R = g.rows, C = g.cols;
        labels.assign(static_cast<size_t>(R * C), 0);
        boxes.clear();
        std::vector<uint8_t> seen(static_cast<size_t>(R * C), 0);
        std::vector<int64_t> stack, members;
        for (int64_t start = 0; start < R * C; ++start)
        {
            if (!g.occ[start] || seen[start])
                continue;
            seen[start] = 1;
            stack.assign(1, start);
            members.clear();
            int64_t c0 = C, r0 = R, c1 = -1, r1 = -1;
            bool border = false;
            while (!stack.empty())
            {
                const int64_t i = stack.back();
                stack.pop_back();
                members.push_back(i);
                const int64_t r = i / C, c = i % C;
                c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
                if (r == 0 || c == 0 || r == R - 1 || c == C - 1)
                    border = true;
                for (int k = 0; k < 8; ++k)
                {
                    const int64_t cc = c + DX[k], rr = r + DY[k];
                    if (!g.contains(cc, rr))
                        continue;
                    const int64_t j = rr * C + cc;
                    if (g.occ[j] && !seen[j])
                        seen[j] = 1, stack.push_back(j);
                }
            }
            if (border)
                continue;
            boxes.insert(boxes.end(), {static_cast<int32_t>(c0), static_cast<int32_t>(r0), static_cast<int32_t>(c1),
                                       static_cast<int32_t>(r1)});
            const int32_t id = static_cast<int32_t>(boxes.size() / 4);
            for (int64_t i : members)
                labels[static_cast<size_t>(i)] = id;
        }
    }

    std::vector<int32_t> obstacle_islands(const GridView &g)
    {
        std::vector<int32_t> labels, boxes;
        island_labels(g, labels, boxes);
        return boxes;
    }

    namespace
    {
        double poly_length(const std::vector<Pt> &p, size_t i0, size_t i1)
        {
            double s = 0.0;
            for (size_t k = i0; k < i1; ++k)
                s += dist(p[k + 1].x - p[k].x, p[k + 1].y - p[k].y);
            return s;
        }

        // The taut pull of a polyline of points; false if it is not free.
        bool pull(const GridView &g, const std::vector<Pt> &poly, std::vector<Pt> &out, bool verify = true,
                  const TautMap *map = nullptr)
        {
            PullWork &w = pull_work();
            std::vector<double> &in = w.in, &res = w.res;
            in.clear();
            for (const Pt &p : poly)
                in.push_back(p.x), in.push_back(p.y);
            TautStats st;
            if (pull_impl(g, in.data(), static_cast<int64_t>(poly.size()), res, st, verify, map) != TautStatus::Ok)
                return false;
            out.clear();
            for (size_t k = 0; k + 1 < res.size(); k += 2)
                out.push_back({res[k], res[k + 1]});
            return true;
        }
    }  // namespace

    namespace
    {
        // Perimeter of the convex hull of `pts` (Andrew's monotone chain; reorders pts); the hull,
        // counter-clockwise and closed, into h.
        inline bool xy_before(const Pt &a, const Pt &b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }

        double hull_perimeter_sorted(const std::vector<Pt> &pts, std::vector<Pt> &h, bool trim = true);

        double hull_perimeter(std::vector<Pt> &pts, std::vector<Pt> &h)
        {
            std::sort(pts.begin(), pts.end(), xy_before);
            return hull_perimeter_sorted(pts, h);
        }

        // hull_perimeter of points already sorted by (x, y) (xy_before); trim false: h keeps its
        // size (at least 2 n; only the perimeter is wanted: no refill of h's storage next time)
        double hull_perimeter_sorted(const std::vector<Pt> &pts, std::vector<Pt> &h, bool trim)
        {
            const size_t n = pts.size();
            if (n < 2)
                return 0.0;
            if (h.size() < 2 * n)  // (every entry read below is written first)
                h.resize(2 * n);
            size_t k = 0;
            for (size_t i = 0; i < n; ++i)
            {
                while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0)
                    --k;
                h[k++] = pts[i];
            }
            for (size_t i = n - 1, t = k + 1; i-- > 0;)
            {
                while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0)
                    --k;
                h[k++] = pts[i];
            }
            if (trim)
                h.resize(k);  // closed: h[k - 1] == h[0]
            double per = 0.0;
            for (size_t i = 0; i + 1 < k; ++i)
                per += dist(h[i + 1].x - h[i].x, h[i + 1].y - h[i].y);
            return per;
        }
    }  // namespace

    namespace
    {
        struct Detour
        {
            double length;
            int s, cnt;
        };

        // per-thread buffers of the flips (allocations after the interpreter's work cost more than
        // the flips)
        struct FlipWork
        {
            std::vector<Pt> hpts, hbuf, P, poly, local, best_local, whole, window;
            std::vector<Detour> cands;
            std::vector<int32_t> failed;        // islands whose other side did not pay (not retried)
            std::vector<int64_t> failed_joint;  // the same for runs of neighbouring islands
            std::vector<std::tuple<int32_t, size_t, size_t>> groups;  // (island, i, j)
        };

        // looked up once per call (as pull_work: a thread_local declared in the function made the
        // compiler call __tls_get_addr at most uses, ~50 times a call)
        [[gnu::noinline]] FlipWork &flip_work()
        {
            thread_local FlipWork w;
            return w;
        }
    }  // namespace

    int taut_flip_islands(const GridView &g, const int32_t *labels, const int32_t *boxes, int64_t islands,
                          std::vector<double> &path, int max_passes, const int32_t *hull_start, const int32_t *hull,
                          const TautMap *map)
    {
        // single islands only: with the run-search candidates, pairs of neighbouring islands gained
        // 0.003-0.008 points of excess on the random maps for ~15 % more time (before them, 0.04)
        constexpr size_t MAX_JOINT = 1;
        constexpr size_t WINDOW = 3;  // vertices beyond each joint re-pulled after a flip
        constexpr int MAX_TRIALS = 2;  // measured: 2 or more give the same lengths as all 16, 1 does not
        FlipWork &fw = flip_work();
        std::vector<Pt> &hpts = fw.hpts, &hbuf = fw.hbuf, &P = fw.P, &poly = fw.poly, &local = fw.local,
                        &best_local = fw.best_local, &whole = fw.whole, &window = fw.window;
        std::vector<Detour> &cands = fw.cands;
        std::vector<int32_t> &failed = fw.failed;
        std::vector<int64_t> &failed_joint = fw.failed_joint;
        std::vector<std::tuple<int32_t, size_t, size_t>> &groups = fw.groups;
        P.clear(), failed.clear(), failed_joint.clear();
        for (size_t k = 0; k + 1 < path.size(); k += 2)
            P.push_back({path[k], path[k + 1]});
        int flips = 0;
        for (int pass = 0; pass < max_passes && P.size() > 2; ++pass)
        {
            // the islands the path bends around: first and last vertex of each
            groups.clear();
            for (size_t i = 1; i + 1 < P.size(); ++i)
            {
                const double vx = P[i].x, vy = P[i].y;
                if (vx != floor_of(vx) || vy != floor_of(vy))
                    continue;
                const int64_t x = static_cast<int64_t>(vx), y = static_cast<int64_t>(vy);
                const int64_t around[4][2] = {{x - 1, y - 1}, {x, y - 1}, {x - 1, y}, {x, y}};
                for (const auto &a : around)
                {
                    if (!g.contains(a[0], a[1]))
                        continue;
                    const int32_t id = labels[a[1] * g.cols + a[0]];
                    if (id <= 0 || id > islands)
                        continue;
                    bool found = false;
                    for (auto &gr : groups)
                        if (std::get<0>(gr) == id)
                            std::get<2>(gr) = i, found = true;
                    if (!found)
                        groups.emplace_back(id, i, i);
                }
            }
            // Try the other side of box b (col0, row0, col1, row1) for the vertices i..j.
            auto try_box = [&](const int32_t *b, size_t i, size_t j, int32_t id) {
                const Pt corners[4] = {{double(b[0]), double(b[1])},
                                       {double(b[2] + 1), double(b[1])},
                                       {double(b[2] + 1), double(b[3] + 1)},
                                       {double(b[0]), double(b[3] + 1)}};
                const Pt &A = P[i - 1], &B = P[j + 1];
                double best = poly_length(P, i - 1, j + 1) - 1e-9;
                if (hull_start != nullptr && id > 0)
                {
                    // A flip pays only if the new way from A to B, on the island's other side, is
                    // shorter than the current one (length L). The two together are a closed curve
                    // around the island (both free, on its two sides) through A and B, so at least
                    // as long as the convex hull of the island, A and B: the flip can pay only if
                    // that perimeter is below 2 L. Skips most trials (each several pulls).
                    // (the island's hull points come sorted by (x, y): A and B are merged in, no sort;
                    // equal points are equal values, so the sequence is the one a sort would give)
                    // (without the map, the reference way: the points gathered, then sorted)
                    hpts.clear();
                    int32_t k = hull_start[id - 1];
                    const int32_t k1 = hull_start[id];
                    auto hull_pt = [&](int32_t q) { return Pt{double(hull[2 * q]), double(hull[2 * q + 1])}; };
                    double perimeter;
                    if (map != nullptr)
                    {
                        // First a lower bound of that perimeter: a convex set spanning a W x H box
                        // has a perimeter of at least 2 sqrt(W^2 + H^2) (around it, x runs over 2 W,
                        // y over 2 H), and the hull of the island's cell corners spans its box. With
                        // a margin far above the rounding of either sum, the bound decides as the
                        // hull's perimeter would (the hull itself only when it does not).
                        const double w = std::max({double(b[2] + 1), A.x, B.x}) - std::min({double(b[0]), A.x, B.x});
                        const double h = std::max({double(b[3] + 1), A.y, B.y}) - std::min({double(b[1]), A.y, B.y});
                        if (dist(w, h) >= best * (1.0 + 1e-9))
                            return false;
                        const Pt &lo = xy_before(B, A) ? B : A, &hi = xy_before(B, A) ? A : B;
                        for (; k < k1 && xy_before(hull_pt(k), lo); ++k)
                            hpts.push_back(hull_pt(k));
                        hpts.push_back(lo);
                        for (; k < k1 && xy_before(hull_pt(k), hi); ++k)
                            hpts.push_back(hull_pt(k));
                        hpts.push_back(hi);
                        for (; k < k1; ++k)
                            hpts.push_back(hull_pt(k));
                        perimeter = hull_perimeter_sorted(hpts, hbuf, false);
                    }
                    else
                    {
                        for (; k < k1; ++k)
                            hpts.push_back(hull_pt(k));
                        hpts.push_back(A), hpts.push_back(B);
                        perimeter = hull_perimeter(hpts, hbuf);
                    }
                    if (perimeter >= 2.0 * best)
                        return false;
                }
                bool have = false;
                // the path circles the island counter-clockwise at a left turn: detour the other way
                // (trying both ways gained nothing measurable on the random maps)
                const int d = cross(P[i - 1], P[i], P[i + 1]) > 0 ? -1 : 1;
                // the free detours, shortest first; pulled taut, the first few decide (detours
                // around the same side mostly pull to the same path)
                cands.clear();
                for (int s = 0; s < 4; ++s)
                    for (int cnt = 1; cnt <= 4; ++cnt)
                    {
                        Detour c{0.0, s, cnt};
                        Pt prev = A;
                        for (int t = 0; t < cnt; ++t)
                        {
                            const Pt &q = corners[((s + d * t) % 4 + 4) % 4];
                            c.length += dist(q.x - prev.x, q.y - prev.y), prev = q;
                        }
                        c.length += dist(B.x - prev.x, B.y - prev.y);
                        cands.push_back(c);
                    }
                std::sort(cands.begin(), cands.end(), [](const Detour &x, const Detour &y) { return x.length < y.length; });
                int pulled = 0;
                // the detours share their 12 segments (A -> corner, box side, corner -> B): each
                // checked once (-1: not yet)
                int8_t free_a[4] = {-1, -1, -1, -1}, free_side[4] = {-1, -1, -1, -1}, free_b[4] = {-1, -1, -1, -1};
                auto seg = [&](int8_t &memo, const Pt &p, const Pt &q) {
                    if (memo < 0)
                        memo = segment_free(g, p.x, p.y, q.x, q.y) ? 1 : 0;
                    return memo == 1;
                };
                for (const Detour &c : cands)
                {
                    if (pulled >= MAX_TRIALS)
                        break;
                    poly.assign(1, A);
                    for (int t = 0; t < c.cnt; ++t)
                        poly.push_back(corners[((c.s + d * t) % 4 + 4) % 4]);
                    poly.push_back(B);
                    bool ok = seg(free_a[c.s], A, poly[1]);
                    for (int t = 0; ok && t + 1 < c.cnt; ++t)
                        ok = seg(free_side[((c.s + d * t) % 4 + 4) % 4], poly[static_cast<size_t>(t + 1)],
                                 poly[static_cast<size_t>(t + 2)]);
                    ok = ok && seg(free_b[((c.s + d * (c.cnt - 1)) % 4 + 4) % 4], poly[static_cast<size_t>(c.cnt)], B);
                    if (!ok || !pull(g, poly, local, false, map))
                        continue;
                    ++pulled;
                    const double len = poly_length(local, 0, local.size() - 1);
                    if (len < best)
                        best = len, best_local.swap(local), have = true;
                }
                if (!have)
                    return false;
                poly.assign(P.begin(), P.begin() + static_cast<std::ptrdiff_t>(i - 1));
                poly.insert(poly.end(), best_local.begin(), best_local.end());
                poly.insert(poly.end(), P.begin() + static_cast<std::ptrdiff_t>(j + 2), P.end());
                // the joints A and B may no longer bend: re-pull a window of a few vertices around
                // the change (not the whole path: one whole pull at the end)
                const size_t ja = i - 1, jb = ja + best_local.size() - 1;
                const size_t w0 = ja >= WINDOW ? ja - WINDOW : 0, w1 = std::min(poly.size() - 1, jb + WINDOW);
                window.assign(poly.begin() + static_cast<std::ptrdiff_t>(w0),
                              poly.begin() + static_cast<std::ptrdiff_t>(w1 + 1));
                if (!pull(g, window, local, false, map))
                    return false;
                whole.assign(poly.begin(), poly.begin() + static_cast<std::ptrdiff_t>(w0));
                whole.insert(whole.end(), local.begin(), local.end());
                whole.insert(whole.end(), poly.begin() + static_cast<std::ptrdiff_t>(w1 + 1), poly.end());
                if (!(poly_length(whole, 0, whole.size() - 1) < poly_length(P, 0, P.size() - 1) - 1e-9))
                    return false;
                P.swap(whole);
                ++flips;
                return true;
            };
            bool improved = false;
            for (const auto &[id, i, j] : groups)
            {
                if (std::find(failed.begin(), failed.end(), id) != failed.end())
                    continue;
                if (try_box(boxes + 4 * (id - 1), i, j, id))
                {
                    improved = true;
                    break;  // the vertices changed: regroup
                }
                failed.push_back(id);
            }
            // two neighbouring islands at once: the other side of their joint box
            std::sort(groups.begin(), groups.end(),
                      [](const auto &x, const auto &y) { return std::get<1>(x) < std::get<1>(y); });
            for (size_t w = 2; !improved && w <= MAX_JOINT; ++w)
                for (size_t q = 0; !improved && q + w <= groups.size(); ++q)
                {
                    int32_t joint[4] = {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::max(),
                                        std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::min()};
                    size_t i0 = P.size(), j0 = 0;
                    int64_t key = static_cast<int64_t>(w);
                    for (size_t t = q; t < q + w; ++t)
                    {
                        const auto &[id, i, j] = groups[t];
                        const int32_t *b = boxes + 4 * (id - 1);
                        joint[0] = std::min(joint[0], b[0]), joint[1] = std::min(joint[1], b[1]);
                        joint[2] = std::max(joint[2], b[2]), joint[3] = std::max(joint[3], b[3]);
                        i0 = std::min(i0, i), j0 = std::max(j0, j);
                        key = key * (islands + 1) + id;
                    }
                    if (std::find(failed_joint.begin(), failed_joint.end(), key) != failed_joint.end())
                        continue;
                    if (try_box(joint, i0, j0, 0))
                        improved = true;
                    else
                        failed_joint.push_back(key);
                }
            if (!improved)
                break;
        }
        if (flips > 0)
        {  // one whole pull, checked: the shortest path of the final class
            if (!pull(g, P, whole, true, map) || !(poly_length(whole, 0, whole.size() - 1) <= poly_length(P, 0, P.size() - 1)))
                return 0;  // (never seen) keep the input
            P.swap(whole);
        }
        path.clear();
        for (const Pt &p : P)
            path.push_back(p.x), path.push_back(p.y);
        return flips;
    }

    bool polyline_corridor(const GridView &g, const double *pts, int64_t n, std::vector<int32_t> &cells)
    {
        std::vector<Cell> chain;
        CorridorBuilder b(g, chain);
        for (int64_t i = 0; i + 1 < n; ++i)
            if (!b.segment(pts[2 * i], pts[2 * i + 1], pts[2 * i + 2], pts[2 * i + 3]))
                return false;
        if (n == 1 && !b.segment(pts[0], pts[1], pts[0], pts[1]))
            return false;
        cells.clear();
        for (const Cell &a : b.chain)
            cells.push_back(a.c), cells.push_back(a.r);
        return true;
    }

    TautStatus taut_polyline(const GridView &g, const double *pts, int64_t n, std::vector<double> &out,
                             TautStats &stats)
    {
        return pull_impl(g, pts, n, out, stats, true);
    }

    namespace
    {
        TautStatus pull_impl(const GridView &g, const double *pts, int64_t n, std::vector<double> &out,
                             TautStats &stats, bool verify, const TautMap *map)
        {
            out.clear();
            stats = TautStats{};
            if (n < 2)
                return TautStatus::Degenerate;
            for (int64_t i = 0; i < 2 * n; ++i)
                if (!std::isfinite(pts[i]))
                    return TautStatus::Degenerate;
            // per-thread buffers, reused by every pull of the thread (the flips pull many
            // short polylines; fresh vectors each time cost more than the pulls themselves)
            PullWork &w = pull_work();
            CorridorBuilder b(g, w.chain);
            if (!b.polyline(pts, n))
                return TautStatus::Blocked;
            if (b.chain.empty())  // every segment has zero length
                return TautStatus::Degenerate;
            if (map != nullptr)
                runs_of_map(*map, b.chain, w.positions, w.runs);
            else
                runs_of(g, b.chain, w.index, w.runs);
            if (!portals_of(w.runs, w.portals))
                return TautStatus::Blocked;
            stats.corridor_cells = static_cast<int64_t>(b.chain.size());
            stats.corridor_runs = static_cast<int64_t>(w.runs.size());
            const Pt s{pts[0], pts[1]}, t{pts[2 * n - 2], pts[2 * n - 1]};
            funnel(w.portals, s, t, w.deque, w.tmp);
            drop_straight(w.tmp, w.path);
            const std::vector<Pt> &path = w.path;
            for (size_t k = 0; verify && k + 1 < path.size(); ++k)
                if (!segment_free(g, path[k].x, path[k].y, path[k + 1].x, path[k + 1].y))
                    return TautStatus::Unchecked;
            out.reserve(2 * path.size());
            for (const Pt &v : path)
                out.push_back(v.x), out.push_back(v.y);
            return TautStatus::Ok;
        }
    }  // namespace

    namespace
    {
        double length_of(const std::vector<double> &p)
        {
            double s = 0.0;
            for (size_t k = 0; k + 3 < p.size(); k += 2)
                s += dist(p[k + 2] - p[k], p[k + 3] - p[k + 1]);
            return s;
        }
    }  // namespace

    TautStatus taut_prune(const GridView &g, const int32_t *labels, const int32_t *boxes, int64_t islands,
                          const double *pts, int64_t n, const double *paper, int64_t m, int max_flips,
                          TautChoice &out)
    {
        out = TautChoice{};
        if (n < 2)
            return TautStatus::Degenerate;
        double x0 = pts[0], x1 = pts[0], y0 = pts[1], y1 = pts[1];
        for (int64_t i = 1; i < n; ++i)
        {
            x0 = std::min(x0, pts[2 * i]), x1 = std::max(x1, pts[2 * i]);
            y0 = std::min(y0, pts[2 * i + 1]), y1 = std::max(y1, pts[2 * i + 1]);
        }
        out.island_near = island_within(boxes, islands, x0, y0, x1, y1);
        TautStats st;
        thread_local std::vector<double> taut_a, taut_p;
        const bool have_a = taut_polyline(g, pts, n, taut_a, st) == TautStatus::Ok;
        double best = std::numeric_limits<double>::infinity();
        if (have_a)
            out.astar = best = length_of(taut_a), out.path = taut_a, out.source = TautSource::AStar;
        if (paper != nullptr && m >= 2)
        {
            const std::vector<double> back(paper, paper + 2 * m);
            out.pruned = length_of(back);
            if (taut_polyline(g, paper, m, taut_p, st) == TautStatus::Ok)
            {
                out.paper = length_of(taut_p);
                if (out.paper < best)  // ties go to the A* pull
                    best = out.paper, out.path = taut_p, out.source = TautSource::Paper;
            }
            if (out.pruned < best)
                out.path = back, out.source = TautSource::Pruned;
        }
        if (out.path.empty())
            return TautStatus::Blocked;
        if (out.island_near && out.source != TautSource::Pruned && max_flips > 0)
            out.flips = taut_flip_islands(g, labels, boxes, islands, out.path, max_flips);
        return TautStatus::Ok;
    }

    bool island_within(const int32_t *boxes, int64_t islands, double x0, double y0, double x1, double y1)
    {
        for (int64_t b = 0; b < islands; ++b)
        {
            const int32_t *q = boxes + 4 * b;
            if (q[2] + 1 >= x0 && q[0] <= x1 && q[3] + 1 >= y0 && q[1] <= y1)
                return true;
        }
        return false;
    }

    bool TautMap::island_near(double x0, double y0, double x1, double y1) const
    {
        if (!(x0 <= x1 && y0 <= y1))  // (NaN)
            return island_within(boxes.data(), islands(), x0, y0, x1, y1);
        // a box column c meets [x0, x1] iff c + 1 >= x0 and c <= x1 (as island_within): ceil(x0) - 1 <= c
        // <= floor(x1); the boxes lie inside the grid, so the range is clamped to it
        const int64_t cols = grid.cols, rows = grid.rows;
        const double c0 = std::max(-floor_of(-x0) - 1.0, 0.0), c1 = std::min(floor_of(x1), static_cast<double>(cols - 1));
        const double r0 = std::max(-floor_of(-y0) - 1.0, 0.0), r1 = std::min(floor_of(y1), static_cast<double>(rows - 1));
        if (!(c0 <= c1 && r0 <= r1))
            return false;
        const int64_t a = static_cast<int64_t>(c0), b = static_cast<int64_t>(c1) + 1;
        const int64_t lo = static_cast<int64_t>(r0), hi = static_cast<int64_t>(r1) + 1;
        const int32_t *S = box_cover.data();
        const int64_t w = cols + 1;
        return S[hi * w + b] - S[lo * w + b] - S[hi * w + a] + S[lo * w + a] > 0;
    }

    TautMap::TautMap(const uint8_t *occupied, int64_t cols, int64_t rows)
      : occ(occupied, occupied + cols * rows), grid(occ.data(), cols, rows), radius(grid)
    {
        island_labels(grid, labels, boxes);
        // the islands' convex hulls: the outer corners of each island row's first and last cell
        {
            const int64_t k = islands();
            std::vector<std::vector<Pt>> pts(static_cast<size_t>(k));
            for (int64_t r = 0; r < rows; ++r)
                for (int64_t c = 0; c < cols; ++c)
                {
                    const int32_t id = labels[static_cast<size_t>(r * cols + c)];
                    if (id <= 0)
                        continue;
                    const bool first = c == 0 || labels[static_cast<size_t>(r * cols + c - 1)] != id;
                    const bool last = c + 1 == cols || labels[static_cast<size_t>(r * cols + c + 1)] != id;
                    auto &v = pts[static_cast<size_t>(id - 1)];
                    if (first)
                        v.push_back({double(c), double(r)}), v.push_back({double(c), double(r + 1)});
                    if (last)
                        v.push_back({double(c + 1), double(r)}), v.push_back({double(c + 1), double(r + 1)});
                }
            hull_start.assign(1, 0);
            std::vector<Pt> h;
            for (auto &v : pts)
            {
                h.clear();
                hull_perimeter(v, h);  // leaves the hull in h (closed: first point repeated)
                if (!h.empty())
                    h.pop_back();
                std::sort(h.begin(), h.end(), xy_before);  // sorted by (x, y): try_box merges into it
                for (size_t i = 0; i < h.size(); ++i)
                    hull.push_back(static_cast<int32_t>(h[i].x)), hull.push_back(static_cast<int32_t>(h[i].y));
                hull_start.push_back(static_cast<int32_t>(hull.size() / 2));
            }
        }
        // the rays of the homotopy words: one per island, towards the nearer of the top and bottom
        // borders (fewer crossings), from the centre of its first (upwards) or last (downwards) cell
        // in row-major order
        {
            const int64_t k = islands();
            std::vector<int32_t> first(static_cast<size_t>(k), -1), last(static_cast<size_t>(k), -1);
            for (int64_t i = 0; i < cols * rows; ++i)
            {
                const int32_t id = labels[static_cast<size_t>(i)];
                if (id <= 0)
                    continue;
                if (first[static_cast<size_t>(id - 1)] < 0)
                    first[static_cast<size_t>(id - 1)] = static_cast<int32_t>(i);
                last[static_cast<size_t>(id - 1)] = static_cast<int32_t>(i);
            }
            for (int64_t id = 0; id < k; ++id)
            {  // the start cell; the ray goes down when it starts in the lower half
                const int32_t r0 = first[static_cast<size_t>(id)] / static_cast<int32_t>(cols);
                const int32_t r1 = last[static_cast<size_t>(id)] / static_cast<int32_t>(cols);
                if (r0 + r1 + 1 >= rows)
                    first[static_cast<size_t>(id)] = -1 - last[static_cast<size_t>(id)];  // (marks down)
            }
            auto cell_of = [](int32_t f) { return f >= 0 ? f : -1 - f; };
            ray_start.assign(static_cast<size_t>(cols + 1), 0);
            for (int64_t id = 0; id < k; ++id)
                ++ray_start[static_cast<size_t>(cell_of(first[static_cast<size_t>(id)]) % cols + 1)];
            for (int64_t c = 0; c < cols; ++c)
                ray_start[static_cast<size_t>(c + 1)] += ray_start[static_cast<size_t>(c)];
            ray_id.assign(static_cast<size_t>(k), 0), ray_y.assign(static_cast<size_t>(k), 0.0);
            ray_down.assign(static_cast<size_t>(k), 0);
            std::vector<int32_t> fill(ray_start.begin(), ray_start.end() - 1);
            for (int64_t id = 0; id < k; ++id)  // ascending ids per column
            {
                const int32_t f = first[static_cast<size_t>(id)], cell = cell_of(f);
                const size_t at = static_cast<size_t>(fill[static_cast<size_t>(cell % cols)]++);
                ray_id[at] = static_cast<int32_t>(id + 1), ray_y[at] = cell / cols + 0.5;
                ray_down[at] = f < 0;
            }
            vrun_top.assign(static_cast<size_t>(cols * rows), -1);
            for (int64_t c = 0; c < cols; ++c)
                for (int64_t r = 0, top = -1; r < rows; ++r)
                {
                    if (occ[static_cast<size_t>(r * cols + c)])
                    {
                        top = -1;
                        continue;
                    }
                    if (top < 0)
                        top = r;
                    vrun_top[static_cast<size_t>(r * cols + c)] = static_cast<int32_t>(top);
                }
        }
        // the cells inside some island box, summed (island_near)
        {
            const int64_t w = cols + 1;
            std::vector<int32_t> mark(static_cast<size_t>((rows + 1) * w), 0);  // 2-D differences
            for (size_t q = 0; q + 3 < boxes.size(); q += 4)
            {
                const int64_t a = boxes[q], r = boxes[q + 1], b = boxes[q + 2] + 1, e = boxes[q + 3] + 1;
                ++mark[static_cast<size_t>(r * w + a)], --mark[static_cast<size_t>(r * w + b)];
                --mark[static_cast<size_t>(e * w + a)], ++mark[static_cast<size_t>(e * w + b)];
            }
            for (int64_t r = 0; r < rows; ++r)  // the boxes' cover counts, then 0 / 1
                for (int64_t c = 0; c < cols; ++c)
                {
                    int32_t &m = mark[static_cast<size_t>(r * w + c)];
                    if (r > 0)
                        m += mark[static_cast<size_t>((r - 1) * w + c)];
                    if (c > 0)
                        m += mark[static_cast<size_t>(r * w + c - 1)];
                    if (r > 0 && c > 0)
                        m -= mark[static_cast<size_t>((r - 1) * w + c - 1)];
                }
            box_cover.assign(static_cast<size_t>((rows + 1) * w), 0);
            for (int64_t r = 0; r < rows; ++r)
                for (int64_t c = 0; c < cols; ++c)
                    box_cover[static_cast<size_t>((r + 1) * w + c + 1)] =
                        (mark[static_cast<size_t>(r * w + c)] > 0 ? 1 : 0) + box_cover[static_cast<size_t>(r * w + c + 1)] +
                        box_cover[static_cast<size_t>((r + 1) * w + c)] - box_cover[static_cast<size_t>(r * w + c)];
        }
        // the runs, row by row
        run_of.assign(static_cast<size_t>(cols * rows), -1);
        std::vector<int32_t> row_start(static_cast<size_t>(rows + 1), 0);
        for (int64_t r = 0; r < rows; ++r)
        {
            row_start[static_cast<size_t>(r)] = static_cast<int32_t>(runs.size() / 3);
            const uint8_t *row = occ.data() + r * cols;
            for (int64_t c = 0; c < cols;)
            {
                if (row[c])
                {
                    ++c;
                    continue;
                }
                int64_t e = c;
                while (e + 1 < cols && !row[e + 1])
                    ++e;
                const int32_t id = static_cast<int32_t>(runs.size() / 3);
                runs.insert(runs.end(), {static_cast<int32_t>(r), static_cast<int32_t>(c), static_cast<int32_t>(e)});
                for (int64_t x = c; x <= e; ++x)
                    run_of[static_cast<size_t>(r * cols + x)] = id;
                c = e + 1;
            }
        }
        row_start[static_cast<size_t>(rows)] = static_cast<int32_t>(runs.size() / 3);
        // the run graph: overlapping runs of neighbouring rows (a merge of the two sorted rows)
        const int64_t nr = static_cast<int64_t>(runs.size() / 3);
        adj_start.assign(static_cast<size_t>(nr + 1), 0);
        std::vector<std::vector<int32_t>> nb(static_cast<size_t>(nr));
        for (int64_t r = 0; r + 1 < rows; ++r)
        {
            int32_t i = row_start[static_cast<size_t>(r)], j = row_start[static_cast<size_t>(r + 1)];
            const int32_t ie = row_start[static_cast<size_t>(r + 1)], je = row_start[static_cast<size_t>(r + 2)];
            while (i < ie && j < je)
            {
                const int32_t *u = &runs[3 * static_cast<size_t>(i)], *w = &runs[3 * static_cast<size_t>(j)];
                if (std::max(u[1], w[1]) <= std::min(u[2], w[2]))  // a portal at least one cell wide
                    nb[static_cast<size_t>(i)].push_back(j), nb[static_cast<size_t>(j)].push_back(i);
                if (u[2] < w[2])
                    ++i;
                else
                    ++j;
            }
        }
        for (int64_t i = 0; i < nr; ++i)
        {
            adj_start[static_cast<size_t>(i + 1)] = adj_start[static_cast<size_t>(i)] +
                                                    static_cast<int32_t>(nb[static_cast<size_t>(i)].size());
            const int32_t *ru = &runs[3 * static_cast<size_t>(i)];
            for (int32_t v : nb[static_cast<size_t>(i)])
            {
                const int32_t *rv = &runs[3 * static_cast<size_t>(v)];
                edges.push_back({v, std::max(ru[0], rv[0]), std::max(ru[1], rv[1]), std::min(ru[2], rv[2]) + 1});
            }
        }
    }

    bool ray_word(const TautMap &map, const double *pts, int64_t n, std::vector<int64_t> &word)
    {
        // Island k's ray is the half-line x = c + 1/2 - eps_k, y < y_k (or y > y_k: ray_down; eps_k > 0 tiny, larger for
        // smaller k): a point is right of it iff x >= c + 1/2, so a segment crosses the rays of
        // column c iff x = c + 1/2 lies in [x0, x1) or [x1, x0), in the order of the eps (ascending
        // ids going right). The obstacles cut a ray into pieces: the vertical runs of free cells of
        // column c beyond y_k, told apart by their top row (two pieces of one ray are different
        // cuts: an island between them is passed on different sides).
        word.clear();
        const GridView &g = map.grid;
        const int64_t cols = g.cols, cells = cols * g.rows;
        for (int64_t i = 0; i + 1 < n; ++i)
        {
            const double x0 = pts[2 * i], y0 = pts[2 * i + 1], x1 = pts[2 * i + 2], y1 = pts[2 * i + 3];
            if (x0 == x1)
                continue;
            const bool right = x1 > x0, dx1 = x1 - x0 == 1.0 || x1 - x0 == -1.0;
            // the columns c with lo < c + 1/2 <= hi (lo, hi: the smaller and larger x)
            const double lo = right ? x0 : x1, hi = right ? x1 : x0;
            const int64_t c0 = std::max<int64_t>(static_cast<int64_t>(floor_of(lo - 0.5)) + 1, 0);
            const int64_t c1 = std::min<int64_t>(static_cast<int64_t>(floor_of(hi - 0.5)), cols - 1);
            for (int64_t step = 0; step <= c1 - c0; ++step)
            {
                const int64_t c = right ? c0 + step : c1 - step;
                const int32_t b = map.ray_start[static_cast<size_t>(c)], e = map.ray_start[static_cast<size_t>(c + 1)];
                if (b == e)
                    continue;
                const double xr = static_cast<double>(c) + 0.5;
                // (a division by +-1, a search path's step, is a multiplication by it: the same bits)
                const double y = dx1 ? y0 + (xr - x0) * (y1 - y0) * (x1 - x0) : y0 + (xr - x0) * (y1 - y0) / (x1 - x0);
                // the free cell of column c holding the crossing point (on a grid line: either)
                const double fy = floor_of(y);
                int64_t r = static_cast<int64_t>(fy);
                if (!g.free(c, r))
                {
                    if (!(y == fy && g.free(c, r - 1)))
                        return false;
                    --r;
                }
                const int64_t piece = map.vrun_top[static_cast<size_t>(r * cols + c)] * cols + c;
                for (int32_t q = 0; q < e - b; ++q)
                {
                    const int32_t j = right ? b + q : e - 1 - q;
                    if (map.ray_down[static_cast<size_t>(j)] ? !(y > map.ray_y[static_cast<size_t>(j)])
                                                             : !(y < map.ray_y[static_cast<size_t>(j)]))
                        continue;
                    const int64_t letter = (static_cast<int64_t>(map.ray_id[static_cast<size_t>(j)]) * cells + piece + 1) *
                                           (right ? 1 : -1);
                    if (!word.empty() && word.back() == -letter)
                        word.pop_back();
                    else
                        word.push_back(letter);
                }
            }
        }
        return true;
    }

    namespace
    {
        // The point of the line y = py on the shortest way from p to t through it (t reflected when
        // it lies on p's side); the point of a portal [lo, hi] on that line is it clamped to [lo, hi].
        double portal_x(const Pt &p, double py, const Pt &t)
        {
            const double du = py - p.y, dt = py - t.y;
            double x = p.x;
            if (du != 0.0)
            {
                const double ty = du * dt < 0.0 ? t.y : 2.0 * py - t.y;  // same side as p: reflect
                x = p.x + (t.x - p.x) * (py - p.y) / (ty - p.y);
            }
            return x;
        }


        // The free cell holding point (x, y) (a point on a grid line: one of its cells).
        bool cell_at(const GridView &g, double x, double y, int64_t &c, int64_t &r)
        {
            const int64_t c0 = static_cast<int64_t>(floor_of(x)), r0 = static_cast<int64_t>(floor_of(y));
            const int64_t cs[2] = {c0, integral(x) ? c0 - 1 : c0}, rs[2] = {r0, integral(y) ? r0 - 1 : r0};
            for (int64_t cc : cs)
                for (int64_t rr : rs)
                    if (g.contains(cc, rr) && g.free(cc, rr))
                    {
                        c = cc, r = rr;
                        return true;
                    }
            return false;
        }

        // Buffers of one thread's run searches (stamped: no O(runs) reset per query) and of the
        // pulls of their corridors.
        // A run's search state (one struct: one cache line per node touched)
        struct RunNode
        {
            double g, px, py;  // cost so far, the node's point (on its entry portal)
            int32_t parent;
            uint32_t stamp;  // RunWork::now: touched by this search; CLOSED added: closed (32 bytes a node)
        };
        constexpr uint32_t CLOSED = 0x80000000u;

        // The reference queue of the run searches: a binary heap of (f, node) ordered by f then node
        // (a strict order: any min-queue of these items pops the same sequence), lazy: a node whose
        // cost drops is pushed again, the stale entries are popped later and skipped (closed).
        struct RunHeap
        {
            struct Item
            {
                double f;
                int32_t id;
            };
            std::vector<Item> items;
            static bool before(const Item &a, const Item &b) { return a.f < b.f || (a.f == b.f && a.id < b.id); }
            bool empty() const { return items.empty(); }
            void clear() { items.clear(); }
            void push(double f, int32_t id)
            {
                items.push_back({f, id});
                size_t i = items.size() - 1;
                const Item x{f, id};
                while (i > 0)
                {
                    const size_t parent = (i - 1) / 2;
                    if (!before(x, items[parent]))
                        break;
                    items[i] = items[parent];
                    i = parent;
                }
                items[i] = x;
            }
            int32_t pop()
            {
                const int32_t top = items[0].id;
                const Item x = items.back();
                items.pop_back();
                if (!items.empty())
                {  // x into the hole at the root, sifted down
                    const size_t n = items.size();
                    size_t i = 0;
                    for (;;)
                    {
                        size_t c = 2 * i + 1;
                        if (c >= n)
                            break;
                        if (c + 1 < n && before(items[c + 1], items[c]))
                            ++c;
                        if (!before(items[c], x))
                            break;
                        items[i] = items[c];
                        i = c;
                    }
                    items[i] = x;
                }
                return top;
            }
        };

        // The fast queue of the run searches: the same strict order (f, node), lazy as RunHeap. Up to
        // FLAT entries (the searches of small maps) they sit unordered, f and node in two arrays, and
        // a pop scans them: first the least f (four independent minima: no dependency chain, no
        // branches), then its first entry and the others of that f for a lesser node (predictable
        // branches; ties are rare). (Kept sorted instead, a push's insertion loop mispredicts: fewer
        // instructions, more time.) Beyond FLAT they become a binary heap (RunHeap's) for the rest
        // of the search.
        struct RunQueue
        {
            static constexpr size_t FLAT = 64;
            std::vector<double> fs;  // flat: f and node of each entry
            std::vector<int32_t> ids;
            size_t n = 0;  // flat entries
            bool heap = false;
            RunHeap h;  // beyond FLAT
            bool empty() const { return heap ? h.empty() : n == 0; }
            void clear()
            {
                n = 0, heap = false;
                if (fs.size() < FLAT)
                    fs.resize(FLAT), ids.resize(FLAT);
            }
            void push(double f, int32_t id)
            {
                if (heap)
                    return h.push(f, id);
                if (n < FLAT)
                {
                    fs[n] = f, ids[n] = id, ++n;
                    return;
                }
                heap = true;  // the entries into a heap (any order of pushes gives a valid heap)
                h.clear();
                for (size_t i = 0; i < n; ++i)
                    h.push(fs[i], ids[i]);
                h.push(f, id);
            }
            int32_t pop()
            {
                if (heap)
                    return h.pop();
                const double *F = fs.data();
                // the least f: x < m ? x : m from F[0] (as a scan comparing with <: an f that is
                // not below F[0], NaN included, is never the least)
                double m0 = F[0], m1 = F[0], m2 = F[0], m3 = F[0];
                size_t i = 1;
                for (; i + 4 <= n; i += 4)
                {
                    m0 = F[i] < m0 ? F[i] : m0, m1 = F[i + 1] < m1 ? F[i + 1] : m1;
                    m2 = F[i + 2] < m2 ? F[i + 2] : m2, m3 = F[i + 3] < m3 ? F[i + 3] : m3;
                }
                for (; i < n; ++i)
                    m0 = F[i] < m0 ? F[i] : m0;
                m0 = m1 < m0 ? m1 : m0, m2 = m3 < m2 ? m3 : m2, m0 = m2 < m0 ? m2 : m0;
                // its first entry, then the others of that f for a lesser node (m0 NaN: F[0] is NaN and
                // nothing lies below it, entry 0 as the scan's)
                size_t k = 0;
                if (m0 == m0)
                    while (F[k] != m0)
                        ++k;
                int32_t top = ids[k];
                for (size_t j = k + 1; j < n; ++j)
                    if (F[j] == m0 && ids[j] < top)
                        top = ids[j], k = j;
                --n;
                fs[k] = fs[n], ids[k] = ids[n];
                return top;
            }
        };

        struct RunWork
        {
            std::vector<RunNode> node;
            uint32_t now = 0;
            RunHeap heap;    // the reference queue (reused)
            RunQueue queue;  // the fast one
            std::vector<Run> corridor;
            std::vector<int32_t> ids;  // the corridor's run ids
            std::vector<Portal> portals;
            std::vector<Pt> deque, tmp, path;
        };

        // one search from each end: the two corridors differ often enough to pay (random maps:
        // mean excess 0.09 % with one, 0.03-0.05 % with both)
        constexpr int RUN_SEARCHES = 2;


        // A* over the run graph from s to t (cell units); the run sequence into w.corridor.
        // The run holding point p (run_search's end runs); false if no free cell holds it.
        bool run_at(const TautMap &map, const Pt &p, int32_t &id)
        {
            int64_t c, r;
            if (!cell_at(map.grid, p.x, p.y, c, r))
                return false;
            id = map.run_of[static_cast<size_t>(r * map.grid.cols + c)];
            return true;
        }

        // (a, b: the runs of s and t, run_at)
        // Q: RunQueue (fast) or RunHeap (reference): the same nodes expanded in the same order
        template <class Q>
        bool run_search(const TautMap &map, RunWork &w, Q &heap, const Pt &s, const Pt &t, int32_t a, int32_t b)
        {
            const size_t nr = map.runs.size() / 3;
            if (w.node.size() < nr || ++w.now == CLOSED)
                w.node.assign(nr, RunNode{0.0, 0.0, 0.0, -1, 0}), w.now = 1;
            RunNode *const N = w.node.data();
            const uint32_t now = w.now, closed = now | CLOSED;
            heap.clear();
            auto touch = [&](int32_t i) {
                if ((N[i].stamp & ~CLOSED) != now)
                    N[i].stamp = now, N[i].g = std::numeric_limits<double>::infinity();
            };
            touch(a);
            N[a].g = 0.0, N[a].px = s.x, N[a].py = s.y, N[a].parent = -1;
            heap.push(dist(t.x - s.x, t.y - s.y), a);
            bool found = false;
            const TautMap::Edge *const E = map.edges.data();
            const int32_t *const adj_start = map.adj_start.data();
            while (!heap.empty())
            {
                const int32_t u = heap.pop();
                if (N[u].stamp == closed)
                    continue;
                N[u].stamp = closed;
                if (u == b)
                {
                    found = true;
                    break;
                }
                const Pt p{N[u].px, N[u].py};
                const double gu = N[u].g;
                // the edges of a run lead up, then down (two portal lines): portal_x once per line
                int32_t line = std::numeric_limits<int32_t>::min();
                double xline = 0.0;
                for (int32_t k = adj_start[u]; k < adj_start[u + 1]; ++k)
                {
                    const TautMap::Edge &e = E[k];
                    const int32_t v = e.to;
                    const uint32_t st = N[v].stamp;
                    if (st == closed)
                        continue;
                    if (st != now)  // first touched by this search
                        N[v].stamp = now, N[v].g = std::numeric_limits<double>::infinity();
                    else if (gu >= N[v].g)  // gu + a distance is not below N[v].g either: no change
                        continue;
                    const double y = e.y;
                    if (e.y != line)
                        line = e.y, xline = portal_x(p, y, t);
                    const Pt q{std::min(static_cast<double>(e.hi), std::max(static_cast<double>(e.lo), xline)), y};
                    const double gv = gu + dist(q.x - p.x, q.y - p.y);
                    if (gv < N[v].g)
                    {
                        N[v].g = gv, N[v].px = q.x, N[v].py = q.y, N[v].parent = u;
                        heap.push(gv + dist(t.x - q.x, t.y - q.y), v);
                    }
                }
            }
            if (!found)
                return false;
            w.corridor.clear(), w.ids.clear();
            for (int32_t u = b; u >= 0; u = N[u].parent)
            {
                const int32_t *r = &map.runs[3 * static_cast<size_t>(u)];
                w.corridor.push_back({r[0], r[1], r[2]});
                w.ids.push_back(u);
            }
            std::reverse(w.corridor.begin(), w.corridor.end());
            std::reverse(w.ids.begin(), w.ids.end());
            return true;
        }

        // The corridor of the last run_search pulled taut (cell units, rows of x, y), not yet
        // checked (checked_free: only a candidate that wins is); false if its runs only touch.
        bool corridor_pull(RunWork &w, const Pt &s, const Pt &t, std::vector<double> &out)
        {
            if (!portals_of(w.corridor, w.portals))
                return false;
            funnel(w.portals, s, t, w.deque, w.tmp);
            drop_straight(w.tmp, w.path);
            const std::vector<Pt> &path = w.path;
            out.clear();
            for (const Pt &v : path)
                out.push_back(v.x), out.push_back(v.y);
            return true;
        }

        // True iff every segment of the polyline (rows of x, y) is free.
        bool checked_free(const GridView &g, const std::vector<double> &p)
        {  // segment_free of each segment, each vertex tested once
            for (size_t k = 0; k + 1 < p.size(); k += 2)
                if (point_blocked(g, p[k], p[k + 1]))
                    return false;
            for (size_t k = 0; k + 3 < p.size(); k += 2)
                if (!segment_free_between_free_points(g, p[k], p[k + 1], p[k + 2], p[k + 3]))
                    return false;
            return true;
        }

        // Buffers of one thread's stages (looked up once per call).
        struct StageWork
        {
            std::vector<double> u, paper, taut_a, taut_p, cand;
            std::vector<int64_t> word_a, word_p;  // homotopy words of the A* and paper paths
            std::vector<int32_t> ids_a;  // run ids of the A* path's corridor (loops cut)
            std::vector<int32_t> ids_0;  // of the first run search's corridor
            RunWork run;
        };

        [[gnu::noinline]] StageWork &stage_work()
        {
            thread_local StageWork w;
            return w;
        }
    }  // namespace

    TautStatus taut_stage(const TautMap &map, const double *world, int64_t n, double ox, double oy, double resolution,
                          int k, bool optimal, int max_flips, TautStageResult &out, bool reference)
    {
        // the fast ways (runs looked up in the map, the flips' presorted hulls, the run candidate
        // in the A* path's corridor not pulled again) or, with `reference`, the plain ones
        const TautMap *const fast = reference ? nullptr : &map;
        {  // a fresh result, the path's buffer kept (a caller's reused result: no allocation)
            std::vector<double> keep = std::move(out.path);
            out = TautStageResult{};
            keep.clear(), out.path = std::move(keep);
        }
        if (n < 2)
            return TautStatus::Degenerate;
        for (int64_t i = 0; i < 2 * n; ++i)
            if (!std::isfinite(world[i]))
                return TautStatus::Degenerate;
        StageWork &w = stage_work();
        std::vector<double> &u = w.u;
        u.resize(static_cast<size_t>(2 * n));
        for (int64_t i = 0; i < n; ++i)  // the NumPy layer's world_to_grid_units
            u[2 * i] = (world[2 * i] - ox) / resolution, u[2 * i + 1] = (world[2 * i + 1] - oy) / resolution;
        double x0 = u[0], x1 = u[0], y0 = u[1], y1 = u[1];
        for (int64_t i = 1; i < n; ++i)
        {
            x0 = std::min(x0, u[2 * i]), x1 = std::max(x1, u[2 * i]);
            y0 = std::min(y0, u[2 * i + 1]), y1 = std::max(y1, u[2 * i + 1]);
        }
        const GridView &g = map.grid;
        if (segment_free(g, u[0], u[1], u[2 * n - 2], u[2 * n - 1]))
        {  // the straight segment is free: it is the shortest path, shorter than any candidate
            out.source = TautSource::Straight;
            out.path = {world[0], world[1], world[2 * n - 2], world[2 * n - 1]};
            out.length = length_of(out.path);
            return TautStatus::Ok;
        }
        const bool near = fast != nullptr ? map.island_near(x0, y0, x1, y1)
                                          : island_within(map.boxes.data(), map.islands(), x0, y0, x1, y1);
        std::vector<double> &paper = w.paper;
        paper.clear();
        if (near)
        {  // a shortcut may pass an island on its other side: the paper's result is a candidate
            TwoWayResult r = prune_two_way(g, world, n, ox, oy, resolution, k, optimal, &map.radius);
            out.checks = r.checks;
            if (r.complete)
            {
                paper.resize(r.points.size());
                for (size_t i = 0; i < r.points.size(); i += 2)
                    paper[i] = (r.points[i] - ox) / resolution, paper[i + 1] = (r.points[i + 1] - oy) / resolution;
            }
        }
        // the candidates (as taut_prune): the A* path pulled taut, the paper path pulled taut, the
        // paper path itself; the buffer holding the shortest so far is `best` (no copies). The pulls
        // are checked free once, the winner only (below)
        TautStats st;
        std::vector<double> *best = nullptr;
        double best_len = std::numeric_limits<double>::infinity();
        TautSource source = TautSource::AStar;
        double len_a = -1.0;
        if (pull_impl(g, u.data(), n, w.taut_a, st, false, fast) == TautStatus::Ok)
        {
            best = &w.taut_a, best_len = len_a = length_of(w.taut_a);
            out.astar = best_len * resolution;
            if (fast != nullptr)
                w.ids_a = pull_work().positions.ids;  // (runs_of_map's, the corridor pulled)
        }
        const int64_t m = static_cast<int64_t>(paper.size() / 2);
        if (m >= 2)
        {
            const double pruned = length_of(paper);
            out.pruned = pruned * resolution;
            // the same homotopy word as the A* path: the same class, whose taut path is the A* pull
            // (the shortest path of a class is unique), so the pull is not repeated
            const bool same_class = best == &w.taut_a && paper[0] == u[0] && paper[1] == u[1] &&
                                    paper[2 * m - 2] == u[2 * n - 2] && paper[2 * m - 1] == u[2 * n - 1] &&
                                    ray_word(map, u.data(), n, w.word_a) &&
                                    ray_word(map, paper.data(), m, w.word_p) && w.word_a == w.word_p;
            if (same_class)
                out.paper = out.astar;  // (not shorter: the A* pull stays the best)
            else if (pull_impl(g, paper.data(), m, w.taut_p, st, false, fast) == TautStatus::Ok)
            {
                const double lp = length_of(w.taut_p);
                out.paper = lp * resolution;
                if (lp < best_len)  // ties go to the A* pull
                    best = &w.taut_p, best_len = lp, source = TautSource::Paper;
            }
            if (pruned < best_len)
                best = &paper, best_len = pruned, source = TautSource::Pruned;
        }
        if (best == nullptr)
            return TautStatus::Blocked;
        if (near)
        {  // another homotopy class: the corridor of a search with Euclidean lengths
            std::vector<double> &cand = w.cand;
            const Pt s{u[0], u[1]}, t{u[2 * n - 2], u[2 * n - 1]};
            int32_t rs = -1, rt = -1;
            const bool ends = run_at(map, s, rs) && run_at(map, t, rt);  // (the same for both searches)
            // the fast queue (flat while small) or the reference one (a lazy binary heap)
            auto search = [&](const Pt &from, const Pt &to, int32_t ra, int32_t rb) {
                return fast != nullptr ? run_search(map, w.run, w.run.queue, from, to, ra, rb)
                                       : run_search(map, w.run, w.run.heap, from, to, ra, rb);
            };
            // Exact funnels: s and t multiples of 1/2 and every coordinate below 2^16 (a search path's
            // ends on a grid of unit cells): the funnel's points are those halves and integer portal
            // ends, so its cross products (multiples of 1/4 below 2^34) and comparisons are exact,
            // and it gives the one shortest path through the portals with exact tests, from either
            // end (drop_straight then keeps exactly its bends: a cross product of halves is 0 or at
            // least 1/4, above 1e-12 la lb for lengths below 2^17). The pull of a corridor from t is
            // then, reversed, bit for bit its pull from s: a second search's corridor that is the
            // A* path's or the first search's, reversed, is not pulled again.
            auto half = [](double v) { return std::abs(v) < 65536.0 && 2.0 * v == floor_of(2.0 * v); };
            const bool exact = fast != nullptr && half(s.x) && half(s.y) && half(t.x) && half(t.y) &&
                               g.cols < 65536 && g.rows < 65536;
            double len_0 = -1.0;  // the first search's pull (-1: none)
            auto reversed_is = [&](const std::vector<int32_t> &ids) {
                return w.run.ids.size() == ids.size() && std::equal(w.run.ids.rbegin(), w.run.ids.rend(), ids.begin());
            };
            for (int dir = 0; ends && dir < RUN_SEARCHES; ++dir)
            {
                if (!(dir == 0 ? search(s, t, rs, rt) : search(t, s, rt, rs)))
                    continue;
                double same = -1.0;  // the length of this corridor's pull, known (-1: not known)
                if (dir == 0 && fast != nullptr && len_a >= 0.0 && w.run.ids == w.ids_a)
                    same = len_a;  // the A* path's corridor: the same portals from the same s to t
                else if (dir == 1 && exact && len_a >= 0.0 && reversed_is(w.ids_a))
                    same = len_a;
                else if (dir == 1 && exact && len_0 >= 0.0 && reversed_is(w.ids_0))
                    same = len_0;
                if (same >= 0.0)
                {  // the same pull as that candidate's (its length >= best_len: never kept), not repeated
                    out.runs = out.runs < 0 ? same * resolution : std::min(out.runs, same * resolution);
                    if (dir == 0)
                        w.ids_0 = w.run.ids, len_0 = same;
                    continue;
                }
                if (!(dir == 0 ? corridor_pull(w.run, s, t, cand) : corridor_pull(w.run, t, s, cand)))
                    continue;
                if (dir == 1)  // searched from the goal: reverse, ends exactly as given
                {
                    const size_t np = cand.size() / 2;
                    for (size_t i = 0; i < np / 2; ++i)
                        std::swap(cand[2 * i], cand[2 * (np - 1 - i)]), std::swap(cand[2 * i + 1], cand[2 * (np - 1 - i) + 1]);
                }
                const double len = length_of(cand);
                if (dir == 0 && exact)
                    w.ids_0 = w.run.ids, len_0 = len;
                out.runs = out.runs < 0 ? len * resolution : std::min(out.runs, len * resolution);
                if (len < best_len)
                {  // `cand` becomes the best; the buffer it replaces is the next candidate's
                    best->swap(cand);
                    best_len = len, source = TautSource::Runs;
                }
            }
        }
        // the winning pull checked segment by segment (the funnel's result over a free corridor is
        // free: this is the guard against numerical trouble; never seen failing): else the paper
        // path itself (its segments were checked by the pruning)
        if (best != &paper && !checked_free(g, *best))
        {
            if (m < 2)
                return TautStatus::Unchecked;
            best = &paper, source = TautSource::Pruned;
        }
        std::vector<double> &c = *best;
        if (near && source != TautSource::Pruned && max_flips > 0)
            out.flips = taut_flip_islands(g, map.labels.data(), map.boxes.data(), map.islands(), c, max_flips,
                                          map.hull_start.data(), map.hull.data(), fast);
        out.source = source;
        const size_t npts = c.size() / 2;
        out.path.resize(c.size());
        for (size_t i = 0; i < npts; ++i)  // grid_units_to_world
            out.path[2 * i] = c[2 * i] * resolution + ox, out.path[2 * i + 1] = c[2 * i + 1] * resolution + oy;
        // exactly the input's end points
        out.path[0] = world[0], out.path[1] = world[1];
        out.path[2 * npts - 2] = world[2 * n - 2], out.path[2 * npts - 1] = world[2 * n - 1];
        out.length = length_of(out.path);
        return TautStatus::Ok;
    }
}  // namespace oia
