#pragma once
// Bus-load budget per bus (docs/reference.md#can-bus-load): bits per cycle and load, nominal and
// worst-case (bit stuffing), for the configured PDO layout. Refuses configurations above the
// ceiling.
#include <string>
#include <vector>

#include "teleop/hal/can/can_bit_timing.hpp"
#include "teleop/hal/canopen/drive_config.hpp"

namespace teleop::hal::canopen {

// Frame bit counts come from teleop/hal/can/can_bit_timing.hpp (can_frame_bits, can_fd_frame_bits).

/// Budget of one bus.
struct BusBudget {
  std::string bus;              ///< bus name
  int drives{0};                ///< drives on this bus
  double cycle_period_s{0.0};   ///< cycle period [s]
  double bit_time_budget{0.0};  ///< bit times available per cycle (bitrate × period)
  // Cyclic traffic per cycle, averaged over `feedback_every_n_sync` cycles [bit times].
  double cyclic_bits_nominal{0.0};      ///< SYNC + RPDOs + TPDOs, no stuffing
  double cyclic_bits_worst{0.0};        ///< same, worst-case stuffing
  double background_bits_nominal{0.0};  ///< heartbeats (drives + master), averaged per cycle
  double background_bits_worst{0.0};    ///< same, worst-case stuffing
  double nominal_load{0.0};             ///< (cyclic + background) nominal / budget (1.0 = 100 %)
  double worst_load{0.0};               ///< (cyclic + background) worst / budget
  double ceiling{0.8};                  ///< configured ceiling (fraction)
  bool ok{true};                        ///< worst_load <= ceiling
  int rpdo_bytes{0};                    ///< cyclic RPDO payload [bytes]
  int tpdo_bytes{0};                    ///< cyclic TPDO payload [bytes]
};

/// Budget of every bus of a configuration.
struct BudgetReport {
  std::vector<BusBudget> buses;  ///< one per configured bus, in config order
  bool ok{true};                 ///< every bus within its ceiling
  /// Human-readable table; when !ok it names each bus over the ceiling with its numbers and the
  /// ways out (split buses, feedback every n-th SYNC, event-driven control/status words, CAN FD).
  std::string message;
};

/// Computes the budget of `config` (never throws for a budget problem; see ok/message).
BudgetReport compute_bus_budget(const DriveSystemConfig& config);

}  // namespace teleop::hal::canopen
