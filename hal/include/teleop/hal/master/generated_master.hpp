#pragma once
// Common machinery of the generated backends (mock, replay): a producer that runs in its own
// thread at a fixed rate on the Clock, or is stepped deterministically (step_to, SimClock hook).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_channel.hpp"
#include "teleop/hal/master/master_config.hpp"
#include "teleop/hal/master/master_device.hpp"

namespace teleop::hal {

/// Base of the mock and replay backends. Subclasses implement produce(); this class owns the
/// sample channel, the force channel, the producer thread and the stepping logic.
class GeneratedMaster : public MasterDevice {
 public:
  /// `rate_hz` [Hz] production rate, `stale_age_ms` [ms], `drive` how it advances; `clock` must
  /// outlive the device. Throws MasterError on a bad rate / age or kSimClock without a SimClock.
  GeneratedMaster(Clock& clock, double rate_hz, double stale_age_ms, ProducerDrive drive);

  /// The constructor's rules on the rate and the stale age (fields "rate_hz", "stale_age_ms" of
  /// MasterConfig); empty = ok. The sim_clock drive's need of a SimClock is checked at
  /// construction only (it depends on the clock, not on the configuration).
  static std::vector<teleop::FieldIssue> validate(double rate_hz, double stale_age_ms);
  ~GeneratedMaster() override;
  GeneratedMaster(const GeneratedMaster&) = delete;
  GeneratedMaster& operator=(const GeneratedMaster&) = delete;
  GeneratedMaster(GeneratedMaster&&) = delete;
  GeneratedMaster& operator=(GeneratedMaster&&) = delete;

  /// Starts at the clock's current time (t = 0 of the scenario / recording) and produces the
  /// first sample at once, or, with set_origin_at_first_poll(), waits for the first poll() to
  /// set t = 0. Throws MasterError when not opened, already running, or the thread fails.
  void start() override;
  void stop() noexcept override;
  /// The first poll() after a start() with the origin at the first poll sets t = 0 to `now_ns`
  /// and produces the first sample. Then with drive kStepped: step_to(now_ns); otherwise
  /// nothing (the thread or SimClock hook produces).
  void poll(TimeNs now_ns) noexcept override;
  [[nodiscard]] MasterSample latest(TimeNs now_ns) const noexcept override;
  void set_force(const teleop::Vector3& force_n) noexcept override;

  /// Produces every sample due up to `now_ns` (stepped and sim_clock drives; harmless in thread
  /// mode from the producer itself only); nothing while t = 0 waits for the first poll().
  /// Real-time safe: no allocation, no lock.
  void step_to(TimeNs now_ns) noexcept;

  /// The drive actually used (kAuto resolved).
  [[nodiscard]] ProducerDrive drive() const noexcept { return drive_; }
  /// Last commanded (clamped) force [N].
  [[nodiscard]] teleop::Vector3 commanded_force() const noexcept;

  /// Keeps the next `capacity` forces set_force() stores (clamped, a non-finite command as the
  /// zero it became), each stamped with the clock's time of the call; 0 (the default) records
  /// nothing. Clears what was recorded. Allocates: call before start(); throws MasterError while
  /// running. set_force() then appends without allocating; commands past the capacity are
  /// counted in forces_not_recorded(), not kept.
  void record_forces(std::size_t capacity);
  /// The recorded forces, oldest first. Not synchronised with set_force(): read it from the
  /// thread that commands the force, or after stop() (tests on simulated time).
  [[nodiscard]] const std::vector<MasterForce>& forces() const noexcept { return forces_; }
  /// Commands set_force() received while the history was full.
  [[nodiscard]] std::uint64_t forces_not_recorded() const noexcept {
    return forces_not_recorded_.load(std::memory_order_relaxed);
  }
  /// Non-finite commands set_force() received (each was replaced by zero force) since
  /// construction.
  [[nodiscard]] std::uint64_t non_finite_forces() const noexcept {
    return non_finite_forces_.load(std::memory_order_relaxed);
  }
  /// Number of samples produced since start().
  [[nodiscard]] std::uint64_t produced() const noexcept { return channel_.published(); }
  /// Production period [ns].
  [[nodiscard]] TimeNs period_ns() const noexcept { return period_ns_; }

 protected:
  /// Fills `out` (everything except sequence) for time `t_ns` since start; `stamp_ns` is the
  /// absolute grid time. Returns false to publish nothing at this tick. Real-time safe.
  virtual bool produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept = 0;
  /// Called by start() before the first sample (reset generator state). May throw MasterError.
  virtual void on_start() {}
  /// Whether the next start() leaves t = 0 to the first poll() (true) or sets it at start()
  /// (false, the default). Set by subclasses before start().
  void set_origin_at_first_poll(bool at_first_poll) noexcept {
    origin_at_first_poll_ = at_first_poll;
  }
  /// Set by subclasses' open().
  void set_opened(bool opened) noexcept { opened_ = opened; }
  /// Whether open() succeeded.
  [[nodiscard]] bool opened() const noexcept { return opened_; }
  /// The force channel (subclasses set the clamp in open()).
  MasterForceChannel& force_channel() noexcept { return force_; }

 private:
  static void hook(void* context, TimeNs now_ns);
  void run() noexcept;
  /// Produces and publishes every sample on the grid up to `now_ns` (the caller owns next_ns_).
  void produce_due(TimeNs now_ns) noexcept;

  Clock& clock_;
  TimeNs period_ns_;
  ProducerDrive drive_;
  MasterSampleChannel channel_;
  MasterForceChannel force_{3.3};
  std::thread thread_;
  std::atomic<bool> running_{false};
  bool opened_{false};
  bool origin_at_first_poll_{false};
  /// t = 0 waits for the first poll(): the producer (thread, hook) produces nothing until the
  /// poller has set start_ns_ / next_ns_ and produced the first sample (release / acquire).
  std::atomic<bool> origin_pending_{false};
  TimeNs start_ns_{0};
  TimeNs next_ns_{0};
  std::uint64_t sequence_{0};
  std::vector<MasterForce> forces_;  ///< the history, capacity reserved by record_forces()
  std::size_t forces_capacity_{0};
  std::atomic<std::uint64_t> forces_not_recorded_{0};
  std::atomic<std::uint64_t> non_finite_forces_{0};
};

}  // namespace teleop::hal
