// Test-only implementation of the HD API stand-in (see HD/hd.h and hd_standin_control.hpp).
#include <algorithm>
#include <utility>

#include "hd_standin_control.hpp"

namespace teleop::test::hd_standin {
namespace {

struct Scheduled {
  HDSchedulerCallback callback{nullptr};
  void* user_data{nullptr};
  HDSchedulerHandle handle{0};
};

struct State {
  std::vector<std::string> known{"Default Device"};
  std::vector<std::string> log;
  std::vector<HDErrorInfo> errors;
  std::vector<Scheduled> callbacks;
  Script script;
  DeviceState current;
  HDerror init_error{HD_SUCCESS};
  int init_internal{0};
  HDerror start_error{HD_SUCCESS};
  struct Raise {
    std::uint64_t tick;
    HDerror code;
    int internal;
  };
  std::vector<Raise> raises;
  std::vector<HDSchedulerHandle> finished;
  std::size_t unschedules_of_finished{0};
  int calibration_styles{HD_CALIBRATION_INKWELL};
  HDenum calibration{HD_CALIBRATION_OK};
  std::vector<HDenum> calibration_updates;
  unsigned long scheduler_rate{0};
  std::uint64_t ticks{0};
  HHD device{HD_INVALID_HANDLE};
  bool scheduler_running{false};
  bool paused{false};
  bool in_frame{false};
  bool force_enabled{false};
  unsigned priority{0};
  std::array<double, 3> force{};
  std::size_t force_writes{0};
  std::size_t out_of_frame{0};
  HDSchedulerHandle next_handle{1};
  std::string model{"PHANTOM Omni (stand-in)"};
  std::string serial{"STANDIN-0001"};
};

State& state() {
  static State s;
  return s;
}

void log_call(const char* name) {
  state().log.emplace_back(name);
}

bool is_current(HDenum name) {
  switch (name) {
    case HD_CURRENT_BUTTONS:
    case HD_CURRENT_POSITION:
    case HD_CURRENT_VELOCITY:
    case HD_CURRENT_TRANSFORM:
    case HD_CURRENT_JOINT_ANGLES:
    case HD_CURRENT_GIMBAL_ANGLES:
    case HD_CURRENT_FORCE:
      return true;
    default:
      return false;
  }
}

}  // namespace

void reset() {
  state() = State{};
}
void set_known_devices(std::vector<std::string> names) {
  state().known = std::move(names);
}
void fail_init(HDerror code, int internal_code) {
  state().init_error = code;
  state().init_internal = internal_code;
}
void fail_start_scheduler(HDerror code) {
  state().start_error = code;
}
void fail_comm_at_tick(std::uint64_t tick, int internal_code) {
  raise_at_tick(tick, HD_COMM_ERROR, internal_code);
}
void raise_at_tick(std::uint64_t tick, HDerror code, int internal_code) {
  state().raises.push_back(State::Raise{tick, code, internal_code});
}
void push_error(HDerror code, int internal_code) {
  state().errors.push_back(HDErrorInfo{code, internal_code, state().device});
}
std::size_t pending_errors() {
  return state().errors.size();
}
void set_calibration_styles(int mask) {
  state().calibration_styles = mask;
}
void set_calibration(HDenum cal) {
  state().calibration = cal;
}
void put_in_inkwell() {
  if (state().calibration == HD_CALIBRATION_NEEDS_MANUAL_INPUT) {
    state().calibration = HD_CALIBRATION_NEEDS_UPDATE;
  }
}
const std::vector<HDenum>& calibration_updates() {
  return state().calibration_updates;
}
unsigned long scheduler_rate() {
  return state().scheduler_rate;
}
std::size_t unschedules_of_finished() {
  return state().unschedules_of_finished;
}
void set_script(Script script) {
  state().script = std::move(script);
}
void pause_scheduler(bool paused) {
  state().paused = paused;
}

std::size_t tick(std::size_t n) {
  State& s = state();
  std::size_t invoked = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.scheduler_running || s.paused) {
      continue;
    }
    if (s.script) {
      s.current = s.script(s.ticks);
    }
    if (s.calibration != HD_CALIBRATION_OK) {
      // An uncalibrated Omni: encoders not referenced, the position of the zero pose.
      s.current.joints_rad = {0.0, 0.0, 0.0};
      s.current.position_mm = {0.0, -110.0, -35.0};
      s.current.transform[12] = 0.0;
      s.current.transform[13] = -110.0;
      s.current.transform[14] = -35.0;
    }
    std::vector<Scheduled> keep;
    for (const Scheduled& c : s.callbacks) {
      ++invoked;
      if (c.callback(c.user_data) == HD_CALLBACK_CONTINUE) {
        keep.push_back(c);
      } else {
        s.finished.push_back(c.handle);
      }
    }
    s.callbacks = std::move(keep);
    ++s.ticks;
  }
  return invoked;
}

const std::vector<std::string>& calls() {
  return state().log;
}
unsigned last_priority() {
  return state().priority;
}
std::array<double, 3> last_force() {
  return state().force;
}
std::size_t force_writes() {
  return state().force_writes;
}
bool force_output_enabled() {
  return state().force_enabled;
}
std::size_t out_of_frame_accesses() {
  return state().out_of_frame;
}
std::size_t scheduled_callbacks() {
  return state().callbacks.size();
}
bool device_open() {
  return state().device != HD_INVALID_HANDLE;
}

}  // namespace teleop::test::hd_standin

using teleop::test::hd_standin::DeviceState;
namespace sb = teleop::test::hd_standin;

extern "C" {

HHD hdInitDevice(HDstring config_name) {
  sb::log_call("hdInitDevice");
  sb::State& s = sb::state();
  const std::string name = config_name == nullptr ? s.known.front() : std::string(config_name);
  if (s.init_error != HD_SUCCESS) {
    sb::push_error(s.init_error, s.init_internal);
    return HD_INVALID_HANDLE;
  }
  if (std::find(s.known.begin(), s.known.end(), name) == s.known.end()) {
    sb::push_error(HD_DEVICE_FAULT, 0x1);
    return HD_INVALID_HANDLE;
  }
  if (s.device != HD_INVALID_HANDLE) {
    sb::push_error(HD_DEVICE_ALREADY_INITIATED, 0);
    return HD_INVALID_HANDLE;
  }
  s.device = 1;
  return s.device;
}

void hdDisableDevice(HHD /*hhd*/) {
  sb::log_call("hdDisableDevice");
  sb::state().device = HD_INVALID_HANDLE;
}

void hdEnable(HDenum cap) {
  sb::log_call("hdEnable");
  if (cap == HD_FORCE_OUTPUT) {
    sb::state().force_enabled = true;
  }
}

void hdDisable(HDenum cap) {
  sb::log_call("hdDisable");
  if (cap == HD_FORCE_OUTPUT) {
    sb::state().force_enabled = false;
  }
}

void hdStartScheduler(void) {
  sb::log_call("hdStartScheduler");
  sb::State& s = sb::state();
  if (s.start_error != HD_SUCCESS) {
    sb::push_error(s.start_error, 0);
    return;
  }
  s.scheduler_running = true;
}

void hdStopScheduler(void) {
  sb::log_call("hdStopScheduler");
  sb::state().scheduler_running = false;
}

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* user_data,
                                         HDushort priority) {
  sb::log_call("hdScheduleAsynchronous");
  sb::State& s = sb::state();
  s.priority = priority;
  const HDSchedulerHandle h = s.next_handle++;
  s.callbacks.push_back(sb::Scheduled{callback, user_data, h});
  return h;
}

void hdSetSchedulerRate(HDulong rate_hz) {
  sb::log_call("hdSetSchedulerRate");
  sb::state().scheduler_rate = rate_hz;
}

void hdUnschedule(HDSchedulerHandle handle) {
  sb::log_call("hdUnschedule");
  sb::State& s = sb::state();
  if (std::find(s.finished.begin(), s.finished.end(), handle) != s.finished.end()) {
    ++s.unschedules_of_finished;
    sb::push_error(HD_INVALID_VALUE, 0);
    return;
  }
  auto& cbs = s.callbacks;
  cbs.erase(std::remove_if(cbs.begin(), cbs.end(),
                           [handle](const sb::Scheduled& c) { return c.handle == handle; }),
            cbs.end());
}

void hdBeginFrame(HHD /*hhd*/) {
  sb::log_call("hdBeginFrame");
  sb::state().in_frame = true;
}

void hdEndFrame(HHD /*hhd*/) {
  sb::log_call("hdEndFrame");
  sb::State& s = sb::state();
  s.in_frame = false;
  for (auto it = s.raises.begin(); it != s.raises.end();) {
    if (it->tick == s.ticks) {
      sb::push_error(it->code, it->internal);
      it = s.raises.erase(it);
    } else {
      ++it;
    }
  }
}

void hdGetDoublev(HDenum name, HDdouble* value) {
  sb::State& s = sb::state();
  if (sb::is_current(name) && !s.in_frame) {
    ++s.out_of_frame;
  }
  const DeviceState& d = s.current;
  switch (name) {
    case HD_CURRENT_POSITION:
      std::copy(d.position_mm.begin(), d.position_mm.end(), value);
      break;
    case HD_CURRENT_VELOCITY:
      std::copy(d.velocity_mmps.begin(), d.velocity_mmps.end(), value);
      break;
    case HD_CURRENT_TRANSFORM:
      std::copy(d.transform.begin(), d.transform.end(), value);
      break;
    case HD_CURRENT_JOINT_ANGLES:
      std::copy(d.joints_rad.begin(), d.joints_rad.end(), value);
      break;
    case HD_CURRENT_GIMBAL_ANGLES:
      std::copy(d.gimbal_rad.begin(), d.gimbal_rad.end(), value);
      break;
    case HD_NOMINAL_MAX_FORCE:
      value[0] = 3.3;  // Phantom Omni peak force [N]
      break;
    case HD_NOMINAL_MAX_CONTINUOUS_FORCE:
      value[0] = 0.88;  // its continuous rating [N]
      break;
    case HD_USABLE_WORKSPACE_DIMENSIONS: {
      const double ws[6] = {-80.0, -60.0, -35.0, 80.0, 60.0, 35.0};
      std::copy(ws, ws + 6, value);
      break;
    }
    default:
      sb::push_error(HD_INVALID_INPUT_TYPE, 0);
  }
}

void hdGetIntegerv(HDenum name, HDint* value) {
  sb::State& s = sb::state();
  if (sb::is_current(name) && !s.in_frame) {
    ++s.out_of_frame;
  }
  if (name == HD_CURRENT_BUTTONS) {
    *value = s.current.buttons;
  } else if (name == HD_CALIBRATION_STYLE) {
    *value = s.calibration_styles;
  } else if (name == HD_UPDATE_RATE) {
    *value = s.scheduler_rate != 0 ? static_cast<int>(s.scheduler_rate) : 1000;
  } else {
    sb::push_error(HD_INVALID_INPUT_TYPE, 0);
  }
}

void hdSetDoublev(HDenum name, const HDdouble* value) {
  sb::State& s = sb::state();
  if (sb::is_current(name) && !s.in_frame) {
    ++s.out_of_frame;
  }
  if (name == HD_CURRENT_FORCE) {
    s.force = {value[0], value[1], value[2]};
    ++s.force_writes;
  } else {
    sb::push_error(HD_INVALID_INPUT_TYPE, 0);
  }
}

HDstring hdGetString(HDenum name) {
  sb::State& s = sb::state();
  if (name == HD_DEVICE_MODEL_TYPE) {
    return s.model.c_str();
  }
  if (name == HD_DEVICE_SERIAL_NUMBER) {
    return s.serial.c_str();
  }
  sb::push_error(HD_INVALID_INPUT_TYPE, 0);
  return nullptr;
}

HDErrorInfo hdGetError(void) {
  sb::State& s = sb::state();
  if (s.errors.empty()) {
    return HDErrorInfo{HD_SUCCESS, 0, s.device};
  }
  const HDErrorInfo e = s.errors.back();
  s.errors.pop_back();
  return e;
}

HDstring hdGetErrorString(HDerror code) {
  switch (code) {
    case HD_SUCCESS:
      return "No error";
    case HD_COMM_ERROR:
      return "Communication error (stand-in)";
    case HD_DEVICE_FAULT:
      return "Device fault: device not found (stand-in)";
    case HD_INVALID_INPUT_TYPE:
      return "Invalid input type (stand-in)";
    case HD_WARM_MOTORS:
      return "Warm motors (stand-in)";
    case HD_EXCEEDED_MAX_FORCE:
      return "Exceeded max force (stand-in)";
    case HD_EXCEEDED_MAX_VELOCITY:
      return "Exceeded max velocity (stand-in)";
    case HD_FORCE_ERROR:
      return "Force error (stand-in)";
    case HD_SCHEDULER_FULL:
      return "Scheduler full (stand-in)";
    default:
      return nullptr;  // the SDK has no text for some codes (e.g. HD_INVALID_LICENSE)
  }
}

HDenum hdCheckCalibration(void) {
  sb::log_call("hdCheckCalibration");
  return sb::state().calibration;
}

void hdUpdateCalibration(HDenum style) {
  sb::log_call("hdUpdateCalibration");
  sb::State& s = sb::state();
  s.calibration_updates.push_back(style);
  if ((static_cast<int>(style) & s.calibration_styles) == 0) {
    sb::push_error(HD_INVALID_VALUE, 0);
    return;
  }
  if (s.calibration == HD_CALIBRATION_NEEDS_UPDATE ||
      (style == HD_CALIBRATION_ENCODER_RESET &&
       s.calibration == HD_CALIBRATION_NEEDS_MANUAL_INPUT)) {
    s.calibration = HD_CALIBRATION_OK;
  }
}

}  // extern "C"
