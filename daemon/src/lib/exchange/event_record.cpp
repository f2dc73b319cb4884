// Message templates and names of the event codes; make_event().
#include "teleop/daemon/exchange/event_record.hpp"

#include <cstddef>

namespace teleop::daemon {
namespace {

struct CodeInfo {
  std::string_view name;
  std::string_view text;  // {0}..{3}: numeric args, {4}: text, {5}..{8}: args in hex
};

constexpr std::array<CodeInfo, static_cast<std::size_t>(EventCode::kCount)> kCodes{{
    {"generic", "{4}"},
    {"state", "state {4}"},
    {"overrun", "overrun: cycle {0} took {1} us (period {2} us), {3} consecutive"},
    {"master-stale", "master sample stale for {0:.1f} ms (limit {1} ms)"},
    {"master-invalid", "master sample not finite ({4})"},
    {"master-jump", "master jumped {0:.2f} mm in one cycle (limit {1} mm)"},
    {"drive-fault", "drive {0}: fault, statusword 0x{6} {4}"},
    {"drive-emcy", "drive {0}: EMCY 0x{6} error register 0x{7} {4}"},
    {"heartbeat-lost", "drive {0}: {4} ({1:.1f} ms since its last heartbeat, limit {2} ms)"},
    {"bus-off", "bus {4}: bus-off"},
    {"can-tx-error", "bus {4}: send failed (errno {0}), {1} frames dropped"},
    {"limit-clamped", "joint {0}: command {1} clamped to {2} ({4})"},
    {"command", "command {4} (id {0}): result {1}"},
    {"fault-reset", "fault reset ({4})"},
    {"engaged", "engaged: k = [{0}, {1}, {2}], anchors re-captured"},
    {"disengaged", "disengaged ({4})"},
    {"drives-enabled", "{0} drives enabled"},
    {"drives-disabled", "{0} drives disabled, {1} in fault, {2} not responding, {3} not started"},
    {"workspace-clamp", "slave target clamped to workspace on axis {0} ({1} m)"},
    {"master-speed", "master moved at {0:.3f} m/s over {1:.1f} ms (limit {2} m/s)"},
    {"tracking-error", "{4} tracking error {0:.2f} mm (limit {1} mm)"},
    {"tip-speed-clamp", "slave tip speed clamped to {0} m/s"},
    {"latency-identified",
     "servo latency identified: {0:.2f} ms (compensating {1:.2f} ms, mode {4}; {2:.2f} s of "
     "motion)"},
    {"tip-limited", "tip limited: joint {0} at its {4}"},
    {"orientation-limited", "orientation limited: joint {0} at its {4}"},
    {"master-calibration", "master {4}"},
    {"master-force-fault", "master force fault, force output off: {4}"},
    {"fixture-changed", "fixtures: {4} ({0} regions)"},
    {"fixture-contact", "fixture {4}: {0:.3f} mm to the stop, {1:.3f} mm off the axis"},
    {"passivity", "passivity controller acting: energy {0:.4f} mJ, damping {1:.2f} N s/m"},
    {"loop-stall", "loop stalled {0:.1f} ms ({1} cycles missed, fault limit {2} ms): {4}"},
    {"master-orientation-jump",
     "master orientation jumped {0:.3f} rad in one sample, {1:.1f} ms after the previous (limit "
     "{2:.3f} rad)"},
    {"master-angular-speed", "master turned at {0:.2f} rad/s over {1:.1f} ms (limit {2} rad/s)"},
}};

}  // namespace

std::string_view event_template(EventCode code) noexcept {
  const auto i = static_cast<std::size_t>(code);
  return i < kCodes.size() ? kCodes[i].text : std::string_view{"{4}"};
}

std::string_view event_name(EventCode code) noexcept {
  const auto i = static_cast<std::size_t>(code);
  return i < kCodes.size() ? kCodes[i].name : std::string_view{"unknown"};
}

EventRecord make_event(EventCode code, Severity severity, std::int64_t t_ns, std::string_view text,
                       double a0, double a1, double a2, double a3) noexcept {
  EventRecord event;
  event.t_ns = t_ns;
  event.code = code;
  event.severity = severity;
  event.args = {a0, a1, a2, a3};
  const std::size_t n = text.size() < kEventTextBytes - 1 ? text.size() : kEventTextBytes - 1;
  for (std::size_t i = 0; i < n; ++i) {
    event.text[i] = text[i];
  }
  event.text[n] = '\0';
  return event;
}

}  // namespace teleop::daemon
