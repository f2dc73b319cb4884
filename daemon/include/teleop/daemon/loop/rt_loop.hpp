#pragma once
// The periodic loop: sleeps to absolute deadlines on the Clock (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC for MonotonicClock; instant on SimClock), calls the cycle handler, and records
// wake-up latency, compute time and overruns. run() is allocation-free and lock-free.
#include <atomic>
#include <cstdint>

#include "teleop/daemon/loop/loop_stats.hpp"
#include "teleop/daemon/loop/timing_histogram.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::daemon {

/// Timing statistics of the loop (written by the loop thread only).
struct LoopTiming {
  hal::TimeNs period_ns{1'000'000};  ///< configured period [ns]
  TimingHistogram wake_latency;      ///< actual wake-up minus deadline
  TimingHistogram compute;           ///< handler duration
  /// Age of the master sample a cycle used when its targets left for the bus (the sample's
  /// timestamp to the return of the drive layer's send); recorded by the handler.
  TimingHistogram sample_age;
  std::uint64_t cycles{0};             ///< cycles run
  std::uint64_t overruns{0};           ///< cycles that ended after the next deadline
  std::uint64_t skipped_deadlines{0};  ///< deadlines dropped to catch up after overruns
  int consecutive_overruns{0};         ///< overruns in a row, up to the last cycle
  int max_consecutive_overruns{0};     ///< longest run of overruns
  /// The summary published in StatusSnapshot (walks the histograms: not every cycle).
  [[nodiscard]] LoopStats summary() const noexcept;
};

/// Information handed to the handler each cycle.
struct CycleInfo {
  std::uint64_t cycle{0};       ///< 0-based cycle number
  hal::TimeNs deadline_ns{0};   ///< this cycle's nominal start [ns]
  hal::TimeNs wake_ns{0};       ///< actual wake-up [ns]
  hal::TimeNs dt_ns{0};         ///< time since the previous cycle's deadline [ns]
  int consecutive_overruns{0};  ///< overruns in a row before this cycle
};

/// The cycle's work.
class CycleHandler {
 public:
  virtual ~CycleHandler() = default;
  /// One cycle. Must be real-time safe. Returns false to end the loop after this cycle.
  virtual bool on_cycle(const CycleInfo& info) noexcept = 0;
};

/// Periodic loop on a Clock.
class RtLoop {
 public:
  /// `period_ns` > 0.
  RtLoop(hal::Clock& clock, hal::TimeNs period_ns) noexcept;

  /// Runs on the calling thread until `stop` is set or the handler returns false. The first
  /// deadline is one period after the call. After an overrun, deadlines already passed are
  /// skipped (counted), so the loop never bursts to catch up.
  void run(CycleHandler& handler, const std::atomic<bool>& stop) noexcept;

  /// Timing so far (read from the loop thread, or after run() returned).
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }
  /// Records one master sample age at send [ns] (the handler, on the loop thread).
  void note_sample_age(hal::TimeNs age_ns) noexcept { timing_.sample_age.add(age_ns); }

 private:
  hal::Clock& clock_;
  LoopTiming timing_;
};

}  // namespace teleop::daemon
