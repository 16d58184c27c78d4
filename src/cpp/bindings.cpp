// bindings.cpp
// ------------
// The Python module ompl_improved_astar._core: array conversion, argument checks,
// GIL release and enum binding around the units of src/cpp. No algorithm code here.
//
// Points are in cell units (x = col, y = row); the Python layer (search.py, grid.py)
// validates values. This layer checks only what would otherwise be undefined
// behaviour in C++ (array shapes, cell indices, index-type overflow).

#include "astar.h"
#include "bspline.h"
#include "clearance.h"
#include "grid_view.h"
#include "inflate.h"
#include "line_of_sight.h"
#include "metrics.h"
#include "polyanya.h"
#include "prune.h"
#include "smooth.h"
#include "taut.h"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/complex.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace
{
    using oia::AStarSearch;
    using oia::GridView;

    using GridArray = nb::ndarray<const uint8_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
    using PointArray = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
    using OffsetArray = nb::ndarray<const int32_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

    static_assert(sizeof(bool) == sizeof(uint8_t), "bool arrays are built on uint8 storage");

    GridView view(const GridArray &a)
    {
        return GridView(a.data(), static_cast<int64_t>(a.shape(1)), static_cast<int64_t>(a.shape(0)));
    }

    void require_columns(size_t got, size_t want, const char *what)
    {
        if (got != want)
            throw nb::value_error((std::string(what) + " must have shape (m, " + std::to_string(want) + ")").c_str());
    }

    // A numpy array owning `data` (moved); `Out` is the element type numpy sees.
    template <typename Out, size_t D, typename T>
    nb::ndarray<nb::numpy, Out, nb::ndim<D>> to_numpy(std::vector<T> &&data, const size_t (&shape)[D])
    {
        static_assert(sizeof(Out) == sizeof(T), "element size mismatch");
        if (data.empty())
            data.resize(1);  // numpy wants a valid pointer even for empty arrays
        auto *owned = new std::vector<T>(std::move(data));
        nb::capsule owner(owned, [](void *p) noexcept { delete static_cast<std::vector<T> *>(p); });
        return nb::ndarray<nb::numpy, Out, nb::ndim<D>>(reinterpret_cast<Out *>(owned->data()), D, shape, owner);
    }

    // -- search ---------------------------------------------------------------------------

    void search_init(AStarSearch *self, const GridArray &occ)
    {
        const int64_t rows = static_cast<int64_t>(occ.shape(0)), cols = static_cast<int64_t>(occ.shape(1));
        if (!oia::fits_search_index(rows, cols))
            throw nb::value_error(("grid of " + std::to_string(rows) + " x " + std::to_string(cols) +
                                   " cells is too large for the compiled search (at most " +
                                   std::to_string(oia::MAX_SEARCH_CELLS) + " cells)")
                                      .c_str());
        new (self) AStarSearch(occ.data(), rows, cols);
    }

    void require_cell(const AStarSearch &s, int64_t c, int64_t r, const char *what)
    {
        if (!s.contains(c, r))
            throw nb::index_error((std::string(what) + " cell (col, row) = (" + std::to_string(c) + ", " +
                                   std::to_string(r) + ") is outside the " + std::to_string(s.rows()) + " x " +
                                   std::to_string(s.cols()) + " (rows x cols) grid")
                                      .c_str());
    }

    void search_begin(AStarSearch &s, int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity,
                      oia::Heuristic heuristic, bool corner_cutting, double heuristic_weight,
                      oia::Algorithm algorithm)
    {
        require_cell(s, sc, sr, "start");
        require_cell(s, gc, gr, "goal");
        s.begin(sc, sr, gc, gr, connectivity, heuristic, corner_cutting, heuristic_weight, algorithm);
    }

    oia::SearchState search_step(AStarSearch &s, int64_t budget)
    {
        nb::gil_scoped_release release;
        return s.step(budget);
    }

    using CellArray = nb::ndarray<nb::numpy, int32_t, nb::ndim<2>>;
    using SearchResult = std::tuple<std::optional<CellArray>, int64_t, double>;

    // (cells (n, 2) int32 [col, row] or None, expansions, cost)
    SearchResult search_result(const AStarSearch &s)
    {
        std::vector<int32_t> cells;
        const double cost = s.path(cells);
        if (s.state() != oia::SearchState::Found)
            return {std::nullopt, s.expansions(), cost};
        const size_t shape[2] = {cells.size() / 2, 2};
        return {to_numpy<int32_t>(std::move(cells), shape), s.expansions(), cost};
    }

    SearchResult search_astar(AStarSearch &s, int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity,
                           oia::Heuristic heuristic, bool corner_cutting, double heuristic_weight)
    {
        search_begin(s, sc, sr, gc, gr, connectivity, heuristic, corner_cutting, heuristic_weight,
                     oia::Algorithm::AStar);
        search_step(s, 0);
        return search_result(s);
    }

    SearchResult search_jps(AStarSearch &s, int64_t sc, int64_t sr, int64_t gc, int64_t gr, oia::Heuristic heuristic)
    {
        search_begin(s, sc, sr, gc, gr, 8, heuristic, false, 1.0, oia::Algorithm::JPS);
        search_step(s, 0);
        return search_result(s);
    }

    // the same with the byte scanner (the reference of the block scanner; tests only)
    SearchResult search_jps_reference(AStarSearch &s, int64_t sc, int64_t sr, int64_t gc, int64_t gr,
                                      oia::Heuristic heuristic)
    {
        s.set_reference_scanner(true);
        try
        {
            SearchResult r = search_jps(s, sc, sr, gc, gr, heuristic);
            s.set_reference_scanner(false);
            return r;
        }
        catch (...)
        {
            s.set_reference_scanner(false);
            throw;
        }
    }

    void search_prepare_jps(AStarSearch &s)
    {
        nb::gil_scoped_release release;
        s.prepare_jps();
    }

    // -- line of sight, pruning, inflation, clearance ------------------------------------

    bool segment_free(const GridArray &occ, double x0, double y0, double x1, double y1)
    {
        const GridView g = view(occ);
        nb::gil_scoped_release release;
        return oia::segment_free(g, x0, y0, x1, y1);
    }

    bool point_free(const GridArray &occ, double x, double y) { return !oia::point_blocked(view(occ), x, y); }

    nb::ndarray<nb::numpy, bool, nb::ndim<1>> segments_free(const GridArray &occ, const PointArray &segs)
    {
        require_columns(segs.shape(1), 4, "segments");
        const GridView g = view(occ);
        const size_t m = segs.shape(0);
        std::vector<uint8_t> out(m);
        {
            nb::gil_scoped_release release;
            oia::segments_free(g, segs.data(), static_cast<int64_t>(m), reinterpret_cast<bool *>(out.data()));
        }
        const size_t shape[1] = {m};
        return to_numpy<bool>(std::move(out), shape);
    }

    using ValueArray = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

    // (coarse, interval): the pruning's block rules on one block (for tests)
    std::tuple<bool, bool> prune_block_rules(const PointArray &pts, const ValueArray &lo, const ValueArray &ilo,
                                             const ValueArray &ihi, double sx, double sy, double hi_s, double margin,
                                             double ihi_s, double eoff_s)
    {
        require_columns(pts.shape(1), 2, "points");
        const size_t n = pts.shape(0);
        if (lo.shape(0) != n || ilo.shape(0) != n || ihi.shape(0) != n)
            throw nb::value_error("lo, ilo, ihi must have one value per point");
        const oia::BlockRules r = oia::block_rules(pts.data(), lo.data(), ilo.data(), ihi.data(), static_cast<int64_t>(n),
                                                   sx, sy, hi_s, margin, ihi_s, eoff_s);
        return {r.coarse, r.interval};
    }

    // (kept indices, segment checks, complete); complete is False when the point
    // kept last has no collision-free successor (the input path collides there)
    std::tuple<std::vector<int64_t>, int64_t, bool> prune(const GridArray &occ, const PointArray &pts)
    {
        require_columns(pts.shape(1), 2, "points");
        const GridView g = view(occ);
        oia::PruneResult r;
        {
            nb::gil_scoped_release release;
            r = oia::prune_one_way(g, pts.data(), static_cast<int64_t>(pts.shape(0)));
        }
        return {std::move(r.kept), r.checks, r.complete};
    }

    using TwoWay = std::tuple<std::optional<nb::ndarray<nb::numpy, double, nb::ndim<2>>>, int64_t, bool>;
    // (points or None, checks, complete, stopped): with stopped, points is the valid progress so far
    using TwoWayTimed = std::tuple<std::optional<nb::ndarray<nb::numpy, double, nb::ndim<2>>>, int64_t, bool, bool>;

    oia::TwoWayResult two_way_run(const GridView &g, const oia::FreeRadius *fr, const PointArray &pts,
                                  double origin_x, double origin_y, double resolution, int k, bool optimal,
                                  double time_limit, bool check_input = false)
    {
        require_columns(pts.shape(1), 2, "points");
        if (k < 1)
            throw nb::value_error("k must be >= 1");
        if (std::isnan(time_limit))
            throw nb::value_error("time_limit must not be NaN");
        oia::TwoWayResult r;
        {
            nb::gil_scoped_release release;
            r = oia::prune_two_way(g, pts.data(), static_cast<int64_t>(pts.shape(0)), origin_x, origin_y, resolution,
                                   k, optimal, fr, oia::deadline_after(time_limit), check_input);
        }
        return r;
    }

    TwoWay two_way(const GridView &g, const oia::FreeRadius *fr, const PointArray &pts, double origin_x,
                   double origin_y, double resolution, int k, bool optimal)
    {
        oia::TwoWayResult r = two_way_run(g, fr, pts, origin_x, origin_y, resolution, k, optimal,
                                          std::numeric_limits<double>::infinity());
        if (!r.complete)
            return {std::nullopt, r.checks, false};
        const size_t shape[2] = {r.points.size() / 2, 2};
        return {to_numpy<double>(std::move(r.points), shape), r.checks, true};
    }

    // (points (m, 2) world units or None, segment checks, complete)
    TwoWay prune_two_way(const GridArray &occ, const PointArray &pts, double origin_x, double origin_y,
                         double resolution, int k, bool optimal)
    {
        return two_way(view(occ), nullptr, pts, origin_x, origin_y, resolution, k, optimal);
    }

    // A grid copy with its free radii: line of sight that jumps over open space.
    struct LineOfSight
    {
        std::vector<uint8_t> occ;
        GridView grid;
        oia::FreeRadius radius;
        oia::BlockedCount blocked;  // the smoothing's free-box test

        explicit LineOfSight(const GridArray &a)
          : occ(a.data(), a.data() + a.size()), grid(occ.data(), static_cast<int64_t>(a.shape(1)),
                                                     static_cast<int64_t>(a.shape(0))),
            radius(grid), blocked(grid)
        {
        }

        TwoWayTimed prune_two_way(const PointArray &pts, double origin_x, double origin_y, double resolution, int k,
                                  bool optimal, double time_limit, bool check_input) const
        {
            oia::TwoWayResult r = two_way_run(grid, &radius, pts, origin_x, origin_y, resolution, k, optimal,
                                              time_limit, check_input);
            if (!r.complete)
                return {std::nullopt, r.checks, false, r.stopped};
            const size_t shape[2] = {r.points.size() / 2, 2};
            return {to_numpy<double>(std::move(r.points), shape), r.checks, true, r.stopped};
        }

        // (status, points or None, control or None, repairs, sharp corners, inserted, bad segments, checks)
        nb::tuple smooth(const PointArray &pts, double origin_x, double origin_y, double resolution, double spacing,
                         double min_edge, int64_t max_repairs, double max_samples, double time_limit) const
        {
            if (std::isnan(time_limit))
                throw nb::value_error("time_limit must not be NaN");
            require_columns(pts.shape(1), 2, "points");
            if (pts.shape(0) < 2)
                throw nb::value_error("points must have at least 2 rows");
            oia::SmoothOutput r;
            {
                nb::gil_scoped_release release;
                r = oia::smooth_bspline(grid, &radius, pts.data(), static_cast<int64_t>(pts.shape(0)), origin_x,
                                        origin_y, resolution, spacing, min_edge, max_repairs, max_samples,
                                        oia::deadline_after(time_limit), blocked.empty() ? nullptr : &blocked);
            }
            nb::object points = nb::none(), control = nb::none();
            if (r.status == oia::SmoothStatus::Ok)
            {
                const size_t ps[2] = {r.points.size() / 2, 2}, cs[2] = {r.control.size() / 2, 2};
                points = nb::cast(to_numpy<double>(std::move(r.points), ps));
                control = nb::cast(to_numpy<double>(std::move(r.control), cs));
            }
            return nb::make_tuple(r.status, points, control, r.repairs, r.sharp, r.inserted, r.bad_segments, r.checks);
        }

        bool segment_free(double x0, double y0, double x1, double y1) const
        {
            nb::gil_scoped_release release;
            return !oia::point_blocked(grid, x0, y0) && !oia::point_blocked(grid, x1, y1) &&
                   oia::segment_free_between_free_points(grid, x0, y0, x1, y1, &radius);
        }
    };

    using Curve = nb::ndarray<nb::numpy, double, nb::ndim<2>>;
    using Params = nb::ndarray<nb::numpy, double, nb::ndim<1>>;
    using ParamArray = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

    // (points (n, 2), u (n,)) or None when the spacing is too small for max_samples
    std::optional<std::tuple<Curve, Params>> bspline_sample(const PointArray &control, double spacing,
                                                            const ParamArray &extra_u, double max_samples)
    {
        require_columns(control.shape(1), 2, "control");
        if (control.shape(0) < 4)
            throw nb::value_error("control must have at least 4 points");
        if (!(spacing > 0.0))
            throw nb::value_error("spacing must be > 0");
        oia::BSplineSamples r;
        {
            nb::gil_scoped_release release;
            r = oia::bspline_sample(control.data(), static_cast<int64_t>(control.shape(0)), spacing, extra_u.data(),
                                    static_cast<int64_t>(extra_u.shape(0)), max_samples);
        }
        if (r.too_many)
            return std::nullopt;
        const size_t n = r.u.size();
        const size_t pshape[2] = {n, 2}, ushape[1] = {n};
        return std::make_tuple(to_numpy<double>(std::move(r.points), pshape), to_numpy<double>(std::move(r.u), ushape));
    }

    // (4, 2): the Bezier points of piece j of the control sequence between parameters a < b (tests)
    Curve bspline_hull(const PointArray &control, int64_t j, double a, double b)
    {
        require_columns(control.shape(1), 2, "control");
        if (j < 0 || j + 4 > static_cast<int64_t>(control.shape(0)))
            throw nb::index_error("piece index out of range");
        std::vector<double> o(8);
        oia::BSplinePiece(control.data(), j).hull(a, b, o.data());
        const size_t shape[2] = {4, 2};
        return to_numpy<double>(std::move(o), shape);
    }

    nb::ndarray<nb::numpy, uint8_t, nb::ndim<2>> inflate(const GridArray &occ, const OffsetArray &offsets)
    {
        require_columns(offsets.shape(1), 2, "offsets");
        const GridView g = view(occ);
        std::vector<uint8_t> out(static_cast<size_t>(g.cells()));
        {
            nb::gil_scoped_release release;
            oia::inflate(g, offsets.data(), static_cast<int64_t>(offsets.shape(0)), out.data());
        }
        const size_t shape[2] = {occ.shape(0), occ.shape(1)};
        return to_numpy<uint8_t>(std::move(out), shape);
    }

    nb::ndarray<nb::numpy, double, nb::ndim<1>> polyline_clearance(const GridArray &occ, const PointArray &pts,
                                                                   double max_dist, bool border)
    {
        require_columns(pts.shape(1), 2, "points");
        const GridView g = view(occ);
        const int64_t n = static_cast<int64_t>(pts.shape(0));
        std::vector<double> out(static_cast<size_t>(oia::polyline_clearance_count(n)));
        {
            nb::gil_scoped_release release;
            oia::polyline_clearance(g, pts.data(), n, max_dist, border, out.data());
        }
        const size_t shape[1] = {out.size()};
        return to_numpy<double>(std::move(out), shape);
    }

    double polyline_min_clearance(const GridArray &occ, const PointArray &pts, double max_dist, bool border)
    {
        require_columns(pts.shape(1), 2, "points");
        const GridView g = view(occ);
        nb::gil_scoped_release release;
        return oia::polyline_min_clearance(g, pts.data(), static_cast<int64_t>(pts.shape(0)), max_dist, border);
    }

    // -- path metrics (metrics.h) ----------------------------------------------------------

    using IndexArray = nb::ndarray<nb::numpy, int64_t, nb::ndim<1>>;
    using PathArray2 = nb::ndarray<nb::numpy, double, nb::ndim<2>>;

    IndexArray dedup_indices(const PointArray &pts)
    {
        require_columns(pts.shape(1), 2, "points");
        std::vector<int64_t> kept;
        {
            nb::gil_scoped_release release;
            oia::dedup_indices(pts.data(), static_cast<int64_t>(pts.shape(0)), kept);
        }
        const size_t shape[1] = {kept.size()};
        return to_numpy<int64_t>(std::move(kept), shape);
    }

    IndexArray reduce_indices(const PointArray &pts, double tol_rad)
    {
        require_columns(pts.shape(1), 2, "points");
        std::vector<int64_t> kept;
        {
            nb::gil_scoped_release release;
            oia::reduce_indices(pts.data(), static_cast<int64_t>(pts.shape(0)), tol_rad, kept);
        }
        const size_t shape[1] = {kept.size()};
        return to_numpy<int64_t>(std::move(kept), shape);
    }

    // the resampled path, or None when no segment is longer than spacing; ValueError when it
    // would have more than max_points points
    std::optional<PathArray2> densify(const PointArray &pts, double spacing, int64_t max_points)
    {
        require_columns(pts.shape(1), 2, "points");
        if (pts.shape(0) < 2)
            throw nb::value_error("points must have at least 2 rows");
        if (!(spacing > 0.0))
            throw nb::value_error("spacing must be > 0");
        std::vector<double> out;
        int status;
        {
            nb::gil_scoped_release release;
            status = oia::densify(pts.data(), static_cast<int64_t>(pts.shape(0)), spacing, max_points, out);
        }
        if (status == 2)
            throw nb::value_error("more than max_points resampled points");
        if (status == 0)
            return std::nullopt;
        const size_t shape[2] = {out.size() / 2, 2};
        return to_numpy<double>(std::move(out), shape);
    }

    double path_min_clearance(const GridArray &occ, const PointArray &pts, double max_dist, bool border)
    {
        require_columns(pts.shape(1), 2, "points");
        const GridView g = view(occ);
        nb::gil_scoped_release release;
        return oia::path_min_clearance(g, pts.data(), static_cast<int64_t>(pts.shape(0)), max_dist, border);
    }

    // path_min_clearance with the grid's summed-area table (the line of sight's own grid copy)
    double path_min_clearance_los(const LineOfSight &los, const PointArray &pts, double max_dist, bool border)
    {
        require_columns(pts.shape(1), 2, "points");
        nb::gil_scoped_release release;
        return oia::path_min_clearance(los.grid, los.blocked, pts.data(), static_cast<int64_t>(pts.shape(0)), max_dist,
                                       border);
    }

    // every chord free under the exact segment test (cell units; the line of sight's grid)
    bool polyline_free_los(const LineOfSight &los, const PointArray &pts)
    {
        require_columns(pts.shape(1), 2, "points");
        nb::gil_scoped_release release;
        return oia::polyline_free(los.grid, los.blocked, pts.data(), static_cast<int64_t>(pts.shape(0)));
    }

    // metrics._curve_turns's count, or -1 when undecided (see metrics.h)
    int64_t curve_turns(const PointArray &pts, double noise_coef, double kmin)
    {
        require_columns(pts.shape(1), 2, "points");
        nb::gil_scoped_release release;
        return oia::curve_turns(pts.data(), static_cast<int64_t>(pts.shape(0)), noise_coef, kmin);
    }

    using ConstValues = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

    // path_metrics in three steps around NumPy's arctan2 and complex exponential (metrics.h):
    // one object per call (not shared between threads), holding the parts between the steps.
    // Its buffers come from a per-thread free list and go back to it (their capacity kept: a
    // long path's buffers are not mapped and faulted in again each call); the output arrays
    // are the caller's (metrics.py's per-thread scratch).
    struct MetricBuffers
    {
        oia::MetricParts parts;
        oia::TurnValues tv;
    };

    struct MetricBufferList
    {
        std::vector<std::unique_ptr<MetricBuffers>> free;
        ~MetricBufferList() { alive() = false; }
        static bool &alive()
        {
            thread_local bool flag = true;  // (trivially destructible: readable after the list is gone)
            return flag;
        }
        static MetricBufferList &get()
        {
            thread_local MetricBufferList list;
            return list;
        }
    };

    using OutValues = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
    using OutComplex = nb::ndarray<std::complex<double>, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

    struct MetricPass
    {
        std::unique_ptr<MetricBuffers> buf;
        int64_t nq = 0, nd = 0, nx = 0;

        MetricPass(const PointArray &pts, double tol_rad, double spacing, int64_t max_points)
        {
            require_columns(pts.shape(1), 2, "points");
            if (MetricBufferList::alive())
            {
                auto &list = MetricBufferList::get().free;
                if (!list.empty())
                {
                    buf = std::move(list.back());
                    list.pop_back();
                }
            }
            if (!buf)
                buf = std::make_unique<MetricBuffers>();
            int status;
            {
                nb::gil_scoped_release release;
                status = oia::metric_parts(pts.data(), static_cast<int64_t>(pts.shape(0)), tol_rad, spacing, max_points,
                                           buf->parts);
            }
            if (status == 2)
                throw nb::value_error("more than max_points resampled points");
            nq = static_cast<int64_t>(buf->parts.qchords.size() / 2);
            nd = buf->parts.hcount;  // (the resampling's headings asked: equal parts of a chord share one)
        }

        ~MetricPass()
        {
            // back to this thread's list, unless large (2^18 elements) or the list is full (two sets:
            // a nested call's; what a thread keeps stays a few MB)
            if (!buf || !MetricBufferList::alive())
                return;
            const oia::MetricParts &p = buf->parts;
            const size_t big = std::max({p.chord_len.capacity(), p.dchords.capacity(), p.qchords.capacity(),
                                         buf->tv.b.capacity(), buf->tv.x.capacity()});
            auto &list = MetricBufferList::get().free;
            if (big <= (size_t(1) << 18) && list.size() < 2)
                list.push_back(std::move(buf));
        }

        MetricPass(const MetricPass &) = delete;
        MetricPass &operator=(const MetricPass &) = delete;

        // (chords of the reduced path; of its resampling, those whose headings are asked (equal
        // parts of a chord share one), 0 when the resampling is the reduced path)
        nb::tuple sizes() const { return nb::make_tuple(nq, nd); }

        // the chords' components into qx, qy (nq each) and dx, dy (nd each, when nd > 0)
        void chords(OutValues qx, OutValues qy, std::optional<OutValues> dx, std::optional<OutValues> dy) const
        {
            const oia::MetricParts &p = buf->parts;
            if (static_cast<int64_t>(qx.shape(0)) != nq || static_cast<int64_t>(qy.shape(0)) != nq)
                throw nb::value_error("qx, qy must hold the reduced path's chords");
            std::copy(p.qchords.begin(), p.qchords.begin() + nq, qx.data());
            std::copy(p.qchords.begin() + nq, p.qchords.end(), qy.data());
            if (nd > 0)
            {
                if (!dx || !dy || static_cast<int64_t>(dx->shape(0)) != nd || static_cast<int64_t>(dy->shape(0)) != nd)
                    throw nb::value_error("dx, dy must hold the resampling's chords");
                std::copy(p.dchords.begin(), p.dchords.begin() + nd, dx->data());
                std::copy(p.dchords.begin() + p.dcount, p.dchords.begin() + p.dcount + nd, dy->data());
            }
        }

        // the headings -> the heading changes still to wrap, written into z (at least nq + nd)
        // as complex 0 + 1j x (what 1j * x makes); returns how many
        int64_t turns(const ConstValues &hq, std::optional<ConstValues> hd, double tiny, OutComplex z)
        {
            if (static_cast<int64_t>(hq.shape(0)) != nq || (nd > 0) != hd.has_value() ||
                (hd && static_cast<int64_t>(hd->shape(0)) != nd))
                throw nb::value_error("headings must match the chords");
            if (static_cast<int64_t>(z.shape(0)) < nq + nd)
                throw nb::value_error("z must hold len(hq) + len(hd) values");
            oia::TurnValues &tv = buf->tv;
            {
                nb::gil_scoped_release release;
                oia::turn_values(hq.data(), nq, hd ? hd->data() : nullptr, nd > 0 ? buf->parts.hoff.data() : nullptr,
                                 nd > 0 ? buf->parts.dcount : 0, nd > 0 ? buf->parts.vpos.data() : nullptr, tiny, tv);
            }
            // (a change to wrap is q's or one between two different headings of hd: fewer than nq + nd)
            if (tv.x.size() > static_cast<size_t>(z.shape(0)))
                throw nb::value_error("z is too short");  // pragma: no cover - bounded above
            {
                nb::gil_scoped_release release;
                std::complex<double> *out = z.data();
                for (size_t i = 0; i < tv.x.size(); ++i)
                    out[i] = std::complex<double>(0.0 * tv.x[i] - 1.0 * 0.0, 0.0 * 0.0 + 1.0 * tv.x[i]);
            }
            nx = static_cast<int64_t>(tv.x.size());
            return nx;
        }

        // the wraps of turns()' values -> (length, turns, turning angle, smoothness, max curvature)
        nb::tuple finish(const ConstValues &w)
        {
            if (static_cast<int64_t>(w.shape(0)) != nx)
                throw nb::value_error("one wrap per value of turns()");
            oia::MetricValues v;
            {
                nb::gil_scoped_release release;
                v = oia::metric_values(buf->parts, buf->tv, w.data(), nx);
            }
            return nb::make_tuple(v.length, v.turns, v.turning_angle, v.smoothness, v.max_curvature);
        }
    };

    // -- taut (taut.h) ----------------------------------------------------------------------

    using PathArray = nb::ndarray<nb::numpy, double, nb::ndim<2>>;

    std::optional<PathArray> path_or_none(oia::TautStatus status, std::vector<double> &&xy)
    {
        if (status != oia::TautStatus::Ok)
            return std::nullopt;
        const size_t shape[2] = {xy.size() / 2, 2};
        return to_numpy<double>(std::move(xy), shape);
    }

    // (path (k, 2) or None, status, corridor cells, corridor runs)
    std::tuple<std::optional<PathArray>, int, int64_t, int64_t> taut_polyline(const GridArray &occ,
                                                                               const PointArray &pts)
    {
        require_columns(pts.shape(1), 2, "points");
        const GridView g = view(occ);
        std::vector<double> out;
        oia::TautStats st;
        oia::TautStatus status;
        {
            nb::gil_scoped_release release;
            status = oia::taut_polyline(g, pts.data(), static_cast<int64_t>(pts.shape(0)), out, st);
        }
        return {path_or_none(status, std::move(out)), static_cast<int>(status), st.corridor_cells,
                st.corridor_runs};
    }

    // numpy.empty and numpy.ndarray, looked up once when the module is imported (read-only
    // afterwards; kept for the process' life): new_path_array's allocator, array_points' type test.
    PyObject *numpy_empty = nullptr;
    PyTypeObject *numpy_ndarray = nullptr;

    // The first fields of numpy's array and dtype objects: numpy's public ABI (what PyArray_DATA,
    // PyArray_NDIM, PyArray_DIMS, PyArray_STRIDES, PyArray_DESCR and a dtype's type and byteorder
    // read in compiled extensions; the same in numpy 1.x and 2.x). Read only when array_fields_ok:
    // checked against the buffer protocol when the module is imported (check_array_fields). A
    // buffer export is ~0.25 us on a new array (numpy builds its format and shape information on
    // the first export): of a few-us taut stage, two of them (its points, its result) were ~10 %.
    struct NumpyArrayFields
    {
        PyObject_HEAD char *data;
        int nd;
        Py_ssize_t *dimensions;
        Py_ssize_t *strides;
        PyObject *base;
        PyObject *descr;
    };
    struct NumpyDescrFields
    {
        PyObject_HEAD PyTypeObject *typeobj;
        char kind, type, byteorder;
    };
    bool array_fields_ok = false;

    // The data of a (rows, 2) native float64 C-contiguous aligned numpy array (the exact type), or
    // nullptr (anything else, or the fields not checked).
    const double *array_points(PyObject *o, Py_ssize_t &rows)
    {
        if (!array_fields_ok || Py_TYPE(o) != numpy_ndarray)
            return nullptr;
        const auto *a = reinterpret_cast<const NumpyArrayFields *>(o);
        const auto *d = reinterpret_cast<const NumpyDescrFields *>(a->descr);
        if (a->nd != 2 || a->dimensions[1] != 2 || d->type != 'd' || d->kind != 'f' || d->byteorder != '=' ||
            a->strides[1] != 8 || (a->dimensions[0] > 1 && a->strides[0] != 16) ||
            reinterpret_cast<uintptr_t>(a->data) % alignof(double) != 0)
            return nullptr;
        rows = a->dimensions[0];
        return reinterpret_cast<const double *>(a->data);
    }

    // The fields against the buffer protocol on new float64 and float32 arrays (an ABI that differs:
    // the fields are not read).
    void check_array_fields()
    {
        auto agrees = [](const char *dtype, char type) {
            nb::object a = nb::module_::import_("numpy").attr("empty")(nb::make_tuple(3, 2), dtype);
            if (Py_TYPE(a.ptr()) != numpy_ndarray)
                return false;
            Py_buffer view;
            if (PyObject_GetBuffer(a.ptr(), &view, PyBUF_RECORDS_RO) != 0)
            {
                PyErr_Clear();
                return false;
            }
            const auto *f = reinterpret_cast<const NumpyArrayFields *>(a.ptr());
            const auto *d = reinterpret_cast<const NumpyDescrFields *>(f->descr);
            const bool ok = f->data == view.buf && f->nd == 2 && view.ndim == 2 && f->dimensions[0] == 3 &&
                            f->dimensions[1] == 2 && f->strides[0] == view.strides[0] &&
                            f->strides[1] == view.strides[1] && d->type == type && d->kind == 'f' &&
                            d->byteorder == '=' && static_cast<const void *>(d) == static_cast<const void *>(a.attr("dtype").ptr());
            PyBuffer_Release(&view);
            return ok;
        };
        array_fields_ok = agrees("float64", 'd') && agrees("float32", 'f');
    }

    // numpy's PyArray_New (entry 93 of its C-API table, the table every compiled numpy extension
    // imports: _ARRAY_API of numpy's _multiarray_umath; entry 2 is numpy.ndarray), found when the
    // module is imported and kept when a (3, 2) float64 array it makes is numpy.empty's (else
    // nullptr: new_path_array calls numpy.empty). ~0.1 us cheaper than the call of numpy.empty.
    using NewArray = PyObject *(*)(PyTypeObject *, int, const Py_ssize_t *, int, const Py_ssize_t *, void *, int, int,
                                   PyObject *);
    NewArray numpy_new = nullptr;
    constexpr int NPY_FLOAT64 = 12;  // numpy's NPY_DOUBLE

    void find_numpy_new()
    {
        if (!array_fields_ok)
            return;
        try
        {
            nb::object mod;
            try
            {
                mod = nb::module_::import_("numpy._core._multiarray_umath");
            }
            catch (nb::python_error &)
            {
                mod = nb::module_::import_("numpy.core._multiarray_umath");
            }
            nb::object cap = mod.attr("_ARRAY_API");
            if (!PyCapsule_CheckExact(cap.ptr()))
                return;
            void **api = static_cast<void **>(PyCapsule_GetPointer(cap.ptr(), nullptr));
            if (api == nullptr)
            {
                PyErr_Clear();
                return;
            }
            if (api[2] != static_cast<void *>(numpy_ndarray))
                return;
            const auto f = reinterpret_cast<NewArray>(api[93]);
            const Py_ssize_t dims[2] = {3, 2};
            nb::object a = nb::steal(f(numpy_ndarray, 2, dims, NPY_FLOAT64, nullptr, nullptr, 0, 0, nullptr));
            if (!a.is_valid())
            {
                PyErr_Clear();
                return;
            }
            Py_ssize_t rows = 0;
            nb::object e = nb::module_::import_("numpy").attr("empty")(nb::make_tuple(3, 2));
            if (array_points(a.ptr(), rows) != nullptr && rows == 3 && a.attr("dtype").equal(e.attr("dtype")) &&
                nb::cast<bool>(a.attr("flags").attr("c_contiguous")) && nb::cast<bool>(a.attr("flags").attr("writeable")) &&
                nb::cast<bool>(a.attr("flags").attr("owndata")) && a.attr("shape").equal(e.attr("shape")))
                numpy_new = f;
        }
        catch (nb::python_error &)
        {
        }
    }

    // The path (rows of x, y) as a new float64 (k, 2) numpy array, or None (status not Ok): made by
    // numpy's PyArray_New (numpy_new; else numpy.empty) and filled through its data pointer
    // (array_fields_ok; else the buffer protocol), cheaper than exporting an nb::ndarray
    // (numpy.asarray over a buffer-providing wrapper, a capsule, a heap vector). (The same values and layout as path_or_none's array.)
    nb::object new_path_array(oia::TautStatus status, const std::vector<double> &xy)
    {
        if (status != oia::TautStatus::Ok)
            return nb::none();
        nb::object a;
        if (numpy_new != nullptr)
        {
            const Py_ssize_t dims[2] = {static_cast<Py_ssize_t>(xy.size() / 2), 2};
            a = nb::steal(numpy_new(numpy_ndarray, 2, dims, NPY_FLOAT64, nullptr, nullptr, 0, 0, nullptr));
        }
        else
            a = nb::steal(PyObject_CallOneArg(numpy_empty, nb::make_tuple(xy.size() / 2, 2).ptr()));
        if (!a.is_valid())
            throw nb::python_error();
        Py_ssize_t rows = -1;
        if (double *data = const_cast<double *>(array_points(a.ptr(), rows)); data != nullptr &&
                                                                             rows == static_cast<Py_ssize_t>(xy.size() / 2))
        {
            if (!xy.empty())
                std::memcpy(data, xy.data(), xy.size() * sizeof(double));
            return a;
        }
        Py_buffer view;
        if (PyObject_GetBuffer(a.ptr(), &view, PyBUF_CONTIG) != 0)
            throw nb::python_error();
        if (!xy.empty())
            std::memcpy(view.buf, xy.data(), xy.size() * sizeof(double));
        PyBuffer_Release(&view);
        return a;
    }

    // The taut stage's per-grid data (a copy of the grid, free radii, islands, run graph).
    struct TautMap
    {
        oia::TautMap map;
        explicit TautMap(const GridArray &a)
          : map(a.data(), static_cast<int64_t>(a.shape(1)), static_cast<int64_t>(a.shape(0)))
        {
        }

        // (path (k, 2) world units or None, status, source, its length, then the astar, paper,
        // pruned, runs candidates' lengths (world units, -1: none), flips, paper-pruning checks)
        std::tuple<std::optional<PathArray>, int, int, double, double, double, double, double, int, int64_t>
        stage(const PointArray &pts, double origin_x, double origin_y, double resolution, int k, bool optimal,
              int max_flips, bool reference) const
        {
            oia::TautStageResult r;
            const oia::TautStatus status =
                run_stage(pts, origin_x, origin_y, resolution, k, optimal, max_flips, r, reference);
            return {path_or_none(status, std::move(r.path)), static_cast<int>(status), static_cast<int>(r.source),
                    r.length, r.astar, r.paper, r.pruned, r.runs, r.flips, r.checks};
        }

        // the pipeline's stage: (path (k, 2) world units or None, paper-pruning checks)
        // (path: new_path_array's; its type as stage's, see the binding's signature)
        // A (n, 2) native float64 C-contiguous numpy array is read in place (array_points: no
        // nb::ndarray import); anything else is converted as a PointArray argument is. The
        // result's buffers are the thread's (kept between calls: no allocation per stage).
        std::tuple<nb::object, int64_t> stage_path(nb::handle pts, double origin_x, double origin_y,
                                                   double resolution, int k, bool optimal, int max_flips) const
        {
            oia::TautStageResult &r = stage_result();
            Py_ssize_t rows = 0;
            if (const double *data = array_points(pts.ptr(), rows); data != nullptr && k >= 1)
            {
                oia::TautStatus status;
                {
                    nb::gil_scoped_release release;
                    status = oia::taut_stage(map, data, static_cast<int64_t>(rows), origin_x, origin_y, resolution, k,
                                             optimal, max_flips, r, false);
                }
                return {new_path_array(status, r.path), r.checks};
            }
            PointArray a;
            if (!nb::try_cast<PointArray>(pts, a))
                throw nb::type_error("points must be an (n, 2) float array");
            const oia::TautStatus status = run_stage(a, origin_x, origin_y, resolution, k, optimal, max_flips, r);
            return {new_path_array(status, r.path), r.checks};
        }

        [[gnu::noinline]] static oia::TautStageResult &stage_result()
        {
            thread_local oia::TautStageResult r;
            return r;
        }

        // the checked arguments, then the compiled stage without the GIL (stage and stage_path)
        oia::TautStatus run_stage(const PointArray &pts, double origin_x, double origin_y, double resolution, int k,
                                  bool optimal, int max_flips, oia::TautStageResult &r, bool reference = false) const
        {
            require_columns(pts.shape(1), 2, "points");
            if (k < 1)
                throw nb::value_error("k must be >= 1");
            nb::gil_scoped_release release;
            return oia::taut_stage(map, pts.data(), static_cast<int64_t>(pts.shape(0)), origin_x, origin_y, resolution,
                                   k, optimal, max_flips, r, reference);
        }

        // the homotopy word of a polyline (cell units) as int64 letters, or None (not a free polyline)
        std::optional<nb::ndarray<nb::numpy, int64_t, nb::ndim<1>>> word(const PointArray &pts) const
        {
            require_columns(pts.shape(1), 2, "points");
            std::vector<int64_t> w;
            bool ok;
            {
                nb::gil_scoped_release release;
                ok = oia::ray_word(map, pts.data(), static_cast<int64_t>(pts.shape(0)), w);
            }
            if (!ok)
                return std::nullopt;
            const size_t s[1] = {w.size()};
            return to_numpy<int64_t>(std::move(w), s);
        }

        // (k, 4) int32 boxes of the islands
        nb::ndarray<nb::numpy, int32_t, nb::ndim<2>> islands() const
        {
            std::vector<int32_t> b = map.boxes;
            const size_t s[2] = {b.size() / 4, 4};
            return to_numpy<int32_t>(std::move(b), s);
        }
    };

    // -- exact any-angle shortest path over a navigation mesh (polyanya.h) ----------------

    // A grid's navigation mesh (built once, read-only) and the interval search over it.
    struct MeshIndex
    {
        GridArray grid;  // the grid (immutable; kept for the check of the result's segments)
        oia::NavMesh mesh;

        MeshIndex(const GridArray &a, int landmarks, bool pass_through, bool chords)
          : grid(a), mesh(build(checked(a), landmarks, pass_through, chords))
        {
        }

        static oia::NavMesh build(const GridArray &a, int landmarks, bool pass_through, bool chords)
        {
            if (landmarks < 0 || landmarks > oia::NavMesh::MAX_LANDMARKS)
                throw nb::value_error(("landmarks must be in [0, " + std::to_string(oia::NavMesh::MAX_LANDMARKS) +
                                       "], got " + std::to_string(landmarks))
                                          .c_str());
            nb::gil_scoped_release release;  // the grid array is immutable and outlives the call
            return oia::NavMesh(a.data(), static_cast<int64_t>(a.shape(1)), static_cast<int64_t>(a.shape(0)),
                                landmarks, pass_through, chords);
        }

        // the mesh indexes lattice points with int32
        static const GridArray &checked(const GridArray &a)
        {
            const int64_t rows = static_cast<int64_t>(a.shape(0)), cols = static_cast<int64_t>(a.shape(1));
            if (!oia::fits_search_index(rows + 1, cols + 1))
                throw nb::value_error(("grid of " + std::to_string(rows) + " x " + std::to_string(cols) +
                                       " cells is too large for the navigation mesh")
                                          .c_str());
            return a;
        }

        // (path (n, 2) cell units or None, length, expanded, generated, turns, every segment free by
        // the grid's exact check (line_of_sight.h; True when no path))
        std::tuple<std::optional<nb::ndarray<nb::numpy, double, nb::ndim<2>>>, double, int64_t, int64_t, int64_t, bool>
        shortest_path(double sx, double sy, double tx, double ty) const
        {
            oia::MeshPath r;
            bool free = true;
            {
                nb::gil_scoped_release release;
                r = oia::mesh_shortest_path(mesh, sx, sy, tx, ty);
                const GridView g = view(grid);
                for (size_t i = 0; r.found && i + 3 < r.path.size(); i += 2)
                    free = free && oia::segment_free(g, r.path[i], r.path[i + 1], r.path[i + 2], r.path[i + 3]);
            }
            if (!r.found)
                return {std::nullopt, std::numeric_limits<double>::infinity(), r.expanded, r.generated, r.turns, true};
            const size_t shape[2] = {r.path.size() / 2, 2};
            return {to_numpy<double>(std::move(r.path), shape), r.length, r.expanded, r.generated, r.turns, free};
        }

        // (k, 4) int32 [x0, y0, x1, y1] per polygon (cell units)
        nb::ndarray<nb::numpy, int32_t, nb::ndim<2>> rectangles() const
        {
            std::vector<int32_t> out;
            out.reserve(static_cast<size_t>(4 * mesh.polygons()));
            for (int64_t p = 0; p < mesh.polygons(); ++p)
                out.insert(out.end(), {mesh.px0[p], mesh.py0[p], mesh.px1[p], mesh.py1[p]});
            const size_t shape[2] = {static_cast<size_t>(mesh.polygons()), 4};
            return to_numpy<int32_t>(std::move(out), shape);
        }
    };
}  // namespace

NB_MODULE(_core, m)
{
    numpy_empty = nb::object(nb::module_::import_("numpy").attr("empty")).release().ptr();  // (new_path_array)
    numpy_ndarray = reinterpret_cast<PyTypeObject *>(nb::object(nb::module_::import_("numpy").attr("ndarray")).release().ptr());
    check_array_fields();
    find_numpy_new();
    m.attr("taut_array_fields") = array_fields_ok;  // (TautMap.stage_path reads numpy arrays in place)
    m.attr("taut_array_new") = numpy_new != nullptr;  // (and makes its path with numpy's PyArray_New)
    m.doc() = "Compiled core of ompl_improved_astar (grid A* and JPS, exact line of sight, pruning, "
              "inflation, clearance). Points are in cell units (x = col, y = row); values are "
              "validated by the Python layer.";

    nb::enum_<oia::SearchState>(m, "SearchState", nb::is_arithmetic(), "State of an AStarSearch query.")
        .value("IDLE", oia::SearchState::Idle, "no query begun")
        .value("RUNNING", oia::SearchState::Running, "begun, not finished")
        .value("FOUND", oia::SearchState::Found, "the goal was reached")
        .value("NO_PATH", oia::SearchState::NoPath, "no path exists");
    nb::enum_<oia::Algorithm>(m, "Algorithm", nb::is_arithmetic(), "Search algorithm of AStarSearch.begin().")
        .value("ASTAR", oia::Algorithm::AStar, "plain A*")
        .value("JPS", oia::Algorithm::JPS, "jump point search (8-connected, no corner cutting)");
    nb::enum_<oia::SmoothStatus>(m, "SmoothStatus", nb::is_arithmetic(), "Outcome of LineOfSight.smooth().")
        .value("OK", oia::SmoothStatus::Ok, "a collision-free sampled B-spline")
        .value("POLYGON_COLLIDES", oia::SmoothStatus::PolygonCollides, "the control polygon collides")
        .value("MAX_REPAIRS", oia::SmoothStatus::MaxRepairs, "still colliding after max_repairs rounds")
        .value("CANNOT_REFINE", oia::SmoothStatus::CannotRefine, "no control edge to split nor corner to sharpen")
        .value("TOO_MANY_SAMPLES", oia::SmoothStatus::TooManySamples, "the spacing is too small for the curve")
        .value("STOPPED", oia::SmoothStatus::Stopped, "the time limit passed before the curve was free");
    nb::enum_<oia::Heuristic>(m, "Heuristic", nb::is_arithmetic(), "A* heuristic (index into HEURISTICS).")
        .value("EUCLIDEAN", oia::Heuristic::Euclidean)
        .value("OCTILE", oia::Heuristic::Octile)
        .value("MANHATTAN", oia::Heuristic::Manhattan);

    nb::class_<AStarSearch>(m, "AStarSearch", "Reusable A*/JPS workspace over one occupancy grid (copied).")
        .def("__init__", &search_init, "occupied"_a,
             "Raises ValueError when the grid has more cells than the search can index.")
        .def("search", &search_astar, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a,
             "connectivity"_a = 8, "heuristic"_a = oia::Heuristic::Euclidean, "corner_cutting"_a = false,
             "heuristic_weight"_a = 1.0, "Returns (cells (n, 2) int32 [col, row] or None, expansions, cost).")
        .def("search_jps", &search_jps, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a,
             "heuristic"_a = oia::Heuristic::Octile,
             "Jump point search (8-connected, no corner cutting); same optimal cost.")
        .def("_search_jps_reference", &search_jps_reference, "start_col"_a, "start_row"_a, "goal_col"_a,
             "goal_row"_a, "heuristic"_a = oia::Heuristic::Octile,
             "search_jps() with the cell-by-cell reference scanner (for tests: the same answers, slower).")
        .def("prepare_jps", &search_prepare_jps,
             "Build the jump scanner's bit rows now (the first JPS query does otherwise; 2 bits per cell).")
        .def("begin", &search_begin, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a, "connectivity"_a,
             "heuristic"_a, "corner_cutting"_a, "heuristic_weight"_a, "algorithm"_a,
             "Begin a query, then step() and result(). Raises IndexError for a cell outside the grid.")
        .def("step", &search_step, "budget"_a,
             "Expand up to `budget` nodes (<= 0: until done); returns the SearchState.")
        .def("result", &search_result, "(cells or None, expansions, cost) of the last query.")
        .def_prop_ro("expansions", &AStarSearch::expansions)
        .def_prop_ro("state", &AStarSearch::state)
        .def_prop_ro("rows", &AStarSearch::rows)
        .def_prop_ro("cols", &AStarSearch::cols);

    nb::class_<LineOfSight>(m, "LineOfSight",
                            "Exact line of sight over a grid copy with its free radii (long segments in open "
                            "space are walked in jumps; the answers are those of segment_free).")
        .def(nb::init<const GridArray &>(), "occupied"_a)
        .def("segment_free", &LineOfSight::segment_free, "x0"_a, "y0"_a, "x1"_a, "y1"_a)
        .def("prune_two_way", &LineOfSight::prune_two_way, "points"_a, "origin_x"_a, "origin_y"_a, "resolution"_a,
             "k"_a, "optimal"_a, "time_limit"_a = std::numeric_limits<double>::infinity(), "check_input"_a = false,
             "prune_two_way() on this grid: (points or None, checks, complete, stopped). time_limit: seconds "
             "from the call; when it passes, stopped is True and points the valid progress so far. "
             "check_input: first test every input segment; when one collides, return (None, 0, False, False).")
        .def("smooth", &LineOfSight::smooth, "points"_a, "origin_x"_a, "origin_y"_a, "resolution"_a, "spacing"_a,
             "min_edge"_a, "max_repairs"_a, "max_samples"_a, "time_limit"_a = std::numeric_limits<double>::infinity(),
             "smoothing.smooth's B-spline loop on this grid: (status, points, control, repairs, sharp corners, "
             "inserted control points, colliding input segments, chords checked).")
        .def_prop_ro("rows", [](const LineOfSight &s) { return s.grid.rows; })
        .def_prop_ro("cols", [](const LineOfSight &s) { return s.grid.cols; });

    m.def("segment_free", &segment_free, "occupied"_a, "x0"_a, "y0"_a, "x1"_a, "y1"_a,
          "Exact test: the closed segment avoids obstacle interiors and diagonal pinch corners.");
    m.def("point_free", &point_free, "occupied"_a, "x"_a, "y"_a);
    m.def("segments_free", &segments_free, "occupied"_a, "segments"_a,
          "Vectorised segment_free over (m, 4) [x0, y0, x1, y1].");
    m.def("prune", &prune, "occupied"_a, "points"_a,
          "The paper's one-way pruning; returns (kept indices, segment checks, complete). complete is "
          "False when the point kept last has no collision-free successor.");
    m.def("_prune_block_rules", &prune_block_rules, "points"_a, "lo"_a, "ilo"_a, "ihi"_a, "sx"_a, "sy"_a, "hi_s"_a,
          "margin"_a, "ihi_s"_a, "eoff_s"_a,
          "(coarse, interval): whether the pruning's blocks reject every point of this one block for the anchor "
          "(sx, sy) by the bound rule lo - hi_s - 1.5 M > margin and by the interval rule (for tests).");
    m.def("prune_two_way", &prune_two_way, "occupied"_a, "points"_a, "origin_x"_a, "origin_y"_a, "resolution"_a,
          "k"_a, "optimal"_a,
          "The paper's two-way round (bisect, prune forward, bisect, prune backward) on a world path, "
          "bit-identical to the NumPy layer; optimal=True (an optimal grid search path) enables the exact "
          "early rejection. Returns (points or None, segments walked, complete).");
    m.def("bspline_sample", &bspline_sample, "control"_a, "spacing"_a, "extra_u"_a, "max_samples"_a,
          "Cubic uniform B-spline of the control sequence sampled at even arc length (plus the parameters "
          "extra_u); returns (points, u), or None when the curve needs more than max_samples samples.");
    m.def("_bspline_hull", &bspline_hull, "control"_a, "j"_a, "a"_a, "b"_a,
          "(4, 2) Bezier points of piece j between parameters a < b: the piece there lies in their convex "
          "hull (what the smoothing's free-box tests rely on; for tests).");
    m.def("inflate", &inflate, "occupied"_a, "offsets"_a,
          "Stamp the (m, 2) [dcol, drow] structuring element at every boundary obstacle cell.");
    m.def("polyline_clearance", &polyline_clearance, "occupied"_a, "points"_a, "max_dist"_a, "border"_a,
          "Exact per-segment distance to the nearest obstacle square, capped at max_dist.");
    m.def("polyline_min_clearance", &polyline_min_clearance, "occupied"_a, "points"_a, "max_dist"_a, "border"_a,
          "Exact smallest distance of the polyline to the nearest obstacle square, capped at max_dist.");
    // -- path metrics (metrics.h) --
    m.def("dedup_indices", &dedup_indices, "points"_a,
          "metrics._dedup: indices of the points kept when every point within 1e-9 * max(1, extent) of the "
          "last kept one is dropped (the last point is kept).");
    m.def("reduce_indices", &reduce_indices, "points"_a, "tol_rad"_a,
          "metrics._reduce: dedup_indices, then greedily only the interior vertices whose heading change "
          "from the last kept vertex exceeds tol_rad (atan2, remainder(., 2 pi)).");
    m.def("densify", &densify, "points"_a, "spacing"_a, "max_points"_a,
          "metrics._densify: every segment split into max(1, ceil(length / spacing - 1e-6)) equal parts "
          "(bit-identical to the NumPy expression); None when none is split. ValueError beyond max_points.");
    m.def("path_min_clearance", &path_min_clearance, "occupied"_a, "points"_a, "max_dist"_a, "border"_a,
          "polyline_min_clearance's value, found coarse to fine (a first pass over ~64 spread segments bounds "
          "the search of every segment): fast on long curves through open space.");
    m.def("path_min_clearance_los", &path_min_clearance_los, "line_of_sight"_a, "points"_a, "max_dist"_a, "border"_a,
          "path_min_clearance's value on the line of sight's grid, segments whose box grown by the bound holds no "
          "blocked cell (its summed-area table) not searched.");
    m.def("polyline_free_los", &polyline_free_los, "line_of_sight"_a, "points"_a,
          "segment_free of every chord (cell units): chords whose grown box holds no blocked cell need no test.");
    m.def("curve_turns", &curve_turns, "points"_a, "noise_coef"_a, "kmin"_a,
          "metrics._curve_turns: the turns (maximal runs of samples turning the same way) of a sampled curve "
          "(libm atan2 / hypot, a +-2 pi wrap), or -1 when a heading change is too near a threshold or pi to "
          "decide it as NumPy's definition would.");
    m.def("numpy_sum", [](const ConstValues &a) { return oia::numpy_sum(a.data(), static_cast<int64_t>(a.shape(0))); },
          "a"_a, "np.sum of a contiguous float64 array, by NumPy's pairwise summation (the same float).");
    nb::class_<MetricPass>(m, "MetricPass",
                           "metrics.path_metrics around NumPy's arctan2 and complex exponential: metric_parts at "
                           "construction, then sizes(), chords(qx, qy, dx, dy) -> headings -> turns(hq, hd, tiny, z) "
                           "-> wraps -> finish(w). One per call (not shared between threads).")
        .def(nb::init<const PointArray &, double, double, int64_t>(), "points"_a, "tol_rad"_a, "spacing"_a,
             "max_points"_a)
        .def("sizes", &MetricPass::sizes,
             "(chords of the reduced path; headings asked of its resampling (equal parts of a chord share one) or 0).")
        .def("chords", &MetricPass::chords, "qx"_a, "qy"_a, "dx"_a.none(), "dy"_a.none(),
             "Write the chords' components (the resampling's when it differs).")
        .def("turns", &MetricPass::turns, "hq"_a, "hd"_a.none(), "tiny"_a, "z"_a,
             "Write the heading changes still to wrap into z as complex 0 + 1j x (below tiny: their own wrap); "
             "returns their number.")
        .def("finish", &MetricPass::finish, "w"_a,
             "(length, turns, turning angle, smoothness, max curvature) given the wraps of turns()' values.");
    m.def("taut_polyline", &taut_polyline, "occupied"_a, "points"_a,
          "The free polyline pulled taut (shortest homotopic path): (path or None, status, cells, runs).");
    nb::class_<TautMap>(m, "TautMap", "Per-grid data of the taut stage (read-only once built; share it).")
        .def(nb::init<const GridArray &>(), "occupied"_a)
        .def("stage", &TautMap::stage, "points"_a, "origin_x"_a, "origin_y"_a, "resolution"_a, "k"_a, "optimal"_a,
             "max_flips"_a, "reference"_a = false,
             "The whole taut stage on a world path: (path or None, status, source, length, astar, paper, "
             "pruned, runs lengths, flips, checks). reference: the plain ways (no run look-ups in the map, "
             "sorted hulls, every run candidate pulled, a binary heap as the run searches' queue): the same "
             "result, slower (for tests).")
        .def("stage_path", &TautMap::stage_path, "points"_a, "origin_x"_a, "origin_y"_a, "resolution"_a, "k"_a,
             "optimal"_a, "max_flips"_a,
             nb::sig("def stage_path(self, points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "
                     "dict(shape=(None, None), order='C', device='cpu', writable=False)], origin_x: float, "
                     "origin_y: float, resolution: float, k: int, optimal: bool, max_flips: int) -> "
                     "tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], dict(shape=(None, None))] | None, int]"),
             "The stage's path and checks only: (path or None, checks).")
        .def("word", &TautMap::word, "points"_a,
             "Homotopy word of a polyline (cell units): signed crossings of the islands' cut pieces, "
             "reduced (equal words and end points: homotopic), or None when a crossing is not free.")
        .def("islands", &TautMap::islands, "Boxes [c0, r0, c1, r1] of the obstacle islands.");

    // -- exact any-angle shortest path (polyanya.h) --
    nb::class_<MeshIndex>(m, "NavMesh",
                          "Navigation mesh of a grid's free space (rectangles sharing exact edges; read-only, "
                          "thread-safe) with the exact any-angle shortest-path search over it.")
        .def(nb::init<const GridArray &, int, bool, bool>(), "occupied"_a, "landmarks"_a = oia::NavMesh::DEFAULT_LANDMARKS,
             "pass_through"_a = true, "chords"_a = true,
             "landmarks: exact distance fields from that many far-apart points (0 to 8; each costs one "
             "one-to-all search at construction), giving the search a goal-distance lower bound stronger "
             "than the straight line where paths detour. pass_through: False turns off the strip step's "
             "pass-through (a cone crossing a strip strictly inside its far side's one portal; the same "
             "search nodes either way, for tests). chords: False turns off the staircase-corner rule (no turn "
             "at a corner inside a regular staircase unless an end of the query lies beside it; the same "
             "lengths either way, for tests).")
        .def("shortest_path", &MeshIndex::shortest_path, "sx"_a, "sy"_a, "tx"_a, "ty"_a,
             "Exact Euclidean shortest path between two free points (cell units): (path (n, 2) or None, "
             "length, expanded nodes, generated nodes, turns, every segment free by the grid's exact "
             "segment check).")
        .def("rectangles", &MeshIndex::rectangles, "The polygons as (k, 4) int32 [x0, y0, x1, y1].")
        .def_prop_ro("polygons", [](const MeshIndex &s) { return s.mesh.polygons(); })
        .def_prop_ro("vertices", [](const MeshIndex &s) { return s.mesh.vertices(); })
        .def_prop_ro("corners", [](const MeshIndex &s) { return s.mesh.corners(); })
        .def_prop_ro("chord_corners", [](const MeshIndex &s) { return s.mesh.chord_corners(); })
        .def_prop_ro("landmarks", [](const MeshIndex &s) { return s.mesh.nland; });
    m.attr("HEURISTICS") = nb::make_tuple("euclidean", "octile", "manhattan");
    m.attr("MAX_SEARCH_CELLS") = oia::MAX_SEARCH_CELLS;
}
