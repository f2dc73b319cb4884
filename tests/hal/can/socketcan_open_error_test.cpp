// Opening SocketCAN where it cannot work gives a typed error that says what to do. On a kernel
// without CAN (this build machine) that is "no CAN support"; on a kernel with CAN (inside UML, or a
// developer laptop) it is the missing-interface error. The same binary runs on the host (label
// unit) and inside user-mode Linux (label hil), where kernel CAN support is required.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <string>

#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal {
namespace {

using ::testing::HasSubstr;

// Independent probe of the kernel: can a CAN_RAW socket be created at all?
bool kernel_has_can(int& err) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  err = fd < 0 ? errno : 0;
  if (fd >= 0) {
    (void)close(fd);
    return true;
  }
  return false;
}

bool in_uml() {
  const char* v = std::getenv("TELEOP_IN_UML");
  return v != nullptr && std::string(v) == "1";
}

TEST(SocketCanOpenError, ClearErrorForThisKernel) {
  int err = 0;
  const bool has_can = kernel_has_can(err);
  if (in_uml()) {
    ASSERT_TRUE(has_can) << "inside UML the CAN modules must be loaded (errno " << err << ")";
  }
  SocketCanConfig cfg;
  cfg.interface = "tlpnocan7";
  try {
    const SocketCanChannel ch(cfg);
    FAIL() << "opening a non-existent interface succeeded";
  } catch (const CanError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.interface(), "tlpnocan7");
    EXPECT_THAT(what, HasSubstr("tlpnocan7"));
    if (has_can) {
      EXPECT_EQ(e.code(), CanErrorCode::kNoSuchInterface) << what;
      EXPECT_EQ(e.sys_errno(), ENODEV);
      EXPECT_THAT(what, HasSubstr("interface 'tlpnocan7' not found"));
      EXPECT_THAT(what,
                  HasSubstr("ip link add dev tlpnocan7 type vcan && ip link set up tlpnocan7"));
    } else {
      ASSERT_EQ(err, EAFNOSUPPORT) << "unexpected socket(PF_CAN) failure on this kernel";
      EXPECT_EQ(e.code(), CanErrorCode::kNoKernelSupport) << what;
      EXPECT_EQ(e.sys_errno(), EAFNOSUPPORT);
      EXPECT_THAT(what, HasSubstr("this kernel has no CAN support (PF_CAN"));
      EXPECT_THAT(what, HasSubstr("user-mode Linux"));
    }
  }
}

TEST(SocketCanOpenError, BadNamesAreRejectedBeforeAnySystemCall) {
  SocketCanConfig cfg;
  cfg.interface = "a-name-longer-than-15";
  try {
    const SocketCanChannel ch(cfg);
    FAIL() << "a 21-character interface name was accepted";
  } catch (const CanError& e) {
    EXPECT_EQ(e.code(), CanErrorCode::kInvalidArgument);
    EXPECT_THAT(std::string(e.what()), HasSubstr("1 to 15 characters"));
  }
  cfg.interface = "";
  EXPECT_THROW(SocketCanChannel{cfg}, CanError);
}

}  // namespace
}  // namespace teleop::hal
