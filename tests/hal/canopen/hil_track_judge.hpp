#pragma once
// The judgement of the CANopen HIL track scenario, apart from the run that records it, so it can
// be checked on made-up runs: measured joint positions against the targets sent, the lag between
// them and the residual after removing it.
//
// The guest is one CPU under a host that can stall it for tens of milliseconds. A stall shows in
// the master loop as a late wake-up; the drives' emulator stalled with it, and for a while after
// it its answers say nothing about tracking (queued SYNCs and RPDOs handled in a burst). Cycles
// within `quiet_window` cycles after a late wake-up are therefore "disturbed": counted, bounded,
// and left out of the error, lag and residual, as stale feedback is.
#include <array>
#include <cstdint>
#include <vector>

namespace teleop::hil {

inline constexpr int kTrackJoints = 6;

/// One cycle of the run.
struct TrackCycle {
  std::int64_t late_ns{0};                      ///< wake-up lateness of the master loop [ns]
  std::array<double, kTrackJoints> measured{};  ///< positions read this cycle [rad]
  std::array<double, kTrackJoints> target{};    ///< targets written this cycle [rad]
  std::array<bool, kTrackJoints> fresh{};       ///< a position TPDO came in this cycle
};

/// What the run is judged against.
struct TrackLimits {
  int joints{kTrackJoints};
  int judge_from_cycle{600};      ///< first cycle judged (after the start-up transient)
  int max_lag{15};                ///< lags searched: 0..max_lag cycles
  std::int64_t late_ns{500'000};  ///< a wake-up later than this disturbs the cycles after it [ns]
  int quiet_window{15};           ///< cycles disturbed after a late wake-up (itself included)
};

/// The verdict's figures.
struct TrackVerdict {
  double worst_error{0.0};            ///< |measured - previous target| on judged cycles [rad]
  double worst_stale_error{0.0};      ///< the same on stale feedback (not judged) [rad]
  double worst_disturbed_error{0.0};  ///< the same on fresh, disturbed cycles (not judged) [rad]
  int best_lag{0};                    ///< lag with the least worst residual [cycles]
  double residual{0.0};               ///< worst residual at best_lag [rad]
  int disturbed_cycles{0};            ///< cycles within quiet_window after a late wake-up
  std::array<int, kTrackJoints> fresh{};   ///< cycles with fresh feedback, per joint
  std::array<int, kTrackJoints> judged{};  ///< cycles judged (fresh and undisturbed), per joint
};

/// Disturbed flags: cycle k is disturbed when a wake-up in [k - quiet_window + 1, k] was late.
[[nodiscard]] std::vector<bool> disturbed_cycles(const std::vector<TrackCycle>& run,
                                                 const TrackLimits& limits);

/// Judges a run.
[[nodiscard]] TrackVerdict judge_track(const std::vector<TrackCycle>& run,
                                       const TrackLimits& limits);

}  // namespace teleop::hil
