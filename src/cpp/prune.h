// prune.h
// -------
// The paper's one-way pruning over exact line of sight (line_of_sight.h).

#ifndef OMPL_IMPROVED_ASTAR_PRUNE_
#define OMPL_IMPROVED_ASTAR_PRUNE_

#include "grid_view.h"

#include <cstdint>
#include <vector>

namespace oia
{
    struct PruneResult
    {
        std::vector<int64_t> kept;  ///< increasing indices, starting with 0
        int64_t checks = 0;         ///< segment checks made
        bool complete = true;       ///< false: kept.back() has no free successor (the input collides there)
    };

    /// Points (n, 2) in cell units, row-major. Keep point 0; from the current point s,
    /// test s->d for d = n-1, n-2, ... and keep the first free d. Stops at the first s
    /// with no free successor (complete = false; then kept ends with s).
    PruneResult prune_one_way(const GridView &g, const double *pts, int64_t n);
}  // namespace oia

#endif
