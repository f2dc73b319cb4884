// EmulatedDrive: fault injection tied to the phases of the master's lifecycle (configuration by
// SDO, NMT start, the CiA 402 commands of enable, quick stop, disable and fault reset).
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::hal::sim {

namespace co = hal::canopen;

bool EmulatedDrive::nmt_start_refused() {
  if (crossing_heartbeat_.load() && nmt_ == co::NmtState::kPreOperational) {
    // The heartbeat it had already queued goes out after the start was sent.
    hal::CanFrame f{};
    f.id = co::cob::kHeartbeat + params_.node;
    f.len = 1;
    f.data[0] = static_cast<std::uint8_t>(co::NmtState::kPreOperational);
    send(f);
  }
  if (refuse_nmt_start_.load()) {
    injection_fired_ns_.store(now_ns_);
    return true;
  }
  return false;
}

void EmulatedDrive::after_sdo_write(std::uint16_t index) {
  const std::uint64_t armed = fault_on_write_.load();
  if ((armed >> 32U) == 0 || ((armed >> 16U) & 0xFFFFU) != index) {
    return;
  }
  fault_on_write_.store(0);
  injection_fired_ns_.store(now_ns_);
  enter_fault(static_cast<std::uint16_t>(armed & 0xFFFFU));
}

void EmulatedDrive::after_controlword(co::Cia402Command command) {
  const std::uint32_t armed = fault_on_command_.load();
  if ((armed >> 24U) == 0 || ((armed >> 16U) & 0xFFU) != static_cast<std::uint32_t>(command)) {
    return;
  }
  fault_on_command_.store(0);
  injection_fired_ns_.store(now_ns_);
  enter_fault(static_cast<std::uint16_t>(armed & 0xFFFFU));
}

}  // namespace teleop::hal::sim
