// polyanya.h
// ----------
// The exact Euclidean shortest path of a point on an occupancy grid, by an interval
// search over a navigation mesh of the free space (after Polyanya: D. Cui, D. Harabor,
// A. Grastien, "Compromise-free Pathfinding on a Navigation Mesh", IJCAI 2017).
//
// Free space: the closed free cells (cell (c, r) is [c, c+1] x [r, r+1]); outside the
// grid is obstacle; touching an obstacle from outside is free; a "pinch corner" shared
// by two diagonally touching blocked cells is blocked. The mesh is a set of axis-aligned
// rectangles covering the free cells: each maximal horizontal run of free cells, merged
// with the runs above while they span exactly the same columns (measured better than
// greedy maximal rectangles, whose thin slivers beside staircase walls every cone
// crosses one by one); a rectangle's sides
// are split wherever the neighbour across changes, so two polygons that touch along a
// segment of positive length share exactly one edge. Two polygons that touch only at a
// point (a pinch corner) are not neighbours: the search crosses edges only, so no path
// passes a pinch corner. All vertices are lattice points (cell units).
//
// Search nodes: (root, interval [L, R] on an edge, the polygon beyond it). Every point
// of the interval is visible from the root; f = g(root) + the exact lower bound of the
// length root -> interval -> goal (the goal reflected to the root's side of the edge).
// Expanding a node projects the cone root -> [L, R] through the polygon: the parts of
// its other edges inside the cone are the successors with the same root. A path bends
// only at *convex corners* (lattice points with exactly one blocked cell among their
// four); a corner of the polygon inside the cone becomes a *turn* node, whose expansion
// roots new intervals at the corner: the parts of the polygons around it inside the
// taut sector (between the straight continuation and the blocked cell's near face;
// the straight continuation is included, so a path may pass a corner without bending).
// Root-level pruning: a turn at a corner is dropped when the corner was reached as short before
// (within a tolerance), ties included: if two paths reach corner c with the same g along directions
// d1 and d2, a point x outside the taut sector of d2 is reached through c along d2 with a bend that
// is not taut, which a chord near c shortens (c's neighbourhood is free but for its one blocked cell),
// so no shortest path to x runs through c with that g at all, whichever direction; the points whose
// shortest path bends at c with that g lie in both sectors, and one of the two turns serves them.
// (With the consistent bounds below a corner's first expanded turn has its optimal g.)
// Intermediate pruning: an interval with a single child continues into it at once (no open
// list), unless the child's f exceeds the open list's best by more than CHAIN_SLACK cells (checked
// every 16th step of a chain); likewise each interval of a turn's fans is expanded at once while its f
// is within CHAIN_SLACK of the open list's best (else pushed). (Any expansion order keeps the optimum:
// the goal leaves the open list in f order, and the root-level pruning drops a turn only for one at
// least as short.)
// Strip step: every rectangle of this mesh has neighbours above and below only (its rows are maximal
// runs), so a cone entering through one side meets the far side in the x-range where its two rays
// cross that line: the far side's corners in the range become turns, its portals clipped to the
// range the children (no half-plane tests; the general expansion remains for other polygons).
// Pass-through: when the far side has one portal (e0, e1) and the cone's x-range [lo, hi] there lies inside
// it by more than the tolerance (e0 + EPS < lo, hi < e1 - EPS), the strip step's only node is the interval
// [lo, hi] on that portal (every other vertex of the side is <= e0 or >= e1: no turn, no other child), so a
// chain advances through such strips without the vertex and edge scans or the children buffer. When the
// range reaches e0 or e1 instead, the side's other vertices being no convex corners (checked at
// construction, else no pass-through there), the step's nodes are the turns at e0 and e1 when in range (in
// the side's vertex order) and the portal clipped to the range: made so too, the same nodes in the same
// order as the full step.
//
// Staircase corners: a convex corner c beside a staircase wall is no turn unless an end of the query
// lies in its box. In coordinates where c is the origin and its blocked cell K is [0, 1] x [-1, 0], take
// a line L through c of direction (p, q) (coprime, 1 <= p, q <= 8, the smallest boxes first); its open
// "wall side" W = {q x - p y > 0} holds K but for c. The rule holds for (p, q) when (checked at
// construction) the cells (p, -1 .. q - 1) and (-p .. 0, -q - 1) are blocked and no lattice point of W in
// the boxes B1 = [0, p] x [0, q], B2 = [-p, 0] x [-q, 0] is a convex corner; c's box is [-p, p] x [-q, q].
// Why: a shortest path bending at c has K inside its convex angle, so one of its two segments at c leaves
// c into W (two segments in the closed other side span no point of W); a segment from c into W between K's
// top face and L stays in y >= 0 and below L, so it can leave B1 only across x = p below q, into a blocked
// cell (p, j) (or, along y = 0, between two of them); likewise between K's left face and L it stays in B2.
// So the segment's other end, a path vertex, lies in B1 or B2 inside W: a convex corner (none there) or an
// end of the query. Regular staircases (steps (k, 1)) qualify with L through their corners; the dents of
// irregular ones with L along the wall. (The landmarks' one-to-all searches keep every corner: their
// distances stay exact.)
//
// Landmarks (ALT, after A. Goldberg, C. Harrelson, "Computing the shortest path: A* search meets
// graph theory", SODA 2005): at construction, one-to-all searches from a few far-apart points (farthest
// first, in the largest component) give the exact distance D_L(v) of every mesh vertex. Per query, the
// goal t lies in a convex polygon P, so |D_L(t) - D_L(c)| <= |ct| for every vertex c of P that is a free
// point (pinch corners are skipped: their distance may come from the other side of the pinch); that
// brackets D_L(t). A corner w then has d(w, t) >= max_L |D_L(w) - D_L(t)| (bounded with the bracket,
// minus a small tolerance), which raises the turn's f; an interval rooted at w gets f >= g(w) + that
// bound too (root -> interval -> goal is never shorter than d(w, t)). Admissible, so the optimum stays
// exact; it cuts the search where the path detours (the straight-line bound is weak).
//
// Geometry is in doubles with a tolerance of 1e-9 cells (lattice points are exact).
// Points are in cell units (x = col, y = row).

#ifndef OMPL_IMPROVED_ASTAR_POLYANYA_
#define OMPL_IMPROVED_ASTAR_POLYANYA_

#include <cstdint>
#include <vector>

namespace oia
{
    /// A navigation mesh of a grid's free space (read-only after construction: safe to share).
    struct NavMesh
    {
        int64_t cols = 0, rows = 0;
        // vertices (lattice points)
        std::vector<int32_t> vx, vy;
        std::vector<int8_t> vquad;              ///< -1: not a convex corner, -2: a pinch corner; else bit 0: sx > 0, bit 1: sy > 0
        std::vector<int32_t> vpoly_at, vpoly;   ///< CSR: polygons having the vertex
        // polygons (rectangles [x0, x1] x [y0, y1]); edge i runs from vertex i to i + 1 (CCW)
        std::vector<int32_t> px0, py0, px1, py1;
        std::vector<int32_t> pat;               ///< CSR offsets into pv / pn / ptwin
        std::vector<int32_t> pv;                ///< vertex ids, counter-clockwise
        std::vector<int32_t> pn;                ///< polygon across edge i, -1: obstacle or outside
        std::vector<int32_t> ptwin;             ///< the edge's local index in that polygon
        std::vector<double> pvx, pvy;           ///< coordinates of pv's vertices (for the inner loops)
        std::vector<int8_t> pvquad;             ///< vquad of pv's vertices
        std::vector<int32_t> pcomp;             ///< connected component of each polygon
        /// edges on the bottom side y0 of each polygon (local 0 .. pbot-1; vertex pbot is (x1, y0), the
        /// right side is edge pbot, the top side edges pbot+1 .. n-2, the left side edge n-1); -1 when a
        /// side edge has a neighbour (never for this mesh: its rows are maximal runs), which the strip
        /// step of the search (top and bottom portals only) then leaves to the general expansion
        std::vector<int32_t> pbot;
        /// the strip step's data in one place (the same as the arrays above): per polygon, and per
        /// polygon-local vertex i with its edge i -> i + 1 (aligned with pv)
        /// a strip's far side seen from one entry side when it holds exactly one portal (next >= 0): its
        /// ends e0 < e1 (every other vertex of that side lies outside (e0, e1)), the polygon across and the
        /// edge's index there; next = -1 otherwise
        struct StripFar
        {
            int32_t e0, e1, next, twin;
        };
        struct StripFarEnds  ///< the vertices at a StripFar's e0 and e1 and their vquad (apart: rarely read)
        {
            int32_t v0, v1;
            int8_t q0, q1;
        };
        struct StripPoly
        {
            int32_t base, cnt, nb, x0, x1, y0, y1;
            int32_t block;  ///< the polygon's block when it has one, -1 for a cut polygon
            StripFar far[2];  ///< [0]: the bottom side (entered from the top), [1]: the top side
        };
        struct StripVertex
        {
            double x;
            int32_t v, next, twin;  ///< vertex id; the polygon across edge i (-1: none) and the edge's index there
            int8_t quad;
        };
        std::vector<StripPoly> psp;
        std::vector<StripFarEnds> pfar_ends;  ///< per polygon and side (2 p + side)
        std::vector<StripVertex> psv;
        std::vector<int32_t> cell_poly;         ///< polygon of each free cell (row-major), -1 blocked
        /// staircase corners (see the header): per vertex, -1, or the index k of its box in vchord_box
        /// (x0, y0, x1, y1 at 4 k .. 4 k + 3): no shortest path whose ends lie outside that box bends there
        std::vector<int32_t> vchord;
        std::vector<int32_t> vchord_box;
        int64_t chord_corners() const { return static_cast<int64_t>(vchord_box.size() / 4); }
        // biconnected components ("blocks") of the polygon adjacency graph and their block-cut tree:
        // an optimal path never enters a polygon off the tree path between the start's and the
        // goal's blocks (it would have to leave and re-enter the same convex cut polygon)
        std::vector<int32_t> pblock_at, pblock;  ///< CSR: blocks of each polygon (several: a cut polygon)
        std::vector<int32_t> ptree;              ///< block-cut tree node of each polygon: its block, or
                                                 ///< blocks() + k for the k-th cut polygon
        std::vector<int32_t> tparent, tdepth;    ///< the tree (a forest): parent (-1 at a root), depth
        int32_t nblocks = 0;
        // landmarks: exact distances from nland fixed points to every vertex (row per landmark; inf:
        // another component), for the goal-distance lower bounds of the search (triangle inequality)
        int32_t nland = 0;
        std::vector<double> land_d;

        /// landmarks: how many landmark distance fields to compute (0: none; the search then uses the
        /// Euclidean bound alone). Each costs one one-to-all search over the mesh.
        /// pass_through: the strip step's pass-through (far[] filled; false: far[] empty, the plain strip
        /// step everywhere; the same search nodes, slower: for tests)
        /// chords: the staircase-corner rule (vchord filled; false: none, every convex corner may become
        /// a turn; the same lengths, more nodes: for tests)
        NavMesh(const uint8_t *occ, int64_t cols, int64_t rows, int landmarks = DEFAULT_LANDMARKS, bool pass_through = true,
                bool chords = true);
        static constexpr int DEFAULT_LANDMARKS = 4;
        static constexpr int MAX_LANDMARKS = 8;

        int64_t polygons() const { return static_cast<int64_t>(px0.size()); }
        int64_t vertices() const { return static_cast<int64_t>(vx.size()); }
        int64_t corners() const;
        int64_t blocks() const { return nblocks; }

        /// Polygons whose closed rectangle contains (x, y) (up to 4), appended to out.
        void locate(double x, double y, std::vector<int32_t> &out) const;
    };

    /// The outcome of one mesh search.
    struct MeshPath
    {
        bool found = false;
        std::vector<double> path;  ///< rows of x, y (cell units): start, corners, goal
        double length = 0.0;
        int64_t expanded = 0;      ///< nodes taken off the open list and expanded (intervals and turns)
        int64_t generated = 0;     ///< nodes pushed onto the open list
        int64_t turns = 0;         ///< turn nodes expanded (a corner became a root)
    };

    /// The exact shortest path from (sx, sy) to (tx, ty), both free points (cell units).
    /// Thread-safe: the workspace is local to the call.
    MeshPath mesh_shortest_path(const NavMesh &mesh, double sx, double sy, double tx, double ty);
}  // namespace oia

#endif
