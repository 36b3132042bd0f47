// Work split over the machine's cores for jk_analyze's whole-trial passes
// (csv.cpp's parsing and formatting, filtering, the dynamics of each sample):
// contiguous ranges, the first on the calling thread, so that a caller that
// stops each range at its first failure and reports the lowest range's gives
// the same error as one thread would.
#ifndef JK_TOOLS_PARALLEL_H
#define JK_TOOLS_PARALLEL_H

#include <algorithm>
#include <cstddef>
#include <system_error>
#include <thread>
#include <vector>

namespace jk {

// The cores to use, up to kMaxRanges.
constexpr std::size_t kMaxRanges = 8;
inline std::size_t cores() {
  return std::max<std::size_t>(1, std::min<std::size_t>(std::thread::hardware_concurrency(), kMaxRanges));
}

// f(k, begin, end) on ranges of [0, n) of at least `grain` items, at most
// one per core; range k = 0 on the calling thread, and where no thread can
// be started, there too. Returns the number of ranges (f's k is below it).
template <class F>
std::size_t for_each_range(std::size_t n, std::size_t grain, F f) {
  const std::size_t parts =
      std::max<std::size_t>(1, std::min(cores(), n / std::max<std::size_t>(grain, 1)));
  const std::size_t per = (n + parts - 1) / parts;
  std::vector<std::thread> workers;
  for (std::size_t k = 1; k < parts; k++) {
    const std::size_t b = std::min(n, k * per), e = std::min(n, b + per);
    try {
      workers.emplace_back(f, k, b, e);
    } catch (const std::system_error &) {
      f(k, b, e);
    }
  }
  f(0, 0, std::min(n, per));
  for (std::thread &w : workers) w.join();
  return parts;
}

}  // namespace jk

#endif
