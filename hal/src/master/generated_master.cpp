#include "teleop/hal/master/generated_master.hpp"

#include <cmath>
#include <string>
#include <system_error>

#include "teleop/core/number_text.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace teleop::hal {

GeneratedMaster::GeneratedMaster(Clock& clock, double rate_hz, double stale_age_ms,
                                 ProducerDrive drive)
    : clock_(clock), period_ns_(0), drive_(drive), channel_(stale_age_ns_from_ms(stale_age_ms)) {
  const std::vector<teleop::FieldIssue> issues = validate(rate_hz, stale_age_ms);
  if (!issues.empty()) {
    std::vector<teleop::FieldIssue> named;
    teleop::append_prefixed(named, "master.", issues);
    throw MasterError(teleop::describe(named));
  }
  period_ns_ = static_cast<TimeNs>(std::llround(1e9 / rate_hz));
  auto* sim = dynamic_cast<SimClock*>(&clock_);
  if (drive_ == ProducerDrive::kAuto) {
    drive_ = sim != nullptr ? ProducerDrive::kSimClock : ProducerDrive::kThread;
  }
  if (drive_ == ProducerDrive::kSimClock && sim == nullptr) {
    throw MasterError(
        "master drive 'sim_clock' needs the simulated clock (run with simulated time), or use "
        "drive 'thread'");
  }
}

std::vector<teleop::FieldIssue> GeneratedMaster::validate(double rate_hz, double stale_age_ms) {
  std::vector<teleop::FieldIssue> out;
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 100000.0) {
    out.push_back({"rate_hz", "'" + teleop::format_number(rate_hz) +
                                  "' is not allowed; allowed: > 0 and <= 100000 Hz (the Omni runs "
                                  "at 1000 Hz)"});
  }
  if (!std::isfinite(stale_age_ms) || stale_age_ms <= 0.0) {
    out.push_back({"stale_age_ms", "'" + teleop::format_number(stale_age_ms) +
                                       "' is not allowed; allowed: > 0 ms (e.g. 5)"});
  }
  return out;
}

GeneratedMaster::~GeneratedMaster() {
  stop();
}

void GeneratedMaster::start() {
  if (!opened_) {
    throw MasterError("master: start() before open()");
  }
  if (running_.load(std::memory_order_acquire)) {
    throw MasterError("master: start() while already running");
  }
  start_ns_ = clock_.now_ns();
  next_ns_ = start_ns_;
  sequence_ = 0;
  on_start();
  origin_pending_.store(origin_at_first_poll_, std::memory_order_release);
  running_.store(true, std::memory_order_release);
  switch (drive_) {
    case ProducerDrive::kThread:
      try {
        thread_ = std::thread([this] { run(); });
      } catch (const std::system_error& e) {
        running_.store(false, std::memory_order_release);
        throw MasterError(std::string("master: cannot start the producer thread: ") + e.what());
      }
      break;
    case ProducerDrive::kSimClock: {
      auto* sim = dynamic_cast<SimClock*>(&clock_);
      if (sim == nullptr || !sim->add_advance_hook(&GeneratedMaster::hook, this)) {
        running_.store(false, std::memory_order_release);
        throw MasterError("master: no free SimClock advance hook slot (max " +
                          std::to_string(SimClock::kMaxHooks) + ")");
      }
      step_to(start_ns_);
      break;
    }
    case ProducerDrive::kStepped:
    case ProducerDrive::kAuto:
      step_to(start_ns_);
      break;
  }
}

void GeneratedMaster::stop() noexcept {
  const bool was_running = running_.exchange(false, std::memory_order_acq_rel);
  if (thread_.joinable()) {
    thread_.join();
  }
  if (was_running && drive_ == ProducerDrive::kSimClock) {
    if (auto* sim = dynamic_cast<SimClock*>(&clock_); sim != nullptr) {
      sim->remove_advance_hooks(this);
    }
  }
}

void GeneratedMaster::poll(TimeNs now_ns) noexcept {
  if (origin_pending_.load(std::memory_order_acquire) && running_.load(std::memory_order_acquire)) {
    // t = 0 is now: the first sample at once, then the producer takes over from next_ns_.
    start_ns_ = now_ns;
    next_ns_ = now_ns;
    produce_due(now_ns);
    origin_pending_.store(false, std::memory_order_release);
    return;
  }
  if (drive_ == ProducerDrive::kStepped) {
    step_to(now_ns);
  }
}

MasterSample GeneratedMaster::latest(TimeNs now_ns) const noexcept {
  return channel_.read(now_ns);
}

void GeneratedMaster::set_force(const teleop::Vector3& force_n) noexcept {
  if (!force_n.allFinite()) {
    non_finite_forces_.fetch_add(1, std::memory_order_relaxed);
  }
  const TimeNs now = clock_.now_ns();
  const Vec3Array f = force_.command(force_n, now);
  if (forces_capacity_ == 0) {
    return;
  }
  if (forces_.size() < forces_capacity_) {
    forces_.push_back(MasterForce{f, now});  // within the reserved capacity: no allocation
  } else {
    forces_not_recorded_.fetch_add(1, std::memory_order_relaxed);
  }
}

void GeneratedMaster::record_forces(std::size_t capacity) {
  if (running_.load(std::memory_order_acquire)) {
    throw MasterError("master: record_forces() while running (call it before start())");
  }
  forces_.clear();
  forces_.shrink_to_fit();
  forces_.reserve(capacity);
  forces_capacity_ = capacity;
  forces_not_recorded_.store(0, std::memory_order_relaxed);
}

teleop::Vector3 GeneratedMaster::commanded_force() const noexcept {
  const Vec3Array f = force_.current();
  return {f[0], f[1], f[2]};
}

void GeneratedMaster::step_to(TimeNs now_ns) noexcept {
  if (!running_.load(std::memory_order_acquire) ||
      origin_pending_.load(std::memory_order_acquire)) {
    return;  // stopped, or nothing is due before t = 0 is set by the first poll()
  }
  produce_due(now_ns);
}

void GeneratedMaster::produce_due(TimeNs now_ns) noexcept {
  while (next_ns_ <= now_ns) {
    MasterSample sample;
    if (produce(next_ns_ - start_ns_, next_ns_, sample)) {
      sample.sequence = ++sequence_;
      channel_.publish(sample);
    }
    next_ns_ += period_ns_;
  }
}

void GeneratedMaster::hook(void* context, TimeNs now_ns) {
  static_cast<GeneratedMaster*>(context)->step_to(now_ns);
}

void GeneratedMaster::run() noexcept {
  while (running_.load(std::memory_order_acquire)) {
    if (origin_pending_.load(std::memory_order_acquire)) {
      clock_.sleep_until_ns(clock_.now_ns() + period_ns_);  // t = 0 waits for the first poll()
      continue;
    }
    clock_.sleep_until_ns(next_ns_);
    step_to(clock_.now_ns());
  }
}

}  // namespace teleop::hal
