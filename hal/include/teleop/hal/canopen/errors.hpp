#pragma once
// Typed exceptions of the CANopen layer. Every message names the bus, the node and what to check.
#include <cstdint>
#include <string>

#include "teleop/core/error.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

/// Base of every error thrown by the CANopen master (non-real-time calls only).
class CanopenError : public Error {
 public:
  using Error::Error;
};

/// The drive system configuration is inconsistent (unknown bus, duplicate node id, over budget,
/// ...).
class DriveConfigError : public CanopenError {
 public:
  using CanopenError::CanopenError;
};

/// An SDO transfer failed: the server aborted it, it timed out, or the reply was malformed.
class SdoError : public CanopenError {
 public:
  /// `abort_code` is the CiA 301 abort code (0x05040000 for a local timeout).
  SdoError(const std::string& what, NodeId node, std::uint16_t index, std::uint8_t sub,
           std::uint32_t abort_code)
      : CanopenError(what), node_(node), index_(index), sub_(sub), abort_code_(abort_code) {}
  /// Node that was addressed.
  [[nodiscard]] NodeId node() const noexcept { return node_; }
  /// Object index.
  [[nodiscard]] std::uint16_t index() const noexcept { return index_; }
  /// Object sub-index.
  [[nodiscard]] std::uint8_t sub() const noexcept { return sub_; }
  /// CiA 301 abort code.
  [[nodiscard]] std::uint32_t abort_code() const noexcept { return abort_code_; }

 private:
  NodeId node_;
  std::uint16_t index_;
  std::uint8_t sub_;
  std::uint32_t abort_code_;
};

/// A state change (boot-up, CiA 402 transition, mode change) was not confirmed in time, or the
/// drive went somewhere else.
class DriveStateError : public CanopenError {
 public:
  /// `node` is the drive that did not follow.
  DriveStateError(const std::string& what, NodeId node) : CanopenError(what), node_(node) {}
  /// Node that did not follow.
  [[nodiscard]] NodeId node() const noexcept { return node_; }

 private:
  NodeId node_;
};

/// A frame could not be sent (queue full, bus-off) during a non-real-time service.
class BusError : public CanopenError {
 public:
  using CanopenError::CanopenError;
};

}  // namespace teleop::hal::canopen
