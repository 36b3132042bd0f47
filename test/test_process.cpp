// process.h's keep_heap, through glibc's own statistics (mallinfo2): after
// it, a block far above glibc's default mmap threshold (128 kB) comes from
// the heap, not a mapping of its own, and freeing it does not hand the
// pages back (no trim). keep_stack, through the thread's own fault count:
// after it, a call 200 kB deep faults no page, while in a thread without it
// the same call faults its pages. start_timer_thread needs a running
// roscpp: the soak checks it (0 page faults after warm-up, scripts/soak.sh).
#include <malloc.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "process.h"

TEST(Process, KeepHeapKeepsLargeBlocksInTheHeapAndNeverTrims) {
  jk::keep_heap();
  const struct mallinfo2 before = mallinfo2();
  EXPECT_GE(before.arena, jk::kHeapReserve) << "the reserve stays in the heap after its free";
  const size_t big = 4u << 20;
  void *p = std::malloc(big);
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, big);
  __asm__ volatile("" : : "r"(p) : "memory");
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblks, before.hblks) << "a 4 MB block got a mapping of its own";
  std::free(p);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.arena, during.arena > before.arena ? during.arena : before.arena) << "the heap was trimmed";
  EXPECT_GE(after.fordblks, big) << "the freed block is kept for reuse";
}

namespace {

long thread_minor_faults() {
  struct rusage u;
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

// a call that uses about 200 kB of stack below its caller, every page written
__attribute__((noinline)) void deep_call() {
  char frame[200u << 10];
  std::memset(frame, 1, sizeof frame);
  __asm__ volatile("" : : "r"(frame) : "memory");
}

// the minor faults of deep_call in a fresh thread (its stack untouched so
// far), after keep_stack or not
long deep_call_faults(bool keep) {
  long faults = -1;
  std::thread t([&] {
    if (keep) jk::keep_stack();
    const long before = thread_minor_faults();
    deep_call();
    faults = thread_minor_faults() - before;
  });
  t.join();
  return faults;
}

}  // namespace

TEST(Process, KeepStackFaultsTheStackInOnce) {
  static_assert(jk::kStackReserve > (200u << 10) + (16u << 10), "room for deep_call and its caller");
  EXPECT_GE(deep_call_faults(false), 40) << "the control: a fresh stack faults (200 kB = 50 pages)";
  EXPECT_EQ(deep_call_faults(true), 0) << "pages of the kept stack faulted again";
}
