// prune.cpp

#include "prune.h"

#include "line_of_sight.h"

namespace oia
{
    PruneResult prune_one_way(const GridView &g, const double *p, int64_t n)
    {
        PruneResult out;
        if (n <= 0)
            return out;
        out.kept.push_back(0);
        int64_t s = 0;
        while (s < n - 1)
        {
            int64_t next = -1;
            for (int64_t d = n - 1; d > s; --d)
            {
                ++out.checks;
                if (segment_free(g, p[2 * s], p[2 * s + 1], p[2 * d], p[2 * d + 1]))
                {
                    next = d;
                    break;
                }
            }
            if (next < 0)
            {
                out.complete = false;
                break;
            }
            out.kept.push_back(next);
            s = next;
        }
        return out;
    }
}  // namespace oia
