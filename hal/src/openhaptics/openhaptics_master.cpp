// OpenHaptics backend: the vendor's scheme (docs/reference.md#openhaptics-hd-api,
// docs/master-hal.md). Built against the real SDK or, in the tests, against the project's stand-in
// of the HD API (tests/hal/master/hd_standin).
#include "teleop/hal/master/openhaptics_master.hpp"

#include <HD/hd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "hd_errors.hpp"
#include "teleop/hal/master/force_shaper.hpp"
#include "teleop/hal/master/master_channel.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace teleop::hal {
namespace {

using openhaptics::calibration_instruction;
using openhaptics::drain_hd_errors;
using openhaptics::hd_error_class;
using openhaptics::hd_error_string;
using openhaptics::hd_error_text;
using openhaptics::HdErrorClass;

constexpr double kMmToM = 1e-3;

/// The style to calibrate with, from the supported mask: automatic first, then the inkwell, then
/// the encoder reset (the order the public drivers use); 0 when none is reported.
HDenum pick_calibration_style(int mask) noexcept {
  if ((mask & static_cast<int>(HD_CALIBRATION_AUTO)) != 0) {
    return HD_CALIBRATION_AUTO;
  }
  if ((mask & static_cast<int>(HD_CALIBRATION_INKWELL)) != 0) {
    return HD_CALIBRATION_INKWELL;
  }
  if ((mask & static_cast<int>(HD_CALIBRATION_ENCODER_RESET)) != 0) {
    return HD_CALIBRATION_ENCODER_RESET;
  }
  return 0;
}

class OpenHapticsMaster final : public MasterDevice {
 public:
  OpenHapticsMaster(const MasterConfig& config, Clock& clock)
      : config_(config.openhaptics),
        clock_(clock),
        rate_hz_(config.rate_hz),
        channel_(stale_age_ns_from_ms(config.stale_age_ms)),
        force_(3.3),
        shaper_(ForceLimits{0.88, config.openhaptics.force_rate_n_per_s,
                            config.openhaptics.force_stale_ms * 1e-3}) {
    if (!(config.stale_age_ms > 0.0)) {
      throw MasterError("master.stale_age_ms must be > 0 ms (e.g. 5)");
    }
    if (!(rate_hz_ >= 100.0 && rate_hz_ <= 10000.0)) {
      throw MasterError(
          "master.rate_hz must be 100..10000 Hz for the OpenHaptics servo (e.g. 1000)");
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
    // A leftover from an earlier step of this process (the stack is per process) must not be
    // taken for this initialisation's result.
    (void)drain_hd_errors();
    handle_ =
        hdInitDevice(config_.device_name.empty() ? HD_DEFAULT_DEVICE : config_.device_name.c_str());
    HDErrorInfo err = drain_hd_errors();
    if (HD_DEVICE_ERROR(err)) {
      throw MasterError(
          "OpenHaptics device '" + display_name() +
          "': failed to initialize haptic device: " + hd_error_text(err) +
          ". Check: the device name matches the one configured in Geomagic Touch Setup "
          "(master.openhaptics.device_name; \"\" = the default device), the device is plugged in "
          "and powered, the user may access its device node, and the OpenHaptics driver and "
          "licence are installed");
    }
    opened_ = true;
    read_info();
    configure_force();
    hdSetSchedulerRate(static_cast<HDulong>(std::lround(rate_hz_)));
    err = drain_hd_errors();
    if (HD_DEVICE_ERROR(err)) {
      close();
      throw MasterError("OpenHaptics device '" + display_name() + "': cannot set the servo rate " +
                        std::to_string(std::lround(rate_hz_)) +
                        " Hz (master.rate_hz): " + hd_error_text(err));
    }
    if (calibration_style_ == HD_CALIBRATION_ENCODER_RESET) {
      // Encoder-reset devices calibrate once, at start-up, in their reset position.
      hdUpdateCalibration(HD_CALIBRATION_ENCODER_RESET);
      (void)drain_hd_errors();
    }
  }

  void start() override {
    if (!opened_) {
      throw MasterError("OpenHaptics device '" + display_name() + "': start() before open()");
    }
    if (running_) {
      return;
    }
    callback_done_.store(false, std::memory_order_relaxed);
    callback_ = hdScheduleAsynchronous(&OpenHapticsMaster::servo, this, HD_MAX_SCHEDULER_PRIORITY);
    HDErrorInfo err = drain_hd_errors();
    if (HD_DEVICE_ERROR(err)) {
      throw MasterError("OpenHaptics device '" + display_name() +
                        "': cannot schedule the servo callback: " + hd_error_text(err));
    }
    hdStartScheduler();
    err = drain_hd_errors();
    if (HD_DEVICE_ERROR(err)) {
      hdUnschedule(callback_);
      (void)drain_hd_errors();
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
    // A callback that already returned HD_CALLBACK_DONE is no longer scheduled: not unscheduled.
    hdStopScheduler();
    if (!callback_done_.load(std::memory_order_acquire)) {
      hdUnschedule(callback_);
    }
    (void)drain_hd_errors();
    running_ = false;
  }

  void close() noexcept override {
    stop();
    if (opened_) {
      if (config_.disable_on_close) {
        hdDisableDevice(handle_);
      }
      (void)drain_hd_errors();
      opened_ = false;
    }
  }

  [[nodiscard]] MasterSample latest(TimeNs now_ns) const noexcept override {
    return channel_.read(now_ns);
  }

  void set_force(const teleop::Vector3& force_n) noexcept override {
    if (config_.force_enabled) {
      (void)force_.command(force_n, clock_.now_ns());
    }
  }

  bool clear_force_fault() noexcept override {
    if (!force_faulted_.load(std::memory_order_acquire)) {
      return false;
    }
    clear_request_.store(true, std::memory_order_release);
    return true;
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
    HDdouble peak = 0.0;
    HDdouble continuous = 0.0;
    hdGetDoublev(HD_NOMINAL_MAX_FORCE, &peak);
    hdGetDoublev(HD_NOMINAL_MAX_CONTINUOUS_FORCE, &continuous);
    std::array<HDdouble, 6> ws{};  // min x, y, z, max x, y, z [mm]
    hdGetDoublev(HD_USABLE_WORKSPACE_DIMENSIONS, ws.data());
    HDint styles = 0;
    hdGetIntegerv(HD_CALIBRATION_STYLE, &styles);
    if (!HD_DEVICE_ERROR(drain_hd_errors())) {
      if (peak > 0.0) {
        info_.max_force_n = peak;
      }
      if (continuous > 0.0) {
        continuous_force_n_ = continuous;
      }
      const teleop::Vector3 size((ws[3] - ws[0]) * kMmToM, (ws[4] - ws[1]) * kMmToM,
                                 (ws[5] - ws[2]) * kMmToM);
      if (size.minCoeff() > 0.0) {
        info_.workspace_m = size;
      }
      calibration_style_ = pick_calibration_style(styles);
    }
  }

  void configure_force() {
    const double peak = info_.max_force_n;
    if (config_.max_force_n > peak) {
      close();
      throw MasterError("OpenHaptics device '" + display_name() +
                        "': master.openhaptics.max_force_n " + std::to_string(config_.max_force_n) +
                        " N is above the device's peak force " + std::to_string(peak) +
                        " N (HD_NOMINAL_MAX_FORCE); allowed: 0 (the continuous rating, " +
                        std::to_string(continuous_force_n_) + " N) up to the peak");
    }
    const double clamp = config_.max_force_n > 0.0 ? config_.max_force_n : continuous_force_n_;
    force_.set_max_force_n(clamp);
    shaper_.set_max_force_n(clamp);
    if (config_.force_enabled) {
      hdEnable(HD_FORCE_OUTPUT);
    } else {
      hdDisable(HD_FORCE_OUTPUT);
    }
    const HDErrorInfo err = drain_hd_errors();
    if (HD_DEVICE_ERROR(err)) {
      close();
      throw MasterError("OpenHaptics device '" + display_name() + "': cannot " +
                        (config_.force_enabled ? "enable" : "disable") +
                        " force output: " + hd_error_text(err));
    }
  }

  static HDCallbackCode HDCALLBACK servo(void* user_data) {
    return static_cast<OpenHapticsMaster*>(user_data)->on_servo();
  }

  /// Calibration state of this tick: true when calibrated; otherwise asks the SDK to update when
  /// it can, and leaves the instruction for the surgeon in `s`.
  bool check_calibration(MasterSample& s) noexcept {
    const HDenum cal = hdCheckCalibration();
    if (cal == HD_CALIBRATION_OK) {
      return true;
    }
    if (cal == HD_CALIBRATION_NEEDS_UPDATE && calibration_style_ != 0) {
      hdUpdateCalibration(calibration_style_);  // valid from the next tick
    }
    set_error_text(s.error, calibration_instruction(calibration_style_));
    return false;
  }

  /// The force for this tick [N]; zero while not calibrated or not enabled.
  std::array<HDdouble, 3> force_for_tick(bool calibrated, TimeNs now_ns) noexcept {
    (void)force_.try_current(command_);  // wait-free: a torn read keeps last tick's command
    const double dt =
        last_tick_ns_ > 0 ? static_cast<double>(now_ns - last_tick_ns_) * 1e-9 : 1.0 / rate_hz_;
    last_tick_ns_ = now_ns;
    if (!calibrated) {
      shaper_.zero();
      return {0.0, 0.0, 0.0};
    }
    const Vec3Array f = shaper_.next(command_.newton, command_.stamp_ns, now_ns, dt);
    return {f[0], f[1], f[2]};
  }

  // Runs in the HD scheduler thread at HD_MAX_SCHEDULER_PRIORITY: no allocation, no lock, no wait.
  HDCallbackCode on_servo() noexcept {
    std::array<HDdouble, 3> pos{};
    std::array<HDdouble, 3> vel{};
    std::array<HDdouble, 16> xf{};
    std::array<HDdouble, 3> joints{};
    std::array<HDdouble, 3> gimbal{};
    HDint buttons = 0;
    MasterSample s;
    if (clear_request_.exchange(false, std::memory_order_acq_rel)) {
      shaper_.clear_fault();  // the operator's explicit re-enable (force-reset), from this tick
    }
    const bool calibrated = check_calibration(s);
    const TimeNs now = clock_.now_ns();
    hdBeginFrame(handle_);
    hdGetDoublev(HD_CURRENT_POSITION, pos.data());
    hdGetDoublev(HD_CURRENT_VELOCITY, vel.data());
    hdGetDoublev(HD_CURRENT_TRANSFORM, xf.data());
    hdGetDoublev(HD_CURRENT_JOINT_ANGLES, joints.data());
    hdGetDoublev(HD_CURRENT_GIMBAL_ANGLES, gimbal.data());
    hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
    if (config_.force_enabled) {
      const std::array<HDdouble, 3> force = force_for_tick(calibrated, now);
      hdSetDoublev(HD_CURRENT_FORCE, force.data());
    }
    hdEndFrame(handle_);

    s.timestamp_ns = now;
    s.sequence = ++sequence_;
    s.position_m = {pos[0] * kMmToM, pos[1] * kMmToM, pos[2] * kMmToM};
    s.velocity_mps = {vel[0] * kMmToM, vel[1] * kMmToM, vel[2] * kMmToM};
    teleop::Matrix3 rot;  // HD_CURRENT_TRANSFORM is column-major: element (r, c) at [4c + r]
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t r = 0; r < 3; ++r) {
        rot(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = xf[4 * c + r];
      }
    }
    s.set_orientation(teleop::Quaternion(rot).normalized());
    s.joint_angles_rad = {joints[0], joints[1], joints[2] - joints[1]};  // j3 relative to j2
    s.gimbal_angles_rad = {gimbal[0], gimbal[1], gimbal[2]};
    s.buttons = static_cast<std::uint32_t>(buttons) &
                static_cast<std::uint32_t>(HD_DEVICE_BUTTON_1 | HD_DEVICE_BUTTON_2);
    s.status = calibrated ? MasterStatus::kOk : MasterStatus::kNotCalibrated;

    // Every error of this tick, most serious first: fatal ones end the callback; force errors
    // cut the force and latch (the samples keep flowing).
    const HDErrorInfo err = drain_hd_errors();
    const HdErrorClass cls = hd_error_class(err.errorCode);
    if (cls == HdErrorClass::kForce && !shaper_.faulted()) {
      shaper_.latch_fault();
      format_error(force_error_, err, "force fault, force output off");
    }
    s.force_fault = shaper_.faulted();
    force_faulted_.store(s.force_fault, std::memory_order_release);
    if (s.force_fault && calibrated) {
      s.error = force_error_;
    }
    if (cls == HdErrorClass::kFatal) {
      s.status = MasterStatus::kError;
      format_error(s.error, err, "in servo callback");
      channel_.publish(s);
      callback_done_.store(true, std::memory_order_release);
      return HD_CALLBACK_DONE;  // the device is gone; the status stays kError
    }
    channel_.publish(s);
    return HD_CALLBACK_CONTINUE;
  }

  /// "OpenHaptics '<name>': <HD text> (HD error 0xCODE/N) <where>", truncated to fit.
  void format_error(MasterErrorText& out, const HDErrorInfo& err,
                    const char* where) const noexcept {
    // Device name and HD error string first: they are what the field engineer needs.
    const int n = std::snprintf(
        out.text, MasterErrorText::kCapacity, "OpenHaptics '%s': %s (HD error 0x%04X/%d) %s",
        name_.data(), hd_error_string(err.errorCode), static_cast<unsigned>(err.errorCode),
        static_cast<int>(err.internalErrorCode), where);
    if (n >= static_cast<int>(MasterErrorText::kCapacity)) {
      std::snprintf(out.text + MasterErrorText::kCapacity - 4, 4, "...");
    }
  }

  OpenHapticsConfig config_;
  Clock& clock_;
  double rate_hz_;
  MasterSampleChannel channel_;
  MasterForceChannel force_;  ///< control thread -> servo (clamped at the configured limit)
  ForceShaper shaper_;        ///< servo side: stale zeroing, rate limit, force-fault latch
  MasterForce command_{};     ///< the servo's copy of the last command read
  MasterErrorText force_error_{};
  MasterDeviceInfo info_;
  double continuous_force_n_{0.88};
  std::array<char, 64> name_{};
  HHD handle_{HD_INVALID_HANDLE};
  HDSchedulerHandle callback_{};
  HDenum calibration_style_{0};
  TimeNs last_tick_ns_{0};
  std::uint64_t sequence_{0};
  std::atomic<bool> callback_done_{false};
  std::atomic<bool> force_faulted_{false};  ///< servo -> control: a force fault is latched
  std::atomic<bool> clear_request_{false};  ///< control -> servo: clear it
  bool opened_{false};
  bool running_{false};
};

}  // namespace

std::unique_ptr<MasterDevice> make_openhaptics_master(const MasterConfig& config, Clock& clock) {
  return std::make_unique<OpenHapticsMaster>(config, clock);
}

}  // namespace teleop::hal
