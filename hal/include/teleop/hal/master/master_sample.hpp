#pragma once
// One sample of the master (haptic) device, with the semantics of the OpenHaptics HD API but in SI
// units. Device frame, facing the device: +x right, +y up, +z toward the user.
#include <array>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "teleop/core/types.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal {

/// Health of a master sample.
enum class MasterStatus : std::uint8_t {
  kOk,          ///< fresh, valid sample
  kStale,       ///< no new sample within the configured stale age
  kError,       ///< the device reported an error (see MasterSample::error)
  kNotStarted,  ///< the device has not produced a sample yet
  /// The device is not calibrated: positions are not valid (MasterSample::error says what the
  /// surgeon must do, e.g. put the stylus in the inkwell); no engagement, no force.
  kNotCalibrated,
};

/// A short name of `status` ("ok", "stale", "error", "not-started", "not-calibrated").
[[nodiscard]] constexpr std::string_view master_status_name(MasterStatus status) noexcept {
  switch (status) {
    case MasterStatus::kOk:
      return "ok";
    case MasterStatus::kStale:
      return "stale";
    case MasterStatus::kError:
      return "error";
    case MasterStatus::kNotStarted:
      return "not-started";
    case MasterStatus::kNotCalibrated:
      return "not-calibrated";
  }
  return "?";
}

/// Button bits (HD_CURRENT_BUTTONS, the SDK's HD_DEVICE_BUTTON_1/2 masks): bit 0 = button 1,
/// bit 1 = button 2.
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

/// Three doubles, stored as a plain array so that samples stay trivially copyable (seqlock-safe).
using Vec3Array = std::array<double, 3>;

/// Latest state of the master device. Trivially copyable (plain arrays, no Eigen members);
/// use the accessors for Eigen views.
struct MasterSample {
  TimeNs timestamp_ns{0};     ///< time the device produced the sample [ns], CLOCK_MONOTONIC base
  std::uint64_t sequence{0};  ///< increases by one per produced sample
  Vec3Array position_m{};     ///< tip position [m], device frame
  std::array<double, 4> orientation_wxyz{1.0, 0.0, 0.0, 0.0};  ///< stylus rotation (w, x, y, z)
  Vec3Array velocity_mps{};                                    ///< tip velocity [m/s], device frame
  Vec3Array joint_angles_rad{};                    ///< base joints [rad] (j3 relative to j2)
  Vec3Array gimbal_angles_rad{};                   ///< gimbal joints [rad]
  std::uint32_t buttons{0};                        ///< bitmask, see kMasterButton1/kMasterButton2
  MasterStatus status{MasterStatus::kNotStarted};  ///< set by the reader (stale check) or backend
  /// The device latched a force fault (force output zero until cleared); samples stay valid.
  bool force_fault{false};
  /// Message when status is kError or kNotCalibrated, or (status kOk) of the latched force fault.
  MasterErrorText error{};

  /// Tip position [m].
  [[nodiscard]] teleop::Vector3 position() const noexcept {
    return {position_m[0], position_m[1], position_m[2]};
  }
  /// Stylus orientation (unit quaternion).
  [[nodiscard]] teleop::Quaternion orientation() const noexcept {
    return {orientation_wxyz[0], orientation_wxyz[1], orientation_wxyz[2], orientation_wxyz[3]};
  }
  /// Tip velocity [m/s].
  [[nodiscard]] teleop::Vector3 velocity() const noexcept {
    return {velocity_mps[0], velocity_mps[1], velocity_mps[2]};
  }
  /// Sets the tip position [m].
  void set_position(const teleop::Vector3& p) noexcept { position_m = {p.x(), p.y(), p.z()}; }
  /// Sets the orientation (normalised by the caller).
  void set_orientation(const teleop::Quaternion& q) noexcept {
    orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  }
  /// Sets the tip velocity [m/s].
  void set_velocity(const teleop::Vector3& v) noexcept { velocity_mps = {v.x(), v.y(), v.z()}; }
};

static_assert(std::is_trivially_copyable_v<MasterSample>, "MasterSample must be seqlock-safe");

}  // namespace teleop::hal
