// inflate.cpp

#include "inflate.h"

namespace oia
{
    void inflate(const GridView &g, const int32_t *off, int64_t m, uint8_t *out)
    {
        const int64_t rows = g.rows, cols = g.cols;
        const uint8_t *in = g.occ;
        const int64_t n = rows * cols;
        for (int64_t i = 0; i < n; ++i)
            out[i] = in[i] ? 1 : 0;
        for (int64_t r = 0; r < rows; ++r)
            for (int64_t c = 0; c < cols; ++c)
            {
                if (!in[r * cols + c])
                    continue;
                bool boundary = false;
                for (int d = 0; d < 8 && !boundary; ++d)
                    boundary = g.free(c + DX[d], r + DY[d]);
                if (!boundary)
                    continue;
                for (int64_t k = 0; k < m; ++k)
                {
                    const int64_t tc = c + off[2 * k], tr = r + off[2 * k + 1];
                    if (g.contains(tc, tr))
                        out[tr * cols + tc] = 1;
                }
            }
    }
}  // namespace oia
