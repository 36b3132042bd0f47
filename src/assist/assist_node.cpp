// jk_assist: an example exoskeleton assist controller (include/jk/assist.h)
// on the estimator, in one process. It is joint_kinetics_node (the same
// KineticsNode: parameters, robot_description, joint_states, the wrench
// inputs through tf2, the device's applied torque on device_efforts or in
// joint_states, the node's topics and /diagnostics) with the assist acting
// on each output in process, before the node publishes it:
//   device_command (sensor_msgs/JointState): name = ~device_joints, effort =
//   the assist's command (N m or N), header.stamp = the joint state's the
//   command comes from; what jk_simulator's exoskeleton takes.
// Its own parameters (private; config/assist_leg3.yaml documents them):
// gain, assist_cutoff_hz, assist_filter_order, max_effort, max_rate,
// assist_watchdog; it needs the node's device_source (not none),
// device_joints (set) and sample_rate_hz (> 0, the low-pass's design rate).
// Bad parameters, or device joints the model does not have, stop it at start
// (exit status 1) with a message naming them.
//
// Watchdog: a steady timer ticks every assist_watchdog / 10 and the assist
// stops at 0.9 assist_watchdog without a biological moment, so the zero
// command goes out at most assist_watchdog after the last one; while stopped
// (and before the first sample) every tick publishes the zero command.
#include <ros/ros.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <sensor_msgs/JointState.h>

#include "jk/assist.h"
#include "kinetics_node.h"
#include "process.h"

namespace {

constexpr uint32_t kQueue = 10;
constexpr int kTicksPerWatchdog = 10;

int64_t steady_ns() { return static_cast<int64_t>(ros::SteadyTime::now().toNSec()); }

// the core's field names (jk_assist_config) as this node's parameters
std::string parameter_message(const ros::NodeHandle &pnh, const std::string &err) {
  static const std::pair<const char *, const char *> names[] = {
      {"joints", "device_joints"},
      {"cutoff_hz / filter_order", "assist_cutoff_hz / assist_filter_order"},
      {"cutoff_hz", "assist_cutoff_hz"},
      {"watchdog", "assist_watchdog"}};
  for (const auto &n : names) {
    const std::string field = n.first;
    if (err.compare(0, field.size(), field) == 0 && err.size() > field.size() &&
        (err[field.size()] == ':' || err[field.size()] == '['))
      return pnh.resolveName(n.second) + err.substr(field.size());
  }
  const size_t colon = err.find(':');
  if (colon == std::string::npos || colon == 0) return err;
  return pnh.resolveName(err.substr(0, colon)) + err.substr(colon);
}

class AssistNode {
 public:
  AssistNode(ros::NodeHandle nh, ros::NodeHandle pnh) : node_(nh, pnh) {
    const jk::KineticsPipeline &p = node_.pipeline();
    if (!p.has_device())
      throw std::invalid_argument(pnh.resolveName("device_source") +
                                  ": none; jk_assist needs the torque the device applies (topic or "
                                  "joint_states) to tell the biological moment from the total");
    if (!pnh.hasParam("device_joints"))
      throw std::invalid_argument(
          pnh.resolveName("device_joints") +
          ": not set (the joints the device drives and jk_assist commands)");
    jk_assist_config c = jk_assist_defaults();
    pnh.param("gain", c.gain, c.gain);
    pnh.param("assist_cutoff_hz", c.cutoff_hz, c.cutoff_hz);
    pnh.param("assist_filter_order", c.filter_order, c.filter_order);
    pnh.param("max_effort", c.max_effort, c.max_effort);
    pnh.param("max_rate", c.max_rate, c.max_rate);
    pnh.param("assist_watchdog", watchdog_, c.watchdog);
    c.sample_rate_hz = 0.0;
    pnh.param("sample_rate_hz", c.sample_rate_hz, c.sample_rate_hz);
    if (!(c.sample_rate_hz > 0))
      throw std::invalid_argument(pnh.resolveName("sample_rate_hz") +
                                  ": must be the joint states' rate (> 0): jk_assist designs its "
                                  "low-pass and its first rate step for it");
    if (!(watchdog_ > 0) || !std::isfinite(watchdog_))
      throw std::invalid_argument(pnh.resolveName("assist_watchdog") +
                                  ": must be finite and > 0 s");
    // the core stops at 0.9 watchdog, the tick comes every 0.1 watchdog
    c.watchdog = (1.0 - 1.0 / kTicksPerWatchdog) * watchdog_;
    std::vector<const char *> joints;
    for (const std::string &j : p.device_joints()) joints.push_back(j.c_str());
    c.njoint = static_cast<int>(joints.size());
    c.joints = joints.data();
    char err[512];
    assist_ = jk_assist_create(&p.model(), &c, err, sizeof err);
    if (!assist_) throw std::invalid_argument(parameter_message(pnh, err));

    command_.name = p.device_joints();
    command_.effort.assign(command_.name.size(), 0.0);
    pub_ = nh.advertise<sensor_msgs::JointState>("device_command", kQueue);
    node_.set_output_listener([this](const jk::KineticsPipeline &pl) { on_sample(pl); });
    tick_ = nh.createSteadyTimer(ros::WallDuration(watchdog_ / kTicksPerWatchdog),
                                 &AssistNode::tick, this);
    ROS_INFO(
        "jk_assist: gain %g at %zu joints, low-pass %g Hz (delay %.2f ms), limits %g N m and %g N "
        "m/s, "
        "watchdog %g s",
        c.gain, command_.name.size(), c.cutoff_hz, 1e3 * jk_assist_delay(assist_), c.max_effort,
        c.max_rate, watchdog_);
  }
  ~AssistNode() { jk_assist_destroy(assist_); }
  AssistNode(const AssistNode &) = delete;
  AssistNode &operator=(const AssistNode &) = delete;

  bool exit_requested() const { return node_.exit_requested(); }

 private:
  void on_sample(const jk::KineticsPipeline &p) {
    const int state =
        jk_assist_sample(assist_, steady_ns(), p.output().biological, command_.effort.data());
    command_.header.stamp = p.efforts().header.stamp;
    pub_.publish(command_);
    report(state);
  }

  void tick(const ros::SteadyTimerEvent &) {
    const int state = jk_assist_tick(assist_, steady_ns(), command_.effort.data());
    if (state != JK_ASSIST_ON) {
      command_.header.stamp = ros::Time::now();
      pub_.publish(command_);  // 0
    }
    report(state);
  }

  void report(int state) {
    if (state == reported_) return;
    if (state == JK_ASSIST_ON)
      ROS_INFO("jk_assist: assisting");
    else if (state != JK_ASSIST_WAITING)
      ROS_ERROR("jk_assist: %s; with the check every %g s, 0 is out within assist_watchdog %g s",
                jk_assist_message(assist_), watchdog_ / kTicksPerWatchdog, watchdog_);
    reported_ = state;
  }

  jk::KineticsNode node_;
  jk_assist *assist_ = nullptr;
  double watchdog_ = 0.0;
  sensor_msgs::JointState command_;
  ros::Publisher pub_;
  ros::SteadyTimer tick_;
  int reported_ = JK_ASSIST_WAITING;
};

}  // namespace

int main(int argc, char **argv) {
  jk::keep_heap();  // before ros::init starts any thread
  ros::init(argc, argv, "jk_assist");
  ros::NodeHandle nh, pnh("~");  // starts roscpp's internals
  jk::start_timer_thread();
  jk::keep_stack();
  try {
    AssistNode node(nh, pnh);
    ros::spin();
    if (node.exit_requested()) return 1;
  } catch (const std::exception &e) {
    ROS_FATAL("jk_assist: %s", e.what());
    return 1;
  }
  return 0;
}
