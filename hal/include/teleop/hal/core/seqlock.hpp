#pragma once
// Single-writer seqlock in its latch form: two copies of the value, so a reader never waits for a
// writer that was pre-empted (or stopped) in the middle of a write. The writer is wait-free;
// readers are lock-free: a read repeats only when the writer finished half a write during it.
// Allocation-free; T must be trivially copyable.
//
// Why the latch: the SCHED_FIFO loop reads the master sample that a normal-priority producer
// writes. With one copy, a reader that finds a write under way retries until it ends; when the
// reader's wake-up pre-empts the writer on the same CPU, the writer cannot finish until the
// kernel's real-time throttling stops the reader (up to 950 ms of every second by default), and
// the whole loop stalls (seen as heartbeat time-outs in both directions).
//
// How it works: the counter's low bit says which copy is being written. The writer makes the
// counter odd (readers read copy 1) and writes copy 0, makes it even (readers read copy 0) and
// writes copy 1. A reader loads the counter (acquire), the words of the copy its low bit points
// away from (acquire), then the counter again, and repeats if it changed. Every counter store and
// word store is a release, so a word from a newer write makes that write's counter store visible
// to the second counter load (the reader repeats), and the counter a reader sees orders every
// word of the copy it reads. No standalone fences: GCC rejects std::atomic_thread_fence under
// -fsanitize=thread and ThreadSanitizer does not model fences; this form is checked under the
// tsan preset.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace teleop::hal {

/// Seqlock holding one T (trivially copyable), one writer, any number of readers; allocation-free,
/// the writer is wait-free, readers are lock-free and never wait for a stalled writer.
template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock holds trivially copyable types");
  static_assert(std::is_default_constructible_v<T>, "Seqlock needs a default T");

 public:
  /// Writer: publishes `value`.
  void store(const T& value) noexcept {
    Words words{};
    std::memcpy(words.data(), static_cast<const void*>(&value), sizeof(T));
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_release);  // odd: readers use copy 1
    write_copy(0, words);
    seq_.store(seq + 2, std::memory_order_release);  // even: readers use copy 0
    write_copy(1, words);
  }

  /// Reader: the latest consistent value (never a torn one). Returns the value before the write
  /// under way, if any, instead of waiting for it.
  [[nodiscard]] T load() const noexcept {
    T out{};
    while (!try_load(out)) {
    }
    return out;
  }

  /// Reader, wait-free: one attempt; false (and `out` untouched) when a write ended during it.
  /// For a reader that must never repeat (a device's servo callback): it keeps its last value.
  [[nodiscard]] bool try_load(T& out) const noexcept {
    Words words{};
    const std::uint64_t before = seq_.load(std::memory_order_acquire);
    const std::size_t copy = (before & 1U) != 0U ? 1U : 0U;
    for (std::size_t i = 0; i < kWords; ++i) {
      words[i] = data_[copy][i].load(std::memory_order_acquire);
    }
    if (seq_.load(std::memory_order_relaxed) != before) {
      return false;
    }
    std::memcpy(static_cast<void*>(&out), words.data(), sizeof(T));
    return true;
  }

  /// Number of writes whose value readers see (a write counts once its first copy is done, when
  /// readers switch to it).
  [[nodiscard]] std::uint64_t version() const noexcept {
    return seq_.load(std::memory_order_acquire) / 2;
  }

 private:
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  using Words = std::array<std::uint64_t, kWords>;

  void write_copy(std::size_t copy, const Words& words) noexcept {
    for (std::size_t i = 0; i < kWords; ++i) {
      data_[copy][i].store(words[i], std::memory_order_release);
    }
  }

  std::atomic<std::uint64_t> seq_{0};
  std::array<std::array<std::atomic<std::uint64_t>, kWords>, 2> data_{};
};

}  // namespace teleop::hal
