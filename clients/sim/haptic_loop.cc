#include "clients/sim/haptic_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <sched.h>
#include <sys/mman.h>

namespace hv::sim {

LoopStats RunLoop(const LoopOptions& o, const std::function<bool(std::int64_t, double)>& tick,
                  const std::atomic<bool>* stop) {
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto n = static_cast<std::int64_t>(std::llround(o.duration_s * o.rate_hz));
  LoopStats stats;
  int old_policy = sched_getscheduler(0);
  sched_param old_param{};
  sched_getparam(0, &old_param);
  if (o.realtime && o.fifo) {
    sched_param p{};
    p.sched_priority = 20;
    stats.fifo = sched_setscheduler(0, SCHED_FIFO, &p) == 0;
    if (stats.fifo) mlockall(MCL_CURRENT | MCL_FUTURE);  // no page faults in the loop
  }
  const auto spin = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::micro>(o.spin_us));
  const auto start = Clock::now();
  auto deadline = start + period;
  for (std::int64_t k = 0; k < n; ++k) {
    if (stop && *stop) break;
    if (!tick(k, static_cast<double>(k) / o.rate_hz)) {
      ++stats.steps;
      break;
    }
    ++stats.steps;
    if (o.realtime) {
      const auto now = Clock::now();
      if (now > deadline) {
        ++stats.deadline_misses;
        stats.worst_late_ms = std::max(
            stats.worst_late_ms, std::chrono::duration<double, std::milli>(now - deadline).count());
        // Far behind: start the schedule again from now rather than
        // running the missed ticks back to back.
        if (now > deadline + period) deadline = now;
      } else {
        if (deadline - now > spin) std::this_thread::sleep_until(deadline - spin);
        while (Clock::now() < deadline) {
        }
      }
      deadline += period;
    }
  }
  stats.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (stats.fifo) {
    munlockall();
    sched_setscheduler(0, old_policy, &old_param);
  }
  stats.rate_hz = stats.wall_s > 0 ? stats.steps / stats.wall_s : 0.0;
  return stats;
}

}  // namespace hv::sim
