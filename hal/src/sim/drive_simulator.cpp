#include "teleop/hal/sim/drive_simulator.hpp"

#include <cstdio>
#include <string>

namespace teleop::hal::sim {
namespace {
constexpr std::size_t kBatchFrames = 64;
}  // namespace

DriveSimulator::DriveSimulator(hal::CanChannel& channel, const std::vector<DriveParams>& drives)
    : channel_(channel), rx_(kBatchFrames) {
  tx_.reserve(kBatchFrames);
  for (DriveParams p : drives) {
    p.fd = p.fd || channel_.fd_enabled();  // an FD channel carries FD RPDOs
    drives_.push_back(
        std::make_unique<EmulatedDrive>(p, [this](const hal::CanFrame& frame) { emit(frame); }));
  }
}

void DriveSimulator::emit(const hal::CanFrame& frame) {
  if (log_) {
    log_(frame, true, now_ns_);
  }
  if (!batching_) {
    if (channel_.send(frame) != hal::SendStatus::kOk) {
      ++send_failures_;
    }
    return;
  }
  tx_.push_back(frame);
  if (tx_.size() >= kBatchFrames) {
    flush();
  }
}

void DriveSimulator::flush() {
  std::size_t at = 0;
  while (at < tx_.size()) {
    hal::SendStatus status = hal::SendStatus::kOk;
    at += channel_.send_batch(std::span<const hal::CanFrame>(tx_.data() + at, tx_.size() - at),
                              status);
    if (at < tx_.size()) {
      ++send_failures_;  // this frame was refused; try the rest
      ++at;
    }
  }
  tx_.clear();
}

void DriveSimulator::start(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  for (auto& d : drives_) {
    d->power_on(now_ns);
  }
}

void DriveSimulator::start_booted(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  for (auto& d : drives_) {
    d->power_on_booted(now_ns);
  }
}

void DriveSimulator::poll(hal::TimeNs now_ns) {
  now_ns_ = now_ns;
  batching_ = true;
  // Bounded per call so a flood cannot starve the timed events.
  for (std::size_t total = 0; total < 4096;) {
    const std::size_t n = channel_.receive_batch(rx_);
    for (std::size_t i = 0; i < n; ++i) {
      if (log_) {
        log_(rx_[i], false, now_ns);
      }
      for (auto& d : drives_) {
        d->handle(rx_[i], now_ns);
      }
    }
    total += n;
    if (n < rx_.size()) {
      break;
    }
  }
  for (auto& d : drives_) {
    d->tick(now_ns);
  }
  batching_ = false;
  flush();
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

}  // namespace teleop::hal::sim
