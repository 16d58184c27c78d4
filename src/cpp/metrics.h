// metrics.h
// ---------
// The vertex reduction of the path metrics (metrics.py): drop near-duplicate points,
// then, greedily, the interior vertices whose heading change from the last kept vertex
// is at most a tolerance. The same rules and the same libm calls (hypot, atan2,
// remainder) as the Python definition, so the same vertices are kept. Pure functions:
// no state, safe to call from any thread.

#ifndef OMPL_IMPROVED_ASTAR_METRICS_
#define OMPL_IMPROVED_ASTAR_METRICS_

#include "grid_view.h"

#include <cstdint>
#include <vector>

namespace oia
{
    /// metrics._dedup on pts (n, 2): the indices of the points kept when every point within
    /// eps = 1e-9 * max(1, the larger side of the bounding box) of the last kept point is
    /// dropped; the last point is kept (replacing the last kept one when that is within eps of
    /// it, unless that is the first). n < 2: every index.
    void dedup_indices(const double *pts, int64_t n, std::vector<int64_t> &kept);

    /// metrics._reduce: dedup_indices, then (when at least 3 points are left) the first and last
    /// kept point and every interior one whose heading change, from the chord of the last kept
    /// vertex to the next chord, wrapped by remainder(., 2 pi), exceeds tol_rad in magnitude.
    void reduce_indices(const double *pts, int64_t n, double tol_rad, std::vector<int64_t> &kept);

    /// metrics._densify on pts (n >= 2, (n, 2)): every segment split into
    /// max(1, ceil(length / spacing - 1e-6)) equal parts (vertices kept), the points computed as
    /// NumPy does (p_i + (k / parts) * (p_i+1 - p_i)), then the last point. Returns 0 and leaves
    /// out empty when no segment is split, 1 with out (m, 2) filled, 2 when more than
    /// max_points points would be made (nothing made).
    int densify(const double *pts, int64_t n, double spacing, int64_t max_points, std::vector<double> &out);

    /// The min_clearance metric: polyline_min_clearance (clearance.h) of pts (n, 2), the same
    /// value, found coarse to fine: a first pass over every stride-th segment (about 64 of them;
    /// every segment of a path of up to 128), searched up to 2 cells first (then, if none is that
    /// near, to the cap), gives a bound, then every segment is searched only up to it. The plain pass pays a search
    /// out to the distance so far for every segment before the path first comes near an
    /// obstacle (a curve of thousands of samples through open space); the bound cuts those short.
    /// Exact: the minimum does not depend on the order, and the bound is a segment's own value.
    double path_min_clearance(const GridView &g, const double *pts, int64_t n, double max_dist, bool border);

    struct BlockedCount;

    /// The clearance (cells) of a polyline of free cell centres linked by 8-neighbour moves (a
    /// diagonal one with both side cells free) when one of its points has an obstacle square (or,
    /// with border, the outside) as a 4-neighbour: 0.5, the value path_min_clearance computes;
    /// -1 for any other polyline (not decided here). Checked on the points themselves.
    double cell_chain_clearance(const GridView &g, const double *pts, int64_t n, bool border);

    /// path_min_clearance (the same value) with the grid's summed-area table bc (smooth.h; of the
    /// same grid): after the coarse pass, a segment whose box grown by the bound so far holds no
    /// blocked cell (and, with border, stays inside the grid) has no square nearer than the
    /// bound and is not searched. Long chords of open corridors and curves cost a table look-up.
    double path_min_clearance(const GridView &g, const BlockedCount &bc, const double *pts, int64_t n, double max_dist,
                              bool border);

    /// segment_free (line_of_sight.h) of every chord of pts (n, 2; cell units), the pipeline's
    /// collision flag: a chord whose box, grown past the snapping band, lies inside the grid and
    /// holds no blocked cell (bc, smooth.h) is free without the test (the box argument the
    /// smoothing's hull boxes use); the others are tested. False at the first colliding chord.
    bool polyline_free(const GridView &g, const BlockedCount &bc, const double *pts, int64_t n);

    /// metrics._curve_turns (inflection_points with curve=True) on pts (n, 2): dedup_indices, then
    /// the number of maximal runs of samples turning the same way, a sample turning when its
    /// heading change d (wrapped to (-pi, pi]) has |d| > noise = noise_coef * max|p| / lbar and
    /// |d| / lbar > kmin (lbar: the mean of its two chords). Not NumPy's arctan2 and
    /// angle(exp(1j x)): away from the thresholds the chords' cross and dot products bound |d|
    /// (sin |d| <= |d| <= tan |d|, below 60 degrees), elsewhere libm's atan2 and a +-2 pi wrap
    /// give it; chords by sqrt(x*x + y*y). Those may differ from the definition's values in the
    /// last bits, so wherever that could decide a test (|d| within a relative 1e-12 + 1e-13 of
    /// noise or of kmin * lbar, within 1e-9 of pi, a chord that is not finite) it returns -1,
    /// undecided (the caller counts the definition's way). Otherwise the definition's count.
    int64_t curve_turns(const double *pts, int64_t n, double noise_coef, double kmin);

    /// What metrics.path_metrics computes of a path before the heading changes (NumPy's SIMD
    /// arctan2, which libm's atan2 does not match bit for bit, gives the headings), in one pass.
    struct MetricParts
    {
        std::vector<int64_t> kept;       ///< reduce_indices(pts, tol_rad): the reduced path q (m points)
        std::vector<double> chord_len;   ///< hypot of every chord of pts (n - 1): the length's terms
        std::vector<double> qchords;     ///< q's chords, (2, m - 1): the x components, then the y
        std::vector<double> dchords;     ///< chords of q's resampling whose headings are asked (hcount):
                                         ///< x at [0, hcount), y at [dcount, dcount + hcount); of each q
                                         ///< chord all its parts, or one when they are equal bit for bit;
                                         ///< empty when the resampling is q
        std::vector<int64_t> hoff;       ///< q chord i's first in dchords (m entries, the last hcount)
        int64_t dcount = 0, hcount = 0;  ///< the resampling's chords, those in dchords
        std::vector<double> lbar;        ///< 0.5 (L_j + L_j+1) over the resampling's chord lengths L
        std::vector<int64_t> vpos;       ///< the resampling's index of each vertex of q (with dchords)
    };

    /// MetricParts of pts (n, 2): the reduction, the chord lengths (std::hypot, NumPy's hypot:
    /// glibc's), and, when spacing > 0 and q has at least 3 points, densify(q, spacing) (the
    /// same points, so the same chords; a chord that is not split is q's own chord, its length
    /// q's). The resampling is q itself (no dchords) without spacing, below 3 points or when no
    /// chord is split. Returns 0, or 2 when the resampling would make more than max_points
    /// points (as densify).
    int metric_parts(const double *pts, int64_t n, double tol_rad, double spacing, int64_t max_points,
                     MetricParts &out);

    /// The wrapped heading changes angle(exp(1j dh)) of metrics.path_metrics where they are known
    /// without evaluating the complex exponential: dh = h[i + 1] - h[i] of the reduced path's
    /// headings hq (nq) and of its resampling's (nd chords, nd = 0: none; hd holds q chord i's
    /// parts' headings from hoff[i], one for all parts when they are equal, so their changes are
    /// +0), the change of magnitude
    /// below `tiny` (2^-27) being its own wrap (+0 for a zero), and a resampling change equal to
    /// the reduced path's at the same vertex (vpos) that one's wrap. Every other change is
    /// listed: x (the values: the reduced path's first), fq / fd (their places in d / b), and
    /// dst / src (b[dst] = d[src] once d is complete).
    struct TurnValues
    {
        std::vector<double> d, b, x;
        std::vector<int64_t> fq, fd, dst, src;
    };
    void turn_values(const double *hq, int64_t nq, const double *hd, const int64_t *hoff, int64_t nd,
                     const int64_t *vpos, double tiny, TurnValues &out);

    /// np.sum of a contiguous float64 array a (n): 0.0 + NumPy's pairwise summation (blocks of up
    /// to 128 summed with eight accumulators, larger ones halved at a multiple of 8), the same
    /// additions in the same order, so the same float (tests/test_metrics.py compares).
    double numpy_sum(const double *a, int64_t n);

    /// The float metrics of metrics.path_metrics from its parts and complete turn values (the
    /// wraps w of tv.x written into d and b): length (np.sum of the chord lengths), the number
    /// of turns of q (len(d)), turning angle (np.sum |d|), smoothness (np.sum b * b / lbar; 0
    /// without turns) and max curvature (max |b| / lbar; 0 without turns). b is d when the
    /// resampling is q.
    struct MetricValues
    {
        double length, turning_angle, smoothness, max_curvature;
        int64_t turns;
    };
    MetricValues metric_values(const MetricParts &parts, TurnValues &tv, const double *w, int64_t nw);
}  // namespace oia

#endif
