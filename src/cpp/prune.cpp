// prune.cpp

#include "prune.h"

#include "line_of_sight.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace oia
{
    namespace
    {
        constexpr double CHAIN_FACTOR = 1.5;  // moves per unit of Manhattan distance (see prune.h)
        constexpr double CHAIN_SLACK = 8.0;   // moves for the cell ends and junctions
        constexpr double PATH_SLACK = 4.0;    // |phi - path length| on an optimal path

        inline double manhattan(const double *p, int64_t a, int64_t b)
        {
            return std::fabs(p[2 * a] - p[2 * b]) + std::fabs(p[2 * a + 1] - p[2 * b + 1]);
        }


        // A segment (Manhattan length >= PROBE_MIN cells) with a point 1e-6 inside an obstacle cell is
        // blocked (that point lies in the blocked set): probe t = 1/2, 1/4, 3/4, 1/8, ... (at most 15
        // points, about PROBE_LONG / 4 cells apart on a long segment, >= 1 cell on a short one) before
        // walking it (a probe costs a few operations, a walk ~100 per crossed grid line). Exact: a probe
        // only ever proves "blocked", and hit is then that obstacle cell (its core is crossed).
        constexpr double PROBE_MIN = 4.0;
        // segments shorter than this (Manhattan, cells) are walked without the free radii (same result):
        // the radius look-up per piece costs more than the few jumps it gives there (and a lattice segment
        // without them takes the integer walk, line_of_sight.cpp; measured: 32 beats 16 on random-32/64,
        // arena and Paris_1_256)
        constexpr double FR_MIN = 32.0;
        constexpr double PROBE_LONG = 48.0;
        bool probe_blocked(const GridView &g, double x0, double y0, double x1, double y1, int64_t *hit)
        {
            const double dx = x1 - x0, dy = y1 - y0;
            const double len = std::fabs(dx) + std::fabs(dy);
            if (len < PROBE_MIN)
                return false;
            const double spacing = len < PROBE_LONG ? 1.0 : PROBE_LONG / 4.0;
            // levels: the largest (<= 4) with len / 2^levels >= spacing (from 1); the divisions and
            // products by powers of two are exact, so these comparisons decide as len / 2^(l + 1) >= spacing
            const int levels = len >= 16.0 * spacing ? 4 : len >= 8.0 * spacing ? 3 : len >= 4.0 * spacing ? 2 : 1;
            // t = 1/2, 1/4, 3/4, 1/8, ...: num / 2^level in that order (exact dyadics)
            static constexpr double T[15] = {0.5,    0.25,   0.75,   0.125,  0.375,  0.625,  0.875,  0.0625,
                                             0.1875, 0.3125, 0.4375, 0.5625, 0.6875, 0.8125, 0.9375};
            constexpr double MU = 1e-6;
            const int count = (1 << levels) - 1;
            for (int j = 0; j < count; ++j)
            {
                const double t = T[j];
                const double x = x0 + t * dx, y = y0 + t * dy;
                // the segment lies in the grid's box (its ends are free), so x, y >= 0: the casts floor
                const int64_t c = static_cast<int64_t>(x), r = static_cast<int64_t>(y);
                const double fx = static_cast<double>(c), fy = static_cast<double>(r);
                if (g.blocked(c, r) && x - fx >= MU && fx + 1.0 - x >= MU && y - fy >= MU && fy + 1.0 - y >= MU)
                {
                    hit[0] = c;
                    hit[1] = r;
                    return true;
                }
            }
            return false;
        }

        // The obstacle cells that blocked earlier candidates, each grown to the longest horizontal and
        // vertical runs of obstacle cells through it (at most RUN_CAP cells either way), most recently
        // useful first. A candidate whose segment meets a run's box shrunk by MU = 1e-6 is blocked:
        // the open box lies in the blocked set (the interior of the union of its obstacle squares), and
        // the walk tests a point of the segment inside it (a crossing point on one of its inner grid
        // lines, or the midpoint of a piece inside one of its cells, which is then strictly inside that
        // cell: a chord of a cell with a point MU inside it has its midpoint inside too). For a run of
        // one cell this is crosses_cell_core (line_of_sight.h).
        class BlockerCache
        {
          public:
            bool rejects(double x0, double y0, double x1, double y1)
            {
                // segment_meets_box per run, its terms of the segment alone computed once
                const double mx = std::max(x0, x1), nx = std::min(x0, x1), my = std::max(y0, y1), ny = std::min(y0, y1);
                const double dx = x1 - x0, dy = y1 - y0;
                for (int i = 0; i < size_; ++i)
                    if (meets(runs_[i], x0, y0, mx, nx, my, ny, dx, dy))
                    {
                        const Run hitrun = runs_[i];  // most recently useful first (unused slots: an empty box)
                        for (int j = i; j > 0; --j)
                            runs_[j] = runs_[j - 1];
                        runs_[0] = hitrun;
                        return true;
                    }
                return false;
            }

            /// the test of the first (most recently useful) run for segments from (x0, y0): segment_meets_box
            /// with the run's differences to (x0, y0) computed once (the same values)
            struct FirstTest
            {
                double x0, y0, lx, hx, ly, hy, rly, rlx, rhx, rhy;
                // the anchor's side of each box side: max(x0, x1) < lx iff x0 < lx and x1 < lx, and so on
                bool xl, xh, yl, yh;

                bool operator()(double x1, double y1) const
                {
                    if ((xl & (x1 < lx)) | (xh & (x1 > hx)) | (yl & (y1 < ly)) | (yh & (y1 > hy)))
                        return false;
                    const double dx = x1 - x0, dy = y1 - y0;
                    return !straddle_free(dx * rly, dx * rhy, dy * rlx, dy * rhx);
                }
            };

            FirstTest first_test(double x0, double y0) const
            {
                const Run &q = runs_[0];
                return FirstTest{x0,          y0,          q.lx,        q.hx,        q.ly,     q.hy,    q.ly - y0,
                                 q.lx - x0,   q.hx - x0,   q.hy - y0,   x0 < q.lx,   x0 > q.hx, y0 < q.ly, y0 > q.hy};
            }

            /// true iff one run proves every point of the box [bx0, bx1] x [by0, by1] blocked from (x0, y0):
            /// the points whose segment from (x0, y0) meets a convex set form a convex set, so its four
            /// corners suffice
            bool rejects_box(double x0, double y0, double bx0, double bx1, double by0, double by1) const
            {
                for (int i = 0; i < size_; ++i)
                {
                    // a segment from (x0, y0) left of the run that meets it ends at x >= lx, and so on:
                    // a box not beyond the run on those sides has a corner outside its shadow
                    const Run &q = runs_[i];
                    const bool behind = !((x0 < q.lx) & (bx0 < q.lx)) & !((x0 > q.hx) & (bx1 > q.hx)) &
                                        !((y0 < q.ly) & (by0 < q.ly)) & !((y0 > q.hy) & (by1 > q.hy));
                    if (behind && proves(q, x0, y0, bx0, by0) && proves(q, x0, y0, bx1, by0) &&
                        proves(q, x0, y0, bx0, by1) && proves(q, x0, y0, bx1, by1))
                        return true;
                }
                return false;
            }

            void add(const GridView &g, int64_t c, int64_t r)
            {
                if (!g.blocked(c, r))
                    return;  // not an obstacle cell (never expected): nothing proven by it
                int64_t c0 = c, c1 = c, r0 = r, r1 = r;
                while (c - c0 < RUN_CAP && g.blocked(c0 - 1, r))
                    --c0;
                while (c1 - c < RUN_CAP && g.blocked(c1 + 1, r))
                    ++c1;
                while (r - r0 < RUN_CAP && g.blocked(c, r0 - 1))
                    --r0;
                while (r1 - r < RUN_CAP && g.blocked(c, r1 + 1))
                    ++r1;
                // the longer run last, so it is tried first; a lone cell once
                const Run across = make_run(c0, c1, r, r), along = make_run(c, c, r0, r1);
                const bool wide = c1 - c0 >= r1 - r0;
                if (c1 > c0 && r1 > r0)
                    push(wide ? along : across);
                push(wide ? across : along);
            }

          private:
            struct Run
            {
                double lx, hx, ly, hy;  // cells [c0, c1] x [r0, r1], all obstacles (one of the spans is 1), shrunk by MU
            };
            static constexpr double MU = 1e-6;
            static Run make_run(int64_t c0, int64_t c1, int64_t r0, int64_t r1)
            {
                return Run{static_cast<double>(c0) + MU, static_cast<double>(c1 + 1) - MU, static_cast<double>(r0) + MU,
                           static_cast<double>(r1 + 1) - MU};
            }
            static constexpr int CAP = 4;
            static constexpr Run EMPTY{INFINITY, -INFINITY, INFINITY, -INFINITY};
            static constexpr int64_t RUN_CAP = 512;
            // unused slots: an empty box (lx > hx), which no segment meets
            Run runs_[CAP] = {EMPTY, EMPTY, EMPTY, EMPTY};

            int size_ = 0;  // runs in use (the first ones)

            void push(const Run &run)
            {
                size_ = std::min(size_ + 1, CAP);
                for (int j = size_ - 1; j > 0; --j)
                    runs_[j] = runs_[j - 1];
                runs_[0] = run;
            }

            // the separating-axis test of crosses_cell_core (line_of_sight.h) on the run's box shrunk by MU
            static bool proves(const Run &q, double x0, double y0, double x1, double y1)
            {
                return segment_meets_box(x0, y0, x1, y1, q.lx, q.hx, q.ly, q.hy);
            }

            // segment_meets_box(x0, y0, x1, y1, box of q) with mx = max(x0, x1), nx = min(x0, x1), my, ny
            // likewise, dx = x1 - x0, dy = y1 - y0 (the same operations on the same values)
            static bool meets(const Run &q, double x0, double y0, double mx, double nx, double my, double ny, double dx,
                              double dy)
            {
                if ((mx < q.lx) | (nx > q.hx) | (my < q.ly) | (ny > q.hy))
                    return false;
                return !straddle_free(dx * (q.ly - y0), dx * (q.hy - y0), dy * (q.lx - x0), dy * (q.hx - x0));
            }
        };

        constexpr int BLOCK_SHIFT = 4, FANOUT_SHIFT = 1;
        constexpr int64_t BLOCK = int64_t(1) << BLOCK_SHIFT;  // the smallest block; each level above groups FANOUT blocks
        constexpr int64_t FANOUT = int64_t(1) << FANOUT_SHIFT;
        constexpr int RUN_SHIFT = 5;  // blocks of at most 2^RUN_SHIFT points also get the run test
        /// prune_one_way gives its blocks the quadrant forms (the bound rules on blocks) from this many points
        /// (measured: on shorter paths building them costs more than the block skips they give)
        constexpr int64_t FORMS_MIN = 129;
        /// prune_two_way's optimal mode sets up the bounds (and the rejections they give) from this many forward
        /// points (measured, random-32/64, arena, Paris_1_256, 64room_005: every size class of shorter paths is
        /// faster without them, 13-30 %; maze512-1-0 gains from them at 80+ points)
        constexpr int64_t BOUNDS_MIN = 129;

        // the four sign pairs (sx, sy) of the quadrant forms below: |u| + |v| = max over them of sx u + sy v
        constexpr double SGX[4] = {1.0, 1.0, -1.0, -1.0};
        constexpr double SGY[4] = {1.0, -1.0, 1.0, -1.0};

        struct BlockBound
        {
            /// min over the block of lo_x - 1.5 (sx x_x + sy y_x) per sign pair: then
            /// min_x (lo_x - 1.5 M(s, x)) = min over the pairs of (q + 1.5 (sx x_s + sy y_s)), exactly
            double q[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
            /// the same with ilo - eoff and M (-inf: some point has no interval)
            double a[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
            double ihi = 0.0;       ///< max |ihi|
            double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;  ///< bounding box
        };

        // a point (x, y) with bound l (lo, or ilo - eoff; NaN: none) into the quadrant forms f of its block
        inline void add_forms(double f[4], double l, double x, double y, double factor)
        {
            if (std::isnan(l))
            {
                f[0] = f[1] = f[2] = f[3] = -INFINITY;
                return;
            }
            const double u = x + y, v = x - y;  // sx x + sy y for the four sign pairs: u, v, -v, -u
            f[0] = std::min(f[0], l - factor * u);
            f[1] = std::min(f[1], l - factor * v);
            f[2] = std::min(f[2], l + factor * v);
            f[3] = std::min(f[3], l + factor * u);
        }

        // min over a block of l_x - factor M(s, x), from its forms and ks = sx x_s + sy y_s per sign pair
        inline double forms_min(const double f[4], const double ks[4], double factor)
        {
            return std::min(std::min(f[0] + factor * ks[0], f[1] + factor * ks[1]),
                            std::min(f[2] + factor * ks[2], f[3] + factor * ks[3]));
        }

        // the coarse rule of prune.h for every point of the block: lo_x - hi_s - 1.5 M(s, x) > margin
        inline bool coarse_block_rejects(const BlockBound &b, const double ks[4], double hi_s, double margin)
        {
            return forms_min(b.q, ks, CHAIN_FACTOR) - hi_s > margin;
        }

        // the interval rule for every point of the block (none on a grid line with s: the caller's test):
        // ilo_x - ihi_s - (M(s, x) + e_s + e_x + 1) > 1e-7 (1 + |ihi_x| + |ihi_s|)
        inline bool interval_block_rejects(const BlockBound &b, const double ks[4], double ihi_s, double eoff_s)
        {
            return forms_min(b.a, ks, 1.0) - (ihi_s + eoff_s + 1.0) > 1e-7 * (1.0 + b.ihi + std::fabs(ihi_s));
        }

        // the blocks of the next level: FANOUT consecutive blocks merged
        void merge_blocks(const std::vector<BlockBound> &in, std::vector<BlockBound> &out)
        {
            out.assign((in.size() + FANOUT - 1) / FANOUT, BlockBound{});
            for (size_t i = 0; i < in.size(); ++i)
            {
                BlockBound &b = out[i / FANOUT];
                const BlockBound &c = in[i];
                for (int k = 0; k < 4; ++k)
                {
                    b.q[k] = std::min(b.q[k], c.q[k]);
                    b.a[k] = std::min(b.a[k], c.a[k]);
                }
                b.ihi = std::max(b.ihi, c.ihi);
                b.x0 = std::min(b.x0, c.x0);
                b.x1 = std::max(b.x1, c.x1);
                b.y0 = std::min(b.y0, c.y0);
                b.y1 = std::max(b.y1, c.y1);
            }
        }

        // floor(v) without the libm call (x86-64 has no floor instruction before SSE4.1): exact, the
        // truncating cast and one correction for |v| < 1e15; std::floor otherwise (and for NaN)
        inline double floor_of(double v)
        {
            if (!(std::fabs(v) < 1e15))
                return std::floor(v);
            const double t = static_cast<double>(static_cast<int64_t>(v));
            return t > v ? t - 1.0 : t;
        }

        // |frac(x) - 1/2| + |frac(y) - 1/2| of point i: how far a cell centre next to it can be
        inline double centre_offset(const double *p, int64_t i)
        {
            return std::fabs(p[2 * i] - floor_of(p[2 * i]) - 0.5) + std::fabs(p[2 * i + 1] - floor_of(p[2 * i + 1]) - 0.5);
        }

        // |v - nearbyint(v)| <= 4e-9: v - floor(v) and floor(v) + 1 - v are exact when they are that small (Sterbenz)
        inline bool near_int(double v)
        {
            const double f = floor_of(v);
            return v - f <= 4e-9 || (f + 1.0) - v <= 4e-9;
        }

        // both ends on one horizontal or vertical grid line (within the snap band, widely)
        inline bool on_one_grid_line(const double *p, int64_t s, int64_t d)
        {
            return (std::fabs(p[2 * s + 1] - p[2 * d + 1]) <= 8e-9 && near_int(p[2 * s + 1])) ||
                   (std::fabs(p[2 * s] - p[2 * d]) <= 8e-9 && near_int(p[2 * s]));
        }


        // segment_free of every input segment, in the cell units of GridSegmentChecker.many. A move
        // between the centres of two 4-adjacent free cells, or of two diagonal free cells whose two
        // side cells are free, lies in the union of those closed free cells and passes no pinch
        // corner: free without a walk.
        bool input_segments_free(const GridView &g, const double *w, int64_t n, double ox, double oy, double res)
        {
            for (int64_t i = 0; i + 1 < n; ++i)
            {
                const double x0 = (w[2 * i] - ox) / res, y0 = (w[2 * i + 1] - oy) / res;
                const double x1 = (w[2 * i + 2] - ox) / res, y1 = (w[2 * i + 3] - oy) / res;
                const double fx0 = floor_of(x0), fy0 = floor_of(y0), fx1 = floor_of(x1), fy1 = floor_of(y1);
                if (x0 - fx0 == 0.5 && y0 - fy0 == 0.5 && x1 - fx1 == 0.5 && y1 - fy1 == 0.5)
                {
                    const int64_t c0 = static_cast<int64_t>(fx0), r0 = static_cast<int64_t>(fy0);
                    const int64_t c1 = static_cast<int64_t>(fx1), r1 = static_cast<int64_t>(fy1);
                    const int64_t dc = c1 - c0, dr = r1 - r0;
                    if (std::abs(dc) + std::abs(dr) == 1 && g.free(c0, r0) && g.free(c1, r1))
                        continue;
                    if (std::abs(dc) == 1 && std::abs(dr) == 1 && g.free(c0, r0) && g.free(c1, r1) && g.free(c1, r0) &&
                        g.free(c0, r1))
                        continue;
                }
                if (!segment_free(g, x0, y0, x1, y1))
                    return false;
            }
            return true;
        }

        void to_cells(const std::vector<double> &world, double ox, double oy, double res, std::vector<double> &u)
        {
            u.resize(world.size());
            for (size_t i = 0; i < world.size(); i += 2)
            {
                u[i] = (world[i] - ox) / res;
                u[i + 1] = (world[i + 1] - oy) / res;
            }
        }

        // bisect() into a buffer
        void bisect_into(const double *p, int64_t n, int k, std::vector<double> &out)
        {
            out.clear();
            if (n < 2 || k <= 1)
            {
                out.assign(p, p + 2 * std::max<int64_t>(n, 0));
                return;
            }
            out.resize(static_cast<size_t>(2 * ((n - 1) * k + 1)));
            double *o = out.data();
            for (int64_t i = 0; i + 1 < n; ++i)
            {
                const double ax = p[2 * i], ay = p[2 * i + 1], bx = p[2 * i + 2], by = p[2 * i + 3];
                const double dx = bx - ax, dy = by - ay;
                for (int j = 0; j < k; ++j)
                {
                    const double t = static_cast<double>(j) / static_cast<double>(k);
                    *o++ = ax + t * dx;
                    *o++ = ay + t * dy;
                }
            }
            o[0] = p[2 * n - 2];
            o[1] = p[2 * n - 1];
        }

        // bisect_into and to_cells in one pass (the same arithmetic); `reversed`: the bisected points in reverse
        // order, out[i] = bisect(p)[N - 1 - i] (and u likewise)
        void bisect_cells(const double *p, int64_t n, int k, double ox, double oy, double res, bool reversed,
                          std::vector<double> &out, std::vector<double> &u)
        {
            if (n < 2 || k <= 1)
            {
                const int64_t m = std::max<int64_t>(n, 0);
                out.resize(static_cast<size_t>(2 * m));
                for (int64_t i = 0; i < m; ++i)
                {
                    const int64_t src = reversed ? m - 1 - i : i;
                    out[2 * i] = p[2 * src];
                    out[2 * i + 1] = p[2 * src + 1];
                }
                to_cells(out, ox, oy, res, u);
                return;
            }
            const int64_t N = (n - 1) * k + 1;
            out.resize(static_cast<size_t>(2 * N));
            u.resize(static_cast<size_t>(2 * N));
            const int64_t first = reversed ? 2 * (N - 1) : 0, step = reversed ? -2 : 2;  // bisect index 0's slot
            double *o = out.data() + first, *c = u.data() + first;
            for (int64_t i = 0; i + 1 < n; ++i)
            {
                const double ax = p[2 * i], ay = p[2 * i + 1], bx = p[2 * i + 2], by = p[2 * i + 3];
                const double dx = bx - ax, dy = by - ay;
                for (int j = 0; j < k; ++j)
                {
                    const double t = static_cast<double>(j) / static_cast<double>(k);
                    const double x = ax + t * dx, y = ay + t * dy;
                    o[0] = x;
                    o[1] = y;
                    c[0] = (x - ox) / res;
                    c[1] = (y - oy) / res;
                    o += step;
                    c += step;
                }
            }
            o[0] = p[2 * n - 2];
            o[1] = p[2 * n - 1];
            c[0] = (o[0] - ox) / res;
            c[1] = (o[1] - oy) / res;
        }

        // Buffers of one thread's prune_one_way calls (looked up once per call; the core releases the
        // GIL, so they are per thread): no allocation per call once they have grown
        struct OneWayWork
        {
            std::vector<double> eoff, ia;
            std::vector<std::vector<BlockBound>> levels;
            /// per point: its end test in this call (stamp: free, stamp + 1: blocked; other values: not
            /// tested yet), so a call needs no clearing pass
            std::vector<uint32_t> end_state;
            uint32_t stamp = 0;
        };

        [[gnu::noinline]] OneWayWork &one_way_work()
        {
            thread_local OneWayWork w;
            return w;
        }

        // The same for prune_two_way (its own, as it calls prune_one_way in between)
        struct TwoWayWork
        {
            std::vector<double> b1, u1, G, eo1, lo1, hi1, phi1, ilo1, ihi1, p1, rev, u2, lo2, hi2, phi2, ilo2, ihi2;
            PruneResult r1, r2;
        };

        [[gnu::noinline]] TwoWayWork &two_way_work()
        {
            thread_local TwoWayWork w;
            return w;
        }

        /// A pass's per-point terms computed by its caller (prune_two_way's forward pass, with the bounds):
        /// ia = ilo - eoff per point, the scale max |lo|, |hi| and max |ihi| (NaN ihi skipped), as
        /// prune_one_way_into computes them
        struct PassTerms
        {
            const double *ia = nullptr;
            double scale = 0.0, ihi_abs = 0.0;
        };

        /// The forward pass's free walks for the backward pass of prune_two_way: the backward input is the
        /// bisected forward result reversed (u2 index n2 - 1 - v kk holds forward vertex v), and the forward
        /// pass walked kept[v] -> kept[v + 1] free, so the backward candidate from vertex v + 1 to vertex v
        /// is that segment reversed: free without a walk when it is a lattice_segment (line_of_sight.h: its
        /// walk decides as exact arithmetic does, in both directions alike; the coordinates are compared bit
        /// for bit; a free segment has no point 1e-6 inside an obstacle cell, so no probe would have proved
        /// it blocked). It is still counted as a check, as the walk it replaces.
        struct ForwardFree
        {
            const double *u1;       ///< forward pass points (cell units)
            const int64_t *kept;    ///< forward pass kept indices (m1)
            int64_t m1, kk, n2;

            bool proves(const double *p, int64_t s, int64_t d) const
            {
                const int64_t fs = n2 - 1 - s, fd = n2 - 1 - d;  // forward bisection indices
                if (fd < 0 || fs != fd + kk || fd % kk != 0)
                    return false;
                const int64_t v = fd / kk;
                if (v + 1 >= m1)
                    return false;
                const double *a = u1 + 2 * kept[v], *b = u1 + 2 * kept[v + 1];
                return p[2 * d] == a[0] && p[2 * d + 1] == a[1] && p[2 * s] == b[0] && p[2 * s + 1] == b[1] &&
                       lattice_segment(a[0], a[1], b[0], b[1]);
            }
        };

        void prune_one_way_into(const GridView &g, const double *p, int64_t n, const double *lo, const double *hi,
                                const FreeRadius *fr, const double *phi, DeadlinePoll *dl, const double *ilo,
                                const double *ihi, OneWayWork &w, BlockerCache &blockers, PruneResult &out,
                                const double *eoff_in = nullptr, const ForwardFree *known = nullptr,
                                const PassTerms *pre = nullptr);
    }  // namespace

    BlockRules block_rules(const double *pts, const double *lo, const double *ilo, const double *ihi, int64_t n,
                           double sx, double sy, double hi_s, double margin, double ihi_s, double eoff_s)
    {
        BlockBound b;
        for (int64_t i = 0; i < n; ++i)
        {
            add_forms(b.q, lo[i], pts[2 * i], pts[2 * i + 1], CHAIN_FACTOR);
            add_forms(b.a, ilo[i] - centre_offset(pts, i), pts[2 * i], pts[2 * i + 1], 1.0);
            if (!std::isnan(ihi[i]))
                b.ihi = std::max(b.ihi, std::fabs(ihi[i]));
        }
        double ks[4];
        for (int k = 0; k < 4; ++k)
            ks[k] = SGX[k] * sx + SGY[k] * sy;
        return BlockRules{coarse_block_rejects(b, ks, hi_s, margin), interval_block_rejects(b, ks, ihi_s, eoff_s)};
    }

    std::vector<double> bisect(const double *p, int64_t n, int k)
    {
        std::vector<double> out;
        bisect_into(p, n, k, out);
        return out;
    }

    PruneResult prune_one_way(const GridView &g, const double *p, int64_t n, const double *lo, const double *hi,
                              const FreeRadius *fr, const double *phi, DeadlinePoll *dl, const double *ilo,
                              const double *ihi)
    {
        PruneResult out;
        BlockerCache blockers;
        prune_one_way_into(g, p, n, lo, hi, fr, phi, dl, ilo, ihi, one_way_work(), blockers, out);
        return out;
    }

    namespace
    {
    void prune_one_way_into(const GridView &g, const double *p, int64_t n, const double *lo, const double *hi,
                            const FreeRadius *fr, const double *phi, DeadlinePoll *dl, const double *ilo,
                            const double *ihi, OneWayWork &w, BlockerCache &blockers, PruneResult &out,
                            const double *eoff_in, const ForwardFree *known, const PassTerms *pre)
    {
        out.kept.clear();
        out.checks = 0;
        out.complete = true;
        out.stopped = false;
        if (n <= 0)
            return;
        const bool bounded = lo != nullptr && hi != nullptr;
        double margin = CHAIN_SLACK;  // one constant per call
        // centre_offset per point (for the interval test): eoff_in, or computed into w.eoff
        std::vector<double> &eoffv = w.eoff;
        std::vector<double> &iav = w.ia;     // ilo - eoff (NaN: no interval), unless the caller gives it
        double ihi_abs = 0.0;      // max |ihi| over the points with an interval
        // Aligned blocks of BLOCK, 2 BLOCK, 4 BLOCK, ... points with the quadrant forms of lo and of
        // ilo - eoff, the maximum of |ihi| and the bounding box: when the block's forms prove every
        // point of it rejected by the bound tests below, the block is skipped in one step. The
        // largest block ending at d is tried when d is the last point of a smallest block (or n - 1).
        std::vector<std::vector<BlockBound>> &levels = w.levels;
        if (levels.empty())
            levels.emplace_back();
        // the quadrant forms only on a path of FORMS_MIN points or more: on a shorter one they cost more
        // to build than their block skips save (its blocks keep the run test on their boxes)
        const bool forms = n >= FORMS_MIN;
        // a short pass without bounds (plain): no blocks at all (their run test skips little there; the
        // candidate tests and the tight loops behind a run reject the same candidates one by one)
        const bool plain = !bounded && ilo == nullptr && phi == nullptr && !forms;
        std::vector<BlockBound> &leaf = levels[0];
        leaf.assign(plain ? 0 : static_cast<size_t>((n + BLOCK - 1) / BLOCK), BlockBound{});
        if (ilo != nullptr && pre == nullptr)
        {
            if (eoff_in == nullptr)
                eoffv.resize(static_cast<size_t>(n));
            iav.resize(static_cast<size_t>(n));
        }
        double *const eoffw = eoff_in == nullptr ? eoffv.data() : nullptr;
        const double *const eoff = eoff_in == nullptr ? eoffv.data() : eoff_in;
        const double *const ia = pre != nullptr ? pre->ia : iav.data();
        double scale = 0.0;
        if (pre != nullptr)
        {
            // the caller's terms (the bounds and intervals are given): the smallest blocks only
            scale = pre->scale;
            ihi_abs = pre->ihi_abs;
            for (int64_t i = 0; i < n; ++i)
            {
                BlockBound &bb = leaf[static_cast<size_t>(i >> BLOCK_SHIFT)];
                const double x = p[2 * i], y = p[2 * i + 1];
                if (forms)
                {
                    add_forms(bb.q, lo[i], x, y, CHAIN_FACTOR);
                    add_forms(bb.a, ia[i], x, y, 1.0);
                    if (!std::isnan(ihi[i]))
                        bb.ihi = std::max(bb.ihi, std::fabs(ihi[i]));
                }
                bb.x0 = std::min(bb.x0, x);
                bb.x1 = std::max(bb.x1, x);
                bb.y0 = std::min(bb.y0, y);
                bb.y1 = std::max(bb.y1, y);
            }
        }
        else if (!plain)
            for (int64_t i = 0; i < n; ++i)
            {
                // one pass: the scale of the bounds, the interval terms and the smallest blocks
                BlockBound &bb = leaf[static_cast<size_t>(i >> BLOCK_SHIFT)];
                const double x = p[2 * i], y = p[2 * i + 1];
                if (bounded)
                {
                    scale = std::max(scale, std::max(std::fabs(lo[i]), std::fabs(hi[i])));
                    if (forms)
                        add_forms(bb.q, lo[i], x, y, CHAIN_FACTOR);
                }
                if (ilo != nullptr)
                {
                    if (eoffw != nullptr)
                        eoffw[i] = centre_offset(p, i);
                    iav[static_cast<size_t>(i)] = ilo[i] - eoff[i];
                    if (forms)
                        add_forms(bb.a, ia[i], x, y, 1.0);
                    if (!std::isnan(ihi[i]))
                    {
                        ihi_abs = std::max(ihi_abs, std::fabs(ihi[i]));
                        if (forms)
                            bb.ihi = std::max(bb.ihi, std::fabs(ihi[i]));
                    }
                }
                bb.x0 = std::min(bb.x0, x);
                bb.x1 = std::max(bb.x1, x);
                bb.y0 = std::min(bb.y0, y);
                bb.y1 = std::max(bb.y1, y);
            }
        if (bounded)
            margin += 1e-7 * (1.0 + scale);
        // without bounds only the run test applies, on the blocks of at most 2^RUN_SHIFT points: the levels
        // above those are not built
        const bool bound_blocks = bounded && forms;
        const int max_top = bound_blocks ? std::numeric_limits<int>::max() : (RUN_SHIFT - BLOCK_SHIFT) / FANOUT_SHIFT;
        int top = 0;
        while (top < max_top && levels[top].size() > 1)
        {
            if (static_cast<int>(levels.size()) == top + 1)
                levels.emplace_back();
            merge_blocks(levels[top], levels[top + 1]);
            ++top;
        }
        const int top_tested = top;
        // per anchor: sx x_s + sy y_s per sign pair
        double ks[4] = {0.0, 0.0, 0.0, 0.0};
        bool s_on_x = false, s_on_y = false;  // near_int of the anchor's coordinates
        auto block_rejected = [&](const BlockBound &b, int64_t s, bool runs) {
            const double sx = p[2 * s], sy = p[2 * s + 1];
            if (bound_blocks)
            {
                if (coarse_block_rejects(b, ks, hi[s], margin))
                    return true;
                // the interval test skips candidates on one grid line with s: the block must have none
                if (ilo != nullptr && !std::isnan(ilo[s]) &&
                    !(s_on_y && sy >= b.y0 - 8e-9 && sy <= b.y1 + 8e-9) &&
                    !(s_on_x && sx >= b.x0 - 8e-9 && sx <= b.x1 + 8e-9))
                    if (interval_block_rejects(b, ks, ihi[s], eoff[s]))
                        return true;
            }
            return runs && blockers.rejects_box(sx, sy, b.x0, b.x1, b.y0, b.y1);
        };
        // segment_free(s, d) = both ends free and the walk between them free: test each end once, when a
        // candidate first needs it (most are rejected before)
        std::vector<uint32_t> &end_state = w.end_state;
        if (w.stamp >= UINT32_MAX - 3)
        {  // (after 2^31 calls) start over from zeros
            std::fill(end_state.begin(), end_state.end(), 0u);
            w.stamp = 0;
        }
        w.stamp += 2;  // >= 2: never the zeros of new entries
        const uint32_t stamp = w.stamp;
        if (end_state.size() < static_cast<size_t>(n))
            end_state.resize(static_cast<size_t>(n), 0u);
        auto end_free = [&](int64_t i) {
            uint32_t &e = end_state[static_cast<size_t>(i)];
            if (e != stamp && e != stamp + 1)
                e = point_blocked(g, p[2 * i], p[2 * i + 1]) ? stamp + 1 : stamp;
            return e == stamp;
        };
        const bool by_m = bounded || phi != nullptr || ilo != nullptr;  // some test before the walk uses M(s, d)
        out.kept.push_back(0);
        int64_t s = 0;
        while (s < n - 1)
        {
            int64_t next = -1;
            int64_t d = n - 1;
            if (bound_blocks)  // (the block forms' terms)
                for (int k = 0; k < 4; ++k)
                    ks[k] = SGX[k] * p[2 * s] + SGY[k] * p[2 * s + 1];
            if (ilo != nullptr)  // (the interval tests' grid-line exception)
            {
                s_on_x = near_int(p[2 * s]);
                s_on_y = near_int(p[2 * s + 1]);
            }
            while (d > s)
            {
                if (dl != nullptr && dl->tick())
                {
                    out.stopped = true;
                    return;
                }
                if (known != nullptr && d == s + known->kk && known->proves(p, s, d))
                {
                    // walked free by the forward pass (reversed): counted as the walk it replaces. The tests
                    // below would all pass it (each proves a segment blocked; its ends are free), so taking
                    // it here, before them, keeps every outcome
                    ++out.checks;
                    next = d;
                    break;
                }
                if (!plain && (d == n - 1 || ((d + 1) & (BLOCK - 1)) == 0))
                {
                    // the largest block ending at d that starts after s first (the runs on the small ones)
                    int lv = top_tested;
                    if (d != n - 1)  // the levels whose blocks end at d: d + 1 a multiple of their size
                        lv = std::min(top_tested, (__builtin_ctzll(static_cast<unsigned long long>(d + 1)) - BLOCK_SHIFT) / FANOUT_SHIFT);
                    bool skipped = false;
                    for (; lv >= 0; --lv)
                    {
                        const int sh = BLOCK_SHIFT + FANOUT_SHIFT * lv;
                        const int64_t q = d >> sh;
                        if ((q << sh) <= s)
                            continue;
                        if (block_rejected(levels[lv][static_cast<size_t>(q)], s, sh <= RUN_SHIFT))
                        {
                            d = (q << sh) - 1;
                            skipped = true;
                            break;
                        }
                    }
                    if (skipped)
                        continue;
                }
                const double msd = by_m ? manhattan(p, s, d) : 0.0;  // M(s, d), when a bound test uses it
                if (bounded)
                {
                    if (lo[d] - hi[s] - CHAIN_FACTOR * msd > margin)
                    {
                        --d;
                        continue;
                    }
                }
                if (phi != nullptr && !std::isnan(phi[s]) && !std::isnan(phi[d]) &&
                    std::fabs(phi[d] - phi[s]) - msd > 1e-7 * (1.0 + std::fabs(phi[d]) + std::fabs(phi[s])))
                {
                    --d;  // exact potentials: a free centre-to-centre segment gives a chain of M(s, d) moves
                    continue;
                }
                if (ilo != nullptr && !std::isnan(ilo[s]) && !std::isnan(ilo[d]) &&
                    !(s_on_y && std::fabs(p[2 * s + 1] - p[2 * d + 1]) <= 8e-9) && !(s_on_x && std::fabs(p[2 * s] - p[2 * d]) <= 8e-9))
                {
                    const double gap = std::max(ilo[d] - ihi[s], ilo[s] - ihi[d]);
                    const double moves = msd + eoff[s] + eoff[d] + 1.0;
                    if (gap - moves > 1e-7 * (1.0 + std::fabs(ihi[d]) + std::fabs(ihi[s])))
                    {
                        // potential intervals: see prune.h. The next candidates usually fall to the same
                        // test: a tight loop over them within this block (the same test with a tolerance at
                        // least as wide: it rejects no more; at most BLOCK candidates between two polls)
                        const double sx = p[2 * s], sy = p[2 * s + 1];
                        const bool sh = s_on_y, sv = s_on_x;
                        const double base = ihi[s] + eoff[s] + 1.0, tol = 1e-7 * (1.0 + ihi_abs + std::fabs(ihi[s]));
                        const int64_t stop = std::max(s, (d & ~(BLOCK - 1)) - 1);  // this block: its neighbour gets its block test
                        --d;
                        while (d > stop && ia[d] - base - (std::fabs(p[2 * d] - sx) + std::fabs(p[2 * d + 1] - sy)) > tol &&
                               !(sh && std::fabs(p[2 * d + 1] - sy) <= 8e-9) && !(sv && std::fabs(p[2 * d] - sx) <= 8e-9))
                            --d;
                        continue;
                    }
                }
                if (blockers.rejects(p[2 * s], p[2 * s + 1], p[2 * d], p[2 * d + 1]))
                {
                    // the run that proved it (now first) usually hides the next candidates too
                    // this block: its neighbour gets its block test (plain: no blocks, at most n candidates)
                    const int64_t stop = plain ? s : std::max(s, (d & ~(BLOCK - 1)) - 1);
                    --d;
                    const auto first = blockers.first_test(p[2 * s], p[2 * s + 1]);
                    while (d > stop && first(p[2 * d], p[2 * d + 1]))
                        --d;
                    continue;
                }
                // the tests above prove blocked segments whatever their ends; the walk needs both ends free
                if (!end_free(s) || !end_free(d))
                {
                    ++out.checks;
                    --d;
                    continue;
                }
                ++out.checks;
                int64_t hit[2];
                if (!probe_blocked(g, p[2 * s], p[2 * s + 1], p[2 * d], p[2 * d + 1], hit) &&
                    segment_free_between_free_points(g, p[2 * s], p[2 * s + 1], p[2 * d], p[2 * d + 1],
                                                     (by_m ? msd : manhattan(p, s, d)) >= FR_MIN ? fr : nullptr, hit))
                {
                    next = d;
                    break;
                }
                blockers.add(g, hit[0], hit[1]);
                --d;
            }
            if (next < 0)
            {
                out.complete = false;
                break;
            }
            out.kept.push_back(next);
            s = next;
        }
    }
    }  // namespace

    TwoWayResult prune_two_way(const GridView &g, const double *world, int64_t n, double ox, double oy,
                               double res, int k, bool optimal, const FreeRadius *fr, Clock::time_point deadline,
                               bool check_input)
    {
        TwoWayResult out;
        DeadlinePoll dl(deadline);
        if (dl.now())
        {
            out.stopped = true;
            out.points.assign(world, world + 2 * n);
            return out;
        }
        if (check_input && !input_segments_free(g, world, n, ox, oy, res))
        {
            out.input_free = false;
            out.complete = false;
            return out;
        }
        TwoWayWork &w = two_way_work();
        OneWayWork &w1 = one_way_work();
        BlockerCache blockers;  // the obstacle runs found by the forward pass prove backward candidates blocked too
        // pass 1: forward over the bisected path
        std::vector<double> &b1 = w.b1, &u1 = w.u1;
        bisect_cells(world, n, k, ox, oy, res, false, b1, u1);
        const int64_t n1 = static_cast<int64_t>(u1.size() / 2);
        // the bounds only on a forward pass of BOUNDS_MIN points or more (see prune.h): below that the
        // plain loop (run cache, probes, walks) is faster than setting them up, and keeps the same points
        optimal = optimal && n1 >= BOUNDS_MIN;
        std::vector<double> &lo1 = w.lo1, &hi1 = w.hi1, &phi1 = w.phi1, &ilo1 = w.ilo1, &ihi1 = w.ihi1;
        PassTerms pre1;
        if (optimal)
        {
            // one pass over the input's edges v (bisection points a = v kk .. b = a + kk): the arc length G
            // (arc_length's sums), the bounds G -+ PATH_SLACK, phi at the cell centres (the search's potential up
            // to one common offset), the centre offsets, then the edge's potential intervals (a point shared by
            // two edges ends with the later edge's, as in edge order); then the one-way pass's terms of the
            // points that are final (ilo - eoff, the scale of the bounds, max |ihi|)
            std::vector<double> &Gv = w.G;
            const size_t m = static_cast<size_t>(n1);
            Gv.resize(m), w.eo1.resize(m), lo1.resize(m), hi1.resize(m), phi1.resize(m), ilo1.resize(m), ihi1.resize(m);
            w1.ia.resize(m);
            double *const G = Gv.data(), *const lo = lo1.data(), *const hi = hi1.data(), *const phi = phi1.data();
            double *const eo = w.eo1.data(), *const ia = w1.ia.data();
            double *const ilo = ilo1.data(), *const ihi = ihi1.data();
            const double *const c = u1.data();
            const double nan = std::numeric_limits<double>::quiet_NaN();
            double len = 0.0, scale = 0.0, ihi_abs = 0.0;
            auto point = [&](int64_t i) {
                G[i] = len;
                const double l = len - PATH_SLACK, h = len + PATH_SLACK;
                lo[i] = l;
                hi[i] = h;
                scale = std::max(scale, std::max(std::fabs(l), std::fabs(h)));
                // |frac - 1/2| per coordinate: <= 1e-9 for a cell centre coordinate (k + 1/2, up to rounding far below
                // any grid feature); their sum is centre_offset (for the forward pass)
                const double ex = std::fabs(c[2 * i] - floor_of(c[2 * i]) - 0.5);
                const double ey = std::fabs(c[2 * i + 1] - floor_of(c[2 * i + 1]) - 0.5);
                eo[i] = ex + ey;
                const bool centre = (ex <= 1e-9) & (ey <= 1e-9);
                phi[i] = centre ? len : nan;
                ilo[i] = nan;
                ihi[i] = nan;
            };
            auto finish = [&](int64_t i) {  // point i's interval is final
                ia[i] = ilo[i] - eo[i];
                ihi_abs = std::max(ihi_abs, std::fabs(ihi[i]));  // (a NaN second argument: std::max keeps the first)
            };
            if (n1 > 0)
                point(0);
            const int kk = std::max(k, 1);
            for (int64_t v = 0; v + 1 < n; ++v)
            {
                const int64_t a = v * kk, b = (v + 1) * kk;
                auto next = [&](int64_t i) {  // (as arc_length)
                    const double dx = std::fabs(c[2 * i] - c[2 * i - 2]), dy = std::fabs(c[2 * i + 1] - c[2 * i - 1]);
                    len = len + (dx == 0.0 ? dy : dy == 0.0 ? dx : dx == dy ? dx * SQRT2 : std::hypot(dx, dy));
                    point(i);
                };
                if (kk == 2)
                {
                    next(a + 1);
                    next(b);
                }
                else
                    for (int64_t i = a + 1; i <= b; ++i)
                        next(i);
                // potential intervals on the path's edges between two cell centres that are a straight
                // run of moves (axis or diagonal, step 1 or sqrt 2): the cells along it are the path's
                // cells, phi grows by one step per cell, and a point at arc length G lies in cells (or at
                // the corner of a diagonal move, whose side cells have phi between) with phi in
                // [G - step, G + step] within [G_a, G_b]
                if (std::isfinite(phi[a]) && std::isfinite(phi[b]))
                {
                    const double dx = std::fabs(c[2 * b] - c[2 * a]), dy = std::fabs(c[2 * b + 1] - c[2 * a + 1]);
                    double step = 0.0;
                    if (dx <= 1e-9 || dy <= 1e-9)
                        step = 1.0;
                    else if (std::fabs(dx - dy) <= 1e-9)
                        step = SQRT2;
                    if (step != 0.0)
                    {
                        const double ga = G[a], gb = G[b];
                        auto put = [&](int64_t i) {
                            ilo[i] = std::max(ga, G[i] - step);
                            ihi[i] = std::min(gb, G[i] + step);
                        };
                        if (kk == 2)
                        {  // (the default bisection: three points, without the vectorised loop's set-up)
                            put(a);
                            put(a + 1);
                            put(b);
                        }
                        else
                            for (int64_t i = a; i <= b; ++i)
                                put(i);
                    }
                }
                if (kk == 2)
                {
                    finish(a);
                    finish(a + 1);
                }
                else
                    for (int64_t i = a; i < b; ++i)
                        finish(i);
            }
            if (n1 > 0)
                finish(n1 - 1);
            pre1 = PassTerms{ia, scale, ihi_abs};
        }
        PruneResult &r1 = w.r1;
        prune_one_way_into(g, u1.data(), n1, optimal ? lo1.data() : nullptr, optimal ? hi1.data() : nullptr, fr,
                           optimal ? phi1.data() : nullptr, &dl, optimal ? ilo1.data() : nullptr,
                           optimal ? ihi1.data() : nullptr, w1, blockers, r1, optimal ? w.eo1.data() : nullptr, nullptr,
                           optimal ? &pre1 : nullptr);
        out.checks += r1.checks;
        if (r1.stopped)
        {
            // kept points, then the bisected input from the anchor on (its pieces lie on the input)
            for (int64_t i : r1.kept)
                out.points.insert(out.points.end(), b1.begin() + 2 * i, b1.begin() + 2 * i + 2);
            out.points.insert(out.points.end(), b1.begin() + 2 * (r1.kept.back() + 1), b1.end());
            out.stopped = true;
            return out;
        }
        if (!r1.complete)
        {
            out.complete = false;
            return out;
        }
        const int64_t m1 = static_cast<int64_t>(r1.kept.size());
        std::vector<double> &p1 = w.p1;
        p1.resize(static_cast<size_t>(2 * m1));
        for (int64_t i = 0; i < m1; ++i)
        {
            p1[2 * i] = b1[2 * r1.kept[i]];
            p1[2 * i + 1] = b1[2 * r1.kept[i] + 1];
        }
        // pass 2: backward over the bisected result
        std::vector<double> &rev = w.rev, &u2 = w.u2;  // the bisected result reversed, and in cell units
        bisect_cells(p1.data(), m1, k, ox, oy, res, true, rev, u2);
        const int64_t n2 = static_cast<int64_t>(rev.size() / 2);
        std::vector<double> &lo2 = w.lo2, &hi2 = w.hi2, &phi2 = w.phi2;  // bounds of psi = -phi along the reversed path; exact phi
        std::vector<double> &ilo2 = w.ilo2, &ihi2 = w.ihi2;              // potential intervals of psi (NaN: unknown)
        const bool bounded2 = optimal && m1 >= 2;
        if (bounded2)
        {
            const int kk = std::max(k, 1);
            // u2 index of forward index f: n2 - 1 - f; forward vertex v sits at f = v * kk
            auto fwd = [&](int64_t f) { return u2.data() + 2 * (n2 - 1 - f); };
            lo2.resize(n2);
            hi2.resize(n2);
            phi2.assign(static_cast<size_t>(n2), std::nan(""));
            for (int64_t f = 0, v = 0, j = 0; f < n2; ++f)
            {
                double lo, hi;
                if (j == 0)
                {
                    lo = lo1[r1.kept[v]];
                    hi = hi1[r1.kept[v]];
                    phi2[n2 - 1 - f] = phi1[r1.kept[v]];
                }
                else
                {
                    const double *q = fwd(f), *a = fwd(v * kk), *b = fwd((v + 1) * kk);
                    const double ma = CHAIN_FACTOR * (std::fabs(q[0] - a[0]) + std::fabs(q[1] - a[1])) + CHAIN_SLACK;
                    const double mb = CHAIN_FACTOR * (std::fabs(q[0] - b[0]) + std::fabs(q[1] - b[1])) + CHAIN_SLACK;
                    const double la = lo1[r1.kept[v]] - ma, ha = hi1[r1.kept[v]] + ma;
                    const double lb = lo1[r1.kept[v + 1]] - mb, hb = hi1[r1.kept[v + 1]] + mb;
                    lo = std::max(la, lb);
                    hi = std::min(ha, hb);
                    if (lo > hi)  // inconsistent (rounding): fall back to the wider, surely valid one
                    {
                        lo = std::min(la, lb);
                        hi = std::max(ha, hb);
                    }
                }
                const int64_t t = n2 - 1 - f;
                lo2[t] = -hi;
                hi2[t] = -lo;
                if (++j == kk)  // f = v kk + j
                {
                    j = 0;
                    ++v;
                }
            }
            // Potential intervals. A forward vertex keeps its interval. A bisection point q on the
            // segment a -> b between two forward vertices (that segment was walked free) lies on the
            // free segment a -> q: unless a -> b lies on one grid line, the interval lemma (prune.h)
            // puts phi(X_q) within M(a, q) + e_a + e_q + 1 of phi(X_a) for every free cell X_q whose
            // closure holds q, and the same from b; the intersection of the two bounds.
            ilo2.assign(static_cast<size_t>(n2), std::nan(""));
            ihi2.assign(static_cast<size_t>(n2), std::nan(""));
            for (int64_t v = 0; v < m1; ++v)
            {
                const int64_t t = n2 - 1 - v * kk;  // u2 index of forward vertex v
                ilo2[t] = -ihi1[r1.kept[v]];
                ihi2[t] = -ilo1[r1.kept[v]];
            }
            for (int64_t v = 0; v + 1 < m1 && kk > 1; ++v)
            {
                const int64_t ta = n2 - 1 - v * kk, tb = n2 - 1 - (v + 1) * kk;
                const double la = ilo1[r1.kept[v]], ha = ihi1[r1.kept[v]];
                const double lb = ilo1[r1.kept[v + 1]], hb = ihi1[r1.kept[v + 1]];
                if (std::isnan(la) || std::isnan(ha) || std::isnan(lb) || std::isnan(hb) ||
                    on_one_grid_line(u2.data(), ta, tb))
                    continue;
                const double ea = centre_offset(u2.data(), ta), eb = centre_offset(u2.data(), tb);
                for (int64_t t = tb + 1; t < ta; ++t)
                {
                    const double eq = centre_offset(u2.data(), t);
                    const double ma = manhattan(u2.data(), t, ta) + ea + eq + 1.0;
                    const double mb = manhattan(u2.data(), t, tb) + eb + eq + 1.0;
                    const double lo = std::max(la - ma, lb - mb), hi = std::min(ha + ma, hb + mb);
                    if (lo <= hi)  // else (rounding) unknown
                    {
                        ilo2[t] = -hi;
                        ihi2[t] = -lo;
                    }
                }
            }
        }
        PruneResult &r2 = w.r2;
        const ForwardFree known{u1.data(), r1.kept.data(), m1, std::max(k, 1), n2};
        prune_one_way_into(g, u2.data(), n2, bounded2 ? lo2.data() : nullptr, bounded2 ? hi2.data() : nullptr, fr,
                           bounded2 ? phi2.data() : nullptr, &dl, bounded2 ? ilo2.data() : nullptr,
                           bounded2 ? ihi2.data() : nullptr, w1, blockers, r2, nullptr, &known);
        out.checks += r2.checks;
        if (r2.stopped)
        {
            // reversed progress: rev[kept...], rev[anchor + 1 ..]; returned in start -> goal order
            std::vector<int64_t> idx(r2.kept.begin(), r2.kept.end());
            for (int64_t t = r2.kept.back() + 1; t < n2; ++t)
                idx.push_back(t);
            out.points.resize(2 * idx.size());
            for (size_t i = 0; i < idx.size(); ++i)
            {
                const int64_t t = idx[idx.size() - 1 - i];
                out.points[2 * i] = rev[2 * t];
                out.points[2 * i + 1] = rev[2 * t + 1];
            }
            out.stopped = true;
            return out;
        }
        if (!r2.complete)
        {
            out.complete = false;
            return out;
        }
        const int64_t m2 = static_cast<int64_t>(r2.kept.size());
        out.points.resize(static_cast<size_t>(2 * m2));
        for (int64_t i = 0; i < m2; ++i)  // back to start -> goal order
        {
            const int64_t t = r2.kept[m2 - 1 - i];
            out.points[2 * i] = rev[2 * t];
            out.points[2 * i + 1] = rev[2 * t + 1];
        }
        return out;
    }
}  // namespace oia
