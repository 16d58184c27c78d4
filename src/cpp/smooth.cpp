// smooth.cpp

#include "smooth.h"

#include "bspline.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace oia
{
    namespace
    {
        struct Chords
        {
            const GridView &g;
            const FreeRadius *fr;
            double ox, oy, res;
            int64_t checks = 0;
            DeadlinePoll *dl = nullptr;
            bool stopped = false;

            // A chord that provably stays inside free cells, without a walk (exact): both ends
            // inside one free cell (1e-6 from its sides), or the start 1e-6 inside a cell whose
            // 3 x 3 block is free and the chord shorter than 0.99 per axis (it cannot leave the
            // block's interior, where nothing is blocked). The start cell is free (end_free).
            bool short_chord_free(double x0, double y0, double x1, double y1) const
            {
                constexpr double MU = 1e-6;
                const double fx = std::floor(x0), fy = std::floor(y0);
                if (x0 - fx < MU || fx + 1.0 - x0 < MU || y0 - fy < MU || fy + 1.0 - y0 < MU)
                    return false;
                if (x1 - fx >= MU && fx + 1.0 - x1 >= MU && y1 - fy >= MU && fy + 1.0 - y1 >= MU)
                    return true;  // same cell interior
                return fr != nullptr && std::fabs(x1 - x0) < 0.99 && std::fabs(y1 - y0) < 0.99 &&
                       fr->at(static_cast<int64_t>(fx), static_cast<int64_t>(fy)) >= 1;
            }

            // free[i]: chord i -> i+1 free (ends tested once each)
            std::vector<uint8_t> operator()(const std::vector<double> &pts)
            {
                const int64_t n = static_cast<int64_t>(pts.size() / 2);
                std::vector<double> u(pts.size());
                std::vector<uint8_t> end_free(static_cast<size_t>(n));
                for (int64_t i = 0; i < n; ++i)
                {
                    u[2 * i] = (pts[2 * i] - ox) / res;
                    u[2 * i + 1] = (pts[2 * i + 1] - oy) / res;
                    end_free[i] = !point_blocked(g, u[2 * i], u[2 * i + 1]);
                }
                std::vector<uint8_t> free(static_cast<size_t>(std::max<int64_t>(n - 1, 0)));
                for (int64_t i = 0; i + 1 < n; ++i)
                {
                    if (dl != nullptr && dl->tick())
                    {
                        stopped = true;
                        break;
                    }
                    if (!end_free[i] || !end_free[i + 1])
                        continue;
                    const double x0 = u[2 * i], y0 = u[2 * i + 1], x1 = u[2 * i + 2], y1 = u[2 * i + 3];
                    free[i] = short_chord_free(x0, y0, x1, y1) ||
                              segment_free_between_free_points(g, x0, y0, x1, y1, fr);
                }
                checks += n - 1;
                return free;
            }
        };

        bool turns(const std::vector<double> &c, int64_t i)
        {
            const double ax = c[2 * i] - c[2 * i - 2], ay = c[2 * i + 1] - c[2 * i - 1];
            const double bx = c[2 * i + 2] - c[2 * i], by = c[2 * i + 3] - c[2 * i + 1];
            const double cross = ax * by - ay * bx;
            return std::fabs(cross) > 1e-12 * std::hypot(ax, ay) * std::hypot(bx, by) || ax * bx + ay * by < 0.0;
        }
    }  // namespace

    SmoothOutput smooth_bspline(const GridView &g, const FreeRadius *fr, const double *p, int64_t n, double ox,
                                double oy, double res, double h, double min_edge, int64_t max_repairs,
                                double max_samples, Clock::time_point deadline)
    {
        SmoothOutput out;
        DeadlinePoll dl(deadline);
        Chords chords{g, fr, ox, oy, res};
        chords.dl = &dl;
        auto stop = [&]() {
            out.status = SmoothStatus::Stopped;
            out.checks = chords.checks;
            return out;
        };
        if (dl.now())
            return stop();
        const double sx = p[0], sy = p[1], gx = p[2 * n - 2], gy = p[2 * n - 1];
        std::vector<double> ctrl;  // consecutive duplicates dropped
        for (int64_t i = 0; i < n; ++i)
            if (i == 0 || p[2 * i] != p[2 * i - 2] || p[2 * i + 1] != p[2 * i - 1])
            {
                ctrl.push_back(p[2 * i]);
                ctrl.push_back(p[2 * i + 1]);
            }
        const int64_t n_dedup = static_cast<int64_t>(ctrl.size() / 2);
        {
            const std::vector<uint8_t> poly = chords(ctrl);
            if (chords.stopped)
                return stop();
            out.bad_segments = static_cast<int64_t>(std::count(poly.begin(), poly.end(), 0));
            if (out.bad_segments > 0)
            {
                out.status = SmoothStatus::PolygonCollides;
                out.checks = chords.checks;
                return out;
            }
        }
        std::vector<int64_t> mult(static_cast<size_t>(n_dedup), 1);
        mult.front() = mult.back() = 3;
        while (true)
        {
            const int64_t m = static_cast<int64_t>(ctrl.size() / 2);
            std::vector<double> E;
            std::vector<int64_t> owner, first(static_cast<size_t>(m));
            for (int64_t i = 0; i < m; ++i)
            {
                first[i] = static_cast<int64_t>(owner.size());
                for (int64_t r = 0; r < mult[i]; ++r)
                {
                    E.push_back(ctrl[2 * i]);
                    E.push_back(ctrl[2 * i + 1]);
                    owner.push_back(i);
                }
            }
            // tripled interior corners: the curve passes through them at the first copy's index
            std::vector<int64_t> sharp_idx;
            std::vector<double> extra;
            for (int64_t i = 1; i + 1 < m; ++i)
                if (mult[i] >= 3)
                {
                    sharp_idx.push_back(i);
                    extra.push_back(static_cast<double>(first[i]));
                }
            const int64_t N = static_cast<int64_t>(E.size() / 2);
            BSplineSamples s = bspline_sample(E.data(), N, h, extra.data(), static_cast<int64_t>(extra.size()),
                                              max_samples);
            if (s.too_many)
            {
                out.status = SmoothStatus::TooManySamples;
                out.checks = chords.checks;
                return out;
            }
            std::vector<double> &curve = s.points;
            const int64_t ns = static_cast<int64_t>(s.u.size());
            curve[0] = sx;
            curve[1] = sy;
            curve[2 * ns - 2] = gx;
            curve[2 * ns - 1] = gy;
            for (size_t k = 0; k < sharp_idx.size(); ++k)
            {
                const auto it = std::lower_bound(s.u.begin(), s.u.end(), extra[k]);
                const int64_t at = it - s.u.begin();
                curve[2 * at] = ctrl[2 * sharp_idx[k]];
                curve[2 * at + 1] = ctrl[2 * sharp_idx[k] + 1];
            }
            const std::vector<uint8_t> free = chords(curve);
            if (chords.stopped)
                return stop();
            if (std::all_of(free.begin(), free.end(), [](uint8_t f) { return f != 0; }))
            {
                out.status = SmoothStatus::Ok;
                out.points = std::move(curve);
                out.control = std::move(E);
                out.sharp = static_cast<int64_t>(sharp_idx.size());
                out.inserted = m - n_dedup;
                out.checks = chords.checks;
                return out;
            }
            if (out.repairs >= max_repairs)
            {
                out.status = SmoothStatus::MaxRepairs;
                out.checks = chords.checks;
                return out;
            }
            // pieces touched by colliding chords
            const int64_t pieces = N - 3;
            std::vector<uint8_t> bad_piece(static_cast<size_t>(pieces), 0);
            for (int64_t i = 0; i + 1 < ns; ++i)
            {
                if (free[i])
                    continue;
                const int64_t j0 = std::min(static_cast<int64_t>(std::floor(s.u[i])), pieces - 1);
                const int64_t j1 = std::min(static_cast<int64_t>(std::ceil(s.u[i + 1])) - 1, pieces - 1);
                for (int64_t j = j0; j <= std::max(j0, j1); ++j)
                    bad_piece[j] = 1;
            }
            std::set<int64_t> split, sharpen;
            for (int64_t j = 0; j < pieces; ++j)
            {
                if (!bad_piece[j])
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
            {
                out.status = SmoothStatus::CannotRefine;
                out.checks = chords.checks;
                return out;
            }
            for (int64_t i : sharpen)
                mult[i] = 3;
            if (!split.empty())
            {
                std::vector<double> nc;
                std::vector<int64_t> nm;
                nc.reserve(ctrl.size() + 2 * split.size());
                auto it = split.begin();
                for (int64_t i = 0; i < m; ++i)
                {
                    nc.push_back(ctrl[2 * i]);
                    nc.push_back(ctrl[2 * i + 1]);
                    nm.push_back(mult[i]);
                    if (it != split.end() && *it == i)
                    {
                        nc.push_back(0.5 * (ctrl[2 * i] + ctrl[2 * i + 2]));
                        nc.push_back(0.5 * (ctrl[2 * i + 1] + ctrl[2 * i + 3]));
                        nm.push_back(1);
                        ++it;
                    }
                }
                ctrl.swap(nc);
                mult.swap(nm);
            }
            ++out.repairs;
        }
    }
}  // namespace oia
