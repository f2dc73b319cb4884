#include "teleop/hal/sim/emulated_bus.hpp"

#include <algorithm>
#include <utility>

namespace teleop::hal::sim {
namespace {

InMemoryBusConfig bus_config(const EmulatedBusConfig& config) {
  InMemoryBusConfig bc;
  bc.bitrates = config.bitrates;
  return bc;
}

InMemoryEndpointConfig endpoint_config(std::string name, bool fd) {
  InMemoryEndpointConfig ec;
  ec.name = std::move(name);
  ec.fd = fd;
  return ec;
}

}  // namespace

EmulatedBus::EmulatedBus(const EmulatedBusConfig& config, Clock& clock)
    : clock_(clock),
      bus_(clock, bus_config(config)),
      master_(bus_.add_endpoint(endpoint_config(config.name, config.fd))),
      drives_end_(bus_.add_endpoint(endpoint_config(config.name + "-drives", config.fd))),
      sim_(drives_end_, config.drives) {
  sim_.start_booted(clock_.now_ns());
  // A real clock takes no hook (nor does a SimClock whose slots are all used): then the channel
  // hosts the drives, which works on any clock.
  clock_hosted_ = clock_.add_advance_hook(&EmulatedBus::hook, this);
}

EmulatedBus::~EmulatedBus() {
  if (clock_hosted_) {
    clock_.remove_advance_hooks(this);
  }
}

void EmulatedBus::hook(void* self, TimeNs now_ns) {
  static_cast<EmulatedBus*>(self)->sim_.poll(now_ns);
}

void EmulatedBus::host() noexcept {
  if (!clock_hosted_) {
    sim_.poll(clock_.now_ns());
  }
}

bool EmulatedBus::receive(CanFrame& frame) noexcept {
  host();
  return master_.receive(frame);
}

std::size_t EmulatedBus::receive_batch(std::span<CanFrame> frames) noexcept {
  host();
  return master_.receive_batch(frames);
}

bool EmulatedBus::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  if (clock_hosted_) {
    return master_.wait_readable(timeout);  // sleeps on the clock: its hook runs the drives
  }
  // The drives answer only when polled: wait in slices, polling in between.
  const TimeNs deadline = clock_.now_ns() + timeout.count();
  for (;;) {
    host();
    const TimeNs left = deadline - clock_.now_ns();
    if (master_.wait_readable(std::chrono::nanoseconds(std::min(left, kWaitSliceNs)))) {
      return true;
    }
    if (left <= kWaitSliceNs) {
      return false;
    }
  }
}

}  // namespace teleop::hal::sim
