#pragma once
// Reading a whole input file with bounds: only regular files (devices, FIFOs, sockets and
// directories are refused after opening, from fstat on the opened descriptor, so nothing blocks or
// reads forever) and at most a given size. Shared by the configuration loader, the robot model
// loader and the replay reader; each caller states its own limit (docs/configuration.md, "Input
// limits").
#include <cstddef>
#include <cstdint>
#include <string>

#include "teleop/core/error.hpp"

namespace teleop::hal {

/// Why a file could not be read.
enum class FileReadProblem : std::uint8_t {
  kNotFound,    ///< no such file
  kCannotOpen,  ///< open() failed otherwise (permissions, ...)
  kNotRegular,  ///< a directory, device, FIFO or socket
  kTooLarge,    ///< larger than the caller's limit
  kReadError,   ///< read() failed
};

/// Thrown by read_bounded_file(). `reason()` is the message without the file name, e.g.
/// "not a regular file (a FIFO); allowed: a regular file of at most 1048576 bytes (1 MiB)".
class FileReadError : public Error {
 public:
  /// `path` as given by the caller; `reason` says what is wrong and what is allowed.
  FileReadError(FileReadProblem problem, std::string path, const std::string& reason);
  /// The kind of problem.
  [[nodiscard]] FileReadProblem problem() const noexcept { return problem_; }
  /// The file as given.
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// What is wrong and what is allowed, without the file name.
  [[nodiscard]] const std::string& reason() const noexcept { return reason_; }

 private:
  FileReadProblem problem_;
  std::string path_;
  std::string reason_;
};

/// Returns the content of the regular file `path`, at most `max_bytes` [bytes] long. Opens with
/// O_NONBLOCK (a FIFO without writer does not block the open), checks the type and size with
/// fstat on the descriptor, then reads at most `max_bytes` + 1 bytes (a file growing while read
/// is caught too). Throws FileReadError; never blocks on a device.
[[nodiscard]] std::string read_bounded_file(const std::string& path, std::size_t max_bytes);

/// "1048576 bytes (1 MiB)" style text for a limit [bytes], used in messages and docs.
[[nodiscard]] std::string describe_byte_limit(std::size_t max_bytes);

}  // namespace teleop::hal
