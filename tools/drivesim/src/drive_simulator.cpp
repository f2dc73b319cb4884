#include "teleop/tools/drivesim/drive_simulator.hpp"

#include <cstdio>
#include <string>

namespace teleop::tools::drivesim {

DriveSimulator::DriveSimulator(hal::CanChannel& channel, const std::vector<DriveParams>& drives)
    : channel_(channel) {
  for (const DriveParams& p : drives) {
    drives_.push_back(std::make_unique<EmulatedDrive>(p, [this](const hal::CanFrame& frame) {
      if (channel_.send(frame) != hal::SendStatus::kOk) {
        ++send_failures_;
      }
      if (log_) {
        log_(frame, true, now_ns_);
      }
    }));
  }
}

void DriveSimulator::start(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  for (auto& d : drives_) {
    d->power_on(now_ns);
  }
}

void DriveSimulator::poll(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  hal::CanFrame frame{};
  // Bounded per call so a flood cannot starve the timed events.
  for (int n = 0; n < 4096 && channel_.receive(frame); ++n) {
    if (log_) {
      log_(frame, false, now_ns);
    }
    for (auto& d : drives_) {
      d->handle(frame, now_ns);
    }
  }
  for (auto& d : drives_) {
    d->tick(now_ns);
  }
}

EmulatedDrive* DriveSimulator::drive(hal::canopen::NodeId node) noexcept {
  for (auto& d : drives_) {
    if (d->node() == node) {
      return d.get();
    }
  }
  return nullptr;
}

std::string format_frame(std::string_view interface, const hal::CanFrame& frame) {
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "%.*s  %03X   [%u] ", static_cast<int>(interface.size()),
                        interface.data(), frame.id, frame.len);
  for (std::size_t i = 0; i < frame.len && n > 0 && n < static_cast<int>(sizeof buf) - 4; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), " %02X", frame.data[i]);
  }
  return buf;
}

}  // namespace teleop::tools::drivesim
