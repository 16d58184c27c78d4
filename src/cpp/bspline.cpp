// bspline.cpp

#include "bspline.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        // dense parameters per spacing of control-window length (arc length is summed over them)
        constexpr double DENSITY = 4.0;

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

    BSplineSamples bspline_sample(const double *E, int64_t N, double h, const double *extra_u, int64_t n_extra,
                                  double max_samples)
    {
        BSplineSamples out;
        const int64_t pieces = N - 3;
        // the control-window length bounds each piece's length: dense parameters per piece
        std::vector<double> win(static_cast<size_t>(N - 1));
        for (int64_t i = 0; i + 1 < N; ++i)
            win[i] = std::hypot(E[2 * i + 2] - E[2 * i], E[2 * i + 3] - E[2 * i + 1]);
        std::vector<int64_t> nd(static_cast<size_t>(pieces));
        double total_poly = 0.0;
        for (int64_t j = 0; j < pieces; ++j)
        {
            const double poly = win[j] + win[j + 1] + win[j + 2];
            total_poly += poly;
            nd[j] = std::max<int64_t>(4, static_cast<int64_t>(std::ceil(DENSITY * poly / h)));
        }
        if (total_poly / h > max_samples)
        {
            out.too_many = true;
            return out;
        }
        // One streaming pass over the dense points: the cumulative chord length S grows over the
        // dense parameters U (flat runs dropped); every target arc length k h is interpolated in the
        // first dense interval (S_prev, S_cur] that reaches it, as np.interp over (S, U) would.
        std::vector<double> u;
        u.reserve(static_cast<size_t>(total_poly / h) + 2);
        bool first = true;
        double px = 0.0, py = 0.0, acc = 0.0, u_prev = 0.0, s_prev = 0.0;
        int64_t k = 1;  // next target k h (k = 0 is u = 0)
        auto add = [&](const Piece &P, double uu, double t) {
            double x, y;
            P.at(t, x, y);
            if (first)
            {
                first = false;
                u.push_back(uu);
                u_prev = uu;
            }
            else
            {
                const double ex = x - px, ey = y - py;
                const double step = std::sqrt(ex * ex + ey * ey);
                if (step > 0.0)
                {
                    acc += step;
                    for (double target = static_cast<double>(k) * h; target <= acc; target = static_cast<double>(++k) * h)
                    {
                        const double f = std::clamp((target - s_prev) / (acc - s_prev), 0.0, 1.0);
                        u.push_back(u_prev + f * (uu - u_prev));
                    }
                    u_prev = uu;
                    s_prev = acc;
                }
            }
            px = x;
            py = y;
        };
        for (int64_t j = 0; j < pieces; ++j)
        {
            const Piece P(E, j);
            for (int64_t i = 0; i < nd[j]; ++i)
            {
                const double t = static_cast<double>(i) / static_cast<double>(nd[j]);
                add(P, static_cast<double>(j) + t, t);
            }
        }
        add(Piece(E, pieces - 1), static_cast<double>(pieces), 1.0);
        const double L = acc;
        if (L == 0.0)
            u = {0.0, static_cast<double>(pieces)};
        else
        {
            // samples at k h for k < m, then the end (s = L); targets past (m - 1) h are dropped
            const int64_t m = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(L / h - 1e-9)));
            u.resize(static_cast<size_t>(m + 1));
            u[0] = 0.0;
            u[m] = static_cast<double>(pieces);
        }
        if (n_extra > 0)
        {
            for (int64_t i = 0; i < n_extra; ++i)
                u.push_back(std::clamp(extra_u[i], 0.0, static_cast<double>(pieces)));
            std::sort(u.begin(), u.end());
            u.erase(std::unique(u.begin(), u.end()), u.end());
        }
        out.points.resize(2 * u.size());
        bspline_eval(E, N, u.data(), static_cast<int64_t>(u.size()), out.points.data());
        out.u = std::move(u);
        return out;
    }
}  // namespace oia
