// Fuzz target: a DriveSystem (6 CiA 402 drives, two in-memory buses, emulated drives, SimClock)
// fed arbitrary frame sequences from a third endpoint on each bus, during start-up (configure +
// enable: SDO replies, boot-ups, statuswords) and in the cycle (TPDOs, EMCY, heartbeats, anything),
// mixed with arbitrary joint targets (NaN, infinity, beyond the limits) and quick stops.
//
// Input: byte 0 = options (bit 0 control/status in the cyclic PDOs, bit 1 CAN FD on bus 0, bits
// 2-3 the blocking call at the end: none, quick_stop, disable, fault_reset); byte 1 = number of
// start-up frames (mod 8), each [u16 time after power-on, 0.1 ms][bus][frame]; then cycle
// records [op][...]: op % 4 = 0 inject a frame now, 1 run 1..32 cycles, 2 set one joint target,
// 3 request_quick_stop.
// Invariants after every read_feedback: 6 joints with finite positions; every fault names a valid
// kind, bus and drive (with that drive's node and bus) and describes itself; the commanded targets
// stay finite and within the joint limits and are what the drives were sent; an EMCY (code != 0)
// from a configured node arrives as a kEmcy fault with its node, code and bytes in the next read;
// a position TPDO of the wrong length as kPdoLength. Start-up and the blocking calls throw only
// CanopenError.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "frame_reader.hpp"
#include "fuzz_check.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/emcy.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/emulated_drive_set.hpp"

namespace {

namespace th = teleop::hal;
namespace co = teleop::hal::canopen;

constexpr th::TimeNs kStartNs = 1'000'000'000;
constexpr int kMaxCycles = 400;

/// A frame to send from the fuzz endpoint of a bus once the clock reaches `at_ns`.
struct Scheduled {
  th::TimeNs at_ns{0};
  std::size_t bus{0};
  th::CanFrame frame{};
};

/// What the next read_feedback must report because of an injected frame.
struct Expectation {
  co::FaultKind kind{co::FaultKind::kEmcy};
  int drive{0};
  std::uint16_t code{0};
  th::CanFrame frame{};
};

struct Rig {
  th::SimClock clock{kStartNs};
  co::DriveSystemConfig config;
  std::vector<std::unique_ptr<th::InMemoryBus>> buses;
  std::vector<th::InMemoryEndpoint*> fuzz_endpoints;
  teleop::hal::sim::EmulatedDriveSet drives;
  std::unique_ptr<co::DriveSystem> system;
  std::vector<Scheduled> schedule;
  std::size_t next_scheduled{0};

  explicit Rig(co::DriveSystemConfig cfg) : config(std::move(cfg)) {
    co::ChannelMap map;
    for (std::size_t b = 0; b < config.buses.size(); ++b) {
      config.buses[b].interface = "mem" + std::to_string(b);
      buses.push_back(std::make_unique<th::InMemoryBus>(clock));
      const bool fd = config.buses[b].fd;
      auto endpoint = [&](const char* role) {
        th::InMemoryEndpointConfig c{};
        c.name = config.buses[b].interface + role;
        c.fd = fd;
        return c;
      };
      auto& master = buses.back()->add_endpoint(endpoint("-master"));
      auto& sim = buses.back()->add_endpoint(endpoint("-drives"));
      fuzz_endpoints.push_back(&buses.back()->add_endpoint(endpoint("-fuzz")));
      map[config.buses[b].name] = &master;
      drives.add_bus_from_config(sim, config, config.buses[b].name);
    }
    (void)drives.attach(clock);
    (void)clock.add_advance_hook(&Rig::on_advance, this);
    system = std::make_unique<co::DriveSystem>(config, map, clock);
  }
  ~Rig() {
    clock.remove_advance_hooks(this);
    drives.stop();
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  static void on_advance(void* self, th::TimeNs now_ns) {
    auto& rig = *static_cast<Rig*>(self);
    while (rig.next_scheduled < rig.schedule.size() &&
           rig.schedule[rig.next_scheduled].at_ns <= now_ns) {
      const Scheduled& s = rig.schedule[rig.next_scheduled++];
      (void)rig.fuzz_endpoints[s.bus]->send(s.frame);
    }
  }
};

/// The configured drive with `node` on bus `bus`, or -1.
int drive_of(const co::DriveSystemConfig& cfg, std::size_t bus, std::uint32_t node) {
  for (std::size_t i = 0; i < cfg.drives.size(); ++i) {
    if (cfg.drives[i].bus == cfg.buses[bus].name && cfg.drives[i].node_id == node) {
      return cfg.drives[i].joint;
    }
  }
  return -1;
}

void check_feedback(Rig& rig, const co::CycleFeedback& fb, const std::vector<Expectation>& due) {
  const auto& cfg = rig.system->config();
  FUZZ_CHECK(fb.joints == 6 && rig.system->joints() == 6, "6 joints");
  const auto commanded = rig.system->commanded_positions();
  for (std::size_t j = 0; j < 6; ++j) {
    FUZZ_CHECK(std::isfinite(fb.positions[j]), "measured position of joint " + std::to_string(j));
    const co::DriveConfig& d = cfg.drives[j];
    FUZZ_CHECK(std::isfinite(commanded[j]) && commanded[j] >= d.min_position &&
                   commanded[j] <= d.max_position,
               "commanded joint " + std::to_string(j) + " finite and within its limits");
    FUZZ_CHECK(fb.drives[j].target_counts ==
                   rig.system->joint_to_counts(static_cast<int>(j), commanded[j]),
               "the drive is sent the commanded target");
  }
  FUZZ_CHECK(fb.faults.count >= 0 && fb.faults.count <= co::FaultList::kCapacity &&
                 fb.faults.overflow >= 0,
             "fault list within its capacity");
  for (int i = 0; i < fb.faults.count; ++i) {
    const co::DriveFault& f = fb.faults.items[static_cast<std::size_t>(i)];
    FUZZ_CHECK(
        static_cast<unsigned>(f.kind) <= static_cast<unsigned>(co::FaultKind::kCommandLimited),
        "a known fault kind");
    FUZZ_CHECK(f.bus >= -1 && f.bus < static_cast<int>(cfg.buses.size()), "a valid bus index");
    FUZZ_CHECK(f.drive >= -1 && f.drive < 6, "a valid drive index");
    if (f.drive >= 0) {
      const co::DriveConfig& d = cfg.drives[static_cast<std::size_t>(f.drive)];
      FUZZ_CHECK(f.node == d.node_id, "a drive fault carries the drive's node id");
      FUZZ_CHECK(f.bus >= 0 && cfg.buses[static_cast<std::size_t>(f.bus)].name == d.bus,
                 "a drive fault carries the drive's bus");
    }
    FUZZ_CHECK(f.name != nullptr && f.name[0] != '\0', "a fault has a name");
    FUZZ_CHECK(!rig.system->describe(f).empty(), "a fault describes itself");
  }
  if (fb.faults.overflow > 0) {
    return;  // the expected fault may be among those that did not fit
  }
  for (const Expectation& e : due) {
    bool seen = false;
    for (int i = 0; i < fb.faults.count && !seen; ++i) {
      const co::DriveFault& f = fb.faults.items[static_cast<std::size_t>(i)];
      seen = f.kind == e.kind && f.drive == e.drive && f.code == e.code;
      if (seen && e.kind == co::FaultKind::kEmcy) {
        FUZZ_CHECK(f.error_register == e.frame.data[2] &&
                       std::memcmp(f.vendor.data(), &e.frame.data[3], 5) == 0,
                   "the EMCY fault carries the frame's register and vendor bytes");
      }
    }
    FUZZ_CHECK(seen, std::string("an injected frame (id 0x") + std::to_string(e.frame.id) +
                         ", len " + std::to_string(e.frame.len) + ") did not give its fault '" +
                         co::fault_kind_name(e.kind) + "' in the next cycle");
  }
}

/// The fault an injected frame must cause in the next read, if any.
bool expectation_for(const Rig& rig, std::size_t bus, const th::CanFrame& f, Expectation& out) {
  if (f.extended || f.rtr) {
    return false;
  }
  const std::uint32_t node = f.id & co::cob::kNodeMask;
  const int drive = drive_of(rig.config, bus, node);
  if (drive < 0) {
    return false;
  }
  out.drive = drive;
  out.frame = f;
  if ((f.id & co::cob::kFunctionMask) == co::cob::kEmcy) {
    out.kind = co::FaultKind::kEmcy;
    out.code = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8U));
    return out.code != co::emcy_code::kErrorReset;
  }
  const int expected_len = rig.config.control_status_cyclic ? 6 : 4;
  if (f.id == co::cob::tpdo(1, static_cast<co::NodeId>(node)) && f.len != expected_len) {
    out.kind = co::FaultKind::kPdoLength;
    out.code = f.len;
    return true;
  }
  return false;
}

void blocking_call(co::DriveSystem& system, int which) {
  try {
    switch (which) {
      case 1:
        system.quick_stop();
        break;
      case 2:
        system.disable();
        break;
      case 3:
        system.fault_reset();
        break;
      default:
        break;
    }
  } catch (const co::CanopenError& e) {
    FUZZ_CHECK(e.what()[0] != '\0', "a CanopenError says what failed");
  }
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  teleop::fuzz::ByteReader in({data, size});
  const std::uint8_t options = in.u8();
  co::DriveSystemConfig cfg = co::default_drive_system_config();
  cfg.control_status_cyclic = (options & 0x01U) != 0;
  cfg.buses[0].fd = (options & 0x02U) != 0;
  cfg.control_status_cyclic = cfg.control_status_cyclic && !cfg.buses[0].fd;  // FD needs events
  Rig rig(cfg);
  const int startup_frames = in.u8() % 8;
  for (int i = 0; i < startup_frames; ++i) {
    Scheduled s;
    s.at_ns = kStartNs + static_cast<th::TimeNs>(in.u16()) * 100'000;
    s.bus = in.u8() % rig.buses.size();
    std::uint8_t extra = 0;
    s.frame = in.frame(extra);
    rig.schedule.push_back(s);
  }
  std::sort(rig.schedule.begin(), rig.schedule.end(),
            [](const Scheduled& a, const Scheduled& b) { return a.at_ns < b.at_ns; });
  try {
    rig.system->configure();
    rig.system->enable();
  } catch (const co::CanopenError& e) {
    FUZZ_CHECK(e.what()[0] != '\0', "a CanopenError says what failed");
    teleop::fuzz::trace(std::string("start-up refused: ") + e.what());
    return 0;
  }
  teleop::fuzz::trace("started");
  const auto period = static_cast<th::TimeNs>(std::llround(cfg.cycle_period_s * 1e9));
  th::TimeNs next = rig.clock.now_ns();
  std::array<double, 6> targets{};
  for (std::size_t j = 0; j < 6; ++j) {
    targets[j] = rig.system->commanded_positions()[j];
  }
  std::vector<Expectation> due;  // faults the next read_feedback must report
  int cycles = 0;
  auto run_cycle = [&] {
    next += period;
    rig.clock.sleep_until_ns(next);
    const co::CycleFeedback& fb = rig.system->read_feedback();
    check_feedback(rig, fb, due);
    (void)rig.system->write_commands(targets);
    due.clear();
    ++cycles;
  };
  while (in.more() && cycles < kMaxCycles) {
    const std::uint8_t op = in.u8();
    switch (op % 4U) {
      case 0: {
        const std::size_t bus = (op >> 7U) % rig.buses.size();
        std::uint8_t extra = 0;
        const th::CanFrame f = in.frame(extra);
        if (rig.fuzz_endpoints[bus]->send(f) == th::SendStatus::kOk) {
          Expectation e;
          if (expectation_for(rig, bus, f, e)) {
            due.push_back(e);  // delivered at once: the next read sees it
          }
        }
        break;
      }
      case 1:
        for (int k = 1 + (op >> 2U) % 32; k > 0 && cycles < kMaxCycles; --k) {
          run_cycle();
        }
        break;
      case 2: {
        const std::size_t j = (op >> 2U) % 6;
        const std::uint8_t how = in.u8();
        if ((how & 0x01U) != 0) {
          const std::uint64_t bits = in.u32() | (static_cast<std::uint64_t>(in.u32()) << 32U);
          std::memcpy(&targets[j], &bits, sizeof bits);
        } else {
          targets[j] += static_cast<double>(static_cast<std::int8_t>(how)) * 1e-4;
        }
        break;
      }
      default:
        rig.system->request_quick_stop();
        break;
    }
  }
  run_cycle();
  teleop::fuzz::trace("ran " + std::to_string(cycles) + " cycles");
  blocking_call(*rig.system, (options >> 2U) & 0x03U);
  return 0;
}
