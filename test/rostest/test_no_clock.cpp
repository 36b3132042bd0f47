// rostest case (rostest_no_clock.test): use_sim_time true and no /clock yet.
// Joint states (stamped 50 s, as a bag's header would be) sent while ROS
// time is 0 must be rejected with the "ROS time is 0" warning and nothing
// published; once the test runs /clock (from 100 s), joint states stamped
// with sim time give the right efforts, and /diagnostics counts the
// rejection. Poses at rest (velocity 0 given): efforts jk_rnea(q, 0, 0) within
// 1e-9 relative.
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "rostest_util.h"

namespace {

bool is_node_warning(const rosgraph_msgs::Log &m, const std::string &text) {
  return m.name == "/joint_kinetics" && m.level == rosgraph_msgs::Log::WARN &&
         m.msg.find(text) != std::string::npos;
}

TEST(NoClock, NothingPublishedUntilClockRuns) {
  bool sim = false;
  ASSERT_TRUE(ros::param::get("/use_sim_time", sim) && sim) << "the .test sets /use_sim_time";
  jkr::Rig rig;
  jkr::Outbox<rosgraph_msgs::Clock> clock(rig.nh, "/clock");
  jkr::Inbox<rosgraph_msgs::Log> rosout(rig.nh, "/rosout");
  jkr::Inbox<diagnostic_msgs::DiagnosticArray> diag(rig.nh, "/diagnostics");
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
  const std::vector<double> zero(rig.ref.nv(), 0.0);
  const std::vector<double> q0 = jkr::fixed_random(9, rig.ref.nv(), 1.0);

  // messages while ROS time is 0: their warning says they were not used. Our
  // /rosout link to the node may come up after its first warning, and the node
  // warns at most once a second, so one message is sent every 1.2 s until a
  // warning arrives; that warning is then the last message's, so none sent
  // before /clock is still waiting in the node's queue.
  auto no_clock = [](const std::vector<rosgraph_msgs::Log> &v) {
    for (const auto &m : v)
      if (is_node_warning(m, "ROS time is 0")) return true;
    return false;
  };
  bool warned = false;
  for (int i = 0; i < 12 && !warned; i++) {
    rig.states.publish(jkr::joint_state(rig.ref.joints(), q0, zero, ros::Time(50.0)));
    warned = rosout.wait(no_clock, 1.2);
  }
  ASSERT_TRUE(warned) << "no 'ROS time is 0' warning from the node";

  // /clock runs: sim-time stamps from 100 s are used
  long k = 0;
  auto send = [&] {
    const ros::Time t = ros::Time(100.0) + ros::Duration().fromNSec(10000000LL * k++);
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock.publish(c);
    std::vector<double> q = q0;
    q[0] += 0.01 * k;  // each output tells its sample
    rig.states.publish(jkr::joint_state(rig.ref.joints(), q, zero, t));
  };
  ASSERT_TRUE(jkr::send_until(rig.efforts, 3, send, 20.0)) << "no joint_efforts once /clock runs";
  const std::vector<sensor_msgs::JointState> out = rig.efforts.messages();
  for (size_t i = 0; i < out.size(); i++) {
    EXPECT_GE(out[i].header.stamp, ros::Time(100.0)) << "output " << i << " for a message sent before /clock";
    const long n = std::lround((out[i].header.stamp - ros::Time(100.0)).toSec() * 100) + 1;
    std::vector<double> q = q0;
    q[0] += 0.01 * n;
    jkr::expect_efforts(out[i], rig.ref, rig.ref.efforts(q, zero, zero), 1e-9, "output " + std::to_string(i));
  }

  // diagnostics (published on sim time) count the rejected message
  auto counted = [](const std::vector<diagnostic_msgs::DiagnosticArray> &v) {
    for (const auto &d : v) {
      const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(d);
      // >= 1: a joint state may also beat /clock's first message to the node
      if (s && std::atol(jkr::status_value(*s, "count: no clock").c_str()) >= 1) return true;
    }
    return false;
  };
  ASSERT_TRUE(jkr::send_until(diag, 1, send, 10.0)) << "no /diagnostics once /clock runs";
  EXPECT_TRUE(diag.wait(counted, 5.0)) << "/diagnostics lacks 'count: no clock'";
}

}  // namespace
