#include "teleop/hal/sim/emulated_drive.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include "teleop/core/error.hpp"
#include "teleop/hal/canopen/emcy.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/sdo.hpp"

namespace teleop::hal::sim {

namespace co = hal::canopen;
namespace od = hal::canopen::od;
namespace abort_code = hal::canopen::sdo_abort;
using co::Cia402State;

namespace {
constexpr std::uint32_t kInvalid = co::pdo_comm::kCobIdInvalid;

/// The servo model of `m` in encoder counts: the plant's unit is one count.
control::ServoPlantParams plant_params(const MotorParams& m) {
  const control::ServoPlantParams& servo = m.servo;
  if (!std::isfinite(servo.counts_per_unit) || servo.counts_per_unit <= 0.0) {
    throw teleop::Error(
        "MotorParams.servo.counts_per_unit (the drive's encoder [counts/unit]) must be finite and "
        "> 0, got " +
        std::to_string(servo.counts_per_unit));
  }
  control::ServoPlantParams p = servo;
  p.max_velocity_rad_s = servo.max_velocity_rad_s * servo.counts_per_unit;  // [counts/s]
  p.counts_per_unit = 1.0;  // quantized to whole counts
  return p;
}

/// The communication objects (CiA 301) of node `id`: device type, error register, SYNC, cycle
/// period, heartbeats, identity, SYNC counter, and a vendor write-only entry (SDO abort tests).
void add_communication_objects(ObjectDictionary& d, co::NodeId id) {
  d.add(od::kDeviceType, 0, 4, Access::kConst, 0x00020192U);  // CiA 402 servo drive
  d.add(od::kErrorRegister, 0, 1, Access::kReadOnly, 0, true);
  d.add(0x1005, 0, 4, Access::kReadWrite, co::cob::kSync);
  d.add(od::kCommunicationCyclePeriod, 0, 4, Access::kReadWrite, 0);
  d.add(od::kConsumerHeartbeat, 0, 1, Access::kReadOnly, 1);
  d.add(od::kConsumerHeartbeat, 1, 4, Access::kReadWrite, 0);
  d.add(od::kProducerHeartbeat, 0, 2, Access::kReadWrite, 0);
  d.add(od::kIdentity, 0, 1, Access::kReadOnly, 4);
  d.add(od::kIdentity, 1, 4, Access::kReadOnly, 0x00000DEDU);  // vendor id (emulator)
  d.add(od::kIdentity, 2, 4, Access::kReadOnly, 0x00000402U);  // product code
  d.add(od::kIdentity, 3, 4, Access::kReadOnly, 0x00010000U);  // revision
  d.add(od::kIdentity, 4, 4, Access::kReadOnly, id);           // serial
  d.add(od::kSyncCounterOverflow, 0, 1, Access::kReadWrite, 0);
  d.add(0x2000, 0, 4, Access::kWriteOnly, 0);  // vendor: write-only password (SDO abort tests)
}

/// RPDO and TPDO `n` (1..4) of node `id`: communication parameters (PDOs 3 and 4 invalid) and
/// default mappings, which differ from the master's layout on purpose (the master must remap).
void add_pdo_objects(ObjectDictionary& d, co::NodeId id, int n) {
  const auto k = static_cast<std::uint16_t>(n - 1);
  const std::uint32_t rcob = co::cob::rpdo(n, id) | (n <= 2 ? 0U : kInvalid);
  const std::uint32_t tcob = co::cob::tpdo(n, id) | (n <= 2 ? 0U : kInvalid);
  d.add(od::kRpdoComm + k, 0, 1, Access::kReadOnly, 2);
  d.add(od::kRpdoComm + k, 1, 4, Access::kReadWrite, rcob);
  d.add(od::kRpdoComm + k, 2, 1, Access::kReadWrite, 255);
  d.add(od::kTpdoComm + k, 0, 1, Access::kReadOnly, 5);
  d.add(od::kTpdoComm + k, 1, 4, Access::kReadWrite, tcob);
  d.add(od::kTpdoComm + k, 2, 1, Access::kReadWrite, 255);
  d.add(od::kTpdoComm + k, 3, 2, Access::kReadWrite, 0);
  d.add(od::kTpdoComm + k, 5, 2, Access::kReadWrite, 0);
  const std::uint32_t r1 = n == 1 ? 0x60400010U : (n == 2 ? 0x60400010U : 0U);
  const std::uint32_t r2 = n == 2 ? 0x607A0020U : 0U;
  const std::uint32_t t1 = n == 1 ? 0x60410010U : (n == 2 ? 0x60410010U : 0U);
  const std::uint32_t t2 = n == 2 ? 0x60640020U : 0U;
  d.add(od::kRpdoMap + k, 0, 1, Access::kReadWrite, n == 1 ? 1U : (n == 2 ? 2U : 0U));
  d.add(od::kTpdoMap + k, 0, 1, Access::kReadWrite, n == 1 ? 1U : (n == 2 ? 2U : 0U));
  for (std::uint8_t s = 1; s <= co::kMaxPdoEntries; ++s) {
    d.add(od::kRpdoMap + k, s, 4, Access::kReadWrite, s == 1 ? r1 : (s == 2 ? r2 : 0U));
    d.add(od::kTpdoMap + k, s, 4, Access::kReadWrite, s == 1 ? t1 : (s == 2 ? t2 : 0U));
  }
}

/// The CiA 402 objects of a cyclic synchronous position drive at `initial_position` [counts].
void add_drive_objects(ObjectDictionary& d, std::int32_t initial_position) {
  d.add(od::kAbortConnection, 0, 2, Access::kReadWrite, 1, false, true);
  d.add(od::kControlword, 0, 2, Access::kReadWrite, 0, true);
  d.add(od::kStatusword, 0, 2, Access::kReadOnly, 0, true);
  d.add(od::kQuickStopOption, 0, 2, Access::kReadWrite, 6, false, true);
  d.add(od::kModesOfOperation, 0, 1, Access::kReadWrite, 0, true, true);
  d.add(od::kModesDisplay, 0, 1, Access::kReadOnly, 0, true, true);
  d.add(od::kPositionDemand, 0, 4, Access::kReadOnly, 0, true, true);
  d.add(od::kPositionActual, 0, 4, Access::kReadOnly, 0, true, true);
  d.add(od::kFollowingErrorWindow, 0, 4, Access::kReadWrite, 0xFFFFFFFFU);
  d.add(od::kFollowingErrorTimeout, 0, 2, Access::kReadWrite, 10);
  d.add(od::kVelocityActual, 0, 4, Access::kReadOnly, 0, true, true);
  d.add(od::kTargetPosition, 0, 4, Access::kReadWrite, static_cast<std::uint32_t>(initial_position),
        true, true);
  d.add(od::kInterpolationPeriod, 0, 1, Access::kReadOnly, 2);
  d.add(od::kInterpolationPeriod, 1, 1, Access::kReadWrite, 1);
  d.add(od::kInterpolationPeriod, 2, 1, Access::kReadWrite, 0xFD, false, true);  // -3
  d.add(od::kFollowingErrorActual, 0, 4, Access::kReadOnly, 0, true, true);
  d.add(od::kSupportedModes, 0, 4, Access::kReadOnly, 1U << (co::kModeCsp - 1));
}

}  // namespace

EmulatedDrive::EmulatedDrive(const DriveParams& params, FrameSender sender)
    : params_(params),
      sender_(std::move(sender)),
      plant_(plant_params(params.motor), static_cast<double>(params.motor.initial_position)),
      target_(params.motor.initial_position) {
  build_dictionary();
}

void EmulatedDrive::build_dictionary() {
  const co::NodeId id = params_.node;
  ObjectDictionary& d = od_;
  add_communication_objects(d, id);
  for (int n = 1; n <= 4; ++n) {
    add_pdo_objects(d, id, n);
    const auto k = static_cast<std::uint16_t>(n - 1);
    const auto comm_check = [this](std::uint16_t comm) {
      return [this, comm](const OdEntry& e, std::uint32_t v) -> std::uint32_t {
        if (e.sub == 1) {
          const std::uint32_t cur = od_.get(comm, 1);
          const bool valid_now = (cur & kInvalid) == 0;
          const bool valid_new = (v & kInvalid) == 0;
          if ((v & 0x3FFFF800U) != 0) {
            return abort_code::kInvalidValue;  // 29-bit ids / reserved bits not supported
          }
          if (valid_now && valid_new && (v & 0x7FFU) != (cur & 0x7FFU)) {
            return abort_code::kInvalidValue;  // COB-ID changes only while the PDO is invalid
          }
        }
        if (e.sub == 2 && v > 240 && v < 254) {
          return abort_code::kInvalidValue;
        }
        return 0;
      };
    };
    d.set_check(od::kRpdoComm + k, comm_check(static_cast<std::uint16_t>(od::kRpdoComm + k)));
    d.set_check(od::kTpdoComm + k, comm_check(static_cast<std::uint16_t>(od::kTpdoComm + k)));
    const auto map_check = [this](std::uint16_t map) {
      return [this, map](const OdEntry& e, std::uint32_t v) -> std::uint32_t {
        return check_mapping_write(map, e.sub, v);
      };
    };
    d.set_check(od::kRpdoMap + k, map_check(static_cast<std::uint16_t>(od::kRpdoMap + k)));
    d.set_check(od::kTpdoMap + k, map_check(static_cast<std::uint16_t>(od::kTpdoMap + k)));
  }
  add_drive_objects(d, params_.motor.initial_position);
  d.set_hook(od::kControlword,
             [this](const OdEntry& e) { on_controlword(static_cast<std::uint16_t>(e.value)); });
  d.set_hook(od::kTargetPosition,
             [this](const OdEntry& e) { target_ = static_cast<std::int32_t>(e.value); });
  d.set_check(od::kModesOfOperation, [](const OdEntry&, std::uint32_t v) -> std::uint32_t {
    const auto mode = static_cast<std::int8_t>(v & 0xFFU);
    return mode == co::kModeCsp || mode == 0 ? 0U : abort_code::kInvalidValue;
  });
  d.set_hook(od::kModesOfOperation, [this](const OdEntry&) {
    mode_display_at_ns_ = now_ns_ + params_.mode_switch_delay_ns;
  });
  d.set_check(od::kInterpolationPeriod, [](const OdEntry& e, std::uint32_t v) -> std::uint32_t {
    if (e.sub == 2) {
      const auto exponent = static_cast<std::int8_t>(v & 0xFFU);
      return exponent >= -6 && exponent <= 0 ? 0U : abort_code::kInvalidValue;
    }
    return v == 0 ? abort_code::kValueTooLow : 0U;
  });
  d.set_hook(od::kProducerHeartbeat, [this](const OdEntry& e) {
    next_heartbeat_ns_ = now_ns_ + static_cast<hal::TimeNs>(e.value) * 1'000'000;
  });
  d.set_hook(od::kConsumerHeartbeat, [this](const OdEntry&) {
    master_last_heartbeat_ns_ = -1;  // monitoring starts with the next heartbeat received
    master_lost_ = false;
  });
}

std::uint32_t EmulatedDrive::check_mapping_write(std::uint16_t index, std::uint8_t sub,
                                                 std::uint32_t value) const {
  const bool tpdo = index >= od::kTpdoMap;
  const std::uint16_t comm = static_cast<std::uint16_t>(
      index - (tpdo ? od::kTpdoMap : od::kRpdoMap) + (tpdo ? od::kTpdoComm : od::kRpdoComm));
  if ((od_.get(comm, 1) & kInvalid) == 0) {
    return abort_code::kDeviceState;  // the PDO must be disabled (bit 31) while it is remapped
  }
  const auto check_entry = [this, tpdo](std::uint32_t encoded, int& bits) -> std::uint32_t {
    const co::PdoEntry pe = co::PdoEntry::decode(encoded);
    if (co::is_data_type_index(pe.index)) {
      // Dummy mapping (CiA 301): RPDO bytes to skip; the length must be the data type's.
      const int dummy_bits = co::dummy_mapping_bits(pe.index);
      if (tpdo || pe.sub != 0 || dummy_bits == 0 || pe.bits != dummy_bits) {
        return abort_code::kNotMappable;
      }
      bits += pe.bits;
      return 0;
    }
    const OdEntry* e = od_.find(pe.index, pe.sub);
    if (e == nullptr || !e->mappable || pe.bits != 8U * e->size) {
      return abort_code::kNotMappable;
    }
    if (!tpdo && (e->access == Access::kReadOnly || e->access == Access::kConst)) {
      return abort_code::kNotMappable;
    }
    bits += pe.bits;
    return 0;
  };
  if (sub == 0) {
    // Entries: 8 in a classical frame, up to kMaxPdoEntries in an FD RPDO.
    if (value > (!tpdo && params_.fd ? static_cast<std::uint32_t>(co::kMaxPdoEntries) : 8U)) {
      return abort_code::kMappingTooLong;
    }
    int bits = 0;
    for (std::uint32_t s = 1; s <= value; ++s) {
      const std::uint32_t code = check_entry(od_.get(index, static_cast<std::uint8_t>(s)), bits);
      if (code != 0) {
        return code;
      }
    }
    // A classical frame carries 8 bytes; on CAN FD an RPDO may use all 64.
    const int max_bits = !tpdo && params_.fd ? 8 * hal::kCanFdMaxLen : 8 * hal::kCanMaxLen;
    return bits > max_bits ? abort_code::kMappingTooLong : 0U;
  }
  if (od_.get(index, 0) != 0) {
    return abort_code::kDeviceState;  // entries change only while sub 0 is 0
  }
  int bits = 0;
  return value == 0 ? 0U : check_entry(value, bits);
}

std::uint16_t EmulatedDrive::statusword() const noexcept {
  std::uint16_t sw = co::statusword::for_state(state_);
  sw = static_cast<std::uint16_t>(sw | co::statusword::kRemote);
  if (state_ == Cia402State::kOperationEnabled) {
    sw = static_cast<std::uint16_t>(sw | co::statusword::kCspTargetIgnored);
  }
  if (following_error_) {
    sw = static_cast<std::uint16_t>(sw | co::statusword::kFollowingError);
  }
  return sw;
}

std::int32_t EmulatedDrive::position() const noexcept {
  return static_cast<std::int32_t>(std::llround(plant_.measured()));
}

void EmulatedDrive::send(const hal::CanFrame& frame) {
  if (!mute_.load(std::memory_order_relaxed)) {
    sender_(frame);
  }
}

void EmulatedDrive::send_emcy(std::uint16_t code, std::uint8_t register_bits) {
  const auto reg = static_cast<std::uint8_t>(od_.get(od::kErrorRegister, 0) | register_bits);
  od_.set(od::kErrorRegister, 0, reg);
  co::EmcyMessage msg{};
  msg.node = params_.node;
  msg.code = code;
  msg.error_register = reg;
  send(co::encode_emcy(msg));
}

void EmulatedDrive::power_on(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  powered_ = true;
  boot_at_ns_ = now_ns + params_.boot_delay_ns;
  nmt_ = co::NmtState::kUnknown;
  state_ = Cia402State::kNotReadyToSwitchOn;
}

void EmulatedDrive::power_on_booted(hal::TimeNs now_ns) {
  power_on(now_ns);
  boot(now_ns, false);
}

void EmulatedDrive::boot(hal::TimeNs now_ns, bool announce) {
  boot_at_ns_ = -1;
  nmt_ = co::NmtState::kPreOperational;
  if (state_ == Cia402State::kNotReadyToSwitchOn) {
    state_ = Cia402State::kSwitchOnDisabled;  // self-test done: transition 1
  }
  hal::CanFrame f{};
  f.id = co::cob::kHeartbeat + params_.node;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(co::NmtState::kBootUp);
  if (announce) {
    send(f);
  }
  const auto period = static_cast<hal::TimeNs>(od_.get(od::kProducerHeartbeat, 0)) * 1'000'000;
  next_heartbeat_ns_ = now_ns + period;
  master_last_heartbeat_ns_ = -1;
  master_lost_ = false;
  last_event_tpdo_ = {};
  pending_rpdo_ = {};
  tpdo_sync_count_ = {};
}

void EmulatedDrive::on_nmt(std::uint8_t command, hal::TimeNs now_ns) {
  switch (static_cast<co::NmtCommand>(command)) {
    case co::NmtCommand::kStart:
      if (nmt_start_refused()) {
        break;
      }
      if (nmt_ == co::NmtState::kPreOperational || nmt_ == co::NmtState::kStopped) {
        nmt_ = co::NmtState::kOperational;
        last_event_tpdo_ = {};  // event-driven TPDOs go out once on entering operational
        for (auto& due : event_timer_due_ns_) {
          due = now_ns;
        }
      }
      break;
    case co::NmtCommand::kStop:
      if (nmt_ != co::NmtState::kUnknown) {
        nmt_ = co::NmtState::kStopped;
      }
      break;
    case co::NmtCommand::kEnterPreOperational:
      if (nmt_ != co::NmtState::kUnknown) {
        nmt_ = co::NmtState::kPreOperational;
      }
      break;
    case co::NmtCommand::kResetNode:
      od_.reset(false);
      power_down_at_ns_ = -1;
      state_ = Cia402State::kNotReadyToSwitchOn;
      following_error_ = false;
      target_ = position();
      nmt_ = co::NmtState::kUnknown;
      boot_at_ns_ = now_ns + params_.boot_delay_ns;
      break;
    case co::NmtCommand::kResetCommunication:
      od_.reset(true);
      nmt_ = co::NmtState::kUnknown;
      boot_at_ns_ = now_ns + params_.boot_delay_ns;
      break;
  }
}

void EmulatedDrive::on_sdo(const hal::CanFrame& frame) {
  const co::SdoMessage req = co::decode_sdo(frame);
  co::SdoMessage reply{};
  reply.index = req.index;
  reply.sub = req.sub;
  std::uint32_t code = 0;
  switch (req.kind) {
    case co::SdoMessage::Kind::kUploadRequest: {
      od_.set(od::kStatusword, 0, statusword());
      od_.set(od::kPositionActual, 0, static_cast<std::uint32_t>(position()));
      od_.set(
          od::kVelocityActual, 0,
          static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(plant_.velocity()))));
      od_.set(od::kFollowingErrorActual, 0, static_cast<std::uint32_t>(target_ - position()));
      od_.set(od::kPositionDemand, 0, static_cast<std::uint32_t>(target_));
      std::uint8_t size = 0;
      code = od_.sdo_read(req.index, req.sub, reply.value, size);
      reply.kind = co::SdoMessage::Kind::kUploadReply;
      reply.size = size;
      break;
    }
    case co::SdoMessage::Kind::kDownloadRequest:
      code = od_.sdo_write(req.index, req.sub, req.value, req.size);
      reply.kind = co::SdoMessage::Kind::kDownloadReply;
      if (code == 0) {
        after_sdo_write(req.index);
      }
      break;
    case co::SdoMessage::Kind::kAbort:
      return;  // the client gave up: nothing to answer
    default:
      code = abort_code::kBadCommand;  // segmented/block transfers are not supported
      break;
  }
  if (code != 0) {
    reply.kind = co::SdoMessage::Kind::kAbort;
    reply.value = code;
  }
  send(co::encode_sdo(co::cob::kSdoTx + params_.node, reply));
}

void EmulatedDrive::handle(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  if (!powered_ || mute_.load(std::memory_order_relaxed) || frame.extended || frame.rtr) {
    return;
  }
  const std::uint32_t id = frame.id;
  if (id == co::cob::kNmt) {
    if (frame.len == 2 && (frame.data[1] == 0 || frame.data[1] == params_.node)) {
      on_nmt(frame.data[0], now_ns);
    }
    return;
  }
  if (nmt_ == co::NmtState::kUnknown) {
    return;  // still booting
  }
  const std::uint32_t consumer = od_.get(od::kConsumerHeartbeat, 1);
  const std::uint32_t master = (consumer >> 16U) & 0x7FU;
  if ((consumer & 0xFFFFU) != 0 && id == co::cob::kHeartbeat + master) {
    master_last_heartbeat_ns_ = now_ns;
    master_lost_ = false;
    return;
  }
  if (id == co::cob::kSdoRx + params_.node) {
    if (nmt_ != co::NmtState::kStopped) {
      on_sdo(frame);
    }
    return;
  }
  if (nmt_ != co::NmtState::kOperational) {
    return;
  }
  if (id == (od_.get(0x1005, 0) & 0x7FFU)) {
    on_sync(now_ns);
    check_event_tpdos(now_ns);
    return;
  }
  for (int n = 1; n <= 4; ++n) {
    const std::uint32_t cob = od_.get(static_cast<std::uint16_t>(od::kRpdoComm + n - 1), 1);
    if ((cob & kInvalid) == 0 && (cob & 0x7FFU) == id) {
      on_rpdo(n, frame, now_ns);
      check_event_tpdos(now_ns);
      return;
    }
  }
}

void EmulatedDrive::on_rpdo(int n, const hal::CanFrame& frame, hal::TimeNs /*now_ns*/) {
  const auto k = static_cast<std::size_t>(n - 1);
  const auto map = static_cast<std::uint16_t>(od::kRpdoMap + n - 1);
  int bits = 0;
  for (std::uint32_t s = 1; s <= od_.get(map, 0); ++s) {
    bits += static_cast<int>(od_.get(map, static_cast<std::uint8_t>(s)) & 0xFFU);
  }
  const int bytes = (bits + 7) / 8;
  if (frame.len != bytes) {
    if (!rpdo_length_error_[k]) {
      rpdo_length_error_[k] = true;
      send_emcy(frame.len < bytes ? co::emcy_code::kPdoTooShort : co::emcy_code::kPdoTooLong,
                0x10);  // communication error
    }
    return;  // not processed
  }
  rpdo_length_error_[k] = false;
  const auto type = od_.get(static_cast<std::uint16_t>(od::kRpdoComm + n - 1), 2);
  if (type <= 240) {
    pending_rpdo_[k] = frame;  // synchronous: applied at the next SYNC
  } else {
    apply_rpdo(n, frame);
  }
}

void EmulatedDrive::apply_rpdo(int n, const hal::CanFrame& frame) {
  const auto map = static_cast<std::uint16_t>(od::kRpdoMap + n - 1);
  int offset = 0;
  const std::span<const std::uint8_t> data(frame.data.data(), frame.len);
  for (std::uint32_t s = 1; s <= od_.get(map, 0); ++s) {
    const co::PdoEntry e = co::PdoEntry::decode(od_.get(map, static_cast<std::uint8_t>(s)));
    if (!co::is_data_type_index(e.index)) {  // dummy entries are skipped
      od_.set(e.index, e.sub, co::unpack_bits(data, offset, e.bits), true);
    }
    offset += e.bits;
  }
}

hal::CanFrame EmulatedDrive::build_tpdo(int n) const {
  hal::CanFrame f{};
  const auto comm = static_cast<std::uint16_t>(od::kTpdoComm + n - 1);
  const auto map = static_cast<std::uint16_t>(od::kTpdoMap + n - 1);
  f.id = od_.get(comm, 1) & 0x7FFU;
  int offset = 0;
  const std::span<std::uint8_t> data(f.data.data(), hal::kCanMaxLen);
  for (std::uint32_t s = 1; s <= od_.get(map, 0); ++s) {
    const co::PdoEntry e = co::PdoEntry::decode(od_.get(map, static_cast<std::uint8_t>(s)));
    std::uint32_t v = 0;
    if (e.index == od::kStatusword) {
      v = statusword();
    } else if (e.index == od::kPositionActual) {
      v = static_cast<std::uint32_t>(position());
    } else if (e.index == od::kVelocityActual) {
      v = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(plant_.velocity())));
    } else if (e.index == od::kFollowingErrorActual) {
      v = static_cast<std::uint32_t>(target_ - position());
    } else if (e.index == od::kPositionDemand) {
      v = static_cast<std::uint32_t>(target_);
    } else {
      v = od_.get(e.index, e.sub);
    }
    co::pack_bits(data, offset, e.bits, v);
    offset += e.bits;
  }
  f.len = static_cast<std::uint8_t>((offset + 7) / 8);
  return f;
}

bool EmulatedDrive::send_tpdo(int n, bool cyclic) {
  hal::CanFrame f = build_tpdo(n);
  if (cyclic) {
    ++cyclic_tpdo_count_;
    const int every = drop_every_.load(std::memory_order_relaxed);
    if (every > 0 && cyclic_tpdo_count_ % static_cast<std::uint64_t>(every) == 0) {
      return false;  // injected loss
    }
    if (tpdo_wrong_length_.load(std::memory_order_relaxed) && f.len < hal::kCanMaxLen) {
      ++f.len;
    }
  }
  send(f);
  return true;
}

void EmulatedDrive::on_sync(hal::TimeNs now_ns) {
  ++syncs_;
  for (int n = 1; n <= 4; ++n) {
    auto& pending = pending_rpdo_[static_cast<std::size_t>(n - 1)];
    if (pending) {
      apply_rpdo(n, *pending);
      pending.reset();
    }
  }
  // Sample: TPDOs right after SYNC carry the position at this SYNC.
  for (int n = 1; n <= 4; ++n) {
    const auto comm = static_cast<std::uint16_t>(od::kTpdoComm + n - 1);
    const std::uint32_t type = od_.get(comm, 2);
    if ((od_.get(comm, 1) & kInvalid) != 0 || type == 0 || type > 240) {
      continue;
    }
    auto& count = tpdo_sync_count_[static_cast<std::size_t>(n - 1)];
    if (++count >= type) {
      count = 0;
      (void)send_tpdo(n, true);
    }
  }
  // Move for one interpolation period towards the target.
  const auto exponent = static_cast<std::int8_t>(od_.get(od::kInterpolationPeriod, 2) & 0xFFU);
  const double dt = static_cast<double>(od_.get(od::kInterpolationPeriod, 1)) *
                    std::pow(10.0, static_cast<double>(exponent));
  const bool csp = static_cast<std::int8_t>(od_.get(od::kModesDisplay, 0)) == co::kModeCsp;
  // In quick stop active the target is the stop position: the motor holds there.
  const bool moving = state_ == Cia402State::kOperationEnabled && csp && !stalled_.load();
  if (moving || state_ == Cia402State::kQuickStopActive) {
    (void)plant_.step(static_cast<double>(target_), dt);
  }
  // Following error: |target - actual| above the window for longer than the timeout.
  const std::uint32_t window = od_.get(od::kFollowingErrorWindow, 0);
  const auto error = std::llabs(static_cast<long long>(target_) - position());
  if (state_ == Cia402State::kOperationEnabled && window != 0xFFFFFFFFU &&
      error > static_cast<long long>(window)) {
    if (following_since_ns_ < 0) {
      following_since_ns_ = now_ns;
    }
    const auto timeout =
        static_cast<hal::TimeNs>(od_.get(od::kFollowingErrorTimeout, 0)) * 1'000'000;
    if (now_ns - following_since_ns_ >= timeout) {
      following_error_ = true;
      enter_fault(co::emcy_code::kFollowingError);
    }
  } else {
    following_since_ns_ = -1;
  }
}

void EmulatedDrive::check_event_tpdos(hal::TimeNs now_ns) {
  if (nmt_ != co::NmtState::kOperational) {
    return;
  }
  for (int n = 1; n <= 4; ++n) {
    const auto k = static_cast<std::size_t>(n - 1);
    const auto comm = static_cast<std::uint16_t>(od::kTpdoComm + n - 1);
    const std::uint32_t type = od_.get(comm, 2);
    if ((od_.get(comm, 1) & kInvalid) != 0 || (type != 254 && type != 255)) {
      continue;
    }
    const hal::CanFrame f = build_tpdo(n);
    const auto timer = static_cast<hal::TimeNs>(od_.get(comm, 5)) * 1'000'000;
    const bool changed = !last_event_tpdo_[k] || last_event_tpdo_[k]->len != f.len ||
                         last_event_tpdo_[k]->data != f.data;
    const bool timer_due = timer > 0 && now_ns >= event_timer_due_ns_[k];
    if (changed || timer_due) {
      last_event_tpdo_[k] = f;
      event_timer_due_ns_[k] = now_ns + timer;
      send(f);
    }
  }
}

void EmulatedDrive::on_controlword(std::uint16_t cw) {
  const co::Cia402Command cmd = co::decode_controlword(cw, last_controlword_);
  last_controlword_ = cw;
  if (ignore_controlword_.load()) {
    return;
  }
  if (state_ == Cia402State::kFault && cmd == co::Cia402Command::kFaultReset) {
    following_error_ = false;
    od_.set(od::kErrorRegister, 0, 0);
    send_emcy(co::emcy_code::kErrorReset, 0);
    od_.set(od::kErrorRegister, 0, 0);
  }
  const Cia402State next = co::next_state(state_, cmd);
  if (next != state_) {
    request_transition(next);
  }
  after_controlword(cmd);
}

void EmulatedDrive::request_transition(Cia402State next) {
  const bool powering_down =
      state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive;
  if (params_.power_down_delay_ns <= 0 || !powering_down) {
    power_down_at_ns_ = -1;
    enter(next);
    return;
  }
  // A repeated command keeps the running delay; another command restarts it.
  if (power_down_at_ns_ < 0 || power_down_to_ != next) {
    power_down_to_ = next;
    power_down_at_ns_ = now_ns_ + params_.power_down_delay_ns;
  }
}

void EmulatedDrive::enter(Cia402State state) {
  if (state == Cia402State::kOperationEnabled) {
    plant_.reset(plant_.position());  // power stage on: no jump from an old delay line
    following_since_ns_ = -1;
  }
  if (state == Cia402State::kQuickStopActive) {
    target_ = position();  // stop where we are and hold
  }
  state_ = state;
}

void EmulatedDrive::enter_fault(std::uint16_t emcy) {
  power_down_at_ns_ = -1;
  send_emcy(emcy, 0x01);
  state_ = Cia402State::kFault;  // the fault reaction (stop) is immediate in this model
  target_ = position();
}

void EmulatedDrive::tick(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  if (!powered_) {
    return;
  }
  if (boot_at_ns_ >= 0 && now_ns >= boot_at_ns_) {
    boot(now_ns);
  }
  if (nmt_ == co::NmtState::kUnknown) {
    return;
  }
  const std::uint32_t injected = injected_fault_.exchange(0);
  if (injected != 0) {
    enter_fault(static_cast<std::uint16_t>(injected & 0xFFFFU));
  }
  if (power_down_at_ns_ >= 0 && now_ns >= power_down_at_ns_) {
    power_down_at_ns_ = -1;
    if (state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive) {
      enter(power_down_to_);
    }
  }
  if (mode_display_at_ns_ >= 0 && now_ns >= mode_display_at_ns_) {
    mode_display_at_ns_ = -1;
    od_.set(od::kModesDisplay, 0, od_.get(od::kModesOfOperation, 0));
  }
  const auto period = static_cast<hal::TimeNs>(od_.get(od::kProducerHeartbeat, 0)) * 1'000'000;
  if (period > 0 && now_ns >= next_heartbeat_ns_) {
    hal::CanFrame f{};
    f.id = co::cob::kHeartbeat + params_.node;
    f.len = 1;
    f.data[0] = static_cast<std::uint8_t>(nmt_);
    send(f);
    next_heartbeat_ns_ += period;
    if (next_heartbeat_ns_ <= now_ns) {
      next_heartbeat_ns_ = now_ns + period;
    }
  }
  const auto consumer_ms = od_.get(od::kConsumerHeartbeat, 1) & 0xFFFFU;
  if (consumer_ms != 0 && master_last_heartbeat_ns_ >= 0 && !master_lost_ &&
      now_ns - master_last_heartbeat_ns_ > static_cast<hal::TimeNs>(consumer_ms) * 1'000'000) {
    master_lost_ = true;
    send_emcy(co::emcy_code::kHeartbeat, 0x11);
    if (state_ == Cia402State::kOperationEnabled) {
      enter(Cia402State::kQuickStopActive);  // master silent: stop and hold
    }
  }
  check_event_tpdos(now_ns);
}

}  // namespace teleop::hal::sim
