// bspline.h
// ---------
// Cubic uniform B-spline (the paper's eq. (8)) of a control sequence, sampled at even
// arc length: the sampling half of smoothing.py's repair loop, in one pass.

#ifndef OMPL_IMPROVED_ASTAR_BSPLINE_
#define OMPL_IMPROVED_ASTAR_BSPLINE_

#include <cstdint>
#include <vector>

namespace oia
{
    struct BSplineSamples
    {
        std::vector<double> points;  ///< (n, 2)
        std::vector<double> u;       ///< (n,) global curve parameter (piece index + local t)
        bool too_many = false;       ///< the spacing is too small for the curve (nothing sampled)
    };

    /// Evaluate the spline of control points E (N >= 4, (N, 2)) at parameters u in [0, N - 3].
    void bspline_eval(const double *E, int64_t N, const double *u, int64_t n, double *out);

    /// smoothing.bspline_points: samples about `spacing` apart in arc length (the last gap
    /// may be shorter), end parameters exactly 0 and N - 3, plus the parameters extra_u
    /// (clipped, merged, duplicates dropped). max_samples bounds the dense evaluation.
    BSplineSamples bspline_sample(const double *E, int64_t N, double spacing, const double *extra_u, int64_t n_extra,
                                  double max_samples);
}  // namespace oia

#endif
