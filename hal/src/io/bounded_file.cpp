#include "teleop/hal/io/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace teleop::hal {
namespace {

/// Closes the descriptor on every path out of read_bounded_file().
class Fd {
 public:
  explicit Fd(int fd) noexcept : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) {
      (void)::close(fd_);  // read-only: nothing is lost when close fails
    }
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  Fd(Fd&&) = delete;
  Fd& operator=(Fd&&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }

 private:
  int fd_;
};

const char* type_name(mode_t mode) {
  if (S_ISDIR(mode)) {
    return "a directory";
  }
  if (S_ISCHR(mode)) {
    return "a character device";
  }
  if (S_ISBLK(mode)) {
    return "a block device";
  }
  if (S_ISFIFO(mode)) {
    return "a FIFO";
  }
  if (S_ISSOCK(mode)) {
    return "a socket";
  }
  return "not a plain file";
}

}  // namespace

FileReadError::FileReadError(FileReadProblem problem, std::string path, const std::string& reason)
    : Error("'" + path + "': " + reason),
      problem_(problem),
      path_(std::move(path)),
      reason_(reason) {}

std::string describe_byte_limit(std::size_t max_bytes) {
  constexpr std::size_t kMiB = 1024UL * 1024UL;
  std::string out = std::to_string(max_bytes) + " bytes";
  if (max_bytes >= kMiB && max_bytes % kMiB == 0) {
    out += " (" + std::to_string(max_bytes / kMiB) + " MiB)";
  }
  return out;
}

std::string read_bounded_file(const std::string& path, std::size_t max_bytes) {
  const std::string allowed =
      "allowed: a regular file of at most " + describe_byte_limit(max_bytes);
  const int raw = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (raw < 0) {
    const int err = errno;
    if (err == ENOENT) {
      throw FileReadError(FileReadProblem::kNotFound, path, "file not found");
    }
    throw FileReadError(FileReadProblem::kCannotOpen, path,
                        std::string("cannot be opened: ") + std::strerror(err) +
                            (err == EACCES ? " (check permissions)" : ""));
  }
  const Fd fd(raw);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    throw FileReadError(FileReadProblem::kReadError, path,
                        std::string("cannot be examined (fstat): ") + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw FileReadError(
        FileReadProblem::kNotRegular, path,
        std::string("not a regular file (") + type_name(st.st_mode) + "); " + allowed);
  }
  if (st.st_size < 0 || static_cast<unsigned long long>(st.st_size) > max_bytes) {
    throw FileReadError(FileReadProblem::kTooLarge, path,
                        std::to_string(st.st_size) + " bytes; " + allowed);
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      if (text.size() > max_bytes) {
        throw FileReadError(FileReadProblem::kTooLarge, path,
                            "grew past the limit while being read; " + allowed);
      }
      text.resize(text.size() + 4096);  // the file may have grown since fstat
    }
    const ssize_t n = ::read(fd.get(), text.data() + used, text.size() - used);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      throw FileReadError(FileReadProblem::kReadError, path,
                          std::string("read error: ") + std::strerror(errno));
    }
    if (n == 0) {
      break;
    }
    used += static_cast<std::size_t>(n);
  }
  if (used > max_bytes) {
    throw FileReadError(FileReadProblem::kTooLarge, path,
                        "grew past the limit while being read; " + allowed);
  }
  text.resize(used);
  return text;
}

}  // namespace teleop::hal
