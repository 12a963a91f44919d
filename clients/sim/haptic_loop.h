#pragma once
// The haptic loop: one tick per period at `rate_hz`. Real time paces each
// tick to the wall clock (absolute deadlines, so it does not drift) and
// counts the ticks that ended after their deadline; fast runs flat out.

#include <atomic>
#include <cstdint>
#include <functional>

namespace hv::sim {

struct LoopOptions {
  double rate_hz = 1000.0;
  bool realtime = false;
  double duration_s = 5.0;  ///< simulated time
  /// Real time: sleep until this long before a tick is due, then spin (the
  /// kernel's timer wakes a sleeper 50 us or more late).
  double spin_us = 150.0;
  /// Real time: ask for SCHED_FIFO and locked memory (granted to root or
  /// with CAP_SYS_NICE; otherwise the loop runs at normal priority).
  bool fifo = true;
};

struct LoopStats {
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double rate_hz = 0.0;  ///< steps per wall-clock second
  std::int64_t deadline_misses = 0;
  double worst_late_ms = 0.0;  ///< how late the latest tick ended (real time only)
  bool fifo = false;           ///< the loop ran under SCHED_FIFO
};

/// Calls `tick(k, t_s)` for k = 0, 1, ... with t_s = k / rate until the
/// duration is reached, `tick` returns false, or `stop` becomes true.
LoopStats RunLoop(const LoopOptions& options,
                  const std::function<bool(std::int64_t k, double t_s)>& tick,
                  const std::atomic<bool>* stop = nullptr);

}  // namespace hv::sim
