// bspline.h
// ---------
// Cubic uniform B-spline (the paper's eq. (8)) of a control sequence, sampled at even
// arc length piece by piece: the samples of piece j depend only on its four control
// points, so a repair that changes a few control points re-samples only the pieces
// whose windows hold them (smooth.cpp).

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

    /// The point of piece j at local parameter t in [0, 1].
    void bspline_point(const double *E, int64_t j, double t, double &x, double &y);

    /// Length of piece j's control window (|E_j E_j+1| + |E_j+1 E_j+2|) + |E_j+2 E_j+3|: a bound
    /// of the piece's arc length.
    double bspline_window_length(const double *E, int64_t j);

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
