// Error-frame decoding against the kernel's <linux/can/error.h> constants, and errno mapping.
#include "teleop/hal/can/can_error_frame.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <cerrno>

namespace teleop::hal {
namespace {

std::array<std::uint8_t, 8> crtl(std::uint8_t bits) {
  std::array<std::uint8_t, 8> d{};
  d[1] = bits;
  return d;
}

TEST(CanErrorFrame, ControllerStates) {
  const std::array<std::uint8_t, 8> none{};
  auto info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, crtl(CAN_ERR_CRTL_TX_WARNING),
                                     BusState::kErrorActive);
  EXPECT_EQ(info.state, BusState::kErrorWarning);
  EXPECT_EQ(info.flags, kCanErrWarning);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, crtl(CAN_ERR_CRTL_RX_PASSIVE),
                                BusState::kErrorWarning);
  EXPECT_EQ(info.state, BusState::kErrorPassive);
  EXPECT_EQ(info.flags, kCanErrPassive);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, crtl(CAN_ERR_CRTL_ACTIVE),
                                BusState::kErrorPassive);
  EXPECT_EQ(info.state, BusState::kErrorActive);
  EXPECT_EQ(info.flags, kCanErrNone);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, none, BusState::kErrorPassive);
  EXPECT_EQ(info.state, BusState::kBusOff);
  EXPECT_EQ(info.flags, kCanErrBusOff);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, none, BusState::kBusOff);
  EXPECT_EQ(info.state, BusState::kErrorActive);
  EXPECT_EQ(info.flags, kCanErrRestarted);
}

TEST(CanErrorFrame, EventFlags) {
  const std::array<std::uint8_t, 8> none{};
  auto info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_ACK | CAN_ERR_TX_TIMEOUT, none,
                                     BusState::kErrorActive);
  EXPECT_EQ(info.flags, kCanErrAck | kCanErrTxTimeout);
  EXPECT_EQ(info.state, BusState::kErrorActive);
  info = decode_can_error_frame(CAN_ERR_CRTL,
                                crtl(CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW),
                                BusState::kErrorActive);
  EXPECT_EQ(info.flags, kCanErrRxOverflow | kCanErrTxOverflow);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSERROR, none,
                                BusState::kErrorActive);
  EXPECT_EQ(info.flags, kCanErrBusError);
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_LOSTARB, none, BusState::kErrorWarning);
  EXPECT_EQ(info.flags, kCanErrNone) << "lost arbitration is normal operation";
  EXPECT_EQ(info.state, BusState::kErrorWarning);
}

TEST(CanErrorFrame, CountersFollowThresholds) {
  std::array<std::uint8_t, 8> d{};
  d[6] = 130;  // tx error counter
  d[7] = 5;
  auto info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CNT, d, BusState::kErrorActive);
  EXPECT_TRUE(info.has_counters);
  EXPECT_EQ(info.tx_errors, 130);
  EXPECT_EQ(info.rx_errors, 5);
  EXPECT_EQ(info.state, BusState::kErrorPassive);
  d[6] = 100;
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CNT, d, BusState::kErrorPassive);
  EXPECT_EQ(info.state, BusState::kErrorWarning);
  d[6] = 0;
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CNT, d, BusState::kErrorWarning);
  EXPECT_EQ(info.state, BusState::kErrorActive);
  d[6] = 0;
  info = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CNT, d, BusState::kBusOff);
  EXPECT_EQ(info.state, BusState::kBusOff) << "only a restart leaves bus-off";
}

TEST(CanErrorFrame, SendErrnoMapping) {
  EXPECT_EQ(send_status_from_errno(ENOBUFS), SendStatus::kTxQueueFull);
  EXPECT_EQ(send_status_from_errno(EAGAIN), SendStatus::kTxQueueFull);
  EXPECT_EQ(send_status_from_errno(EINVAL), SendStatus::kInvalid);
  EXPECT_EQ(send_status_from_errno(ENETDOWN), SendStatus::kError);
  EXPECT_EQ(send_status_from_errno(EBADF), SendStatus::kError);
}

}  // namespace
}  // namespace teleop::hal
