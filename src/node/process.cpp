#include "process.h"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <ros/callback_queue.h>
#include <ros/internal_timer_manager.h>
#include <ros/ros.h>
#include <ros/timer_manager.h>

namespace jk {

void keep_heap() {
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  void *reserve = std::malloc(kHeapReserve);
  if (reserve != nullptr) {
    // not zeros: malloc + memset 0 becomes calloc, which leaves fresh pages
    // untouched; and the compiler may drop a block written and freed unread
    std::memset(reserve, 0x5a, kHeapReserve);
    __asm__ volatile("" : : "r"(reserve) : "memory");
    std::free(reserve);
  }
}

// noinline: the frame must lie below the caller's; the asm uses the block,
// so that the compiler cannot drop the stores to it (as in keep_heap)
__attribute__((noinline)) void keep_stack() {
  char reserve[kStackReserve];
  std::memset(reserve, 0x5a, sizeof reserve);
  __asm__ volatile("" : : "r"(reserve) : "memory");
}

void start_timer_thread() {
  ros::InternalTimerManagerPtr timers = ros::getInternalTimerManager();
  const int32_t handle = timers->add(
      ros::WallDuration(3600.0), [](const ros::SteadyTimerEvent &) {}, ros::getGlobalCallbackQueue(),
      ros::VoidConstPtr(), true);
  timers->remove(handle);
}

}  // namespace jk
