#pragma once
// N emulated CiA 402 drives on one CAN channel, driven by a single-threaded poll(now): it drains
// received frames and runs time-based events. Hosted by a SimClock advance hook (EmulatedDriveSet,
// EmulatedBus), by the master's use of its channel (EmulatedBus on a real clock), or by the
// drivesim executable's real-time loop.
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::hal::sim {

/// Callback for the frame log: `tx` is true for frames this simulator sent.
using FrameLog = std::function<void(const hal::CanFrame& frame, bool tx, hal::TimeNs now_ns)>;

/// Emulated drives on one channel.
class DriveSimulator {
 public:
  /// Drives `drives` on `channel` (which must outlive the simulator).
  DriveSimulator(hal::CanChannel& channel, const std::vector<DriveParams>& drives);

  /// Powers every drive on (boot-up messages follow after their boot delay).
  void start(hal::TimeNs now_ns);
  /// Powers every drive on as if long before `now_ns` (EmulatedDrive::power_on_booted).
  void start_booted(hal::TimeNs now_ns);
  /// Drains received frames and runs timed events up to `now_ns`. Single-threaded. Frames are
  /// taken and the drives' answers sent in batches (one recvmmsg/sendmmsg each on SocketCAN).
  void poll(hal::TimeNs now_ns);
  /// The drive with `node`, or nullptr.
  [[nodiscard]] EmulatedDrive* drive(hal::canopen::NodeId node) noexcept;
  /// All drives.
  [[nodiscard]] std::vector<std::unique_ptr<EmulatedDrive>>& drives() noexcept { return drives_; }
  /// Installs the frame log (nullptr = off).
  void set_log(FrameLog log) { log_ = std::move(log); }
  /// Frames the channel refused to send.
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }
  /// The channel.
  [[nodiscard]] hal::CanChannel& channel() noexcept { return channel_; }

 private:
  /// Hands a drive's frame to the channel, or to the batch while poll() runs.
  void emit(const hal::CanFrame& frame);
  /// Sends the batched frames.
  void flush();

  hal::CanChannel& channel_;
  std::vector<hal::CanFrame> rx_;  ///< receive batch (sized at construction)
  std::vector<hal::CanFrame> tx_;  ///< frames queued while poll() runs
  bool batching_{false};
  std::vector<std::unique_ptr<EmulatedDrive>> drives_;
  FrameLog log_;
  hal::TimeNs now_ns_{0};
  std::uint64_t send_failures_{0};
};

/// Formats a frame like candump ("vcan0  181   [4]  00 10 00 00").
std::string format_frame(std::string_view interface, const hal::CanFrame& frame);

}  // namespace teleop::hal::sim
