#pragma once
// The HD API's error codes as the vendor groups them (hdDefines.h; docs/reference.md
// #openhaptics-hd-api), and their text for the field engineer. Private to the OpenHaptics backend;
// needs the SDK's (or the stand-in's) HD/hd.h.
#include <HD/hd.h>

#include <cstdio>
#include <string>

namespace teleop::hal::openhaptics {

/// What an HD error means for the backend.
enum class HdErrorClass {
  kNone,   ///< HD_SUCCESS
  kForce,  ///< 0x02xx: warm motors, exceeded max force / impulse / velocity, force error:
           ///< the force is cut, the samples stay valid
  kFatal,  ///< everything else (device / communication, frame, scheduler, licence, function):
           ///< the device cannot be trusted; stop and report
};

/// The class of `code`.
[[nodiscard]] inline HdErrorClass hd_error_class(HDerror code) noexcept {
  if (code == HD_SUCCESS) {
    return HdErrorClass::kNone;
  }
  switch (code) {
    case HD_WARM_MOTORS:
    case HD_EXCEEDED_MAX_FORCE:
    case HD_EXCEEDED_MAX_FORCE_IMPULSE:
    case HD_EXCEEDED_MAX_VELOCITY:
    case HD_FORCE_ERROR:
      return HdErrorClass::kForce;
    default:
      return HdErrorClass::kFatal;
  }
}

/// A text for `code`: hdGetErrorString's, or ours where the SDK has none (the licence error).
[[nodiscard]] inline const char* hd_error_string(HDerror code) noexcept {
  if (code == HD_INVALID_LICENSE) {
    return "invalid OpenHaptics licence (the SDK's run-time licence is missing or expired: "
           "install the licence the device or SDK came with)";
  }
  const char* text = hdGetErrorString(code);
  return text != nullptr ? text : "unknown HD error";
}

/// "text (HD error 0xCODE, internal N)".
[[nodiscard]] inline std::string hd_error_text(const HDErrorInfo& info) {
  char code[64];
  std::snprintf(code, sizeof code, " (HD error 0x%04X, internal %d)",
                static_cast<unsigned>(info.errorCode), static_cast<int>(info.internalErrorCode));
  return std::string(hd_error_string(info.errorCode)) + code;
}

/// Empties the error stack (most recent first, at most `limit` entries) and returns its most
/// serious entry: the first fatal one, else the first force error, else HD_SUCCESS (a leftover of
/// an earlier step is read and dropped with it). noexcept, no allocation (the servo callback
/// calls it every tick).
inline HDErrorInfo drain_hd_errors(int limit = 32) noexcept {
  HDErrorInfo worst{HD_SUCCESS, 0, HD_INVALID_HANDLE};
  for (int i = 0; i < limit; ++i) {
    const HDErrorInfo e = hdGetError();
    if (!HD_DEVICE_ERROR(e)) {
      break;
    }
    const HdErrorClass c = hd_error_class(e.errorCode);
    const HdErrorClass w = hd_error_class(worst.errorCode);
    if (w == HdErrorClass::kNone || (c == HdErrorClass::kFatal && w != HdErrorClass::kFatal)) {
      worst = e;
    }
  }
  return worst;
}

/// What the surgeon must do for a calibration still needed under `style` (one HD_CALIBRATION_*).
[[nodiscard]] inline const char* calibration_instruction(HDenum style) noexcept {
  switch (style) {
    case HD_CALIBRATION_INKWELL:
      return "not calibrated: put the stylus in the inkwell";
    case HD_CALIBRATION_AUTO:
      return "not calibrated: move the arm through its whole range once";
    case HD_CALIBRATION_ENCODER_RESET:
      return "not calibrated: hold the arm in its reset position and restart teleopd";
    default:
      return "not calibrated: run Geomagic Touch Setup / Diagnostic to calibrate the device";
  }
}

}  // namespace teleop::hal::openhaptics
