// DriveSystem: construction and the blocking (non-real-time) services.
#include "teleop/hal/canopen/drive_system.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drive_system_impl.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"
#include "teleop/hal/canopen/emcy.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace teleop::hal::canopen {
DriveSystem::Impl::Impl(DriveSystemConfig config, const ChannelMap& channels, Clock& clock)
    : config_(std::move(config)), clock_(clock) {
  require_valid(config_);
  const BudgetReport budget = compute_bus_budget(config_);
  if (!budget.ok) {
    throw DriveConfigError("CAN bus budget exceeded:\n" + budget.message);
  }
  buses_.resize(config_.buses.size());
  for (std::size_t b = 0; b < config_.buses.size(); ++b) {
    BusRuntime& bus = buses_[b];
    bus.config = &config_.buses[b];
    const auto it = channels.find(bus.config->name);
    if (it == channels.end() || it->second == nullptr) {
      throw DriveConfigError("bus '" + bus.config->name + "' (interface " + bus.config->interface +
                             ") has no open CAN channel");
    }
    bus.channel = it->second;
    if (bus.config->fd && !bus.channel->fd_enabled()) {
      throw DriveConfigError(
          "bus '" + bus.config->name + "' has fd: true but its channel " +
          std::string(bus.channel->name()) +
          " is classical CAN: bring the interface up with CAN FD (`ip link set " +
          bus.config->interface + " type can bitrate <b> dbitrate <b> fd on`; vcan: `ip link set " +
          bus.config->interface + " mtu 72`) or set fd: false");
    }
    bus.sdo = std::make_unique<SdoClient>(*bus.channel, clock_, *this,
                                          std::chrono::milliseconds(config_.sdo_timeout_ms),
                                          kServiceStepNs);
    bus.drive_of_node.fill(-1);
  }
  drives_.resize(config_.drives.size());
  commanded_.assign(config_.drives.size(), 0.0);
  for (const DriveConfig& c : config_.drives) {
    DriveRuntime& d = drives_[static_cast<std::size_t>(c.joint)];
    d.config = &c;
    d.node = c.node_id;
    for (std::size_t b = 0; b < config_.buses.size(); ++b) {
      if (config_.buses[b].name == c.bus) {
        d.bus = static_cast<int>(b);
      }
    }
    d.layout =
        make_drive_pdo_layout(c.node_id, config_.control_status_cyclic,
                              config_.buses[static_cast<std::size_t>(d.bus)].feedback_every_n_sync,
                              config_.status_event_timer_ms, config_.control_status_first);
    buses_[static_cast<std::size_t>(d.bus)].drive_of_node[c.node_id] = c.joint;
    commanded_[static_cast<std::size_t>(c.joint)] =
        std::clamp(c.offset, c.min_position, c.max_position);
  }
  // CAN FD buses: one RPDO shared by the bus's drives, a 4-byte slot each in joint order.
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    BusRuntime& bus = buses_[b];
    if (!bus.config->fd) {
      continue;
    }
    int n = 0;
    for (const DriveRuntime& d : drives_) {
      n += d.bus == static_cast<int>(b) ? 1 : 0;
    }
    int slot = 0;
    for (DriveRuntime& d : drives_) {
      if (d.bus != static_cast<int>(b)) {
        continue;
      }
      if (slot == 0) {
        bus.fd_cob_id = cob::rpdo(1, d.node);
      }
      make_shared_fd_rpdo(d.layout, bus.fd_cob_id, slot, n);
      ++slot;
    }
    bus.fd_len = can_fd_length(4 * n);
  }
  for (DriveRuntime& d : drives_) {
    compute_offsets(d);
  }
  feedback_.joints = static_cast<int>(drives_.size());
  next_master_heartbeat_ns_ = clock_.now_ns();
}

void DriveSystem::Impl::compute_offsets(DriveRuntime& d) {
  d.pdo = compute_drive_pdo_offsets(d.layout);
  const DrivePdoOffsets& o = d.pdo;
  const bool cyclic = d.layout.control_status_cyclic;
  auto require = [&](PdoField field, int size, const char* what) {
    if (field.size != size) {
      throw DriveConfigError(who(d) + ": the PDO mapping has no " + std::to_string(8 * size) +
                             "-bit " + what + " on a byte boundary");
    }
  };
  require(o.target, 4, "target position (0x607A) in RPDO1");
  require(o.actual, 4, "position actual (0x6064) in TPDO1");
  require(cyclic ? o.control_cyclic : o.control_event, 2,
          cyclic ? "controlword (0x6040) in RPDO1" : "controlword (0x6040) in RPDO2");
  require(cyclic ? o.status_cyclic : o.status_event, 2,
          cyclic ? "statusword (0x6041) in TPDO1" : "statusword (0x6041) in TPDO2");
}

void DriveSystem::Impl::pump(TimeNs now_ns) {
  drain(now_ns);
  check_timeouts(now_ns);
  produce_heartbeat(now_ns);
  deliver_faults();
}

void DriveSystem::Impl::sleep_step(TimeNs step_ns) {
  clock_.sleep_until_ns(clock_.now_ns() + step_ns);
  pump(clock_.now_ns());
}

std::string DriveSystem::Impl::who(const DriveRuntime& d) const {
  return "drive '" + d.config->name + "' (joint " + std::to_string(d.config->joint) + ", bus '" +
         d.config->bus + "' on " + buses_[static_cast<std::size_t>(d.bus)].config->interface +
         ", node " + std::to_string(d.node) + ")";
}

void DriveSystem::Impl::send_nmt(int bus, NmtCommand command, NodeId node) {
  CanFrame f{};
  f.id = cob::kNmt;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  if (buses_[static_cast<std::size_t>(bus)].channel->send(f) != SendStatus::kOk) {
    throw BusError("NMT command could not be sent on bus '" +
                   buses_[static_cast<std::size_t>(bus)].config->name +
                   "': check the interface is up and the bus is not bus-off");
  }
}

void DriveSystem::Impl::send_controlword(DriveRuntime& d, std::uint16_t cw) {
  if (d.layout.control_status_cyclic) {
    d.controlword = cw;
    buses_[static_cast<std::size_t>(d.bus)].sdo->download(d.node, od::kControlword, 0, cw, 2);
    return;
  }
  if (!send_controlword_pdo(d, cw, clock_.now_ns())) {
    throw BusError("controlword to " + who(d) +
                   " could not be sent (transmit queue full or "
                   "bus-off)");
  }
}

void DriveSystem::Impl::refresh_status(DriveRuntime& d) {
  if (d.layout.control_status_cyclic) {
    const auto sw = static_cast<std::uint16_t>(
        buses_[static_cast<std::size_t>(d.bus)].sdo->upload(d.node, od::kStatusword, 0, 2));
    update_status(d, sw, clock_.now_ns());
  }
}

void DriveSystem::Impl::write_optional(DriveRuntime& d, std::uint16_t index, std::uint8_t sub,
                                       std::uint32_t value, int size) {
  try {
    buses_[static_cast<std::size_t>(d.bus)].sdo->download(d.node, index, sub, value, size);
  } catch (const SdoError& e) {
    if (e.abort_code() != sdo_abort::kNoObject && e.abort_code() != sdo_abort::kNoSubIndex) {
      throw;
    }
  }
}

void DriveSystem::Impl::remap_pdo(DriveRuntime& d, std::uint16_t comm_index,
                                  std::uint16_t map_index, const PdoConfig& pdo, bool tpdo) {
  SdoClient& sdo = *buses_[static_cast<std::size_t>(d.bus)].sdo;
  const std::uint32_t cob = pdo.cob_id & 0x7FFU;
  // Standard procedure: disable (bit 31), clear the mapping, write entries, set the count, enable.
  sdo.download(d.node, comm_index, 1, cob | pdo_comm::kCobIdInvalid, 4);
  if ((pdo.cob_id & pdo_comm::kCobIdInvalid) != 0) {
    return;  // this PDO stays disabled
  }
  sdo.download(d.node, map_index, 0, 0, 1);
  std::uint8_t sub = 1;
  for (const PdoEntry& e : pdo.mapping.view()) {
    sdo.download(d.node, map_index, sub++, e.encoded(), 4);
  }
  sdo.download(d.node, map_index, 0, pdo.mapping.count, 1);
  sdo.download(d.node, comm_index, 2, pdo.transmission_type, 1);
  if (tpdo) {
    write_optional(d, comm_index, 3, pdo.inhibit_time_100us, 2);
    write_optional(d, comm_index, 5, pdo.event_timer_ms, 2);
  }
  sdo.download(d.node, comm_index, 1, cob, 4);
}

void DriveSystem::Impl::configure_drive(DriveRuntime& d) {
  SdoClient& sdo = *buses_[static_cast<std::size_t>(d.bus)].sdo;
  const DriveConfig& c = *d.config;
  sdo.download(d.node, od::kProducerHeartbeat, 0, config_.drive_heartbeat_ms, 2);
  const std::uint32_t consumer = config_.drive_master_timeout_ms == 0
                                     ? 0U
                                     : (static_cast<std::uint32_t>(config_.master_node_id) << 16U) |
                                           config_.drive_master_timeout_ms;
  sdo.download(d.node, od::kConsumerHeartbeat, 1, consumer, 4);
  const auto period_us = static_cast<std::uint32_t>(std::lround(config_.cycle_period_s * 1e6));
  write_optional(d, od::kCommunicationCyclePeriod, 0, period_us, 4);
  // Interpolation period: value × 10^exponent s, value U8; pick the coarsest exact exponent.
  int exponent = -3;
  std::uint32_t value = period_us / 1000U;
  for (int e = -3; e >= -6; --e) {
    const double v = config_.cycle_period_s * std::pow(10.0, -e);
    if (std::abs(v - std::round(v)) < 1e-6 && v <= 255.0 && v >= 1.0) {
      exponent = e;
      value = static_cast<std::uint32_t>(std::lround(v));
      break;
    }
  }
  sdo.download(d.node, od::kInterpolationPeriod, 1, value, 1);
  sdo.download(
      d.node, od::kInterpolationPeriod, 2,
      static_cast<std::uint32_t>(static_cast<std::uint8_t>(static_cast<std::int8_t>(exponent))), 1);
  if (c.following_error_window > 0.0) {
    sdo.download(d.node, od::kFollowingErrorWindow, 0,
                 static_cast<std::uint32_t>(
                     std::lround(c.following_error_window * std::abs(c.counts_per_unit))),
                 4);
    sdo.download(d.node, od::kFollowingErrorTimeout, 0, c.following_error_timeout_ms, 2);
  }
  remap_pdo(d, od::kRpdoComm, od::kRpdoMap, d.layout.rpdo_cyclic, false);
  remap_pdo(d, od::kRpdoComm + 1, od::kRpdoMap + 1, d.layout.rpdo_event, false);
  remap_pdo(d, od::kTpdoComm, od::kTpdoMap, d.layout.tpdo_cyclic, true);
  remap_pdo(d, od::kTpdoComm + 1, od::kTpdoMap + 1, d.layout.tpdo_event, true);
  for (int n = 3; n <= 4; ++n) {  // PDOs 3 and 4 are not used: switch them off
    const auto k = static_cast<std::uint16_t>(n - 1);
    write_optional(d, static_cast<std::uint16_t>(od::kRpdoComm + k), 1,
                   cob::rpdo(n, d.node) | pdo_comm::kCobIdInvalid, 4);
    write_optional(d, static_cast<std::uint16_t>(od::kTpdoComm + k), 1,
                   cob::tpdo(n, d.node) | pdo_comm::kCobIdInvalid, 4);
  }
  // Mode CSP, confirmed by the modes display.
  sdo.download(d.node, od::kModesOfOperation, 0, static_cast<std::uint8_t>(kModeCsp), 1);
  const TimeNs deadline = clock_.now_ns() + config_.enable_timeout_ms * kMsNs;
  std::int8_t display = sdo.upload_i8(d.node, od::kModesDisplay, 0);
  while (display != kModeCsp) {
    if (clock_.now_ns() >= deadline) {
      throw DriveStateError(who(d) + ": modes of operation display (0x6061) shows " +
                                std::to_string(display) + ", not 8 (CSP), " +
                                std::to_string(config_.enable_timeout_ms) +
                                " ms after writing 0x6060 = 8: does the drive support CSP "
                                "(0x6502 bit 7)?",
                            d.node);
    }
    sleep_step(kMsNs);
    display = sdo.upload_i8(d.node, od::kModesDisplay, 0);
  }
  d.position = sdo.upload_i32(d.node, od::kPositionActual, 0);
  d.target = d.position;
  sdo.download(d.node, od::kTargetPosition, 0, static_cast<std::uint32_t>(d.target), 4);
  const auto sw = static_cast<std::uint16_t>(sdo.upload(d.node, od::kStatusword, 0, 2));
  update_status(d, sw, clock_.now_ns());
}

void DriveSystem::Impl::confirm_nmt_start() {
  // check_timeouts() ends each drive's wait: an operational heartbeat or a PDO confirms the
  // start (dispatch()), else a node-state fault at nmt_start_deadline_ns.
  while (std::any_of(drives_.begin(), drives_.end(),
                     [](const DriveRuntime& d) { return d.nmt_start_deadline_ns != 0; })) {
    sleep_step(kServiceStepNs);
    throw_if_stopping_fault("NMT start not confirmed");
  }
  throw_if_stopping_fault("NMT start not confirmed");
}

void DriveSystem::configure() {
  Impl& m = *impl_;
  m.begin_service(ServicePhase::kConfigure);
  m.configured_ = false;
  if (m.config_.reset_nodes) {
    // Take in what the drives sent before the reset (their power-on boot-ups, say), so none of
    // it passes for an answer; a boot-up that is still queued after this is recognised as stale
    // by its receive stamp (dispatch()).
    m.pump(m.clock_.now_ns());
  }
  for (DriveRuntime& d : m.drives_) {
    d.expect_enabled = false;
    d.energised = false;
    d.state = Cia402State::kUnknown;
    d.fault_reported = false;
    d.boot_seen = false;
    d.reset_sent_ns = 0;
    d.stale_boot_stamp_ns = 0;
    d.stale_boot_taken_ns = 0;
    d.nmt = NmtState::kUnknown;
  }
  if (m.config_.reset_nodes) {
    for (DriveRuntime& d : m.drives_) {
      d.reset_sent_ns = m.clock_.now_ns();
      m.send_nmt(d.bus, NmtCommand::kResetCommunication, d.node);
    }
    const TimeNs deadline = m.clock_.now_ns() + m.config_.boot_timeout_ms * kMsNs;
    while (true) {
      m.pump(m.clock_.now_ns());
      const auto missing = std::find_if(m.drives_.begin(), m.drives_.end(),
                                        [](const DriveRuntime& d) { return !d.boot_seen; });
      if (missing == m.drives_.end()) {
        break;
      }
      if (m.clock_.now_ns() >= deadline) {
        throw DriveStateError(m.boot_timeout_text(*missing), missing->node);
      }
      m.sleep_step(kServiceStepNs);
    }
  } else {
    for (const DriveRuntime& d : m.drives_) {
      m.send_nmt(d.bus, NmtCommand::kEnterPreOperational, d.node);
    }
  }
  // From here a fault stops the configuration; a drive whose statusword shows a fault latched
  // before is only reported: enable() resets it.
  m.arm_stopping_faults();
  m.drive_fault_stops_ = false;
  for (DriveRuntime& d : m.drives_) {
    m.configure_drive(d);
    m.deliver_faults();
    m.throw_if_stopping_fault("configuring " + m.who(d) + " stopped");
    m.commanded_[static_cast<std::size_t>(d.config->joint)] =
        counts_to_joint(d.config->joint, d.position);
  }
  for (const DriveRuntime& d : m.drives_) {
    m.send_nmt(d.bus, NmtCommand::kStart, d.node);
  }
  const TimeNs now = m.clock_.now_ns();
  const TimeNs start_grace_ns = static_cast<TimeNs>(m.config_.heartbeat_timeout_ms) * kMsNs;
  for (DriveRuntime& d : m.drives_) {
    d.nmt_start_deadline_ns = start_grace_ns > 0 ? now + start_grace_ns : 0;
    d.pending_state = d.nmt;
    d.last_heartbeat_ns = now;
    d.heartbeat_timed_out = false;
    d.last_tpdo_sync = m.sync_count_;
    d.missed_reported = false;
    d.nmt = NmtState::kOperational;  // NMT start sent; the next heartbeat confirms or faults
  }
  m.configured_ = true;
  m.confirm_nmt_start();
}

DriveSystem::DriveSystem(DriveSystemConfig config, const ChannelMap& channels, Clock& clock)
    : impl_(std::make_unique<Impl>(std::move(config), channels, clock)) {}

DriveSystem::~DriveSystem() = default;

std::string DriveSystem::describe(const DriveFault& fault) const {
  return impl_->describe(fault);
}

std::string DriveSystem::Impl::describe(const DriveFault& fault) const {
  const Impl& m = *this;
  std::string where;
  if (fault.drive >= 0 && fault.drive < static_cast<int>(m.drives_.size())) {
    where = m.who(m.drives_[static_cast<std::size_t>(fault.drive)]);
  } else if (fault.bus >= 0 && fault.bus < static_cast<int>(m.buses_.size())) {
    const BusConfig& b = *m.buses_[static_cast<std::size_t>(fault.bus)].config;
    where = "bus '" + b.name + "' (" + b.interface + ")";
  } else {
    where = "drive system";
  }
  std::string text = where + ": " + fault_kind_name(fault.kind);
  switch (fault.kind) {
    case FaultKind::kEmcy: {
      char buf[96];
      std::snprintf(buf, sizeof buf,
                    " 0x%04X '%s', error register 0x%02X, vendor %02X %02X %02X %02X %02X",
                    fault.code, emcy_code_name(fault.code), fault.error_register, fault.vendor[0],
                    fault.vendor[1], fault.vendor[2], fault.vendor[3], fault.vendor[4]);
      text += buf;
      break;
    }
    case FaultKind::kDriveFault:
    case FaultKind::kLeftOperationEnabled:
    case FaultKind::kFollowingError:
      text += " (statusword " + hex(fault.code, 4) + ", state '" +
              cia402_state_name(decode_statusword(fault.code)) + "')";
      break;
    case FaultKind::kNodeStateChanged:
      text += std::string(" (heartbeat reports '") +
              nmt_state_name(static_cast<NmtState>(fault.code)) + "', expected '" +
              nmt_state_name(NmtState::kOperational) + "')";
      break;
    case FaultKind::kHeartbeatTimeout:
      text += " (" + std::to_string(fault.code) + " ms since its last heartbeat, limit " +
              std::to_string(m.config_.heartbeat_timeout_ms) + " ms)";
      break;
    case FaultKind::kMissedTpdo:
      text += " (" + std::to_string(fault.code) + " consecutive)";
      break;
    case FaultKind::kTxQueueFull:
    case FaultKind::kSendFailed:
      text += " (COB-ID " + hex(fault.code, 3) + "; raise txqueuelen or check the bus)";
      break;
    case FaultKind::kBusOff:
    case FaultKind::kErrorPassive:
    case FaultKind::kBusError:
      text += " (error flags " + hex(fault.code, 4) + "; check wiring, termination, bitrate)";
      break;
    case FaultKind::kPdoLength:
      text += " (" + std::to_string(fault.code) + " bytes)";
      break;
    case FaultKind::kInvalidCommand:
    case FaultKind::kCommandLimited:
      break;
  }
  return text;
}

}  // namespace teleop::hal::canopen
