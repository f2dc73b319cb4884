#include "teleop/hal/can/can_error_frame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

#include <cerrno>

namespace teleop::hal {
namespace {

// ISO 11898-1 fault confinement thresholds.
constexpr std::uint8_t kWarningLevel = 96;
constexpr std::uint8_t kPassiveLevel = 128;

}  // namespace

CanErrorFrameInfo decode_can_error_frame(std::uint32_t can_id,
                                         const std::array<std::uint8_t, 8>& data,
                                         BusState previous) noexcept {
  const std::uint32_t klass = can_id & CAN_ERR_MASK;
  CanErrorFrameInfo info;
  info.state = previous;
  if ((klass & CAN_ERR_TX_TIMEOUT) != 0) {
    info.flags |= kCanErrTxTimeout;
  }
  if ((klass & CAN_ERR_ACK) != 0) {
    info.flags |= kCanErrAck;
  }
  if ((klass & (CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_BUSERROR)) != 0) {
    info.flags |= kCanErrBusError;
  }
  if ((klass & CAN_ERR_CNT) != 0) {
    info.has_counters = true;
    info.tx_errors = data[6];
    info.rx_errors = data[7];
  }
  if ((klass & CAN_ERR_CRTL) != 0) {
    const std::uint8_t crtl = data[1];
    if ((crtl & CAN_ERR_CRTL_RX_OVERFLOW) != 0) {
      info.flags |= kCanErrRxOverflow;
    }
    if ((crtl & CAN_ERR_CRTL_TX_OVERFLOW) != 0) {
      info.flags |= kCanErrTxOverflow;
    }
    if ((crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      info.flags |= kCanErrPassive;
      info.state = BusState::kErrorPassive;
    } else if ((crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      info.flags |= kCanErrWarning;
      info.state = BusState::kErrorWarning;
    } else if ((crtl & CAN_ERR_CRTL_ACTIVE) != 0) {
      info.state = BusState::kErrorActive;
    }
  } else if (info.has_counters && previous != BusState::kBusOff) {
    // Counters alone (no state-change report): follow the thresholds.
    const std::uint8_t worst = info.tx_errors > info.rx_errors ? info.tx_errors : info.rx_errors;
    if (worst >= kPassiveLevel) {
      info.state = BusState::kErrorPassive;
    } else if (worst >= kWarningLevel) {
      info.state = BusState::kErrorWarning;
    } else {
      info.state = BusState::kErrorActive;
    }
  }
  if ((klass & CAN_ERR_RESTARTED) != 0) {
    info.flags |= kCanErrRestarted;
    info.state = BusState::kErrorActive;
  }
  if ((klass & CAN_ERR_BUSOFF) != 0) {
    info.flags |= kCanErrBusOff;
    info.state = BusState::kBusOff;
  }
  return info;
}

SendStatus send_status_from_errno(int err) noexcept {
  if (err == ENOBUFS || err == EAGAIN) {  // EWOULDBLOCK == EAGAIN on Linux
    return SendStatus::kTxQueueFull;
  }
  if (err == EINVAL || err == EMSGSIZE) {
    return SendStatus::kInvalid;
  }
  return SendStatus::kError;
}

}  // namespace teleop::hal
