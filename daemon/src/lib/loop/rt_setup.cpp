#include "teleop/daemon/loop/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace teleop::daemon {
namespace {

std::string errno_text(int err) {
  return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")";
}

/// Touches one page at a time of a stack array; the volatile stores keep it from being optimised
/// away.
void touch(std::size_t bytes) noexcept {
  constexpr std::size_t kChunk = 4096;
  if (bytes == 0) {
    return;
  }
  volatile unsigned char page[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 512) {
    page[i] = 0;
  }
  if (bytes > kChunk) {
    touch(bytes - kChunk);
  }
  page[0] = page[0];
}

}  // namespace

void prefault_stack(int kib) noexcept {
  if (kib > 0) {
    touch(static_cast<std::size_t>(kib) * 1024U);
  }
}

int use_normal_scheduling() noexcept {
  sched_param param{};
  param.sched_priority = 0;
  return pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

int use_fifo_scheduling(int priority) noexcept {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
}

RtSetupResult apply_realtime(const LoopConfig& loop) {
  RtSetupResult r;
  if (loop.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      const int err = errno;
      r.warnings.push_back("mlockall failed: " + errno_text(err) +
                           "; page faults may delay the loop (needs CAP_IPC_LOCK or "
                           "LimitMEMLOCK=infinity)");
    }
  } else {
    r.memory_locked = true;
  }
  if (loop.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(loop.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err == 0) {
      r.affinity = true;
    } else {
      r.warnings.push_back("cannot pin the loop to CPU " + std::to_string(loop.cpu) + ": " +
                           errno_text(err) + " (check loop.cpu against nproc)");
    }
  } else {
    r.affinity = true;
  }
  const int err = use_fifo_scheduling(loop.priority);
  if (err == 0) {
    r.sched_fifo = true;
  } else {
    r.warnings.push_back("SCHED_FIFO priority " + std::to_string(loop.priority) +
                         " not permitted: " + errno_text(err) +
                         "; the loop runs at normal priority (needs CAP_SYS_NICE or "
                         "LimitRTPRIO=" +
                         std::to_string(loop.priority) + ")");
  }
  prefault_stack(loop.stack_prefault_kib);
  r.stack_prefaulted = true;
  return r;
}

}  // namespace teleop::daemon
