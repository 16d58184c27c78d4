// polyanya.cpp
// ------------
// The navigation mesh of a grid and the interval search over it (see polyanya.h).

#include "polyanya.h"
#include "heap4.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <utility>

namespace oia
{
    // ------------------------------------------------------------------ the mesh
    void build_landmarks(NavMesh &m, int k);

    namespace
    {
        constexpr int CHORD_MAX_STEP = 8;  // staircase lines of direction (p, q), 1 <= p, q <= this
    }  // namespace

    NavMesh::NavMesh(const uint8_t *occ, int64_t c, int64_t r, int landmarks, bool pass_through, bool chords) : cols(c), rows(r)
    {
        auto is_free = [&](int64_t x, int64_t y) { return x >= 0 && y >= 0 && x < cols && y < rows && occ[y * cols + x] == 0; };
        cell_poly.assign(static_cast<size_t>(cols * rows), -1);
        auto unassigned = [&](int64_t x, int64_t y) { return is_free(x, y) && cell_poly[static_cast<size_t>(y * cols + x)] < 0; };

        // 1. rectangles: maximal horizontal runs, merged upwards with identical runs
        for (int64_t y = 0; y < rows; ++y)
            for (int64_t x = 0; x < cols; ++x)
            {
                if (!unassigned(x, y))
                    continue;
                // a maximal horizontal run, extended up while the row above has exactly the same run
                int64_t x1 = x;
                while (unassigned(x1 + 1, y))
                    ++x1;
                int64_t y1 = y;
                for (;;)
                {
                    bool ok = y1 + 1 < rows && !is_free(x - 1, y1 + 1) && !is_free(x1 + 1, y1 + 1);
                    for (int64_t xx = x; ok && xx <= x1; ++xx)
                        ok = unassigned(xx, y1 + 1);
                    if (!ok)
                        break;
                    ++y1;
                }
                const int32_t id = static_cast<int32_t>(px0.size());
                for (int64_t yy = y; yy <= y1; ++yy)
                    for (int64_t xx = x; xx <= x1; ++xx)
                        cell_poly[static_cast<size_t>(yy * cols + xx)] = id;
                px0.push_back(static_cast<int32_t>(x));
                py0.push_back(static_cast<int32_t>(y));
                px1.push_back(static_cast<int32_t>(x1 + 1));
                py1.push_back(static_cast<int32_t>(y1 + 1));
            }

        // 2. polygon boundaries: unit segments CCW, a vertex at every rectangle corner and
        //    wherever the label across (polygon id, -1 obstacle) changes
        auto label = [&](int64_t x, int64_t y) -> int32_t { return is_free(x, y) ? cell_poly[static_cast<size_t>(y * cols + x)] : -1; };
        std::vector<int32_t> vid(static_cast<size_t>((cols + 1) * (rows + 1)), -1);
        auto vertex = [&](int64_t x, int64_t y) {
            int32_t &v = vid[static_cast<size_t>(y * (cols + 1) + x)];
            if (v < 0)
            {
                v = static_cast<int32_t>(vx.size());
                vx.push_back(static_cast<int32_t>(x));
                vy.push_back(static_cast<int32_t>(y));
            }
            return v;
        };
        const int64_t np = polygons();
        pat.assign(1, 0);
        for (int64_t p = 0; p < np; ++p)
        {
            const int64_t x0 = px0[p], y0 = py0[p], x1 = px1[p], y1 = py1[p];
            int32_t prev = -2;
            auto seg = [&](int64_t sx, int64_t sy, int32_t lab, bool corner) {
                if (corner || lab != prev)
                {
                    pv.push_back(vertex(sx, sy));
                    pn.push_back(lab);
                }
                prev = lab;
            };
            for (int64_t x = x0; x < x1; ++x)
                seg(x, y0, label(x, y0 - 1), x == x0);
            for (int64_t y = y0; y < y1; ++y)
                seg(x1, y, label(x1, y), y == y0);
            for (int64_t x = x1; x > x0; --x)
                seg(x, y1, label(x - 1, y1), x == x1);
            for (int64_t y = y1; y > y0; --y)
                seg(x0, y, label(x0 - 1, y - 1), y == y1);
            pat.push_back(static_cast<int32_t>(pv.size()));
        }

        // 3. twins: the index of each shared edge in the neighbour's list
        ptwin.assign(pv.size(), -1);
        for (int64_t p = 0; p < np; ++p)
            for (int32_t i = pat[p]; i < pat[p + 1]; ++i)
            {
                const int32_t n = pn[i];
                if (n < 0)
                    continue;
                for (int32_t j = pat[n]; j < pat[n + 1]; ++j)
                    if (pn[j] == p)
                    {
                        ptwin[i] = j - pat[n];
                        break;
                    }
            }

        // 4. convex corners: exactly one blocked cell among the four around the point
        const int64_t nv = vertices();
        vquad.assign(static_cast<size_t>(nv), -1);
        for (int64_t v = 0; v < nv; ++v)
        {
            const int64_t x = vx[v], y = vy[v];
            int blocked = 0, code = -1;
            for (int q = 0; q < 4; ++q)
            {
                const int64_t cx = (q & 1) ? x : x - 1, cy = (q & 2) ? y : y - 1;
                if (!is_free(cx, cy))
                {
                    ++blocked;
                    code = q;
                }
            }
            if (blocked == 1)
                vquad[v] = static_cast<int8_t>(code);
            else if (blocked == 2 && !is_free(x - 1, y - 1) == !is_free(x, y))
                vquad[v] = -2;  // a pinch corner (two diagonally touching blocked cells): a blocked point
        }

        // 4a. staircase corners (see the header): the first line direction (p, q) (smallest boxes first)
        //     whose two boxes are closed on the wall side and hold no convex corner there
        vchord.assign(static_cast<size_t>(nv), -1);
        if (chords)
        {
            // a convex lattice point: exactly one blocked cell of the four (outside the grid: none)
            auto convex_at = [&](int64_t x, int64_t y) {
                return x >= 0 && y >= 0 && x <= cols && y <= rows &&
                       (!is_free(x - 1, y - 1) + !is_free(x, y - 1) + !is_free(x - 1, y) + !is_free(x, y)) == 1;
            };
            for (int64_t v = 0; v < nv; ++v)
            {
                const int qd = vquad[v];
                if (qd < 0)
                    continue;
                const int64_t x = vx[v], y = vy[v];
                // local (i, j) -> global: point (x + ex i, y + ey j); the blocked cell is local [0, 1] x [-1, 0]
                const int64_t ex = (qd & 1) ? 1 : -1, ey = (qd & 2) ? -1 : 1;
                auto cell_blocked = [&](int64_t i, int64_t j) {
                    return !is_free(ex > 0 ? x + i : x - i - 1, ey > 0 ? y + j : y - j - 1);
                };
                // col[p]: blocked cells (p, -1), (p, 0), ... in a row (up to q + 1 needed); row[q]: blocked
                // cells (0, -q - 1), (-1, -q - 1), ... in a row (up to p + 1 needed)
                // (computed when first needed: -1)
                int col[CHORD_MAX_STEP + 1], row[CHORD_MAX_STEP + 1];
                std::fill(col, col + CHORD_MAX_STEP + 1, -1);
                std::fill(row, row + CHORD_MAX_STEP + 1, -1);
                auto col_run = [&](int k) {
                    if (col[k] < 0)
                        for (col[k] = 0; col[k] <= CHORD_MAX_STEP && cell_blocked(k, col[k] - 1);)
                            ++col[k];
                    return col[k];
                };
                auto row_run = [&](int k) {
                    if (row[k] < 0)
                        for (row[k] = 0; row[k] <= CHORD_MAX_STEP && cell_blocked(-row[k], -k - 1);)
                            ++row[k];
                    return row[k];
                };
                // the direction (p, q) of the smallest box p q (of equal ones, the smallest p) that qualifies
                int bp = 0, bq = 0;
                for (int p = 1; p <= CHORD_MAX_STEP && (bp == 0 || p < bp * bq); ++p)
                {
                    // closed: the cells beyond the boxes' far sides on the wall side, (p, -1 .. q - 1) and
                    // (-p .. 0, -q - 1)
                    const int qmax = std::min(col_run(p) - 1, CHORD_MAX_STEP);
                    for (int q = 1; q <= qmax && (bp == 0 || p * q < bp * bq); ++q)
                    {
                        if (std::gcd(p, q) != 1 || row_run(q) < p + 1)
                            continue;
                        // no convex corner strictly on the wall side (q i - p j > 0) in either box
                        bool ok = true;
                        for (int64_t i = 0; ok && i <= p; ++i)
                            for (int64_t j = 0; ok && j <= q; ++j)
                                ok = !(q * i - p * j > 0 && convex_at(x + ex * i, y + ey * j));
                        for (int64_t i = -p; ok && i <= 0; ++i)
                            for (int64_t j = -q; ok && j <= 0; ++j)
                                ok = !(q * i - p * j > 0 && convex_at(x + ex * i, y + ey * j));
                        if (ok)
                        {
                            bp = p, bq = q;
                            break;  // (a larger q: a larger box)
                        }
                    }
                }
                if (bp > 0)
                {
                    vchord[v] = static_cast<int32_t>(vchord_box.size() / 4);
                    const int64_t ax = x - ex * bp, ay = y - ey * bq, bx = x + ex * bp, by = y + ey * bq;
                    vchord_box.insert(vchord_box.end(), {static_cast<int32_t>(std::min(ax, bx)), static_cast<int32_t>(std::min(ay, by)),
                                                         static_cast<int32_t>(std::max(ax, bx)), static_cast<int32_t>(std::max(ay, by))});
                }
            }
        }

        pvx.resize(pv.size());
        pvy.resize(pv.size());
        pvquad.resize(pv.size());
        for (size_t i = 0; i < pv.size(); ++i)
        {
            pvx[i] = vx[static_cast<size_t>(pv[i])];
            pvy[i] = vy[static_cast<size_t>(pv[i])];
            pvquad[i] = vquad[static_cast<size_t>(pv[i])];
        }

        // 4b. the sides of each rectangle: bottom edges first (CCW from (x0, y0)), then the right side
        pbot.assign(static_cast<size_t>(np), -1);
        for (int64_t p = 0; p < np; ++p)
        {
            const int32_t base = pat[p], n = pat[p + 1] - base;
            int32_t nb = 0;
            while (nb + 1 < n && vy[static_cast<size_t>(pv[base + nb + 1])] == py0[p])
                ++nb;
            // the vertex after the bottom side is (x1, y0); the right side runs up to (x1, y1) in one
            // edge and the left side (the last edge) down to (x0, y0) in one edge, neither with a neighbour
            const bool ok = nb >= 1 && nb + 2 < n && vx[static_cast<size_t>(pv[base + nb])] == px1[p] &&
                            vy[static_cast<size_t>(pv[base + nb + 1])] == py1[p] &&
                            vx[static_cast<size_t>(pv[base + nb + 1])] == px1[p] &&
                            vx[static_cast<size_t>(pv[base + n - 1])] == px0[p] && pn[base + nb] < 0 &&
                            pn[base + n - 1] < 0;
            if (ok)
                pbot[static_cast<size_t>(p)] = nb;
        }

        // 5. polygons around each vertex (CSR)
        vpoly_at.assign(static_cast<size_t>(nv + 1), 0);
        for (int32_t v : pv)
            ++vpoly_at[static_cast<size_t>(v + 1)];
        for (int64_t v = 0; v < nv; ++v)
            vpoly_at[v + 1] += vpoly_at[v];
        vpoly.assign(pv.size(), -1);
        std::vector<int32_t> fill(vpoly_at.begin(), vpoly_at.end() - 1);
        for (int64_t p = 0; p < np; ++p)
            for (int32_t i = pat[p]; i < pat[p + 1]; ++i)
                vpoly[static_cast<size_t>(fill[pv[i]]++)] = static_cast<int32_t>(p);

        // 6. connected components (across edges of positive length only)
        pcomp.assign(static_cast<size_t>(np), -1);
        std::vector<int32_t> stack;
        int32_t comp = 0;
        for (int64_t p = 0; p < np; ++p)
        {
            if (pcomp[p] >= 0)
                continue;
            pcomp[p] = comp;
            stack.assign(1, static_cast<int32_t>(p));
            while (!stack.empty())
            {
                const int32_t q = stack.back();
                stack.pop_back();
                for (int32_t i = pat[q]; i < pat[q + 1]; ++i)
                    if (pn[i] >= 0 && pcomp[pn[i]] < 0)
                    {
                        pcomp[pn[i]] = comp;
                        stack.push_back(pn[i]);
                    }
            }
            ++comp;
        }

        // 7. blocks (Tarjan's biconnected components, iterative) and the block-cut tree
        std::vector<int32_t> disc(static_cast<size_t>(np), -1), low(static_cast<size_t>(np), 0);
        std::vector<std::pair<int32_t, int32_t>> estack, member;  // (polygon, block) pairs
        struct Frame
        {
            int32_t u, parent, it;
        };
        std::vector<Frame> frames;
        int32_t clock = 0;
        for (int64_t root = 0; root < np; ++root)
        {
            if (disc[root] >= 0)
                continue;
            disc[root] = low[root] = clock++;
            frames.assign(1, Frame{static_cast<int32_t>(root), -1, pat[root]});
            bool any = false;
            while (!frames.empty())
            {
                Frame &f = frames.back();
                const int32_t u = f.u;
                if (f.it < pat[u + 1])
                {
                    const int32_t v = pn[f.it++];
                    if (v < 0 || v == f.parent)
                        continue;
                    if (disc[v] < 0)
                    {
                        any = true;
                        estack.emplace_back(u, v);
                        disc[v] = low[v] = clock++;
                        frames.push_back(Frame{v, u, pat[v]});
                    }
                    else if (disc[v] < disc[u])
                    {
                        estack.emplace_back(u, v);
                        low[u] = std::min(low[u], disc[v]);
                    }
                    continue;
                }
                const int32_t parent = f.parent;
                frames.pop_back();
                if (parent < 0)
                    continue;
                low[parent] = std::min(low[parent], low[u]);
                if (low[u] >= disc[parent])  // parent separates u's subtree: one block
                {
                    for (;;)
                    {
                        const std::pair<int32_t, int32_t> e = estack.back();
                        estack.pop_back();
                        member.emplace_back(e.first, nblocks);
                        member.emplace_back(e.second, nblocks);
                        if (e.first == parent && e.second == u)
                            break;
                    }
                    ++nblocks;
                }
            }
            if (!any)  // an isolated polygon is a block of its own
                member.emplace_back(static_cast<int32_t>(root), nblocks++);
        }
        std::sort(member.begin(), member.end());
        member.erase(std::unique(member.begin(), member.end()), member.end());
        pblock_at.assign(static_cast<size_t>(np + 1), 0);
        pblock.resize(member.size());
        for (size_t i = 0; i < member.size(); ++i)
        {
            ++pblock_at[static_cast<size_t>(member[i].first + 1)];
            pblock[i] = member[i].second;
        }
        for (int64_t q = 0; q < np; ++q)
            pblock_at[q + 1] += pblock_at[q];
        ptree.assign(static_cast<size_t>(np), -1);
        std::vector<std::vector<int32_t>> tadj(static_cast<size_t>(nblocks));
        for (int64_t q = 0; q < np; ++q)
        {
            if (pblock_at[q + 1] - pblock_at[q] == 1)
            {
                ptree[q] = pblock[pblock_at[q]];
                continue;
            }
            const int32_t node = static_cast<int32_t>(tadj.size());
            ptree[q] = node;
            tadj.emplace_back();
            for (int32_t i = pblock_at[q]; i < pblock_at[q + 1]; ++i)
            {
                tadj[static_cast<size_t>(node)].push_back(pblock[i]);
                tadj[static_cast<size_t>(pblock[i])].push_back(node);
            }
        }
        tparent.assign(tadj.size(), -2);
        tdepth.assign(tadj.size(), 0);
        std::vector<int32_t> queue;
        for (size_t r0 = 0; r0 < tadj.size(); ++r0)
        {
            if (tparent[r0] != -2)
                continue;
            tparent[r0] = -1;
            queue.assign(1, static_cast<int32_t>(r0));
            for (size_t h = 0; h < queue.size(); ++h)
            {
                const int32_t a = queue[h];
                for (int32_t b : tadj[static_cast<size_t>(a)])
                    if (tparent[static_cast<size_t>(b)] == -2)
                    {
                        tparent[static_cast<size_t>(b)] = a;
                        tdepth[static_cast<size_t>(b)] = tdepth[static_cast<size_t>(a)] + 1;
                        queue.push_back(b);
                    }
            }
        }
        psp.resize(static_cast<size_t>(np));
        for (int64_t q = 0; q < np; ++q)
            psp[static_cast<size_t>(q)] = {pat[q], pat[q + 1] - pat[q], pbot[static_cast<size_t>(q)], px0[q], px1[q], py0[q], py1[q],
                                           pblock_at[q + 1] - pblock_at[q] == 1 ? pblock[pblock_at[q]] : -1, {}};
        pfar_ends.assign(static_cast<size_t>(2 * np), {-1, -1, -1, -1});
        for (int64_t q = 0; q < np; ++q)
        {
            NavMesh::StripPoly &sp = psp[static_cast<size_t>(q)];
            for (int side = 0; side < 2; ++side)
            {
                const NavMesh::StripFar none = {0, 0, -1, -1};
                sp.far[side] = none;
                if (sp.nb < 0 || !pass_through)
                    continue;
                // the side's edges j (vertex j -> j + 1): bottom 0 .. nb - 1, top nb + 1 .. cnt - 2
                const int32_t j0 = side == 0 ? 0 : sp.nb + 1, j1 = side == 0 ? sp.nb : sp.cnt - 1;
                int portals = 0;
                int32_t jp = -1;
                for (int32_t j = j0; j < j1; ++j)
                {
                    const int32_t i = sp.base + j;
                    if (pn[i] < 0)
                        continue;
                    ++portals;
                    jp = j;
                    const int32_t a = vx[static_cast<size_t>(pv[i])], b = vx[static_cast<size_t>(pv[i + 1])];
                    const int32_t va = pv[i], vb = pv[i + 1];
                    sp.far[side] = {std::min(a, b), std::max(a, b), pn[i], ptwin[i]};
                    pfar_ends[static_cast<size_t>(2 * q + side)] = {a < b ? va : vb, a < b ? vb : va, vquad[static_cast<size_t>(a < b ? va : vb)],
                                                                    vquad[static_cast<size_t>(a < b ? vb : va)]};
                }
                // every other vertex of the side (j0 .. j1) is no convex corner (its ends are rectangle corners
                // beside a side wall, and the other vertices face obstacle edges: so in this mesh)
                bool others_plain = true;
                for (int32_t j = j0; j <= j1; ++j)
                    if (j != jp && j != jp + 1 && vquad[static_cast<size_t>(pv[sp.base + j])] >= 0)
                        others_plain = false;
                if (portals != 1 || !others_plain)
                    sp.far[side] = none;
            }
        }
        psv.resize(pv.size());
        for (size_t i = 0; i < pv.size(); ++i)
            psv[i] = {pvx[i], pv[i], pn[i], ptwin[i], pvquad[i]};
        if (landmarks > 0)
            build_landmarks(*this, landmarks);
    }

    int64_t NavMesh::corners() const
    {
        return static_cast<int64_t>(std::count_if(vquad.begin(), vquad.end(), [](int8_t q) { return q >= 0; }));
    }

    void NavMesh::locate(double x, double y, std::vector<int32_t> &out) const
    {
        const double fx = std::floor(x), fy = std::floor(y);
        const int64_t cx[2] = {static_cast<int64_t>(fx), static_cast<int64_t>(fx) - 1};
        const int64_t cy[2] = {static_cast<int64_t>(fy), static_cast<int64_t>(fy) - 1};
        const int nx = (x == fx) ? 2 : 1, ny = (y == fy) ? 2 : 1;
        for (int i = 0; i < nx; ++i)
            for (int j = 0; j < ny; ++j)
            {
                if (cx[i] < 0 || cy[j] < 0 || cx[i] >= cols || cy[j] >= rows)
                    continue;
                const int32_t p = cell_poly[static_cast<size_t>(cy[j] * cols + cx[i])];
                if (p >= 0 && std::find(out.begin(), out.end(), p) == out.end())
                    out.push_back(p);
            }
    }

    // ------------------------------------------------------------------ the search

    namespace
    {
        constexpr double EPS = 1e-9;  // cells: geometric tolerance
        constexpr double INF = std::numeric_limits<double>::infinity();

        double gtol(double g) { return 1e-9 + 1e-12 * g; }

        // intermediate pruning continues a single child at once unless its f exceeds the open list's
        // best by more than this (cells); then it is pushed (a chain past the optimum's f is wasted work)
        constexpr double CHAIN_SLACK = 2.0;
        // that test every CHAIN_CHECK + 1 steps of a chain (its f costs a square root or two and a division:
        // every 16th step measured faster than every 4th on Paris_1_1024, for a few % more steps)
        constexpr uint32_t CHAIN_CHECK = 15;

        inline double norm(double x, double y) { return std::sqrt(x * x + y * y); }

        /// The closed half-plane a x + b y + c >= 0, widened by EPS: at() is the signed distance
        /// times |(a, b)|, and a value v counts as inside when v >= -EPS |(a, b)|, i.e. v >= 0
        /// or v^2 <= tol2 = EPS^2 (a^2 + b^2) (no square root, no division).
        struct Half
        {
            double a = 0, b = 0, c = 0, tol2 = EPS * EPS;
            double at(double x, double y) const { return a * x + b * y + c; }
            bool in(double v) const { return v >= 0.0 || v * v <= tol2; }
            bool contains(double x, double y) const { return in(at(x, y)); }
        };

        /// s * cross(d, X - o) >= 0: left of the line o + t d for s = +1, right for s = -1
        Half half(double ox, double oy, double dx, double dy, double s)
        {
            return {-s * dy, s * dx, s * (dy * ox - dx * oy), EPS * EPS * (dx * dx + dy * dy)};
        }

        enum class Kind : uint8_t
        {
            Interval,
            Turn,
            Goal
        };

        struct Rec  // a root: the start or a corner the path bends at
        {
            double x, y, g;
            int32_t vertex, parent;
            double h;  // lower bound of the root's distance to the goal (landmarks), 0 if none
        };

        struct Node
        {
            double g;      // g of the root (Interval), of the corner (Turn), of the whole path (Goal)
            int32_t rec;   // root record (Interval, Goal); the parent record (Turn)
            int32_t poly;  // polygon beyond the interval (Interval)
            int32_t entry; // local index of the interval's edge in poly (Interval); vertex (Turn)
            Kind kind;
            double lx, ly, rx, ry;  // interval ends: left and right seen from the root

            // built in place, field by field (a node assembled on the stack and then copied with wide
            // moves stalls on store forwarding: measured 8% of the strip step)
            Node() {}
            Node(double g_, int32_t rec_, int32_t poly_, int32_t entry_, Kind kind_, double lx_, double ly_, double rx_,
                 double ry_)
              : g(g_), rec(rec_), poly(poly_), entry(entry_), kind(kind_), lx(lx_), ly(ly_), rx(rx_), ry(ry_)
            {
            }
            void copy(const Node &o)
            {
                g = o.g, rec = o.rec, poly = o.poly, entry = o.entry, kind = o.kind;
                lx = o.lx, ly = o.ly, rx = o.rx, ry = o.ry;
            }
        };

        struct StripRange  // where the cone of an interval entering a strip meets the far side
        {
            bool up;  // entered through the bottom side
            double yf, lo, hi;
        };

        struct Open
        {
            double f, g;
            int32_t node;
            bool operator<(const Open &o) const { return f > o.f || (f == o.f && g < o.g); }  // min-heap on f, deeper first
        };

        struct VertexState  // per-vertex search state, valid when stamp == the workspace's generation
        {
            double best;    // best g at the corner pushed so far
            double done_g;  // best g of a turn expanded at the corner
            uint32_t stamp;
        };

        // One per thread, reused by the queries of that thread (generation stamps: O(1) reset).
        struct Workspace
        {
            std::vector<VertexState> vs;
            std::vector<uint32_t> tree_mark;  // block-cut tree nodes on the start-goal path (== generation)
            uint32_t generation = 0;
            std::vector<Rec> recs;
            std::vector<Node> nodes;
            std::vector<Open> open;
            std::vector<Node> kids;                // children of the expansion under way
            std::vector<Node> turn_kids;           // children of a turn's fans
            std::vector<int32_t> start_polys, goal_polys;

            void begin(size_t vertices, size_t tree_nodes)
            {
                if (vs.size() < vertices)
                    vs.resize(vertices, VertexState{INF, INF, 0});
                if (tree_mark.size() < tree_nodes)
                    tree_mark.resize(tree_nodes, 0);
                if (++generation == 0)  // wrapped: invalidate every stamp
                {
                    for (VertexState &v : vs)
                        v.stamp = 0;
                    std::fill(tree_mark.begin(), tree_mark.end(), 0u);
                    generation = 1;
                }
                recs.clear();
                nodes.clear();
                open.clear();
                kids.clear();
            }

            VertexState &at(int32_t v)
            {
                VertexState &s = vs[static_cast<size_t>(v)];
                if (s.stamp != generation)
                    s = VertexState{INF, INF, generation};
                return s;
            }
        };

        class Search
        {
          public:
            Search(const NavMesh &m, Workspace &ws, double sx, double sy, double tx, double ty,
                   double *dist = nullptr)
              : m_(m), sx_(sx), sy_(sy), tx_(tx), ty_(ty), ws_(ws), recs_(ws.recs), nodes_(ws.nodes), open_(ws.open), kids_(ws.kids),
                dist_(dist)
            {
                ws_.begin(static_cast<size_t>(m.vertices()), m.tparent.size());
            }

            MeshPath run()
            {
                MeshPath out;
                std::vector<int32_t> &sp = ws_.start_polys, &tp = ws_.goal_polys;
                sp.clear();
                tp.clear();
                m_.locate(sx_, sy_, sp);
                if (dist_)
                {
                    recs_.push_back({sx_, sy_, 0.0, -1, -1, 0.0});
                    for (int32_t p : sp)
                        fan(p, 0, nullptr, 0, -1);
                    loop();
                    return out;
                }
                m_.locate(tx_, ty_, tp);
                if (sp.empty() || tp.empty() || m_.pcomp[sp[0]] != m_.pcomp[tp[0]])
                    return out;
                for (int32_t p : sp)
                    if (std::find(tp.begin(), tp.end(), p) != tp.end())  // one convex polygon holds both
                        return finish(out, -1, 0.0, true);
                for (int32_t a : sp)
                    for (int32_t b : tp)
                        mark_tree_path(m_.ptree[static_cast<size_t>(a)], m_.ptree[static_cast<size_t>(b)]);
                goal_bounds(tp[0]);
                recs_.push_back({sx_, sy_, 0.0, -1, -1, 0.0});
                for (int32_t p : sp)
                    fan(p, 0, nullptr, 0, -1);
                return loop();
            }

            MeshPath loop()
            {
                MeshPath out;
                while (!open_.empty())
                {
                    const Open top = heap_pop();
                    Node n;  // field by field (a node pushed just before is still in the store buffer)
                    n.copy(nodes_[static_cast<size_t>(top.node)]);
                    if (n.kind == Kind::Goal)
                    {
                        out.expanded = expanded_;
                        return finish(out, n.rec, n.g, false);
                    }
                    if (n.kind == Kind::Turn)
                        expand_turn(n);
                    else
                        expand_interval(n);
                }
                out.expanded = expanded_;
                out.generated = generated_;
                out.turns = turns_;
                return out;
            }

          private:
            const NavMesh &m_;
            double sx_, sy_, tx_, ty_;
            Workspace &ws_;
            std::vector<Rec> &recs_;
            std::vector<Node> &nodes_;
            std::vector<Open> &open_;  // a 4-ary heap (heap_push / heap_pop), the best at the front

            // the open list: a 4-ary min-heap on (f, deeper first) (heap4.h; Open's < is "pops later")
            void heap_push(const Open &e) { heap4_push(open_, e, std::less<Open>()); }
            Open heap_pop() { return heap4_pop(open_, std::less<Open>()); }

            std::vector<Node> &kids_;  // interval children of the expansion under way
            double *dist_ = nullptr;   // one-to-all mode (no goal): distances to the vertices
            double tlo_[NavMesh::MAX_LANDMARKS], thi_[NavMesh::MAX_LANDMARKS];  // bounds of the goal's distance to each landmark
            int nl_ = 0;

            void goal_bounds(int32_t p)
            {
                nl_ = m_.nland;
                for (int l = 0; l < nl_; ++l)
                {
                    double lo = -INF, hi = INF;
                    for (int32_t i = m_.pat[p]; i < m_.pat[p + 1]; ++i)
                    {
                        // a pinch corner is no free point (its distance may come from the other side)
                        if (m_.pvquad[i] == -2)
                            continue;
                        const double dv = m_.land_d[static_cast<size_t>(m_.pv[i]) * static_cast<size_t>(nl_) + static_cast<size_t>(l)], e = norm(m_.pvx[i] - tx_, m_.pvy[i] - ty_);
                        lo = std::max(lo, dv - e);
                        hi = std::min(hi, dv + e);
                    }
                    tlo_[l] = lo, thi_[l] = hi;
                }
            }

            // a lower bound of corner v's distance to the goal (the landmarks' triangle inequalities)
            double lower(int32_t v) const
            {
                double h = 0.0;
                const double *d = m_.land_d.data() + static_cast<size_t>(v) * static_cast<size_t>(nl_);
                for (int l = 0; l < nl_; ++l)
                {
                    const double dv = d[l];
                    if (dv == INF || thi_[l] == INF)
                        continue;
                    h = std::max(h, std::max(dv - thi_[l], tlo_[l] - dv));
                }
                return h - 1e-7 * (1.0 + h);
            }

            void record(int32_t v, double d)
            {
                double &x = dist_[static_cast<size_t>(v)];
                x = std::min(x, d);
            }
            double upper_ = INF;       // length of the best goal candidate pushed so far
            int64_t expanded_ = 0, generated_ = 0, turns_ = 0;

            MeshPath &finish(MeshPath &out, int32_t rec, double length, bool direct)
            {
                out.found = true;
                out.generated = generated_;
                out.turns = turns_;
                std::vector<double> rev = {ty_, tx_};  // built backwards: y before x
                if (direct)
                    length = norm(tx_ - sx_, ty_ - sy_);
                for (int32_t r = rec; r >= 0; r = recs_[static_cast<size_t>(r)].parent)
                {
                    rev.push_back(recs_[static_cast<size_t>(r)].y);
                    rev.push_back(recs_[static_cast<size_t>(r)].x);
                }
                if (direct)
                {
                    rev.push_back(sy_);
                    rev.push_back(sx_);
                }
                out.path.assign(rev.rbegin(), rev.rend());
                // drop the corners passed straight (a turn's sector includes the straight continuation)
                std::vector<double> &P = out.path;
                size_t k = 2;  // points kept, as x, y pairs
                for (size_t i = 2; i + 2 < P.size(); i += 2)
                {
                    const double ax = P[i] - P[k - 2], ay = P[i + 1] - P[k - 1];
                    const double bx = P[i + 2] - P[i], by = P[i + 3] - P[i + 1];
                    const double cr = ax * by - ay * bx, dot = ax * bx + ay * by;
                    if (std::fabs(cr) <= EPS * norm(ax, ay) * norm(bx, by) && dot > 0)
                        continue;
                    P[k] = P[i], P[k + 1] = P[i + 1];
                    k += 2;
                }
                P[k] = P[P.size() - 2], P[k + 1] = P[P.size() - 1];
                P.resize(k + 2);
                out.length = length;
                return out;
            }

            void mark_tree_path(int32_t a, int32_t b)
            {
                const uint32_t gen = ws_.generation;
                while (a != b)
                {
                    if (m_.tdepth[static_cast<size_t>(a)] < m_.tdepth[static_cast<size_t>(b)])
                        std::swap(a, b);
                    ws_.tree_mark[static_cast<size_t>(a)] = gen;
                    a = m_.tparent[static_cast<size_t>(a)];
                }
                ws_.tree_mark[static_cast<size_t>(a)] = gen;
            }

            // false for a polygon off the start-goal path of the block-cut tree (never on an optimal path)
            bool allowed(int32_t p) const
            {
                if (dist_)
                    return true;
                for (int32_t i = m_.pblock_at[static_cast<size_t>(p)]; i < m_.pblock_at[static_cast<size_t>(p) + 1]; ++i)
                    if (ws_.tree_mark[static_cast<size_t>(m_.pblock[static_cast<size_t>(i)])] == ws_.generation)
                        return true;
                return false;
            }

            // allowed(p), first through the polygon's single block (most polygons have one)
            bool allowed_fast(int32_t p) const
            {
                const int32_t b = m_.psp[static_cast<size_t>(p)].block;
                if (dist_)
                    return true;
                return b >= 0 ? ws_.tree_mark[static_cast<size_t>(b)] == ws_.generation : allowed(p);
            }

            bool goal_in(int32_t p) const
            {
                if (dist_)
                    return false;
                return tx_ >= m_.px0[p] - EPS && tx_ <= m_.px1[p] + EPS && ty_ >= m_.py0[p] - EPS && ty_ <= m_.py1[p] + EPS;
            }

            void push(double f, double g, int32_t rec, int32_t poly, int32_t entry, Kind kind, double lx, double ly,
                      double rx, double ry)
            {
                if (kind == Kind::Goal)
                    upper_ = std::min(upper_, f);
                else if (f > upper_)
                    return;  // a goal candidate at most as long is on the open list already
                nodes_.emplace_back(g, rec, poly, entry, kind, lx, ly, rx, ry);
                heap_push({f, g, static_cast<int32_t>(nodes_.size() - 1)});
                ++generated_;
            }

            void push_goal(int32_t rec, double g) { push(g, g, rec, -1, -1, Kind::Goal, 0, 0, 0, 0); }

            // the exact lower bound of root -> [L, R] -> goal (goal reflected to the far side)
            double heuristic(double rx, double ry, double lx, double ly, double qx, double qy, bool horizontal) const
            {
                // work in (u, w): u along the edge, w across it
                double ru = rx, rw = ry, lu = lx, qu = qx, tu = tx_, tw = ty_, c = ly;
                if (!horizontal)
                {
                    ru = ry, rw = rx, lu = ly, qu = qy, tu = ty_, tw = tx_, c = lx;
                }
                if (dist_)
                {
                    const double lo = std::min(lu, qu), hi = std::max(lu, qu);
                    const double u = std::clamp(ru, lo, hi);
                    return norm(u - ru, c - rw);
                }
                if ((rw - c) * (tw - c) > 0)
                    tw = 2 * c - tw;
                const double lo = std::min(lu, qu), hi = std::max(lu, qu);
                const double ui = ru + (c - rw) * (tu - ru) / (tw - rw);
                if (ui >= lo - EPS && ui <= hi + EPS)
                    return norm(tu - ru, tw - rw);
                // the length through a point of the line is convex along it, least at ui: the end nearer ui
                const double e = ui < lo ? lo : hi;
                return norm(e - ru, c - rw) + norm(tu - e, tw - c);
            }

            void push_interval(int32_t rec, int32_t poly, int32_t entry, double lx, double ly, double rx, double ry)
            {
                push(interval_f(rec, lx, ly, rx, ry), recs_[static_cast<size_t>(rec)].g, rec, poly, entry, Kind::Interval, lx,
                     ly, rx, ry);
            }

            double interval_f(int32_t rec, double lx, double ly, double rx, double ry) const
            {
                const Rec &r = recs_[static_cast<size_t>(rec)];
                const bool horizontal = ly == ry;
                return r.g + std::max(r.h, heuristic(r.x, r.y, lx, ly, rx, ry, horizontal));
            }

            // a turn at corner v = (wx, wy) (blocked-cell quadrant code q) reached straight from rec
            void push_turn(int32_t v, double wx, double wy, int q, int32_t rec)
            {
                const Rec &r = recs_[static_cast<size_t>(rec)];
                const double sx = (q & 1) ? 1.0 : -1.0, sy = (q & 2) ? 1.0 : -1.0;
                const double dx = wx - r.x, dy = wy - r.y;
                if (dx * sx >= -EPS && dy * sy >= -EPS)  // the straight continuation enters the blocked cell
                    return;                              // (or v is the root itself)
                if (!dist_ && m_.vchord[static_cast<size_t>(v)] >= 0 && !ends_near(m_.vchord[static_cast<size_t>(v)]))
                    return;  // a staircase corner: no shortest path between the ends bends there
                VertexState &st = ws_.at(v);
                const double g = r.g + norm(dx, dy);
                if (st.best != INF && g >= st.best - gtol(st.best))
                    return;  // reached as short (a tie: see the header) or shorter before
                st.best = g;
                const double h = dist_ ? 0.0 : lower(v);  // lx: the landmark bound (the root's h once expanded)
                // a turn carries the corner's coordinates and quadrant (ly, rx, ry): no vertex look-ups to expand it
                push(dist_ ? g : g + std::max(norm(tx_ - wx, ty_ - wy), h), g, rec, -1, v, Kind::Turn, h, wx, wy,
                     static_cast<double>(q));
            }

            // the start or the goal in staircase corner box k (closed, widened by EPS)
            bool ends_near(int32_t k) const
            {
                const int32_t *b = m_.vchord_box.data() + 4 * static_cast<size_t>(k);
                auto in = [&](double x, double y) { return x >= b[0] - EPS && x <= b[2] + EPS && y >= b[1] - EPS && y <= b[3] + EPS; };
                return in(sx_, sy_) || in(tx_, ty_);
            }

            static bool collinear(double x, double y, double ax, double ay, double /*bx*/, double by)
            {
                return ay == by ? std::fabs(y - ay) <= EPS : std::fabs(x - ax) <= EPS;
            }

            // clip the edge a -> b to the half-planes; false when less than EPS long remains
            static bool clip(const Half *hs, int nh, double ax, double ay, double bx, double by, double &t0,
                             double &t1)
            {
                t0 = 0.0, t1 = 1.0;
                for (int i = 0; i < nh; ++i)
                {
                    const double fa = hs[i].at(ax, ay), fb = hs[i].at(bx, by);
                    const bool ina = hs[i].in(fa), inb = hs[i].in(fb);
                    if (ina && inb)
                        continue;
                    if (!ina && !inb)
                        return false;
                    const double tc = fa / (fa - fb);
                    if (!ina)
                        t0 = std::max(t0, tc);
                    else
                        t1 = std::min(t1, tc);
                }
                const double len = std::fabs(bx - ax) + std::fabs(by - ay);  // axis-aligned
                if ((t1 - t0) * len < EPS)
                    return false;
                if (t0 * len < EPS)
                    t0 = 0.0;
                if ((1.0 - t1) * len < EPS)
                    t1 = 1.0;
                return true;
            }

            // children of polygon p's edge j (a -> b) clipped to [t0, t1], rooted at rec
            void child(int32_t rec, int32_t p, int32_t j, double t0, double t1)
            {
                const int32_t base = m_.pat[p], n = m_.pat[p + 1] - base, j1 = j + 1 == n ? 0 : j + 1;
                const double ax = m_.pvx[base + j], ay = m_.pvy[base + j], bx = m_.pvx[base + j1], by = m_.pvy[base + j1];
                const double rx = t0 == 0.0 ? ax : ax + t0 * (bx - ax), ry = t0 == 0.0 ? ay : ay + t0 * (by - ay);
                const double lx = t1 == 1.0 ? bx : ax + t1 * (bx - ax), ly = t1 == 1.0 ? by : ay + t1 * (by - ay);
                if (allowed(m_.pn[base + j]))
                    kids_.emplace_back(recs_[static_cast<size_t>(rec)].g, rec, m_.pn[base + j], m_.ptwin[base + j],
                                       Kind::Interval, lx, ly, rx, ry);
            }

            void push_kids()
            {
                for (const Node &k : kids_)
                    push_interval(k.rec, k.poly, k.entry, k.lx, k.ly, k.rx, k.ry);
                kids_.clear();
            }

            // intervals rooted at rec (at point (ux, uy), corner id uv or -1) over all of polygon p
            // that lie in the half-planes hs (the taut sector; none for the start)
            void fan(int32_t p, int32_t rec, const Half *hs, int nh, int32_t uv)
            {
                if (nh > 0 && !dist_ && m_.pbot[static_cast<size_t>(p)] >= 0)
                    return strip_fan(p, rec, hs, nh, uv);
                const Rec &r = recs_[static_cast<size_t>(rec)];  // (nothing here appends to recs_)
                if (goal_in(p))
                    push_goal(rec, r.g + norm(tx_ - r.x, ty_ - r.y));
                const int32_t base = m_.pat[p], n = m_.pat[p + 1] - base;
                for (int32_t i = 0; i < n; ++i)
                {
                    const int q = m_.pvquad[base + i];
                    const int32_t w = m_.pv[base + i];
                    if ((q < 0 && !dist_) || w == uv)
                        continue;
                    const double wx = m_.pvx[base + i], wy = m_.pvy[base + i];
                    bool in = true;
                    for (int h = 0; h < nh && in; ++h)
                        in = hs[h].contains(wx, wy);
                    if (dist_ && in)
                        record(w, r.g + norm(wx - r.x, wy - r.y));
                    if (q < 0)
                        continue;
                    if (in)
                        push_turn(w, wx, wy, q, rec);
                }
                for (int32_t j = 0; j < n; ++j)
                {
                    if (m_.pn[base + j] < 0)
                        continue;
                    const int32_t a = m_.pv[base + j], b = m_.pv[base + (j + 1) % n];
                    const double ax = m_.vx[a], ay = m_.vy[a], bx = m_.vx[b], by = m_.vy[b];
                    if (collinear(r.x, r.y, ax, ay, bx, by))
                        continue;
                    double t0, t1;
                    if (clip(hs, nh, ax, ay, bx, by, t0, t1))
                        child(rec, p, j, t0, t1);
                }
                if (nh == 0 || dist_)
                    push_kids();  // (a turn's fan leaves its children to expand_turn)
            }

            // fan over a rectangle with neighbours above and below only, from its vertex (r.x, r.y) (on
            // its bottom or top side): the children lie on the other side, clipped to the x-range the
            // half-planes leave of that line (the same nodes as the general fan)
            void strip_fan(int32_t p, int32_t rec, const Half *hs, int nh, int32_t uv)
            {
                const Rec &r = recs_[static_cast<size_t>(rec)];  // (nothing here appends to recs_)
                const NavMesh::StripPoly &sp = m_.psp[static_cast<size_t>(p)];
                if (tx_ >= sp.x0 - EPS && tx_ <= sp.x1 + EPS && ty_ >= sp.y0 - EPS && ty_ <= sp.y1 + EPS)
                    push_goal(rec, r.g + norm(tx_ - r.x, ty_ - r.y));
                const NavMesh::StripVertex *sv = m_.psv.data() + sp.base;
                const double y0 = sp.y0, y1 = sp.y1;
                for (int32_t i = 0; i < sp.cnt; ++i)
                {
                    if (sv[i].quad < 0 || sv[i].v == uv)
                        continue;
                    const double wx = sv[i].x, wy = i <= sp.nb ? y0 : y1;
                    bool in = true;
                    for (int h = 0; h < nh && in; ++h)
                        in = hs[h].contains(wx, wy);
                    if (in)
                        push_turn(sv[i].v, wx, wy, sv[i].quad, rec);
                }
                // the far side: the one the root is not on
                const bool up = r.y == y0;
                const double yf = up ? y1 : y0;
                double lo = -INF, hi = INF;
                for (int h = 0; h < nh; ++h)
                {
                    // a x + b yf + c >= 0 on the line y = yf: clipped where the line crosses the boundary
                    // (as clip(): the tolerance decides what is in, it does not widen)
                    const double rest = hs[h].b * yf + hs[h].c;
                    if (hs[h].a > 0)
                        lo = std::max(lo, -rest / hs[h].a);
                    else if (hs[h].a < 0)
                        hi = std::min(hi, -rest / hs[h].a);
                    else if (!hs[h].in(rest))
                        return;
                }
                const int32_t v0 = up ? sp.nb + 1 : 0, v1 = up ? sp.cnt - 1 : sp.nb;
                clipped_portals(sv, v0, v1, up, lo, hi, [&](int32_t next, int32_t twin, double lx, double rx) {
                    kids_.emplace_back(r.g, rec, next, twin, Kind::Interval, lx, yf, rx, yf);  // to expand_turn
                });
            }

            void expand_turn(const Node &n)
            {
                const int32_t v = n.entry;
                const size_t vs = static_cast<size_t>(v);
                VertexState &st = ws_.at(v);
                if (n.g > st.best + gtol(st.best))
                    return;  // reached better since
                if (n.g >= st.done_g - gtol(n.g))
                    return;  // a turn as short was expanded here already (a tie adds nothing: see the header)
                const Rec parent = recs_[static_cast<size_t>(n.rec)];
                const double ux = n.ly, uy = n.rx;
                const int q = static_cast<int>(n.ry);
                const double sx = (q & 1) ? 1.0 : -1.0, sy = (q & 2) ? 1.0 : -1.0;
                const double dx = ux - parent.x, dy = uy - parent.y;
                const double cr = dx * sy - dy * sx;  // cross(d, blocked-cell direction)
                if (cr == 0.0)
                    return;
                const double side = cr > 0 ? 1.0 : -1.0;
                st.done_g = n.g;
                ++expanded_;
                ++turns_;
                Half hs[2];
                hs[0] = half(ux, uy, dx, dy, side);
                // the blocked cell's face met first when turning from d towards the cell: the face e
                // from which the same turn enters the cell, side * cross(e, (sx, sy)) > 0; for the
                // horizontal face (sx, 0) that cross is sx sy, for the vertical one -sx sy
                if (side * sx * sy > 0)
                    hs[1] = {0.0, -sy, sy * uy, EPS * EPS};  // horizontal face: stay on the side (y - uy) sy <= 0
                else
                    hs[1] = {-sx, 0.0, sx * ux, EPS * EPS};  // vertical face: (x - ux) sx <= 0
                recs_.push_back({ux, uy, n.g, v, n.rec, std::max(n.lx, 0.0)});
                const int32_t rec = static_cast<int32_t>(recs_.size() - 1);
                for (int32_t i = m_.vpoly_at[vs]; i < m_.vpoly_at[vs + 1]; ++i)
                    if (allowed_fast(m_.vpoly[static_cast<size_t>(i)]))
                        fan(m_.vpoly[static_cast<size_t>(i)], rec, hs, 2, v);
                if (dist_)
                    return;  // (the one-to-all fans push their children)
                // the fans' children: expanded at once while among the cheapest (as a chain's next step: no
                // open-list traffic), else pushed
                std::vector<Node> &tk = ws_.turn_kids;
                tk.swap(kids_);
                for (const Node &c : tk)
                {
                    const double f = interval_f(c.rec, c.lx, c.ly, c.rx, c.ry);
                    if (f > upper_)
                        continue;  // (as push: a goal candidate at most as long is on the open list)
                    if (open_.empty() || f <= open_.front().f + CHAIN_SLACK)
                        expand_interval(c);
                    else
                        push(f, c.g, c.rec, c.poly, c.entry, Kind::Interval, c.lx, c.ly, c.rx, c.ry);
                }
                tk.clear();
            }

            // Expands n; a single interval child is expanded at once, without the open list
            // (Polyanya's intermediate pruning: chains of thin polygons cost no heap operations).
            void expand_interval(const Node &n0)
            {
                Node n;
                n.copy(n0);
                const Rec r = recs_[static_cast<size_t>(n.rec)];
                if (r.vertex >= 0 && r.g > ws_.at(r.vertex).best + gtol(r.g))
                    return;  // the root was reached better since
                for (uint32_t chain = 0;;)
                {
                    ++expanded_;
                    const NavMesh::StripPoly &sp = m_.psp[static_cast<size_t>(n.poly)];
                    if (sp.nb >= 0)
                    {
                        const StripRange sr = strip_range(n, r, sp);
                        const Single one = strip_single(n, sp, sr);
                        if (one == Single::None)
                            break;
                        if (one == Single::Child)  // n is now its only child
                        {
                            if ((++chain & CHAIN_CHECK) == 0 && !open_.empty() &&
                                interval_f(n.rec, n.lx, n.ly, n.rx, n.ry) > open_.front().f + CHAIN_SLACK)
                            {
                                kids_.emplace_back(n.g, n.rec, n.poly, n.entry, Kind::Interval, n.lx, n.ly, n.rx, n.ry);
                                break;
                            }
                            continue;
                        }
                        strip_step(n, r, sp, sr);
                    }
                    else
                        general_step(n, r);
                    if (kids_.size() != 1)
                        break;
                    if ((++chain & CHAIN_CHECK) == 0 && !open_.empty())  // every 16th step (f grows slowly along a chain)
                    {
                        const Node &c = kids_.back();
                        if (interval_f(c.rec, c.lx, c.ly, c.rx, c.ry) > open_.front().f + CHAIN_SLACK)
                            break;  // clearly no longer among the cheapest: onto the open list
                    }
                    // field by field (the child was just stored so: wide moves would stall on store forwarding)
                    const Node &c = kids_.back();
                    n.rec = c.rec, n.poly = c.poly, n.entry = c.entry, n.lx = c.lx, n.ly = c.ly, n.rx = c.rx, n.ry = c.ry;
                    kids_.clear();
                }
                push_kids();
            }

            // The strip step of interval n through strip sp (its cone meets the far side in sr) when its only
            // node is one interval on the far side's single portal, strictly inside it (see the header): n
            // becomes that interval and true; false (n unchanged) otherwise, or when the goal may lie in the
            // strip. The one-to-all mode too: no vertex of the far side is in the range, none to record.
            enum class Single : uint8_t
            {
                No,     // not this case: the full strip step
                Child,  // n is now its only child
                None    // no child
            };
            Single strip_single(Node &n, const NavMesh::StripPoly &sp, const StripRange &sr)
            {
                const bool up = sr.up;
                const NavMesh::StripFar &fa = sp.far[up ? 1 : 0];
                if (fa.next < 0)
                    return Single::No;
                const double yf = sr.yf, lo = sr.lo, hi = sr.hi, e0 = fa.e0, e1 = fa.e1;
                const bool goal = !dist_ && ty_ >= sp.y0 - EPS && ty_ <= sp.y1 + EPS && tx_ >= sp.x0 - EPS && tx_ <= sp.x1 + EPS;
                double c0 = lo, c1 = hi;
                if (!(lo > e0 + EPS && hi < e1 - EPS && hi - lo >= EPS))
                {
                    // the range reaches a portal's end or is too short: turns at the ends in range (in the side's
                    // vertex order: the top runs to -x), then the portal clipped to the range (as clipped_portals)
                    if (dist_ || goal)
                        return Single::No;  // (the one-to-all mode records every vertex in range)
                    const bool in0 = !(e0 < lo - EPS || e0 > hi + EPS), in1 = !(e1 < lo - EPS || e1 > hi + EPS);
                    if (in0 || in1)
                    {
                        const NavMesh::StripFarEnds &f = m_.pfar_ends[2 * static_cast<size_t>(n.poly) + (up ? 1 : 0)];
                        if (up)
                        {
                            if (in1 && f.q1 >= 0)
                                push_turn(f.v1, e1, yf, f.q1, n.rec);
                            if (in0 && f.q0 >= 0)
                                push_turn(f.v0, e0, yf, f.q0, n.rec);
                        }
                        else
                        {
                            if (in0 && f.q0 >= 0)
                                push_turn(f.v0, e0, yf, f.q0, n.rec);
                            if (in1 && f.q1 >= 0)
                                push_turn(f.v1, e1, yf, f.q1, n.rec);
                        }
                    }
                    c0 = std::max(e0, lo), c1 = std::min(e1, hi);
                    if (c1 - c0 < EPS)
                        return Single::None;
                    if (c0 - e0 < EPS)
                        c0 = e0;
                    if (e1 - c1 < EPS)
                        c1 = e1;
                }
                else if (goal)
                    return Single::No;
                const int32_t next = fa.next;
                if (!allowed_fast(next))
                    return Single::None;
                n.poly = next;
                n.entry = fa.twin;
                n.lx = up ? c0 : c1;
                n.rx = up ? c1 : c0;
                n.ly = n.ry = yf;
                return Single::Child;
            }

            // The expansion of interval n (root r) through a rectangle whose only neighbours lie on its
            // bottom and top sides (every polygon of this mesh): the cone enters through one side and
            // leaves through the other (or the side walls), so its part on the far side is the x-range
            // [lo, hi] where its rays meet that line; the far side's convex corners in the range become
            // turns, its portals clipped to the range the children. The same nodes as general_step
            // (which tests every vertex and edge against the cone's half-planes), without the half-planes.
            StripRange strip_range(const Node &n, const Rec &r, const NavMesh::StripPoly &sp) const
            {
                const bool up = n.entry < sp.nb;
                const double ye = up ? sp.y0 : sp.y1, yf = up ? sp.y1 : sp.y0;
                const double t = (yf - r.y) / (ye - r.y);  // the root is never on the entry line
                const double xa = r.x + t * (n.lx - r.x), xb = r.x + t * (n.rx - r.x);
                return {up, yf, std::min(xa, xb), std::max(xa, xb)};
            }

            void strip_step(const Node &n, const Rec &r, const NavMesh::StripPoly &sp, const StripRange &sr)
            {
                const int32_t nb = sp.nb, cnt = sp.cnt;
                const bool up = sr.up;
                const double yf = sr.yf, lo = sr.lo, hi = sr.hi;
                if (!dist_ && tx_ >= sp.x0 - EPS && tx_ <= sp.x1 + EPS && ty_ >= sp.y0 - EPS && ty_ <= sp.y1 + EPS)
                {
                    const Half cone[2] = {half(r.x, r.y, n.lx - r.x, n.ly - r.y, -1.0),
                                          half(r.x, r.y, n.rx - r.x, n.ry - r.y, 1.0)};
                    if (cone[0].contains(tx_, ty_) && cone[1].contains(tx_, ty_))
                        push_goal(n.rec, r.g + norm(tx_ - r.x, ty_ - r.y));
                }
                // the far side's vertices: up, nb + 1 .. cnt - 1 (top, x decreasing); down, 0 .. nb
                const int32_t v0 = up ? nb + 1 : 0, v1 = up ? cnt - 1 : nb;
                const NavMesh::StripVertex *sv = m_.psv.data() + sp.base;
                for (int32_t i = v0; i <= v1; ++i)
                {
                    const double x = sv[i].x;
                    if (x < lo - EPS || x > hi + EPS)
                        continue;
                    if (dist_)
                        record(sv[i].v, r.g + norm(x - r.x, yf - r.y));
                    if (sv[i].quad >= 0)
                        push_turn(sv[i].v, x, yf, sv[i].quad, n.rec);
                }
                // the far side's edges j (vertex j -> j + 1): up, nb + 1 .. cnt - 2; down, 0 .. nb - 1
                clipped_portals(sv, v0, v1, up, lo, hi, [&](int32_t next, int32_t twin, double lx, double rx) {
                    kids_.emplace_back(r.g, n.rec, next, twin, Kind::Interval, lx, yf, rx, yf);
                });
            }

            // The far side's portals j (vertex j -> j + 1, j in [v0, v1)) of a strip clipped to the x-range
            // [lo, hi]: emit(next polygon, its edge index, lx, rx) for each piece at least EPS long into an
            // allowed polygon (ends within EPS of the portal's snap to them). Left and right as seen from
            // the root: up (the far side is the top, x decreasing), left is the smaller x; down, the larger.
            template <class Emit>
            void clipped_portals(const NavMesh::StripVertex *sv, int32_t v0, int32_t v1, bool up, double lo,
                                 double hi, Emit &&emit) const
            {
                for (int32_t j = v0; j < v1; ++j)
                {
                    const int32_t next = sv[j].next;
                    if (next < 0)
                        continue;
                    const double ea = sv[j].x, eb = sv[j + 1].x;  // up: ea > eb; down: ea < eb
                    const double e0 = std::min(ea, eb), e1 = std::max(ea, eb);
                    double c0 = std::max(e0, lo), c1 = std::min(e1, hi);
                    if (c1 - c0 < EPS)
                        continue;
                    if (c0 - e0 < EPS)
                        c0 = e0;
                    if (e1 - c1 < EPS)
                        c1 = e1;
                    if (!allowed_fast(next))
                        continue;
                    emit(next, sv[j].twin, up ? c0 : c1, up ? c1 : c0);
                }
            }

            // The expansion of interval n (root r) through any convex polygon: every vertex and edge
            // tested against the cone's half-planes.
            void general_step(const Node &n, const Rec &r)
            {
                {
                    const int32_t p = n.poly, base = m_.pat[p], cnt = m_.pat[p + 1] - base, k = n.entry;
                    Half cone[2] = {half(r.x, r.y, n.lx - r.x, n.ly - r.y, -1.0),
                                    half(r.x, r.y, n.rx - r.x, n.ry - r.y, 1.0)};
                    auto in_cone = [&](double x, double y) {
                        return cone[0].contains(x, y) && cone[1].contains(x, y);
                    };
                    if (goal_in(p) && in_cone(tx_, ty_))
                        push_goal(n.rec, r.g + norm(tx_ - r.x, ty_ - r.y));
                    const int32_t k1 = (k + 1) % cnt;
                    const double *px = m_.pvx.data() + base, *py = m_.pvy.data() + base;
                    const int8_t *pq = m_.pvquad.data() + base;
                    const int32_t *pn = m_.pn.data() + base;
                    for (int32_t i = 0; i < cnt; ++i)
                    {
                        if (i == k || i == k1)
                            continue;  // the entry edge's ends were seen by the parent
                        if (dist_)
                        {
                            if (in_cone(px[i], py[i]))
                            {
                                record(m_.pv[base + i], r.g + norm(px[i] - r.x, py[i] - r.y));
                                if (pq[i] >= 0)
                                    push_turn(m_.pv[base + i], px[i], py[i], pq[i], n.rec);
                            }
                        }
                        else if (pq[i] >= 0 && in_cone(px[i], py[i]))
                            push_turn(m_.pv[base + i], px[i], py[i], pq[i], n.rec);
                    }
                    for (int32_t j = 0; j < cnt; ++j)
                    {
                        if (j == k || pn[j] < 0)
                            continue;
                        const int32_t j1 = j + 1 == cnt ? 0 : j + 1;
                        const double ax = px[j], ay = py[j], bx = px[j1], by = py[j1];
                        if (collinear(r.x, r.y, ax, ay, bx, by))
                            continue;
                        double t0, t1;
                        if (clip(cone, 2, ax, ay, bx, by, t0, t1))
                            child(n.rec, p, j, t0, t1);
                    }
                }
            }
        };
    }  // namespace

    void build_landmarks(NavMesh &m, int k)
    {
        const size_t nv = static_cast<size_t>(m.vertices());
        const int64_t np = m.polygons();
        k = std::min(k, NavMesh::MAX_LANDMARKS);
        if (np == 0 || k <= 0)
            return;
        // the largest component (by polygon count)
        std::vector<int32_t> size;
        for (int64_t p = 0; p < np; ++p)
        {
            if (static_cast<size_t>(m.pcomp[p]) >= size.size())
                size.resize(static_cast<size_t>(m.pcomp[p]) + 1, 0);
            ++size[static_cast<size_t>(m.pcomp[p])];
        }
        const int32_t comp = static_cast<int32_t>(std::max_element(size.begin(), size.end()) - size.begin());
        Workspace ws;
        std::vector<double> d(nv), mind(nv, INF);
        auto run_from = [&](int32_t p) {
            std::fill(d.begin(), d.end(), INF);
            const double cx = 0.5 * (m.px0[p] + m.px1[p]), cy = 0.5 * (m.py0[p] + m.py1[p]);
            Search(m, ws, cx, cy, cx, cy, d.data()).run();
        };
        // the polygon whose first vertex is farthest (by mind) from the landmarks so far
        auto farthest = [&](const std::vector<double> &dd) {
            int32_t best = -1;
            double bd = -1;
            for (int64_t p = 0; p < np; ++p)
            {
                if (m.pcomp[p] != comp)
                    continue;
                const double v = dd[static_cast<size_t>(m.pv[m.pat[p]])];
                if (v != INF && v > bd)
                    bd = v, best = static_cast<int32_t>(p);
            }
            return best;
        };
        // the first landmark: the farthest point from the component's first polygon (a throw-away search)
        int32_t first = -1;
        for (int64_t p = 0; p < np && first < 0; ++p)
            if (m.pcomp[p] == comp)
                first = static_cast<int32_t>(p);
        run_from(first);
        int32_t next = farthest(d);
        std::vector<double> rows;  // landmark-major while built
        for (int l = 0; l < k && next >= 0; ++l)
        {
            run_from(next);
            rows.insert(rows.end(), d.begin(), d.end());
            ++m.nland;
            for (size_t v = 0; v < nv; ++v)
                mind[v] = std::min(mind[v], d[v]);
            next = farthest(mind);
        }
        const size_t nl = static_cast<size_t>(m.nland);
        m.land_d.resize(nl * nv);
        for (size_t l = 0; l < nl; ++l)
            for (size_t v = 0; v < nv; ++v)
                m.land_d[v * nl + l] = rows[l * nv + v];
    }

    MeshPath mesh_shortest_path(const NavMesh &mesh, double sx, double sy, double tx, double ty)
    {
        thread_local Workspace ws;  // per thread: no shared mutable state
        return Search(mesh, ws, sx, sy, tx, ty).run();
    }
}  // namespace oia
