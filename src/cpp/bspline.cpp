// bspline.cpp

#include "bspline.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        // dense parameters per spacing of control-window length (the arc length is summed over them)
        constexpr double DENSITY = 1.0;
        // samples closer than this in t (or to t = 1) are dropped: u = j + t stays increasing and < j + 1
        constexpr double T_GAP = 1e-9;

        // rows = t^3, t^2, t, 1 (the paper's eq. (8), divided by 6)
        constexpr double M[4][4] = {{-1.0 / 6.0, 3.0 / 6.0, -3.0 / 6.0, 1.0 / 6.0},
                                    {3.0 / 6.0, -6.0 / 6.0, 3.0 / 6.0, 0.0},
                                    {-3.0 / 6.0, 0.0, 3.0 / 6.0, 0.0},
                                    {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0}};

        // x(t) = ((a t + b) t + c) t + d for piece j: coefficients M . [E_j .. E_j+3]
        struct Piece
        {
            double ax, bx, cx, dx, ay, by, cy, dy;

            Piece(const double *E, int64_t j)
            {
                double c[4][2];
                for (int r = 0; r < 4; ++r)
                {
                    c[r][0] = c[r][1] = 0.0;
                    for (int k = 0; k < 4; ++k)
                    {
                        c[r][0] += M[r][k] * E[2 * (j + k)];
                        c[r][1] += M[r][k] * E[2 * (j + k) + 1];
                    }
                }
                ax = c[0][0], bx = c[1][0], cx = c[2][0], dx = c[3][0];
                ay = c[0][1], by = c[1][1], cy = c[2][1], dy = c[3][1];
            }

            void at(double t, double &x, double &y) const
            {
                x = ((ax * t + bx) * t + cx) * t + dx;
                y = ((ay * t + by) * t + cy) * t + dy;
            }
        };

        inline int64_t piece_of(double u, int64_t pieces)
        {
            int64_t j = static_cast<int64_t>(std::floor(u));
            return std::clamp<int64_t>(j, 0, pieces - 1);
        }

    }  // namespace

    void bspline_eval(const double *E, int64_t N, const double *u, int64_t n, double *out)
    {
        const int64_t pieces = N - 3;
        int64_t cur = -1;
        Piece P(E, 0);
        for (int64_t i = 0; i < n; ++i)
        {
            const int64_t j = piece_of(u[i], pieces);
            if (j != cur)
            {
                P = Piece(E, j);
                cur = j;
            }
            P.at(u[i] - static_cast<double>(j), out[2 * i], out[2 * i + 1]);
        }
    }

    void bspline_point(const double *E, int64_t j, double t, double &x, double &y) { Piece(E, j).at(t, x, y); }

    double bspline_window_length(const double *E, int64_t j)
    {
        const double *e = E + 2 * j;
        auto len = [](double dx, double dy) { return std::sqrt(dx * dx + dy * dy); };
        return (len(e[2] - e[0], e[3] - e[1]) + len(e[4] - e[2], e[5] - e[3])) + len(e[6] - e[4], e[7] - e[5]);
    }

    int64_t bspline_piece_samples(const double *E, int64_t j, double h, std::vector<double> &t_out,
                                  std::vector<double> &xy_out, std::vector<double> &S)
    {
        const Piece P(E, j);
        const int64_t nd = std::max<int64_t>(4, static_cast<int64_t>(std::ceil(DENSITY * bspline_window_length(E, j) / h)));
        // cumulative chord length over the dense parameters i / nd (points, then the steps' square
        // roots, then their running sum: independent square roots pipeline)
        S.resize(static_cast<size_t>(3 * (nd + 1)));
        double *X = S.data() + (nd + 1), *Y = X + (nd + 1);
        const double inv = 1.0 / static_cast<double>(nd);
        for (int64_t i = 0; i <= nd; ++i)
            P.at(static_cast<double>(i) * inv, X[i], Y[i]);
        const double x0 = X[0], y0 = Y[0];
        S[0] = 0.0;
        for (int64_t i = 1; i <= nd; ++i)
        {
            const double ex = X[i] - X[i - 1], ey = Y[i] - Y[i - 1];
            S[i] = std::sqrt(ex * ex + ey * ey);
        }
        for (int64_t i = 1; i <= nd; ++i)
            S[i] += S[i - 1];
        t_out.push_back(0.0);
        xy_out.push_back(x0);
        xy_out.push_back(y0);
        const double L = S[nd];
        if (!(L > 0.0))
            return 1;
        const int64_t m = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(L / h - 1e-9)));
        int64_t count = 1, i = 1;
        double t_last = 0.0;
        for (int64_t k = 1; k < m; ++k)
        {
            const double target = L * static_cast<double>(k) / static_cast<double>(m);
            while (i < nd && S[i] < target)
                ++i;
            // S[i - 1] < target <= S[i] (the first dense point that reaches it)
            const double f = std::clamp((target - S[i - 1]) / (S[i] - S[i - 1]), 0.0, 1.0);
            const double ta = static_cast<double>(i - 1) * inv, tb = static_cast<double>(i) * inv;
            const double t = ta + f * (tb - ta);
            if (!(t > t_last + T_GAP) || !(t < 1.0 - T_GAP))
                continue;
            double x, y;
            P.at(t, x, y);
            t_out.push_back(t);
            xy_out.push_back(x);
            xy_out.push_back(y);
            t_last = t;
            ++count;
        }
        return count;
    }

    BSplineSamples bspline_sample(const double *E, int64_t N, double h, const double *extra_u, int64_t n_extra,
                                  double max_samples)
    {
        BSplineSamples out;
        const int64_t pieces = N - 3;
        double total_poly = 0.0;
        for (int64_t j = 0; j < pieces; ++j)
            total_poly += bspline_window_length(E, j);
        if (total_poly / h > max_samples)
        {
            out.too_many = true;
            return out;
        }
        std::vector<double> t, scratch;
        for (int64_t j = 0; j < pieces; ++j)
        {
            t.clear();
            bspline_piece_samples(E, j, h, t, out.points, scratch);
            for (double tt : t)
                out.u.push_back(static_cast<double>(j) + tt);
        }
        double ex, ey;
        Piece(E, pieces - 1).at(1.0, ex, ey);
        out.u.push_back(static_cast<double>(pieces));
        out.points.push_back(ex);
        out.points.push_back(ey);
        if (n_extra > 0)
        {
            // extra parameters not sampled yet, evaluated like bspline_eval, merged in order
            std::vector<double> extra;
            for (int64_t i = 0; i < n_extra; ++i)
            {
                const double v = std::clamp(extra_u[i], 0.0, static_cast<double>(pieces));
                if (!std::binary_search(out.u.begin(), out.u.end(), v))
                    extra.push_back(v);
            }
            std::sort(extra.begin(), extra.end());
            extra.erase(std::unique(extra.begin(), extra.end()), extra.end());
            if (!extra.empty())
            {
                std::vector<double> ep(2 * extra.size());
                bspline_eval(E, N, extra.data(), static_cast<int64_t>(extra.size()), ep.data());
                std::vector<double> u2, p2;
                u2.reserve(out.u.size() + extra.size());
                p2.reserve(out.points.size() + ep.size());
                size_t a = 0, b = 0;
                while (a < out.u.size() || b < extra.size())
                {
                    if (b == extra.size() || (a < out.u.size() && out.u[a] < extra[b]))
                    {
                        u2.push_back(out.u[a]);
                        p2.push_back(out.points[2 * a]);
                        p2.push_back(out.points[2 * a + 1]);
                        ++a;
                    }
                    else
                    {
                        u2.push_back(extra[b]);
                        p2.push_back(ep[2 * b]);
                        p2.push_back(ep[2 * b + 1]);
                        ++b;
                    }
                }
                out.u.swap(u2);
                out.points.swap(p2);
            }
        }
        return out;
    }
}  // namespace oia
