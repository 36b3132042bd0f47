// The assist controller (src/core/assist.c) against closed forms: the gain
// alone exact, the low-pass's DC gain and ramp lag (the Butterworth delay
// formula), the torque limit, the rate limit as a straight line of slope
// max_rate, the stops (stale exactly at the watchdog, non-finite at once,
// the clock going back) with their messages, the restart from rest, and the
// joint names refused at create. The closed loop with the simulator is
// test_assist_loop; the no-allocation proof is in test_alloc.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "jk/assist.h"
#include "jk/filter.h"
#include "joint_kinetics/urdf_model.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int64_t kMs = 1000000;  // ns
constexpr int64_t kT0 = 5000 * kMs;

jk::ModelPtr leg3() { return jk::model_from_urdf_file(JK_SOURCE_DIR "/urdf/leg3.urdf"); }

struct Assist {
  jk_assist *a = nullptr;
  std::string err;
  Assist(const jk_model &m, jk_assist_config c) {
    char buf[512];
    a = jk_assist_create(&m, &c, buf, sizeof buf);
    if (!a) err = buf;
  }
  ~Assist() { jk_assist_destroy(a); }
};

const char *const kAnkle[] = {"ankle_joint"};
const char *const kKneeAnkle[] = {"knee_joint", "ankle_joint"};

// no low-pass, limits far away: only the gain
jk_assist_config plain(double gain) {
  jk_assist_config c = jk_assist_defaults();
  c.njoint = 2;
  c.joints = kKneeAnkle;
  c.gain = gain;
  c.cutoff_hz = 0.0;
  c.max_effort = 1e6;
  c.max_rate = 1e12;
  return c;
}

TEST(Assist, GainTimesTheDrivenJointsInTheDevicesOrder) {
  jk::ModelPtr m = leg3();
  Assist s(*m, plain(0.3));
  ASSERT_TRUE(s.a) << s.err;
  const int knee = jk::joint_dof(*m, "knee_joint"), ankle = jk::joint_dof(*m, "ankle_joint");
  EXPECT_EQ(jk_assist_dof(s.a, 0), knee);
  EXPECT_EQ(jk_assist_dof(s.a, 1), ankle);
  EXPECT_EQ(jk_assist_state_now(s.a), JK_ASSIST_WAITING);
  double bio[3], cmd[2];
  for (int k = 0; k < 100; k++) {
    for (int j = 0; j < 3; j++) bio[j] = 40.0 * std::sin(0.1 * k + j);
    bio[jk::joint_dof(*m, "hip_joint")] = NAN;  // not driven: never read
    ASSERT_EQ(jk_assist_sample(s.a, kT0 + k * kMs, bio, cmd), JK_ASSIST_ON);
    EXPECT_EQ(cmd[0], 0.3 * bio[knee]);
    EXPECT_EQ(cmd[1], 0.3 * bio[ankle]);
  }
  EXPECT_EQ(jk_assist_delay(s.a), 0.0);
  EXPECT_EQ(jk_assist_clamped(s.a), 0);
  EXPECT_EQ(jk_assist_rate_limited(s.a), 0);
  EXPECT_STREQ(jk_assist_message(s.a), "");
}

// A ramp of slope r through the low-pass comes out as gain r (t - delay),
// delay = 1 / (2 fs tan(pi fc / fs) sin(pi / (2 order))) (include/jk/filter.h),
// once the start transient has died (1e-9 N m after 1 s at 20 Hz: the
// slowest pole decays as exp(-2 pi fc sin(pi/4) t)); a constant comes out
// as gain x it (unit DC gain).
TEST(Assist, LowPassHasUnitGainAndTheButterworthDelay) {
  jk::ModelPtr m = leg3();
  for (int order : {1, 2, 4}) {
    jk_assist_config c = plain(0.5);
    c.cutoff_hz = 20.0;
    c.filter_order = order;
    Assist s(*m, c);
    ASSERT_TRUE(s.a) << s.err;
    const double fs = 1000.0, fc = 20.0;
    const double delay = 1.0 / (2.0 * fs * std::tan(kPi * fc / fs) * std::sin(kPi / (2.0 * order)));
    EXPECT_NEAR(jk_assist_delay(s.a), delay, 1e-15);
    const int ankle = jk::joint_dof(*m, "ankle_joint");
    double bio[3] = {0, 0, 0}, cmd[2];
    const double r = 10.0;  // N m / s
    int k = 0;
    for (; k <= 2000; k++) {
      bio[ankle] = r * k / fs;
      jk_assist_sample(s.a, kT0 + k * kMs, bio, cmd);
    }
    const double t = (k - 1) / fs;
    EXPECT_NEAR(cmd[1], 0.5 * r * (t - delay), 1e-9) << "order " << order;
    for (int i = 0; i < 2000; i++, k++) {
      bio[ankle] = 7.0;
      jk_assist_sample(s.a, kT0 + k * kMs, bio, cmd);
    }
    EXPECT_NEAR(cmd[1], 3.5, 1e-9) << "order " << order;
  }
}

TEST(Assist, TorqueLimitClampsBothSigns) {
  jk::ModelPtr m = leg3();
  jk_assist_config c = plain(1.0);
  c.max_effort = 12.5;
  Assist s(*m, c);
  ASSERT_TRUE(s.a) << s.err;
  double bio[3] = {0, 30.0, -80.0}, cmd[2];  // knee, ankle are dofs 1, 2
  ASSERT_EQ(jk::joint_dof(*m, "knee_joint"), 1);
  jk_assist_sample(s.a, kT0, bio, cmd);
  EXPECT_EQ(cmd[0], 12.5);
  EXPECT_EQ(cmd[1], -12.5);
  EXPECT_EQ(jk_assist_clamped(s.a), 2);
  bio[1] = 12.0;
  jk_assist_sample(s.a, kT0 + kMs, bio, cmd);
  EXPECT_EQ(cmd[0], 12.0);
}

// A step of 10 N m with max_rate 2000 N m/s: 2 N m per 1 ms sample, a
// straight line to the target; the step allowed scales with the time the
// previous command was held (a 3 ms gap: 6 N m).
TEST(Assist, RateLimitIsAStraightLineOfSlopeMaxRate) {
  jk::ModelPtr m = leg3();
  jk_assist_config c = plain(1.0);
  c.max_rate = 2000.0;
  Assist s(*m, c);
  ASSERT_TRUE(s.a) << s.err;
  double bio[3] = {0, 10.0, -10.0}, cmd[2];
  const double want[] = {2, 4, 6, 8, 10, 10};
  for (int k = 0; k < 6; k++) {
    jk_assist_sample(s.a, kT0 + k * kMs, bio, cmd);
    EXPECT_NEAR(cmd[0], want[k], 1e-12) << k;
    EXPECT_NEAR(cmd[1], -want[k], 1e-12) << k;
  }
  EXPECT_EQ(jk_assist_rate_limited(s.a), 8);
  bio[1] = -10.0;
  jk_assist_sample(s.a, kT0 + 8 * kMs, bio, cmd);  // held for 3 ms
  EXPECT_NEAR(cmd[0], 4.0, 1e-12);
}

// The watchdog: a command held until watchdog after the last sample, 0 from
// then on; the next sample starts again from 0 through the rate limit.
TEST(Assist, StaleInputStopsAtTheWatchdogAndRestartsFromZero) {
  jk::ModelPtr m = leg3();
  jk_assist_config c = plain(1.0);
  c.max_rate = 1000.0;  // 1 N m per 1 ms sample
  c.watchdog = 0.02;
  Assist s(*m, c);
  ASSERT_TRUE(s.a) << s.err;
  double bio[3] = {0, 0.5, -0.25}, cmd[2];
  jk_assist_sample(s.a, kT0, bio, cmd);
  EXPECT_EQ(jk_assist_tick(s.a, kT0 + 20 * kMs - 1, cmd), JK_ASSIST_ON);
  EXPECT_EQ(cmd[0], 0.5);
  EXPECT_EQ(jk_assist_tick(s.a, kT0 + 20 * kMs, cmd), JK_ASSIST_STALE);
  EXPECT_EQ(cmd[0], 0.0);
  EXPECT_EQ(cmd[1], 0.0);
  EXPECT_EQ(jk_assist_stops(s.a, JK_ASSIST_STALE), 1);
  EXPECT_NE(std::string(jk_assist_message(s.a))
                .find("no biological moment for 0.020000 s (watchdog 0.02 s)"),
            std::string::npos)
      << jk_assist_message(s.a);
  EXPECT_EQ(jk_assist_tick(s.a, kT0 + 50 * kMs, cmd), JK_ASSIST_STALE);
  EXPECT_EQ(cmd[0], 0.0);
  // back: from 0, one nominal period's rate step
  bio[1] = 30.0;
  EXPECT_EQ(jk_assist_sample(s.a, kT0 + 60 * kMs, bio, cmd), JK_ASSIST_ON);
  EXPECT_NEAR(cmd[0], 1.0, 1e-12);
  // a sample after a gap with no tick in between also restarts from rest
  jk_assist_sample(s.a, kT0 + 61 * kMs, bio, cmd);
  EXPECT_NEAR(cmd[0], 2.0, 1e-12);
  EXPECT_EQ(jk_assist_sample(s.a, kT0 + 200 * kMs, bio, cmd), JK_ASSIST_ON);
  EXPECT_NEAR(cmd[0], 1.0, 1e-12);
  EXPECT_EQ(jk_assist_stops(s.a, JK_ASSIST_STALE), 2);
}

TEST(Assist, NonFiniteInputStopsAtOnceAndNamesTheJoint) {
  jk::ModelPtr m = leg3();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {std::nan(""), inf, -inf, 1e308}) {
    jk_assist_config c = plain(10.0);  // 10 x 1e308 overflows
    c.cutoff_hz = 20.0;
    Assist s(*m, c);
    ASSERT_TRUE(s.a) << s.err;
    double bio[3] = {0, 5.0, 5.0}, cmd[2];
    for (int k = 0; k < 200; k++) jk_assist_sample(s.a, kT0 + k * kMs, bio, cmd);
    ASSERT_GT(cmd[1], 40.0);
    bio[2] = bad;  // the ankle
    EXPECT_EQ(jk_assist_sample(s.a, kT0 + 200 * kMs, bio, cmd), JK_ASSIST_NON_FINITE);
    EXPECT_EQ(cmd[0], 0.0);
    EXPECT_EQ(cmd[1], 0.0);
    const std::string msg = jk_assist_message(s.a);
    EXPECT_NE(msg.find("biological moment at 'ankle_joint'"), std::string::npos) << msg;
    EXPECT_EQ(jk_assist_tick(s.a, kT0 + 201 * kMs, cmd), JK_ASSIST_NON_FINITE);
    EXPECT_EQ(cmd[1], 0.0);
    // the filters start again at rest: nothing of the bad sample in them
    bio[2] = 5.0;
    EXPECT_EQ(jk_assist_sample(s.a, kT0 + 202 * kMs, bio, cmd), JK_ASSIST_ON);
    EXPECT_TRUE(std::isfinite(cmd[1]));
    EXPECT_GE(cmd[1], 0.0);
    EXPECT_LT(cmd[1], 1.0);
    EXPECT_EQ(jk_assist_stops(s.a, JK_ASSIST_NON_FINITE), 1);
  }
}

TEST(Assist, ClockGoingBackStops) {
  jk::ModelPtr m = leg3();
  Assist s(*m, plain(1.0));
  ASSERT_TRUE(s.a) << s.err;
  double bio[3] = {0, 3.0, 3.0}, cmd[2];
  jk_assist_sample(s.a, kT0, bio, cmd);
  EXPECT_EQ(jk_assist_sample(s.a, kT0 - 500 * kMs, bio, cmd), JK_ASSIST_CLOCK_JUMP);
  EXPECT_EQ(cmd[0], 0.0);
  EXPECT_NE(std::string(jk_assist_message(s.a)).find("clock went back by 0.500000 s"),
            std::string::npos);
  EXPECT_EQ(jk_assist_sample(s.a, kT0 - 499 * kMs, bio, cmd), JK_ASSIST_ON);
  EXPECT_EQ(cmd[0], 3.0);
}

void expect_refused(const jk_model &m, const jk_assist_config &c, const std::string &want) {
  Assist s(m, c);
  EXPECT_EQ(s.a, nullptr);
  EXPECT_NE(s.err.find(want), std::string::npos) << "got: " << s.err;
  EXPECT_EQ(s.err.find('\n'), std::string::npos);
}

TEST(Assist, RefusesDeviceJointsTheModelDoesNotHave) {
  jk::ModelPtr m = leg3();
  const char *const wrong[] = {"knee_joint", "ankle"};
  jk_assist_config c = plain(0.3);
  c.joints = wrong;
  expect_refused(
      *m, c,
      "joints[1]: device joint 'ankle' is not a revolute or prismatic joint of the model "
      "(its joints: hip_joint, knee_joint, ankle_joint)");
  const char *const fixed[] = {"foot_sole_joint"};
  c.njoint = 1;
  c.joints = fixed;
  expect_refused(*m, c, "device joint 'foot_sole_joint' is not a revolute or prismatic joint");
  const char *const twice[] = {"ankle_joint", "ankle_joint"};
  c.njoint = 2;
  c.joints = twice;
  expect_refused(*m, c, "joints[1]: device joint 'ankle_joint' named twice");
  const char *const empty[] = {""};
  c.njoint = 1;
  c.joints = empty;
  expect_refused(*m, c, "joints[0]: empty joint name");
  c.njoint = 0;
  expect_refused(*m, c, "joints: the device must drive at least one joint");

  jk::ModelPtr g = jk::model_from_urdf_file(JK_SOURCE_DIR "/test/urdf/gripper_mimic.urdf");
  const char *const follower[] = {"right_finger_joint"};
  c.njoint = 1;
  c.joints = follower;
  expect_refused(*g, c, "device joint 'right_finger_joint' follows 'left_finger_joint' by <mimic>");
}

TEST(Assist, RefusesBadParametersNamingThem) {
  jk::ModelPtr m = leg3();
  struct Case {
    void (*set)(jk_assist_config &);
    const char *want;
  } cases[] = {
      {[](jk_assist_config &c) { c.gain = NAN; }, "gain: nan is not finite"},
      {[](jk_assist_config &c) { c.sample_rate_hz = 0; },
       "sample_rate_hz: 0, must be finite and > 0"},
      {[](jk_assist_config &c) { c.cutoff_hz = -1; }, "cutoff_hz: -1, must be >= 0"},
      {[](jk_assist_config &c) { c.cutoff_hz = 600; }, "cutoff_hz / filter_order: no order 2"},
      {[](jk_assist_config &c) { c.cutoff_hz = 20, c.filter_order = 0; },
       "cutoff_hz / filter_order: no order 0"},
      {[](jk_assist_config &c) { c.max_effort = 0; }, "max_effort: 0, must be finite and > 0"},
      {[](jk_assist_config &c) { c.max_rate = INFINITY; }, "max_rate: inf, must be finite and > 0"},
      {[](jk_assist_config &c) { c.watchdog = -0.1; }, "watchdog: -0.1 s, must be finite and > 0"},
  };
  for (const Case &k : cases) {
    jk_assist_config c = plain(0.3);
    k.set(c);
    expect_refused(*m, c, k.want);
  }
}

}  // namespace
