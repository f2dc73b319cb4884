#pragma once
// Single-writer seqlock: the writer never waits; readers retry until they copy a consistent value
// (never a torn one). Allocation-free; T must be trivially copyable. The payload is copied through
// atomic words, stored with release and loaded with acquire semantics (plain moves on x86), so
// reads are free of data races in the C++ memory model. No standalone fences: GCC rejects
// std::atomic_thread_fence under -fsanitize=thread and ThreadSanitizer does not model fences, so
// this form is the one that is checked under the tsan preset.
//
// Why it is correct: the writer makes the counter odd, then stores the words (release: the odd
// counter is visible to anyone who reads a new word), then makes it even (release). A reader loads
// the counter (acquire), the words (acquire), then the counter again: if any word came from a newer
// write, the acquire on that word makes the newer odd counter visible, so the second counter read
// differs and the reader retries. Readers never block the writer; any number of readers.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace teleop::hal {

/// Seqlock holding one T (trivially copyable), one writer, any number of readers; allocation-free,
/// the writer is wait-free, readers are lock-free (retry while a write is under way).
template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock holds trivially copyable types");
  static_assert(std::is_default_constructible_v<T>, "Seqlock needs a default T");

 public:
  /// Writer: publishes `value`.
  void store(const T& value) noexcept {
    std::array<std::uint64_t, kWords> words{};
    std::memcpy(words.data(), static_cast<const void*>(&value), sizeof(T));
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    for (std::size_t i = 0; i < kWords; ++i) {
      data_[i].store(words[i], std::memory_order_release);
    }
    seq_.store(seq + 2, std::memory_order_release);  // even: consistent
  }

  /// Reader: the latest consistent value (never a torn one).
  [[nodiscard]] T load() const noexcept {
    std::array<std::uint64_t, kWords> words{};
    for (;;) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if ((before & 1U) != 0U) {
        continue;
      }
      for (std::size_t i = 0; i < kWords; ++i) {
        words[i] = data_[i].load(std::memory_order_acquire);
      }
      if (seq_.load(std::memory_order_relaxed) == before) {
        break;
      }
    }
    T out{};
    std::memcpy(static_cast<void*>(&out), words.data(), sizeof(T));
    return out;
  }

  /// Number of completed writes.
  [[nodiscard]] std::uint64_t version() const noexcept {
    return seq_.load(std::memory_order_acquire) / 2;
  }

 private:
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> data_{};
};

}  // namespace teleop::hal
