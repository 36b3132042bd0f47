// process.h's keep_heap, through glibc's own statistics (mallinfo2): after
// it, a block far above glibc's default mmap threshold (128 kB) comes from
// the heap, not a mapping of its own, and freeing it does not hand the
// pages back (no trim). start_timer_thread needs a running roscpp: the soak
// checks it (0 page faults after warm-up, scripts/soak.sh).
#include <malloc.h>

#include <cstdlib>
#include <cstring>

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
