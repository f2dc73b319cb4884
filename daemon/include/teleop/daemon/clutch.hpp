#pragma once
// The clutch (cycle step 4): turns the stylus button (hold or toggle mode) and the control
// socket's engage / disengage into one engage request per cycle, which the state machine then
// grants or refuses. A disengage command wins over a held button until the button is released:
// the press that was held does not engage again, the next one does (docs/safety.md). RT-safe.
#include <cstdint>

#include "teleop/daemon/config.hpp"
#include "teleop/hal/master/master_sample.hpp"

namespace teleop::daemon {

/// Engage request from the button and the control socket.
class Clutch {
 public:
  /// `mapping.clutch_button` (1 or 2) and `mapping.clutch_mode`.
  explicit Clutch(const MappingConfig& mapping) noexcept;

  /// The engage request of this cycle from `sample`'s button and the remote request. A stale
  /// sample keeps the last button level (a short gap is not a clutch release); a device error or
  /// a sample that has not started reads as released.
  bool request(const hal::MasterSample& sample) noexcept;

  /// `engage` from the control socket (the caller checks the state first).
  void engage_remote() noexcept { remote_engage_ = true; }
  /// `disengage` from the control socket; `following` = the daemon follows now, so a held button
  /// must be released and pressed again.
  void disengage(bool following) noexcept;
  /// The daemon stopped following by itself (clutch released): a remote engage is used up.
  void end_remote() noexcept { remote_engage_ = false; }
  /// A fault or a fault reset: no engage request survives it (remote and toggle state cleared).
  void release() noexcept;

 private:
  std::uint32_t bit_;
  ClutchMode mode_;
  bool remote_engage_{false};  ///< engage/disengage from the control socket
  bool button_prev_{false};
  bool latched_out_{false};  ///< a disengage while pressed: the button counts once released
  bool toggle_state_{false};
};

}  // namespace teleop::daemon
