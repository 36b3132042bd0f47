// KineticsPipeline without a ROS master (fixed base; the moving base:
// test_kinetics_pipeline_base.cpp): efforts against the C core's RNEA
// fed independently built external forces, every bad input, stale-wrench
// policies, wrench interpolation, clock jumps, the rate estimate, jitter and
// timing breaks, unusable velocities, the filter delay, and (built
// with JK_COUNT_ALLOC) no heap allocation per joint state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "kinetics_pipeline.h"

#ifdef JK_COUNT_ALLOC
#include "alloc_counter.h"

// the counter for the other source file of this program (one allocator per program)
void jk_test_count_start() {
  g_allocs = 0;
  g_counting = true;
}
long jk_test_count_stop() {
  g_counting = false;
  return g_allocs.load();
}
#endif

namespace {

using jk::Reason;

const std::vector<std::string> kJoints = {"shoulder_abduction", "shoulder_flexion", "shoulder_rotation",
                                          "elbow_flexion",      "forearm_pronation", "wrist_flexion",
                                          "wrist_deviation"};
const std::vector<double> kPose = {0.3, -0.5, 0.7, 1.1, -0.4, 0.2, -0.6};

jk::ModelPtr arm() { return jk::model_from_urdf_file(std::string(JK_SOURCE_DIR) + "/urdf/arm7.urdf"); }

struct CountingSink : jk::OutputSink {
  long n = 0;
  void on_output() override { n++; }
};

sensor_msgs::JointState joint_state(double t, const std::vector<double> &q) {
  sensor_msgs::JointState js;
  js.header.stamp = ros::Time(t);
  js.name = kJoints;
  js.position = q;
  return js;
}

geometry_msgs::WrenchStamped wrench(double t, const std::string &frame, const double w[6]) {
  geometry_msgs::WrenchStamped m;
  m.header.stamp = ros::Time(t);
  m.header.frame_id = frame;
  m.wrench.torque.x = w[0];
  m.wrench.torque.y = w[1];
  m.wrench.torque.z = w[2];
  m.wrench.force.x = w[3];
  m.wrench.force.y = w[4];
  m.wrench.force.z = w[5];
  return m;
}

// The oracle: the C core alone. An input in the frame of the link it acts on
// goes through jk_wrench_link; a tf-frame input (pose R, p in the root) as a
// world force R f at the point p plus the free moment R n (jk_wrench_world).
struct Oracle {
  jk::ModelPtr m = arm();
  jk_data *d = jk_data_create(m.get());
  std::vector<double> fext = std::vector<double>(6 * m->nbody, 0.0), tau = std::vector<double>(m->nv);
  ~Oracle() { jk_data_destroy(d); }
  void add_link_wrench(const char *link, const double w[6]) {
    const int l = jk_model_link(m.get(), link);
    double f[6];
    ASSERT_EQ(jk_wrench_link(m.get(), l, w, f), JK_OK);
    for (int c = 0; c < 6; c++) fext[6 * m->link_body[l] + c] += f[c];
  }
  void add_frame_wrench(const char *link, const double R[9], const double p[3], const double w[6],
                        const std::vector<double> &q) {
    ASSERT_EQ(jk_kinematics(m.get(), d, q.data()), JK_OK);
    double n[3], f[3], out[6];
    for (int i = 0; i < 3; i++) {
      n[i] = R[3 * i] * w[0] + R[3 * i + 1] * w[1] + R[3 * i + 2] * w[2];
      f[i] = R[3 * i] * w[3] + R[3 * i + 1] * w[4] + R[3 * i + 2] * w[5];
    }
    const int b = m->link_body[jk_model_link(m.get(), link)];
    ASSERT_EQ(jk_wrench_world(m.get(), d, b, f, p, n, out), JK_OK);
    for (int c = 0; c < 6; c++) fext[6 * b + c] += out[c];
  }
  const std::vector<double> &static_efforts(const std::vector<double> &q) {
    std::vector<double> zero(m->nv, 0.0);
    EXPECT_EQ(jk_rnea(m.get(), d, q.data(), zero.data(), zero.data(), fext.data(), tau.data()), JK_OK);
    return tau;
  }
};

// Relative to the largest effort: the pipeline and the oracle associate the
// same sums differently (moments about the world origin vs the point), a few
// ulp of efforts of order 10 N m.
void expect_efforts(const std::vector<double> &got, const std::vector<double> &want) {
  double scale = 1.0;
  for (double w : want) scale = std::max(scale, std::abs(w));
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < want.size(); k++) EXPECT_NEAR(got[k], want[k], 1e-9 * scale) << kJoints[k];
}

const double kRot30z[9] = {std::cos(0.5236), -std::sin(0.5236), 0, std::sin(0.5236), std::cos(0.5236), 0, 0, 0, 1};
const double kPlatePos[3] = {0.1, -0.2, -0.9};
const double kHandWrench[6] = {0.3, -0.2, 0.1, 5.0, -3.0, 12.0};
const double kPlateWrench[6] = {1.0, 2.0, -0.5, -4.0, 7.0, 30.0};

jk::PipelineConfig two_inputs() {
  jk::PipelineConfig c;
  c.sample_rate_hz = 100.0;
  c.wrenches = {{"hand_wrench", "hand"}, {"plate_wrench", "upper_arm"}};
  return c;
}

TEST(Pipeline, StaticPoseWithLinkAndTfWrenchesEqualsRnea) {
  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  cfg.publish_induced = true;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  for (int i = 0; i < 5; i++) {
    const double t = 10.0 + 0.01 * i;
    EXPECT_EQ(p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
    EXPECT_EQ(p.on_wrench(1, wrench(t, "plate", kPlateWrench), ros::Time(t), kRot30z, kPlatePos), Reason::kNone);
    EXPECT_EQ(p.on_joint_state(joint_state(t, kPose), ros::Time(t)), Reason::kNone) << p.message();
  }
  ASSERT_EQ(sink.n, 5);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  o.add_frame_wrench("upper_arm", kRot30z, kPlatePos, kPlateWrench, kPose);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
  EXPECT_EQ(p.efforts().header.stamp, ros::Time(10.04));  // no low-pass: no delay
  EXPECT_EQ(p.efforts().name, kJoints);
  // the split adds up; at rest only gravity and the wrenches load the joints
  const auto &k = p.kinetics();
  std::vector<double> g(7);
  ASSERT_EQ(jk_gravity(o.m.get(), o.d, kPose.data(), g.data()), JK_OK);
  for (int j = 0; j < 7; j++) {
    EXPECT_EQ(k.velocity[j], 0.0);
    EXPECT_EQ(k.acceleration[j], 0.0);
    EXPECT_EQ(k.effort_inertial[j], 0.0);
    EXPECT_EQ(k.effort_velocity[j], 0.0);
    EXPECT_NEAR(k.effort_gravity[j], g[j], 1e-12);
    EXPECT_NEAR(k.effort_inertial[j] + k.effort_velocity[j] + k.effort_gravity[j] + k.effort_external[j],
                k.effort[j], 1e-12 * 30);
    EXPECT_EQ(p.powers().power[j], 0.0);
  }
  // reaction wrenches: the oracle's RNEA transmitted forces, child frames
  o.static_efforts(kPose);
  for (int j = 0; j < 7; j++) {
    const int b = o.m->dof_body[j];
    const auto &r = p.reactions()[j];
    EXPECT_EQ(r.header.frame_id, o.m->link_name[o.m->body_link[b]]);
    const double got[6] = {r.wrench.torque.x, r.wrench.torque.y, r.wrench.torque.z,
                           r.wrench.force.x,  r.wrench.force.y,  r.wrench.force.z};
    for (int c = 0; c < 6; c++) EXPECT_NEAR(got[c], o.d->f[6 * b + c], 1e-9 * 50) << kJoints[j] << " " << c;
  }
  // induced accelerations: 7 effort sources + gravity + velocity + 2 wrenches
  ASSERT_EQ(p.induced().source.size(), 11u);
  EXPECT_EQ(p.induced().source[9], "wrench:hand_wrench");
  EXPECT_EQ(p.induced().acceleration.size(), 77u);
}

// One joint state or wrench per bad case; nothing may come out.
TEST(Pipeline, EveryBadInputIsRejectedWithItsReason) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), two_inputs(), &sink);
  const ros::Time now(20.0);
  ASSERT_EQ(p.on_wrench(0, wrench(20.0, "hand", kHandWrench), now, nullptr, nullptr), Reason::kNone);
  ASSERT_EQ(p.on_wrench(1, wrench(20.0, "plate", kPlateWrench), now, kRot30z, kPlatePos), Reason::kNone);
  ASSERT_EQ(p.on_joint_state(joint_state(20.0, kPose), now), Reason::kNone) << p.message();
  ASSERT_EQ(sink.n, 1);
  struct Case {
    const char *what;
    sensor_msgs::JointState js;
    Reason want;
    const char *says;
  };
  std::vector<Case> cases;
  auto add = [&](const char *what, Reason r, const char *says, auto edit) {
    sensor_msgs::JointState js = joint_state(20.01, kPose);
    edit(js);
    cases.push_back({what, js, r, says});
  };
  add("length", Reason::kLengthMismatch, "7 names but 6 positions", [](auto &js) { js.position.pop_back(); });
  add("empty", Reason::kEmptyPosition, "position is empty", [](auto &js) { js.position.clear(); });
  add("missing", Reason::kMissingJoint, "'wrist_deviation' is missing", [](auto &js) {
    js.name.pop_back();
    js.position.pop_back();
  });
  add("duplicate", Reason::kDuplicateName, "'shoulder_flexion' appears twice",
      [](auto &js) { js.name[0] = "shoulder_flexion"; });
  add("nan", Reason::kNonFinite, "'elbow_flexion' is nan", [](auto &js) { js.position[3] = NAN; });
  add("inf", Reason::kNonFinite, "'wrist_deviation' is inf", [](auto &js) { js.position[6] = INFINITY; });
  add("zero stamp", Reason::kZeroStamp, "stamp is 0", [](auto &js) { js.header.stamp = ros::Time(); });
  add("same stamp", Reason::kDuplicateStamp, "repeats", [](auto &js) { js.header.stamp = ros::Time(20.0); });
  add("earlier", Reason::kOutOfOrder, "before the previous", [](auto &js) { js.header.stamp = ros::Time(19.99); });
  for (const Case &c : cases) {
    EXPECT_EQ(p.on_joint_state(c.js, now), c.want) << c.what;
    EXPECT_NE(std::strstr(p.message(), c.says), nullptr) << c.what << ": " << p.message();
  }
  EXPECT_EQ(p.count(Reason::kNonFinite), 2);
  EXPECT_EQ(p.on_joint_state(joint_state(20.01, kPose), ros::Time()), Reason::kNoClock);

  struct WCase {
    const char *what;
    geometry_msgs::WrenchStamped w;
    bool tf;
    Reason want;
  };
  double bad[6] = {0, 0, 0, 0, NAN, 0};
  std::vector<WCase> wcases = {
      {"empty frame", wrench(20.0, "", kHandWrench), false, Reason::kEmptyFrame},
      {"unknown frame", wrench(20.0, "no_such_frame", kHandWrench), false, Reason::kUnknownFrame},
      {"nan", wrench(20.0, "hand", bad), false, Reason::kNonFinite},
      {"zero stamp", wrench(0.0, "hand", kHandWrench), false, Reason::kZeroStamp},
  };
  for (const WCase &c : wcases) EXPECT_EQ(p.on_wrench(0, c.w, now, nullptr, nullptr), c.want) << c.what;
  EXPECT_NE(std::strstr(p.message(), "header.stamp is 0"), nullptr);
  EXPECT_EQ(p.on_wrench(0, wrench(20.0, "hand", kHandWrench), now, nullptr, nullptr), Reason::kDuplicateStamp);
  EXPECT_EQ(p.on_wrench(0, wrench(19.9, "hand", kHandWrench), now, nullptr, nullptr), Reason::kOutOfOrder);
  EXPECT_EQ(sink.n, 1) << "a rejected input produced an output";

  // still working afterwards; extra names are ignored with a note
  sensor_msgs::JointState js = joint_state(20.01, kPose);
  js.name.push_back("gripper");
  js.position.push_back(0.0);
  EXPECT_EQ(p.on_joint_state(js, now), Reason::kExtraNames);
  EXPECT_NE(std::strstr(p.message(), "gripper"), nullptr) << p.message();
  EXPECT_EQ(sink.n, 2);
  js.header.stamp = ros::Time(20.02);
  EXPECT_EQ(p.on_joint_state(js, now), Reason::kNone) << p.message();
  EXPECT_EQ(sink.n, 3);
  EXPECT_EQ(p.count(Reason::kExtraNames), 1);
  for (double v : p.efforts().effort) EXPECT_TRUE(std::isfinite(v));
}

TEST(Pipeline, StaleWrenchIsZeroOrSkippedNeverReused) {
  for (bool skip : {false, true}) {
    CountingSink sink;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 50.0;
    cfg.stale_skip = skip;
    cfg.wrenches = {{"hand_wrench", "hand"}};
    jk::KineticsPipeline p(arm(), cfg, &sink);
    ASSERT_EQ(p.on_wrench(0, wrench(30.0, "hand", kHandWrench), ros::Time(30.0), nullptr, nullptr), Reason::kNone);
    ASSERT_EQ(p.on_joint_state(joint_state(30.04, kPose), ros::Time(30.04)), Reason::kNone);  // 40 ms: fresh
    Oracle with;
    with.add_link_wrench("hand", kHandWrench);
    expect_efforts(p.efforts().effort, with.static_efforts(kPose));
    // 60 ms > wrench_max_age 50 ms: stale
    EXPECT_EQ(p.on_joint_state(joint_state(30.06, kPose), ros::Time(30.06)), Reason::kStaleWrench);
    EXPECT_EQ(p.stale(0), 1);
    EXPECT_NE(std::strstr(p.message(), "'hand_wrench'"), nullptr) << p.message();
    if (skip) {
      EXPECT_EQ(sink.n, 1);
    } else {
      EXPECT_EQ(sink.n, 2);
      Oracle without;
      expect_efforts(p.efforts().effort, without.static_efforts(kPose));
    }
  }
}

TEST(Pipeline, KilohertzWrenchInterpolatedAtHundredHertzStamps) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  cfg.wrench_wait = 0.02;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  // a force linear in time sampled at 1 kHz, 0.3 ms off the joint-state grid:
  // linear interpolation is exact for it
  auto w_at = [](double t, double w[6]) {
    for (int c = 0; c < 6; c++) w[c] = kHandWrench[c] * (1.0 + 3.0 * (t - 40.0));
  };
  long outs = 0;
  for (int i = 0; i < 200; i++) {
    const double tw = 40.0003 + 0.001 * i;
    double w[6];
    w_at(tw, w);
    if (i % 10 == 0 && i > 0) {  // the joint state at 40.0x arrives before the wrench after it
      const double tj = 40.0 + 0.001 * i;
      EXPECT_EQ(p.on_joint_state(joint_state(tj, kPose), ros::Time(tj)), Reason::kNone) << p.message();
      EXPECT_EQ(sink.n, outs) << "held until a wrench sample follows the stamp";
    }
    EXPECT_EQ(p.on_wrench(0, wrench(tw, "hand", w), ros::Time(tw), nullptr, nullptr), Reason::kNone);
    if (sink.n > outs) {
      outs = sink.n;
      const double t = p.efforts().header.stamp.toSec();
      double want[6];
      w_at(t, want);
      Oracle o;
      o.add_link_wrench("hand", want);
      expect_efforts(p.efforts().effort, o.static_efforts(kPose));
    }
  }
  EXPECT_EQ(outs, 19);
}

TEST(Pipeline, HeldJointStateIsReleasedAfterWrenchWait) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  cfg.wrench_wait = 0.005;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  ASSERT_EQ(p.on_wrench(0, wrench(50.0, "hand", kHandWrench), ros::Time(50.0), nullptr, nullptr), Reason::kNone);
  ASSERT_EQ(p.on_joint_state(joint_state(50.01, kPose), ros::Time(50.01)), Reason::kNone);
  EXPECT_EQ(sink.n, 0);
  p.poll(ros::Time(50.013));
  EXPECT_EQ(sink.n, 0);
  p.poll(ros::Time(50.016));  // waited 6 ms: released with the 10 ms old sample
  EXPECT_EQ(sink.n, 1);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
}

TEST(Pipeline, ClockJumpBackRestartsAtRest) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  auto moving = [](double t) {
    std::vector<double> q = kPose;
    q[3] += 0.5 * (t - 60.0);
    return q;
  };
  for (int i = 0; i < 5; i++) {
    const double t = 60.0 + 0.01 * i;
    ASSERT_EQ(p.on_joint_state(joint_state(t, moving(t)), ros::Time(t)), Reason::kNone) << p.message();
  }
  EXPECT_NEAR(p.efforts().velocity[3], 0.5, 1e-9);  // exact for a ramp once past the start
  // rosbag play --loop: time and stamps go back to the start
  EXPECT_EQ(p.on_joint_state(joint_state(60.0, moving(60.0)), ros::Time(60.0)), Reason::kClockJump);
  EXPECT_NE(std::strstr(p.message(), "jumped back by 0.04"), nullptr) << p.message();
  EXPECT_EQ(sink.n, 6);
  EXPECT_EQ(p.efforts().velocity[3], 0.0);  // restarted: at rest, no history across the jump
  EXPECT_EQ(p.on_joint_state(joint_state(60.01, moving(60.01)), ros::Time(60.01)), Reason::kNone);
  EXPECT_EQ(p.count(Reason::kClockJump), 1);
}

// A jittery 1 kHz stream (rostopic pub, a network): stamps up to 0.45 ms off
// their slots, bursts 50 us apart and gaps of 5 intervals. Nothing restarts,
// and the differentiator, which takes the actual steps, gives the exact
// derivatives of motion quadratic in time. Rounding: positions up to 5 rad
// (1e-15) over steps down to 50 us, each difference weighted up to 3 / step,
// give ~6e-11 rad/s on qd and 6e-11 * 3 / 5e-5 ~ 4e-6 rad/s^2 on qdd:
// tolerances 1e-9 and 1e-5.
TEST(Pipeline, JitterNeverRestartsAndDerivativesAreExact) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), jk::PipelineConfig(), &sink);  // rate estimated
  std::mt19937 rng(7);
  std::uniform_int_distribution<long> jitter(-450000, 450000);  // ns
  const ros::Time t0(100.0);
  auto motion = [&](const ros::Time &t, double *q, double *qd, double *qdd) {
    const double s = (t - t0).toSec();
    for (int k = 0; k < 7; k++) {
      q[k] = kPose[k] + (0.3 + 0.1 * k) * s - 0.8 * s * s;
      qd[k] = 0.3 + 0.1 * k - 1.6 * s;
      qdd[k] = -1.6;
    }
  };
  std::vector<double> q(7), qd(7), qdd(7);
  ros::Time prev;
  long slot = 0, compared = 0;
  for (int i = 0; i < 3000; i++) {
    slot += i % 137 == 136 ? 5 : 1;  // a gap of 5 intervals now and then
    ros::Time t = t0 + ros::Duration().fromNSec(slot * 1000000 + jitter(rng));
    if (i % 50 == 49) t = prev + ros::Duration().fromNSec(50000);  // a burst
    if (t <= prev) t = prev + ros::Duration().fromNSec(50000);
    prev = t;
    motion(t, q.data(), qd.data(), qdd.data());
    ASSERT_EQ(p.on_joint_state(joint_state(t.toSec(), q), t), Reason::kNone) << i << ": " << p.message();
    ASSERT_EQ(p.efforts().header.stamp, t);
    if (i < 4) continue;  // the first three samples start from rest
    for (int k = 0; k < 7; k++) {
      ASSERT_NEAR(p.efforts().velocity[k], qd[k], 1e-9) << i << " " << kJoints[k];
      ASSERT_NEAR(p.kinetics().acceleration[k], qdd[k], 1e-5) << i << " " << kJoints[k];
    }
    compared++;
  }
  EXPECT_EQ(p.count(Reason::kTimingBreak), 0);
  EXPECT_EQ(sink.n, 3000);
  EXPECT_EQ(compared, 2996);
  // the median of 16 differences of slots off by up to 0.45 ms each
  EXPECT_NEAR(p.sample_interval(), 0.001, 0.0003);
}

// The median of the first 16 intervals ignores up to 7 outliers; meanwhile
// (no low-pass) every sample is published with its derivatives, which need
// no rate: a ramp's velocity is exact from the third sample.
TEST(Pipeline, RateIsTheMedianOfTheFirstIntervalsAndOutputsFlowMeanwhile) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), jk::PipelineConfig(), &sink);
  // 16 intervals: 9 of 10 ms, then bursts and pauses
  const long steps_ms[16] = {10, 1, 10, 25, 10, 2, 10, 40, 10, 1, 10, 10, 30, 3, 10, 60};
  long ms = 0;
  for (int i = 0; i <= 16; i++) {
    if (i > 0) ms += steps_ms[i - 1];
    const ros::Time t = ros::Time(110.0) + ros::Duration().fromNSec(ms * 1000000);
    std::vector<double> q = kPose;
    for (double &x : q) x += 0.2 * ms * 1e-3;
    ASSERT_EQ(p.on_joint_state(joint_state(t.toSec(), q), t), Reason::kNone) << i << ": " << p.message();
    ASSERT_EQ(sink.n, i + 1);
    if (i < 16) {
      EXPECT_EQ(p.sample_interval(), 0.0) << "estimated early, at " << i;
    }
    if (i >= 2) {
      EXPECT_NEAR(p.efforts().velocity[0], 0.2, 1e-9) << i;
    }
  }
  EXPECT_NEAR(p.sample_interval(), 0.010, 1e-12);
  EXPECT_EQ(p.count(Reason::kTimingBreak), 0);
}

// Restarts only on a real break: an interval above 10 h. Drops are counted
// for intervals above 2 h (3 h: 2 missing), and the rate is kept.
TEST(Pipeline, OnlyARealBreakRestartsAndDropsAreCounted) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), jk::PipelineConfig(), &sink);
  long ms = 0;
  auto send = [&](long step_ms) {
    ms += step_ms;
    const ros::Time t = ros::Time(120.0) + ros::Duration().fromNSec(ms * 1000000);
    std::vector<double> q = kPose;
    for (double &x : q) x += 0.5 * ms * 1e-3;
    return p.on_joint_state(joint_state(t.toSec(), q), t);
  };
  for (int i = 0; i < 20; i++) ASSERT_EQ(send(i ? 10 : 0), Reason::kNone) << p.message();
  ASSERT_NEAR(p.sample_interval(), 0.01, 1e-12);
  EXPECT_EQ(send(30), Reason::kNone) << "3 intervals: not a break";
  EXPECT_EQ(p.drops(), 2);
  EXPECT_NEAR(p.efforts().velocity[0], 0.5, 1e-9) << "no restart: the ramp's slope";
  EXPECT_EQ(send(100), Reason::kNone) << "10 intervals: not a break yet";
  EXPECT_EQ(send(10), Reason::kNone);
  EXPECT_EQ(send(150), Reason::kTimingBreak);
  EXPECT_NE(std::strstr(p.message(), "0.150000 s since the previous one (14 missing"), nullptr) << p.message();
  EXPECT_EQ(p.drops(), 2 + 9 + 14);
  EXPECT_EQ(p.efforts().velocity[0], 0.0) << "restarted at rest";
  EXPECT_EQ(p.count(Reason::kTimingBreak), 1);
  EXPECT_NEAR(p.sample_interval(), 0.01, 1e-12) << "kept across a break";
  EXPECT_EQ(sink.n, 24);
}

// With the low-pass and an estimated rate nothing is published until the rate
// is known (16 intervals); then the kept samples are replayed, so from the
// 17th sample on the outputs are those of a pipeline told the rate from the
// start (to rounding: the two intervals may differ by an ulp).
TEST(Pipeline, LowPassWarmUpReplaysIntoTheDesignedFilter) {
  CountingSink sa, sb;
  jk::PipelineConfig ca, cb;
  ca.cutoff_hz = cb.cutoff_hz = 6.0;
  cb.sample_rate_hz = 1000.0;
  jk::KineticsPipeline a(arm(), ca, &sa), b(arm(), cb, &sb);
  for (int i = 0; i < 400; i++) {
    const ros::Time t = ros::Time(130.0) + ros::Duration().fromNSec(i * 1000000L);
    std::vector<double> q = kPose;
    for (int k = 0; k < 7; k++) q[k] += 0.3 * std::sin(2 * M_PI * 1.5 * i * 1e-3 + k);
    ASSERT_EQ(a.on_joint_state(joint_state(t.toSec(), q), t), Reason::kNone) << a.message();
    ASSERT_EQ(b.on_joint_state(joint_state(t.toSec(), q), t), Reason::kNone) << b.message();
    if (i < 16) {
      ASSERT_EQ(sa.n, 0) << i;
      continue;
    }
    ASSERT_EQ(sa.n, i - 15);
    ASSERT_NEAR((a.efforts().header.stamp - b.efforts().header.stamp).toSec(), 0.0, 1.5e-9);
    for (int k = 0; k < 7; k++) {
      ASSERT_NEAR(a.efforts().velocity[k], b.efforts().velocity[k], 1e-9) << i;
      ASSERT_NEAR(a.kinetics().acceleration[k], b.kinetics().acceleration[k], 1e-6) << i;
      ASSERT_NEAR(a.efforts().effort[k], b.efforts().effort[k], 1e-9 * 30) << i;
    }
  }
  EXPECT_NEAR(a.sample_interval(), 0.001, 1e-15);
  EXPECT_NEAR(a.delay_seconds(), b.delay_seconds(), 1e-15);
}

// Low-pass under stamp jitter: the fixed-rate filter's output is
// differentiated on its uniform grid. For a ramp q = v t sampled at t_k =
// k h + e_k the filter sees v k h + v e_k, so (the chain being linear) the
// velocity error is v (g * e)_k, g the impulse response of low-pass then
// differentiator: at most v ||g||_1 max|e| (computed here from the core's
// filter and fixed-step differentiator, each tested in test_filter). With the
// actual steps instead it would be ~v (e_k - e_{k-1}) / h, up to 60 % here.
TEST(Pipeline, LowPassUnderJitterKeepsTheVelocity) {
  const double h = 0.001, emax = 0.3e-3, v = 0.4;
  jk_butter bw;
  ASSERT_EQ(jk_butter_lowpass(&bw, 2, 6.0, 1.0 / h), JK_OK);
  jk_butter_state st{};
  jk_causal_diff d;
  ASSERT_EQ(jk_causal_diff_reset(&d, h, 0.0), JK_OK);
  double g1 = 0.0;
  for (int k = 0; k < 5000; k++) g1 += std::abs(jk_causal_diff_step(&d, jk_butter_step(&bw, &st, k == 0)));
  const double bound = v * g1 * emax;
  EXPECT_LT(bound, 0.05 * v) << "the bound must be tight enough to tell the two ways apart";

  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 1000.0;
  cfg.cutoff_hz = 6.0;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  std::mt19937 rng(3);
  std::uniform_int_distribution<long> jitter(-300000, 300000);  // ns
  double worst = 0.0;
  for (int i = 0; i < 3000; i++) {
    const ros::Time t = ros::Time(140.0) + ros::Duration().fromNSec(i * 1000000L + jitter(rng));
    std::vector<double> q = kPose;
    for (double &x : q) x += v * (t - ros::Time(140.0)).toSec();
    ASSERT_EQ(p.on_joint_state(joint_state(t.toSec(), q), t), Reason::kNone) << p.message();
    if (i < 1000) continue;  // 1 s: the start-up transient (time constant 37 ms) is gone
    for (int k = 0; k < 7; k++) worst = std::max(worst, std::abs(p.efforts().velocity[k] - v));
  }
  EXPECT_LE(worst, bound);
  EXPECT_EQ(p.count(Reason::kTimingBreak), 0);
}

// "JointState.velocity when present and finite, otherwise differentiated":
// not a rejection, but each such message is reported (naming the joint or
// the lengths) and counted, and its outputs are exactly those of the same
// positions sent without velocities.
TEST(Pipeline, UnusableVelocityIsDifferentiatedReportedAndCounted) {
  CountingSink sa, sb;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  jk::KineticsPipeline a(arm(), cfg, &sa), b(arm(), cfg, &sb);
  for (int i = 0; i < 20; i++) {
    const double t = 150.0 + 0.01 * i;
    std::vector<double> q = kPose;
    for (int k = 0; k < 7; k++) q[k] += 0.3 * std::sin(3.0 * t + k);
    sensor_msgs::JointState with = joint_state(t, q);
    with.velocity.assign(7, 1.0);
    if (i % 2) {
      with.velocity[3] = NAN;
    } else {
      with.velocity.resize(3);
    }
    ASSERT_EQ(a.on_joint_state(with, ros::Time(t)), Reason::kBadVelocity) << i;
    EXPECT_NE(std::strstr(a.message(), i % 2 ? "velocity of 'elbow_flexion' is nan" : "3 velocities for 7 names"),
              nullptr)
        << a.message();
    ASSERT_EQ(b.on_joint_state(joint_state(t, q), ros::Time(t)), Reason::kNone);
    ASSERT_EQ(sa.n, i + 1) << "the sample is used";
    for (int k = 0; k < 7; k++) {
      ASSERT_EQ(a.efforts().velocity[k], b.efforts().velocity[k]) << i;
      ASSERT_EQ(a.efforts().effort[k], b.efforts().effort[k]) << i;
    }
  }
  EXPECT_EQ(a.count(Reason::kBadVelocity), 20);
  EXPECT_EQ(b.count(Reason::kBadVelocity), 0);
  EXPECT_STREQ(jk::reason_name(Reason::kBadVelocity), "unusable velocity");
}

// The once-per-jump report is not hidden by what happens to the sample.
TEST(Pipeline, ClockJumpIsReportedBeforeTheSamplesOwnOutcome) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  ASSERT_EQ(p.on_joint_state(joint_state(160.0, kPose), ros::Time(160.0)), Reason::kNone);
  sensor_msgs::JointState js = joint_state(159.0, kPose);
  js.velocity.assign(7, NAN);
  EXPECT_EQ(p.on_joint_state(js, ros::Time(159.0)), Reason::kClockJump);
  EXPECT_NE(std::strstr(p.message(), "jumped back by 1.000000 s"), nullptr) << p.message();
  EXPECT_EQ(p.count(Reason::kBadVelocity), 1);
  EXPECT_EQ(sink.n, 2);
}

TEST(Pipeline, LowPassDelayShiftsTheStampAndMatchesARamp) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 1000.0;
  cfg.cutoff_hz = 6.0;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  // include/jk/filter.h: 1 / (2 tan(pi fc / fs) sin(pi / 4)) samples
  const double delay = 0.001 / (2 * std::tan(M_PI * 6.0 / 1000.0) * std::sin(M_PI / 4));
  EXPECT_NEAR(p.delay_seconds(), delay, 1e-15);
  EXPECT_NEAR(delay, 0.0375, 2e-4);
  const double rate = 0.4;  // rad/s on every joint
  for (int i = 0; i <= 3000; i++) {
    const double t = 80.0 + 0.001 * i;
    std::vector<double> q = kPose;
    for (double &x : q) x += rate * (t - 80.0);
    ASSERT_EQ(p.on_joint_state(joint_state(t, q), ros::Time(t)), Reason::kNone);
  }
  const double s = p.efforts().header.stamp.toSec();
  EXPECT_NEAR(s, 83.0 - delay, 1e-6);  // ros::Time keeps nanoseconds
  // 3 s = 110 time constants after the start: the transient is gone, and the
  // filtered ramp is the ramp at the shifted stamp (stamp rounding 1 ns)
  for (int k = 0; k < 7; k++) {
    EXPECT_NEAR(p.efforts().position[k], kPose[k] + rate * (s - 80.0), 1e-8) << kJoints[k];
    EXPECT_NEAR(p.efforts().velocity[k], rate, 1e-8);
    EXPECT_NEAR(p.kinetics().acceleration[k], 0.0, 1e-6);
  }
}

#ifdef JK_COUNT_ALLOC
TEST(PipelineAlloc, HookCountsAllocations) {
  g_allocs = 0;
  g_counting = true;
  void *volatile ptr = malloc(16);
  g_counting = false;
  free(ptr);
  EXPECT_EQ(g_allocs.load(), 1);
}

TEST(PipelineAlloc, NoAllocationPerJointStateAfterWarmUp) {
  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  cfg.sample_rate_hz = 0.0;  // estimated
  cfg.cutoff_hz = 6.0;
  cfg.publish_induced = true;
  cfg.wrench_wait = 0.002;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  // everything built before counting; the loop only changes numbers
  sensor_msgs::JointState js = joint_state(90.0, kPose);
  js.velocity.assign(7, 0.1);
  geometry_msgs::WrenchStamped w0 = wrench(90.0, "hand", kHandWrench), w1 = wrench(90.0, "plate", kPlateWrench);
  auto step = [&](int i) {
    const double t = 90.0 + 0.001 * i;
    js.header.stamp = ros::Time(t);
    for (int k = 0; k < 7; k++) js.position[k] = kPose[k] + 0.1 * (t - 90.0);
    for (int j = 0; j < 3; j++) {  // 3 kHz wrenches bracketing each stamp
      const double tw = t + 0.0003 + 0.00033 * j;
      w0.header.stamp = w1.header.stamp = ros::Time(tw);
      w0.wrench.force.z = 12.0 + std::sin(tw);
      p.on_wrench(0, w0, ros::Time(tw), nullptr, nullptr);
      p.on_wrench(1, w1, ros::Time(tw), kRot30z, kPlatePos);
    }
    return p.on_joint_state(js, ros::Time(t + 0.00099));
  };
  for (int i = 0; i < 20; i++) step(i);  // names resolved, rate estimated
  const long before = sink.n;
  g_allocs = 0;
  g_counting = true;
  int bad = 0;
  for (int i = 20; i < 1020; i++) bad += step(i) != Reason::kNone;
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(bad, 0) << p.message();
  EXPECT_GE(sink.n - before, 999);
}
#endif

}  // namespace
