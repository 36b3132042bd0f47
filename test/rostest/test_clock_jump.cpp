// rostest case (rostest_clock_jump.test): rosbag play --loop --clock, as the
// test does it: use_sim_time true, the test publishes /clock and, per 10 ms
// sample, a wrench on the hand (constant per phase) and a joint state
// (positions only, quadratic in time), all stamped with sim time. Three
// phases: 100.000 .. 101.000 s, then time jumps back to 100.505 .. 101.005,
// then to 100.2025 .. 100.7025 (stamps never repeat across phases). After
// each jump:
//   - the differentiators restarted: the first output of the phase is at
//     rest (velocity exactly 0, nothing carried across the jump);
//   - alignment restarted: the phase's own wrench is used (wrench_max_age
//     1 s would let the previous phase's samples, up to 0.5 s away, be
//     interpolated otherwise, and without a reset the new samples would be
//     rejected as earlier than the ring's newest);
//   - from the fifth output of the phase on (three real samples for the
//     velocity, three real velocities for the acceleration) the efforts are
//     exact: the three-point differentiator is exact for quadratics, so
//     jk_rnea at the analytic state within 1e-9 relative (rounding);
// (phase a follows the samples that provoke the first outputs, 90 s on; the
// differentiator, exact for quadratics at any step, spans that gap.)
//   - nothing non-finite; exactly one "jumped back" warning per jump; and
//     /diagnostics keeps publishing across the jump (count 1, then 2).
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "rostest_util.h"

namespace {

constexpr double kRel = 1e-9;

struct Phase {
  ros::Time start;
  int n;
  double force[3], moment[3];
};

class ClockJump : public ::testing::Test {
 protected:
  ClockJump()
      : clock(rig.nh, "/clock"), wrench_out(rig.nh, "hand_wrench"), rosout(rig.nh, "/rosout"),
        diag(rig.nh, "/diagnostics"), hand(rig.ref.link("hand")) {}

  ros::Time stamp(const Phase &p, int i) const { return p.start + ros::Duration().fromNSec(10000000LL * i); }
  void motion(const ros::Time &t, std::vector<double> &q, std::vector<double> &qd, std::vector<double> &qdd) const {
    const double s = (t - ros::Time(100.0)).toSec();
    const std::vector<double> c = jkr::fixed_random(13, rig.ref.nv(), 1.0);
    for (int j = 0; j < rig.ref.nv(); j++) {
      q[j] = c[j] + (0.4 - 0.1 * j) * s + 0.3 * s * s;
      qd[j] = 0.4 - 0.1 * j + 0.6 * s;
      qdd[j] = 0.6;
    }
  }
  void send(const Phase &p, int i) {
    const ros::Time t = stamp(p, i);
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock.publish(c);
    wrench_out.publish(jkr::wrench("hand", t, p.moment, p.force));
    std::vector<double> q(rig.ref.nv()), qd(q), qdd(q);
    motion(t, q, qd, qdd);
    rig.states.publish(jkr::joint_state(rig.ref.joints(), q, {}, t));
  }
  // Streams a phase at 100 Hz and waits for the output of its last sample;
  // returns the number of outputs before the phase.
  size_t run(const Phase &p) {
    const size_t before = rig.efforts.size();
    ros::WallRate rate(100.0);
    for (int i = 0; i < p.n; i++) {
      send(p, i);
      rate.sleep();
    }
    EXPECT_GE(rig.efforts.wait_stamp(stamp(p, p.n - 1), 10.0), 0) << "no output for the phase's last sample";
    return before;
  }
  // Checks the outputs of phase p, from index `from` (see the header comment).
  void check(const Phase &p, size_t from, bool after_jump, const std::string &what) {
    const std::vector<sensor_msgs::JointState> out = rig.efforts.messages();
    std::vector<double> q(rig.ref.nv()), qd(q), qdd(q);
    int seen = 0;
    for (size_t k = from; k < out.size(); k++) {
      const sensor_msgs::JointState &m = out[k];
      const ros::Time &t = m.header.stamp;
      // the provoking samples' outputs may still arrive in phase a; after a
      // jump the previous phase's last output was awaited before it began
      if (!after_jump && t < p.start) continue;
      EXPECT_TRUE(t >= p.start && t <= stamp(p, p.n - 1)) << what << ": output stamped " << t << " outside the phase";
      EXPECT_EQ(std::lround((t - p.start).toSec() * 100) * 10000000LL, (t - p.start).toNSec())
          << what << ": output stamp " << t << " is not a sample's";
      if (seen++ == 0 && after_jump) {
        for (int j = 0; j < rig.ref.nv(); j++)
          EXPECT_EQ(m.velocity[j], 0.0) << what << ": first output not at rest (history across the jump)";
      }
      if (seen < 5) continue;
      motion(t, q, qd, qdd);
      double R[9], pos[3];
      rig.ref.link_pose(q, hand, R, pos);
      std::vector<double> fext = rig.ref.no_wrench();
      rig.ref.add_wrench(hand, R, pos, p.moment, p.force, fext);
      jkr::expect_efforts(m, rig.ref, rig.ref.efforts(q, qd, qdd, fext), kRel, what);
    }
    EXPECT_GE(seen, p.n / 2) << what << ": too few outputs";
  }
  bool diagnosed_jumps(long n, double timeout) {
    return diag.wait(
        [n](const std::vector<diagnostic_msgs::DiagnosticArray> &v) {
          for (const auto &d : v) {
            const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(d);
            if (s && std::atol(jkr::status_value(*s, "count: clock jump back").c_str()) == n) return true;
          }
          return false;
        },
        timeout);
  }

  jkr::Rig rig;
  jkr::Outbox<rosgraph_msgs::Clock> clock;
  jkr::Outbox<geometry_msgs::WrenchStamped> wrench_out;
  jkr::Inbox<rosgraph_msgs::Log> rosout;
  jkr::Inbox<diagnostic_msgs::DiagnosticArray> diag;
  int hand;
};

TEST_F(ClockJump, FiltersAndAlignmentRestartOncePerJump) {
  bool sim = false;
  ASSERT_TRUE(ros::param::get("/use_sim_time", sim) && sim) << "the .test sets /use_sim_time";
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
  ASSERT_TRUE(wrench_out.wait_subscriber(20.0)) << "the node did not subscribe to hand_wrench";
  const Phase a{ros::Time(100.0), 101, {0, 0, 20.0}, {0.5, 0, 0}};
  const Phase b{ros::Time(100.505), 51, {5.0, -10.0, 0}, {0, 0.8, 0}};
  const Phase c{ros::Time(100.2025), 51, {-8.0, 0, 15.0}, {0, 0, -0.6}};
  // our joint_efforts subscription may connect after the first outputs: they
  // are provoked with samples from 90 s on (10 s of stamps: more than
  // send_until's 20 s allow at 50 ms per try), the motion and wrench of phase
  // a, so that phase a continues forward in time, without a jump
  const Phase pre{ros::Time(90.0), 1000, {0, 0, 20.0}, {0.5, 0, 0}};
  int i = 0;
  ASSERT_TRUE(jkr::send_until(rig.efforts, 1, [&] { send(pre, i++); }, 20.0)) << "no joint_efforts";
  const size_t from_a = run(a);
  check(a, from_a, false, "phase a");
  const size_t from_b = run(b);
  check(b, from_b, true, "after the first jump");
  EXPECT_TRUE(diagnosed_jumps(1, 5.0)) << "/diagnostics silent after the first jump";
  const size_t from_c = run(c);
  check(c, from_c, true, "after the second jump");
  EXPECT_TRUE(diagnosed_jumps(2, 5.0)) << "/diagnostics silent after the second jump";

  auto warnings = [](const std::vector<rosgraph_msgs::Log> &v) {
    long n = 0;
    for (const auto &m : v)
      n += m.name == "/joint_kinetics" && m.level == rosgraph_msgs::Log::WARN &&
           m.msg.find("jumped back") != std::string::npos;
    return n;
  };
  EXPECT_TRUE(rosout.wait([&](const std::vector<rosgraph_msgs::Log> &v) { return warnings(v) >= 2; }, 5.0));
  EXPECT_EQ(warnings(rosout.messages()), 2) << "one warning per jump";
  const std::vector<sensor_msgs::JointState> out = rig.efforts.messages();
  for (size_t k = 0; k < out.size(); k++) EXPECT_TRUE(jkr::finite(out[k])) << "output " << k;
}

}  // namespace
