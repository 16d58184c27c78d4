// clearance.cpp

#include "clearance.h"

#include <algorithm>
#include <cmath>

namespace oia
{
    namespace
    {
        // Distance from a point to the closed square [c, c+1] x [r, r+1].
        inline double point_square_dist(double x, double y, double c, double r)
        {
            const double ddx = std::max({c - x, 0.0, x - (c + 1.0)});
            const double ddy = std::max({r - y, 0.0, y - (r + 1.0)});
            return std::sqrt(ddx * ddx + ddy * ddy);
        }

        inline double point_segment_dist(double px, double py, double x0, double y0, double x1, double y1)
        {
            const double dx = x1 - x0, dy = y1 - y0;
            const double L2 = dx * dx + dy * dy;
            double t = L2 > 0 ? ((px - x0) * dx + (py - y0) * dy) / L2 : 0.0;
            t = std::clamp(t, 0.0, 1.0);
            const double ex = x0 + t * dx - px, ey = y0 + t * dy - py;
            return std::sqrt(ex * ex + ey * ey);
        }

        // Liang-Barsky: does the closed segment meet the closed square?
        inline bool segment_meets_square(double x0, double y0, double x1, double y1, double c, double r)
        {
            double t0 = 0.0, t1 = 1.0;
            const double dx = x1 - x0, dy = y1 - y0;
            const double p[4] = {-dx, dx, -dy, dy};
            const double q[4] = {x0 - c, c + 1.0 - x0, y0 - r, r + 1.0 - y0};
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

        inline double segment_square_dist(double x0, double y0, double x1, double y1, double c, double r)
        {
            if (segment_meets_square(x0, y0, x1, y1, c, r))
                return 0.0;
            double d = std::min(point_square_dist(x0, y0, c, r), point_square_dist(x1, y1, c, r));
            const double cx[4] = {c, c + 1.0, c, c + 1.0}, cy[4] = {r, r, r + 1.0, r + 1.0};
            for (int i = 0; i < 4; ++i)
                d = std::min(d, point_segment_dist(cx[i], cy[i], x0, y0, x1, y1));
            return d;
        }

        inline bool clearance_obstacle(const GridView &g, int64_t c, int64_t r, bool border)
        {
            return g.contains(c, r) ? g.blocked(c, r) : border;
        }
    }  // namespace

    // rings of cells around the point's cell, until the ring's lower bound passes the best
    double point_clearance(const GridView &g, double x, double y, double max_dist, bool border)
    {
        double best = max_dist;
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
                        const double d = point_square_dist(x, y, static_cast<double>(c), static_cast<double>(r));
                        if (d < best)
                            best = d;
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
        // the endpoints' clearances bound the segment's, and keep the swath below narrow
        double best =
            std::min(point_clearance(g, x0, y0, max_dist, border), point_clearance(g, x1, y1, max_dist, border));
        if (best == 0.0)
            return 0.0;
        const double xmin = std::min(x0, x1), xmax = std::max(x0, x1);
        const double dx = x1 - x0, dy = y1 - y0;
        // column by column over the swath of half-width `best` around the segment
        const int64_t c_lo = static_cast<int64_t>(std::floor(xmin - best)) - 1;
        const int64_t c_hi = static_cast<int64_t>(std::floor(xmax + best)) + 1;
        for (int64_t c = c_lo; c <= c_hi; ++c)
        {
            // x-range of points of the segment that can be within `best` of column c
            const double ax = std::max(xmin, static_cast<double>(c) - best);
            const double bx = std::min(xmax, static_cast<double>(c) + 1.0 + best);
            if (ax > bx)
                continue;
            double ylo, yhi;
            if (dx == 0.0)
            {
                ylo = std::min(y0, y1);
                yhi = std::max(y0, y1);
            }
            else
            {
                const double ya = y0 + (ax - x0) * dy / dx, yb = y0 + (bx - x0) * dy / dx;
                ylo = std::min(ya, yb);
                yhi = std::max(ya, yb);
            }
            const int64_t r_lo = static_cast<int64_t>(std::floor(ylo - best)) - 1;
            const int64_t r_hi = static_cast<int64_t>(std::floor(yhi + best)) + 1;
            for (int64_t r = r_lo; r <= r_hi; ++r)
            {
                if (!clearance_obstacle(g, c, r, border))
                    continue;
                const double d =
                    segment_square_dist(x0, y0, x1, y1, static_cast<double>(c), static_cast<double>(r));
                if (d < best)
                    best = d;
                if (best == 0.0)
                    return 0.0;
            }
        }
        return best;
    }

    int64_t polyline_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border,
                               double *out)
    {
        const int64_t m = polyline_clearance_count(n);
        for (int64_t i = 0; i < m; ++i)
        {
            const int64_t j = n >= 2 ? i + 1 : i;
            out[i] = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1], max_dist, border);
        }
        return m;
    }

    double polyline_min_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border)
    {
        const int64_t m = polyline_clearance_count(n);
        double best = max_dist;
        for (int64_t i = 0; i < m && best > 0.0; ++i)
        {
            const int64_t j = n >= 2 ? i + 1 : i;
            best = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1], best, border);
        }
        return best;
    }
}  // namespace oia
