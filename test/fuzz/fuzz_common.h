// Shared bits of the libFuzzer harnesses (test/fuzz/fuzz_<surface>.cpp).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <exception>
#include <string>
#include <vector>

#include <console_bridge/console.h>

// An invariant: on failure say which and abort, which libFuzzer reports as
// a crash (and saves the input). fprintf to stderr: run the saved input
// without -close_fd_mask to see the message.
#define JK_FUZZ_CHECK(cond, ...)                                              \
  do {                                                                        \
    if (!(cond)) {                                                            \
      std::fprintf(stderr, "\n%s:%d: invariant failed: %s: ", __FILE__,       \
                   __LINE__, #cond);                                          \
      std::fprintf(stderr, __VA_ARGS__);                                      \
      std::fprintf(stderr, "\n");                                             \
      std::abort();                                                           \
    }                                                                         \
  } while (0)

namespace jk_fuzz {

inline std::string slurp(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
    std::abort();
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool all_finite(const std::vector<double> &v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// console_bridge (urdfdom's logging) silenced without changing what the
// adapter sees: the adapter installs its own handler around each parse to
// collect urdfdom's errors and forwards the other levels to the previous
// handler, which is this one. (setLogLevel(CONSOLE_BRIDGE_LOG_NONE) would
// also stop the errors reaching the adapter, and so change its results.)
class SilentOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string &, console_bridge::LogLevel, const char *, int) override {}
};

inline void silence_console_bridge() {
  static SilentOutput silent;
  console_bridge::useOutputHandler(&silent);
}

}  // namespace jk_fuzz
