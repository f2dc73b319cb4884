#include "teleop/hal/canopen/bus_budget.hpp"

#include <cstdio>
#include <string>

#include "teleop/hal/canopen/pdo.hpp"

namespace teleop::hal::canopen {
namespace {

/// Bit times (at the nominal rate) of one frame.
double frame_bits(const BusConfig& bus, int bytes, bool fd_frame, CanStuffing stuffing) noexcept {
  if (!fd_frame) {
    return static_cast<double>(can_frame_bits(static_cast<std::uint32_t>(bytes), stuffing));
  }
  const CanBitrates rates{bus.bitrate_bps, bus.fd_data_bitrate_bps};
  const auto ns = static_cast<double>(
      can_frame_time_ns(can_fd_length(bytes), true, true, false, stuffing, rates));
  return ns * 1e-9 * static_cast<double>(bus.bitrate_bps);
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", fraction * 100.0);
  return buf;
}

std::string number(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", value);
  return buf;
}

}  // namespace

BudgetReport compute_bus_budget(const DriveSystemConfig& config) {
  BudgetReport report{};
  const double period_ms = config.cycle_period_s * 1000.0;
  for (const BusConfig& bus : config.buses) {
    BusBudget b{};
    b.bus = bus.name;
    b.cycle_period_s = config.cycle_period_s;
    b.ceiling = bus.budget_ceiling_percent / 100.0;
    b.bit_time_budget = static_cast<double>(bus.bitrate_bps) * config.cycle_period_s;
    for (const DriveConfig& d : config.drives) {
      if (d.bus == bus.name) {
        ++b.drives;
      }
    }
    const int n = b.drives;
    b.rpdo_bytes = config.control_status_cyclic ? 6 : 4;
    b.tpdo_bytes = config.control_status_cyclic ? 6 : 4;
    const double every = bus.feedback_every_n_sync < 1 ? 1.0 : bus.feedback_every_n_sync;
    for (CanStuffing stuffing : {CanStuffing::kNominal, CanStuffing::kWorstCase}) {
      double cyclic = bus.sync ? frame_bits(bus, 0, false, stuffing) : 0.0;
      if (bus.fd) {
        // One FD command frame with every target of the bus; feedback as classical TPDOs.
        cyclic += n > 0 ? frame_bits(bus, n * b.rpdo_bytes, true, stuffing) : 0.0;
      } else {
        cyclic += n * frame_bits(bus, b.rpdo_bytes, false, stuffing);
      }
      cyclic += n * frame_bits(bus, b.tpdo_bytes, false, stuffing) / every;
      double background = 0.0;
      const double hb = frame_bits(bus, 1, false, stuffing);
      if (config.master_heartbeat_ms > 0) {
        background += hb * period_ms / config.master_heartbeat_ms;
      }
      if (config.drive_heartbeat_ms > 0) {
        background += n * hb * period_ms / config.drive_heartbeat_ms;
      }
      if (!config.control_status_cyclic && config.status_event_timer_ms > 0) {
        background +=
            n * frame_bits(bus, 2, false, stuffing) * period_ms / config.status_event_timer_ms;
      }
      if (stuffing == CanStuffing::kNominal) {
        b.cyclic_bits_nominal = cyclic;
        b.background_bits_nominal = background;
      } else {
        b.cyclic_bits_worst = cyclic;
        b.background_bits_worst = background;
      }
    }
    b.nominal_load = (b.cyclic_bits_nominal + b.background_bits_nominal) / b.bit_time_budget;
    b.worst_load = (b.cyclic_bits_worst + b.background_bits_worst) / b.bit_time_budget;
    b.ok = b.worst_load <= b.ceiling;
    report.ok = report.ok && b.ok;

    std::string line =
        "bus '" + bus.name + "' (" + bus.interface + ", " + std::to_string(bus.bitrate_bps / 1000) +
        " kbit/s" + (bus.fd ? " FD" : "") + ", " + std::to_string(n) + " drives, " +
        number(config.cycle_period_s * 1e3) + " ms cycle = " + number(b.bit_time_budget) +
        " bit times): cyclic " + number(b.cyclic_bits_nominal) + " bits nominal / " +
        number(b.cyclic_bits_worst) + " worst (SYNC + " +
        (bus.fd ? "1 FD RPDO " + std::to_string(can_fd_length(n * b.rpdo_bytes)) + " B"
                : std::to_string(n) + " RPDO " + std::to_string(b.rpdo_bytes) + " B") +
        " + " + std::to_string(n) + " TPDO " + std::to_string(b.tpdo_bytes) + " B every " +
        std::to_string(bus.feedback_every_n_sync) + " SYNC), background " +
        number(b.background_bits_nominal) + "; load " + percent(b.nominal_load) + " nominal, " +
        percent(b.worst_load) + " worst case, ceiling " + percent(b.ceiling) +
        (b.ok ? ": OK" : ": OVER BUDGET");
    report.message += line + "\n";
    report.buses.push_back(b);
  }
  if (!report.ok) {
    report.message +=
        "The worst-case bus load exceeds the ceiling: frames would queue behind each other and "
        "setpoints arrive late. Ways out: (1) split the drives over more buses (drives[].bus); "
        "(2) send position feedback every n-th SYNC (buses[].feedback_every_n_sync: 2 halves the "
        "TPDO load); (3) keep controlword/statusword event-driven (control_status_cyclic: false) "
        "so cyclic PDOs carry 4-byte positions only; (4) use CAN FD (buses[].fd: true) to pack "
        "all targets of a bus into one frame; or lower the control rate (cycle_period_s).\n";
  }
  return report;
}

}  // namespace teleop::hal::canopen
