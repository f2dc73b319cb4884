// Regression driver of a fuzz target when it is not linked with libFuzzer: runs
// LLVMFuzzerTestOneInput on every file named on the command line or found (sorted) in a named
// directory. A failed invariant aborts (the test fails, naming the input); an uncaught exception
// is reported with the input and fails the run. No input at all is an error, so a corpus that went
// missing cannot pass silently.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_check.hpp"

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::string> collect(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path p(argv[i]);
    if (fs::is_directory(p)) {
      std::vector<std::string> here;
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_regular_file() && e.path().filename().string().front() != '.') {
          here.push_back(e.path().string());
        }
      }
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p.string());
    } else {
      std::fprintf(stderr, "fuzz driver: '%s' is neither a file nor a directory\n", argv[i]);
      files.clear();
      return files;
    }
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> files = collect(argc, argv);
  if (files.empty()) {
    std::fprintf(stderr, "fuzz driver: no inputs (usage: %s FILE|DIR...)\n", argv[0]);
    return 2;
  }
  int failed = 0;
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    if (!in.eof() && in.fail()) {
      std::fprintf(stderr, "fuzz driver: cannot read '%s'\n", f.c_str());
      ++failed;
      continue;
    }
    teleop::fuzz::current_input = f.c_str();
    try {
      (void)LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                   bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fuzz driver: %s: uncaught exception: %s\n", f.c_str(), e.what());
      ++failed;
    } catch (...) {
      std::fprintf(stderr, "fuzz driver: %s: uncaught non-standard exception\n", f.c_str());
      ++failed;
    }
  }
  teleop::fuzz::current_input = nullptr;
  std::printf("%zu passed, %d failed\n", files.size() - static_cast<std::size_t>(failed), failed);
  return failed == 0 ? 0 : 1;
}
