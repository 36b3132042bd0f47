// The measurement of jk_latency, shared by the executable (a process of its
// own) and the LatencyProbe nodelet (inside the target's nodelet manager).
//
// It publishes sensor_msgs/JointState for the moving joints of
// robot_description (every joint a smooth sine inside its limits, with its
// exact velocity) on `joint_states` on a steady-clock schedule
// (ros::SteadyTime), stamped ros::Time::now() at publish, and takes latency
// = wall time at the callback of `joint_efforts` - header.stamp (both the
// system clock; use_sim_time must be off). A warm-up (after the first message
// comes back, so that every connection is up) is not counted; then every
// sample published during the duration is matched by its stamp; lost =
// published but not received after `drain` s of silence; breaks = gaps
// between our stamps of more than 9.5 periods (hold-ups of ours), after each
// of which the node withholds 2 outputs (a timing break; estimator.h), so
// that lost <= 2 breaks is a node that lost nothing. Percentiles are
// nearest rank. Rates a sleep cannot keep are not caught up in a burst: after
// a hold-up of more than one period the schedule restarts from now. Messages
// are published as shared pointers: a subscriber in the same process gets
// them without serialisation.
#ifndef JK_TOOLS_LATENCY_PROBE_H
#define JK_TOOLS_LATENCY_PROBE_H

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <ros/node_handle.h>

namespace jk {

struct LatencyOptions {
  std::string target;                     // label of the result line
  std::string samples;                    // "" or a file for every latency (us, one per line)
  std::vector<std::string> wrench_links;  // also publish wrench_<i> in LINK's frame before each state
  double rate = 0, duration = 60, warmup = 2, drain = 1;  // Hz, s, s, s
};

// Runs one measurement. nh's callback queue must be serviced by another
// thread while it runs (an AsyncSpinner, or a nodelet manager's workers).
// Returns true with *result = "<target> <rate_hz> median_us p99_us max_us
// sent received lost breaks", or false with *result = what went wrong (nothing
// subscribes to joint_states or nothing comes back within 10 s, no
// robot_description, sim time, FILE not writable, or *stop set). note()
// receives remarks (schedule restarts, duplicate stamps).
bool measure_latency(ros::NodeHandle &nh, const LatencyOptions &o, const std::atomic<bool> &stop,
                     const std::function<void(const std::string &)> &note, std::string *result);

}  // namespace jk

#endif
