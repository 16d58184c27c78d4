// bspline.cpp

#include "bspline.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        using Piece = BSplinePiece;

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

    int64_t bspline_piece_samples(const double *E, int64_t j, double h, std::vector<double> &t_out,
                                  std::vector<double> &xy_out, std::vector<double> &S)
    {
        BSplinePieceSampler sampler(E, j, h, S);
        int64_t count = 0;
        double t, x, y;
        while (sampler.next(t, x, y))
        {
            t_out.push_back(t);
            xy_out.push_back(x);
            xy_out.push_back(y);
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
