#pragma once
// Test helper: the loop's end of the control interface (commands in through a CommandChannel,
// status out), with a tiny state machine: engage only from ready, disengage (the stop lane) to
// ready, set-scale stores k, a fixture change is applied to the snapshot's fixtures (refused while
// following or with 8 regions in use), a fault-reset is acknowledged after reset_delay().
#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "teleop/daemon/exchange/command_channel.hpp"
#include "teleop/daemon/exchange/control_command.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"
#include "teleop/hal/core/seqlock.hpp"

namespace teleop::daemon {

// The loop's end of the interface: consumes commands, runs a tiny state machine, publishes status.
class FakeLoop {
 public:
  /// What the fake does with a command.
  enum class Mode : std::uint8_t {
    kAck,           ///< take it, apply it, acknowledge it
    kTakeSilently,  ///< take it, never acknowledge it
    kIgnore,        ///< never take it (a stalled loop)
  };
  using Clock = std::chrono::steady_clock;

  explicit FakeLoop(bool ack = true) : FakeLoop(ack ? Mode::kAck : Mode::kTakeSilently) {}
  /// `scale_k`: the motion scale the fake reports until a set-scale (per axis x, y, z).
  explicit FakeLoop(Mode mode, const std::array<double, 3>& scale_k = {1.0, 1.0, 1.0})
      : mode_(mode) {
    commands_.set_accepting(true);
    snapshot_.state = DaemonState::kReady;
    snapshot_.scale_k = scale_k;
    snapshot_.loop.cycles = 1234;
    snapshot_.loop.overruns = 2;
    snapshot_.loop.compute = {35.0, 80.5, 120.25};
    snapshot_.tracking_error_rms_m = 1.5e-4;
    snapshot_.hand_error_rms_m = 2.5e-4;
    snapshot_.drive_count = 6;
    for (std::uint8_t i = 0; i < 6; ++i) {
      auto& d = snapshot_.drives[i];
      d.node_id = static_cast<std::uint8_t>(i + 1);
      d.bus = i < 3 ? 0 : 1;
      d.enabled = true;
      d.statusword = 0x0237;
      copy_fixed_text(d.state, "operation enabled");
      d.position = 0.1 * i;
    }
    snapshot_.bus_count = 2;
    copy_fixed_text(snapshot_.buses[0].name, "can0");
    snapshot_.buses[0].load_percent = 52.5;
    copy_fixed_text(snapshot_.buses[1].name, "can1");
    snapshot_.buses[1].load_percent = 51.0;
    status_.store(snapshot_);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeLoop() {
    done_ = true;
    thread_.join();
  }
  CommandChannel& commands() { return commands_; }
  /// What it does with the next commands.
  void set_mode(Mode mode) { mode_ = mode; }
  /// The loop stops or starts taking commands (as during a start-up or a fault reset); queued
  /// commands are dropped.
  void set_accepting(bool accepting) { accepting_request_ = accepting ? 1 : 0; }
  /// The state the fake reports.
  void set_state(DaemonState state) { state_request_ = static_cast<int>(state); }
  /// How long a taken fault-reset runs before its acknowledgement.
  void set_reset_delay(std::chrono::milliseconds d) {
    reset_delay_ms_ = static_cast<int>(d.count());
  }
  /// Stop requests acted on so far, and when the last one was acted on.
  std::uint64_t stops_acted() const { return stop_acted_.load(); }
  Clock::time_point last_stop_at() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_stop_at_;
  }
  const hal::Seqlock<StatusSnapshot>& status() const { return status_; }
  int received() const { return received_.load(); }
  double last_value() const { return last_value_.load(); }
  /// The last command received (a copy).
  ControlCommand last_command() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_command_;
  }

 private:
  void run() {
    while (!done_) {
      if (const int a = accepting_request_.exchange(-1); a >= 0) {
        commands_.set_accepting(a == 1);
      }
      if (const int st = state_request_.exchange(-1); st >= 0) {
        snapshot_.state = static_cast<DaemonState>(st);
      }
      if (const std::uint64_t stops = commands_.stop_requests(); stops > snapshot_.stop_ack) {
        snapshot_.state =
            snapshot_.state == DaemonState::kFollowing ? DaemonState::kReady : snapshot_.state;
        snapshot_.stop_ack = stops;
        stop_acted_ = stops;
        const std::lock_guard<std::mutex> lock(mutex_);
        last_stop_at_ = Clock::now();
      }
      if (pending_reset_id_ != 0 && Clock::now() >= reset_done_at_) {
        snapshot_.state = DaemonState::kReady;
        snapshot_.command_ack_id = pending_reset_id_;
        snapshot_.command_ack_result = CommandResult::kOk;
        copy_fixed_text(snapshot_.command_ack_message, "");
        pending_reset_id_ = 0;
      }
      ControlCommand c;
      while (mode_.load() != Mode::kIgnore && commands_.take(c)) {
        {
          const std::lock_guard<std::mutex> lock(mutex_);
          last_command_ = c;
        }
        received_.fetch_add(1);
        last_value_ = c.value;
        if (mode_.load() == Mode::kTakeSilently) {
          continue;
        }
        if (c.type == CommandType::kFaultReset && reset_delay_ms_.load() > 0) {
          pending_reset_id_ = c.id;
          reset_done_at_ = Clock::now() + std::chrono::milliseconds(reset_delay_ms_.load());
          continue;
        }
        CommandResult result = CommandResult::kOk;
        const char* why = "";
        if (c.type == CommandType::kEngage) {
          if (snapshot_.state == DaemonState::kReady) {
            snapshot_.state = DaemonState::kFollowing;
          } else {
            result = CommandResult::kRejected;
            why = "engage needs state ready";
          }
        } else if (c.type == CommandType::kDisengage) {
          snapshot_.state = DaemonState::kReady;
        } else if (c.type == CommandType::kSetScale) {
          snapshot_.scale_k = {c.value, c.value, c.value};
        } else if (c.type == CommandType::kFixture) {
          why = apply(c.fixture, result);
        }
        snapshot_.command_ack_id = c.id;
        snapshot_.command_ack_result = result;
        copy_fixed_text(snapshot_.command_ack_message, why);
      }
      snapshot_.loop.cycles += 1;
      status_.store(snapshot_);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  /// The fixture change on the snapshot; why it was refused ("" when applied).
  const char* apply(const FixtureChange& change, CommandResult& result) {
    FixtureStatus& f = snapshot_.fixtures;
    if (snapshot_.state == DaemonState::kFollowing) {
      result = CommandResult::kRejected;
      return "fixture changes need the clutch out";
    }
    switch (change.kind) {
      case FixtureChangeKind::kSetAxis:
        f.axis = change.axis;
        break;
      case FixtureChangeKind::kAddRegion:
        if (f.region_count >= f.regions.size()) {
          result = CommandResult::kRejected;
          return "all 8 regions are in use; clear them first";
        }
        f.regions.at(f.region_count++) = change.region;
        break;
      case FixtureChangeKind::kClearAxis:
        f.axis = AxisSpec{};
        break;
      case FixtureChangeKind::kClearRegions:
        f.region_count = 0;
        break;
      case FixtureChangeKind::kClearAll:
        f.axis = AxisSpec{};
        f.region_count = 0;
        break;
    }
    return "";
  }
  std::atomic<Mode> mode_;
  std::atomic<int> accepting_request_{-1};
  std::atomic<int> state_request_{-1};
  std::atomic<int> reset_delay_ms_{0};
  std::uint64_t pending_reset_id_{0};
  Clock::time_point reset_done_at_{};
  std::atomic<std::uint64_t> stop_acted_{0};
  Clock::time_point last_stop_at_{};
  CommandChannel commands_;
  hal::Seqlock<StatusSnapshot> status_;
  StatusSnapshot snapshot_;
  std::atomic<bool> done_{false};
  std::atomic<int> received_{0};
  std::atomic<double> last_value_{0.0};
  mutable std::mutex mutex_;
  ControlCommand last_command_{};
  std::thread thread_;
};

}  // namespace teleop::daemon
