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
#include <set>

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

            // Every cell meeting the box of four control points (e: 8 values, world units), grown by
            // 2e-9 beyond SNAP_EPS, free: then every point in their convex hull is free (the box
            // argument of segment_free_between_free_points). Small boxes cell by cell, larger ones
            // by the free radius of their centre cell.
            bool window_free(const double *e) const
            {
                constexpr double GROW = 2e-9;
                double lx = e[0], hx = e[0], ly = e[1], hy = e[1];
                for (int k = 1; k < 4; ++k)
                {
                    lx = std::min(lx, e[2 * k]), hx = std::max(hx, e[2 * k]);
                    ly = std::min(ly, e[2 * k + 1]), hy = std::max(hy, e[2 * k + 1]);
                }
                lx = (lx - ox) / res - GROW, hx = (hx - ox) / res + GROW;
                ly = (ly - oy) / res - GROW, hy = (hy - oy) / res + GROW;
                if (!(lx >= 0.0 && ly >= 0.0 && hx < static_cast<double>(g.cols) && hy < static_cast<double>(g.rows)))
                    return false;
                const int64_t c0 = static_cast<int64_t>(lx), c1 = static_cast<int64_t>(hx);
                const int64_t r0 = static_cast<int64_t>(ly), r1 = static_cast<int64_t>(hy);
                if ((c1 - c0 + 1) * (r1 - r0 + 1) <= 16)
                {
                    for (int64_t r = r0; r <= r1; ++r)
                        for (int64_t c = c0; c <= c1; ++c)
                            if (g.blocked(c, r))
                                return false;
                    return true;
                }
                if (fr == nullptr)
                    return false;
                const int64_t cc = (c0 + c1) / 2, rc = (r0 + r1) / 2, k = fr->at(cc, rc);
                return !g.blocked(cc, rc) && cc - k <= c0 && cc + k >= c1 && rc - k <= r0 && rc + k >= r1;
            }

            // world -> cell units, (w - o) / res (division by 1 is exact: skipped)
            void cell(double wx, double wy, double &x, double &y) const
            {
                x = wx - ox;
                y = wy - oy;
                if (res != 1.0)
                    x /= res, y /= res;
            }

            // point_blocked, without its snapping when the point is far from every grid line (cell units)
            bool free_at(double x, double y) const
            {
                // more than 2e-9 from every grid line: no snapping, the point is free iff its cell is
                constexpr double FAR = 2e-9;
                if (!(std::fabs(x) < 1e15 && std::fabs(y) < 1e15))
                    return !point_blocked(g, x, y);
                const double fx = fast_floor(x), fy = fast_floor(y);
                if (x - fx > FAR && fx + 1.0 - x > FAR && y - fy > FAR && fy + 1.0 - y > FAR)
                    return !g.blocked(static_cast<int64_t>(fx), static_cast<int64_t>(fy));
                return !point_blocked(g, x, y);
            }

            bool end_free(double wx, double wy) const
            {
                double x, y;
                cell(wx, wy, x, y);
                return free_at(x, y);
            }

            // chord between two points (cell units) whose freedom is known
            bool chord_cells(double x0, double y0, bool f0, double x1, double y1, bool f1)
            {
                ++checks;
                if (dl != nullptr && dl->tick())
                    stopped = true;
                return f0 && f1 && segment_free_between_free_points(g, x0, y0, x1, y1, fr);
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
    }  // namespace

    SmoothOutput smooth_bspline(const GridView &g, const FreeRadius *fr, const double *p, int64_t n, double ox,
                                double oy, double res, double h, double min_edge, int64_t max_repairs,
                                double max_samples, Clock::time_point deadline)
    {
        SmoothOutput out;
        DeadlinePoll dl(deadline);
        Chords chords{g, fr, ox, oy, res};
        chords.dl = &dl;
        auto finish = [&](SmoothStatus st) {
            out.status = st;
            out.checks = chords.checks;
            return out;
        };
        if (dl.now())
            return finish(SmoothStatus::Stopped);
        const double sx = p[0], sy = p[1], gx = p[2 * n - 2], gy = p[2 * n - 1];
        std::vector<double> ctrl;  // consecutive duplicates dropped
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
        std::vector<int64_t> mult(static_cast<size_t>(n_dedup), 1);
        mult.front() = mult.back() = 3;
        // the previous round: where each current control point came from, and its expansion
        std::vector<int64_t> src(static_cast<size_t>(n_dedup), -1), prev_first, prev_mult;
        std::vector<PieceRecord> prev_pieces;
        std::vector<double> pool_t, pool_xy, scratch;  // samples of every piece computed so far
        std::vector<double> E;
        std::vector<int64_t> owner, first, orig, sharp_at;
        while (true)
        {
            const int64_t m = static_cast<int64_t>(ctrl.size() / 2);
            E.clear();
            owner.clear();
            orig.clear();
            first.assign(static_cast<size_t>(m), 0);
            for (int64_t i = 0; i < m; ++i)
            {
                first[i] = static_cast<int64_t>(owner.size());
                for (int64_t r = 0; r < mult[i]; ++r)
                {
                    E.push_back(ctrl[2 * i]);
                    E.push_back(ctrl[2 * i + 1]);
                    owner.push_back(i);
                    orig.push_back(src[i] >= 0 && r < prev_mult[src[i]] ? prev_first[src[i]] + r : -1);
                }
            }
            const int64_t N = static_cast<int64_t>(E.size() / 2), pieces = N - 3;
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
            std::vector<PieceRecord> cur(static_cast<size_t>(pieces));
            std::vector<uint8_t> fresh(static_cast<size_t>(pieces), 1);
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
            // sample a piece, with the exact start, goal and sharp corners
            auto sample = [&](int64_t j) {
                PieceRecord &rec = cur[j];
                rec.off = static_cast<int64_t>(pool_t.size());
                rec.count = bspline_piece_samples(E.data(), j, h, pool_t, pool_xy, scratch);
                rec.sampled = true;
                if (j == 0)
                {
                    pool_xy[2 * rec.off] = sx;
                    pool_xy[2 * rec.off + 1] = sy;
                }
                else if (sharp_at[j] >= 0)
                {
                    pool_xy[2 * rec.off] = ctrl[2 * sharp_at[j]];
                    pool_xy[2 * rec.off + 1] = ctrl[2 * sharp_at[j] + 1];
                }
            };
            // check the new pieces: free at once when the control window's box is (the piece, its
            // samples and chords and the next piece's t = 0 sample lie in the window's convex
            // hull), else chord by chord up to the next piece's t = 0 sample (the goal after the last)
            for (int64_t j = 0; j < pieces; ++j)
            {
                if (!fresh[j])
                    continue;
                PieceRecord &rec = cur[j];
                if (chords.window_free(E.data() + 2 * j))
                {
                    rec.free = true;
                    continue;
                }
                sample(j);
                double ex, ey;
                if (j == pieces - 1)
                    ex = gx, ey = gy;
                else if (sharp_at[j + 1] >= 0)
                    ex = ctrl[2 * sharp_at[j + 1]], ey = ctrl[2 * sharp_at[j + 1] + 1];
                else
                    bspline_point(E.data(), j + 1, 0.0, ex, ey);
                const double *q = pool_xy.data() + 2 * rec.off;
                double x0, y0;
                chords.cell(q[0], q[1], x0, y0);
                bool prev = chords.free_at(x0, y0);
                rec.free = true;
                for (int64_t i = 0; i < rec.count && rec.free; ++i)
                {
                    const bool last = i + 1 == rec.count;
                    double x1, y1;
                    chords.cell(last ? ex : q[2 * i + 2], last ? ey : q[2 * i + 3], x1, y1);
                    const bool next = chords.free_at(x1, y1);
                    rec.free = chords.chord_cells(x0, y0, prev, x1, y1, next);
                    prev = next;
                    x0 = x1;
                    y0 = y1;
                }
                if (chords.stopped)
                    return finish(SmoothStatus::Stopped);
            }
            bool all_free = true;
            for (int64_t j = 0; j < pieces && all_free; ++j)
                all_free = cur[j].free;
            if (all_free)
            {
                std::vector<double> &pts = out.points;
                for (int64_t j = 0; j < pieces; ++j)
                    if (!cur[j].sampled)
                        sample(j);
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
            std::set<int64_t> split, sharpen;
            for (int64_t j = 0; j < pieces; ++j)
            {
                if (cur[j].free)
                    continue;
                const int64_t lo = owner[j], hi = owner[j + 3];
                bool any = false;
                for (int64_t i = lo; i < hi; ++i)
                    if (std::hypot(ctrl[2 * i + 2] - ctrl[2 * i], ctrl[2 * i + 3] - ctrl[2 * i + 1]) > min_edge)
                    {
                        split.insert(i);
                        any = true;
                    }
                if (!any)
                    for (int64_t i = lo; i <= hi; ++i)
                        if (i > 0 && i < m - 1 && mult[i] < 3 && turns(ctrl, i))
                            sharpen.insert(i);
            }
            if (split.empty() && sharpen.empty())
                return finish(SmoothStatus::CannotRefine);
            prev_first = first;
            prev_mult = mult;
            prev_pieces.swap(cur);
            for (int64_t i : sharpen)
                mult[i] = 3;
            std::vector<int64_t> nsrc(static_cast<size_t>(m));
            for (int64_t i = 0; i < m; ++i)
                nsrc[i] = i;
            if (!split.empty())
            {
                std::vector<double> nc;
                std::vector<int64_t> nm;
                nsrc.clear();
                nc.reserve(ctrl.size() + 2 * split.size());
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
