#pragma once
// The producer -> reader handover of master samples, shared by every backend: a seqlock holding
// the latest MasterSample plus the stale check, and a seqlock for the commanded force. Both use
// Seqlock (seqlock.hpp: the fence-free variant that builds and checks under TSan).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>

#include "teleop/hal/core/seqlock.hpp"
#include "teleop/hal/master/master_sample.hpp"

namespace teleop::hal {

/// Copies `message` into a fixed error text (truncated to fit). Real-time safe.
inline void set_error_text(MasterErrorText& out, std::string_view message) noexcept {
  const std::size_t n = std::min(message.size(), MasterErrorText::kCapacity - 1);
  std::memcpy(out.text, message.data(), n);
  out.text[n] = '\0';
}

/// Latest-sample channel: one producer thread publishes, any thread reads (never torn, never
/// blocking, never allocating).
class MasterSampleChannel {
 public:
  /// Channel that reports samples older than `stale_age_ns` [ns] as kStale.
  explicit MasterSampleChannel(TimeNs stale_age_ns) noexcept : stale_age_ns_(stale_age_ns) {}

  /// Producer: publishes a sample (wait-free).
  void publish(const MasterSample& sample) noexcept { lock_.store(sample); }

  /// Reader: the latest sample; kNotStarted before the first publish, kStale when
  /// `now_ns - timestamp_ns > stale_age_ns` and the producer said kOk. kError is kept.
  [[nodiscard]] MasterSample read(TimeNs now_ns) const noexcept {
    if (lock_.version() == 0) {
      MasterSample none;
      none.status = MasterStatus::kNotStarted;
      return none;
    }
    MasterSample s = lock_.load();
    if (s.status == MasterStatus::kOk && now_ns - s.timestamp_ns > stale_age_ns_) {
      s.status = MasterStatus::kStale;
    }
    return s;
  }

  /// Number of samples published so far.
  [[nodiscard]] std::uint64_t published() const noexcept { return lock_.version(); }
  /// The stale age [ns].
  [[nodiscard]] TimeNs stale_age_ns() const noexcept { return stale_age_ns_; }

 private:
  Seqlock<MasterSample> lock_;
  TimeNs stale_age_ns_;
};

/// A commanded tip force [N], device frame (payload of MasterForceChannel).
struct MasterForce {
  Vec3Array newton{};  ///< force [N]
  TimeNs stamp_ns{0};  ///< when it was commanded [ns] (0: never)
};

/// Force command handed from the control thread to the producer (device) thread.
class MasterForceChannel {
 public:
  /// Channel clamping the force magnitude to `max_force_n` [N].
  explicit MasterForceChannel(double max_force_n) noexcept : max_force_n_(max_force_n) {}

  /// Control thread: stores the force [N] commanded at `stamp_ns`, clamped in magnitude
  /// (direction kept); a non-finite force becomes zero. Returns the stored force.
  Vec3Array command(const teleop::Vector3& force_n, TimeNs stamp_ns = 0) noexcept {
    Vec3Array f{0.0, 0.0, 0.0};
    if (force_n.allFinite()) {
      const double norm = force_n.norm();
      const double scale = norm > max_force_n_ ? max_force_n_ / norm : 1.0;
      f = {force_n.x() * scale, force_n.y() * scale, force_n.z() * scale};
    }
    lock_.store(MasterForce{f, stamp_ns});
    return f;
  }
  /// Device thread: the latest commanded force [N].
  [[nodiscard]] Vec3Array current() const noexcept { return lock_.load().newton; }
  /// Device thread, wait-free: the latest command into `out`, or `out` unchanged when a write
  /// ended during the read (the servo callback then keeps its previous command for one tick).
  bool try_current(MasterForce& out) const noexcept { return lock_.try_load(out); }
  /// Changes the clamp [N] (before the device starts).
  void set_max_force_n(double max_force_n) noexcept { max_force_n_ = max_force_n; }
  /// The clamp [N].
  [[nodiscard]] double max_force_n() const noexcept { return max_force_n_; }

 private:
  Seqlock<MasterForce> lock_;
  double max_force_n_;
};

/// Stale age [ns] from milliseconds.
[[nodiscard]] inline TimeNs stale_age_ns_from_ms(double ms) noexcept {
  return static_cast<TimeNs>(std::llround(ms * 1e6));
}

}  // namespace teleop::hal
