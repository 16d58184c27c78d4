// clearance.cpp
//
// A segment's clearance is min(bound, the smallest segment_square_dist to an obstacle square):
// every way of searching below returns exactly that value. The endpoints' ring searches only
// narrow the swath that is scanned (a computed endpoint distance is a term of the segment's own
// distance to the same square, so it never lowers the minimum), and a square is skipped only
// when a lower bound shows that its distance cannot be below the best so far.

#include "clearance.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        // Squared distance from a point to the closed square [c, c+1] x [r, r+1]. The clearances
        // are the square roots of the smallest squared terms: sqrt is correctly rounded, hence
        // monotone, so sqrt(min(a, b)) == min(sqrt(a), sqrt(b)) and one root per search suffices.
        inline double point_square_dist2(double x, double y, double c, double r)
        {
            const double ddx = std::max({c - x, 0.0, x - (c + 1.0)});
            const double ddy = std::max({r - y, 0.0, y - (r + 1.0)});
            return ddx * ddx + ddy * ddy;
        }

        // The segment (x0, y0) + t (dx, dy), t in [0, 1], with dx, dy, L2 = dx^2 + dy^2 computed once.
        struct Seg
        {
            double x0, y0, x1, y1, dx, dy, L2;

            Seg(double ax, double ay, double bx, double by)
                : x0(ax), y0(ay), x1(bx), y1(by), dx(bx - ax), dy(by - ay), L2(dx * dx + dy * dy)
            {
            }
        };

        // Squared distance from a point to the segment. t = num / L2 clamped to [0, 1]: the
        // division is correctly rounded, hence monotone, so num <= 0 gives t <= 0 and num >= L2
        // gives t >= 1 without it (the clamped t is the same, up to the sign of a zero, which
        // does not change the squares below).
        inline double point_segment_dist2(const Seg &s, double px, double py)
        {
            double t = 0.0;
            if (s.L2 > 0)
            {
                const double num = (px - s.x0) * s.dx + (py - s.y0) * s.dy;
                t = num <= 0.0 ? 0.0 : num >= s.L2 ? 1.0 : num / s.L2;
            }
            const double ex = s.x0 + t * s.dx - px, ey = s.y0 + t * s.dy - py;
            return ex * ex + ey * ey;
        }

        // Liang-Barsky: does the closed segment meet the closed square?
        inline bool segment_meets_square(const Seg &s, double c, double r)
        {
            double t0 = 0.0, t1 = 1.0;
            const double p[4] = {-s.dx, s.dx, -s.dy, s.dy};
            const double q[4] = {s.x0 - c, c + 1.0 - s.x0, s.y0 - r, r + 1.0 - s.y0};
            for (int i = 0; i < 4; ++i)
            {
                if (p[i] == 0.0)
                {
                    if (q[i] < 0.0)
                        return false;
                    continue;
                }
                const double t = q[i] / p[i];
                if (p[i] < 0.0)
                    t0 = std::max(t0, t);
                else
                    t1 = std::min(t1, t);
                if (t0 > t1)
                    return false;
            }
            return true;
        }

        // Squared distance from the segment to the square when they do not meet: the smallest of the
        // endpoints' distances to the square and the corners' distances to the segment.
        inline double segment_square_dist2_apart(const Seg &s, double c, double r)
        {
            double d = std::min(point_square_dist2(s.x0, s.y0, c, r), point_square_dist2(s.x1, s.y1, c, r));
            d = std::min(d, point_segment_dist2(s, c, r));
            d = std::min(d, point_segment_dist2(s, c + 1.0, r));
            d = std::min(d, point_segment_dist2(s, c, r + 1.0));
            d = std::min(d, point_segment_dist2(s, c + 1.0, r + 1.0));
            return d;
        }

        inline double segment_square_dist2(const Seg &s, double c, double r)
        {
            return segment_meets_square(s, c, r) ? 0.0 : segment_square_dist2_apart(s, c, r);
        }

        inline bool clearance_obstacle(const GridView &g, int64_t c, int64_t r, bool border)
        {
            return g.contains(c, r) ? g.blocked(c, r) : border;
        }

        // Below this bound (cells) the endpoints' ring searches are skipped: a ring search can only
        // narrow the swath to an endpoint's clearance, and once the bound is this small (the usual
        // case after the first segments of a path, the bound then being the path's minimum so far)
        // the rings cost as much as the swath they would save.
        constexpr double RING_MIN_BOUND = 2.0;

        // min(best, the segment's smallest distance to an obstacle square), best being the caller's
        // bound or a smaller distance some square attains (an endpoint's clearance): no square
        // beyond best can matter. Scans the swath of half-width best + slack column by column.
        double swath_clearance(const GridView &g, const Seg &s, double best, bool border)
        {
            if (best == 0.0)
                return 0.0;
            const double xmin = std::min(s.x0, s.x1), xmax = std::max(s.x0, s.x1);
            const double ymin = std::min(s.y0, s.y1), ymax = std::max(s.y0, s.y1);
            const double dx = s.dx, dy = s.dy;
            // Lower bounds of a square's distance, to skip the exact one: the gap between the
            // square and the segment's bounding box, and the distance from the square to the
            // segment's line (the distance from its centre minus its half-width across the line).
            // They are computed in floating point, so a square is skipped only when a bound exceeds
            // the best distance by `slack`, far more than the rounding of either computation
            // (a few ulps of the coordinates' magnitude).
            const double mag = std::max({std::fabs(s.x0), std::fabs(s.y0), std::fabs(s.x1), std::fabs(s.y1), 1.0});
            const double slack = 1e-9 * mag;
            const double len = std::sqrt(s.L2);
            const bool use_line = len > 1e-6 * mag;
            const double inv_len = use_line ? 1.0 / len : 0.0;
            const double half_w = 0.5 * (std::fabs(dx) + std::fabs(dy));
            // the squared distance whose root is best, once a square set best (until then every
            // candidate's root is compared): d2 >= best2 implies sqrt(d2) >= best, exactly
            double best2 = INFINITY;
            // Column by column over the swath of half-width lim = best + slack around the segment:
            // the columns and, in each, the rows whose gap to the segment (or to its part within
            // lim of the column, in x) is at most lim; the squares outside have a larger lower bound.
            double lim = best + slack;
            const int64_t c_lo = static_cast<int64_t>(std::ceil(xmin - lim)) - 1;
            const int64_t c_hi = static_cast<int64_t>(std::floor(xmax + lim));
            // the part's y-range, from its x-range by the slope: rounding errors of ~ulp * slope,
            // so for steep segments (or vertical ones) the whole segment's y-range
            const bool steep = dx == 0.0 || std::fabs(dy) > 1e4 * std::fabs(dx);
            for (int64_t c = c_lo; c <= c_hi; ++c)
            {
                const double cd = static_cast<double>(c);
                // x-range of points of the segment that can be within `lim` of column c
                const double ax = std::max(xmin, cd - lim);
                const double bx = std::min(xmax, cd + 1.0 + lim);
                if (ax > bx)
                    continue;
                double ylo = ymin, yhi = ymax;
                if (!steep)
                {
                    const double ya = s.y0 + (ax - s.x0) * dy / dx, yb = s.y0 + (bx - s.x0) * dy / dx;
                    ylo = std::min(ya, yb);
                    yhi = std::max(ya, yb);
                }
                const double gx = std::max({cd - xmax, 0.0, xmin - (cd + 1.0)});
                const double cross_c = dy * (cd + 0.5 - s.x0);
                const int64_t r_lo = static_cast<int64_t>(std::ceil(ylo - lim)) - 1;
                const int64_t r_hi = static_cast<int64_t>(std::floor(yhi + lim));
                for (int64_t r = r_lo; r <= r_hi; ++r)
                {
                    if (!clearance_obstacle(g, c, r, border))
                        continue;
                    const double rd = static_cast<double>(r);
                    const double gy = std::max({rd - ymax, 0.0, ymin - (rd + 1.0)});
                    const double gap2 = gx * gx + gy * gy;
                    if (gap2 > lim * lim)
                        continue;
                    const double line_lb =
                        use_line ? (std::fabs(dx * (rd + 0.5 - s.y0) - cross_c) - half_w) * inv_len : 0.0;
                    if (line_lb > lim)
                        continue;
                    // a square that a lower bound puts farther than slack cannot meet the segment, and
                    // Liang-Barsky (whose rounding is far below slack) would say so: skip the test
                    const double d2 = gap2 > slack * slack || line_lb > slack ? segment_square_dist2_apart(s, cd, rd)
                                                                              : segment_square_dist2(s, cd, rd);
                    if (d2 < best2)
                    {
                        const double d = std::sqrt(d2);
                        if (d < best)
                        {
                            best = d;
                            best2 = d2;
                            lim = best + slack;
                        }
                        if (best == 0.0)
                            return 0.0;
                    }
                }
            }
            return best;
        }
    }  // namespace

    // rings of cells around the point's cell, until the ring's lower bound passes the best
    double point_clearance(const GridView &g, double x, double y, double max_dist, bool border)
    {
        double best = max_dist;
        double best2 = INFINITY;  // the squared distance whose root is best, once a square set it
        const int64_t pc = static_cast<int64_t>(std::floor(x)), pr = static_cast<int64_t>(std::floor(y));
        // no obstacle can lie beyond the grid (plus one ring for the border)
        const int64_t kmax = std::max(g.cols, g.rows) + 2;
        for (int64_t k = 0; k <= kmax; ++k)
        {
            if (static_cast<double>(k) - 1.0 >= best)
                break;
            for (int64_t dr = -k; dr <= k; ++dr)
            {
                const bool edge_row = (dr == -k || dr == k);
                for (int64_t dc = -k; dc <= k; dc += (edge_row ? 1 : 2 * k))
                {
                    const int64_t c = pc + dc, r = pr + dr;
                    if (clearance_obstacle(g, c, r, border))
                    {
                        const double d2 = point_square_dist2(x, y, static_cast<double>(c), static_cast<double>(r));
                        if (d2 < best2)
                        {
                            const double d = std::sqrt(d2);
                            if (d < best)
                            {
                                best = d;
                                best2 = d2;
                            }
                        }
                    }
                    if (k == 0)
                        break;
                }
            }
        }
        return best;
    }

    double segment_clearance(const GridView &g, double x0, double y0, double x1, double y1, double max_dist,
                             bool border)
    {
        // the endpoints' clearances bound the segment's, and keep the swath narrow
        double best = max_dist;
        if (best > RING_MIN_BOUND)
        {
            best = point_clearance(g, x0, y0, best, border);
            best = std::min(best, point_clearance(g, x1, y1, best, border));
        }
        return swath_clearance(g, Seg(x0, y0, x1, y1), best, border);
    }

    int64_t polyline_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border,
                               double *out)
    {
        const int64_t m = polyline_clearance_count(n);
        const bool rings = max_dist > RING_MIN_BOUND;
        // a vertex's ring search (capped at max_dist) serves both of its segments
        double prev = rings && m > 0 ? point_clearance(g, p[0], p[1], max_dist, border) : max_dist;
        for (int64_t i = 0; i < m; ++i)
        {
            const int64_t j = n >= 2 ? i + 1 : i;
            const double cur = !rings ? max_dist : j == i ? prev : point_clearance(g, p[2 * j], p[2 * j + 1], max_dist, border);
            out[i] = swath_clearance(g, Seg(p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1]), std::min(prev, cur), border);
            prev = cur;
        }
        return m;
    }

    double polyline_min_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border)
    {
        const int64_t m = polyline_clearance_count(n);
        double best = max_dist;
        // end: the clearance of segment i's end vertex, searched up to a cap that the next
        // segment's bound (the minimum so far) never exceeds, so min(end, that bound) is that
        // vertex's clearance capped at the bound: its ring search serves both of its segments
        double end = 0.0;
        bool have_end = false;
        for (int64_t i = 0; i < m && best > 0.0; ++i)
        {
            const int64_t j = n >= 2 ? i + 1 : i;
            double b = best;
            if (best > RING_MIN_BOUND)
            {
                b = have_end ? std::min(end, best) : point_clearance(g, p[2 * i], p[2 * i + 1], best, border);
                end = j == i ? b : point_clearance(g, p[2 * j], p[2 * j + 1], b, border);
                have_end = true;
                b = std::min(b, end);
            }
            best = swath_clearance(g, Seg(p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1]), b, border);
        }
        return best;
    }
}  // namespace oia
