#include "teleop/hal/can/in_memory_bus.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <ctime>
#include <utility>

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/can_error.hpp"

namespace teleop::hal {
namespace {

constexpr TimeNs kNsPerSecond = 1'000'000'000;

TimeNs real_now_ns() noexcept {
  timespec ts{};
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void real_sleep_ns(TimeNs dt_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(dt_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(dt_ns % kNsPerSecond);
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

void atomic_max(std::atomic<TimeNs>& target, TimeNs value) noexcept {
  TimeNs cur = target.load(std::memory_order_relaxed);
  while (cur < value && !target.compare_exchange_weak(cur, value, std::memory_order_relaxed)) {
  }
}

std::uint32_t flags_for_state(BusState from, BusState to) noexcept {
  switch (to) {
    case BusState::kBusOff:
      return kCanErrBusOff;
    case BusState::kErrorPassive:
      return kCanErrPassive;
    case BusState::kErrorWarning:
      return kCanErrWarning;
    case BusState::kErrorActive:
      return from == BusState::kBusOff ? kCanErrRestarted : kCanErrNone;
  }
  return kCanErrNone;
}

}  // namespace

// ---------------------------------------------------------------- InMemoryEndpoint

InMemoryEndpoint::InMemoryEndpoint(InMemoryBus& bus, InMemoryEndpointConfig config)
    : bus_(bus),
      name_(std::move(config.name)),
      filters_(std::move(config.filters)),
      fd_(config.fd),
      mask_(std::bit_ceil(std::max<std::size_t>(config.rx_capacity, 2)) - 1),
      slots_(std::make_unique<Slot[]>(mask_ + 1)) {
  for (std::size_t i = 0; i <= mask_; ++i) {
    slots_[i].seq.store(i, std::memory_order_relaxed);
  }
}

InMemoryEndpoint::~InMemoryEndpoint() = default;

SendStatus InMemoryEndpoint::send(const CanFrame& frame) noexcept {
  if (!can_frame_valid(frame) || (frame.fd && !fd_)) {
    return SendStatus::kInvalid;
  }
  if (status_.bus_off()) {
    return SendStatus::kBusOff;
  }
  if (!connected_.load(std::memory_order_acquire)) {
    inject_errors(kCanErrAck);
    status_.count_sent();
    return SendStatus::kOk;
  }
  const SendStatus status = bus_.transmit(*this, frame);
  if (status == SendStatus::kOk) {
    status_.count_sent();
  } else if (status == SendStatus::kTxQueueFull) {
    status_.count_tx_queue_full();
  }
  return status;
}

bool InMemoryEndpoint::accepts(const CanFrame& frame) const noexcept {
  if (frame.fd && !fd_) {
    return false;
  }
  if (status_.bus_off() || !connected_.load(std::memory_order_acquire)) {
    return false;
  }
  if (filters_.empty()) {
    return true;
  }
  return std::any_of(filters_.begin(), filters_.end(),
                     [&frame](const CanFilter& f) { return can_filter_matches(f, frame); });
}

void InMemoryEndpoint::deliver(const CanFrame& frame) noexcept {
  // Bounded MPMC-style queue (per-slot sequence numbers) used with a single consumer.
  std::uint64_t pos = tail_.load(std::memory_order_relaxed);
  for (;;) {
    Slot& slot = slots_[pos & mask_];
    const std::uint64_t seq = slot.seq.load(std::memory_order_acquire);
    const auto diff = static_cast<std::int64_t>(seq - pos);
    if (diff == 0) {
      if (tail_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
        slot.frame = frame;
        slot.seq.store(pos + 1, std::memory_order_release);
        return;
      }
    } else if (diff < 0) {
      status_.count_dropped();
      return;
    } else {
      pos = tail_.load(std::memory_order_relaxed);
    }
  }
}

TimeNs InMemoryEndpoint::head_delivery_ns() const noexcept {
  const Slot& slot = slots_[head_ & mask_];
  if (slot.seq.load(std::memory_order_acquire) != head_ + 1) {
    return -1;
  }
  return slot.frame.timestamp_ns;
}

bool InMemoryEndpoint::readable() const noexcept {
  const TimeNs t = head_delivery_ns();
  return t >= 0 && t <= bus_.clock().now_ns();
}

bool InMemoryEndpoint::receive(CanFrame& frame) noexcept {
  if (!readable()) {
    return false;
  }
  Slot& slot = slots_[head_ & mask_];
  frame = slot.frame;
  slot.seq.store(head_ + mask_ + 1, std::memory_order_release);
  ++head_;
  status_.count_received();
  return true;
}

bool InMemoryEndpoint::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  const InMemoryBusConfig& cfg = bus_.config();
  const TimeNs slice = std::max<TimeNs>(cfg.poll_slice_ns, 1);
  if (cfg.wait_mode == InMemoryWaitMode::kRealTimePoll) {
    const TimeNs deadline = real_now_ns() + timeout.count();
    for (;;) {
      if (readable()) {
        return true;
      }
      const TimeNs now = real_now_ns();
      if (now >= deadline) {
        return false;
      }
      real_sleep_ns(std::min(slice, deadline - now));
    }
  }
  Clock& clock = bus_.clock();
  const TimeNs deadline = clock.now_ns() + timeout.count();
  for (;;) {
    if (readable()) {
      return true;
    }
    const TimeNs now = clock.now_ns();
    if (now >= deadline) {
      return false;
    }
    TimeNs next = std::min(deadline, now + slice);
    const TimeNs head = head_delivery_ns();
    if (head > now) {
      next = std::min(next, head);
    }
    clock.sleep_until_ns(next);
  }
}

BusState InMemoryEndpoint::bus_state() const noexcept {
  return status_.state();
}

std::uint32_t InMemoryEndpoint::take_errors() noexcept {
  return status_.take_errors();
}

CanCounters InMemoryEndpoint::counters() const noexcept {
  return status_.counters();
}

void InMemoryEndpoint::force_bus_state(BusState state) noexcept {
  const BusState from = status_.exchange_state(state);
  inject_errors(flags_for_state(from, state));
}

void InMemoryEndpoint::inject_errors(std::uint32_t flags) noexcept {
  status_.raise(flags);
  status_.count_error_frame();
}

void InMemoryEndpoint::set_connected(bool connected) noexcept {
  connected_.store(connected, std::memory_order_release);
}

// ---------------------------------------------------------------- InMemoryBus

InMemoryBus::InMemoryBus(Clock& clock, InMemoryBusConfig config) : clock_(clock), config_(config) {}

InMemoryBus::~InMemoryBus() = default;

InMemoryEndpoint& InMemoryBus::add_endpoint(InMemoryEndpointConfig config) {
  const std::size_t n = endpoint_count_.load(std::memory_order_acquire);
  if (n >= kMaxEndpoints) {
    throw CanError(
        CanErrorCode::kInvalidArgument, config.name, 0,
        "InMemoryBus: more than 32 endpoints on one bus (endpoint '" + config.name + "')");
  }
  if (config.rx_capacity == 0) {
    throw CanError(CanErrorCode::kInvalidArgument, config.name, 0,
                   "InMemoryBus: endpoint '" + config.name + "' needs rx_capacity > 0");
  }
  endpoints_[n] = std::make_unique<InMemoryEndpoint>(*this, std::move(config));
  InMemoryEndpoint& ep = *endpoints_[n];
  endpoint_count_.store(n + 1, std::memory_order_release);
  return ep;
}

TimeNs InMemoryBus::frame_time_ns(const CanFrame& frame) const noexcept {
  return can_frame_time_ns(frame, config_.stuffing, config_.bitrates);
}

SendStatus InMemoryBus::transmit(const InMemoryEndpoint& sender, const CanFrame& frame) noexcept {
  const TimeNs now = clock_.now_ns();
  const TimeNs duration = frame_time_ns(frame);
  TimeNs delivery = now;
  if (duration > 0) {
    TimeNs busy = busy_until_.load(std::memory_order_acquire);
    TimeNs start = 0;
    do {
      if (config_.max_backlog_ns > 0 && busy - now > config_.max_backlog_ns) {
        backlog_refused_.fetch_add(1, std::memory_order_relaxed);
        return SendStatus::kTxQueueFull;
      }
      start = std::max(now, busy);
    } while (!busy_until_.compare_exchange_weak(busy, start + duration, std::memory_order_acq_rel));
    delivery = start + duration;
    busy_ns_.fetch_add(duration, std::memory_order_relaxed);
    atomic_max(max_queue_delay_ns_, start - now);
  }
  frames_.fetch_add(1, std::memory_order_relaxed);

  CanFrame stamped = frame;
  stamped.timestamp_ns = delivery;
  const std::size_t n = endpoint_count_.load(std::memory_order_acquire);
  for (std::size_t i = 0; i < n; ++i) {
    InMemoryEndpoint& ep = *endpoints_[i];
    if (&ep != &sender && ep.accepts(stamped)) {
      ep.deliver(stamped);
    }
  }
  return SendStatus::kOk;
}

InMemoryBusStats InMemoryBus::stats() const noexcept {
  InMemoryBusStats s;
  s.frames = frames_.load(std::memory_order_relaxed);
  s.busy_ns = busy_ns_.load(std::memory_order_relaxed);
  s.max_queue_delay_ns = max_queue_delay_ns_.load(std::memory_order_relaxed);
  s.backlog_refused = backlog_refused_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace teleop::hal
