#include "teleop/hal/core/clock.hpp"

#include <cerrno>
#include <ctime>

namespace teleop::hal {
namespace {
constexpr TimeNs kNsPerSecond = 1'000'000'000;
}  // namespace

TimeNs MonotonicClock::now_ns() const noexcept {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail with a valid timespec pointer.
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void MonotonicClock::sleep_until_ns(TimeNs deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void SimClock::sleep_until_ns(TimeNs deadline_ns) noexcept {
  TimeNs cur = now_.load(std::memory_order_acquire);
  while (cur < deadline_ns &&
         !now_.compare_exchange_weak(cur, deadline_ns, std::memory_order_acq_rel)) {
  }
  // A hook that itself sleeps on the clock only moves time; it does not re-enter the hooks.
  if (in_hook_) {
    return;
  }
  in_hook_ = true;
  const TimeNs now = now_.load(std::memory_order_acquire);
  for (const HookSlot& slot : hooks_) {
    if (slot.hook != nullptr) {
      slot.hook(slot.context, now);
    }
  }
  in_hook_ = false;
}

bool SimClock::add_advance_hook(AdvanceHook hook, void* context) noexcept {
  for (HookSlot& slot : hooks_) {
    if (slot.hook == nullptr) {
      slot.hook = hook;
      slot.context = context;
      return true;
    }
  }
  return false;
}

void SimClock::remove_advance_hooks(void* context) noexcept {
  for (HookSlot& slot : hooks_) {
    if (slot.context == context) {
      slot = HookSlot{};
    }
  }
}

}  // namespace teleop::hal
