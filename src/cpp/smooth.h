// smooth.h
// --------
// The collision-free cubic B-spline of smoothing.py (sampling, chord checks and the
// repair loop) in one compiled call over the exact grid line of sight. Same rules as
// the NumPy loop: tripled end points, repair by bisecting the control edges of the
// pieces whose chords collide, sharp (tripled) corners when the edges are shorter than
// min_edge, and a status instead of a curve whenever the curve cannot be made free.

#ifndef OMPL_IMPROVED_ASTAR_SMOOTH_
#define OMPL_IMPROVED_ASTAR_SMOOTH_

#include "deadline.h"
#include "grid_view.h"
#include "line_of_sight.h"

#include <cstdint>
#include <vector>

namespace oia
{
    enum class SmoothStatus : int
    {
        Ok = 0,               ///< points is a collision-free sampled B-spline
        PolygonCollides = 1,  ///< the control polygon (input path) collides; bad_segments of them
        MaxRepairs = 2,       ///< still colliding after max_repairs rounds
        CannotRefine = 3,     ///< colliding where no control edge can be split nor corner sharpened
        TooManySamples = 4,   ///< the spacing is too small for the curve
        Stopped = 5           ///< the deadline passed before the curve was found free
    };

    struct SmoothOutput
    {
        SmoothStatus status = SmoothStatus::Ok;
        std::vector<double> points;   ///< (n, 2) world units (Ok only), ends bit-exact
        std::vector<double> control;  ///< (N, 2) the final expanded control sequence (Ok only)
        int64_t repairs = 0, sharp = 0, inserted = 0, bad_segments = 0;
        int64_t checks = 0;  ///< chords tested
    };

    /// p (n >= 2, (n, 2) world units, consecutive duplicates allowed, start != goal);
    /// cell units are (p - origin) / resolution; spacing and min_edge in world units.
    SmoothOutput smooth_bspline(const GridView &g, const FreeRadius *fr, const double *p, int64_t n, double ox,
                                double oy, double resolution, double spacing, double min_edge, int64_t max_repairs,
                                double max_samples, Clock::time_point deadline = NO_DEADLINE);
}  // namespace oia

#endif
