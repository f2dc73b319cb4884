// The clutch: button level or toggle, remote engage / disengage, a disengage latched over a held
// button.
#include "teleop/daemon/clutch.hpp"

namespace teleop::daemon {

Clutch::Clutch(const MappingConfig& mapping) noexcept
    : bit_(mapping.clutch_button == 2 ? hal::kMasterButton2 : hal::kMasterButton1),
      mode_(mapping.clutch_mode) {}

bool Clutch::request(const hal::MasterSample& sample) noexcept {
  bool pressed = button_prev_;
  if (sample.status == hal::MasterStatus::kOk ||
      sample.status == hal::MasterStatus::kNotCalibrated) {
    // An uncalibrated device's buttons are real: a press then is refused (the master is not
    // valid) and must be released and pressed again once it is calibrated.
    pressed = (sample.buttons & bit_) != 0U;
  } else if (sample.status != hal::MasterStatus::kStale) {
    pressed = false;
  }
  const bool rising = pressed && !button_prev_;
  button_prev_ = pressed;
  if (!pressed) {
    latched_out_ = false;
  }
  if (mode_ == ClutchMode::kToggle) {
    if (rising && !latched_out_) {
      toggle_state_ = !toggle_state_;
    }
    return toggle_state_ || remote_engage_;
  }
  return (pressed && !latched_out_) || remote_engage_;
}

void Clutch::disengage(bool following) noexcept {
  remote_engage_ = false;
  toggle_state_ = false;
  latched_out_ = following;
}

void Clutch::release() noexcept {
  remote_engage_ = false;
  toggle_state_ = false;
}

}  // namespace teleop::daemon
