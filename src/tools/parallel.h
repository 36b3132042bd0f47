// Work split over the machine's cores for jk_analyze's whole-trial passes
// (csv.cpp's parsing and formatting, filtering, the dynamics of each sample):
// contiguous ranges, the first on the calling thread. An exception ends its
// range, and the lowest range's is rethrown once all have ended, so a
// caller that throws at the first bad item gives the error one thread would.
#ifndef JK_TOOLS_PARALLEL_H
#define JK_TOOLS_PARALLEL_H

#include <algorithm>
#include <cstddef>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace jk {

// The cores to use, up to 8.
inline std::size_t cores() {
  return std::max<std::size_t>(1, std::min<std::size_t>(std::thread::hardware_concurrency(), 8));
}

// f(begin, end) on ranges of [0, n) of at least `grain` items, at most one
// per core; the first on the calling thread, and where no thread can be
// started, there too. Rethrows the exception of the lowest range that threw.
template <class F>
void for_each_range(std::size_t n, std::size_t grain, F f) {
  const std::size_t parts =
      std::max<std::size_t>(1, std::min(cores(), n / std::max<std::size_t>(grain, 1)));
  const std::size_t per = (n + parts - 1) / parts;
  std::vector<std::exception_ptr> failure(parts);
  const auto run = [&](std::size_t k) {
    try {
      f(std::min(n, k * per), std::min(n, (k + 1) * per));
    } catch (...) {
      failure[k] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t k = 1; k < parts; k++) {
    try {
      workers.emplace_back(run, k);
    } catch (const std::system_error &) {
      run(k);
    }
  }
  run(0);
  for (std::thread &w : workers) w.join();
  for (const std::exception_ptr &e : failure)
    if (e) std::rethrow_exception(e);
}

}  // namespace jk

#endif
