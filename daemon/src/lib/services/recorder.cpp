// Telemetry ring + CSV writer thread (see recorder.hpp).
#include "teleop/daemon/recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "teleop/daemon/control_protocol.hpp"
#include "teleop/daemon/telemetry_csv.hpp"

namespace teleop::daemon {

std::string recording_name_problem(std::string_view name) {
  const auto allowed = [](char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
           ch == '.' || ch == '_' || ch == '-';
  };
  const char* why = nullptr;
  if (name.empty()) {
    why = "it is empty";
  } else if (name.size() > kMaxRecordingNameBytes) {
    why = "it is too long";
  } else if (name.find('/') != std::string_view::npos) {
    why = "it contains '/'";
  } else if (name.front() == '.' || name.front() == '-') {
    why = "it starts with '.' or '-'";
  } else if (!std::all_of(name.begin(), name.end(), allowed)) {
    why = "it contains a character outside A-Z a-z 0-9 . _ -";
  }
  if (why == nullptr) {
    return {};
  }
  return "recording name \"" + printable_text(name, 64) + "\" refused (" + why +
         "); allowed: a plain file name in the recording directory, 1.." +
         std::to_string(kMaxRecordingNameBytes) +
         " characters of A-Z a-z 0-9 . _ -, not starting with '.' or '-', e.g. run-01.csv";
}

Recorder::Recorder(RecorderConfig config)
    : config_(std::move(config)),
      ring_(std::make_unique<hal::SpscRing<TelemetryRecord, kRingCapacity>>()) {
  if (config_.decimation < 1) {
    throw RecorderError("recording decimation must be at least 1 (every cycle), not " +
                        std::to_string(config_.decimation));
  }
  buffer_.reserve(1U << 17U);
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  (void)stop();
  quit_.store(true, std::memory_order_release);
  thread_.join();
}

bool Recorder::push(const TelemetryRecord& record) noexcept {
  if (!active_.load(std::memory_order_acquire)) {
    return false;
  }
  if (ring_->try_push(record)) {
    return true;
  }
  if (config_.lossless && !stalled_.load(std::memory_order_relaxed)) {
    return push_waiting(record);
  }
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool Recorder::push_waiting(const TelemetryRecord& record) noexcept {
  // Simulated time only (RecorderConfig::lossless): the loop has no deadline, so it may sleep.
  constexpr std::chrono::microseconds kSlice{200};
  waits_.fetch_add(1, std::memory_order_relaxed);
  std::uint64_t seen = popped_.load(std::memory_order_acquire);
  auto progress_at = std::chrono::steady_clock::now();
  while (active_.load(std::memory_order_acquire) && !failed_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(kSlice);
    if (ring_->try_push(record)) {
      return true;
    }
    const std::uint64_t popped = popped_.load(std::memory_order_acquire);
    const auto now = std::chrono::steady_clock::now();
    if (popped != seen) {
      seen = popped;
      progress_at = now;
    } else if (now - progress_at >= kLosslessStallTimeout) {
      stalled_.store(true, std::memory_order_relaxed);  // drop from now on, never hang
      break;
    }
  }
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

std::string Recorder::start(const std::string& file) {
  if (file.empty()) {
    throw RecorderError("record start: no file name given");
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  if (file_ != nullptr) {
    throw RecorderError("record start: already recording to " + path_ +
                        " (run 'record stop' first)");
  }
  std::filesystem::path p(file);
  if (p.is_relative()) {
    p = std::filesystem::path(config_.directory) / p;
  }
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(p, ec);
  const std::string path = ec ? p.string() : abs.lexically_normal().string();
  std::FILE* f = std::fopen(path.c_str(), "wx");  // never overwrite an existing recording
  if (f == nullptr) {
    const int err = errno;
    throw RecorderError("record start: cannot create " + path + ": " +
                        std::strerror(err) +  // NOLINT(concurrency-mt-unsafe)
                        (err == EEXIST ? " (choose a new name)" : ""));
  }
  const std::string header = telemetry_csv_header();
  if (std::fwrite(header.data(), 1, header.size(), f) != header.size()) {
    const int err = errno;
    (void)std::fclose(f);
    throw RecorderError("record start: cannot write " + path + ": " +
                        std::strerror(err));  // NOLINT(concurrency-mt-unsafe)
  }
  // Discard anything a racing push left in the ring after the previous stop.
  TelemetryRecord stale;
  while (ring_->try_pop(stale)) {
  }
  file_ = f;
  path_ = path;
  rows_ = 0;
  have_t0_ = false;
  have_previous_ = false;
  error_.clear();
  dropped_.store(0, std::memory_order_relaxed);
  waits_.store(0, std::memory_order_relaxed);
  failed_.store(false, std::memory_order_relaxed);
  stalled_.store(false, std::memory_order_relaxed);
  active_.store(true, std::memory_order_release);
  return path_;
}

std::string Recorder::start_named(const std::string& name) {
  if (const std::string problem = recording_name_problem(name); !problem.empty()) {
    throw RecorderError("record start: " + problem);
  }
  return start((std::filesystem::path(config_.directory) / name).string());
}

RecorderStatus Recorder::stop() {
  active_.store(false, std::memory_order_release);
  const std::lock_guard<std::mutex> lock(mutex_);
  while (file_ != nullptr && ring_->size_approx() > 0) {
    (void)drain_locked();  // write everything that is left
  }
  close_locked();
  return status_locked();
}

RecorderStatus Recorder::status() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return status_locked();
}

RecorderStatus Recorder::status_locked() const {
  RecorderStatus s;
  s.active = file_ != nullptr;
  s.path = path_;
  s.rows_written = rows_;
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.waits = waits_.load(std::memory_order_relaxed);
  s.error = error_;
  if (s.error.empty() && stalled_.load(std::memory_order_relaxed)) {
    s.error = "lossless recording to " + path_ + ": the writer took no row for " +
              std::to_string(kLosslessStallTimeout.count()) +
              " s (disk stuck?); later rows were dropped and counted instead of waiting";
  }
  return s;
}

void Recorder::run() {
  while (!quit_.load(std::memory_order_acquire)) {
    bool behind = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (file_ != nullptr) {
        behind = drain_locked();
      }
    }
    // Lossless mode with more than one round queued: go on at once (the loop may be waiting).
    // Otherwise one round per period, as on the real clock.
    if (!(behind && config_.lossless)) {
      std::this_thread::sleep_for(config_.writer_period);
    }
  }
}

bool Recorder::drain_locked() {
  TelemetryRecord record;
  buffer_.clear();
  std::uint64_t rows = 0;
  std::uint64_t popped = 0;
  bool bounded = false;
  while (ring_->try_pop(record)) {
    ++popped;
    if (!keep_locked(record)) {
      continue;
    }
    if (!have_t0_) {
      t0_ns_ = record.t_ns;
      have_t0_ = true;
    }
    append_telemetry_csv_row(record, t0_ns_, buffer_);
    ++rows;
    if (buffer_.size() > (1U << 16U)) {
      bounded = true;  // bounded work per lock hold; the rest comes next round
      break;
    }
  }
  popped_.fetch_add(popped, std::memory_order_release);
  if (buffer_.empty()) {
    return false;
  }
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    error_ =
        "write to " + path_ + " failed: " + std::strerror(errno);  // NOLINT(concurrency-mt-unsafe)
    failed_.store(true, std::memory_order_release);  // a waiting lossless push gives up
    active_.store(false, std::memory_order_release);
    close_locked();
    return false;
  }
  rows_ += rows;
  return bounded;
}

bool Recorder::keep_locked(const TelemetryRecord& record) noexcept {
  const bool first = !have_previous_;
  const bool changed =
      !first && (record.state != previous_state_ || record.clutch != previous_clutch_);
  if (first) {
    first_cycle_ = record.cycle;
  }
  have_previous_ = true;
  previous_state_ = record.state;
  previous_clutch_ = record.clutch;
  const auto n = static_cast<std::uint64_t>(config_.decimation);
  return first || changed || n == 1 || (record.cycle - first_cycle_) % n == 0;
}

void Recorder::close_locked() {
  if (file_ == nullptr) {
    return;
  }
  if (std::fclose(file_) != 0 && error_.empty()) {
    error_ =
        "closing " + path_ + " failed: " + std::strerror(errno);  // NOLINT(concurrency-mt-unsafe)
  }
  file_ = nullptr;
}

}  // namespace teleop::daemon
