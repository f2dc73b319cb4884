#pragma once
// A TeleopApp on a SimClock with the default configuration (or a variant): start it, run it for
// some simulated time, and look at every cycle through a recording telemetry sink. Actions at
// chosen times (fault injection) run from a SimClock advance hook.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "teleop/daemon/app/teleop_app.hpp"
#include "teleop/daemon/config/config_loader.hpp"

namespace teleop::daemon::test {

/// Keeps every record (memory reserved up front).
class RecordingSink final : public TelemetrySink {
 public:
  RecordingSink() { records.reserve(200'000); }
  void push(const TelemetryRecord& r) noexcept override {
    if (records.size() < records.capacity()) {
      records.push_back(r);
    }
  }
  std::vector<TelemetryRecord> records;
};

/// The default configuration from the source tree.
inline DaemonConfig default_config() {
  return load_config(std::string(TELEOP_SOURCE_DIR) + "/config/teleopd.yaml");
}

/// App + clock + events + sink, with timed actions.
class AppRig {
 public:
  explicit AppRig(DaemonConfig cfg) : cfg_(std::move(cfg)), clock_(1'000'000'000) {
    app_ = std::make_unique<TeleopApp>(cfg_, clock_, events_);
    app_->set_telemetry_sink(&sink_);
    EXPECT_TRUE(clock_.add_advance_hook(&AppRig::hook, this));
  }
  ~AppRig() { clock_.remove_advance_hooks(this); }
  AppRig(const AppRig&) = delete;
  AppRig& operator=(const AppRig&) = delete;

  /// Starts the app (configure + enable); the run's t = 0 is the first cycle after this.
  void start() {
    app_->start();
    t0_ns_ = clock_.now_ns();
  }
  /// Runs `seconds` of loop time.
  void run(double seconds) { app_->run(stop_, seconds); }
  /// Runs `action` once when the run time reaches `t_s` (seconds after start()).
  void at(double t_s, std::function<void()> action) {
    actions_.push_back({t0_ns_ + static_cast<hal::TimeNs>(t_s * 1e9), std::move(action), false});
  }
  /// Loop time [s] after start() of a record.
  [[nodiscard]] double t_of(const TelemetryRecord& r) const {
    return static_cast<double>(r.t_ns - t0_ns_) * 1e-9;
  }
  /// First record at or after `t_s` in state `state`, or nullptr.
  [[nodiscard]] const TelemetryRecord* first_in(DaemonState state, double t_s = 0.0) const {
    for (const auto& r : sink_.records) {
      if (t_of(r) >= t_s && r.state == state) {
        return &r;
      }
    }
    return nullptr;
  }

  TeleopApp& app() { return *app_; }
  hal::SimClock& clock() { return clock_; }
  EventQueue& events() { return events_; }
  RecordingSink& sink() { return sink_; }
  const DaemonConfig& cfg() const { return cfg_; }
  std::atomic<bool>& stop_flag() { return stop_; }

 private:
  struct Action {
    hal::TimeNs at_ns;
    std::function<void()> fn;
    bool done;
  };
  static void hook(void* self, hal::TimeNs now_ns) {
    auto* rig = static_cast<AppRig*>(self);
    for (Action& a : rig->actions_) {
      if (!a.done && now_ns >= a.at_ns) {
        a.done = true;
        a.fn();
      }
    }
  }
  DaemonConfig cfg_;
  hal::SimClock clock_;
  EventQueue events_;
  RecordingSink sink_;
  std::unique_ptr<TeleopApp> app_;
  std::vector<Action> actions_;
  std::atomic<bool> stop_{false};
  hal::TimeNs t0_ns_{0};
};

}  // namespace teleop::daemon::test
