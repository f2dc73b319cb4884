// Replaces global operator new/delete with counting versions (see alloc_counter.hpp).
#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_deallocations{0};

void* counted_alloc(std::size_t size, std::size_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) {
    size = 1;
  }
  void* p = nullptr;
  if (align > alignof(std::max_align_t)) {
    const std::size_t rounded = (size + align - 1) / align * align;
    p = std::aligned_alloc(align, rounded);
  } else {
    p = std::malloc(size);  // NOLINT(cppcoreguidelines-no-malloc)
  }
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

void counted_free(void* p) noexcept {
  if (p != nullptr) {
    g_deallocations.fetch_add(1, std::memory_order_relaxed);
  }
  std::free(p);  // NOLINT(cppcoreguidelines-no-malloc)
}
}  // namespace

namespace teleop::test {
std::uint64_t allocation_count() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}
std::uint64_t deallocation_count() noexcept {
  return g_deallocations.load(std::memory_order_relaxed);
}
}  // namespace teleop::test

void* operator new(std::size_t size) {
  return counted_alloc(size, alignof(std::max_align_t));
}
void* operator new[](std::size_t size) {
  return counted_alloc(size, alignof(std::max_align_t));
}
void* operator new(std::size_t size, std::align_val_t al) {
  return counted_alloc(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return counted_alloc(size, static_cast<std::size_t>(al));
}
void* operator new(std::size_t size, const std::nothrow_t& /*tag*/) noexcept {
  try {
    return counted_alloc(size, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& /*tag*/) noexcept {
  try {
    return counted_alloc(size, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  counted_free(p);
}
void operator delete[](void* p) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t /*size*/) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t /*size*/) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::align_val_t /*al*/) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::align_val_t /*al*/) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t /*size*/, std::align_val_t /*al*/) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t /*size*/, std::align_val_t /*al*/) noexcept {
  counted_free(p);
}
