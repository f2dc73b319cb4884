// teleop-master-probe statistics: mean rate, interval jitter, missed samples and stale polls from
// the (sequence, timestamp) pairs a poller sees.
#include "probe_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using teleop::hal::MasterSample;
using teleop::hal::MasterStatus;
using teleop::tools::ProbeStats;

MasterSample sample(std::uint64_t seq, teleop::hal::TimeNs ts,
                    MasterStatus st = MasterStatus::kOk) {
  MasterSample s;
  s.sequence = seq;
  s.timestamp_ns = ts;
  s.status = st;
  return s;
}

TEST(ProbeStats, SteadyRateHasNoJitter) {
  ProbeStats st;
  st.add(sample(0, 0, MasterStatus::kNotStarted));
  for (std::uint64_t k = 1; k <= 1001; ++k) {
    st.add(sample(k, static_cast<teleop::hal::TimeNs>(k) * 1'000'000));
  }
  EXPECT_NEAR(st.mean_rate_hz(), 1000.0, 1e-9);
  EXPECT_NEAR(st.jitter_s(), 0.0, 1e-12);
  EXPECT_EQ(st.missed(), 0U);
  EXPECT_EQ(st.samples(), 1001U);
  EXPECT_EQ(st.polls(), 1002U);
}

TEST(ProbeStats, AlternatingIntervalsMissedSamplesAndStalePolls) {
  // Intervals alternate 0.5 ms / 1.5 ms: mean 1 ms, standard deviation 0.5 ms (n large).
  ProbeStats st;
  teleop::hal::TimeNs t = 0;
  std::uint64_t seq = 1;
  st.add(sample(seq, t));
  for (int i = 0; i < 2000; ++i) {
    t += (i % 2 == 0) ? 500'000 : 1'500'000;
    st.add(sample(++seq, t));
  }
  EXPECT_NEAR(st.mean_rate_hz(), 1000.0, 1e-6);
  EXPECT_NEAR(st.jitter_s(), 0.5e-3, 0.5e-3 * 1e-3);
  // The poller misses two samples (sequence jumps by 3 over 3 ms) and sees two stale repeats.
  st.add(sample(seq, t, MasterStatus::kStale));
  st.add(sample(seq, t, MasterStatus::kStale));
  seq += 3;
  t += 3'000'000;
  st.add(sample(seq, t));
  EXPECT_EQ(st.missed(), 2U);
  EXPECT_EQ(st.stale_polls(), 2U);
  EXPECT_NEAR(st.mean_rate_hz(), 1000.0, 1e-6);
}

}  // namespace
