#pragma once
// Helpers of the Recorder tests: a per-test temporary directory, a deterministic record, CSV
// reading, a lowered file size limit, a collector of the recorder's notices.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "teleop/daemon/exchange/telemetry_record.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon::recorder_test {

namespace fs = std::filesystem;

inline fs::path temp_dir() {
  fs::path d =
      fs::temp_directory_path() / ("teleop-rec-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline TelemetryRecord sample(std::uint64_t i) {
  TelemetryRecord r;
  r.t_ns = 5'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000;
  r.cycle = i;
  r.state = DaemonState::kFollowing;
  r.clutch = true;
  r.master_buttons = 1;
  r.scale_k = {2.0, 3.0, 4.0};
  const double t = static_cast<double>(i) * 1e-3;
  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    r.master_raw_m[ua] = 0.01 * std::sin(t + a);
    r.master_filt_m[ua] = 0.01 * std::sin(t + a - 0.007);
    r.slave_cmd_m[ua] = 0.3 + 0.005 * std::sin(t + a);
    r.slave_meas_m[ua] = 0.3 + 0.005 * std::sin(t + a - 0.002);
    r.error_m[ua] = 1e-4 * std::cos(t + a);
  }
  for (std::size_t j = 0; j < kTelemetryJoints; ++j) {
    r.joint_cmd[j] = 0.1 * static_cast<double>(j) + t;
    r.joint_meas[j] = 0.1 * static_cast<double>(j) + t - 1e-4;
  }
  r.wake_latency_us = 12.5;
  r.compute_us = 40.25;
  r.overruns = i / 1000;
  return r;
}

inline std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) {
      fields.push_back(f);
    }
    rows.push_back(fields);
  }
  return rows;
}

inline std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) {
      return i;
    }
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

/// The `cycle` column of CSV rows (header first).
inline std::vector<std::uint64_t> cycles_of(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::uint64_t> out;
  const std::size_t c = column(rows.at(0), "cycle");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    out.push_back(std::stoull(rows[i].at(c)));
  }
  return out;
}

/// Lowers the file size limit for this process (writes beyond it fail with EFBIG instead of
/// raising SIGXFSZ) and restores it.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    (void)::getrlimit(RLIMIT_FSIZE, &saved_);
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lowered = saved_;
    lowered.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &lowered) == 0;
  }
  ~FileSizeLimit() {
    (void)::setrlimit(RLIMIT_FSIZE, &saved_);
    (void)std::signal(SIGXFSZ, previous_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  FileSizeLimit(FileSizeLimit&&) = delete;
  FileSizeLimit& operator=(FileSizeLimit&&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  rlimit saved_{};
  void (*previous_handler_)(int){nullptr};
  bool ok_{false};
};

/// Collects the notices of a recorder (RecorderConfig::on_notice) for a test to wait on.
class Notices {
 public:
  /// The callback to put into RecorderConfig::on_notice (this must outlive the recorder).
  RecorderNotice callback() {
    return [this](Severity severity, const std::string& text) {
      const std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back({severity, text});
      changed_.notify_all();
    };
  }
  /// Waits (at most `timeout`) for a notice containing `part`; returns it, or "" on timeout.
  std::string wait_for(const std::string& part,
                       std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::string found;
    changed_.wait_for(lock, timeout, [&] {
      for (const auto& l : lines_) {
        if (l.text.find(part) != std::string::npos) {
          found = l.text;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  /// The severity of the first notice containing `part` (kDebug when none).
  Severity severity_of(const std::string& part) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : lines_) {
      if (l.text.find(part) != std::string::npos) {
        return l.severity;
      }
    }
    return Severity::kDebug;
  }
  /// Every notice so far, one a line.
  std::string all() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::string out;
    for (const auto& l : lines_) {
      out += l.text + "\n";
    }
    return out;
  }

 private:
  struct Line {
    Severity severity;
    std::string text;
  };
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Line> lines_;
};

}  // namespace teleop::daemon::recorder_test
