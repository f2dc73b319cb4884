// DriveSystem: the real-time cycle (read_feedback / write_commands) and frame dispatch.
// Nothing here allocates, locks or blocks.
#include <cmath>

#include "drive_system_impl.hpp"
#include "teleop/hal/canopen/emcy.hpp"

namespace teleop::hal::canopen {
namespace {
constexpr std::uint32_t kBusErrorFlags =
    kCanErrAck | kCanErrRxOverflow | kCanErrTxOverflow | kCanErrTxTimeout | kCanErrBusError;
}  // namespace

teleop::JointVector CycleFeedback::joint_vector() const noexcept {
  teleop::JointVector q = teleop::JointVector::Zero();
  for (int j = 0; j < teleop::kSlaveJoints && j < joints; ++j) {
    q[j] = positions[static_cast<std::size_t>(j)];
  }
  return q;
}

void DriveSystem::Impl::push_fault(FaultKind kind, int bus, int drive, std::uint16_t code,
                                   TimeNs now_ns) noexcept {
  DriveFault f{};
  f.kind = kind;
  f.bus = bus;
  f.drive = drive;
  f.node = drive >= 0 ? drives_[static_cast<std::size_t>(drive)].node : 0;
  f.code = code;
  f.time_ns = now_ns;
  f.name = fault_kind_name(kind);
  pending_.push(f);
}

SendStatus DriveSystem::Impl::send(int bus, const CanFrame& frame, int drive,
                                   TimeNs now_ns) noexcept {
  const SendStatus st = buses_[static_cast<std::size_t>(bus)].channel->send(frame);
  if (st != SendStatus::kOk) {
    send_failed(bus, frame, drive, st, now_ns);
  }
  return st;
}

void DriveSystem::Impl::send_failed(int bus, const CanFrame& frame, int drive, SendStatus status,
                                    TimeNs now_ns) noexcept {
  const FaultKind kind = status == SendStatus::kTxQueueFull ? FaultKind::kTxQueueFull
                         : status == SendStatus::kBusOff    ? FaultKind::kBusOff
                                                            : FaultKind::kSendFailed;
  push_fault(kind, bus, drive, static_cast<std::uint16_t>(frame.id), now_ns);
  write_faults_.push(
      pending_.items[static_cast<std::size_t>(pending_.count > 0 ? pending_.count - 1 : 0)]);
}

void DriveSystem::Impl::send_tx_frames(int bus, std::size_t count, TimeNs now_ns) noexcept {
  CanChannel& channel = *buses_[static_cast<std::size_t>(bus)].channel;
  std::size_t at = 0;
  while (at < count) {
    SendStatus status = SendStatus::kOk;
    at += channel.send_batch(std::span<const CanFrame>(tx_frames_.data() + at, count - at), status);
    if (at < count) {
      send_failed(bus, tx_frames_[at], tx_drive_[at], status, now_ns);
      ++at;  // the refused frame is reported; the others still get their chance
    }
  }
}

void DriveSystem::Impl::update_status(DriveRuntime& d, std::uint16_t statusword,
                                      TimeNs now_ns) noexcept {
  const int idx = d.config->joint;
  d.statusword = statusword;
  d.state = decode_statusword(statusword);
  const bool in_fault =
      d.state == Cia402State::kFault || d.state == Cia402State::kFaultReactionActive;
  if (d.state == Cia402State::kReadyToSwitchOn || d.state == Cia402State::kSwitchedOn ||
      d.state == Cia402State::kOperationEnabled || d.state == Cia402State::kQuickStopActive ||
      d.state == Cia402State::kFaultReactionActive) {
    d.energised = true;
  }
  if (in_fault && !d.fault_reported) {
    d.fault_reported = true;
    push_fault(FaultKind::kDriveFault, d.bus, idx, statusword, now_ns);
  } else if (!in_fault) {
    d.fault_reported = false;
  }
  const bool following = (statusword & statusword::kFollowingError) != 0;
  if (following && !d.following_reported) {
    d.following_reported = true;
    push_fault(FaultKind::kFollowingError, d.bus, idx, statusword, now_ns);
  } else if (!following) {
    d.following_reported = false;
  }
  if (d.expect_enabled && d.state != Cia402State::kOperationEnabled && !d.left_reported) {
    d.left_reported = true;
    push_fault(FaultKind::kLeftOperationEnabled, d.bus, idx, statusword, now_ns);
  }
}

void DriveSystem::Impl::dispatch(int bus, const CanFrame& frame, TimeNs now_ns) noexcept {
  BusRuntime& b = buses_[static_cast<std::size_t>(bus)];
  if (frame.extended || frame.rtr) {
    return;
  }
  const std::uint32_t function = frame.id & cob::kFunctionMask;
  const std::uint32_t node = frame.id & cob::kNodeMask;
  if (function == cob::kSdoTx) {
    (void)b.sdo->offer(frame);
    return;
  }
  const int idx = b.drive_of_node[node];
  if (idx < 0 || node == 0) {
    return;
  }
  DriveRuntime& d = drives_[static_cast<std::size_t>(idx)];
  if (function == cob::kHeartbeat) {
    const auto state = static_cast<NmtState>(frame.len > 0 ? frame.data[0] & 0x7FU : 0xFFU);
    // A boot-up only answers the reset when it was received after the reset was sent (one
    // stamped at that very instant was sent with it, not in answer to it); an unknown stamp (0)
    // or one on another time base (later than now) cannot tell, so it counts.
    const TimeNs stamp = frame.timestamp_ns;
    if (state == NmtState::kBootUp) {
      if (stamp == 0 || stamp > now_ns || stamp > d.reset_sent_ns) {
        d.boot_seen = true;
      } else {
        d.stale_boot_stamp_ns = stamp;
        d.stale_boot_taken_ns = now_ns;
      }
    }
    d.last_heartbeat_ns = stamp != 0 && stamp <= now_ns ? stamp : now_ns;
    d.heartbeat_timed_out = false;
    if (state == NmtState::kOperational) {
      d.nmt_start_deadline_ns = 0;  // the NMT start took effect
    } else if (d.nmt_start_deadline_ns != 0 && state == NmtState::kPreOperational) {
      // Sent before the drive took the NMT start (they crossed on the bus): no state change yet;
      // check_timeouts() faults if no operational heartbeat follows by the deadline.
      d.pending_state = state;
      return;
    }
    if (configured_ && state != NmtState::kOperational && d.nmt == NmtState::kOperational) {
      d.nmt_start_deadline_ns = 0;
      push_fault(FaultKind::kNodeStateChanged, bus, idx, static_cast<std::uint16_t>(state), now_ns);
    }
    d.nmt = state;
  } else if (function == cob::kEmcy) {
    const auto msg = decode_emcy(frame);
    if (msg && msg->code != emcy_code::kErrorReset) {
      DriveFault f{};
      f.kind = FaultKind::kEmcy;
      f.bus = bus;
      f.drive = idx;
      f.node = d.node;
      f.code = msg->code;
      f.error_register = msg->error_register;
      f.vendor = msg->vendor;
      f.time_ns = now_ns;
      f.name = emcy_code_name(msg->code);
      pending_.push(f);
    }
  } else if (frame.id == d.layout.tpdo_cyclic.cob_id) {
    d.nmt_start_deadline_ns = 0;  // a node sends PDOs only when operational: the start took effect
    std::uint32_t actual = 0;
    if (frame.len != d.pdo.tpdo_len || !get_pdo_field(frame, d.pdo.actual, actual)) {
      push_fault(FaultKind::kPdoLength, bus, idx, frame.len, now_ns);
      return;
    }
    d.position = static_cast<std::int32_t>(actual);
    d.fresh = true;
    d.last_tpdo_sync = sync_count_;
    d.missed = 0;
    d.missed_reported = false;
    std::uint32_t status = 0;
    if (d.layout.control_status_cyclic && get_pdo_field(frame, d.pdo.status_cyclic, status)) {
      update_status(d, static_cast<std::uint16_t>(status), now_ns);
    }
  } else if (!d.layout.control_status_cyclic && frame.id == d.layout.tpdo_event.cob_id) {
    d.nmt_start_deadline_ns = 0;
    std::uint32_t status = 0;
    if (frame.len != d.pdo.tpdo_event_len || !get_pdo_field(frame, d.pdo.status_event, status)) {
      push_fault(FaultKind::kPdoLength, bus, idx, frame.len, now_ns);
      return;
    }
    update_status(d, static_cast<std::uint16_t>(status), now_ns);
  }
}

void DriveSystem::Impl::drain(TimeNs now_ns) noexcept {
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    // Bound the work per call: a babbling bus must not stall the cycle.
    for (std::size_t total = 0; total < 512;) {
      const std::size_t n = buses_[b].channel->receive_batch(rx_frames_);
      for (std::size_t i = 0; i < n; ++i) {
        dispatch(static_cast<int>(b), rx_frames_[i], now_ns);
      }
      total += n;
      if (n < rx_frames_.size()) {
        break;  // nothing more pending
      }
    }
  }
}

void DriveSystem::Impl::check_timeouts(TimeNs now_ns) noexcept {
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    BusRuntime& bus = buses_[b];
    const BusState st = bus.channel->bus_state();
    const std::uint32_t errors = bus.channel->take_errors();
    const int bi = static_cast<int>(b);
    if (st != bus.last_state || (errors & kCanErrBusOff) != 0) {
      if (st == BusState::kBusOff || (errors & kCanErrBusOff) != 0) {
        push_fault(FaultKind::kBusOff, bi, -1, static_cast<std::uint16_t>(errors), now_ns);
      } else if (st == BusState::kErrorPassive) {
        push_fault(FaultKind::kErrorPassive, bi, -1, static_cast<std::uint16_t>(errors), now_ns);
      }
      bus.last_state = st;
    } else if ((errors & kCanErrPassive) != 0 && st != BusState::kErrorPassive) {
      push_fault(FaultKind::kErrorPassive, bi, -1, static_cast<std::uint16_t>(errors), now_ns);
    }
    if ((errors & kBusErrorFlags) != 0) {
      push_fault(FaultKind::kBusError, bi, -1, static_cast<std::uint16_t>(errors), now_ns);
    }
  }
  if (!configured_) {
    return;
  }
  const TimeNs hb_timeout_ns = static_cast<TimeNs>(config_.heartbeat_timeout_ms) * 1'000'000;
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    DriveRuntime& d = drives_[i];
    const int idx = static_cast<int>(i);
    if (hb_timeout_ns > 0 && !d.heartbeat_timed_out &&
        now_ns - d.last_heartbeat_ns > hb_timeout_ns) {
      d.heartbeat_timed_out = true;
      const TimeNs since_ms = (now_ns - d.last_heartbeat_ns) / 1'000'000;
      push_fault(FaultKind::kHeartbeatTimeout, d.bus, idx,
                 static_cast<std::uint16_t>(since_ms < 65535 ? since_ms : 65535), now_ns);
    }
    if (d.nmt_start_deadline_ns != 0 && now_ns >= d.nmt_start_deadline_ns) {
      // No operational heartbeat since the NMT start: the drive did not start.
      d.nmt_start_deadline_ns = 0;
      d.nmt = d.pending_state;
      push_fault(FaultKind::kNodeStateChanged, d.bus, idx,
                 static_cast<std::uint16_t>(d.pending_state), now_ns);
    }
    const auto every = static_cast<std::uint64_t>(
        buses_[static_cast<std::size_t>(d.bus)].config->feedback_every_n_sync);
    d.missed = static_cast<int>((sync_count_ - d.last_tpdo_sync) / every);
    if (d.missed >= config_.tpdo_miss_limit && !d.missed_reported) {
      d.missed_reported = true;
      push_fault(FaultKind::kMissedTpdo, d.bus, idx, static_cast<std::uint16_t>(d.missed), now_ns);
    }
  }
}

void DriveSystem::Impl::produce_heartbeat(TimeNs now_ns) noexcept {
  if (config_.master_heartbeat_ms == 0 || now_ns < next_master_heartbeat_ns_) {
    return;
  }
  const TimeNs period = static_cast<TimeNs>(config_.master_heartbeat_ms) * 1'000'000;
  next_master_heartbeat_ns_ += period;
  if (next_master_heartbeat_ns_ <= now_ns) {
    next_master_heartbeat_ns_ = now_ns + period;
  }
  CanFrame hb{};
  hb.id = cob::kHeartbeat + config_.master_node_id;
  hb.len = 1;
  hb.data[0] = static_cast<std::uint8_t>(NmtState::kOperational);
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    (void)send(static_cast<int>(b), hb, -1, now_ns);
  }
}

bool DriveSystem::Impl::send_controlword_pdo(DriveRuntime& d, std::uint16_t cw,
                                             TimeNs now_ns) noexcept {
  d.controlword = cw;
  if (d.layout.control_status_cyclic) {
    return true;  // goes out with the next cyclic RPDO
  }
  CanFrame f{};
  f.id = d.layout.rpdo_event.cob_id;
  f.len = d.pdo.rpdo_event_len;
  (void)put_pdo_field(f, d.pdo.control_event, cw);
  return send(d.bus, f, d.config->joint, now_ns) == SendStatus::kOk;
}

const CycleFeedback& DriveSystem::read_feedback() noexcept {
  Impl& m = *impl_;
  const TimeNs now = m.clock_.now_ns();
  for (DriveRuntime& d : m.drives_) {
    d.fresh = false;
  }
  m.drain(now);
  m.check_timeouts(now);
  CycleFeedback& fb = m.feedback_;
  fb.time_ns = now;
  fb.cycle = m.sync_count_;
  fb.all_operation_enabled = true;
  for (std::size_t i = 0; i < m.drives_.size(); ++i) {
    const DriveRuntime& d = m.drives_[i];
    fb.positions[i] = counts_to_joint(static_cast<int>(i), d.position);
    DriveStatus& s = fb.drives[i];
    s.state = d.state;
    s.statusword = d.statusword;
    s.nmt = d.nmt;
    s.heartbeat_ok = !d.heartbeat_timed_out && d.nmt != NmtState::kUnknown;
    s.feedback_fresh = d.fresh;
    s.missed_tpdo = d.missed;
    s.position_counts = d.position;
    s.target_counts = d.target;
    s.last_heartbeat_ns = d.last_heartbeat_ns;
    fb.all_operation_enabled =
        fb.all_operation_enabled && d.state == Cia402State::kOperationEnabled;
  }
  fb.faults = m.pending_;
  m.pending_.clear();
  return fb;
}

int DriveSystem::write_commands(std::span<const double> joint_targets) noexcept {
  Impl& m = *impl_;
  const TimeNs now = m.clock_.now_ns();
  m.write_faults_.clear();
  const int before = m.pending_.count + m.pending_.overflow;
  const std::size_t n = m.drives_.size();
  for (std::size_t j = 0; j < n; ++j) {
    DriveRuntime& d = m.drives_[j];
    const DriveConfig& c = *d.config;
    const int idx = static_cast<int>(j);
    if (j >= joint_targets.size() || !std::isfinite(joint_targets[j])) {
      if (!d.invalid) {
        m.push_fault(FaultKind::kInvalidCommand, d.bus, idx, 0, now);
        m.write_faults_.push(m.pending_.items[static_cast<std::size_t>(m.pending_.count - 1)]);
      }
      d.invalid = true;
    } else {
      d.invalid = false;
      double v = joint_targets[j];
      const bool clamped = v < c.min_position || v > c.max_position;
      v = v < c.min_position ? c.min_position : (v > c.max_position ? c.max_position : v);
      if (clamped && !d.limited) {
        m.push_fault(FaultKind::kCommandLimited, d.bus, idx, 0, now);
        m.write_faults_.push(m.pending_.items[static_cast<std::size_t>(m.pending_.count - 1)]);
      }
      d.limited = clamped;
      m.commanded_[j] = v;
      d.target = joint_to_counts(idx, v);
    }
  }
  if (m.configured_) {
    for (std::size_t b = 0; b < m.buses_.size(); ++b) {
      std::size_t count = 0;
      const BusRuntime& bus = m.buses_[b];
      if (bus.fd_len > 0) {
        // CAN FD: every target of the bus in one frame, each drive reads its own slot.
        CanFrame& f = m.tx_frames_[count];
        f = CanFrame{};
        f.id = bus.fd_cob_id;
        f.fd = true;
        f.brs = true;
        f.len = bus.fd_len;
        for (const DriveRuntime& d : m.drives_) {
          if (d.bus == static_cast<int>(b)) {
            (void)put_pdo_field(f, d.pdo.target, static_cast<std::uint32_t>(d.target));
          }
        }
        m.tx_drive_[count++] = -1;
      }
      for (DriveRuntime& d : m.drives_) {
        if (d.bus != static_cast<int>(b) || bus.fd_len > 0) {
          continue;
        }
        CanFrame& f = m.tx_frames_[count];
        f = CanFrame{};
        f.id = d.layout.rpdo_cyclic.cob_id;
        f.len = d.pdo.rpdo_len;
        (void)put_pdo_field(f, d.pdo.target, static_cast<std::uint32_t>(d.target));
        if (d.layout.control_status_cyclic) {
          (void)put_pdo_field(f, d.pdo.control_cyclic, d.controlword);
        }
        m.tx_drive_[count++] = d.config->joint;
      }
      if (m.buses_[b].config->sync) {
        CanFrame& sync = m.tx_frames_[count];
        sync = CanFrame{};
        sync.id = cob::kSync;
        m.tx_drive_[count++] = -1;
      }
      // The cycle's RPDOs and SYNC in one batch: one system call per bus on SocketCAN.
      m.send_tx_frames(static_cast<int>(b), count, now);
    }
    ++m.sync_count_;
  }
  m.produce_heartbeat(now);
  return m.pending_.count + m.pending_.overflow - before;
}

int DriveSystem::write_commands(const teleop::JointVector& joint_targets) noexcept {
  return write_commands(std::span<const double>(joint_targets.data(), teleop::kSlaveJoints));
}

void DriveSystem::request_quick_stop() noexcept {
  Impl& m = *impl_;
  const TimeNs now = m.clock_.now_ns();
  for (DriveRuntime& d : m.drives_) {
    d.expect_enabled = false;
    (void)m.send_controlword_pdo(d, controlword::kQuickStop, now);
  }
}

double DriveSystem::counts_to_joint(int joint, std::int32_t counts) const noexcept {
  const DriveConfig& c = *impl_->drives_[static_cast<std::size_t>(joint)].config;
  return c.offset + static_cast<double>(c.sign) * static_cast<double>(counts) / c.counts_per_unit;
}

std::int32_t DriveSystem::joint_to_counts(int joint, double value) const noexcept {
  return canopen::joint_to_counts(*impl_->drives_[static_cast<std::size_t>(joint)].config, value);
}

std::span<const double> DriveSystem::commanded_positions() const noexcept {
  return impl_->commanded_;
}
const FaultList& DriveSystem::last_write_faults() const noexcept {
  return impl_->write_faults_;
}
int DriveSystem::joints() const noexcept {
  return static_cast<int>(impl_->drives_.size());
}
const DriveSystemConfig& DriveSystem::config() const noexcept {
  return impl_->config_;
}

}  // namespace teleop::hal::canopen
