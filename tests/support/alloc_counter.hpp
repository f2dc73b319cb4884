#pragma once
// Heap-allocation counter for tests: linking teleop_alloc_counter replaces the global operator
// new/delete with versions that count calls, so a test can assert that a real-time path allocates
// nothing:
//
//   teleop::test::AllocationScope scope;
//   controller.step(...);
//   EXPECT_EQ(scope.allocations(), 0U);
#include <cstddef>
#include <cstdint>

namespace teleop::test {

/// Total number of operator new calls since the process started (all threads).
std::uint64_t allocation_count() noexcept;

/// Total number of operator delete calls since the process started (all threads).
std::uint64_t deallocation_count() noexcept;

/// Counts allocations made between construction and the call to allocations().
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()), start_free_(deallocation_count()) {}
  /// Allocations since construction.
  [[nodiscard]] std::uint64_t allocations() const noexcept { return allocation_count() - start_; }
  /// Deallocations since construction.
  [[nodiscard]] std::uint64_t deallocations() const noexcept {
    return deallocation_count() - start_free_;
  }

 private:
  std::uint64_t start_;
  std::uint64_t start_free_;
};

}  // namespace teleop::test
