#pragma once
// The drive layer's real-time interface: what the 1 kHz loop calls, and nothing else. Every call is
// noexcept, allocates nothing, takes no lock and never waits for a drive; faults come back as
// values in the next CycleFeedback. The blocking services (configure, enable, stop, fault reset)
// are in DriveServices (drive_services.hpp) and never run on the SCHED_FIFO thread.
#include <span>

#include "teleop/core/types.hpp"
#include "teleop/hal/canopen/drive_feedback.hpp"

namespace teleop::hal::canopen {

/// Real-time side of a drive system (implemented by DriveSystem).
class DriveCycle {
 public:
  DriveCycle() = default;
  DriveCycle(const DriveCycle&) = delete;
  DriveCycle& operator=(const DriveCycle&) = delete;
  DriveCycle(DriveCycle&&) = delete;
  DriveCycle& operator=(DriveCycle&&) = delete;

  /// Drains every bus (TPDOs, statuswords, EMCY, heartbeats, error state), checks timeouts and
  /// returns this cycle's feedback and faults (valid until the next call).
  virtual const CycleFeedback& read_feedback() noexcept = 0;
  /// Checks and converts `joint_targets` [rad or m] (size = joints), sends one RPDO per drive,
  /// then SYNC on each bus, and the master heartbeat when due. Returns the number of faults it
  /// queued (reported by the next read_feedback()).
  virtual int write_commands(std::span<const double> joint_targets) noexcept = 0;
  /// Same for a 6-joint vector.
  virtual int write_commands(const teleop::JointVector& joint_targets) noexcept = 0;
  /// Sends the quick-stop controlword to every drive now (no wait); the drives hold.
  virtual void request_quick_stop() noexcept = 0;
  /// Last commanded (absolute) joint targets [rad or m].
  [[nodiscard]] virtual std::span<const double> commanded_positions() const noexcept = 0;
  /// Number of joints.
  [[nodiscard]] virtual int joints() const noexcept = 0;

 protected:
  ~DriveCycle() = default;
};

}  // namespace teleop::hal::canopen
