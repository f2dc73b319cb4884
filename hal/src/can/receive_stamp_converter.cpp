#include "teleop/hal/can/receive_stamp_converter.hpp"

#include <algorithm>
#include <ctime>
#include <limits>

namespace teleop::hal {
namespace {
TimeNs read_clock(clockid_t id) noexcept {
  timespec ts{};
  (void)clock_gettime(id, &ts);  // cannot fail for these clocks with a valid pointer
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
TimeNs monotonic_now(void* /*context*/) noexcept {
  return read_clock(CLOCK_MONOTONIC);
}
TimeNs realtime_now(void* /*context*/) noexcept {
  return read_clock(CLOCK_REALTIME);
}
}  // namespace

StampClocks system_stamp_clocks() noexcept {
  return StampClocks{&monotonic_now, &realtime_now, nullptr};
}

TimeNs ReceiveStampConverter::measure_offset() noexcept {
  TimeNs best_width = std::numeric_limits<TimeNs>::max();
  TimeNs now = 0;
  for (int attempt = 0; attempt < kOffsetAttempts; ++attempt) {
    const TimeNs mono_before = clocks_.monotonic_ns(clocks_.context);
    const TimeNs real_now = clocks_.realtime_ns(clocks_.context);
    const TimeNs mono_after = clocks_.monotonic_ns(clocks_.context);
    now = mono_after;
    const TimeNs width = mono_after - mono_before;
    if (width < best_width) {
      best_width = width;
      offset_ns_ = real_now - (mono_before + width / 2);
      offset_taken_real_ns_ = real_now;
    }
    if (width <= kMaxOffsetWidthNs) {
      break;
    }
  }
  offset_width_ns_ = best_width;
  ++measurements_;
  return now;
}

TimeNs ReceiveStampConverter::convert(bool have_stamp, TimeNs real_stamp_ns) noexcept {
  // Kernel stamps of successive frames only go back when the wall clock was stepped back. (A
  // frame stamped before the last measurement is normal: it waited in the queue. Comparing with
  // the measurement moment instead made every queued frame re-measure the offset.)
  const bool stepped_back = have_stamp && real_stamp_ns < last_real_stamp_ns_;
  if (have_stamp) {
    last_real_stamp_ns_ = real_stamp_ns;
  }
  // A wide (rough) offset is measured again for the first frame received after it.
  const bool rough = offset_width_ns_ > kMaxOffsetWidthNs && real_stamp_ns > offset_taken_real_ns_;
  const bool refresh = !have_stamp || measurements_ == 0 || stepped_back || rough ||
                       real_stamp_ns - offset_taken_real_ns_ > kOffsetRefreshNs;
  TimeNs upper = std::numeric_limits<TimeNs>::max();
  if (refresh) {
    upper = measure_offset();  // a stamp is never in the future
    if (!have_stamp) {
      real_stamp_ns = upper + offset_ns_;
    }
  }
  TimeNs stamp = real_stamp_ns - offset_ns_;
  stamp = std::clamp(stamp, last_stamp_ns_, std::max(upper, last_stamp_ns_));
  last_stamp_ns_ = stamp;
  return stamp;
}

}  // namespace teleop::hal
