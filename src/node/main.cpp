// joint_kinetics_node: joint states and wrenches in, efforts, powers, loads
// out (see config/kinetics.yaml and the README). Exit status 1 with a FATAL
// message naming the problem when robot_description or a parameter is bad,
// or when the ROS master restarted (~master_restart exit, the default).
#include <malloc.h>

#include <cstdlib>
#include <cstring>
#include <exception>

#include <ros/internal_timer_manager.h>
#include <ros/timer_manager.h>
#include <ros/ros.h>

#include "kinetics_node.h"

namespace {

// The heap the process will keep: roscpp allocates per message (serialisation
// buffers, queue nodes) in its threads, and glibc would hand memory back to
// the system when it frees some (trim, unmap) and fault fresh pages in when
// load grows again (a burst, a faster stream): each such page is a page fault
// in the middle of the stream. So: one arena for every thread, no trimming,
// no separate mappings for large blocks, and a reserve touched once now, so
// that later growth reuses pages that are already there.
constexpr size_t kHeapReserve = 16u << 20;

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

// roscpp starts the thread of its internal timer manager (the retry timers
// of publisher links) at the first publisher that drops its connection; the
// new thread's stack is then faulted in mid-stream (traced with perf in the
// soak: pthread_create from TransportPublisherLink::onConnectionDropped when
// a driver restarted). Adding a timer starts that thread: start it now.
void start_timer_thread() {
  ros::InternalTimerManagerPtr timers = ros::getInternalTimerManager();
  const int32_t handle = timers->add(
      ros::WallDuration(3600.0), [](const ros::SteadyTimerEvent &) {},
      ros::getGlobalCallbackQueue(), ros::VoidConstPtr(), true);
  timers->remove(handle);
}

}  // namespace

int main(int argc, char **argv) {
  keep_heap();  // before ros::init starts any thread
  ros::init(argc, argv, "joint_kinetics_node");
  ros::NodeHandle nh, pnh("~");  // starts roscpp's internals
  start_timer_thread();
  try {
    jk::KineticsNode node(nh, pnh);
    ros::spin();
    if (node.exit_requested()) return 1;
  } catch (const std::exception &e) {
    ROS_FATAL("joint_kinetics_node: %s", e.what());
    return 1;
  }
  return 0;
}
