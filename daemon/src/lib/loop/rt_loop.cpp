#include "teleop/daemon/loop/rt_loop.hpp"

namespace teleop::daemon {
namespace {
TimingStats stats_of(const TimingHistogram& h) noexcept {
  TimingStats s;
  s.p50_us = h.percentile_us(0.50);
  s.p99_us = h.percentile_us(0.99);
  s.max_us = h.max_us();
  return s;
}
}  // namespace

LoopStats LoopTiming::summary() const noexcept {
  LoopStats s;
  s.cycles = cycles;
  s.overruns = overruns;
  s.period_us = static_cast<double>(period_ns) / 1000.0;
  s.wake_latency = stats_of(wake_latency);
  s.compute = stats_of(compute);
  s.sample_age = stats_of(sample_age);
  s.sample_age_count = sample_age.count();
  return s;
}

RtLoop::RtLoop(hal::Clock& clock, hal::TimeNs period_ns) noexcept : clock_(clock) {
  timing_.period_ns = period_ns > 0 ? period_ns : 1'000'000;
}

void RtLoop::run(CycleHandler& handler, const std::atomic<bool>& stop) noexcept {
  const hal::TimeNs period = timing_.period_ns;
  hal::TimeNs deadline = clock_.now_ns() + period;
  hal::TimeNs previous_deadline = deadline - period;
  while (!stop.load(std::memory_order_acquire)) {
    clock_.sleep_until_ns(deadline);
    const hal::TimeNs wake = clock_.now_ns();
    CycleInfo info;
    info.cycle = timing_.cycles;
    info.deadline_ns = deadline;
    info.wake_ns = wake;
    info.dt_ns = deadline - previous_deadline;
    info.consecutive_overruns = timing_.consecutive_overruns;
    const bool keep_going = handler.on_cycle(info);
    const hal::TimeNs end = clock_.now_ns();
    timing_.wake_latency.add(wake - deadline);
    timing_.compute.add(end - wake);
    ++timing_.cycles;
    previous_deadline = deadline;
    deadline += period;
    if (end > deadline) {
      ++timing_.overruns;
      ++timing_.consecutive_overruns;
      if (timing_.consecutive_overruns > timing_.max_consecutive_overruns) {
        timing_.max_consecutive_overruns = timing_.consecutive_overruns;
      }
      // Skip the deadlines already missed: the next cycle starts at the next period boundary.
      while (deadline + period <= end) {
        deadline += period;
        ++timing_.skipped_deadlines;
      }
    } else {
      timing_.consecutive_overruns = 0;
    }
    if (!keep_going) {
      break;
    }
  }
}

}  // namespace teleop::daemon
