// rostest case (rostest_watchdog.test): the watchdog, watchdog_timeout 0.5 s.
// Joint states at 100 Hz; then
//   1. they stop: /diagnostics must report ERROR (level 2) no earlier than
//      the timeout after the last one and within the timeout plus a margin,
//      and nothing is published meanwhile; valid input again: outputs resume
//      (right efforts) and diagnostics leave ERROR;
//   2. they keep coming but invalid (NaN position): the same, while every
//      invalid message is rejected.
// The margin, 0.75 s: the watchdog checks every timeout / 4 (0.125 s) and
// publishes the ERROR at once; the rest is transport and a loaded machine.
// Poses at rest (velocity 0 given), so the efforts are jk_rnea(q, 0, 0)
// within 1e-9 relative whatever the restarts.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "rostest_util.h"

namespace {

using Diag = diagnostic_msgs::DiagnosticArray;
using SteadyClock = std::chrono::steady_clock;
constexpr double kTimeout = 0.5, kMargin = 0.75, kStep = 0.01;

int level_of(const Diag &d) {
  const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(d);
  return s ? s->level : -1;
}

class Watchdog : public ::testing::Test {
 protected:
  Watchdog() : diag(rig.nh, "/diagnostics") {}

  std::vector<double> pose(const ros::Time &t) const {
    std::vector<double> q = jkr::fixed_random(5, rig.ref.nv(), 1.0);
    for (size_t j = 0; j < q.size(); j++) q[j] += 0.3 * std::sin(3.0 * t.toSec() + j);
    return q;
  }
  sensor_msgs::JointState good(const ros::Time &t) const {
    return jkr::joint_state(rig.ref.joints(), pose(t), std::vector<double>(rig.ref.nv(), 0.0), t);
  }
  // Streams valid joint states at 100 Hz for `seconds`; returns the last
  // kinetics level received meanwhile.
  int stream(double seconds) {
    const size_t from = diag.size();
    ros::WallRate rate(1.0 / kStep);
    for (int i = 0; i < seconds / kStep; i++) {
      last_good = rig.next_stamp(kStep);
      rig.states.publish(good(last_good));
      rate.sleep();
    }
    const std::vector<Diag> d = diag.messages();
    int level = -1;
    for (size_t i = from; i < d.size(); i++)
      if (jkr::kinetics_status(d[i])) level = level_of(d[i]);
    return level;
  }
  // Waits for ERROR after the last valid message, sending `between` (if any)
  // every 10 ms meanwhile; checks the time it took and that nothing was published.
  void expect_error(const sensor_msgs::JointState *between, const std::string &what) {
    const size_t outputs = rig.efforts.size(), from = diag.size();
    const SteadyClock::time_point start = SteadyClock::now();
    auto error = [from](const std::vector<Diag> &d) {
      for (size_t i = from; i < d.size(); i++)
        if (level_of(d[i]) == diagnostic_msgs::DiagnosticStatus::ERROR) return true;
      return false;
    };
    bool got = false;
    while (!got && std::chrono::duration<double>(SteadyClock::now() - start).count() < kTimeout + kMargin) {
      if (between) {
        sensor_msgs::JointState m = *between;
        m.header.stamp = rig.next_stamp(kStep);
        rig.states.publish(m);
      }
      got = diag.wait(error, kStep);
    }
    const double took = std::chrono::duration<double>(SteadyClock::now() - start).count();
    ASSERT_TRUE(got) << what << ": no ERROR in /diagnostics within " << kTimeout + kMargin << " s";
    // the last valid message went out up to one step before start
    EXPECT_GE(took, kTimeout - kStep) << what << ": ERROR before the watchdog timeout";
    EXPECT_EQ(rig.efforts.size(), outputs) << what << ": efforts published without valid input";
    std::printf("%s: ERROR after %.3f s (timeout %.3f s)\n", what.c_str(), took, kTimeout);
  }
  // Valid input again: the next output is right, and diagnostics leave ERROR.
  void expect_resumed(const std::string &what) {
    const size_t before = rig.efforts.size();
    last_good = rig.next_stamp(kStep);
    const sensor_msgs::JointState m = good(last_good);
    rig.states.publish(m);
    const std::vector<double> zero(rig.ref.nv(), 0.0);
    jkr::expect_next_output(rig.efforts, before, m.header.stamp, rig.ref,
                            rig.ref.efforts(pose(m.header.stamp), zero, zero), 1e-9, what);
    const int level = stream(1.5);  // a diagnostics period (1 s) and some
    EXPECT_GE(level, 0) << what << ": no /diagnostics while streaming";
    EXPECT_LT(level, diagnostic_msgs::DiagnosticStatus::ERROR) << what << ": still ERROR";
  }

  jkr::Rig rig;
  jkr::Inbox<Diag> diag;
  ros::Time last_good;
};

TEST_F(Watchdog, StopsOnStaleOrInvalidInputAndResumes) {
  double timeout = 0;
  ASSERT_TRUE(ros::param::get("/joint_kinetics/watchdog_timeout", timeout));
  ASSERT_EQ(timeout, kTimeout) << "the .test and this test disagree";
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
  ASSERT_TRUE(jkr::send_until(rig.efforts, 1, [&] { rig.states.publish(good(last_good = rig.next_stamp(kStep))); },
                              20.0))
      << "no joint_efforts within 20 s";
  const int level = stream(1.5);
  ASSERT_GE(level, 0) << "no /diagnostics while streaming";
  EXPECT_LT(level, diagnostic_msgs::DiagnosticStatus::ERROR) << "ERROR while valid input streams";

  expect_error(nullptr, "input stopped");
  expect_resumed("after input stopped");

  sensor_msgs::JointState bad = good(last_good);
  bad.position[2] = std::numeric_limits<double>::quiet_NaN();
  expect_error(&bad, "invalid input");
  expect_resumed("after invalid input");

  const std::vector<sensor_msgs::JointState> out = rig.efforts.messages();
  for (size_t i = 0; i < out.size(); i++) EXPECT_TRUE(jkr::finite(out[i])) << "output " << i;
}

}  // namespace
