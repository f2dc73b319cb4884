#pragma once
// Bounded single-producer single-consumer ring (lock-free, wait-free, allocation-free after
// construction). Used to hand events, telemetry and commands between the 1 kHz loop and other
// threads. Capacity is a power of two fixed at compile time; T must be trivially copyable.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

namespace teleop::hal {

/// Size of a cache line [bytes], to keep producer and consumer indices apart.
inline constexpr std::size_t kCacheLineBytes = 64;

/// SPSC ring of `Capacity` elements of T (Capacity a power of two).
template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds trivially copyable types");
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity: power of two");

 public:
  /// Producer side: appends `value`; false (and nothing written) when the ring is full.
  bool try_push(const T& value) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= Capacity) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= Capacity) {
        return false;
      }
    }
    slots_[head & kMask] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side: takes the oldest element into `out`; false when the ring is empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) {
        return false;
      }
    }
    out = slots_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Approximate number of queued elements (exact when called from either side while the other
  /// is idle).
  [[nodiscard]] std::size_t size_approx() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

  /// Number of slots.
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }

 private:
  static constexpr std::uint64_t kMask = Capacity - 1;
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> head_{0};  // written by the producer
  alignas(kCacheLineBytes) std::uint64_t cached_tail_{0};        // producer's view of tail_
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  alignas(kCacheLineBytes) std::uint64_t cached_head_{0};        // consumer's view of head_
  alignas(kCacheLineBytes) std::array<T, Capacity> slots_{};
};

}  // namespace teleop::hal
