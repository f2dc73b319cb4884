#pragma once
// Decoding of SocketCAN error frames (<linux/can/error.h>) into BusState and CanErrorFlags.
#include <array>
#include <cstdint>

#include "teleop/hal/can/can_channel.hpp"

namespace teleop::hal {

/// Result of decoding one error frame.
struct CanErrorFrameInfo {
  std::uint32_t flags{kCanErrNone};        ///< CanErrorFlags raised by the frame
  BusState state{BusState::kErrorActive};  ///< controller state after the frame
  std::uint8_t tx_errors{0};               ///< transmit error counter (when CAN_ERR_CNT is set)
  std::uint8_t rx_errors{0};               ///< receive error counter (when CAN_ERR_CNT is set)
  bool has_counters{false};                ///< CAN_ERR_CNT was set
};

/// Decodes an error frame's can_id (with or without CAN_ERR_FLAG) and 8 data bytes, given the
/// controller state before it. Bus-off -> kBusOff; restarted or "back to error active" ->
/// kErrorActive; controller passive/warning bits -> kErrorPassive/kErrorWarning; with error
/// counters (CAN_ERR_CNT) the state also follows the ISO 11898-1 thresholds 96/128.
[[nodiscard]] CanErrorFrameInfo decode_can_error_frame(std::uint32_t can_id,
                                                       const std::array<std::uint8_t, 8>& data,
                                                       BusState previous) noexcept;

/// SendStatus for the errno of a failed write(): ENOBUFS/EAGAIN -> kTxQueueFull; EINVAL/EMSGSIZE
/// -> kInvalid; anything else (e.g. ENETDOWN, interface down) -> kError.
[[nodiscard]] SendStatus send_status_from_errno(int err) noexcept;

}  // namespace teleop::hal
