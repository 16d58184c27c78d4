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
    }  // namespace bspline_detail

    /// Piece j of a control sequence E as x(t) = ((a t + b) t + c) t + d: coefficients M . [E_j .. E_j+3].
    struct BSplinePiece
    {
        double ax, bx, cx, dx, ay, by, cy, dy;

        BSplinePiece(const double *E, int64_t j)
        {
            using bspline_detail::M;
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

        /// The Bezier points (8 values) of the piece between parameters a < b: the end points and
        /// the end tangents times (b - a) / 3 of the cubic, so the piece over [a, b] lies in their
        /// convex hull (up to rounding).
        void hull(double a, double b, double *o) const
        {
            const double d = (b - a) / 3.0;
            double xa, ya, xb, yb;
            at(a, xa, ya);
            at(b, xb, yb);
            const double dxa = (3.0 * ax * a + 2.0 * bx) * a + cx, dya = (3.0 * ay * a + 2.0 * by) * a + cy;
            const double dxb = (3.0 * ax * b + 2.0 * bx) * b + cx, dyb = (3.0 * ay * b + 2.0 * by) * b + cy;
            o[0] = xa, o[1] = ya;
            o[2] = xa + d * dxa, o[3] = ya + d * dya;
            o[4] = xb - d * dxb, o[5] = yb - d * dyb;
            o[6] = xb, o[7] = yb;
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

    /// The samples of piece j one at a time (bspline_piece_samples' rule, see there): the
    /// dense arc-length table is built by the constructor, each next() places one more sample,
    /// so a caller that stops at the first colliding chord evaluates no sample after it.
    class BSplinePieceSampler
    {
      public:
        /// scratch: a reusable buffer (holds the table while the sampler is used)
        /// window: bspline_window_length(E, j) when the caller has it
        BSplinePieceSampler(const double *E, int64_t j, double h, std::vector<double> &scratch, double window = -1.0)
          : P_(E, j)
        {
            using bspline_detail::DENSITY;
            if (window < 0.0)
                window = bspline_window_length(E, j);
            nd_ = std::max<int64_t>(4, static_cast<int64_t>(std::ceil(DENSITY * window / h)));
            // cumulative chord length over the dense parameters i / nd (points, then the steps' square
            // roots, then their running sum: independent square roots pipeline)
            scratch.resize(static_cast<size_t>(3 * (nd_ + 1)));
            S_ = scratch.data();
            double *X = S_ + (nd_ + 1), *Y = X + (nd_ + 1);
            inv_ = 1.0 / static_cast<double>(nd_);
            for (int64_t i = 0; i <= nd_; ++i)
                P_.at(static_cast<double>(i) * inv_, X[i], Y[i]);
            x0_ = X[0], y0_ = Y[0];
            S_[0] = 0.0;
            int64_t i = 1;
#if defined(__SSE2__)
            // two square roots an instruction (IEEE square roots: the same bits as std::sqrt)
            for (; i + 1 <= nd_; i += 2)
            {
                const __m128d ex = _mm_sub_pd(_mm_loadu_pd(X + i), _mm_loadu_pd(X + i - 1));
                const __m128d ey = _mm_sub_pd(_mm_loadu_pd(Y + i), _mm_loadu_pd(Y + i - 1));
                _mm_storeu_pd(S_ + i, _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(ex, ex), _mm_mul_pd(ey, ey))));
            }
#endif
            for (; i <= nd_; ++i)
            {
                const double ex = X[i] - X[i - 1], ey = Y[i] - Y[i - 1];
                S_[i] = std::sqrt(ex * ex + ey * ey);
            }
            for (int64_t i = 1; i <= nd_; ++i)
                S_[i] += S_[i - 1];
            L_ = S_[nd_];
            m_ = L_ > 0.0 ? std::max<int64_t>(1, static_cast<int64_t>(std::ceil(L_ / h - 1e-9))) : 1;
        }

        /// The next sample (t = 0 first); false when the piece has no more.
        bool next(double &t, double &x, double &y)
        {
            using bspline_detail::T_GAP;
            if (k_ == 0)
            {
                k_ = 1;
                t = 0.0, x = x0_, y = y0_;
                return true;
            }
            for (; k_ < m_; ++k_)
            {
                const double target = L_ * static_cast<double>(k_) / static_cast<double>(m_);
                while (i_ < nd_ && S_[i_] < target)
                    ++i_;
                const double tt = param_in(target, i_);
                if (!(tt > t_last_ + T_GAP) || !(tt < 1.0 - T_GAP))
                    continue;
                P_.at(tt, x, y);
                t = t_last_ = tt;
                ++k_;
                return true;
            }
            return false;
        }

        /// The parameter of arc-length target k (0 <= k < m, k = 0: t = 0) as next() computes it
        /// (the same bits), without stepping through the ones before.
        double param(int64_t k) const
        {
            if (k == 0)
                return 0.0;
            const double target = L_ * static_cast<double>(k) / static_cast<double>(m_);
            // the first dense point in [1, nd) that reaches the target, else nd: where next()'s
            // forward scan stops (every point before it is below the earlier, smaller targets)
            const int64_t i = std::lower_bound(S_ + 1, S_ + nd_, target) - S_;
            return param_in(target, i);
        }

        /// True if target k (0 <= k < m) is certainly one of next()'s samples: k = 0, or its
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

        /// the dense table: nd + 1 points (x, y) at t = i / nd and their cumulative chord length
        int64_t dense() const { return nd_; }
        const double *dense_s() const { return S_; }
        const double *dense_x() const { return S_ + (nd_ + 1); }
        const double *dense_y() const { return S_ + 2 * (nd_ + 1); }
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
        double *S_ = nullptr;
        int64_t nd_ = 0, m_ = 1, k_ = 0, i_ = 1;
        double inv_ = 0.0, L_ = 0.0, x0_ = 0.0, y0_ = 0.0, t_last_ = 0.0;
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
