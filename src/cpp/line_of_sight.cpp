// line_of_sight.cpp

#include "line_of_sight.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace oia
{
    namespace
    {
        inline double snap(double v)
        {
            double r = std::nearbyint(v);
            return std::fabs(v - r) <= SNAP_EPS ? r : v;
        }

        inline bool blocked_at(const GridView &g, double x, double y)
        {
            x = snap(x);
            y = snap(y);
            const double fx = std::floor(x), fy = std::floor(y);
            const bool on_x = (x == fx), on_y = (y == fy);
            const int64_t c = static_cast<int64_t>(fx), r = static_cast<int64_t>(fy);
            if (!on_x && !on_y)
                return g.blocked(c, r);
            if (on_x && !on_y)  // on a vertical edge: interior of the union iff both sides are obstacles
                return g.blocked(c - 1, r) && g.blocked(c, r);
            if (!on_x && on_y)  // on a horizontal edge
                return g.blocked(c, r - 1) && g.blocked(c, r);
            // lattice point: blocked iff a diagonal pair of the four cells around it are obstacles
            return (g.blocked(c - 1, r - 1) && g.blocked(c, r)) || (g.blocked(c, r - 1) && g.blocked(c - 1, r));
        }
    }  // namespace

    bool point_blocked(const GridView &g, double x, double y) { return blocked_at(g, x, y); }

    // Walks every grid-line crossing of the segment (|dx| + |dy| events) and checks each
    // crossing point and the midpoint of each piece between crossings.
    bool segment_free(const GridView &g, double x0, double y0, double x1, double y1)
    {
        if (blocked_at(g, x0, y0) || blocked_at(g, x1, y1))
            return false;
        const double dx = x1 - x0, dy = y1 - y0;
        const double inf = std::numeric_limits<double>::infinity();
        int64_t kx = 0, ky = 0;
        int sx = 0, sy = 0;
        double tx = inf, ty = inf;
        if (dx > 0) { sx = 1; kx = static_cast<int64_t>(std::floor(x0)) + 1; }
        else if (dx < 0) { sx = -1; kx = static_cast<int64_t>(std::ceil(x0)) - 1; }
        if (dy > 0) { sy = 1; ky = static_cast<int64_t>(std::floor(y0)) + 1; }
        else if (dy < 0) { sy = -1; ky = static_cast<int64_t>(std::ceil(y0)) - 1; }
        if (sx) tx = (static_cast<double>(kx) - x0) / dx;
        if (sy) ty = (static_cast<double>(ky) - y0) / dy;
        double tprev = 0.0;
        while (true)
        {
            const double t = std::min(tx, ty);
            if (!(t < 1.0))
                break;
            const double tm = 0.5 * (tprev + t);
            if (blocked_at(g, x0 + tm * dx, y0 + tm * dy))
                return false;
            double px, py;
            if (tx <= ty)
            {
                px = static_cast<double>(kx);
                py = y0 + (px - x0) * dy / dx;
            }
            else
            {
                py = static_cast<double>(ky);
                px = x0 + (py - y0) * dx / dy;
            }
            if (blocked_at(g, px, py))
                return false;
            const bool adv_x = (tx <= ty), adv_y = (ty <= tx);
            if (adv_x) { kx += sx; tx = (static_cast<double>(kx) - x0) / dx; }
            if (adv_y) { ky += sy; ty = (static_cast<double>(ky) - y0) / dy; }
            tprev = t;
        }
        const double tm = 0.5 * (tprev + 1.0);
        return !blocked_at(g, x0 + tm * dx, y0 + tm * dy);
    }

    void segments_free(const GridView &g, const double *segs, int64_t m, bool *out)
    {
        for (int64_t i = 0; i < m; ++i)
        {
            const double *s = segs + 4 * i;
            out[i] = segment_free(g, s[0], s[1], s[2], s[3]);
        }
    }
}  // namespace oia
