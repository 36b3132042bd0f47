// main of every rostest program: gtest on this thread, ROS callbacks on one
// spinner thread (one thread keeps each topic's callbacks in arrival order).
#include <gtest/gtest.h>
#include <ros/ros.h>

int main(int argc, char **argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "jk_rostest");  // the .test file gives the name
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
