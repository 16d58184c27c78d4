// heap4.h: the core's 4-ary heap on a std::vector, sifted with a hole (half the levels of a binary
// heap; a node's four children share a cache line or two). Shared by the grid search (astar.h) and
// the mesh search (polyanya.cpp). `later(a, b)`: a pops after b (a strict weak order); the front pops
// first. Each sift moves an element only past strictly earlier ones, and a child replaces the best
// one so far only when strictly earlier, so equal elements pop in one fixed order.
#ifndef OIA_HEAP4_H
#define OIA_HEAP4_H

#include <algorithm>
#include <cstddef>
#include <vector>

namespace oia
{
    template <class T, class Later>
    inline void heap4_push(std::vector<T> &h, const T &item, Later later)
    {
        size_t i = h.size();
        h.push_back(item);
        while (i > 0)
        {
            const size_t parent = (i - 1) / 4;
            if (!later(h[parent], item))
                break;
            h[i] = h[parent];
            i = parent;
        }
        h[i] = item;
    }

    // item replaces the front (h must not be empty)
    template <class T, class Later>
    inline void heap4_replace_top(std::vector<T> &h, const T &item, Later later)
    {
        const size_t n = h.size();
        size_t i = 0;
        while (true)
        {
            const size_t first = 4 * i + 1;
            if (first >= n)
                break;
            size_t best = first;
            const size_t end = std::min(first + 4, n);
            for (size_t c = first + 1; c < end; ++c)
                if (later(h[best], h[c]))
                    best = c;
            if (!later(item, h[best]))
                break;
            h[i] = h[best];
            i = best;
        }
        h[i] = item;
    }

    // removes and returns the front (h must not be empty)
    template <class T, class Later>
    inline T heap4_pop(std::vector<T> &h, Later later)
    {
        const T top = h.front();
        const T last = h.back();
        h.pop_back();
        if (!h.empty())
            heap4_replace_top(h, last, later);
        return top;
    }
}  // namespace oia

#endif
