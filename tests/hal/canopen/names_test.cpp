// The name tables of the drive layer (teleop::EnumNames): every enumerator has a name of its own,
// the name function returns the table's name, and the name reads back as the same value.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "teleop/hal/canopen/cia402.hpp"
#include "teleop/hal/canopen/drive_fault.hpp"
#include "teleop/hal/canopen/drive_services.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace co = teleop::hal::canopen;

namespace {

/// Checks `table` and `name_of` over the enumerators `values`, which must be all of them.
template <typename E, std::size_t N, typename NameOf>
void expect_round_trip(const teleop::EnumNames<E, N>& table, const std::vector<E>& values,
                       NameOf name_of) {
  EXPECT_EQ(values.size(), N) << "one entry per enumerator";
  std::set<std::string> seen;
  for (const E v : values) {
    const char* name = name_of(v);
    ASSERT_NE(name, nullptr);
    EXPECT_EQ(std::string(name), teleop::to_name(table, v, "<missing>"));
    EXPECT_EQ(teleop::from_name(table, name), v) << name;
    EXPECT_TRUE(seen.insert(name).second) << "two enumerators named " << name;
  }
}

/// Every enumerator 0..last of a contiguous enum.
template <typename E>
std::vector<E> up_to(E last) {
  std::vector<E> out;
  for (int i = 0; i <= static_cast<int>(last); ++i) {
    out.push_back(static_cast<E>(i));
  }
  return out;
}

TEST(DriveLayerNames, ServicePhasesRoundTrip) {
  expect_round_trip(co::kServicePhaseNames, up_to(co::ServicePhase::kFaultReset),
                    co::service_phase_name);
  EXPECT_STREQ(co::service_phase_name(co::ServicePhase::kQuickStop), "quick stop");
  EXPECT_STREQ(co::service_phase_name(static_cast<co::ServicePhase>(99)), "service");
}

TEST(DriveLayerNames, StopOutcomesRoundTrip) {
  expect_round_trip(co::kStopOutcomeNames, up_to(co::StopOutcome::kNotStarted),
                    co::stop_outcome_name);
  EXPECT_STREQ(co::stop_outcome_name(co::StopOutcome::kNoResponse), "not responding");
  EXPECT_STREQ(co::stop_outcome_name(static_cast<co::StopOutcome>(99)), "unknown");
}

TEST(DriveLayerNames, FaultKindsRoundTrip) {
  expect_round_trip(co::kFaultKindNames, up_to(co::FaultKind::kCommandLimited),
                    co::fault_kind_name);
  EXPECT_STREQ(co::fault_kind_name(co::FaultKind::kHeartbeatTimeout), "heartbeat timeout");
  EXPECT_STREQ(co::fault_kind_name(static_cast<co::FaultKind>(99)), "unknown fault");
}

TEST(DriveLayerNames, Cia402StatesRoundTrip) {
  expect_round_trip(co::kCia402StateNames, up_to(co::Cia402State::kUnknown), co::cia402_state_name);
  EXPECT_STREQ(co::cia402_state_name(co::Cia402State::kOperationEnabled), "operation enabled");
  EXPECT_STREQ(co::cia402_state_name(static_cast<co::Cia402State>(99)),
               co::cia402_state_name(co::Cia402State::kUnknown));
}

TEST(DriveLayerNames, NmtStatesRoundTrip) {
  expect_round_trip(co::kNmtStateNames,
                    {co::NmtState::kBootUp, co::NmtState::kStopped, co::NmtState::kOperational,
                     co::NmtState::kPreOperational, co::NmtState::kUnknown},
                    co::nmt_state_name);
  EXPECT_STREQ(co::nmt_state_name(co::NmtState::kPreOperational), "pre-operational");
  EXPECT_STREQ(co::nmt_state_name(static_cast<co::NmtState>(0x42)), "unknown");
}

}  // namespace
