// _core.cpp
// ---------
// The compiled hot path of ompl_improved_astar: grid A*, exact line of sight,
// the paper's one-way pruning, obstacle inflation and exact clearance.
//
// Contract (the Python layer in search.py / grid.py owns validation):
//   occ      : (rows, cols) uint8, C-contiguous, nonzero = obstacle, indexed [row, col].
//   points   : in *cell units*: x = col, y = row; cell (c, r) is the closed square
//              [c, c+1] x [r, r+1]. Cells outside the grid count as obstacles.
//   The blocked set X is the interior of the union of the obstacle squares plus every
//   lattice point shared by two diagonally touching obstacle cells. A point or segment
//   is free iff it does not meet X, so touching an obstacle edge from outside is free.
//   Coordinates within SNAP_EPS of an integer are treated as that integer.

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace {

constexpr double SNAP_EPS = 1e-9;
constexpr double SQRT2 = 1.41421356237309504880;

using GridArray = nb::ndarray<const uint8_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using PointArray = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using OffsetArray = nb::ndarray<const int32_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

// A read-only view of an occupancy grid; out-of-range cells are obstacles.
struct GridView
{
    const uint8_t *occ;
    int64_t cols, rows;

    explicit GridView(const GridArray &a)
      : occ(a.data()), cols(static_cast<int64_t>(a.shape(1))), rows(static_cast<int64_t>(a.shape(0)))
    {
    }
    GridView(const uint8_t *o, int64_t c, int64_t r) : occ(o), cols(c), rows(r) {}

    inline bool blocked(int64_t c, int64_t r) const
    {
        if (c < 0 || r < 0 || c >= cols || r >= rows)
            return true;
        return occ[r * cols + c] != 0;
    }
};

inline double snap(double v)
{
    double r = std::nearbyint(v);
    return std::fabs(v - r) <= SNAP_EPS ? r : v;
}

// True iff the point (x, y) (cell units) lies in the blocked set X.
inline bool point_blocked(const GridView &g, double x, double y)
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

// Exact test: does the closed segment (x0, y0)-(x1, y1) avoid the blocked set X?
// Walks every grid-line crossing of the segment (|dx| + |dy| events) and checks each
// crossing point and the midpoint of each piece between crossings.
bool segment_free(const GridView &g, double x0, double y0, double x1, double y1)
{
    if (point_blocked(g, x0, y0) || point_blocked(g, x1, y1))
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
        if (point_blocked(g, x0 + tm * dx, y0 + tm * dy))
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
        if (point_blocked(g, px, py))
            return false;
        const bool adv_x = (tx <= ty), adv_y = (ty <= tx);
        if (adv_x) { kx += sx; tx = (static_cast<double>(kx) - x0) / dx; }
        if (adv_y) { ky += sy; ty = (static_cast<double>(ky) - y0) / dy; }
        tprev = t;
    }
    const double tm = 0.5 * (tprev + 1.0);
    return !point_blocked(g, x0 + tm * dx, y0 + tm * dy);
}

// ---------------------------------------------------------------------------------------
// A*

enum Heuristic : int { EUCLIDEAN = 0, OCTILE = 1, MANHATTAN = 2 };

struct HeapItem
{
    double f, g;
    int32_t idx;
};

// priority_queue pops the "largest": invert so the smallest f pops first, ties broken
// towards the larger g (deeper node), then the smaller cell index (deterministic).
struct HeapOrder
{
    bool operator()(const HeapItem &a, const HeapItem &b) const
    {
        if (a.f != b.f)
            return a.f > b.f;
        if (a.g != b.g)
            return a.g < b.g;
        return a.idx > b.idx;
    }
};

// Neighbour order: E, W, N, S, NE, NW, SE, SW (dx, dy in cells).
constexpr int DX[8] = {1, -1, 0, 0, 1, -1, 1, -1};
constexpr int DY[8] = {0, 0, 1, -1, 1, 1, -1, -1};

// A reusable search workspace over one grid (copied). A query is begun, stepped for
// a budget of expansions (so callers can poll a termination condition between
// steps, as OMPL planners must), and its result read; search()/search_jps() do all
// three in one call.
class AStarSearch
{
  public:
    enum State : int { IDLE = 0, RUNNING = 1, FOUND = 2, NO_PATH = 3 };

    explicit AStarSearch(const GridArray &occ)
      : cols_(static_cast<int64_t>(occ.shape(1))), rows_(static_cast<int64_t>(occ.shape(0)))
    {
        const size_t n = static_cast<size_t>(cols_ * rows_);
        occ_.assign(occ.data(), occ.data() + n);
        g_.resize(n);
        parent_.resize(n);
        seen_.assign(n, 0);
        closed_.assign(n, 0);
    }

    // Begin a query. algorithm: 0 = A*, 1 = jump point search (8-connected, no corner cutting).
    void begin(int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity, int heuristic,
               bool corner_cutting, double heuristic_weight, int algorithm)
    {
        next_generation();
        q_ = Query{sc, sr, gc, gr, sr * cols_ + sc, gr * cols_ + gc, connectivity == 4 ? 4 : 8, heuristic,
                   corner_cutting, heuristic_weight, algorithm == 1};
        if (q_.jps && jparent_.empty())
            jparent_.resize(g_.size());
        open_.clear();
        expansions_ = 0;
        g_[q_.start] = 0.0;
        parent_[q_.start] = -1;
        if (q_.jps)
            jparent_[q_.start] = -1;
        seen_[q_.start] = gen_;
        push({q_.w * h(q_.heuristic, sc, sr, gc, gr), 0.0, static_cast<int32_t>(q_.start)});
        state_ = RUNNING;
    }

    // Expand up to `budget` nodes (budget <= 0: until done). Returns the state.
    int step(int64_t budget)
    {
        if (state_ != RUNNING)
            return state_;
        nb::gil_scoped_release release;
        const int64_t stop_at = budget > 0 ? expansions_ + budget : std::numeric_limits<int64_t>::max();
        while (state_ == RUNNING && expansions_ < stop_at)
        {
            if (open_.empty())
            {
                state_ = NO_PATH;
                break;
            }
            const HeapItem top = pop();
            const int64_t u = top.idx;
            if (closed_[u] == gen_ || top.g > g_[u])
                continue;  // stale heap entry
            closed_[u] = gen_;
            ++expansions_;
            if (u == q_.goal)
            {
                state_ = FOUND;
                break;
            }
            if (q_.jps)
                expand_jps(u);
            else
                expand(u);
        }
        return state_;
    }

    // (cells (n, 2) int32 [col, row] or None, expansions, cost)
    nb::tuple result()
    {
        if (state_ != FOUND)
            return nb::make_tuple(nb::none(), expansions_, std::numeric_limits<double>::infinity());
        std::vector<int32_t> cells;
        const double cost = q_.jps ? trace_jps(cells) : trace(cells);
        const size_t n = cells.size() / 2;
        int32_t *buf = new int32_t[cells.size()];
        std::copy(cells.begin(), cells.end(), buf);
        nb::capsule owner(buf, [](void *p) noexcept { delete[] static_cast<int32_t *>(p); });
        nb::ndarray<nb::numpy, int32_t, nb::ndim<2>> arr(buf, {n, 2}, owner);
        return nb::make_tuple(arr, expansions_, cost);
    }

    nb::tuple search(int64_t sc, int64_t sr, int64_t gc, int64_t gr, int connectivity, int heuristic,
                     bool corner_cutting, double heuristic_weight)
    {
        begin(sc, sr, gc, gr, connectivity, heuristic, corner_cutting, heuristic_weight, 0);
        step(0);
        return result();
    }

    nb::tuple search_jps(int64_t sc, int64_t sr, int64_t gc, int64_t gr, int heuristic)
    {
        begin(sc, sr, gc, gr, 8, heuristic, false, 1.0, 1);
        step(0);
        return result();
    }

    int64_t rows() const { return rows_; }
    int64_t cols() const { return cols_; }
    int64_t expansions() const { return expansions_; }
    int state() const { return state_; }

  private:
    struct Query
    {
        int64_t sc, sr, gc, gr, start, goal;
        int ndir, heuristic;
        bool corner_cutting;
        double w;
        bool jps;
    };

    int64_t cols_, rows_;
    std::vector<uint8_t> occ_;
    std::vector<double> g_;
    std::vector<int8_t> parent_;    // A*: direction index (0..7) that reached the cell
    std::vector<int32_t> jparent_;  // JPS: index of the parent jump point
    std::vector<uint32_t> seen_;    // == gen_: g_/parent_ are valid for this query
    std::vector<uint32_t> closed_;  // == gen_: expanded in this query
    std::vector<HeapItem> open_;    // binary heap ordered by HeapOrder
    uint32_t gen_ = 0;
    Query q_{};
    int state_ = IDLE;
    int64_t expansions_ = 0;

    inline void push(const HeapItem &item)
    {
        open_.push_back(item);
        std::push_heap(open_.begin(), open_.end(), HeapOrder());
    }

    inline HeapItem pop()
    {
        std::pop_heap(open_.begin(), open_.end(), HeapOrder());
        const HeapItem top = open_.back();
        open_.pop_back();
        return top;
    }

    void next_generation()
    {
        if (++gen_ == 0)  // wrapped: reset stamps
        {
            std::fill(seen_.begin(), seen_.end(), 0);
            std::fill(closed_.begin(), closed_.end(), 0);
            gen_ = 1;
        }
    }

    inline bool free_cell(int64_t c, int64_t r) const
    {
        return c >= 0 && r >= 0 && c < cols_ && r < rows_ && occ_[r * cols_ + c] == 0;
    }

    static inline double h(int heuristic, int64_t c, int64_t r, int64_t gc, int64_t gr)
    {
        const double ax = std::fabs(static_cast<double>(c - gc));
        const double ay = std::fabs(static_cast<double>(r - gr));
        switch (heuristic)
        {
            case OCTILE:
                return std::max(ax, ay) + (SQRT2 - 1.0) * std::min(ax, ay);
            case MANHATTAN:
                return ax + ay;
            default:
                return std::sqrt(ax * ax + ay * ay);
        }
    }

    // -- plain A* -------------------------------------------------------------------------

    void expand(int64_t u)
    {
        const int64_t uc = u % cols_, ur = u / cols_;
        const double gu = g_[u];
        for (int d = 0; d < q_.ndir; ++d)
        {
            const int64_t vc = uc + DX[d], vr = ur + DY[d];
            if (!free_cell(vc, vr))
                continue;
            double step_cost = 1.0;
            if (d >= 4)
            {
                const bool side_a = free_cell(uc + DX[d], ur), side_b = free_cell(uc, ur + DY[d]);
                if (q_.corner_cutting ? !(side_a || side_b) : !(side_a && side_b))
                    continue;
                step_cost = SQRT2;
            }
            const int64_t v = vr * cols_ + vc;
            if (closed_[v] == gen_)
                continue;
            const double gv = gu + step_cost;
            if (seen_[v] == gen_ && gv >= g_[v])
                continue;
            seen_[v] = gen_;
            g_[v] = gv;
            parent_[v] = static_cast<int8_t>(d);
            push({gv + q_.w * h(q_.heuristic, vc, vr, q_.gc, q_.gr), gv, static_cast<int32_t>(v)});
        }
    }

    // walk back from the goal, counting straight and diagonal moves for an exact cost
    double trace(std::vector<int32_t> &cells) const
    {
        int64_t straight = 0, diagonal = 0;
        int64_t c = q_.gc, r = q_.gr;
        std::vector<int32_t> rev{static_cast<int32_t>(c), static_cast<int32_t>(r)};
        while (!(c == q_.sc && r == q_.sr))
        {
            const int d = parent_[r * cols_ + c];
            (d >= 4 ? diagonal : straight) += 1;
            c -= DX[d];
            r -= DY[d];
            rev.push_back(static_cast<int32_t>(c));
            rev.push_back(static_cast<int32_t>(r));
        }
        const size_t n = rev.size() / 2;
        cells.resize(rev.size());
        for (size_t i = 0; i < n; ++i)
        {
            cells[2 * i] = rev[2 * (n - 1 - i)];
            cells[2 * i + 1] = rev[2 * (n - 1 - i) + 1];
        }
        return static_cast<double>(straight) + SQRT2 * static_cast<double>(diagonal);
    }

    // -- jump point search (Harabor & Grastien 2011, no-corner-cutting rules) -------------

    // Straight scan from (c, r) in (dc, dr) (one of them 0): the first jump point, or -1.
    int64_t jump_straight(int64_t c, int64_t r, int dc, int dr) const
    {
        while (true)
        {
            c += dc;
            r += dr;
            if (!free_cell(c, r))
                return -1;
            const int64_t idx = r * cols_ + c;
            if (idx == q_.goal)
                return idx;
            if (dc != 0)
            {
                if ((free_cell(c, r - 1) && !free_cell(c - dc, r - 1)) ||
                    (free_cell(c, r + 1) && !free_cell(c - dc, r + 1)))
                    return idx;
            }
            else
            {
                if ((free_cell(c - 1, r) && !free_cell(c - 1, r - dr)) ||
                    (free_cell(c + 1, r) && !free_cell(c + 1, r - dr)))
                    return idx;
            }
        }
    }

    // Diagonal scan: steps need both side cells free; a cell is a jump point when a
    // straight scan along either component finds one.
    int64_t jump_diagonal(int64_t c, int64_t r, int dc, int dr) const
    {
        while (true)
        {
            if (!(free_cell(c + dc, r) && free_cell(c, r + dr)))
                return -1;
            c += dc;
            r += dr;
            if (!free_cell(c, r))
                return -1;
            const int64_t idx = r * cols_ + c;
            if (idx == q_.goal)
                return idx;
            if (jump_straight(c, r, dc, 0) >= 0 || jump_straight(c, r, 0, dr) >= 0)
                return idx;
        }
    }

    void expand_jps(int64_t u)
    {
        int dirs[8][2];
        int nd = 0;
        auto add = [&](int dc, int dr) {
            dirs[nd][0] = dc;
            dirs[nd][1] = dr;
            ++nd;
        };
        const int64_t uc = u % cols_, ur = u / cols_;
        const int32_t par = jparent_[u];
        if (par < 0)
        {
            for (int d = 0; d < 8; ++d)
                add(DX[d], DY[d]);
        }
        else
        {
            const int64_t pc = par % cols_, pr = par / cols_;
            const int dc = (uc > pc) - (uc < pc), dr = (ur > pr) - (ur < pr);
            if (dc != 0 && dr != 0)
            {
                add(dc, 0);
                add(0, dr);
                add(dc, dr);
            }
            else if (dc != 0)
            {
                add(dc, 0);
                for (int s = -1; s <= 1; s += 2)
                    if (free_cell(uc, ur + s) && !free_cell(uc - dc, ur + s))
                    {
                        add(0, s);
                        add(dc, s);
                    }
            }
            else
            {
                add(0, dr);
                for (int s = -1; s <= 1; s += 2)
                    if (free_cell(uc + s, ur) && !free_cell(uc + s, ur - dr))
                    {
                        add(s, 0);
                        add(s, dr);
                    }
            }
        }
        const double gu = g_[u];
        for (int k = 0; k < nd; ++k)
        {
            const int dc = dirs[k][0], dr = dirs[k][1];
            const bool diag = dc != 0 && dr != 0;
            const int64_t v = diag ? jump_diagonal(uc, ur, dc, dr) : jump_straight(uc, ur, dc, dr);
            if (v < 0 || closed_[v] == gen_)
                continue;
            const int64_t vc = v % cols_, vr = v / cols_;
            const double steps = static_cast<double>(std::max(std::llabs(vc - uc), std::llabs(vr - ur)));
            const double gv = gu + (diag ? SQRT2 * steps : steps);
            if (seen_[v] == gen_ && gv >= g_[v])
                continue;
            seen_[v] = gen_;
            g_[v] = gv;
            jparent_[v] = static_cast<int32_t>(u);
            push({gv + h(q_.heuristic, vc, vr, q_.gc, q_.gr), gv, static_cast<int32_t>(v)});
        }
    }

    // expand the jump-point chain into cells, counting moves for an exact cost
    double trace_jps(std::vector<int32_t> &cells) const
    {
        std::vector<int64_t> chain;
        for (int64_t v = q_.goal; v >= 0; v = jparent_[v])
            chain.push_back(v);
        std::reverse(chain.begin(), chain.end());
        int64_t straight = 0, diagonal = 0;
        cells.assign({static_cast<int32_t>(q_.sc), static_cast<int32_t>(q_.sr)});
        for (size_t i = 1; i < chain.size(); ++i)
        {
            int64_t c = chain[i - 1] % cols_, r = chain[i - 1] / cols_;
            const int64_t tc = chain[i] % cols_, tr = chain[i] / cols_;
            const int dc = (tc > c) - (tc < c), dr = (tr > r) - (tr < r);
            while (c != tc || r != tr)
            {
                c += dc;
                r += dr;
                (dc != 0 && dr != 0 ? diagonal : straight) += 1;
                cells.push_back(static_cast<int32_t>(c));
                cells.push_back(static_cast<int32_t>(r));
            }
        }
        return static_cast<double>(straight) + SQRT2 * static_cast<double>(diagonal);
    }
};

// ---------------------------------------------------------------------------------------
// Line of sight, pruning, inflation, clearance (free functions over a grid array)

bool py_segment_free(const GridArray &occ, double x0, double y0, double x1, double y1)
{
    GridView g(occ);
    nb::gil_scoped_release release;
    return segment_free(g, x0, y0, x1, y1);
}

bool py_point_free(const GridArray &occ, double x, double y)
{
    GridView g(occ);
    return !point_blocked(g, x, y);
}

// segs: (m, 4) [x0, y0, x1, y1] -> (m,) bool (True = free)
nb::ndarray<nb::numpy, bool, nb::ndim<1>> py_segments_free(const GridArray &occ, const PointArray &segs)
{
    if (segs.shape(1) != 4)
        throw std::invalid_argument("segments must have shape (m, 4)");
    GridView g(occ);
    const size_t m = segs.shape(0);
    bool *out = new bool[m > 0 ? m : 1];
    {
        nb::gil_scoped_release release;
        const double *s = segs.data();
        for (size_t i = 0; i < m; ++i)
            out[i] = segment_free(g, s[4 * i], s[4 * i + 1], s[4 * i + 2], s[4 * i + 3]);
    }
    nb::capsule owner(out, [](void *p) noexcept { delete[] static_cast<bool *>(p); });
    return nb::ndarray<nb::numpy, bool, nb::ndim<1>>(out, {m}, owner);
}

// The paper's one-way pruning on points (n, 2) in cell units: keep point 0; from the
// current point s, test s->d for d = n-1, n-2, ... and keep the first free d.
// Returns the kept indices, or raises if some s has no free successor.
std::tuple<std::vector<int64_t>, int64_t> py_prune(const GridArray &occ, const PointArray &pts)
{
    if (pts.shape(1) != 2)
        throw std::invalid_argument("points must have shape (n, 2)");
    GridView g(occ);
    const int64_t n = static_cast<int64_t>(pts.shape(0));
    const double *p = pts.data();
    std::vector<int64_t> kept;
    int64_t checks = 0;
    bool stuck = false;
    {
        nb::gil_scoped_release release;
        if (n > 0)
            kept.push_back(0);
        int64_t s = 0;
        while (s < n - 1)
        {
            int64_t next = -1;
            for (int64_t d = n - 1; d > s; --d)
            {
                ++checks;
                if (segment_free(g, p[2 * s], p[2 * s + 1], p[2 * d], p[2 * d + 1]))
                {
                    next = d;
                    break;
                }
            }
            if (next < 0)
            {
                stuck = true;
                break;
            }
            kept.push_back(next);
            s = next;
        }
    }
    if (stuck)
        throw std::runtime_error("no collision-free segment leaves point " + std::to_string(kept.back()));
    return {kept, checks};
}

// Marks every free cell within reach of an obstacle: offsets (m, 2) [dcol, drow] is the
// structuring element; it is stamped at each obstacle cell with a free 8-neighbour.
nb::ndarray<nb::numpy, uint8_t, nb::ndim<2>> py_inflate(const GridArray &occ, const OffsetArray &offsets)
{
    if (offsets.shape(1) != 2)
        throw std::invalid_argument("offsets must have shape (m, 2)");
    const int64_t rows = static_cast<int64_t>(occ.shape(0)), cols = static_cast<int64_t>(occ.shape(1));
    const size_t n = static_cast<size_t>(rows * cols);
    uint8_t *out = new uint8_t[n > 0 ? n : 1];
    {
        nb::gil_scoped_release release;
        const uint8_t *in = occ.data();
        for (size_t i = 0; i < n; ++i)
            out[i] = in[i] ? 1 : 0;
        const int32_t *off = offsets.data();
        const size_t m = offsets.shape(0);
        for (int64_t r = 0; r < rows; ++r)
            for (int64_t c = 0; c < cols; ++c)
            {
                if (!in[r * cols + c])
                    continue;
                bool boundary = false;
                for (int d = 0; d < 8 && !boundary; ++d)
                {
                    const int64_t nc = c + DX[d], nr = r + DY[d];
                    boundary = nc >= 0 && nr >= 0 && nc < cols && nr < rows && !in[nr * cols + nc];
                }
                if (!boundary)
                    continue;
                for (size_t k = 0; k < m; ++k)
                {
                    const int64_t tc = c + off[2 * k], tr = r + off[2 * k + 1];
                    if (tc >= 0 && tr >= 0 && tc < cols && tr < rows)
                        out[tr * cols + tc] = 1;
                }
            }
    }
    nb::capsule owner(out, [](void *p) noexcept { delete[] static_cast<uint8_t *>(p); });
    return nb::ndarray<nb::numpy, uint8_t, nb::ndim<2>>(out, {static_cast<size_t>(rows), static_cast<size_t>(cols)},
                                                        owner);
}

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
        if (p[i] < 0.0) t0 = std::max(t0, t);
        else t1 = std::min(t1, t);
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
    const bool outside = c < 0 || r < 0 || c >= g.cols || r >= g.rows;
    return outside ? border : g.blocked(c, r);
}

// Exact distance (cell units) from a point to the nearest obstacle square, capped at
// max_dist: rings of cells around the point's cell, until the ring's lower bound passes.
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

// Exact distance (cell units) from the closed segment to the nearest obstacle square,
// capped at max_dist. border: cells outside the grid count as obstacles.
double segment_clearance(const GridView &g, double x0, double y0, double x1, double y1, double max_dist,
                         bool border)
{
    // the endpoints' clearances bound the segment's, and keep the swath below narrow
    double best = std::min(point_clearance(g, x0, y0, max_dist, border), point_clearance(g, x1, y1, max_dist, border));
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
            const double d = segment_square_dist(x0, y0, x1, y1, static_cast<double>(c), static_cast<double>(r));
            if (d < best)
                best = d;
            if (best == 0.0)
                return 0.0;
        }
    }
    return best;
}

// pts (n, 2) cell units -> per-segment clearance (n-1,) (n == 1: the point's clearance)
nb::ndarray<nb::numpy, double, nb::ndim<1>> py_polyline_clearance(const GridArray &occ, const PointArray &pts,
                                                                  double max_dist, bool border)
{
    if (pts.shape(1) != 2)
        throw std::invalid_argument("points must have shape (n, 2)");
    GridView g(occ);
    const size_t n = pts.shape(0);
    const size_t m = n >= 2 ? n - 1 : n;
    double *out = new double[m > 0 ? m : 1];
    {
        nb::gil_scoped_release release;
        const double *p = pts.data();
        for (size_t i = 0; i < m; ++i)
        {
            const size_t j = n >= 2 ? i + 1 : i;
            out[i] = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1], max_dist, border);
        }
    }
    nb::capsule owner(out, [](void *p) noexcept { delete[] static_cast<double *>(p); });
    return nb::ndarray<nb::numpy, double, nb::ndim<1>>(out, {m}, owner);
}

// The polyline's smallest clearance (cell units), capped at max_dist: each segment is
// searched only up to the best distance found so far, so far-off segments stay cheap.
double py_polyline_min_clearance(const GridArray &occ, const PointArray &pts, double max_dist, bool border)
{
    if (pts.shape(1) != 2)
        throw std::invalid_argument("points must have shape (n, 2)");
    GridView g(occ);
    const size_t n = pts.shape(0);
    const size_t m = n >= 2 ? n - 1 : n;
    double best = max_dist;
    nb::gil_scoped_release release;
    const double *p = pts.data();
    for (size_t i = 0; i < m && best > 0.0; ++i)
    {
        const size_t j = n >= 2 ? i + 1 : i;
        best = segment_clearance(g, p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1], best, border);
    }
    return best;
}

}  // namespace

NB_MODULE(_core, m)
{
    m.doc() = "Compiled core of ompl_improved_astar (grid A*, exact line of sight, pruning). "
              "Points are in cell units (x = col, y = row); no input validation here.";

    nb::class_<AStarSearch>(m, "AStarSearch", "Reusable A* workspace over one occupancy grid (copied).")
        .def(nb::init<const GridArray &>(), "occupied"_a)
        .def("search", &AStarSearch::search, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a,
             "connectivity"_a = 8, "heuristic"_a = 0, "corner_cutting"_a = false, "heuristic_weight"_a = 1.0,
             "Returns (cells (n, 2) int32 [col, row] or None, expansions, cost).")
        .def("search_jps", &AStarSearch::search_jps, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a,
             "heuristic"_a = 1, "Jump point search (8-connected, no corner cutting); same optimal cost.")
        .def("begin", &AStarSearch::begin, "start_col"_a, "start_row"_a, "goal_col"_a, "goal_row"_a,
             "connectivity"_a, "heuristic"_a, "corner_cutting"_a, "heuristic_weight"_a, "algorithm"_a,
             "Begin a query (algorithm 0: A*, 1: JPS); then step() and result().")
        .def("step", &AStarSearch::step, "budget"_a,
             "Expand up to `budget` nodes (<= 0: until done); returns 1 running, 2 found, 3 no path.")
        .def("result", &AStarSearch::result, "(cells or None, expansions, cost) of the last query.")
        .def_prop_ro("expansions", &AStarSearch::expansions)
        .def_prop_ro("rows", &AStarSearch::rows)
        .def_prop_ro("cols", &AStarSearch::cols);

    m.def("segment_free", &py_segment_free, "occupied"_a, "x0"_a, "y0"_a, "x1"_a, "y1"_a,
          "Exact test: the closed segment avoids obstacle interiors and diagonal pinch corners.");
    m.def("point_free", &py_point_free, "occupied"_a, "x"_a, "y"_a);
    m.def("segments_free", &py_segments_free, "occupied"_a, "segments"_a,
          "Vectorised segment_free over (m, 4) [x0, y0, x1, y1].");
    m.def("prune", &py_prune, "occupied"_a, "points"_a,
          "The paper's one-way pruning; returns (kept indices, segment checks).");
    m.def("inflate", &py_inflate, "occupied"_a, "offsets"_a,
          "Stamp the (m, 2) [dcol, drow] structuring element at every boundary obstacle cell.");
    m.def("polyline_clearance", &py_polyline_clearance, "occupied"_a, "points"_a, "max_dist"_a, "border"_a,
          "Exact per-segment distance to the nearest obstacle square, capped at max_dist.");
    m.def("polyline_min_clearance", &py_polyline_min_clearance, "occupied"_a, "points"_a, "max_dist"_a, "border"_a,
          "Exact smallest distance of the polyline to the nearest obstacle square, capped at max_dist.");
    m.attr("HEURISTICS") = nb::make_tuple("euclidean", "octile", "manhattan");
}
