// bspline.cpp

#include "bspline.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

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

    namespace
    {
#if defined(__x86_64__) && defined(__GNUC__)
        // Four dense points a step with AVX (no FMA: the same IEEE operations as the scalar loop):
        // from point i (>= 1, the one before in q) while i + 3 <= nd; returns the next i.
        __attribute__((target("avx"))) int64_t dense_table_avx(const BSplinePiece &P, int64_t nd, double inv,
                                                                double *S, int64_t i, double &s, double &qx,
                                                                double &qy)
        {
            const __m256d ax = _mm256_set1_pd(P.a[0]), bx = _mm256_set1_pd(P.b[0]), cx = _mm256_set1_pd(P.c[0]),
                          dx = _mm256_set1_pd(P.d[0]), ay = _mm256_set1_pd(P.a[1]), by = _mm256_set1_pd(P.b[1]),
                          cy = _mm256_set1_pd(P.c[1]), dy = _mm256_set1_pd(P.d[1]), vinv = _mm256_set1_pd(inv);
            const __m256d four = _mm256_set1_pd(4.0);
            const double di = static_cast<double>(i);
            __m256d iv = _mm256_set_pd(di + 3.0, di + 2.0, di + 1.0, di);  // exact integers
            __m256d px = _mm256_set1_pd(qx), py = _mm256_set1_pd(qy);      // lane 3: the point before
            alignas(32) double r[4];
            for (; i + 3 <= nd; i += 4, iv = _mm256_add_pd(iv, four))
            {
                const __m256d t = _mm256_mul_pd(iv, vinv);
                const __m256d x = _mm256_add_pd(
                    _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(ax, t), bx), t), cx), t), dx);
                const __m256d y = _mm256_add_pd(
                    _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(ay, t), by), t), cy), t), dy);
                // (the point before each lane: lane 3 of the last step, then lanes 0 .. 2)
                const __m256d bxv = _mm256_shuffle_pd(_mm256_permute2f128_pd(px, x, 0x21), x, 5);
                const __m256d byv = _mm256_shuffle_pd(_mm256_permute2f128_pd(py, y, 0x21), y, 5);
                const __m256d ex = _mm256_sub_pd(x, bxv), ey = _mm256_sub_pd(y, byv);
                _mm256_store_pd(r, _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey))));
                s += r[0];
                S[i] = s;
                s += r[1];
                S[i + 1] = s;
                s += r[2];
                S[i + 2] = s;
                s += r[3];
                S[i + 3] = s;
                px = x, py = y;
            }
            alignas(32) double lx[4], ly[4];
            _mm256_store_pd(lx, px);
            _mm256_store_pd(ly, py);
            qx = lx[3], qy = ly[3];
            return i;
        }

        const bool HAS_AVX = __builtin_cpu_supports("avx");  // (set once at load, read-only)
#endif
    }  // namespace

    void bspline_dense_table(const BSplinePiece &P, int64_t nd, double inv, double x0, double y0, double *S)
    {
        S[0] = 0.0;
        int64_t i = 1;
        double s = 0.0, qx = x0, qy = y0;  // the point before i
#if defined(__x86_64__) && defined(__GNUC__)
        if (HAS_AVX && nd >= 4)
            i = dense_table_avx(P, nd, inv, S, i, s, qx, qy);
#endif
#if defined(__SSE2__)
        {
            // lanes = dense points i, i + 1: x and y of both, their steps, both square roots, then
            // the running sum in order
            const __m128d ax = _mm_set1_pd(P.a[0]), bx = _mm_set1_pd(P.b[0]), cx = _mm_set1_pd(P.c[0]),
                          dx = _mm_set1_pd(P.d[0]), ay = _mm_set1_pd(P.a[1]), by = _mm_set1_pd(P.b[1]),
                          cy = _mm_set1_pd(P.c[1]), dy = _mm_set1_pd(P.d[1]), vinv = _mm_set1_pd(inv);
            __m128d px = _mm_set_sd(qx), py = _mm_set_sd(qy);  // lane 0: the point before
            const double di = static_cast<double>(i);
            __m128d iv = _mm_set_pd(di + 1.0, di);  // (i, i + 1), exact integers
            const __m128d two = _mm_set1_pd(2.0);
            for (; i + 1 <= nd; i += 2, iv = _mm_add_pd(iv, two))
            {
                const __m128d t = _mm_mul_pd(iv, vinv);
                const __m128d x = _mm_add_pd(_mm_mul_pd(_mm_add_pd(_mm_mul_pd(_mm_add_pd(_mm_mul_pd(ax, t), bx), t), cx), t), dx);
                const __m128d y = _mm_add_pd(_mm_mul_pd(_mm_add_pd(_mm_mul_pd(_mm_add_pd(_mm_mul_pd(ay, t), by), t), cy), t), dy);
                const __m128d ex = _mm_sub_pd(x, _mm_shuffle_pd(px, x, 0)), ey = _mm_sub_pd(y, _mm_shuffle_pd(py, y, 0));
                const __m128d r = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(ex, ex), _mm_mul_pd(ey, ey)));
                s += _mm_cvtsd_f64(r);
                S[i] = s;
                s += _mm_cvtsd_f64(_mm_unpackhi_pd(r, r));
                S[i + 1] = s;
                px = _mm_unpackhi_pd(x, x), py = _mm_unpackhi_pd(y, y);
            }
            qx = _mm_cvtsd_f64(px), qy = _mm_cvtsd_f64(py);
        }
#endif
        for (; i <= nd; ++i)
        {
            double x, y;
            P.at(static_cast<double>(i) * inv, x, y);
            const double ex = x - qx, ey = y - qy;
            s += std::sqrt(ex * ex + ey * ey);
            S[i] = s;
            qx = x, qy = y;
        }
    }

    int64_t bspline_piece_samples(const double *E, int64_t j, double h, std::vector<double> &t_out,
                                  std::vector<double> &xy_out, std::vector<double> &S)
    {
        BSplinePieceSampler sampler(E, j, h, S);
        const size_t t0 = t_out.size(), p0 = xy_out.size(), bound = static_cast<size_t>(sampler.bound());
        t_out.resize(t0 + bound);
        xy_out.resize(p0 + 2 * bound);
        const int64_t count = sampler.take_all(xy_out.data() + p0, t_out.data() + t0);
        t_out.resize(t0 + static_cast<size_t>(count));
        xy_out.resize(p0 + 2 * static_cast<size_t>(count));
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
