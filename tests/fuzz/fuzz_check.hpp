#pragma once
// Invariant checks of the fuzz targets: a failed check prints what was expected and aborts, which
// libFuzzer reports as a crash (input saved) and the regression driver as a failed test.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace teleop::fuzz {

/// Name of the input being run by the regression driver (nullptr under libFuzzer).
inline const char* current_input = nullptr;

/// Prints the failed invariant (and the input's file when known), then aborts.
[[noreturn]] inline void check_failed(const char* expr, const std::string& what, const char* file,
                                      int line) {
  std::fprintf(stderr, "%s:%d: fuzz invariant violated: %s\n  %s\n", file, line, expr,
               what.c_str());
  if (current_input != nullptr) {
    std::fprintf(stderr, "  input: %s\n", current_input);
  }
  std::abort();
}

/// With TELEOP_FUZZ_TRACE set, prints what a target made of its input (seed checks).
inline void trace(const std::string& what) {
  static const bool enabled = std::getenv("TELEOP_FUZZ_TRACE") != nullptr;
  if (enabled) {
    std::fprintf(stderr, "%s: %s\n", current_input != nullptr ? current_input : "input",
                 what.c_str());
  }
}

}  // namespace teleop::fuzz

/// Checks an invariant of a fuzz target; `what` (a std::string expression) explains it.
#define FUZZ_CHECK(cond, what)                                                    \
  do {                                                                            \
    if (!(cond)) {                                                                \
      ::teleop::fuzz::check_failed(#cond, std::string(what), __FILE__, __LINE__); \
    }                                                                             \
  } while (false)
