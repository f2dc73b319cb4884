#pragma once
// One sample of the master (haptic) device, with the semantics of the OpenHaptics HD API but in SI
// units. Device frame, facing the device: +x right, +y up, +z toward the user.
#include <cstdint>
#include <string_view>

#include "teleop/control/types.hpp"
#include "teleop/hal/clock.hpp"

namespace teleop::hal {

/// Health of a master sample.
enum class MasterStatus : std::uint8_t {
  kOk,          ///< fresh, valid sample
  kStale,       ///< no new sample within the configured stale age
  kError,       ///< the device reported an error (see MasterSample::error)
  kNotStarted,  ///< the device has not produced a sample yet
};

/// Button bits (HD_CURRENT_BUTTONS): bit 0 = button 1, bit 1 = button 2.
inline constexpr std::uint32_t kMasterButton1 = 1U << 0;
/// Second stylus button.
inline constexpr std::uint32_t kMasterButton2 = 1U << 1;

/// Fixed-capacity error text, so a sample stays trivially copyable (seqlock-safe).
struct MasterErrorText {
  static constexpr std::size_t kCapacity = 96;  ///< bytes including the terminator
  char text[kCapacity]{};                       ///< NUL-terminated message
  /// The message as a view.
  [[nodiscard]] std::string_view view() const noexcept { return std::string_view(text); }
};

/// Latest state of the master device. Trivially copyable.
struct MasterSample {
  TimeNs timestamp_ns{0};     ///< time the device produced the sample [ns], CLOCK_MONOTONIC base
  std::uint64_t sequence{0};  ///< increases by one per produced sample
  control::Vector3 position{control::Vector3::Zero()};  ///< tip position [m], device frame
  control::Quaternion orientation{
      control::Quaternion::Identity()};                 ///< stylus rotation, device frame
  control::Vector3 velocity{control::Vector3::Zero()};  ///< tip velocity [m/s], device frame
  control::Vector3 joint_angles{
      control::Vector3::Zero()};  ///< base joints [rad] (j3 relative to j2)
  control::Vector3 gimbal_angles{control::Vector3::Zero()};  ///< gimbal joints [rad]
  std::uint32_t buttons{0};                        ///< bitmask, see kMasterButton1/kMasterButton2
  MasterStatus status{MasterStatus::kNotStarted};  ///< set by the reader (stale check) or backend
  MasterErrorText error{};                         ///< message when status == kError
};

}  // namespace teleop::hal
