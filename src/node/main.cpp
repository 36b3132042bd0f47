// joint_kinetics_node: joint states and wrenches in, efforts, powers, loads
// out (see config/kinetics.yaml and the README). Exit status 1 with a FATAL
// message naming the problem when robot_description or a parameter is bad,
// or when the ROS master restarted (~master_restart exit, the default).
#include <exception>

#include <ros/ros.h>

#include "kinetics_node.h"
#include "process.h"

int main(int argc, char **argv) {
  jk::keep_heap();  // before ros::init starts any thread
  ros::init(argc, argv, "joint_kinetics_node");
  ros::NodeHandle nh, pnh("~");  // starts roscpp's internals
  jk::start_timer_thread();
  jk::keep_stack();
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
