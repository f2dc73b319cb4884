#pragma once
// A spdlog sink for the logging tests: collects the formatted lines (thread-safe); optionally
// holds every line at a gate until release(), like a journal that does not keep up.
#include <spdlog/sinks/base_sink.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace teleop::daemon::log_test {

// Collects formatted lines (thread-safe) so the test can read what the async logger wrote.
class CaptureSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  /// `gated`: each line waits in the sink until release().
  explicit CaptureSink(bool gated = false) : gated_(gated) {}
  /// Lets every held and later line through.
  void release() {
    {
      const std::lock_guard<std::mutex> lock(gate_mutex_);
      gated_ = false;
    }
    gate_.notify_all();
  }
  /// True once a line is waiting at the gate (the logger thread is held there).
  bool wait_held() {
    std::unique_lock<std::mutex> lock(gate_mutex_);
    return gate_.wait_for(lock, std::chrono::seconds(10), [this] { return held_; });
  }
  std::vector<std::string> lines() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }
  bool wait_for(std::size_t n) {
    for (int i = 0; i < 2000; ++i) {
      if (lines().size() >= n) {
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    {
      std::unique_lock<std::mutex> lock(gate_mutex_);
      held_ = true;
      gate_.notify_all();
      gate_.wait(lock, [this] { return !gated_; });
    }
    lines_.emplace_back(msg.payload.data(), msg.payload.size());
  }
  void flush_() override {}

 private:
  std::vector<std::string> lines_;
  std::mutex gate_mutex_;
  std::condition_variable gate_;
  bool gated_{false};
  bool held_{false};
};

}  // namespace teleop::daemon::log_test
