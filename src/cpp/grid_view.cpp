// grid_view.cpp

#include "grid_view.h"

namespace oia
{
    bool fits_search_index(int64_t rows, int64_t cols)
    {
        if (rows < 0 || cols < 0)
            return false;
        if (rows == 0 || cols == 0)
            return true;
        return rows <= MAX_SEARCH_CELLS / cols;
    }
}  // namespace oia
