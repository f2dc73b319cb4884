#pragma once
// The master device interface (OpenHaptics HD API semantics): open -> start -> latest() ... ->
// stop -> close. Backends: mock (embedded default), replay (CSV), openhaptics (vendor SDK).
#include <string>

#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/master_sample.hpp"

namespace teleop::hal {

/// Static information about an opened device.
struct MasterDeviceInfo {
  std::string model;                                 ///< e.g. "PHANTOM Omni" or "mock"
  std::string serial;                                ///< serial number, or "" when unknown
  double max_force_n{3.3};                           ///< nominal maximum force [N]
  teleop::Vector3 workspace_m{0.160, 0.120, 0.070};  ///< usable workspace box (x, y, z) [m]
};

/// A haptic master device. open/start/stop/close are for the control thread (they may block and
/// allocate, and throw MasterError); latest() and set_force() are real-time safe.
class MasterDevice {
 public:
  virtual ~MasterDevice() = default;
  /// Opens the device (by configured name); throws MasterError with an actionable message.
  virtual void open() = 0;
  /// Starts producing samples (backend thread or HD scheduler).
  virtual void start() = 0;
  /// Stops producing samples; safe to call twice.
  virtual void stop() noexcept = 0;
  /// Releases the device; safe to call twice.
  virtual void close() noexcept = 0;
  /// Called by the control loop once per cycle, before latest(), with the cycle's time [ns].
  /// Backends that produce on their own (a thread, the HD scheduler) ignore it; the generated
  /// backends with drive "stepped" produce the samples due up to `now_ns` here, so a single-CPU
  /// guest needs no producer thread. Real-time safe: no allocation, no lock, no blocking.
  virtual void poll(TimeNs now_ns) noexcept { (void)now_ns; }
  /// Latest sample, never torn, never blocking, never allocating. `now_ns` is the caller's clock,
  /// used for the stale check (sample older than the configured age -> MasterStatus::kStale).
  [[nodiscard]] virtual MasterSample latest(TimeNs now_ns) const noexcept = 0;
  /// Commands a tip force [N] in the device frame, clamped to the maximum; no-op when force output
  /// is disabled. Real-time safe.
  virtual void set_force(const teleop::Vector3& force_n) noexcept = 0;
  /// Re-enables force output after a latched force fault (MasterSample::force_fault); the fault
  /// clears within one device tick. Real-time safe. Returns false when there is none to clear
  /// (backends without force faults always).
  virtual bool clear_force_fault() noexcept { return false; }
  /// Device information (valid after open()).
  [[nodiscard]] virtual const MasterDeviceInfo& info() const noexcept = 0;
};

}  // namespace teleop::hal
