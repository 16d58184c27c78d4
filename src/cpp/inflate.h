// inflate.h
// ---------
// Obstacle inflation by a structuring element (the robot's disc, in cells).

#ifndef OMPL_IMPROVED_ASTAR_INFLATE_
#define OMPL_IMPROVED_ASTAR_INFLATE_

#include "grid_view.h"

#include <cstdint>

namespace oia
{
    /// out (rows * cols): 1 where g is an obstacle or within reach of one, else 0.
    /// offsets: m rows of [dcol, drow], the structuring element, stamped at every
    /// obstacle cell with a free 8-neighbour.
    void inflate(const GridView &g, const int32_t *offsets, int64_t m, uint8_t *out);
}  // namespace oia

#endif
