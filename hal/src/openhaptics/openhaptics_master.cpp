// OpenHaptics backend: the vendor's scheme (docs/reference.md#openhaptics-hd-api). Built against
// the real SDK or, in the tests, against the project's stand-in of the HD API
// (tests/hal/master/hd_standin).
#include "teleop/hal/master/openhaptics_master.hpp"

#include <HD/hd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

#include "teleop/hal/master/master_channel.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace teleop::hal {
namespace {

constexpr double kMmToM = 1e-3;

std::string hd_error_text(const HDErrorInfo& info) {
  const char* text = hdGetErrorString(info.errorCode);
  char code[64];
  std::snprintf(code, sizeof code, " (HD error 0x%04X, internal %d)",
                static_cast<unsigned>(info.errorCode), static_cast<int>(info.internalErrorCode));
  return std::string(text != nullptr ? text : "unknown HD error") + code;
}

class OpenHapticsMaster final : public MasterDevice {
 public:
  OpenHapticsMaster(const MasterConfig& config, Clock& clock)
      : config_(config.openhaptics),
        clock_(clock),
        channel_(stale_age_ns_from_ms(config.stale_age_ms)),
        force_(config.openhaptics.max_force_n > 0.0 ? config.openhaptics.max_force_n : 3.3) {
    if (!(config.stale_age_ms > 0.0)) {
      throw MasterError("master.stale_age_ms must be > 0 ms (e.g. 5)");
    }
    const std::string& name = display_name();
    std::snprintf(name_.data(), name_.size(), "%s", name.c_str());
    info_.model = "OpenHaptics device";
  }
  ~OpenHapticsMaster() override { close(); }
  OpenHapticsMaster(const OpenHapticsMaster&) = delete;
  OpenHapticsMaster& operator=(const OpenHapticsMaster&) = delete;
  OpenHapticsMaster(OpenHapticsMaster&&) = delete;
  OpenHapticsMaster& operator=(OpenHapticsMaster&&) = delete;

  void open() override {
    if (opened_) {
      return;
    }
    handle_ =
        hdInitDevice(config_.device_name.empty() ? HD_DEFAULT_DEVICE : config_.device_name.c_str());
    HDErrorInfo err = hdGetError();
    if (HD_DEVICE_ERROR(err)) {
      throw MasterError(
          "OpenHaptics device '" + display_name() +
          "': failed to initialize haptic device: " + hd_error_text(err) +
          ". Check: the device name matches the one configured in Geomagic Touch Setup "
          "(master.openhaptics.device_name), the device is plugged in and powered, the user may "
          "access its device node, and the OpenHaptics driver and licence are installed");
    }
    opened_ = true;
    read_info();
    if (config_.force_enabled) {
      hdEnable(HD_FORCE_OUTPUT);
    } else {
      hdDisable(HD_FORCE_OUTPUT);
    }
    err = hdGetError();
    if (HD_DEVICE_ERROR(err)) {
      close();
      throw MasterError("OpenHaptics device '" + display_name() + "': cannot " +
                        (config_.force_enabled ? "enable" : "disable") +
                        " force output: " + hd_error_text(err));
    }
  }

  void start() override {
    if (!opened_) {
      throw MasterError("OpenHaptics device '" + display_name() + "': start() before open()");
    }
    if (running_) {
      return;
    }
    callback_ = hdScheduleAsynchronous(&OpenHapticsMaster::servo, this, HD_MAX_SCHEDULER_PRIORITY);
    HDErrorInfo err = hdGetError();
    if (HD_DEVICE_ERROR(err)) {
      throw MasterError("OpenHaptics device '" + display_name() +
                        "': cannot schedule the servo callback: " + hd_error_text(err));
    }
    hdStartScheduler();
    err = hdGetError();
    if (HD_DEVICE_ERROR(err)) {
      hdUnschedule(callback_);
      throw MasterError("OpenHaptics device '" + display_name() +
                        "': failed to start the scheduler: " + hd_error_text(err) +
                        ". Another program may hold the device, or it was lost after setup");
    }
    running_ = true;
  }

  void stop() noexcept override {
    if (!running_) {
      return;
    }
    // Vendor order: stop the scheduler, then unschedule the callback (then disable in close()).
    hdStopScheduler();
    hdUnschedule(callback_);
    running_ = false;
  }

  void close() noexcept override {
    stop();
    if (opened_) {
      hdDisableDevice(handle_);
      opened_ = false;
    }
  }

  [[nodiscard]] MasterSample latest(TimeNs now_ns) const noexcept override {
    return channel_.read(now_ns);
  }

  void set_force(const control::Vector3& force_n) noexcept override {
    if (config_.force_enabled) {
      (void)force_.command(force_n);
    }
  }

  [[nodiscard]] const MasterDeviceInfo& info() const noexcept override { return info_; }

 private:
  [[nodiscard]] std::string display_name() const {
    return config_.device_name.empty() ? std::string("default device") : config_.device_name;
  }

  void read_info() {
    const char* model = hdGetString(HD_DEVICE_MODEL_TYPE);
    const char* serial = hdGetString(HD_DEVICE_SERIAL_NUMBER);
    info_.model = model != nullptr ? model : "OpenHaptics device";
    info_.serial = serial != nullptr ? serial : "";
    HDdouble max_force = 0.0;
    hdGetDoublev(HD_NOMINAL_MAX_FORCE, &max_force);
    std::array<HDdouble, 6> ws{};  // min x, y, z, max x, y, z [mm]
    hdGetDoublev(HD_USABLE_WORKSPACE_DIMENSIONS, ws.data());
    const HDErrorInfo err = hdGetError();
    if (!HD_DEVICE_ERROR(err)) {
      if (max_force > 0.0) {
        info_.max_force_n = max_force;
      }
      const control::Vector3 size((ws[3] - ws[0]) * kMmToM, (ws[4] - ws[1]) * kMmToM,
                                  (ws[5] - ws[2]) * kMmToM);
      if (size.minCoeff() > 0.0) {
        info_.workspace_m = size;
      }
    }
    if (!(config_.max_force_n > 0.0)) {
      force_.set_max_force_n(info_.max_force_n);
    }
  }

  static HDCallbackCode HDCALLBACK servo(void* user_data) {
    return static_cast<OpenHapticsMaster*>(user_data)->on_servo();
  }

  // Runs in the HD scheduler thread at HD_MAX_SCHEDULER_PRIORITY: no allocation, no lock.
  HDCallbackCode on_servo() noexcept {
    std::array<HDdouble, 3> pos{};
    std::array<HDdouble, 3> vel{};
    std::array<HDdouble, 16> xf{};
    std::array<HDdouble, 3> joints{};
    std::array<HDdouble, 3> gimbal{};
    HDint buttons = 0;
    hdBeginFrame(handle_);
    hdGetDoublev(HD_CURRENT_POSITION, pos.data());
    hdGetDoublev(HD_CURRENT_VELOCITY, vel.data());
    hdGetDoublev(HD_CURRENT_TRANSFORM, xf.data());
    hdGetDoublev(HD_CURRENT_JOINT_ANGLES, joints.data());
    hdGetDoublev(HD_CURRENT_GIMBAL_ANGLES, gimbal.data());
    hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
    if (config_.force_enabled) {
      const Vec3Array f = force_.current();
      const std::array<HDdouble, 3> force{f[0], f[1], f[2]};
      hdSetDoublev(HD_CURRENT_FORCE, force.data());
    }
    hdEndFrame(handle_);

    MasterSample s;
    s.timestamp_ns = clock_.now_ns();
    s.sequence = ++sequence_;
    s.position_m = {pos[0] * kMmToM, pos[1] * kMmToM, pos[2] * kMmToM};
    s.velocity_mps = {vel[0] * kMmToM, vel[1] * kMmToM, vel[2] * kMmToM};
    control::Matrix3 rot;  // HD_CURRENT_TRANSFORM is column-major: element (r, c) at [4c + r]
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t r = 0; r < 3; ++r) {
        rot(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = xf[4 * c + r];
      }
    }
    s.set_orientation(control::Quaternion(rot).normalized());
    s.joint_angles_rad = {joints[0], joints[1], joints[2] - joints[1]};  // j3 relative to j2
    s.gimbal_angles_rad = {gimbal[0], gimbal[1], gimbal[2]};
    s.buttons = static_cast<std::uint32_t>(buttons);
    s.status = MasterStatus::kOk;

    const HDErrorInfo err = hdGetError();
    if (HD_DEVICE_ERROR(err)) {
      const char* text = hdGetErrorString(err.errorCode);
      s.status = MasterStatus::kError;
      // Device name and HD error string first: they are what the field engineer needs.
      const int n = std::snprintf(s.error.text, MasterErrorText::kCapacity,
                                  "OpenHaptics '%s': %s (HD error 0x%04X/%d) in servo callback",
                                  name_.data(), text != nullptr ? text : "unknown HD error",
                                  static_cast<unsigned>(err.errorCode),
                                  static_cast<int>(err.internalErrorCode));
      if (n >= static_cast<int>(MasterErrorText::kCapacity)) {
        std::snprintf(s.error.text + MasterErrorText::kCapacity - 4, 4, "...");
      }
      channel_.publish(s);
      return HD_CALLBACK_DONE;  // the device is gone; the status stays kError
    }
    channel_.publish(s);
    return HD_CALLBACK_CONTINUE;
  }

  OpenHapticsConfig config_;
  Clock& clock_;
  MasterSampleChannel channel_;
  MasterForceChannel force_;
  MasterDeviceInfo info_;
  std::array<char, 64> name_{};
  HHD handle_{HD_INVALID_HANDLE};
  HDSchedulerHandle callback_{};
  std::uint64_t sequence_{0};
  bool opened_{false};
  bool running_{false};
};

}  // namespace

std::unique_ptr<MasterDevice> make_openhaptics_master(const MasterConfig& config, Clock& clock) {
  return std::make_unique<OpenHapticsMaster>(config, clock);
}

}  // namespace teleop::hal
