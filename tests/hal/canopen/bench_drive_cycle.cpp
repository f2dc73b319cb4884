// Per-cycle cost of the drive layer for 6 drives on two in-memory buses: read_feedback() (drain 6
// TPDOs + status, timeouts) plus write_commands() (6 RPDOs + 2 SYNC + heartbeat). The emulator
// runs between cycles (SimClock hook) and is not timed.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "drive_rig.hpp"

namespace {

void bm_drive_cycle_six_drives(benchmark::State& state) {
  teleop::test::DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j];
  }
  std::int64_t k = 0;
  for (auto _ : state) {
    rig.next_cycle_ns += 1'000'000;
    rig.clock.sleep_until_ns(rig.next_cycle_ns);  // emulator answers the previous SYNC
    const auto t0 = std::chrono::steady_clock::now();
    const auto& fb = rig.system->read_feedback();
    for (std::size_t j = 0; j < 6; ++j) {
      target[j] += 1e-6 * std::sin(static_cast<double>(k) * 1e-3);
    }
    const int faults = rig.system->write_commands(target);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(fb.positions[0]);
    benchmark::DoNotOptimize(faults);
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    ++k;
  }
  state.counters["faults_last_cycle"] =
      static_cast<double>(rig.system->read_feedback().faults.count);
}
BENCHMARK(bm_drive_cycle_six_drives)->UseManualTime()->Unit(benchmark::kMicrosecond);

void bm_write_commands_only(benchmark::State& state) {
  teleop::test::DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j];
  }
  for (auto _ : state) {
    rig.next_cycle_ns += 1'000'000;
    rig.clock.sleep_until_ns(rig.next_cycle_ns);
    (void)rig.system->read_feedback();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(rig.system->write_commands(target));
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
}
BENCHMARK(bm_write_commands_only)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
