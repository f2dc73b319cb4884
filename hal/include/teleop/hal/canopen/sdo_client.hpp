#pragma once
// Blocking SDO client for expedited transfers (non-real-time: configuration only). It waits by
// sleeping on the Clock in small steps and calling a FramePump, never on a socket or a condition,
// so it runs unchanged on a SimClock whose advance hook drives an in-process emulator.
#include <chrono>
#include <cstdint>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/canopen/sdo.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal::canopen {

class SdoClient;

/// Drains received frames while a blocking service waits, handing SDO replies to the waiting client
/// (SdoClient::offer) and everything else to its owner (heartbeats, EMCY, TPDOs).
class FramePump {
 public:
  virtual ~FramePump() = default;
  /// Receives and dispatches every pending frame; `now_ns` is the current time [ns].
  virtual void pump(TimeNs now_ns) = 0;
};

/// A pump for one channel and one SdoClient that discards every other frame (tests, tools).
class SimpleSdoPump final : public FramePump {
 public:
  /// Drains `channel`, offering frames to `client` (which may be set later with set_client).
  explicit SimpleSdoPump(CanChannel& channel, SdoClient* client = nullptr) noexcept
      : channel_(channel), client_(client) {}
  /// Sets the client that gets the SDO replies.
  void set_client(SdoClient* client) noexcept { client_ = client; }
  void pump(TimeNs now_ns) override;

 private:
  CanChannel& channel_;
  SdoClient* client_;
};

/// Expedited SDO client on one bus. Throws SdoError (abort received, timeout, malformed reply) and
/// BusError (request could not be sent).
class SdoClient {
 public:
  /// Default longest wait between two pumps while waiting for a reply [ns] (1 ms). The client
  /// sleeps in CanChannel::wait_readable(), so it wakes as soon as a frame arrives.
  static constexpr TimeNs kDefaultPollStepNs = 1'000'000;

  /// `pump` must deliver 0x580+node frames of `channel` to offer().
  SdoClient(CanChannel& channel, Clock& clock, FramePump& pump,
            std::chrono::milliseconds timeout = std::chrono::milliseconds(100),
            TimeNs poll_step_ns = kDefaultPollStepNs) noexcept;

  /// Reads `index:sub` of `node`; returns the value zero-extended to 32 bit. When `expected_size`
  /// (1..4) is given, a reply with another indicated size is a type mismatch.
  std::uint32_t upload(NodeId node, std::uint16_t index, std::uint8_t sub, int expected_size = 0);

  /// Writes `size` (1..4) bytes of `value` to `index:sub` of `node` and waits for the confirmation.
  void download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size);

  /// Signed read helpers (sign-extended from the object size).
  std::int32_t upload_i32(NodeId node, std::uint16_t index, std::uint8_t sub);
  /// Reads an I8 (e.g. 0x6061 modes display).
  std::int8_t upload_i8(NodeId node, std::uint16_t index, std::uint8_t sub);

  /// Called by the pump for each received frame; true when it was the awaited SDO reply.
  bool offer(const CanFrame& frame) noexcept;

  /// Transfer timeout.
  [[nodiscard]] std::chrono::milliseconds timeout() const noexcept { return timeout_; }
  /// Name of the channel, for messages.
  [[nodiscard]] std::string_view bus_name() const noexcept { return channel_.name(); }

 private:
  SdoMessage transfer(NodeId node, const SdoMessage& request);

  CanChannel& channel_;
  Clock& clock_;
  FramePump& pump_;
  std::chrono::milliseconds timeout_;
  TimeNs poll_step_ns_;
  // The transfer in flight.
  bool waiting_{false};
  bool got_reply_{false};
  NodeId node_{0};
  SdoMessage request_{};
  SdoMessage reply_{};
};

}  // namespace teleop::hal::canopen
