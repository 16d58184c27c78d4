// metrics.cpp

#include "metrics.h"

#include "clearance.h"
#include "line_of_sight.h"
#include "smooth.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace oia
{
    namespace
    {
        // segments of the coarse first pass of path_min_clearance
        constexpr int64_t COARSE_SEGMENTS = 64;
        // the cap (cells) of the coarse pass's first, narrow round
        constexpr double NEAR_BOUND = 2.0;

        constexpr double TWO_PI = 2.0 * 3.14159265358979323846;  // Python's 2.0 * math.pi

        // A per-thread scratch vector for the temporaries of one call (Slot: which one; no
        // function here holds a slot while calling another that uses it, and none calls back
        // into Python): its capacity stays, so a long path's buffers are not mapped and faulted
        // in again on every call (page faults cost more than the passes over them). Released on
        // the way out above 2^18 elements (what a thread keeps stays a few MB).
        template <typename T, int Slot>
        struct Scratch
        {
            std::vector<T> &v;

            Scratch() : v(storage()) { v.clear(); }
            ~Scratch()
            {
                if (v.capacity() > (size_t(1) << 18))
                    std::vector<T>().swap(v);
            }
            Scratch(const Scratch &) = delete;
            Scratch &operator=(const Scratch &) = delete;

            static std::vector<T> &storage()
            {
                thread_local std::vector<T> buffer;
                return buffer;
            }
        };

        // std::hypot(dx, dy) (glibc's, NumPy's hypot), skipping the call where its value is known:
        // an axis-aligned chord's |dx| or |dy| (exact, so any hypot within an ulp returns it), and
        // the previous call's value for the same operands (the parts of one chord, a grid path's
        // runs of equal moves, repeat their vectors)
        struct Hypot
        {
            static constexpr int WAYS = 4;  // the last few distinct operand pairs
            double px[WAYS], py[WAYS], value[WAYS];
            int next = 0;

            Hypot()
            {
                for (int w = 0; w < WAYS; ++w)
                    px[w] = py[w] = std::nan(""), value[w] = 0.0;
            }

            double operator()(double dx, double dy)
            {
                if (dy == 0.0)
                    return std::fabs(dx);
                if (dx == 0.0)
                    return std::fabs(dy);
                for (int w = 0; w < WAYS; ++w)
                    if (dx == px[w] && dy == py[w])  // (+-0 never reaches here)
                        return value[w];
                const int w = next;
                next = (next + 1) % WAYS;
                px[w] = dx, py[w] = dy, value[w] = std::hypot(dx, dy);
                return value[w];
            }
        };

        // 1e-9 * max(1, max(ptp(x), ptp(y))), as metrics._dedup
        double dedup_eps(const double *p, int64_t n)
        {
            double x0 = p[0], x1 = p[0], y0 = p[1], y1 = p[1];
            for (int64_t i = 1; i < n; ++i)
            {
                x0 = std::min(x0, p[2 * i]);
                x1 = std::max(x1, p[2 * i]);
                y0 = std::min(y0, p[2 * i + 1]);
                y1 = std::max(y1, p[2 * i + 1]);
            }
            return 1e-9 * std::max(1.0, std::max(x1 - x0, y1 - y0));
        }

        // |remainder(x, 2 pi)| (IEEE, exact) for |x| <= 2 pi, the range of a difference of two
        // atan2 values: x itself up to pi (= 2 pi / 2, where remainder rounds the quotient to 0),
        // else 2 pi - |x|, exact by Sterbenz's lemma (pi <= |x| <= 2 pi); std::remainder otherwise
        inline double abs_wrapped(double x)
        {
            const double ax = std::fabs(x);
            if (ax <= 0.5 * TWO_PI)
                return ax;
            if (ax <= TWO_PI)
                return TWO_PI - ax;
            return std::fabs(std::remainder(x, TWO_PI));
        }

        inline double heading(const double *p, int64_t a, int64_t b)
        {
            return std::atan2(p[2 * b + 1] - p[2 * a + 1], p[2 * b] - p[2 * a]);
        }

        // reduce_indices' test |remainder(atan2(v) - atan2(u), 2 pi)| > tol decided from the
        // chords' cross and dot products where that is clear by far: 1 (it holds), 0 (it does
        // not), -1 (too near to tell: the caller takes the atan2 values). The atan2 value is the
        // angle theta between the two (float) chords to ~2e-15 (two atan2 roundings, their
        // difference's, 2 pi's). The products bound theta: sin theta <= theta always, theta <=
        // tan theta below 90 degrees, with cross and dot within 2 ulps of |u| |v| of their
        // values (sqrt(L), L = |u|^2 |v|^2; by Lagrange's identity dot > |u| |v| / 2 wherever
        // the tan bound drops a turn below 1.7 rad, and it is asked for that above). Compared
        // squared (no sqrt, no division), with the bounds kept 1e-13 + 1e-12 tol (+ 1e-15) away
        // from tol and a relative 1e-12 for the squares' roundings: far beyond those errors.
        struct TurnTest
        {
            double tol, keep2, drop2;

            explicit TurnTest(double t) : tol(t)
            {
                const double band = 1e-13 + 1e-12 * t + 1e-15;
                const double hi = t + band, lo = t - band;
                keep2 = hi * hi * (1.0 + 1e-12);
                drop2 = lo > 0.0 ? lo * lo * (1.0 - 1e-12) : 0.0;
            }

            int operator()(double ux, double uy, double vx, double vy) const
            {
                const double lu2 = ux * ux + uy * uy, lv2 = vx * vx + vy * vy;
                if (!(lu2 > 1e-100 && lu2 < 1e100 && lv2 > 1e-100 && lv2 < 1e100))
                    return -1;  // far from metres: no under- or overflow analysis, atan2 decides
                const double L = lu2 * lv2;
                const double cross = ux * vy - uy * vx, dot = ux * vx + uy * vy;
                const double c2 = cross * cross;
                if (c2 > keep2 * L)  // sin theta far above tol
                    return 1;
                if (dot > 0.0 && dot * dot > 0.25 * L)  // below 60 degrees
                    return c2 < drop2 * (dot * dot) ? 0 : -1;  // tan theta far below tol: 0
                if (dot <= 0.0)  // 90 degrees or more (less ~1e-15)
                    return tol < 1.5 ? 1 : -1;
                return tol < 1.0 ? 1 : -1;  // 60 degrees or more (less ~1e-15)
            }
        };
    }  // namespace

    void dedup_indices(const double *p, int64_t n, std::vector<int64_t> &kept)
    {
        kept.clear();
        if (n < 2)
        {
            for (int64_t i = 0; i < n; ++i)
                kept.push_back(i);
            return;
        }
        const double eps = dedup_eps(p, n);
        // hypot(dx, dy) > eps, decided by the squared distance where that is clear by far (the
        // square and the sum are within a few ulps, a relative 1e-12 band is far wider): hypot
        // only for distances near eps
        const double eps2_lo = eps * eps * (1.0 - 1e-12), eps2_hi = eps * eps * (1.0 + 1e-12);
        kept.reserve(static_cast<size_t>(n));
        kept.push_back(0);
        for (int64_t i = 1; i < n; ++i)
        {
            const int64_t k = kept.back();
            const double dx = p[2 * i] - p[2 * k], dy = p[2 * i + 1] - p[2 * k + 1];
            const double d2 = dx * dx + dy * dy;
            const bool far = d2 > eps2_hi ? true : d2 < eps2_lo ? false : std::hypot(dx, dy) > eps;
            if (far)
                kept.push_back(i);
        }
        if (kept.back() != n - 1)  // the end is within eps of the last kept point: keep the end instead
        {
            if (kept.size() > 1)
                kept.back() = n - 1;
            else
                kept.push_back(n - 1);
        }
    }

    void reduce_indices(const double *p, int64_t n, double tol_rad, std::vector<int64_t> &kept)
    {
        Scratch<int64_t, 0> scratch;
        std::vector<int64_t> &d = scratch.v;
        dedup_indices(p, n, d);
        const int64_t m = static_cast<int64_t>(d.size());
        if (m < 3)
        {
            kept.assign(d.begin(), d.end());
            return;
        }
        kept.clear();
        kept.reserve(static_cast<size_t>(m));
        kept.push_back(d[0]);
        const TurnTest turn_exceeds(tol_rad);
        for (int64_t i = 1; i + 1 < m; ++i)
        {
            const int64_t a = kept.back(), b = d[i], c = d[i + 1];
            // the chords as heading() forms them (the same subtractions)
            int keep = turn_exceeds(p[2 * b] - p[2 * a], p[2 * b + 1] - p[2 * a + 1], p[2 * c] - p[2 * b],
                                    p[2 * c + 1] - p[2 * b + 1]);
            if (keep < 0)
                keep = abs_wrapped(heading(p, b, c) - heading(p, a, b)) > tol_rad ? 1 : 0;
            if (keep)
                kept.push_back(b);
        }
        kept.push_back(d[m - 1]);
    }

    namespace
    {
        // densify's part counts (bit-identical to the NumPy expression): parts[i] = max(1, ceil(len(i) /
        // spacing - 1e-6)) for the m segments, total their sum (as a double: no overflow before the
        // bound test). Returns 2 when the total passes max_points, 1 when a segment is split, else 0.
        template <class Len>
        int part_counts(int64_t m, double spacing, int64_t max_points, Len len, std::vector<int64_t> &parts,
                        double &total)
        {
            parts.resize(static_cast<size_t>(std::max<int64_t>(m, 0)));
            bool split = false;
            total = 0.0;
            for (int64_t i = 0; i < m; ++i)
            {
                const double k = std::max(1.0, std::ceil(len(i) / spacing - 1e-6));
                total += k;
                if (total > static_cast<double>(max_points))
                    return 2;
                parts[static_cast<size_t>(i)] = static_cast<int64_t>(k);
                split = split || k > 1.0;
            }
            return split ? 1 : 0;
        }
    }  // namespace

    int densify(const double *p, int64_t n, double spacing, int64_t max_points, std::vector<double> &out)
    {
        out.clear();
        const int64_t m = n - 1;
        std::vector<int64_t> parts;
        double total;
        const int split = part_counts(
            m, spacing, max_points,
            [p](int64_t i) { return std::hypot(p[2 * i + 2] - p[2 * i], p[2 * i + 3] - p[2 * i + 1]); }, parts, total);
        if (split != 1)
            return split;
        out.reserve(static_cast<size_t>(2 * (static_cast<int64_t>(total) + 1)));
        for (int64_t i = 0; i < m; ++i)
        {
            const double x = p[2 * i], y = p[2 * i + 1];
            const double sx = p[2 * i + 2] - x, sy = p[2 * i + 3] - y;
            const int64_t k = parts[static_cast<size_t>(i)];
            const double kd = static_cast<double>(k);
            for (int64_t j = 0; j < k; ++j)
            {
                const double t = static_cast<double>(j) / kd;
                out.push_back(x + t * sx);
                out.push_back(y + t * sy);
            }
        }
        out.push_back(p[2 * m]);
        out.push_back(p[2 * m + 1]);
        return 1;
    }

    namespace
    {
        // path_min_clearance's coarse pass: the bound from every stride-th segment; exact: that
        // bound is already the minimum (a short path's segments all searched below the cap)
        double coarse_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border, bool &exact)
        {
            exact = false;
            const int64_t m = polyline_clearance_count(n);
            double best = max_dist;
            if (m >= 2)
            {
                // every stride-th segment (every segment of a short path)
                const int64_t stride = m > 2 * COARSE_SEGMENTS ? m / COARSE_SEGMENTS : 1;
                const int64_t first = stride / 2;
                // First those segments searched only up to NEAR_BOUND cells (a narrow swath each): a
                // value below that cap is a distance some square attains, a bound. A segment in open
                // space searched with the whole cap first would pay a search as wide as its own
                // clearance before a segment near an obstacle brings the bound down.
                const double near = std::min(best, NEAR_BOUND);
                for (int64_t i = first; i < m && best > 0.0; i += stride)
                {
                    const double v = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * i + 2], p[2 * i + 3],
                                                       std::min(best, near), border);
                    if (v < near)
                        best = std::min(best, v);
                }
                // a short path's segments were all searched up to the cap: below it, that is the minimum
                if (stride == 1 && (best < near || near >= max_dist))
                {
                    exact = true;
                    return best;
                }
                if (!(best < near) && stride > 1)  // none within the cap: the spread segments' whole search
                    for (int64_t i = first; i < m && best > 0.0; i += stride)
                        best = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * i + 2], p[2 * i + 3], best, border);
            }
            return best;
        }
    }  // namespace

    double path_min_clearance(const GridView &g, const double *p, int64_t n, double max_dist, bool border)
    {
        bool exact;
        const double best = coarse_clearance(g, p, n, max_dist, border, exact);
        if (exact)
            return best;
        return best > 0.0 ? polyline_min_clearance(g, p, n, best, border) : best;
    }

    double cell_chain_clearance(const GridView &g, const double *p, int64_t n, bool border)
    {
        // Every point a cell centre (c + 0.5, r + 0.5) of a free cell, every chord a move to one of
        // the 8 neighbours (or none), a diagonal move with both side cells free: each chord lies in
        // the 2 x 1 or 2 x 2 block of free cells it spans, at least 0.5 from the block's boundary,
        // so at least 0.5 from every obstacle square (and, with border, from the outside, the
        // blocks being inside the grid). A centre whose 4-neighbour is an obstacle square is 0.5
        // from it: the minimum is 0.5 then. The searches compute that value exactly as well (the
        // terms of such chords are sums and products of quarters and halves, exact far below
        // 2^40 cells, and sqrt(0.25) is 0.5), so the closed form returns the same float.
        if (n < 1)
            return -1.0;
        const auto obstacle = [&](int64_t c, int64_t r) { return g.contains(c, r) ? g.occ[r * g.cols + c] != 0 : border; };
        const double cols = static_cast<double>(g.cols), rows = static_cast<double>(g.rows);
        bool touch = false;
        int64_t pc = 0, pr = 0;
        for (int64_t i = 0; i < n; ++i)
        {
            const double x = p[2 * i], y = p[2 * i + 1];
            const double fx = std::floor(x), fy = std::floor(y);
            if (!(x - fx == 0.5 && y - fy == 0.5 && fx >= 0.0 && fy >= 0.0 && fx < cols && fy < rows))
                return -1.0;  // (NaN fails here too)
            const int64_t c = static_cast<int64_t>(fx), r = static_cast<int64_t>(fy);
            if (g.occ[r * g.cols + c] != 0)
                return -1.0;
            if (i > 0)
            {
                const int64_t dc = c - pc, dr = r - pr;
                if (dc < -1 || dc > 1 || dr < -1 || dr > 1)
                    return -1.0;
                if (dc != 0 && dr != 0 && (g.occ[pr * g.cols + c] != 0 || g.occ[r * g.cols + pc] != 0))
                    return -1.0;  // a diagonal move past an obstacle's corner
            }
            touch = touch || obstacle(c - 1, r) || obstacle(c + 1, r) || obstacle(c, r - 1) || obstacle(c, r + 1);
            pc = c, pr = r;
        }
        return touch ? 0.5 : -1.0;
    }

    double path_min_clearance(const GridView &g, const BlockedCount &bc, const double *p, int64_t n, double max_dist,
                              bool border)
    {
        if (bc.empty() || n < 2 || bc.cols != g.cols || bc.rows != g.rows)
            return path_min_clearance(g, p, n, max_dist, border);
        // a search path between cell centres that runs along an obstacle: 0.5, in closed form
        const double chain = cell_chain_clearance(g, p, n, border);
        if (chain >= 0.0)
            return std::min(max_dist, chain);
        bool exact;
        double best = coarse_clearance(g, p, n, max_dist, border, exact);
        if (exact)
            return best;
        const double cols = static_cast<double>(g.cols), rows = static_cast<double>(g.rows);
        for (int64_t i = 0; i + 1 < n && best > 0.0; ++i)
        {
            const double x0 = p[2 * i], y0 = p[2 * i + 1], x1 = p[2 * i + 2], y1 = p[2 * i + 3];
            // the segment's box grown by the bound (and a margin for the rounding of these sums):
            // every point within `best` of the segment lies inside it, so a box of free cells (and,
            // with border, inside the grid) holds no square nearer than best; min(best, the
            // segment's value) is best then
            const double mag = std::max(std::max(std::fabs(x0), std::fabs(x1)), std::max(std::fabs(y0), std::fabs(y1)));
            const double grow = best + 1e-9 + 1e-12 * (mag + best);
            const double lx = std::min(x0, x1) - grow, hx = std::max(x0, x1) + grow;
            const double ly = std::min(y0, y1) - grow, hy = std::max(y0, y1) + grow;
            bool skip = false;
            if (border)
                skip = lx >= 0.0 && ly >= 0.0 && hx < cols && hy < rows &&
                       bc.box_free(static_cast<int64_t>(lx), static_cast<int64_t>(ly), static_cast<int64_t>(hx),
                                   static_cast<int64_t>(hy));
            else if (hx < 0.0 || hy < 0.0 || lx >= cols || ly >= rows)
                skip = true;  // no cell within the box (outside the grid does not count)
            else
            {
                const int64_t c0 = lx <= 0.0 ? 0 : static_cast<int64_t>(lx), r0 = ly <= 0.0 ? 0 : static_cast<int64_t>(ly);
                const int64_t c1 = hx >= cols ? g.cols - 1 : static_cast<int64_t>(hx);
                const int64_t r1 = hy >= rows ? g.rows - 1 : static_cast<int64_t>(hy);
                skip = bc.box_free(c0, r0, c1, r1);
            }
            if (!skip)
                best = segment_clearance(g, x0, y0, x1, y1, best, border);
        }
        return best;
    }

    int64_t curve_turns(const double *p, int64_t n, double noise_coef, double kmin)
    {
        Scratch<int64_t, 1> scratch;
        std::vector<int64_t> &kept = scratch.v;
        dedup_indices(p, n, kept);
        const int64_t m = static_cast<int64_t>(kept.size());
        if (m < 3)
            return 0;
        double maxabs = 0.0;
        for (const int64_t k : kept)
            maxabs = std::max(maxabs, std::max(std::fabs(p[2 * k]), std::fabs(p[2 * k + 1])));
        const double scale = noise_coef * maxabs;
        const double half = 0.5 * TWO_PI;
        int64_t count = 0;
        int prev = 0;
        // the chord of segment i - 1 (kept[i - 1] -> kept[i]), its length and heading (the
        // heading only once needed), carried along
        double ax = p[2 * kept[1]] - p[2 * kept[0]], ay = p[2 * kept[1] + 1] - p[2 * kept[0] + 1];
        double la = std::sqrt(ax * ax + ay * ay), ha = 0.0;
        bool have_ha = false;
        for (int64_t i = 1; i + 1 < m; ++i)
        {
            const double bx = p[2 * kept[i + 1]] - p[2 * kept[i]], by = p[2 * kept[i + 1] + 1] - p[2 * kept[i] + 1];
            const double lb = std::sqrt(bx * bx + by * by);
            // sqrt(x*x + y*y) is hypot to two ulps; a relative 1e-12 band covers that
            const double lbar = 0.5 * (la + lb);
            if (!std::isfinite(lbar))
                return -1;
            const double noise = scale / lbar, kthr = kmin * lbar;
            const double thr = std::max(noise, kthr);
            const double cross = ax * by - ay * bx, dot = ax * bx + ay * by, ll = la * lb;
            int sign = 0;
            bool decided = false;
            if (dot > 0.5 * ll)
            {
                // |d| < 60 degrees: sin |d| <= |d| <= tan |d| bound the angle between the chords
                // (the definition's d is it to ~1e-15, its difference of two atan2 values): far
                // from the thresholds (the margins below, and then some) no atan2 is needed
                const double ac = std::fabs(cross);
                const double lo = ac / ll * (1.0 - 1e-13) - 1e-15, hi = ac / dot * (1.0 + 1e-13) + 1e-15;
                const double band = 1e-12 * hi + 1e-13 + 1e-12 * thr;
                if (hi < noise - band - 1e-12 * noise || hi < kthr - band - 1e-12 * kthr)
                    decided = true;  // straight on
                else if (lo > thr + band)
                {
                    decided = true;
                    sign = cross > 0.0 ? 1 : -1;
                }
            }
            if (!decided)
            {
                // near a threshold or turning by 60 degrees or more: the heading change as the
                // definition takes it (libm's atan2, +-2 pi wrap), undecided within a margin
                if (!have_ha)
                    ha = std::atan2(ay, ax);
                const double hb = std::atan2(by, bx);
                const double dh = hb - ha;
                ha = hb;
                have_ha = true;
                const double d = dh > half ? dh - TWO_PI : dh <= -half ? dh + TWO_PI : dh;
                const double ad = std::fabs(d);
                if (ad >= half - 1e-9)
                    return -1;
                const double margin = 1e-12 * ad + 1e-13;
                if (std::fabs(ad - noise) <= margin + 1e-12 * noise)
                    return -1;
                if (ad > noise)
                {
                    if (std::fabs(ad - kthr) <= margin + 1e-12 * kthr)
                        return -1;
                    if (ad > kthr)
                        sign = d > 0.0 ? 1 : -1;
                }
            }
            else
                have_ha = false;
            if (sign != 0 && sign != prev)
                ++count;
            prev = sign;
            ax = bx;
            ay = by;
            la = lb;
        }
        return count;
    }

    int metric_parts(const double *p, int64_t n, double tol_rad, double spacing, int64_t max_points, MetricParts &o)
    {
        reduce_indices(p, n, tol_rad, o.kept);
        o.chord_len.assign(static_cast<size_t>(std::max<int64_t>(n - 1, 0)), 0.0);
        Hypot hyp;
        for (int64_t i = 0; i + 1 < n; ++i)
            o.chord_len[static_cast<size_t>(i)] = hyp(p[2 * i + 2] - p[2 * i], p[2 * i + 3] - p[2 * i + 1]);
        o.qchords.clear();
        o.dchords.clear();
        o.hoff.clear();
        o.dcount = o.hcount = 0;
        o.lbar.clear();
        o.vpos.clear();
        const int64_t m = static_cast<int64_t>(o.kept.size());
        const int64_t *kept = o.kept.data();
        const size_t mq = static_cast<size_t>(std::max<int64_t>(m - 1, 0));
        Scratch<double, 2> qlen_scratch;
        std::vector<double> &qlen = qlen_scratch.v;
        qlen.resize(mq);
        o.qchords.resize(2 * mq);
        for (int64_t i = 0; i + 1 < m; ++i)
        {
            const int64_t a = kept[i], b = kept[i + 1];
            const double dx = p[2 * b] - p[2 * a], dy = p[2 * b + 1] - p[2 * a + 1];
            o.qchords[static_cast<size_t>(i)] = dx;
            o.qchords[mq + static_cast<size_t>(i)] = dy;
            // a chord of pts itself: the same operands, the same hypot
            qlen[static_cast<size_t>(i)] = b == a + 1 ? o.chord_len[static_cast<size_t>(a)] : hyp(dx, dy);
        }
        if (m < 3)
            return 0;
        // densify's parts (the same lengths: hypot of the same chords)
        Scratch<int64_t, 3> parts_scratch;
        std::vector<int64_t> &parts = parts_scratch.v;
        int split = 0;
        double total = 0.0;
        if (spacing > 0.0)
        {
            split = part_counts(m - 1, spacing, max_points, [&qlen](int64_t i) { return qlen[static_cast<size_t>(i)]; },
                                parts, total);
            if (split == 2)
                return 2;
        }
        if (split == 0)
        {
            o.hoff.clear();
            o.dcount = o.hcount = 0;
            o.lbar.resize(static_cast<size_t>(m - 2));
            for (int64_t i = 0; i + 2 < m; ++i)
                o.lbar[static_cast<size_t>(i)] = 0.5 * (qlen[static_cast<size_t>(i)] + qlen[static_cast<size_t>(i + 1)]);
            return 0;
        }
        // densify's points (the same expressions, each made once), their chords and lengths,
        // and lbar as each next length comes
        const int64_t count = static_cast<int64_t>(total);  // (an exact sum of integers <= max_points)
        o.vpos.resize(static_cast<size_t>(m));
        o.hoff.resize(static_cast<size_t>(m));
        o.dchords.resize(static_cast<size_t>(2 * count));
        o.lbar.resize(static_cast<size_t>(count - 1));
        o.dcount = count;
        // the chords kept for the headings: all parts of a q chord, or one when its parts are
        // equal bit for bit (the same operands, the same heading: a grid path's axis and
        // diagonal runs); w counts them, hoff[i] is q chord i's first
        int64_t w = 0;
        // part e of q's chord i as densify makes it: q_i + (e / parts_i) (q_i+1 - q_i)
        const auto part_point = [&](int64_t i, int64_t e, double &px, double &py)
        {
            const double x = p[2 * kept[i]], y = p[2 * kept[i] + 1];
            const double t = static_cast<double>(e) / static_cast<double>(parts[static_cast<size_t>(i)]);
            px = x + t * (p[2 * kept[i + 1]] - x);
            py = y + t * (p[2 * kept[i + 1] + 1] - y);
        };
        double cx, cy;
        part_point(0, 0, cx, cy);
        double prev_len = 0.0;
        int64_t j = 0;
        for (int64_t i = 0; i + 1 < m; ++i)
        {
            o.vpos[static_cast<size_t>(i)] = j;
            o.hoff[static_cast<size_t>(i)] = w;
            const int64_t k = parts[static_cast<size_t>(i)];
            uint64_t fx = 0, fy = 0, differ = 0;  // the first part's bits; any part's that differ
            for (int64_t e = 0; e < k; ++e, ++j)
            {
                // the next point: this chord's next part, the next chord's first, or the end
                double nx, ny;
                if (e + 1 < k)
                    part_point(i, e + 1, nx, ny);
                else if (i + 2 < m)
                    part_point(i + 1, 0, nx, ny);
                else
                    nx = p[2 * kept[m - 1]], ny = p[2 * kept[m - 1] + 1];
                const double dx = nx - cx, dy = ny - cy;
                o.dchords[static_cast<size_t>(w + e)] = dx;
                o.dchords[static_cast<size_t>(count + w + e)] = dy;
                uint64_t bx, by;
                std::memcpy(&bx, &dx, sizeof bx);
                std::memcpy(&by, &dy, sizeof by);
                if (e == 0)
                    fx = bx, fy = by;
                differ |= (bx ^ fx) | (by ^ fy);
                // an unsplit chord is q's own (x + 0 sx == x, and the next point is q's next vertex)
                const double len = k == 1 ? qlen[static_cast<size_t>(i)] : hyp(dx, dy);
                if (j > 0)
                    o.lbar[static_cast<size_t>(j - 1)] = 0.5 * (prev_len + len);
                prev_len = len;
                cx = nx, cy = ny;
            }
            w += differ != 0 ? k : 1;
        }
        o.vpos[static_cast<size_t>(m - 1)] = count;
        o.hoff[static_cast<size_t>(m - 1)] = w;
        o.hcount = w;
        return 0;
    }

    void turn_values(const double *hq, int64_t nq, const double *hd, const int64_t *hoff, int64_t nd,
                     const int64_t *vpos, double tiny, TurnValues &o)
    {
        // Every element of d and b is written here or, for the changes sent to the exponential
        // (fq, fd) and the copies of a q change (dst, src), by metric_values: sized, not cleared
        // (no fill of buffers that are overwritten; their capacity stays between calls).
        const int64_t nq1 = std::max<int64_t>(nq - 1, 0), nd1 = std::max<int64_t>(nd - 1, 0);
        o.d.resize(static_cast<size_t>(nq1));
        o.x.resize(static_cast<size_t>(nq1 + nd1));
        o.fq.resize(static_cast<size_t>(nq1));
        Scratch<char, 4> known_scratch;
        std::vector<char> &known = known_scratch.v;
        known.resize(static_cast<size_t>(nq1));
        double *d = o.d.data(), *x = o.x.data();
        int64_t *fq = o.fq.data();
        size_t nx = 0, nfq = 0;
        for (int64_t i = 0; i < nq1; ++i)
        {
            const double dh = hq[i + 1] - hq[i];
            const bool small = std::fabs(dh) < tiny;
            known[static_cast<size_t>(i)] = small;
            if (small)
                d[i] = dh + 0.0;  // (a zero's wrap is +0)
            else
            {
                fq[nfq++] = i;
                x[nx++] = dh;
            }
        }
        o.fq.resize(nfq);
        o.dst.clear();
        o.src.clear();
        if (nd < 2)
        {
            o.x.resize(nx);
            o.b.clear();
            o.fd.clear();
            return;
        }
        o.b.resize(static_cast<size_t>(nd1));
        o.fd.resize(static_cast<size_t>(nd1));
        double *b = o.b.data();
        int64_t *fd = o.fd.data();
        size_t nfd = 0;
        // q's chord i is the resampling's chords vpos[i] .. vpos[i + 1] - 1; the resampling's
        // vertex j + 1 (change b[j]) is a part's between two of them, or, for j = vpos[i + 1] - 1
        // with i + 1 < nq, q's interior vertex i + 1 (change d[i])
        // (the headings of chord i's parts: hd[hoff[i] ..], one for all when they are equal)
        for (int64_t i = 0; i < nq; ++i)
        {
            const int64_t jv = vpos[i + 1] - 1;
            if (hoff[i + 1] - hoff[i] == 1)
                for (int64_t j = vpos[i]; j < jv; ++j)
                    b[j] = 0.0;  // (h - h + 0.0: +0)
            else
            {
                const double *h = hd + hoff[i] - vpos[i];  // h[j]: part j's heading
                for (int64_t j = vpos[i]; j < jv; ++j)
                {
                    const double dh = h[j + 1] - h[j];
                    if (std::fabs(dh) < tiny)
                        b[j] = dh + 0.0;
                    else
                    {
                        fd[nfd++] = j;
                        x[nx++] = dh;
                    }
                }
            }
            if (i + 1 >= nq)
                break;
            const double dh = hd[hoff[i + 1]] - hd[hoff[i + 1] - 1];  // the next chord's first, this one's last
            if (dh == hq[i + 1] - hq[i])
            {
                // the same change (a zero's sign aside, which its wrap drops): the same wrap
                if (known[static_cast<size_t>(i)])
                    b[jv] = d[i];
                else
                {
                    o.dst.push_back(jv);
                    o.src.push_back(i);
                }
            }
            else if (std::fabs(dh) < tiny)
                b[jv] = dh + 0.0;
            else
            {
                fd[nfd++] = jv;
                x[nx++] = dh;
            }
        }
        o.fd.resize(nfd);
        o.x.resize(nx);
    }

    namespace
    {
        // NumPy's pairwise_sum for doubles (PW_BLOCKSIZE 128, eight accumulators)
        double pairwise(const double *a, int64_t n)
        {
            if (n < 8)
            {
                double res = 0.0;
                for (int64_t i = 0; i < n; ++i)
                    res += a[i];
                return res;
            }
            if (n <= 128)
            {
                double r[8];
                for (int k = 0; k < 8; ++k)
                    r[k] = a[k];
                int64_t i = 8;
                for (; i < n - (n % 8); i += 8)
                    for (int k = 0; k < 8; ++k)
                        r[k] += a[i + k];
                double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
                for (; i < n; ++i)
                    res += a[i];
                return res;
            }
            int64_t n2 = n / 2;
            n2 -= n2 % 8;
            return pairwise(a, n2) + pairwise(a + n2, n - n2);
        }
    }  // namespace

    double numpy_sum(const double *a, int64_t n) { return 0.0 + pairwise(a, n); }

    MetricValues metric_values(const MetricParts &parts, TurnValues &tv, const double *w, int64_t nw)
    {
        const size_t nfq = tv.fq.size();
        for (size_t i = 0; i < nfq && static_cast<int64_t>(i) < nw; ++i)
            tv.d[static_cast<size_t>(tv.fq[i])] = w[i];
        const bool resampled = !parts.vpos.empty();  // (the chords may have been moved out)
        if (resampled)
        {
            for (size_t i = 0; i < tv.fd.size() && static_cast<int64_t>(nfq + i) < nw; ++i)
                tv.b[static_cast<size_t>(tv.fd[i])] = w[nfq + i];
            for (size_t i = 0; i < tv.dst.size(); ++i)
                tv.b[static_cast<size_t>(tv.dst[i])] = tv.d[static_cast<size_t>(tv.src[i])];
        }
        MetricValues v{};
        v.length = numpy_sum(parts.chord_len.data(), static_cast<int64_t>(parts.chord_len.size()));
        const std::vector<double> &d = tv.d;
        const std::vector<double> &b = resampled ? tv.b : tv.d;
        v.turns = static_cast<int64_t>(d.size());
        Scratch<double, 5> tmp_scratch;
        std::vector<double> &tmp = tmp_scratch.v;
        tmp.resize(std::max(d.size(), b.size()));
        for (size_t i = 0; i < d.size(); ++i)
            tmp[i] = std::fabs(d[i]);
        v.turning_angle = numpy_sum(tmp.data(), static_cast<int64_t>(d.size()));
        v.smoothness = v.max_curvature = 0.0;
        if (!b.empty())
        {
            // (b * b) / lbar and |b| / lbar, as NumPy evaluates them elementwise; np.max's value
            // A zero change over a positive lbar gives +0 for both (no division needed): most of a
            // resampled polyline's changes (the parts of one chord). The maximum of the rest and,
            // when a zero was skipped, 0 is the sequential maximum (std::max passes over NaN
            // either way; lbar is never NaN for finite points).
            double mx = -std::numeric_limits<double>::infinity();
            bool zero = false;
            const double *lbar = parts.lbar.data();
            for (size_t i = 0; i < b.size(); ++i)
            {
                const double bi = b[i], li = lbar[i];
                if (bi == 0.0 && li > 0.0)
                {
                    tmp[i] = 0.0;
                    zero = true;
                    continue;
                }
                tmp[i] = (bi * bi) / li;
                mx = std::max(mx, std::fabs(bi) / li);
            }
            if (zero)
                mx = std::max(mx, 0.0);
            v.smoothness = numpy_sum(tmp.data(), static_cast<int64_t>(b.size()));
            v.max_curvature = mx;
        }
        return v;
    }

    bool polyline_free(const GridView &g, const BlockedCount &bc, const double *p, int64_t n)
    {
        const bool table = !bc.empty() && bc.cols == g.cols && bc.rows == g.rows;
        const double cols = static_cast<double>(g.cols), rows = static_cast<double>(g.rows);
        for (int64_t i = 0; i + 1 < n; ++i)
        {
            const double x0 = p[2 * i], y0 = p[2 * i + 1], x1 = p[2 * i + 2], y1 = p[2 * i + 3];
            if (table)
            {
                // the chord's box grown past the snapping band (2 SNAP_EPS, and the rounding of
                // coordinates this large): every point the exact test may snap a point of the chord
                // to lies inside it; a box of free cells inside the grid holds no obstacle interior
                // and no shared corner of two obstacle cells, so the chord is free
                const double mag = std::max(std::max(std::fabs(x0), std::fabs(x1)), std::max(std::fabs(y0), std::fabs(y1)));
                const double grow = 2e-9 + 1e-14 * mag;
                const double lx = std::min(x0, x1) - grow, hx = std::max(x0, x1) + grow;
                const double ly = std::min(y0, y1) - grow, hy = std::max(y0, y1) + grow;
                if (lx >= 0.0 && ly >= 0.0 && hx < cols && hy < rows &&
                    bc.box_free(static_cast<int64_t>(lx), static_cast<int64_t>(ly), static_cast<int64_t>(hx),
                                static_cast<int64_t>(hy)))
                    continue;
            }
            if (!segment_free(g, x0, y0, x1, y1))
                return false;
        }
        return true;
    }
}  // namespace oia
