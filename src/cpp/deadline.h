// deadline.h
// ----------
// A steady_clock deadline for the long compiled rounds (pruning, smoothing): polled every
// POLL calls of tick(), so the cost is one clock read per POLL segment walks.

#ifndef OMPL_IMPROVED_ASTAR_DEADLINE_
#define OMPL_IMPROVED_ASTAR_DEADLINE_

#include <chrono>
#include <cmath>
#include <cstdint>

namespace oia
{
    using Clock = std::chrono::steady_clock;

    /// No deadline.
    constexpr Clock::time_point NO_DEADLINE = Clock::time_point::max();

    /// now + seconds (seconds may be inf: no deadline; <= 0 or NaN: already expired).
    inline Clock::time_point deadline_after(double seconds)
    {
        if (!(seconds > 0.0))
            return Clock::time_point::min();
        if (seconds >= 1e9 || std::isinf(seconds))
            return NO_DEADLINE;
        return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    }

    /// Polls the clock on every POLL-th tick(); once expired, stays expired.
    class DeadlinePoll
    {
      public:
        static constexpr int64_t POLL = 64;

        explicit DeadlinePoll(Clock::time_point t) : t_(t), active_(t != NO_DEADLINE) {}

        /// True iff the deadline has passed (read every POLL calls; always false without a deadline).
        bool tick()
        {
            if (!active_ || expired_)
                return expired_;
            if (++count_ % POLL == 0)
                expired_ = Clock::now() >= t_;
            return expired_;
        }

        /// Read the clock now.
        bool now()
        {
            if (active_ && !expired_)
                expired_ = Clock::now() >= t_;
            return expired_;
        }

        bool expired() const { return expired_; }

      private:
        Clock::time_point t_;
        bool active_;
        bool expired_ = false;
        int64_t count_ = 0;
    };
}  // namespace oia

#endif
