// bspline.h
// ---------
// Cubic uniform B-spline (the paper's eq. (8)) of a control sequence, sampled at even
// arc length piece by piece: the samples of piece j depend only on its four control
// points, so a repair that changes a few control points re-samples only the pieces
// whose windows hold them (smooth.cpp).

#ifndef OMPL_IMPROVED_ASTAR_BSPLINE_
#define OMPL_IMPROVED_ASTAR_BSPLINE_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace oia
{
    namespace bspline_detail
    {
        // rows = t^3, t^2, t, 1 (the paper's eq. (8), divided by 6)
        constexpr double M[4][4] = {{-1.0 / 6.0, 3.0 / 6.0, -3.0 / 6.0, 1.0 / 6.0},
                                    {3.0 / 6.0, -6.0 / 6.0, 3.0 / 6.0, 0.0},
                                    {-3.0 / 6.0, 0.0, 3.0 / 6.0, 0.0},
                                    {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0}};
        // dense parameters per spacing of control-window length (the arc length is summed over them)
        constexpr double DENSITY = 1.0;
        // samples closer than this in t (or to t = 1) are dropped: u = j + t stays increasing and < j + 1
        constexpr double T_GAP = 1e-9;

        // std::ceil(v) without a libm call for 0 <= v < 2^52 (the same value; std::ceil otherwise)
        inline double ceil_nonneg(double v)
        {
            if (!(v >= 0.0 && v < 4503599627370496.0))
                return std::ceil(v);
            const double t = static_cast<double>(static_cast<int64_t>(v));
            return t < v ? t + 1.0 : t;
        }
    }  // namespace bspline_detail

    /// Piece j of a control sequence E as x(t) = ((a t + b) t + c) t + d: coefficients M . [E_j .. E_j+3]
    /// (each a sum 0 + M_r0 E_j + .. + M_r3 E_j+3 in that order). With SSE2 the x and y halves of
    /// every step are one two-lane instruction: the same IEEE operations, the same bits.
    struct BSplinePiece
    {
        alignas(16) double a[2], b[2], c[2], d[2];  ///< [x, y] coefficients of t^3, t^2, t, 1

        BSplinePiece(const double *E, int64_t j)
        {
            using bspline_detail::M;
            const double *e = E + 2 * j;
            double *out[4] = {a, b, c, d};
#if defined(__SSE2__)
            const __m128d p0 = _mm_loadu_pd(e), p1 = _mm_loadu_pd(e + 2), p2 = _mm_loadu_pd(e + 4),
                          p3 = _mm_loadu_pd(e + 6);
            for (int r = 0; r < 4; ++r)
            {
                __m128d v = _mm_add_pd(_mm_setzero_pd(), _mm_mul_pd(_mm_set1_pd(M[r][0]), p0));
                v = _mm_add_pd(v, _mm_mul_pd(_mm_set1_pd(M[r][1]), p1));
                v = _mm_add_pd(v, _mm_mul_pd(_mm_set1_pd(M[r][2]), p2));
                v = _mm_add_pd(v, _mm_mul_pd(_mm_set1_pd(M[r][3]), p3));
                _mm_store_pd(out[r], v);
            }
#else
            for (int r = 0; r < 4; ++r)
                for (int q = 0; q < 2; ++q)
                {
                    double v = 0.0;
                    for (int k = 0; k < 4; ++k)
                        v += M[r][k] * e[2 * k + q];
                    out[r][q] = v;
                }
#endif
        }

        /// the point at t into xy[0], xy[1]
        void at(double t, double *xy) const
        {
#if defined(__SSE2__)
            const __m128d tt = _mm_set1_pd(t);
            __m128d v = _mm_add_pd(_mm_mul_pd(_mm_load_pd(a), tt), _mm_load_pd(b));
            v = _mm_add_pd(_mm_mul_pd(v, tt), _mm_load_pd(c));
            v = _mm_add_pd(_mm_mul_pd(v, tt), _mm_load_pd(d));
            _mm_storeu_pd(xy, v);
#else
            xy[0] = ((a[0] * t + b[0]) * t + c[0]) * t + d[0];
            xy[1] = ((a[1] * t + b[1]) * t + c[1]) * t + d[1];
#endif
        }

        void at(double t, double &x, double &y) const
        {
            double xy[2];
            at(t, xy);
            x = xy[0], y = xy[1];
        }

        /// The Bezier points (8 values) of the piece between parameters a < b: the end points and
        /// the end tangents times (b - a) / 3 of the cubic, so the piece over [a, b] lies in their
        /// convex hull (up to rounding).
        void hull(double ta, double tb, double *o) const
        {
            const double dt = (tb - ta) / 3.0;
            double pa[2], pb[2];
            at(ta, pa);
            at(tb, pb);
            for (int q = 0; q < 2; ++q)
            {
                const double da = (3.0 * a[q] * ta + 2.0 * b[q]) * ta + c[q];
                const double db = (3.0 * a[q] * tb + 2.0 * b[q]) * tb + c[q];
                o[q] = pa[q];
                o[2 + q] = pa[q] + dt * da;
                o[4 + q] = pb[q] - dt * db;
                o[6 + q] = pb[q];
            }
        }
    };

    /// Length of piece j's control window (|E_j E_j+1| + |E_j+1 E_j+2|) + |E_j+2 E_j+3|: a bound
    /// of the piece's arc length.
    inline double bspline_window_length(const double *E, int64_t j)
    {
        const double *e = E + 2 * j;
        auto len = [](double dx, double dy) { return std::sqrt(dx * dx + dy * dy); };
        return (len(e[2] - e[0], e[3] - e[1]) + len(e[4] - e[2], e[5] - e[3])) + len(e[6] - e[4], e[7] - e[5]);
    }

    /// The arc-length table of piece P: S[0] = 0, S[i] = S[i - 1] + |p_i - p_i-1| for i = 1 .. nd,
    /// p_i = P.at(i * inv) (p_0 = (x0, y0)), each step and sum in that order (the same bits on every
    /// machine: lanes of independent points, IEEE operations, no fused multiply-add).
    void bspline_dense_table(const BSplinePiece &P, int64_t nd, double inv, double x0, double y0, double *S);

    /// Dense parameters of a piece's arc-length table (BSplinePieceSampler::dense()): the table
    /// holds the points at t = i / nd, i = 0 .. nd.
    inline int64_t bspline_dense_count(double window, double h)
    {
        return std::max<int64_t>(4, static_cast<int64_t>(bspline_detail::ceil_nonneg(bspline_detail::DENSITY * window / h)));
    }

    /// The samples of piece j (bspline_piece_samples' rule, see there): the dense arc-length table
    /// is built by the constructor; take_all() places the samples, param() / kept() / point()
    /// single ones (a caller looking at a few chords around a collision).
    class BSplinePieceSampler
    {
      public:
        /// scratch: a reusable buffer (holds the table while the sampler is used)
        /// window: bspline_window_length(E, j) when the caller has it
        BSplinePieceSampler(const double *E, int64_t j, double h, std::vector<double> &scratch, double window = -1.0)
          : P_(E, j)
        {
            if (window < 0.0)
                window = bspline_window_length(E, j);
            nd_ = bspline_dense_count(window, h);
            // cumulative chord length over the dense parameters i / nd, in one pass (the points are
            // independent of one another: only the running sum is a chain)
            // (grown only: no zero-filling once warm; take_all() places its work after the table)
            if (scratch.size() < static_cast<size_t>(nd_ + 1))
                scratch.resize(static_cast<size_t>(nd_ + 1));
            scratch_ = &scratch;
            S_ = scratch.data();
            inv_ = 1.0 / static_cast<double>(nd_);
            P_.at(0.0, x0_, y0_);
            bspline_dense_table(P_, nd_, inv_, x0_, y0_, S_);
            L_ = S_[nd_];
            m_ = L_ > 0.0 ? std::max<int64_t>(1, static_cast<int64_t>(bspline_detail::ceil_nonneg(L_ / h - 1e-9))) : 1;
        }

        /// The piece's samples (bspline_piece_samples' rule: t = 0 first, then the kept arc-length
        /// targets 1 .. m - 1) into xy (room for bound() (x, y) pairs) and their parameters into t
        /// (room for bound()): their count. In passes of independent steps (the targets' divisions,
        /// the walk through the table, the interpolations, then the T_GAP rule and the points), so
        /// the divisions pipeline instead of each waiting for the walk. Call it once.
        int64_t take_all(double *xy, double *t)
        {
            using bspline_detail::T_GAP;
            const size_t need = static_cast<size_t>(nd_ + 1 + 2 * m_);
            if (scratch_->size() < need)
            {
                scratch_->resize(need);
                S_ = scratch_->data();
            }
            double *tg = S_ + (nd_ + 1), *tt = tg + m_;  // targets, then parameters (k = 1 .. m - 1)
            const double L = L_, m = static_cast<double>(m_);
            for (int64_t k = 1; k < m_; ++k)
                tg[k] = L * static_cast<double>(k) / m;
            for (int64_t k = 1, i = 1; k < m_; ++k)
            {
                while (i < nd_ && S_[i] < tg[k])
                    ++i;
                tt[k] = static_cast<double>(i);  // (the dense index, exact)
            }
            for (int64_t k = 1; k < m_; ++k)
                tt[k] = param_in(tg[k], static_cast<int64_t>(tt[k]));
            xy[0] = x0_, xy[1] = y0_;
            t[0] = 0.0;
            int64_t w = 1;
            double last = 0.0;
            for (int64_t k = 1; k < m_; ++k)
            {
                const double v = tt[k];
                if (!(v > last + T_GAP) || !(v < 1.0 - T_GAP))
                    continue;
                P_.at(v, xy + 2 * w);
                t[w++] = last = v;
            }
            return w;
        }

        /// The parameter of arc-length target k (0 <= k < m, k = 0: t = 0) as take_all() computes it
        /// (the same bits), without the ones before.
        double param(int64_t k) const
        {
            if (k == 0)
                return 0.0;
            const double target = L_ * static_cast<double>(k) / static_cast<double>(m_);
            // the first dense point in [1, nd) that reaches the target, else nd: where take_all()'s
            // forward walk stops (every point before it is below the earlier, smaller targets)
            const int64_t i = std::lower_bound(S_ + 1, S_ + nd_, target) - S_;
            return param_in(target, i);
        }

        /// True if target k (0 <= k < m) is certainly one of take_all()'s samples: k = 0, or its
        /// parameter is more than T_GAP past target k - 1's (so past every sample before it)
        /// and below 1 - T_GAP. Its point: point(param(k)).
        bool kept(int64_t k, double tk) const
        {
            using bspline_detail::T_GAP;
            return k == 0 || (tk > param(k - 1) + T_GAP && tk < 1.0 - T_GAP);
        }

        void point(double t, double &x, double &y) const
        {
            if (t == 0.0)
                x = x0_, y = y0_;
            else
                P_.at(t, x, y);
        }

        /// The Bezier points (8 values) of the piece between parameters a < b (BSplinePiece::hull).
        void sub_hull(double a, double b, double *o) const { P_.hull(a, b, o); }

        /// the dense table: the cumulative chord length of the nd + 1 points at t = i / nd
        int64_t dense() const { return nd_; }
        const double *dense_s() const { return S_; }
        double length() const { return L_; }

        /// samples the constructor's table allows at most (t = 0 included)
        int64_t bound() const { return m_; }

      private:
        // S[i - 1] < target <= S[i] (the first dense point that reaches it): linear in t between them
        double param_in(double target, int64_t i) const
        {
            const double f = std::clamp((target - S_[i - 1]) / (S_[i] - S_[i - 1]), 0.0, 1.0);
            const double ta = static_cast<double>(i - 1) * inv_, tb = static_cast<double>(i) * inv_;
            return ta + f * (tb - ta);
        }

        BSplinePiece P_;
        std::vector<double> *scratch_ = nullptr;
        double *S_ = nullptr;
        int64_t nd_ = 0, m_ = 1;
        double inv_ = 0.0, L_ = 0.0, x0_ = 0.0, y0_ = 0.0;
    };

    struct BSplineSamples
    {
        std::vector<double> points;  ///< (n, 2)
        std::vector<double> u;       ///< (n,) global curve parameter (piece index + local t)
        bool too_many = false;       ///< the spacing is too small for the curve (nothing sampled)
    };

    /// Evaluate the spline of control points E (N >= 4, (N, 2)) at parameters u in [0, N - 3].
    void bspline_eval(const double *E, int64_t N, const double *u, int64_t n, double *out);

    /// The point of piece j at local parameter t in [0, 1].
    void bspline_point(const double *E, int64_t j, double t, double &x, double &y);

    /// The samples of piece j: t = 0 first, then ceil(L / spacing) - 1 more at even arc length
    /// within the piece (L its arc length, so every gap, including the one to the next piece's
    /// t = 0, is at most spacing up to the dense approximation), all t in [0, 1 - 1e-9] and
    /// increasing by more than 1e-9. Appends t and the points (x, y); returns their count.
    /// A function of E_j .. E_j+3 and spacing only. scratch: a reusable buffer.
    int64_t bspline_piece_samples(const double *E, int64_t j, double spacing, std::vector<double> &t_out,
                                  std::vector<double> &xy_out, std::vector<double> &scratch);

    /// smoothing.bspline_points: the samples of every piece (u = j + t), then the end
    /// u = N - 3, plus the parameters extra_u (clipped, merged, duplicates dropped).
    /// too_many when the summed window lengths / spacing exceed max_samples.
    BSplineSamples bspline_sample(const double *E, int64_t N, double spacing, const double *extra_u, int64_t n_extra,
                                  double max_samples);
}  // namespace oia

#endif
