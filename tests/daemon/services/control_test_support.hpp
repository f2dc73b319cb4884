#pragma once
// Test helpers of the control server tests: a socket path per test, one request/reply, and the
// server's journal lines captured.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "control_client.hpp"
#include "teleop/daemon/services/control_server.hpp"

namespace teleop::test {

/// A socket path in the temp directory, unique per process and test.
inline std::string test_socket_path() {
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(name.begin(), name.end(), '/', '_');  // a parameterised test's name
  return (std::filesystem::temp_directory_path() /
          ("teleop-ctl-" + std::to_string(::getpid()) + "-" + name.substr(0, 60) + ".sock"))
      .string();
}

/// Sends `line`, parses the reply (an empty object, and a failure, if none came).
inline nlohmann::json ask(ControlClient& c, const std::string& line, int timeout_ms = 3000) {
  const auto r = c.request(line, timeout_ms);
  EXPECT_TRUE(r.has_value()) << "no reply to " << line;
  return r ? nlohmann::json::parse(*r) : nlohmann::json::object();
}

/// The server's journal lines.
class LogCapture {
 public:
  /// The callback to give the server.
  daemon::ControlServer::LogFn fn() {
    return [this](daemon::Severity, std::string line) {
      const std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(std::move(line));
    };
  }
  /// Every line so far.
  std::vector<std::string> lines() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }
  /// Waits up to `timeout_ms` for a line containing `text`; returns it ("" if none came).
  std::string wait_for(const std::string& text, int timeout_ms = 2000) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      for (const std::string& l : lines()) {
        if (l.find(text) != std::string::npos) {
          return l;
        }
      }
      if (std::chrono::steady_clock::now() > until) {
        return "";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

}  // namespace teleop::test
