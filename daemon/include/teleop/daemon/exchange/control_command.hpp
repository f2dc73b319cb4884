#pragma once
// Commands from the control socket to the 1 kHz loop (through a hal::SpscRing), and the loop's
// acknowledgement (through StatusSnapshot::command_ack_*). Plain old data.
#include <cstdint>
#include <string_view>

#include "teleop/daemon/exchange/control_wire.hpp"
#include "teleop/daemon/exchange/fixture_change.hpp"
#include "teleop/hal/core/spsc_ring.hpp"

namespace teleop::daemon {

/// What the operator asked for.
enum class CommandType : std::uint8_t {
  kEngage = 1,      ///< ready → following (needs a valid master sample); re-anchors Xm0/Xs0
  kDisengage = 2,   ///< following → ready (slave holds)
  kFaultReset = 3,  ///< fault → ready (re-anchors); also resets drive faults
  kSetScale = 4,    ///< set the motion scale k to `value` (> 0); re-anchors
  kForceReset = 5,  ///< re-enable the master's force output after a force fault (clutch out)
  kFixture = 6,     ///< change the virtual fixtures (`fixture`; clutch out, docs/fixtures.md)
};

/// Outcome the loop reports for a command.
enum class CommandResult : std::uint8_t {
  kOk = 0,            ///< done
  kRejected = 1,      ///< not allowed in this state (see the ack message)
  kInvalidValue = 2,  ///< value out of range
};

/// Lower-case wire name of a command ("engage", "set-scale", ...).
[[nodiscard]] std::string_view to_string(CommandType type) noexcept;
/// Lower-case name of a result ("ok", "rejected", "invalid-value").
[[nodiscard]] std::string_view to_string(CommandResult result) noexcept;

/// One command. `id` increases by one per command; the loop echoes it in
/// StatusSnapshot::command_ack_id once it has processed the command.
struct ControlCommand {
  std::uint64_t id{0};                     ///< sequence number (> 0)
  CommandType type{CommandType::kEngage};  ///< what to do
  double value{0.0};                       ///< argument (kSetScale: k)
  FixtureChange fixture{};                 ///< kFixture: the change
};

/// Ring from the control server (producer) to the loop (consumer).
using ControlCommandRing = hal::SpscRing<ControlCommand, 64>;

}  // namespace teleop::daemon
