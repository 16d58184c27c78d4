// smooth.cpp
//
// The repair loop re-samples and re-checks only the pieces whose control windows changed:
// piece j's samples (bspline_piece_samples) and its chords (from its t = 0 sample to the next
// piece's t = 0 sample) depend only on E_j .. E_j+3, so a piece whose four control points are
// the same entries as in the previous round keeps its samples and its verdict. The result is
// bit for bit that of smoothing.py's NumPy loop, which re-samples everything every round.

#include "smooth.h"

#include "bspline.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        // floor without a libm call (the cast truncates towards zero; exact for |v| < 2^62)
        inline double fast_floor(double v)
        {
            const double t = static_cast<double>(static_cast<int64_t>(v));
            return t > v ? t - 1.0 : t;
        }

        struct Chords
        {
            const GridView &g;
            const FreeRadius *fr;
            double ox, oy, res;
            int64_t checks = 0;
            DeadlinePoll *dl = nullptr;
            bool stopped = false;

            const BlockedCount *bc = nullptr;
            double inv_res = 1.0;

            // Every cell meeting the box of four points (e: 8 values, world units), grown by 2e-9
            // beyond SNAP_EPS (and by the rounding of coordinates this large), free: then every
            // point in their convex hull is free (the box argument of
            // segment_free_between_free_points). With the blocked counts any box in O(1); else
            // small boxes cell by cell, larger ones by the free radius of their centre cell.
            bool box_free(const double *e) const
            {
                double lx = e[0], hx = e[0], ly = e[1], hy = e[1];
                for (int k = 1; k < 4; ++k)
                {
                    lx = std::min(lx, e[2 * k]), hx = std::max(hx, e[2 * k]);
                    ly = std::min(ly, e[2 * k + 1]), hy = std::max(hy, e[2 * k + 1]);
                }
                // (a multiplication by 1 / res instead of the division: within the margin)
                const double mag = std::max(std::max(std::fabs(lx), std::fabs(hx)), std::max(std::fabs(ly), std::fabs(hy)));
                lx = (lx - ox) * inv_res, hx = (hx - ox) * inv_res;
                ly = (ly - oy) * inv_res, hy = (hy - oy) * inv_res;
                const double cmag = std::max(std::max(std::fabs(lx), std::fabs(hx)), std::max(std::fabs(ly), std::fabs(hy)));
                const double grow = 2e-9 + 1e-14 * (mag * inv_res + cmag);
                lx -= grow, hx += grow, ly -= grow, hy += grow;
                if (!(lx >= 0.0 && ly >= 0.0 && hx < static_cast<double>(g.cols) && hy < static_cast<double>(g.rows)))
                    return false;
                const int64_t c0 = static_cast<int64_t>(lx), c1 = static_cast<int64_t>(hx);
                const int64_t r0 = static_cast<int64_t>(ly), r1 = static_cast<int64_t>(hy);
                if ((c1 - c0 + 1) * (r1 - r0 + 1) <= 4 || (bc == nullptr && (c1 - c0 + 1) * (r1 - r0 + 1) <= 16))
                {
                    for (int64_t r = r0; r <= r1; ++r)
                        for (int64_t c = c0; c <= c1; ++c)
                            if (g.blocked(c, r))
                                return false;
                    return true;
                }
                if (bc != nullptr)
                    return bc->box_free(c0, r0, c1, r1);
                if (fr == nullptr)
                    return false;
                const int64_t cc = (c0 + c1) / 2, rc = (r0 + r1) / 2, k = fr->at(cc, rc);
                return !g.blocked(cc, rc) && cc - k <= c0 && cc + k >= c1 && rc - k <= r0 && rc + k >= r1;
            }

            // Piece j of E free with every chord of its samples (and the one to the next piece's
            // t = 0 sample, its t = 1 point): the piece lies in the convex hull of its Bezier
            // points (E_j + 4 E_j+1 + E_j+2) / 6, (2 E_j+1 + E_j+2) / 3, (E_j+1 + 2 E_j+2) / 3,
            // (E_j+1 + 4 E_j+2 + E_j+3) / 6 (inside the hull of E_j .. E_j+3), so do the chords
            // between its points; the exact start, goal and sharp corners replace curve points
            // that equal them up to rounding (inside the margin).
            bool piece_free(const double *E, int64_t j) const
            {
                const double *w = E + 2 * j;
                double b[8];
                for (int d = 0; d < 2; ++d)
                {
                    b[d] = (w[d] + 4.0 * w[2 + d] + w[4 + d]) / 6.0;
                    b[2 + d] = (2.0 * w[2 + d] + w[4 + d]) / 3.0;
                    b[4 + d] = (w[2 + d] + 2.0 * w[4 + d]) / 3.0;
                    b[6 + d] = (w[2 + d] + 4.0 * w[4 + d] + w[6 + d]) / 6.0;
                }
                return box_free(b);
            }

            // Every point within Chebyshev distance r (cell units) of (x, y) (cell units) in the
            // blocked set: every cell meeting that box, grown by 2e-9 beyond SNAP_EPS (and by the
            // rounding of coordinates this large), is an obstacle inside the grid, so the box lies in
            // the interior of their union (a point of it on a grid line or a lattice point too, snapped
            // or not). Needs the blocked counts (false without them).
            bool deep_blocked(double x, double y, double r) const
            {
                if (bc == nullptr)
                    return false;
                const double grow = r + 3e-9 + 1e-14 * (std::fabs(x) + std::fabs(y));
                const double lx = x - grow, hx = x + grow, ly = y - grow, hy = y + grow;
                if (!(lx >= 0.0 && ly >= 0.0 && hx < static_cast<double>(g.cols) && hy < static_cast<double>(g.rows)))
                    return false;
                return bc->box_blocked(static_cast<int64_t>(lx), static_cast<int64_t>(ly), static_cast<int64_t>(hx),
                                       static_cast<int64_t>(hy));
            }

            // world -> cell units, (w - o) / res (division by 1 is exact: skipped)
            void cell(double wx, double wy, double &x, double &y) const
            {
                x = wx - ox;
                y = wy - oy;
                if (res != 1.0)
                    x /= res, y /= res;
            }

            // (x, y) (cell units) more than 2e-9 from every grid line: its cell in (c, r)
            static bool interior(double x, double y, int64_t &c, int64_t &r)
            {
                constexpr double FAR = 2e-9;
                if (!(std::fabs(x) < 1e15 && std::fabs(y) < 1e15))
                    return false;
                const double fx = fast_floor(x), fy = fast_floor(y);
                c = static_cast<int64_t>(fx), r = static_cast<int64_t>(fy);
                // (one branch: the four tests combined bitwise)
                return (x - fx > FAR) & (fx + 1.0 - x > FAR) & (y - fy > FAR) & (fy + 1.0 - y > FAR);
            }

            // point_blocked, without its snapping when the point is far from every grid line (cell units)
            bool free_at(double x, double y) const
            {
                // more than 2e-9 from every grid line: no snapping, the point is free iff its cell is
                int64_t c, r;
                if (interior(x, y, c, r))
                    return !g.blocked(c, r);
                return !point_blocked(g, x, y);
            }

            bool end_free(double wx, double wy) const
            {
                double x, y;
                cell(wx, wy, x, y);
                return free_at(x, y);
            }

            // chord between two points (cell units) whose freedom is known. Two free ends more than
            // 2e-9 inside one free cell or two that share an edge: the chord lies inside that
            // rectangle (convex), whose inner points are all free (the shared edge's too), so it is
            // free without the walk.
            bool chord_cells(double x0, double y0, bool f0, double x1, double y1, bool f1)
            {
                ++checks;
                if (dl != nullptr && dl->tick())
                    stopped = true;
                if (!(f0 && f1))
                    return false;
                int64_t c0, r0, c1, r1;
                if (interior(x0, y0, c0, r0) && interior(x1, y1, c1, r1) &&
                    std::abs(c1 - c0) + std::abs(r1 - r0) <= 1)
                    return true;
                return segment_free_between_free_points(g, x0, y0, x1, y1, fr);
            }

            // a chord end (cell units) located once for both its chords: free or not, and its cell
            // when it lies more than 2e-9 inside it (in)
            struct End
            {
                double x = 0.0, y = 0.0;
                int64_t c = 0, r = 0;
                bool in = false, free = false;
            };

            End end_at(double wx, double wy) const
            {
                End e;
                cell(wx, wy, e.x, e.y);
                e.in = interior(e.x, e.y, e.c, e.r);
                e.free = e.in ? !g.blocked(e.c, e.r) : !point_blocked(g, e.x, e.y);
                return e;
            }

            // chord_cells between two located ends
            bool chord_ends(const End &a, const End &b)
            {
                ++checks;
                if (dl != nullptr && dl->tick())
                    stopped = true;
                if (!(a.free && b.free))
                    return false;
                if (a.in && b.in && std::abs(b.c - a.c) + std::abs(b.r - a.r) <= 1)
                    return true;
                return segment_free_between_free_points(g, a.x, a.y, b.x, b.y, fr);
            }

            // chord between two points (world units) whose end_free is known
            bool chord(double wx0, double wy0, bool f0, double wx1, double wy1, bool f1)
            {
                double x0, y0, x1, y1;
                cell(wx0, wy0, x0, y0);
                cell(wx1, wy1, x1, y1);
                return chord_cells(x0, y0, f0, x1, y1, f1);
            }

            // every chord of a polyline free (ends tested once each); bad: how many are not
            bool polyline(const std::vector<double> &pts, int64_t &bad)
            {
                const int64_t n = static_cast<int64_t>(pts.size() / 2);
                bad = 0;
                bool prev = end_free(pts[0], pts[1]);
                for (int64_t i = 0; i + 1 < n; ++i)
                {
                    const bool next = end_free(pts[2 * i + 2], pts[2 * i + 3]);
                    if (!chord(pts[2 * i], pts[2 * i + 1], prev, pts[2 * i + 2], pts[2 * i + 3], next))
                        ++bad;
                    if (stopped)
                        return false;
                    prev = next;
                }
                return bad == 0;
            }
        };

        // hypot(dx, dy) > L, with hypot only when the squared length is within 1e-6 of L^2 (the
        // same verdict as NumPy's np.hypot, a fraction of its cost)
        inline bool longer_than(double dx, double dy, double L)
        {
            const double s = dx * dx + dy * dy, L2 = L * L;
            if (L2 > 1e-200 && s < 1e300)
            {
                if (s > L2 * (1.0 + 1e-6))
                    return true;
                if (s < L2 * (1.0 - 1e-6))
                    return false;
            }
            return std::hypot(dx, dy) > L;
        }

        bool turns(const std::vector<double> &c, int64_t i)
        {
            const double ax = c[2 * i] - c[2 * i - 2], ay = c[2 * i + 1] - c[2 * i - 1];
            const double bx = c[2 * i + 2] - c[2 * i], by = c[2 * i + 3] - c[2 * i + 1];
            const double cross = ax * by - ay * bx;
            return std::fabs(cross) > 1e-12 * std::hypot(ax, ay) * std::hypot(bx, by) || ax * bx + ay * by < 0.0;
        }

        // one piece's samples (in the pool) and whether all its chords are free
        struct PieceRecord
        {
            int64_t off = 0, count = 0;  // samples pool[off .. off + count) (when sampled)
            double window = 0.0;         // bspline_window_length
            bool free = false;
            bool sampled = false;  // a piece proven free by its window is sampled only for the output
        };

        // the buffers of one call, kept per thread between calls (no allocation once warm)
        struct Workspace
        {
            std::vector<double> ctrl, pool_xy, t_pool, scratch, E, nc;
            std::vector<int64_t> mult, src, prev_first, prev_mult, owner, first, orig, sharp_at, nsrc, nm;
            std::vector<int64_t> split, sharpen;
            std::vector<PieceRecord> prev_pieces, cur;
            std::vector<uint8_t> fresh, marks;
        };

        // this thread's workspace, out of line: its address is then an ordinary value (an
        // inlined thread_local is re-read through __tls_get_addr wherever it is used)
        __attribute__((noinline)) Workspace &workspace()
        {
            thread_local Workspace ws;
            return ws;
        }
    }  // namespace

    BlockedCount::BlockedCount(const GridView &g) : cols(g.cols), rows(g.rows)
    {
        if (static_cast<double>(g.cols) * static_cast<double>(g.rows) >= 4294967295.0)
        {
            cols = rows = 0;  // 2^32 cells or more: no table (empty(); the smoothing tests cells instead)
            return;
        }
        const int64_t W = cols + 1;
        sum.assign(static_cast<size_t>((rows + 1) * W), 0u);
        for (int64_t r = 0; r < rows; ++r)
        {
            uint32_t run = 0;
            for (int64_t c = 0; c < cols; ++c)
            {
                run += g.occ[r * cols + c] != 0 ? 1u : 0u;
                sum[static_cast<size_t>((r + 1) * W + c + 1)] = sum[static_cast<size_t>(r * W + c + 1)] + run;
            }
        }
    }

    SmoothOutput smooth_bspline(const GridView &g, const FreeRadius *fr, const double *p, int64_t n, double ox,
                                double oy, double res, double h, double min_edge, int64_t max_repairs,
                                double max_samples, Clock::time_point deadline, const BlockedCount *bc)
    {
        SmoothOutput out;
        DeadlinePoll dl(deadline);
        Chords chords{g, fr, ox, oy, res};
        chords.bc = bc;
        chords.inv_res = 1.0 / res;
        chords.dl = &dl;
        auto finish = [&](SmoothStatus st) {
            out.status = st;
            out.checks = chords.checks;
            return std::move(out);  // (returned at once: moved, not copied)
        };
        if (dl.now())
            return finish(SmoothStatus::Stopped);
        Workspace &ws = workspace();
        std::vector<double> &ctrl = ws.ctrl, &pool_xy = ws.pool_xy, &scratch = ws.scratch, &E = ws.E;
        std::vector<int64_t> &mult = ws.mult, &src = ws.src, &prev_first = ws.prev_first, &prev_mult = ws.prev_mult;
        std::vector<int64_t> &owner = ws.owner, &first = ws.first, &orig = ws.orig, &sharp_at = ws.sharp_at;
        std::vector<int64_t> &split = ws.split, &sharpen = ws.sharpen;
        std::vector<PieceRecord> &prev_pieces = ws.prev_pieces, &cur = ws.cur;
        std::vector<uint8_t> &fresh = ws.fresh;
        const double sx = p[0], sy = p[1], gx = p[2 * n - 2], gy = p[2 * n - 1];
        ctrl.clear();  // consecutive duplicates dropped
        for (int64_t i = 0; i < n; ++i)
            if (i == 0 || p[2 * i] != p[2 * i - 2] || p[2 * i + 1] != p[2 * i - 1])
            {
                ctrl.push_back(p[2 * i]);
                ctrl.push_back(p[2 * i + 1]);
            }
        const int64_t n_dedup = static_cast<int64_t>(ctrl.size() / 2);
        if (n_dedup < 2)  // start == goal (the Python layer answers this itself)
        {
            out.points = {sx, sy, gx, gy};
            out.control = out.points;
            return finish(SmoothStatus::Ok);
        }
        {
            int64_t bad = 0;
            const bool ok = chords.polyline(ctrl, bad);
            if (chords.stopped)
                return finish(SmoothStatus::Stopped);
            if (!ok)
            {
                out.bad_segments = bad;
                return finish(SmoothStatus::PolygonCollides);
            }
        }
        mult.assign(static_cast<size_t>(n_dedup), 1);
        mult.front() = mult.back() = 3;
        // the previous round: where each current control point came from, and its expansion
        src.assign(static_cast<size_t>(n_dedup), -1);
        prev_first.clear();
        prev_mult.clear();
        prev_pieces.clear();
        // samples of every piece computed so far: pool_xy[0 .. pool_n) (its size is its capacity, kept
        // between calls: no zero-filling once warm)
        int64_t pool_n = 0;
        std::vector<double> &t_pool = ws.t_pool;  // the parameters of one piece's samples
        auto t_room = [&](int64_t points) {
            if (t_pool.size() < static_cast<size_t>(points))
                t_pool.resize(static_cast<size_t>(points));
            return t_pool.data();
        };
        auto pool_room = [&](int64_t points) {
            const size_t need = static_cast<size_t>(pool_n + 2 * points);
            if (need > pool_xy.size())
                pool_xy.resize(std::max(need, 2 * pool_xy.size()));
            return pool_xy.data() + pool_n;
        };
        while (true)
        {
            const int64_t m = static_cast<int64_t>(ctrl.size() / 2);
            int64_t N = 0;
            for (int64_t i = 0; i < m; ++i)
                N += mult[i];
            E.resize(static_cast<size_t>(2 * N));
            owner.resize(static_cast<size_t>(N));
            orig.resize(static_cast<size_t>(N));
            first.resize(static_cast<size_t>(m));
            for (int64_t i = 0, e = 0; i < m; ++i)
            {
                first[i] = e;
                const int64_t s0 = src[i], keep = s0 >= 0 ? prev_mult[s0] : 0, base = s0 >= 0 ? prev_first[s0] : 0;
                for (int64_t r = 0; r < mult[i]; ++r, ++e)
                {
                    E[2 * e] = ctrl[2 * i];
                    E[2 * e + 1] = ctrl[2 * i + 1];
                    owner[e] = i;
                    orig[e] = r < keep ? base + r : -1;
                }
            }
            const int64_t pieces = N - 3;
            // tripled interior corners: the curve passes through them at u = the first copy's index
            sharp_at.assign(static_cast<size_t>(N), -1);
            int64_t n_sharp = 0;
            for (int64_t i = 1; i + 1 < m; ++i)
                if (mult[i] >= 3)
                {
                    sharp_at[first[i]] = i;
                    ++n_sharp;
                }
            // pieces whose window is four consecutive entries of the previous round keep their record
            cur.assign(static_cast<size_t>(pieces), PieceRecord{});
            fresh.assign(static_cast<size_t>(pieces), 1);
            double total_poly = 0.0;
            for (int64_t j = 0; j < pieces; ++j)
            {
                const int64_t o = orig[j];
                if (o >= 0 && orig[j + 1] == o + 1 && orig[j + 2] == o + 2 && orig[j + 3] == o + 3)
                {
                    cur[j] = prev_pieces[o];
                    fresh[j] = 0;
                }
                else
                    cur[j].window = bspline_window_length(E.data(), j);
                total_poly += cur[j].window;
            }
            if (total_poly / h > max_samples)
                return finish(SmoothStatus::TooManySamples);
            // the exact point that replaces piece j's t = 0 sample (the start, a sharp corner), if any
            auto exact_start = [&](int64_t j, double &x, double &y) {
                if (j == 0)
                    x = sx, y = sy;
                else if (sharp_at[j] >= 0)
                    x = ctrl[2 * sharp_at[j]], y = ctrl[2 * sharp_at[j] + 1];
            };
            // the end of piece j's last chord: the next piece's t = 0 sample (the goal after the last)
            auto piece_end = [&](int64_t j, double &x, double &y) {
                if (j == pieces - 1)
                    x = gx, y = gy;
                else if (sharp_at[j + 1] >= 0)
                    x = ctrl[2 * sharp_at[j + 1]], y = ctrl[2 * sharp_at[j + 1] + 1];
                else
                    bspline_point(E.data(), j + 1, 0.0, x, y);
            };
            // The scan of a piece that its Bezier hull box does not prove free: its dense points (the
            // arc-length table's points at t = i / nd, the same bits) i = 2, 6, 10, ... (about one a
            // cell at the default spacing; the deep collisions of long pieces, the costly ones to find
            // in order), computed without the table. Returns the first one in a blocked cell (-1:
            // none) and sets deep when one of them lies deep in the obstacles: every point within
            // Chebyshev distance r of it blocked, r = h / 2 + the linear interpolation error of the
            // table + rounding margins. Then the piece certainly collides: the samples sit at even
            // positions L_d k / m (L_d / m <= h (1 + 1e-9)) along the table's polyline (the piece's end
            // at L_d), so one of them or the end is within h / 2 of the dense point along it, and a
            // sample at parameter t is its polyline point up to the interpolation error
            // nd^-2 / 8 max|x''| per coordinate; that chord end is blocked, so is its chord (a dropped
            // target or a replaced exact point moves an end by rounding only: the margins). The table
            // (its arc length) is never built for such a piece.
            constexpr int64_t SCAN_MIN = 32;
            auto scan = [&](int64_t j, double window, bool &deep) {
                deep = false;
                const BSplinePiece P(E.data(), j);
                const int64_t nd = bspline_dense_count(window, h);
                const double inv = 1.0 / static_cast<double>(nd);
                const double curv = std::max(std::max(std::fabs(2.0 * P.b[0]), std::fabs(6.0 * P.a[0] + 2.0 * P.b[0])),
                                             std::max(std::fabs(2.0 * P.b[1]), std::fabs(6.0 * P.a[1] + 2.0 * P.b[1])));
                const double r_world = 0.5 * h * (1.0 + 1e-8) + inv * inv * 0.125 * curv * (1.0 + 1e-8) +
                                       1e-9 * (window + h) + 1e-12 * (std::fabs(ox) + std::fabs(oy));
                int64_t hit = -1;
                // in chunks of CHUNK points (when the piece has more): a chunk whose sub-curve's Bezier hull
                // box is free has no point in a blocked cell (they lie in that hull), it is skipped
                constexpr int64_t CHUNK = 16;
                const bool chunked = nd >= 8 * CHUNK;  // (shorter pieces: the chunk tests cost more than they save)
                int64_t chunk_end = -1;
                for (int64_t i = 2; i <= nd; i += 4)
                {
                    if (chunked && i > chunk_end)
                    {
                        chunk_end = std::min(nd, i + 4 * (CHUNK - 1));
                        double hull[8];
                        P.hull(static_cast<double>(i) * inv, static_cast<double>(chunk_end) * inv, hull);
                        if (chords.box_free(hull))
                        {
                            i = chunk_end - (chunk_end - i) % 4;  // the chunk's last point: the loop steps past it
                            continue;
                        }
                    }
                    double wx, wy, x, y;
                    P.at(static_cast<double>(i) * inv, wx, wy);
                    chords.cell(wx, wy, x, y);
                    if (chords.free_at(x, y))
                        continue;
                    if (hit < 0)
                        hit = i;
                    const double r = (r_world + 1e-12 * (std::fabs(wx) + std::fabs(wy))) * chords.inv_res;
                    if (chords.deep_blocked(x, y, r))
                    {
                        deep = true;
                        break;
                    }
                }
                return hit;
            };
            // A colliding piece found without placing its samples in order: from the scan's first
            // dense point in a blocked cell (hit), the chords of the (certain) samples around it; true
            // only when one of them collides (one of the piece's own chords, the verdict the
            // chord-by-chord pass would reach), false to leave the piece to that pass.
            auto collides_early = [&](const BSplinePieceSampler &sp, int64_t j, int64_t hit) {
                const int64_t m_targets = sp.bound();
                const double *S = sp.dense_s();
                if (hit < 0 || !(sp.length() > 0.0))
                    return false;
                const double pos = S[hit] / sp.length() * static_cast<double>(m_targets);
                const int64_t k0 = std::clamp<int64_t>(static_cast<int64_t>(pos), 0, m_targets - 1);
                for (int64_t k = std::max<int64_t>(0, k0 - 1); k <= std::min(m_targets - 1, k0 + 1); ++k)
                {
                    // chord from sample k to sample k + 1 (the piece's end after the last)
                    const double ta = sp.param(k);
                    if (!sp.kept(k, ta))
                        continue;
                    double ax, ay, bx, by;
                    sp.point(ta, ax, ay);
                    if (k == 0)
                        exact_start(j, ax, ay);
                    if (k + 1 == m_targets)
                        piece_end(j, bx, by);
                    else
                    {
                        const double tb = sp.param(k + 1);
                        if (!sp.kept(k + 1, tb))
                            continue;
                        sp.point(tb, bx, by);
                    }
                    double x0, y0, x1, y1;
                    chords.cell(ax, ay, x0, y0);
                    chords.cell(bx, by, x1, y1);
                    if (!chords.chord_cells(x0, y0, chords.free_at(x0, y0), x1, y1, chords.free_at(x1, y1)))
                        return true;
                }
                return false;
            };
            // sample a piece (for the output: a piece proven free by its window)
            auto sample = [&](int64_t j) {
                PieceRecord &rec = cur[j];
                rec.off = pool_n / 2;
                BSplinePieceSampler sampler(E.data(), j, h, scratch, rec.window);
                double *q = pool_room(sampler.bound());
                rec.count = sampler.take_all(q, t_room(sampler.bound()));
                exact_start(j, q[0], q[1]);
                pool_n += 2 * rec.count;
                rec.sampled = true;
            };
            // check the new pieces: free at once when the box of its Bezier hull is (piece_free;
            // sampled only for the output), else chord by chord up to the next piece's t = 0 sample (the goal after the
            // last), each sample placed only when its chord is checked: a colliding piece keeps
            // no samples (its window changes before the curve is output)
            for (int64_t j = 0; j < pieces; ++j)
            {
                if (!fresh[j])
                    continue;
                PieceRecord &rec = cur[j];
                if (chords.piece_free(E.data(), j))
                {
                    rec.free = true;
                    continue;
                }
                // (a short piece: no scan, the chord-by-chord pass reaches its collisions soon)
                bool deep = false;
                const int64_t hit = bspline_dense_count(rec.window, h) >= SCAN_MIN ? scan(j, rec.window, deep) : -1;
                if (deep)
                {
                    rec.free = false;
                    continue;
                }
                BSplinePieceSampler sampler(E.data(), j, h, scratch, rec.window);
                if (collides_early(sampler, j, hit))
                {
                    rec.free = false;
                    if (chords.stopped)
                        return finish(SmoothStatus::Stopped);
                    continue;
                }
                rec.off = pool_n / 2;
                double *const q = pool_room(sampler.bound());  // (the piece's samples: at most bound())
                double *const ts = t_room(sampler.bound());  // (their parameters)
                const int64_t n_samples = sampler.take_all(q, ts);
                double wx, wy;
                exact_start(j, q[0], q[1]);
                rec.count = 1;
                rec.free = true;
                // in runs of up to RUN samples: a run whose sub-curve's Bezier hull box is free has
                // free chords (they lie in that hull); else chord by chord
                constexpr int64_t RUN = 8;
                double t_run = 0.0;
                bool more = true;
                while (rec.free && more)
                {
                    const int64_t i0 = rec.count - 1;  // the run's first sample (the last one so far)
                    const int64_t got = std::min(RUN, n_samples - rec.count);
                    rec.count += got;
                    more = got == RUN;
                    const double t_end = more ? ts[rec.count - 1] : 1.0;  // else to the piece's end (the next piece's t = 0 sample)
                    double hull[8];
                    sampler.sub_hull(t_run, t_end, hull);
                    t_run = t_end;
                    if (dl.tick())
                        chords.stopped = true;
                    if (chords.box_free(hull))
                        continue;
                    Chords::End prev = chords.end_at(q[2 * i0], q[2 * i0 + 1]);
                    for (int64_t i = i0 + 1; i <= rec.count && rec.free; ++i)
                    {
                        if (i == rec.count)
                        {
                            if (more)
                                break;
                            piece_end(j, wx, wy);
                        }
                        else
                            wx = q[2 * i], wy = q[2 * i + 1];
                        const Chords::End next = chords.end_at(wx, wy);
                        rec.free = chords.chord_ends(prev, next);
                        prev = next;
                    }
                }
                if (rec.free)
                {
                    rec.sampled = true;
                    pool_n += 2 * rec.count;  // keep its samples (a colliding piece keeps none)
                }
                else
                    rec.count = 0;
                if (chords.stopped)
                    return finish(SmoothStatus::Stopped);
            }
            bool all_free = true;
            for (int64_t j = 0; j < pieces && all_free; ++j)
                all_free = cur[j].free;
            if (all_free)
            {
                for (int64_t j = 0; j < pieces; ++j)
                    if (!cur[j].sampled)
                        sample(j);
                std::vector<double> &pts = out.points;
                size_t total = 2;
                for (int64_t j = 0; j < pieces; ++j)
                    total += static_cast<size_t>(2 * cur[j].count);
                pts.reserve(total);
                for (int64_t j = 0; j < pieces; ++j)
                    pts.insert(pts.end(), pool_xy.begin() + 2 * cur[j].off,
                               pool_xy.begin() + 2 * (cur[j].off + cur[j].count));
                pts.push_back(gx);
                pts.push_back(gy);
                out.control = E;
                out.sharp = n_sharp;
                out.inserted = m - n_dedup;
                return finish(SmoothStatus::Ok);
            }
            if (out.repairs >= max_repairs)
                return finish(SmoothStatus::MaxRepairs);
            // the pieces with a colliding chord: split their control windows' long edges, or
            // sharpen their turning vertices when no edge is left to split
            split.clear();
            sharpen.clear();
            for (int64_t j = 0; j < pieces; ++j)
            {
                if (cur[j].free)
                    continue;
                const int64_t lo = owner[j], hi = owner[j + 3];
                bool any = false;
                for (int64_t i = lo; i < hi; ++i)
                    if (longer_than(ctrl[2 * i + 2] - ctrl[2 * i], ctrl[2 * i + 3] - ctrl[2 * i + 1], min_edge))
                    {
                        split.push_back(i);
                        any = true;
                    }
                if (!any)
                    for (int64_t i = lo; i <= hi; ++i)
                        if (i > 0 && i < m - 1 && mult[i] < 3 && turns(ctrl, i))
                            sharpen.push_back(i);
            }
            if (split.empty() && sharpen.empty())
                return finish(SmoothStatus::CannotRefine);
            // in order, each once (a mark per edge: the sort and unique of the list, in O(m))
            std::vector<uint8_t> &marks = ws.marks;
            marks.assign(static_cast<size_t>(m), 0);
            for (int64_t i : split)
                marks[i] = 1;
            split.clear();
            for (int64_t i = 0; i < m; ++i)
                if (marks[i])
                    split.push_back(i);
            prev_first.swap(first);
            prev_mult = mult;
            prev_pieces.swap(cur);
            for (int64_t i : sharpen)
                mult[i] = 3;
            std::vector<int64_t> &nsrc = ws.nsrc;
            nsrc.resize(static_cast<size_t>(m));
            for (int64_t i = 0; i < m; ++i)
                nsrc[i] = i;
            if (!split.empty())
            {
                std::vector<double> &nc = ws.nc;
                std::vector<int64_t> &nm = ws.nm;
                nc.clear();
                nm.clear();
                nsrc.clear();
                auto it = split.begin();
                for (int64_t i = 0; i < m; ++i)
                {
                    nc.push_back(ctrl[2 * i]);
                    nc.push_back(ctrl[2 * i + 1]);
                    nm.push_back(mult[i]);
                    nsrc.push_back(i);
                    if (it != split.end() && *it == i)
                    {
                        nc.push_back(0.5 * (ctrl[2 * i] + ctrl[2 * i + 2]));
                        nc.push_back(0.5 * (ctrl[2 * i + 1] + ctrl[2 * i + 3]));
                        nm.push_back(1);
                        nsrc.push_back(-1);
                        ++it;
                    }
                }
                ctrl.swap(nc);
                mult.swap(nm);
            }
            src.swap(nsrc);
            ++out.repairs;
        }
    }
}  // namespace oia
