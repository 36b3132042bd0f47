// Process set-up shared by the programs that run the kinetics pipeline in a
// stream (joint_kinetics_node, jk_assist): no page faults once streaming
// (docs/robustness.md#soak-and-load). A nodelet shares its manager's process
// and does neither.
#ifndef JK_NODE_PROCESS_H
#define JK_NODE_PROCESS_H

#include <cstddef>

namespace jk {

// The heap the process keeps: roscpp allocates per message (serialisation
// buffers, queue nodes) in its threads, and glibc would hand memory back to
// the system when it frees some (trim, unmap) and fault fresh pages in when
// load grows again: each such page is a page fault in the middle of the
// stream. So one arena for every thread, no trimming, no separate mappings
// for large blocks, and a reserve of kHeapReserve bytes touched once now.
// Call first in main, before ros::init starts any thread.
constexpr size_t kHeapReserve = 16u << 20;
void keep_heap();

// The calling thread's stack, kStackReserve bytes below the caller, touched
// once now. The callbacks run on the main thread (ros::spin), and a deeper
// call than the stream has made so far faults fresh stack pages mid-stream:
// perf in the soak caught the first warning of a phase, glibc's vfprintf to
// the unbuffered stderr formatting into an 8 KiB buffer on the stack
// (buffered_vfprintf from ros::console::_print). Linux keeps a stack's pages
// once touched. Call in main, before spinning.
constexpr size_t kStackReserve = 256u << 10;
void keep_stack();

// roscpp starts the thread of its internal timer manager (the retry timers
// of publisher links) at the first publisher that drops its connection, and
// the new thread's stack is then faulted in mid-stream (perf in the soak:
// pthread_create from TransportPublisherLink::onConnectionDropped). Adding a
// timer starts that thread: this does so now. Call once roscpp has started
// (after the first ros::NodeHandle).
void start_timer_thread();

}  // namespace jk

#endif
