// line_of_sight.cpp

#include "line_of_sight.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace oia
{
    namespace
    {
        // An obstacle cell (possibly outside the grid) that makes the blocked snapped point blocked.
        inline void blocker_of(const GridView &g, int64_t c, bool on_x, int64_t r, bool on_y, int64_t *cell)
        {
            cell[0] = c;
            cell[1] = r;
            if (on_x && on_y && !(g.blocked(c - 1, r - 1) && g.blocked(c, r)))
                cell[1] = r - 1;  // the other diagonal pair: (c, r - 1) and (c - 1, r)
        }

        // The point (x, y) of the walk: blocked? (and then its blocker in hit, when asked). The walk's
        // points lie between its two ends, which are in range (|x|, |y| < 1e15, tested once).
        inline bool walk_point_blocked(const GridView &g, double x, double y, int64_t *hit)
        {
            int64_t c, r;
            bool on_x, on_y;
            snap_axis_near(x, c, on_x);
            snap_axis_near(y, r, on_y);
            if (!snapped_blocked(g, c, on_x, r, on_y))
                return false;
            if (hit)
                blocker_of(g, c, on_x, r, on_y, hit);
            return true;
        }

        // The crossing (k, v) of the vertical line x = k (k is its own snap) or, when !vertical,
        // the crossing (v, k) of the horizontal line y = k.
        inline bool line_point_blocked(const GridView &g, int64_t k, double v, bool vertical, int64_t *hit)
        {
            int64_t m;
            bool on;
            snap_axis_near(v, m, on);
            const int64_t c = vertical ? k : m, r = vertical ? m : k;
            const bool on_x = vertical || on, on_y = !vertical || on;
            if (!snapped_blocked(g, c, on_x, r, on_y))
                return false;
            if (hit)
                blocker_of(g, c, on_x, r, on_y, hit);
            return true;
        }
    }  // namespace

    // Walks every grid-line crossing of the segment (|dx| + |dy| events) and checks each
    // crossing point and the midpoint of each piece between crossings.
    bool segment_free(const GridView &g, double x0, double y0, double x1, double y1)
    {
        if (point_blocked(g, x0, y0) || point_blocked(g, x1, y1))
            return false;
        return segment_free_between_free_points(g, x0, y0, x1, y1);
    }

    FreeRadius::FreeRadius(const GridView &g)
      : radius(static_cast<size_t>(g.cells()), 0), cols(g.cols), rows(g.rows)
    {
        // two-pass chessboard distance transform: d = L-infinity distance (cells) to the nearest
        // obstacle or outside cell; the free block radius is d - 1. d has a frame of zeros (the
        // outside cells), so the passes read their neighbours without range tests.
        const int64_t C = cols, R = rows, S = C + 2;
        std::vector<int32_t> d(static_cast<size_t>((R + 2) * S), 0);
        for (int64_t r = 0; r < R; ++r)
        {
            int32_t *row = d.data() + (r + 1) * S + 1;
            const int32_t *up = row - S;
            const uint8_t *o = g.occ + r * C;
            for (int64_t c = 0; c < C; ++c)
                row[c] = o[c] ? 0 : std::min(std::min(row[c - 1], up[c - 1]), std::min(up[c], up[c + 1])) + 1;
        }
        for (int64_t r = R - 1; r >= 0; --r)
        {
            int32_t *row = d.data() + (r + 1) * S + 1;
            const int32_t *down = row + S;
            for (int64_t c = C - 1; c >= 0; --c)
                if (row[c] != 0)
                    row[c] = std::min(row[c], std::min(std::min(row[c + 1], down[c + 1]), std::min(down[c], down[c - 1])) + 1);
        }
        for (int64_t r = 0; r < R; ++r)
        {
            const int32_t *row = d.data() + (r + 1) * S + 1;
            uint16_t *out = radius.data() + r * C;
            for (int64_t c = 0; c < C; ++c)
                out[c] = static_cast<uint16_t>(std::clamp<int32_t>(row[c] - 1, 0, 65535));
        }
    }

    namespace
    {
        // floor without a libm call (the cast truncates towards zero)
        inline int64_t floor_int(double v)
        {
            const int64_t t = static_cast<int64_t>(v);
            return static_cast<double>(t) > v ? t - 1 : t;
        }

        // ceil likewise
        inline int64_t ceil_int(double v)
        {
            const int64_t t = static_cast<int64_t>(v);
            return static_cast<double>(t) < v ? t + 1 : t;
        }

        // A short segment whose bounding box, grown by 2e-9 (beyond SNAP_EPS), meets only free
        // cells is free: every point the walk tests then lies in that block of free cells, more
        // than SNAP_EPS inside its outer sides, where no point is blocked (cell interiors, edges
        // between two free cells and lattice points with four free cells are all free).
        inline bool in_free_box(const GridView &g, double x0, double y0, double x1, double y1)
        {
            constexpr double GROW = 2e-9;
            const int64_t c0 = floor_int(std::min(x0, x1) - GROW), c1 = floor_int(std::max(x0, x1) + GROW);
            const int64_t r0 = floor_int(std::min(y0, y1) - GROW), r1 = floor_int(std::max(y0, y1) + GROW);
            if (c1 - c0 > 2 || r1 - r0 > 2)
                return false;
            for (int64_t r = r0; r <= r1; ++r)
                for (int64_t c = c0; c <= c1; ++c)
                    if (g.blocked(c, r))
                        return false;
            return true;
        }

        // floor(a / b) for b > 0
        inline int64_t floor_div(int64_t a, int64_t b)
        {
            const int64_t q = a / b;
            return q - ((a % b != 0) & (a < 0));
        }

        // The walk of segment_free_between_free_points without the free radii, on a lattice segment
        // (line_of_sight.h), in integers. In units of 1/16 the ends are integers X0, Y0, X1, Y1; the next
        // vertical line is at distance nx (along the motion), the next horizontal one at ny, so the
        // crossing parameters tx = nx / |DX| and ty = ny / |DY| compare as nx |DY| vs ny |DX| (the floating
        // walk compares them exactly on a lattice segment, ties included). Each piece is tested by its cell
        // and only the crossings at lattice points are tested (see the floating walk), at (kx, ky) for a
        // simultaneous crossing or on the grid line the segment runs along: the same tests in the same
        // order, so the same answer and hit cell.
        bool lattice_walk(const GridView &g, double x0, double y0, double x1, double y1, int64_t *hit)
        {
            const int64_t X0 = static_cast<int64_t>(x0 * 16.0), Y0 = static_cast<int64_t>(y0 * 16.0);
            const int64_t DX = static_cast<int64_t>(x1 * 16.0) - X0, DY = static_cast<int64_t>(y1 * 16.0) - Y0;
            const int sx = (DX > 0) - (DX < 0), sy = (DY > 0) - (DY < 0);
            const int64_t ADX = DX < 0 ? -DX : DX, ADY = DY < 0 ? -DY : DY;
            // a static axis: its snapped coordinate (on a grid line when a multiple of 16)
            const int64_t cs = floor_div(X0, 16), rs = floor_div(Y0, 16);
            const bool xs_on = sx == 0 && X0 == 16 * cs, ys_on = sy == 0 && Y0 == 16 * rs;
            int64_t kx = 0, ky = 0, nx = 0, ny = 0;
            if (sx != 0)
            {
                kx = sx > 0 ? cs + 1 : -floor_div(-X0, 16) - 1;  // (as floor(x0) + 1, ceil(x0) - 1)
                nx = sx * (16 * kx - X0);
            }
            if (sy != 0)
            {
                ky = sy > 0 ? rs + 1 : -floor_div(-Y0, 16) - 1;
                ny = sy * (16 * ky - Y0);
            }
            auto test = [&](int64_t c, bool on_x, int64_t r, bool on_y) {
                if (!snapped_blocked(g, c, on_x, r, on_y))
                    return false;
                if (hit)
                    blocker_of(g, c, on_x, r, on_y, hit);
                return true;
            };
            auto piece_blocked = [&]() {
                return test(sx > 0 ? kx - 1 : sx < 0 ? kx : cs, xs_on, sy > 0 ? ky - 1 : sy < 0 ? ky : rs, ys_on);
            };
            int64_t px = nx * ADY, py = ny * ADX;  // tx and ty times |DX| |DY|
            const int64_t stepx = 16 * ADY, stepy = 16 * ADX;
            while (true)
            {
                const bool x_first = sx != 0 && (sy == 0 || px <= py);  // tx <= ty (tx = inf without motion)
                const bool y_first = sy != 0 && (sx == 0 || py <= px);
                if (!(x_first ? nx < ADX : ny < ADY))  // min(tx, ty) < 1
                    break;
                if (piece_blocked())
                    return false;
                // the crossings at lattice points (a vertical one at kx when x comes first)
                if (x_first ? (y_first ? test(kx, true, ky, true) : ys_on && test(kx, true, rs, true))
                            : xs_on && test(cs, true, ky, true))
                    return false;
                if (x_first)
                {
                    kx += sx;
                    nx += 16;
                    px += stepx;
                }
                if (y_first)
                {
                    ky += sy;
                    ny += 16;
                    py += stepy;
                }
            }
            return !piece_blocked();
        }
    }  // namespace

    bool segment_free_between_free_points(const GridView &g, double x0, double y0, double x1, double y1,
                                          const FreeRadius *fr, int64_t *hit)
    {
        // (the ends are free, so inside the grid: the casts below cannot overflow; ends that are not,
        // far out or not finite, are blocked)
        if (!(std::fabs(x0) < 1e15 && std::fabs(y0) < 1e15 && std::fabs(x1) < 1e15 && std::fabs(y1) < 1e15))
        {
            if (hit)
                hit[0] = hit[1] = -1;
            return false;
        }
        const double dx = x1 - x0, dy = y1 - y0;
        if (std::fabs(dx) < 2.0 && std::fabs(dy) < 2.0 && in_free_box(g, x0, y0, x1, y1))
            return true;
        if (fr == nullptr && lattice_segment(x0, y0, x1, y1))
            return lattice_walk(g, x0, y0, x1, y1, hit);
        const double inf = std::numeric_limits<double>::infinity();
        int64_t kx = 0, ky = 0;
        int sx = 0, sy = 0;
        double tx = inf, ty = inf;
        if (dx > 0) { sx = 1; kx = floor_int(x0) + 1; }
        else if (dx < 0) { sx = -1; kx = ceil_int(x0) - 1; }
        if (dy > 0) { sy = 1; ky = floor_int(y0) + 1; }
        else if (dy < 0) { sy = -1; ky = ceil_int(y0) - 1; }
        if (sx) tx = (static_cast<double>(kx) - x0) / dx;
        if (sy) ty = (static_cast<double>(ky) - y0) / dy;
        double tprev = 0.0;
        const int64_t kx0 = kx, ky0 = ky;
        // A lattice segment (line_of_sight.h; here with the free radii, else lattice_walk took it): a
        // piece's midpoint lies in the cell before the next grid lines (kx, ky) on each axis the segment
        // moves along, on no grid line there, so its test needs no midpoint: the cell (sx > 0: kx - 1,
        // sx < 0: kx), and on an axis it does not move along, the snapped constant coordinate (as the
        // midpoint's, which is that coordinate exactly).
        const bool cellwise = lattice_segment(x0, y0, x1, y1);
        int64_t cs = 0, rs = 0;
        bool xs_on = false, ys_on = false;
        if (cellwise)
        {
            if (sx == 0)
                snap_axis_near(x0, cs, xs_on);
            if (sy == 0)
                snap_axis_near(y0, rs, ys_on);
        }
        auto piece_blocked = [&](double tm) {
            if (!cellwise)
                return walk_point_blocked(g, x0 + tm * dx, y0 + tm * dy, hit);
            const int64_t c = sx > 0 ? kx - 1 : sx < 0 ? kx : cs, r = sy > 0 ? ky - 1 : sy < 0 ? ky : rs;
            if (!snapped_blocked(g, c, xs_on, r, ys_on))
                return false;
            if (hit)
                blocker_of(g, c, xs_on, r, ys_on, hit);
            return true;
        };
        while (true)
        {
            double t = std::min(tx, ty);
            if (!(t < 1.0))
                break;
            double tm = 0.5 * (tprev + t);
            if (fr != nullptr)
            {
                // The piece (tprev, t) lies in one free cell; when its free block is big, every
                // crossing inside the block (shrunk by a margin far above rounding and SNAP_EPS)
                // is free: jump to the first grid lines past the block's exit, as the walk
                // would reach them (same kx, ky, tprev), and go on from there.
                const double xm = x0 + tm * dx, ym = y0 + tm * dy;
                const int64_t cc = floor_int(xm), rr = floor_int(ym);
                const int64_t k = fr->at(cc, rr);
                if (k >= 2)
                {
                    constexpr double MARGIN = 1e-6;
                    double t_exit = 1.0;
                    if (sx > 0) t_exit = std::min(t_exit, (static_cast<double>(cc + k + 1) - MARGIN - x0) / dx);
                    else if (sx < 0) t_exit = std::min(t_exit, (static_cast<double>(cc - k) + MARGIN - x0) / dx);
                    if (sy > 0) t_exit = std::min(t_exit, (static_cast<double>(rr + k + 1) - MARGIN - y0) / dy);
                    else if (sy < 0) t_exit = std::min(t_exit, (static_cast<double>(rr - k) + MARGIN - y0) / dy);
                    if (t_exit > t)
                    {
                        // first lines (in walk order) with t >= t_exit; never backwards
                        if (sx)
                        {
                            int64_t nk = floor_int(x0 + t_exit * dx);
                            nk = sx > 0 ? std::max(nk - 1, kx) : std::min(nk + 2, kx);
                            while ((static_cast<double>(nk) - x0) / dx < t_exit)
                                nk += sx;
                            while (nk != kx && (static_cast<double>(nk - sx) - x0) / dx >= t_exit)
                                nk -= sx;
                            kx = nk;
                            tx = (static_cast<double>(kx) - x0) / dx;
                        }
                        if (sy)
                        {
                            int64_t nk = floor_int(y0 + t_exit * dy);
                            nk = sy > 0 ? std::max(nk - 1, ky) : std::min(nk + 2, ky);
                            while ((static_cast<double>(nk) - y0) / dy < t_exit)
                                nk += sy;
                            while (nk != ky && (static_cast<double>(nk - sy) - y0) / dy >= t_exit)
                                nk -= sy;
                            ky = nk;
                            ty = (static_cast<double>(ky) - y0) / dy;
                        }
                        // the walk's tprev: the last crossing it processed (the latest line passed)
                        tprev = 0.0;
                        if (sx && kx != kx0)
                            tprev = std::max(tprev, (static_cast<double>(kx - sx) - x0) / dx);
                        if (sy && ky != ky0)
                            tprev = std::max(tprev, (static_cast<double>(ky - sy) - y0) / dy);
                        t = std::min(tx, ty);
                        if (!(t < 1.0))
                            break;
                        tm = 0.5 * (tprev + t);
                    }
                }
            }
            if (piece_blocked(tm))
                return false;
            // the crossing: its coordinate on the line crossed is that line's integer. On a lattice segment a
            // crossing off the other grid lines (neither a simultaneous one, tx == ty, nor one on the grid line
            // the segment runs along) is an edge point of the piece's cell, just tested free: an edge point is
            // blocked only with both cells beside it, so it is free (no test)
            if ((!cellwise || tx == ty || (tx < ty ? ys_on : xs_on)) &&
                (tx <= ty ? line_point_blocked(g, kx, y0 + (static_cast<double>(kx) - x0) * dy / dx, true, hit)
                          : line_point_blocked(g, ky, x0 + (static_cast<double>(ky) - y0) * dx / dy, false, hit)))
                return false;
            const bool adv_x = (tx <= ty), adv_y = (ty <= tx);
            if (adv_x) { kx += sx; tx = (static_cast<double>(kx) - x0) / dx; }
            if (adv_y) { ky += sy; ty = (static_cast<double>(ky) - y0) / dy; }
            tprev = t;
        }
        return !piece_blocked(0.5 * (tprev + 1.0));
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
