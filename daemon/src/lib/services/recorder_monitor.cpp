// The recorder's monitor thread (see recorder_core.hpp): what the loop and the writer cannot say
// themselves, said at the time. It never does file I/O, so a writer blocked on a stalled disk
// does not silence it.
#include <chrono>
#include <string>

#include "recorder_core.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::daemon::recorder_detail {

void run_monitor(RecorderCore& core) {
  constexpr std::chrono::milliseconds kTick{100};
  constexpr std::int64_t kDropWindowNs = 1'000'000'000;  // drops are reported once a second
  const std::int64_t stall_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(core.config.stall_report_after).count();
  std::int64_t window_start_ns = steady_now_ns();
  std::uint64_t window_dropped = core.dropped_all.load(std::memory_order_relaxed);
  std::int64_t stalled_write_ns = 0;  // start of the write reported as stalled; 0 = none
  std::unique_lock<std::mutex> lock(core.mutex);
  for (;;) {
    core.monitor_wake.wait_for(lock, kTick, [&core] { return core.monitor_quit; });
    if (core.monitor_quit) {
      return;
    }
    lock.unlock();
    // The path is copied only for a notice: a quiet tick allocates nothing (the loop's tests
    // count every allocation of the process).
    const auto path_now = [&core] {
      const std::lock_guard<std::mutex> guard(core.mutex);
      return core.path;
    };
    const std::int64_t now_ns = steady_now_ns();
    if (now_ns - window_start_ns >= kDropWindowNs) {
      const std::uint64_t all = core.dropped_all.load(std::memory_order_relaxed);
      if (all > window_dropped) {
        core.notify(Severity::kWarning,
                    "recording: " + std::to_string(all - window_dropped) +
                        " rows dropped in the last second (" +
                        std::to_string(core.dropped.load(std::memory_order_relaxed)) +
                        " in all) writing " + path_now() +
                        ": the writer is behind (disk slow or stalled?)");
      }
      window_dropped = all;
      window_start_ns = now_ns;
    }
    const std::int64_t began = core.write_began_ns.load(std::memory_order_acquire);
    if (stalled_write_ns != 0 && began != stalled_write_ns) {
      core.notify(Severity::kWarning,
                  "recording: the stalled write to " + path_now() + " returned after about " +
                      format_fixed(static_cast<double>(now_ns - stalled_write_ns) * 1e-9, 1) +
                      " s");
      stalled_write_ns = 0;
    }
    if (began != 0 && began != stalled_write_ns && now_ns - began >= stall_ns) {
      stalled_write_ns = began;
      core.notify(Severity::kError,
                  "recording: a write to " + path_now() + " has not returned for " +
                      format_fixed(static_cast<double>(now_ns - began) * 1e-9, 1) +
                      " s (disk stalled?); rows are dropped and counted until it does");
    }
    lock.lock();
  }
}

}  // namespace teleop::daemon::recorder_detail
