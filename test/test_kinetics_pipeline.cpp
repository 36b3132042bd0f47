// KineticsPipeline without a ROS master (fixed base; the moving base:
// test_kinetics_pipeline_base.cpp): efforts against the C core's RNEA
// fed independently built external forces, every bad input, stale-wrench
// policies, wrench interpolation, the wrench wait on both clocks (a fake
// steady clock), clock jumps, the rate estimate, jitter and timing breaks,
// unusable velocities, the filter delay, mimic joints, a wrench on a link
// welded to the world, the device efforts and the biological outputs, and
// (built with JK_COUNT_ALLOC) no heap allocation per joint state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "joint_kinetics/wrench_msg.h"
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
  jk::wrench_to_msg(w, m.wrench);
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
    double got[6];
    jk::wrench_from_msg(r.wrench, got);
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

// The default withholds the outputs of a joint state whose wrench input is
// stale: a plate that falls silent is not a foot in swing.
TEST(Pipeline, StaleWrenchWithholdsTheOutputsByDefault) {
  EXPECT_TRUE(jk::PipelineConfig().stale_skip);
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  ASSERT_EQ(p.on_wrench(0, wrench(10.0, "hand", kHandWrench), ros::Time(10.0), nullptr, nullptr), Reason::kNone);
  EXPECT_EQ(p.on_joint_state(joint_state(10.0, kPose), ros::Time(10.0)), Reason::kNone);
  EXPECT_EQ(sink.n, 1);
  // the plate falls silent: 1 s later nothing is within max_age
  EXPECT_EQ(p.on_joint_state(joint_state(11.0, kPose), ros::Time(11.0)), Reason::kStaleWrench);
  EXPECT_EQ(sink.n, 1);
  EXPECT_EQ(p.stale(0), 1);
  EXPECT_NE(std::string(p.message()).find("nothing published"), std::string::npos) << p.message();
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
  EXPECT_EQ(p.wrench_samples(0), 1);
  ASSERT_EQ(p.on_joint_state(joint_state(50.01, kPose), ros::Time(50.01)), Reason::kNone);
  EXPECT_EQ(sink.n, 0);
  EXPECT_EQ(p.held(), 1);
  p.poll(ros::Time(50.013));
  EXPECT_EQ(sink.n, 0);
  p.poll(ros::Time(50.016));  // waited 6 ms: released with the 10 ms old sample
  EXPECT_EQ(sink.n, 1);
  EXPECT_EQ(p.held(), 0);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
}

// The buffers are bounded: joint states waiting for a wrench that never
// comes fill the held queue to kHeldCapacity, then each new one releases the
// oldest early (kHeldOverflow, counted, and that sample is published under
// the stale policy); an input keeps its newest kWrenchCapacity samples.
TEST(Pipeline, HeldQueueAndWrenchRingAreBounded) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 1000.0;
  cfg.wrench_wait = 10.0;  // longer than the test: only overflow releases
  cfg.stale_skip = false;  // a released sample is published, stale or not
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  const int cap = jk::KineticsPipeline::kHeldCapacity, extra = 5;
  ASSERT_EQ(p.on_wrench(0, wrench(1.0, "hand", kHandWrench), ros::Time(1.0), nullptr, nullptr), Reason::kNone);
  for (int i = 0; i < cap + extra; i++) {
    const double t = 1.001 + 0.001 * i;
    const Reason r = p.on_joint_state(joint_state(t, kPose), ros::Time(t));
    EXPECT_EQ(r, i < cap ? Reason::kNone : Reason::kHeldOverflow) << i << ": " << p.message();
    EXPECT_EQ(p.held(), std::min(i + 1, cap));
  }
  EXPECT_EQ(p.count(Reason::kHeldOverflow), extra);
  EXPECT_EQ(sink.n, extra);  // the oldest, released early
  const int ring = jk::KineticsPipeline::kWrenchCapacity;
  for (int i = 0; i < ring + 100; i++) {
    const double t = 2.0 + 1e-4 * i;
    p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr);
    EXPECT_EQ(p.wrench_samples(0), std::min(i + 2, ring));
  }
  EXPECT_EQ(p.held(), 0);  // every held joint state now has its wrench
  EXPECT_EQ(sink.n, cap + extra);
  // flush: every held joint state released at once, waited or not (here
  // 1.8 s after the last one: a timing break, so these positions-only
  // states are withheld while the derivatives refill)
  for (int i = 0; i < 2; i++) p.on_joint_state(joint_state(2.9 + 0.001 * i, kPose), ros::Time(2.9 + 0.001 * i));
  EXPECT_EQ(p.held(), 2);
  EXPECT_EQ(p.flush(), Reason::kRestarting) << p.message();
  EXPECT_EQ(p.held(), 0);
  EXPECT_EQ(p.count(Reason::kTimingBreak), 1);
  EXPECT_EQ(p.count(Reason::kRestarting), 1);
  EXPECT_EQ(sink.n, cap + extra);
  // held joint states a restart drops never get an output: counted as
  // dropped (besides the stamps' gaps so far)
  for (int i = 0; i < 3; i++) p.on_joint_state(joint_state(3.0 + 0.001 * i, kPose), ros::Time(3.0 + 0.001 * i));
  EXPECT_EQ(p.held(), 3);
  const long dropped = p.drops();
  p.reset();
  EXPECT_EQ(p.drops(), dropped + 3);
  EXPECT_EQ(sink.n, cap + extra);
}

// A 10 kHz plate whose ring has wrapped (1.5 rings sent), and joint states
// that come late (a player ahead of the node): every stamp from before the
// oldest kept sample to the newest finds its bracketing pair (the force is
// linear in time, so interpolation is exact), and before the oldest the
// nearest kept sample, the oldest. The evicted samples are never used.
TEST(Pipeline, TenKilohertzPlateAlignedAnywhereInAWrappedRing) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.wrenches = {{"hand_wrench", "hand", 1.0}};  // max_age 1 s: every kept sample is a candidate
  jk::KineticsPipeline p(arm(), cfg, &sink);
  auto w_at = [](double t, double w[6]) {
    for (int c = 0; c < 6; c++) w[c] = kHandWrench[c] * (1.0 + 3.0 * (t - 30.0));
  };
  const int ring = jk::KineticsPipeline::kWrenchCapacity, sent = ring + ring / 2;
  const double dt = 1e-4;
  double w[6];
  for (int i = 0; i < sent; i++) {
    const double t = 30.0 + dt * i;
    w_at(t, w);
    ASSERT_EQ(p.on_wrench(0, wrench(t, "hand", w), ros::Time(t), nullptr, nullptr), Reason::kNone) << p.message();
  }
  ASSERT_EQ(p.wrench_samples(0), ring);
  const double oldest = 30.0 + dt * (sent - ring), newest = 30.0 + dt * (sent - 1);
  const ros::Time now(newest);
  // before the oldest kept sample (the evicted one before it is not used),
  // then off-grid stamps across the whole ring, the last one the newest sample
  std::vector<double> stamps = {oldest - 0.3 * dt};
  for (double t = oldest + 0.37 * dt; t < newest; t += 0.0173) stamps.push_back(t);
  stamps.push_back(newest);
  for (size_t k = 0; k < stamps.size(); k++) {
    ASSERT_EQ(p.on_joint_state(joint_state(stamps[k], kPose), now), Reason::kNone) << k << ": " << p.message();
    ASSERT_EQ(sink.n, static_cast<long>(k + 1));
    w_at(k == 0 ? oldest : p.efforts().header.stamp.toSec(), w);
    Oracle o;
    o.add_link_wrench("hand", w);
    expect_efforts(p.efforts().effort, o.static_efforts(kPose));
  }
}

// Samples lost from a 1 kHz input (its interval the median of its first 16):
// a joint state whose bracketing pair lies more than 10 intervals apart, or
// whose only candidate lies farther than that, is withheld (kInputGap) even
// under stale_skip false, where a stale input means no contact; within 10
// intervals it is answered as before. lost() counts the missing samples.
TEST(Pipeline, LostWrenchSamplesAreNeverInterpolatedOrHeldOver) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.stale_skip = false;
  cfg.wrenches = {{"hand_wrench", "hand"}};  // max_age 0.05 s: the hole lies within it
  jk::KineticsPipeline p(arm(), cfg, &sink);
  auto push = [&](double t) {
    return p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr);
  };
  // received after every wrench (ROS time may not go back)
  auto state = [&](double t) { return p.on_joint_state(joint_state(t, kPose), ros::Time(10.06)); };
  for (int i = 0; i <= 20; i++) ASSERT_EQ(push(10.0 + 0.001 * i), Reason::kNone) << p.message();
  ASSERT_EQ(push(10.029), Reason::kNone) << "8 samples lost: 10.021 .. 10.028";
  ASSERT_EQ(push(10.045), Reason::kNone) << "15 samples lost: 10.030 .. 10.044";
  EXPECT_EQ(p.lost(0), 8 + 15);
  ASSERT_EQ(push(10.046), Reason::kNone);
  EXPECT_EQ(state(10.0105), Reason::kNone) << p.message();
  EXPECT_EQ(state(10.025), Reason::kNone) << "bracketed by 10.020 and 10.029: 9 intervals" << p.message();
  EXPECT_EQ(sink.n, 2);
  EXPECT_EQ(state(10.035), Reason::kInputGap) << "bracketed by 10.029 and 10.045: 16 intervals";
  EXPECT_NE(std::strstr(p.message(), "samples lost or late around stamp 10.035"), nullptr) << p.message();
  EXPECT_EQ(state(10.0455), Reason::kNone) << p.message();
  EXPECT_EQ(state(10.055), Reason::kNone) << "9 ms after the newest sample: held" << p.message();
  EXPECT_EQ(state(10.057), Reason::kInputGap) << "11 ms after the newest sample";
  EXPECT_EQ(sink.n, 4);
  EXPECT_EQ(p.count(Reason::kInputGap), 2);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
}

// The same while the input's interval is still unknown (fewer than 16
// intervals since a reset: a stream joined late, a bag played faster than
// the node follows, whose first wrenches the node never stored). Before the
// input's only sample a state is stale: that later sample is not its value.
// Then the median of the intervals so far judges the gaps, a hole among
// them not widening it.
TEST(Pipeline, GapsAreJudgedBeforeTheInputsIntervalIsKnown) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.stale_skip = false;
  cfg.wrenches = {{"hand_wrench", "hand"}};  // max_age 0.05 s
  jk::KineticsPipeline p(arm(), cfg, &sink);
  auto push = [&](double t) {
    return p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(10.1), nullptr, nullptr);
  };
  // every message received at 10.1 s (ROS time may not go back)
  auto state = [&](double t) { return p.on_joint_state(joint_state(t, kPose), ros::Time(10.1)); };
  ASSERT_EQ(push(10.040), Reason::kNone) << p.message();
  EXPECT_EQ(state(10.000), Reason::kStaleWrench) << "40 ms before the input's first and only sample";
  EXPECT_NE(std::strstr(p.message(), "which precedes its first sample"), nullptr) << p.message();
  EXPECT_EQ(state(10.039), Reason::kStaleWrench) << "1 ms before it: still no interval to judge by";
  const long stale_outputs = sink.n;  // stale_skip false: output as no contact
  ASSERT_EQ(push(10.041), Reason::kNone);
  ASSERT_EQ(push(10.042), Reason::kNone);
  EXPECT_EQ(state(10.0405), Reason::kNone) << "bracketed, 1 interval" << p.message();
  EXPECT_EQ(state(10.0415), Reason::kNone) << p.message();
  ASSERT_EQ(push(10.060), Reason::kNone) << "17 samples lost: intervals 1, 1, 18 ms, median 1 ms";
  EXPECT_EQ(state(10.050), Reason::kInputGap) << "bracketed by 10.042 and 10.060: 18 intervals";
  EXPECT_EQ(state(10.070), Reason::kNone) << "10 ms after the newest sample: held" << p.message();
  EXPECT_EQ(state(10.075), Reason::kInputGap) << "15 ms after it";
  EXPECT_EQ(sink.n, stale_outputs + 3);
  EXPECT_EQ(p.count(Reason::kInputGap), 2);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
}

// After a reset (a looping bag's new lap: the clock jumped back) the input's
// interval from before judges its first sample: a state just before it is
// answered with it, one farther than 10 intervals is an input gap.
TEST(Pipeline, AfterAResetTheFormerIntervalJudgesTheFirstSample) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  auto push = [&](double t) {
    return p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(30.0), nullptr, nullptr);
  };
  auto state = [&](double t) { return p.on_joint_state(joint_state(t, kPose), ros::Time(30.0)); };
  for (int i = 0; i <= 20; i++) ASSERT_EQ(push(10.0 + 0.001 * i), Reason::kNone) << p.message();
  p.reset();
  ASSERT_EQ(push(20.001), Reason::kNone);
  EXPECT_EQ(state(19.980), Reason::kInputGap) << "21 ms before the only sample, at 1 ms intervals";
  EXPECT_EQ(state(20.000), Reason::kNone) << "1 ms before it" << p.message();
  EXPECT_EQ(sink.n, 1);
  Oracle o;
  o.add_link_wrench("hand", kHandWrench);
  expect_efforts(p.efforts().effort, o.static_efforts(kPose));
}

// The wait (node: std::chrono::steady_clock) set by hand: deterministic.
struct FakeClock : jk::SteadyClock {
  double t = 0.0;  // s
  double steady_seconds() override { return t; }
};

// Neither clock alone expires the wait (wrench_wait 5 ms): ROS time racing
// 20 ms ahead while the steady clock moves 1 ms (a player catching up after a
// stall), or standing still while the steady clock moves 1 s (a paused
// player). The joint state at 50.01 stays held and then meets the wrench
// after its stamp: interpolated (exact for the force linear in time), not the
// 10 ms older sample taken as it is (3 % less force: far outside 1e-9).
TEST(Pipeline, HeldJointStateWaitsOnBothClocks) {
  struct Case {
    const char *what;
    double ros_ahead, steady_ahead;  // s, from the joint state's arrival to the poll
  };
  for (const Case &c : {Case{"ROS time races", 0.02, 0.001}, Case{"ROS time stands still", 0.0, 1.0}}) {
    CountingSink sink;
    FakeClock clock;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 100.0;
    cfg.wrench_wait = 0.005;
    cfg.wrenches = {{"hand_wrench", "hand"}};
    jk::KineticsPipeline p(arm(), cfg, &sink, nullptr, &clock);
    auto w_at = [](double t, double w[6]) {
      for (int k = 0; k < 6; k++) w[k] = kHandWrench[k] * (1.0 + 3.0 * (t - 50.0));
    };
    double w[6];
    w_at(50.0, w);
    ASSERT_EQ(p.on_wrench(0, wrench(50.0, "hand", w), ros::Time(50.0), nullptr, nullptr), Reason::kNone);
    clock.t = 100.0;
    ASSERT_EQ(p.on_joint_state(joint_state(50.01, kPose), ros::Time(50.01)), Reason::kNone) << c.what;
    clock.t += c.steady_ahead;
    p.poll(ros::Time(50.01 + c.ros_ahead));
    EXPECT_EQ(sink.n, 0) << c.what << ": released before its wait on both clocks";
    w_at(50.0105, w);
    EXPECT_EQ(p.on_wrench(0, wrench(50.0105, "hand", w), ros::Time(50.011 + c.ros_ahead), nullptr, nullptr),
              Reason::kNone)
        << c.what << ": " << p.message();
    ASSERT_EQ(sink.n, 1) << c.what;
    w_at(50.01, w);
    Oracle o;
    o.add_link_wrench("hand", w);
    expect_efforts(p.efforts().effort, o.static_efforts(kPose));
    EXPECT_EQ(p.stale(0), 0) << c.what;
  }
}

// Once the wait has passed on the steady clock (ROS time being past it
// already), the joint state is released without its wrench, and the stale
// policy applies: the only sample, 10 ms older than the stamp, is beyond
// max_age 5 ms. "zero": published without contact; "skip": nothing.
TEST(Pipeline, HeldJointStateExpiresOnSteadyClockThenStalePolicy) {
  for (bool skip : {false, true}) {
    CountingSink sink;
    FakeClock clock;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 100.0;
    cfg.wrench_wait = 0.005;
    cfg.wrench_max_age = 0.005;
    cfg.stale_skip = skip;
    cfg.wrenches = {{"hand_wrench", "hand"}};
    jk::KineticsPipeline p(arm(), cfg, &sink, nullptr, &clock);
    ASSERT_EQ(p.on_wrench(0, wrench(50.0, "hand", kHandWrench), ros::Time(50.0), nullptr, nullptr), Reason::kNone);
    ASSERT_EQ(p.on_joint_state(joint_state(50.01, kPose), ros::Time(50.01)), Reason::kNone);
    clock.t = 0.0049;
    p.poll(ros::Time(50.02));
    EXPECT_EQ(sink.n + p.stale(0), 0) << "released 0.1 ms before its steady wait";
    clock.t = 0.005;
    p.poll(ros::Time(50.02));
    EXPECT_EQ(p.stale(0), 1);
    EXPECT_EQ(p.count(Reason::kStaleWrench), 1);
    EXPECT_NE(std::strstr(p.message(), "'hand_wrench'"), nullptr) << p.message();
    EXPECT_EQ(sink.n, skip ? 0 : 1);
    if (!skip) {
      Oracle without;
      expect_efforts(p.efforts().effort, without.static_efforts(kPose));
    }
  }
}

// kPose with the elbow moving at 0.5 rad/s from t = 60 s
std::vector<double> moving(double t) {
  std::vector<double> q = kPose;
  q[3] += 0.5 * (t - 60.0);
  return q;
}

TEST(Pipeline, ClockJumpBackRestartsAtRest) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  jk::KineticsPipeline p(arm(), cfg, &sink);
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

// rosbag play --loop --clock on a loaded machine: the new lap's /clock can
// overtake the last lap's final samples, which were sent before it. For
// wrench_wait after the jump, samples that continue their streams still
// belong to the old lap: the last state gets its wrench and is output as
// part of its lap (its velocity that of the ramp, not "at rest"). The old
// lap ends at the first sample that does not continue (the new lap's) or
// at the end of that window, its held state released as expired (with the
// newest wrench, one interval old, within max_age); a sample of the old lap
// coming after that is not used (kBeforeJump), so the new lap's first
// wrench is never refused as out of order. After the jump come: the last
// state's wrench; the last state and then its wrench; the wrench and then
// the state; the state alone; or the new lap at once, then the old wrench.
TEST(Pipeline, AfterAClockJumpTheOldLapsLateSamplesAreStillUsed) {
  enum Late { kWrench, kStateThenWrench, kWrenchThenState, kStateAlone, kNewLapFirst };
  for (Late late : {kWrench, kStateThenWrench, kWrenchThenState, kStateAlone, kNewLapFirst}) {
    SCOPED_TRACE(late);
    CountingSink sink;
    FakeClock clock;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 100.0;
    cfg.wrench_wait = 0.02;
    cfg.wrenches = {{"hand_wrench", "hand"}};
    jk::KineticsPipeline p(arm(), cfg, &sink, nullptr, &clock);
    // each state arrives before its wrench, which releases it
    for (int i = 0; i < 5; i++) {
      const double t = 60.0 + 0.01 * i;
      clock.t = t;
      ASSERT_EQ(p.on_joint_state(joint_state(t, moving(t)), ros::Time(t)), Reason::kNone) << p.message();
      ASSERT_EQ(p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
    }
    ASSERT_EQ(sink.n, 5);
    const double t_last = 60.05;
    const bool state_late = late == kStateThenWrench || late == kWrenchThenState || late == kStateAlone;
    clock.t = t_last;
    if (!state_late) {
      ASSERT_EQ(p.on_joint_state(joint_state(t_last, moving(t_last)), ros::Time(t_last)), Reason::kNone);
      ASSERT_EQ(p.held(), 1);
    }
    // the clock is back at the lap's start (59.6: the bag's first message);
    // each call's result: the jump is reported by the first one after it
    const ros::Time back(59.6);
    clock.t = 60.051;
    std::vector<Reason> got;
    auto state = [&] { got.push_back(p.on_joint_state(joint_state(t_last, moving(t_last)), back)); };
    auto old_wrench = [&](ros::Time now) {
      got.push_back(p.on_wrench(0, wrench(t_last, "hand", kHandWrench), now, nullptr, nullptr));
    };
    auto new_lap_wrench = [&] {
      got.push_back(p.on_wrench(0, wrench(60.0, "hand", kHandWrench), ros::Time(60.0), nullptr, nullptr));
    };
    std::vector<Reason> want = {Reason::kClockJump};
    switch (late) {
      case kWrench: old_wrench(back); break;
      case kStateThenWrench: state(), old_wrench(back), want.push_back(Reason::kNone); break;
      case kWrenchThenState: old_wrench(back), state(), want.push_back(Reason::kNone); break;
      case kStateAlone:
        state();
        // polls in the new lap's time: the wait runs on the steady clock alone
        clock.t = 60.051 + 0.019;
        p.poll(ros::Time(59.7));
        EXPECT_EQ(p.held(), 1);
        clock.t = 60.051 + 0.02;
        p.poll(ros::Time(59.7));
        EXPECT_EQ(p.held(), 0);
        break;
      case kNewLapFirst:
        new_lap_wrench(), old_wrench(ros::Time(60.0)), want.push_back(Reason::kBeforeJump);
        EXPECT_NE(std::strstr(p.message(), "was sent before the clock went back"), nullptr) << p.message();
        break;
    }
    EXPECT_EQ(got, want);
    ASSERT_EQ(sink.n, 6) << "the last lap's final state";
    EXPECT_NEAR(p.efforts().velocity[3], 0.5, 1e-9) << "on the old lap's derivatives";
    EXPECT_EQ(p.efforts().header.stamp, ros::Time(t_last));
    EXPECT_EQ(p.drops(), 0);
    EXPECT_EQ(p.count(Reason::kStaleWrench), 0);
    // the new lap: its first wrench and state go through (restarted, at rest)
    clock.t = 60.2;
    if (late != kNewLapFirst) {
      EXPECT_EQ(p.on_wrench(0, wrench(60.0, "hand", kHandWrench), ros::Time(60.0), nullptr, nullptr), Reason::kNone)
          << p.message();
    }
    EXPECT_EQ(p.on_joint_state(joint_state(60.0, moving(60.0)), ros::Time(60.0)), Reason::kNone) << p.message();
    EXPECT_EQ(sink.n, 7);
    EXPECT_EQ(p.efforts().velocity[3], 0.0);
    EXPECT_EQ(p.count(Reason::kClockJump), 1);
    EXPECT_EQ(p.count(Reason::kOutOfOrder), 0);
  }
}

// The new timeline may overtake the old one's last stamps within the window
// (a jump back of 30 ms, wrench_wait 0.5 s): its samples lie at its clock,
// not ahead of it, so they are the new timeline's, output as usual. One
// lagging a clock tick (10 ms, rosbag play's /clock at 100 Hz) is too.
TEST(Pipeline, AfterAClockJumpTheNewTimelineMayOvertakeTheOld) {
  CountingSink sink;
  FakeClock clock;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 100.0;
  cfg.wrench_wait = 0.5;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink, nullptr, &clock);
  auto sample = [&](double t, double now) {
    const Reason rw = p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(now), nullptr, nullptr);
    const Reason rs = p.on_joint_state(joint_state(t, kPose), ros::Time(now));
    return rw != Reason::kNone ? rw : rs;
  };
  for (int i = 0; i <= 5; i++) ASSERT_EQ(sample(60.0 + 0.01 * i, 60.0 + 0.01 * i), Reason::kNone) << p.message();
  ASSERT_EQ(sink.n, 6);
  EXPECT_EQ(sample(60.02, 60.02), Reason::kClockJump);
  for (int i = 3; i <= 8; i++) {
    const double t = 60.0 + 0.01 * i;
    EXPECT_EQ(sample(t, i == 7 ? t - 0.01 : t), Reason::kNone) << t << ": " << p.message();
  }
  EXPECT_EQ(sink.n, 6 + 7);
  EXPECT_EQ(p.count(Reason::kBeforeJump), 0);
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
// for intervals above 1.5 h (2 h: 1 missing, 3 h: 2), and the rate is kept.
// After a break the derivatives restart: positions only, so the break's
// state and the next 3 are not published (their stencils refill), then the
// ramp's slope is exact again.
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
  EXPECT_EQ(send(14), Reason::kNone) << "jitter";
  EXPECT_EQ(send(6), Reason::kNone) << "jitter";
  EXPECT_EQ(p.drops(), 0) << "1.4 intervals: no sample missing";
  EXPECT_EQ(send(20), Reason::kNone) << "2 intervals: 1 missing";
  EXPECT_EQ(p.drops(), 1);
  EXPECT_EQ(send(30), Reason::kNone) << "3 intervals: not a break";
  EXPECT_EQ(p.drops(), 3);
  EXPECT_NEAR(p.efforts().velocity[0], 0.5, 1e-9) << "no restart: the ramp's slope";
  EXPECT_EQ(send(100), Reason::kNone) << "10 intervals: not a break yet";
  EXPECT_EQ(send(10), Reason::kNone);
  EXPECT_EQ(sink.n, 26);
  EXPECT_EQ(send(150), Reason::kTimingBreak);
  EXPECT_NE(std::strstr(p.message(), "0.150000 s since the previous one (14 missing"), nullptr) << p.message();
  EXPECT_NE(std::strstr(p.message(), "this state and the next 3 not published"), nullptr) << p.message();
  EXPECT_EQ(p.drops(), 1 + 2 + 9 + 14);
  EXPECT_EQ(p.count(Reason::kTimingBreak), 1);
  EXPECT_NEAR(p.sample_interval(), 0.01, 1e-12) << "kept across a break";
  for (int i = 0; i < 3; i++) EXPECT_EQ(send(10), Reason::kRestarting) << i;
  EXPECT_NE(std::strstr(p.message(), "derivatives restarting after a timing break: nothing published"), nullptr)
      << p.message();
  EXPECT_EQ(sink.n, 26);
  EXPECT_EQ(send(10), Reason::kNone) << p.message();
  EXPECT_EQ(sink.n, 27);
  EXPECT_NEAR(p.efforts().velocity[0], 0.5, 1e-9) << "the ramp's slope again";
  EXPECT_EQ(p.count(Reason::kRestarting), 3);
  EXPECT_EQ(p.drops(), 1 + 2 + 9 + 14);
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

// Every output of one moving sample against the core, each part computed its
// own way: the split by jk_rnea with qd = 0 and/or qdd = 0 (not the pipeline's
// jk_gravity / jk_coriolis / jk_crba), the induced accelerations through M
// from jk_crba (not their solve), reactions as the oracle's d->f, powers as
// effort x velocity, markers by the sign of the power. The motion is quadratic
// in time, for which the three-point differentiator is exact from the fifth
// sample (three positions per velocity, three velocities per acceleration).
// Tolerances: rounding. Efforts of order 30 N m (1e-9 of the largest, as in
// expect_efforts); velocities differ from the truth by ulps of q over h = 10
// ms times the stencil's 4 (1e-13: 1e-9 allowed), accelerations by that over
// h again (1e-11: 1e-8); M times a column of the induced accelerations sums
// nv products of entries up to ~1e3 (M^-1 of the light hand), 1e-9 of the
// largest term.
TEST(Pipeline, EveryOutputOfAMovingSampleAgreesWithTheCore) {
  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  cfg.publish_induced = true;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  const double a[7] = {0.9, -1.2, 0.7, -0.8, 1.5, -0.6, 1.1}, b[7] = {-2.0, 1.5, 3.0, -1.0, 0.5, 2.5, -3.0};
  auto motion = [&](double s, std::vector<double> &q, std::vector<double> &qd, std::vector<double> &qdd) {
    for (int k = 0; k < 7; k++) {
      q[k] = kPose[k] + a[k] * s + b[k] * s * s;
      qd[k] = a[k] + 2 * b[k] * s;
      qdd[k] = 2 * b[k];
    }
  };
  std::vector<double> q(7), qd(7), qdd(7);
  const int n = 6;
  for (int i = 0; i < n; i++) {
    const double t = 200.0 + 0.01 * i;
    motion(0.01 * i, q, qd, qdd);
    ASSERT_EQ(p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
    ASSERT_EQ(p.on_wrench(1, wrench(t, "plate", kPlateWrench), ros::Time(t), kRot30z, kPlatePos), Reason::kNone);
    ASSERT_EQ(p.on_joint_state(joint_state(t, q), ros::Time(t)), Reason::kNone) << p.message();
  }
  ASSERT_EQ(sink.n, n);
  const ros::Time stamp(200.0 + 0.01 * (n - 1));

  // the core at the analytic state; hand and plate wrench separately too
  Oracle o, hand, plate;
  o.add_link_wrench("hand", kHandWrench);
  o.add_frame_wrench("upper_arm", kRot30z, kPlatePos, kPlateWrench, q);
  hand.add_link_wrench("hand", kHandWrench);
  plate.add_frame_wrench("upper_arm", kRot30z, kPlatePos, kPlateWrench, q);
  const jk_model *m = o.m.get();
  const std::vector<double> zero(7, 0.0);
  auto rnea = [&](const std::vector<double> &v, const std::vector<double> &acc, const std::vector<double> *fext) {
    std::vector<double> tau(7);
    EXPECT_EQ(jk_rnea(m, o.d, q.data(), v.data(), acc.data(), fext ? fext->data() : nullptr, tau.data()), JK_OK);
    return tau;
  };
  const std::vector<double> G = rnea(zero, zero, nullptr);
  const std::vector<double> qd_only = rnea(qd, zero, nullptr), qdd_only = rnea(zero, qdd, nullptr);
  const std::vector<double> ext_all = rnea(zero, zero, &o.fext), ext_hand = rnea(zero, zero, &hand.fext),
                            ext_plate = rnea(zero, zero, &plate.fext);
  const std::vector<double> tau = rnea(qd, qdd, &o.fext);  // last: o.d->f are its reactions
  double scale = 1.0;
  for (double x : tau) scale = std::max(scale, std::abs(x));
  const double tol = 1e-9 * scale;

  const sensor_msgs::JointState &e = p.efforts();
  const joint_kinetics::JointKinetics &k = p.kinetics();
  const joint_kinetics::JointPowers &pw = p.powers();
  EXPECT_EQ(e.header.stamp, stamp);
  EXPECT_EQ(k.header.stamp, stamp);
  EXPECT_EQ(pw.header.stamp, stamp);
  EXPECT_EQ(k.name, kJoints);
  EXPECT_EQ(pw.name, kJoints);
  int generating = 0, absorbing = 0;
  for (int j = 0; j < 7; j++) {
    const std::string &J = kJoints[j];
    EXPECT_EQ(e.position[j], q[j]) << J;
    EXPECT_EQ(k.position[j], q[j]) << J;
    EXPECT_NEAR(e.velocity[j], qd[j], 1e-9) << J;
    EXPECT_EQ(k.velocity[j], e.velocity[j]) << J;
    EXPECT_NEAR(k.acceleration[j], qdd[j], 1e-8) << J;
    EXPECT_NEAR(e.effort[j], tau[j], tol) << J;
    EXPECT_EQ(k.effort[j], e.effort[j]) << J;
    EXPECT_NEAR(k.effort_gravity[j], G[j], tol) << J;
    EXPECT_NEAR(k.effort_velocity[j], qd_only[j] - G[j], tol) << J;
    EXPECT_NEAR(k.effort_inertial[j], qdd_only[j] - G[j], tol) << J;
    EXPECT_NEAR(k.effort_external[j], ext_all[j] - G[j], tol) << J;
    EXPECT_NEAR(k.effort_inertial[j] + k.effort_velocity[j] + k.effort_gravity[j] + k.effort_external[j],
                k.effort[j], tol)
        << J;
    EXPECT_EQ(pw.power[j], e.effort[j] * e.velocity[j]) << J;
    EXPECT_EQ(k.power[j], pw.power[j]) << J;
    generating += pw.power[j] > 0;
    absorbing += pw.power[j] < 0;
  }
  ASSERT_GT(generating, 0) << "the motion must both generate and absorb power for the colours to be tested";
  ASSERT_GT(absorbing, 0);

  // reactions: the full RNEA's transmitted wrenches, in the child link frame
  for (int j = 0; j < 7; j++) {
    const int body = m->dof_body[j];
    const auto &r = p.reactions()[j];
    EXPECT_EQ(r.header.frame_id, m->link_name[m->body_link[body]]) << kJoints[j];
    EXPECT_EQ(r.header.stamp, stamp);
    double got[6];
    jk::wrench_from_msg(r.wrench, got);
    for (int c = 0; c < 6; c++) EXPECT_NEAR(got[c], o.d->f[6 * body + c], 1e-9 * 50) << kJoints[j] << " " << c;
  }

  // markers: one arrow per joint along its axis, length |effort| x marker_scale,
  // pointing with the effort; red generation, blue absorption
  ASSERT_EQ(p.markers().markers.size(), 7u);
  for (int j = 0; j < 7; j++) {
    const visualization_msgs::Marker &mk = p.markers().markers[j];
    const int body = m->dof_body[j];
    EXPECT_EQ(mk.header.frame_id, m->link_name[m->body_link[body]]);
    EXPECT_EQ(mk.header.stamp, stamp);
    EXPECT_EQ(mk.id, j);
    EXPECT_EQ(mk.type, visualization_msgs::Marker::ARROW);
    ASSERT_EQ(mk.points.size(), 2u);
    const double *axis = &m->body_axis[3 * body];
    const double tip[3] = {mk.points[1].x, mk.points[1].y, mk.points[1].z};
    const double along = tip[0] * axis[0] + tip[1] * axis[1] + tip[2] * axis[2];
    const double norm = std::sqrt(tip[0] * tip[0] + tip[1] * tip[1] + tip[2] * tip[2]);
    EXPECT_NEAR(along, cfg.marker_scale * e.effort[j], 1e-12) << kJoints[j];
    EXPECT_NEAR(norm, std::abs(along), 1e-12) << kJoints[j] << ": not along the axis";
    const bool gen = pw.power[j] > 0;
    EXPECT_EQ(mk.color.r, gen ? 1.0f : 0.0f) << kJoints[j];
    EXPECT_EQ(mk.color.b, gen ? 0.0f : 1.0f) << kJoints[j];
    EXPECT_EQ(mk.color.g, 0.0f) << kJoints[j];
    EXPECT_EQ(mk.color.a, 1.0f);
  }

  // induced accelerations: M times each group of columns is the effort part
  // it comes from; the columns sum to the acceleration used
  const joint_kinetics::InducedAccelerations &ia = p.induced();
  EXPECT_EQ(ia.header.stamp, stamp);
  EXPECT_EQ(ia.name, kJoints);
  const size_t ns = 7 + 2 + 2;
  ASSERT_EQ(ia.source.size(), ns);
  ASSERT_EQ(ia.acceleration.size(), 7 * ns);
  EXPECT_EQ(ia.source[0], "effort:" + kJoints[0]);
  EXPECT_EQ(ia.source[7], "gravity");
  EXPECT_EQ(ia.source[8], "velocity");
  EXPECT_EQ(ia.source[10], "wrench:plate_wrench");
  ASSERT_EQ(jk_crba(m, o.d, q.data()), JK_OK);
  // M x (sum of the columns in [from, to)) at row i
  double biggest = 0.0;
  for (double x : ia.acceleration) biggest = std::max(biggest, std::abs(x));
  auto M_times = [&](size_t from, size_t to, int i) {
    double s = 0.0;
    for (int c = 0; c < 7; c++)
      for (size_t src = from; src < to; src++) s += o.d->M[i * 7 + c] * ia.acceleration[c * ns + src];
    return s;
  };
  for (int i = 0; i < 7; i++) {
    const std::string &J = kJoints[i];
    EXPECT_NEAR(M_times(0, 7, i), tau[i], tol) << J << ": effort columns";
    EXPECT_NEAR(M_times(7, 8, i), -G[i], tol) << J << ": gravity column";
    EXPECT_NEAR(M_times(8, 9, i), -(qd_only[i] - G[i]), tol) << J << ": velocity column";
    EXPECT_NEAR(M_times(9, 10, i), -(ext_hand[i] - G[i]), tol) << J << ": hand wrench column";
    EXPECT_NEAR(M_times(10, 11, i), -(ext_plate[i] - G[i]), tol) << J << ": plate wrench column";
    double sum = 0.0;
    for (size_t src = 0; src < ns; src++) sum += ia.acceleration[i * ns + src];
    EXPECT_NEAR(sum, k.acceleration[i], 1e-9 * std::max(1.0, biggest)) << J << ": columns sum to the acceleration";
  }
}

// "Nothing non-finite is ever published": finite inputs of any size (huge
// positions, velocities and wrenches) among a smooth low-passed stream.
// Every output is checked whole when it is delivered; a sample whose results
// overflow is rejected, and the stream recovers at once (the chains restart,
// the low-pass keeps nothing of it): every normal sample 3 or more after a
// huge one is published.
struct FiniteSink : jk::OutputSink {
  const jk::KineticsPipeline *p = nullptr;
  long n = 0, bad = 0;
  ros::Time last;
  static bool all(const std::vector<double> &v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  }
  void on_output() override {
    n++;
    last = p->efforts().header.stamp;
    const auto &k = p->kinetics();
    bool ok = all(p->efforts().position) && all(p->efforts().velocity) && all(p->efforts().effort) &&
              all(p->powers().power) && all(k.position) && all(k.velocity) && all(k.acceleration) &&
              all(k.effort) && all(k.effort_inertial) && all(k.effort_velocity) && all(k.effort_gravity) &&
              all(k.effort_external) && all(k.power) && all(p->induced().acceleration);
    for (const auto &r : p->reactions()) {
      const auto &w = r.wrench;
      ok = ok && all({w.torque.x, w.torque.y, w.torque.z, w.force.x, w.force.y, w.force.z});
    }
    for (const auto &mk : p->markers().markers)
      for (const auto &pt : mk.points) ok = ok && all({pt.x, pt.y, pt.z});
    bad += !ok;
  }
};

TEST(Pipeline, HugeInputsNeverPublishNonFiniteAndTheStreamRecovers) {
  FiniteSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 1000.0;
  cfg.cutoff_hz = 6.0;
  cfg.publish_induced = true;
  cfg.wrenches = {{"hand_wrench", "hand"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  sink.p = &p;
  // every 40 samples one huge input, of these kinds in turn
  const char *const kinds[] = {"position 1e300", "position 1e150", "velocity 1e110", "velocity 1e200",
                               "force 1e300",    "force 1e307",    "moment 1e250",   "position nan"};
  const int nkinds = sizeof kinds / sizeof kinds[0], period = 40;
  int since_huge = 1000, missed = 0;
  for (int i = 0; i < period * nkinds + period; i++) {
    const double t = 300.0 + 0.001 * i;
    std::vector<double> q = kPose;
    for (int j = 0; j < 7; j++) q[j] += 0.3 * std::sin(2.0 * t + j);
    double w[6];
    std::copy(kHandWrench, kHandWrench + 6, w);
    sensor_msgs::JointState js = joint_state(t, q);
    const int kind = i % period == period / 2 ? i / period : -1;
    if (kind >= 0 && kind < nkinds) {
      switch (kind) {
        case 0: js.position[3] = 1e300; break;
        case 1: js.position[1] = -1e150; break;
        case 2: js.velocity.assign(7, 1e110); break;
        case 3: js.velocity.assign(7, -1e200); break;
        case 4: w[5] = 1e300; break;
        case 5: w[3] = -1e307; break;
        case 6: w[0] = 1e250; break;
        default: js.position[0] = NAN;
      }
      since_huge = 0;
    } else {
      since_huge++;
    }
    p.on_wrench(0, wrench(t, "hand", w), ros::Time(t), nullptr, nullptr);
    const long before = sink.n;
    p.on_joint_state(js, ros::Time(t));
    if (since_huge >= 3 && sink.n == before) {
      missed++;
      ADD_FAILURE() << "sample " << i << " (" << since_huge << " after a huge one) not published: " << p.message();
    }
  }
  EXPECT_EQ(sink.bad, 0) << "outputs with NaN or Inf published";
  EXPECT_EQ(missed, 0);
  EXPECT_GE(p.count(Reason::kNonFinite), 4) << "overflowing samples must be rejected";
  EXPECT_GT(sink.n, period * nkinds);
}

// Each input's own max_age: a 1 kHz force plate may be trusted for 5 ms, a
// slow sensor for 100 ms. At a stamp 20 ms after both inputs' last samples
// the first is stale (treated as no contact), the second still used.
TEST(Pipeline, EachWrenchInputHasItsOwnMaxAge) {
  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  cfg.stale_skip = false;  // each input's staleness shows as its zero
  cfg.wrenches[0].max_age = 0.005;
  cfg.wrenches[1].max_age = 0.1;
  jk::KineticsPipeline p(arm(), cfg, &sink);
  EXPECT_EQ(p.max_age(0), 0.005);
  EXPECT_EQ(p.max_age(1), 0.1);
  ASSERT_EQ(p.on_wrench(0, wrench(400.0, "hand", kHandWrench), ros::Time(400.0), nullptr, nullptr), Reason::kNone);
  ASSERT_EQ(p.on_wrench(1, wrench(400.0, "plate", kPlateWrench), ros::Time(400.0), kRot30z, kPlatePos),
            Reason::kNone);
  EXPECT_EQ(p.on_joint_state(joint_state(400.02, kPose), ros::Time(400.02)), Reason::kStaleWrench);
  EXPECT_NE(std::strstr(p.message(), "'hand_wrench': no sample within max_age 0.005 s"), nullptr) << p.message();
  EXPECT_EQ(p.stale(0), 1);
  EXPECT_EQ(p.stale(1), 0);
  ASSERT_EQ(sink.n, 1);
  Oracle plate_only;
  plate_only.add_frame_wrench("upper_arm", kRot30z, kPlatePos, kPlateWrench, kPose);
  expect_efforts(p.efforts().effort, plate_only.static_efforts(kPose));
  // 0 = the node-wide wrench_max_age; negative is refused, naming the entry
  jk::PipelineConfig c2 = two_inputs();
  EXPECT_EQ(jk::KineticsPipeline(arm(), c2, &sink).max_age(1), c2.wrench_max_age);
  c2.wrenches[1].max_age = -1;
  try {
    jk::KineticsPipeline bad(arm(), c2, &sink);
    ADD_FAILURE() << "negative max_age accepted";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::strstr(e.what(), "external_wrenches[1]: max_age"), nullptr) << e.what();
  }
}

// "Positions and wrenches pass through the same low-pass": a ramp in the
// joint positions and a ramp in a force-plate wrench (a tf frame: its world
// wrench is linear in time too), low-passed at 6 Hz. After the transient
// (3 s, 80 time constants) both are their ramps at the output stamp (input
// stamp - delay), so the efforts equal the core's at the delayed positions
// with the wrench of the delayed time; an unfiltered wrench would be that of
// the input stamp, 37.5 ms later (checked to be off by more than 1e-3 N m,
// 1e5 times the tolerance). Tolerance 1e-8 N m: the ramps' filtered values to
// ~1e-9 (stamp rounding 1 ns times the rates), through efforts of order 10.
TEST(Pipeline, LowPassDelaysWrenchesLikePositions) {
  CountingSink sink;
  jk::PipelineConfig cfg;
  cfg.sample_rate_hz = 1000.0;
  cfg.cutoff_hz = 6.0;
  cfg.wrenches = {{"plate_wrench", "upper_arm"}};
  jk::KineticsPipeline p(arm(), cfg, &sink);
  const double rate = 0.2, t0 = 500.0;  // rad/s; the wrench grows by 100 %/s
  auto w_at = [&](double t, double w[6]) {
    for (int c = 0; c < 6; c++) w[c] = kPlateWrench[c] * (1.0 + (t - t0));
  };
  for (int i = 0; i <= 3000; i++) {
    const double t = t0 + 0.001 * i;
    std::vector<double> q = kPose;
    for (double &x : q) x += rate * (t - t0);
    double w[6];
    w_at(t, w);
    ASSERT_EQ(p.on_wrench(0, wrench(t, "plate", w), ros::Time(t), kRot30z, kPlatePos), Reason::kNone);
    ASSERT_EQ(p.on_joint_state(joint_state(t, q), ros::Time(t)), Reason::kNone) << p.message();
  }
  const double s = p.efforts().header.stamp.toSec();
  EXPECT_NEAR(s, t0 + 3.0 - p.delay_seconds(), 1e-6);
  std::vector<double> q = kPose;
  for (double &x : q) x += rate * (s - t0);
  double w[6];
  w_at(s, w);
  Oracle o;
  o.add_frame_wrench("upper_arm", kRot30z, kPlatePos, w, q);
  std::vector<double> qd(7, rate), qdd(7, 0.0), tau(7);
  ASSERT_EQ(jk_rnea(o.m.get(), o.d, q.data(), qd.data(), qdd.data(), o.fext.data(), tau.data()), JK_OK);
  for (int k = 0; k < 7; k++) {
    EXPECT_NEAR(p.efforts().position[k], q[k], 1e-8) << kJoints[k];
    EXPECT_NEAR(p.efforts().effort[k], tau[k], 1e-8) << kJoints[k];
  }
  // the same filter, not merely some filter: unfiltered the wrench would be w(s + delay)
  double w_now[6];
  w_at(s + p.delay_seconds(), w_now);
  Oracle late;
  late.add_frame_wrench("upper_arm", kRot30z, kPlatePos, w_now, q);
  ASSERT_EQ(jk_rnea(late.m.get(), late.d, q.data(), qd.data(), qdd.data(), late.fext.data(), tau.data()), JK_OK);
  double off = 0.0;
  for (int k = 0; k < 7; k++) off = std::max(off, std::abs(p.efforts().effort[k] - tau[k]));
  EXPECT_GT(off, 1e-3) << "the test must tell a filtered wrench from an unfiltered one";
}

// Stamps are whatever a header says: more than 2^31 s apart, ros::Time's own
// difference throws (fuzz_messages found it; test/fuzz/regressions/messages).
// Every path that compares stamps returns a reason instead, and the stream
// goes on. seconds_between agrees with ros::Duration where that works.
TEST(Pipeline, StampsFarApartNeverThrow) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<uint32_t> sec(0, 2000000000u), ns(0, 999999999u);
  for (int i = 0; i < 1000; i++) {
    const ros::Time a(sec(rng), ns(rng)), b(sec(rng), ns(rng));
    EXPECT_EQ(jk::seconds_between(a, b), (a - b).toSec());
  }
  EXPECT_EQ(jk::seconds_between(ros::Time(4000000000u, 0), ros::Time(1000, 0)), 3999999000.0);
  EXPECT_EQ(jk::seconds_between(ros::Time(1000, 0), ros::Time(4000000000u, 5)), -3999999000.000000005);

  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  jk::KineticsPipeline p(arm(), cfg, &sink);
  const auto js = [&](double t) { return joint_state(t, kPose); };
  EXPECT_NO_THROW({
    // out of order by 4e9 s, a clock jump back by as much
    EXPECT_EQ(p.on_joint_state(js(4e9), ros::Time(4e9)), Reason::kStaleWrench) << p.message();
    EXPECT_EQ(p.on_joint_state(js(1000.0), ros::Time(4e9 + 1)), Reason::kOutOfOrder);
    EXPECT_EQ(p.on_joint_state(js(1000.0), ros::Time(1000.0)), Reason::kClockJump);
    // a gap of 3e9 s, and wrenches 3e9 s old
    EXPECT_EQ(p.on_wrench(0, wrench(1000.5, "hand", kHandWrench), ros::Time(1000.5), nullptr, nullptr),
              Reason::kNone);
    EXPECT_EQ(p.on_joint_state(js(3e9), ros::Time(3e9)), Reason::kTimingBreak) << p.message();
    EXPECT_EQ(p.on_wrench(1, wrench(3e9, "plate", kPlateWrench), ros::Time(3e9), kRot30z, kPlatePos),
              Reason::kNone);
    EXPECT_EQ(p.on_wrench(1, wrench(5.0, "plate", kPlateWrench), ros::Time(3e9), kRot30z, kPlatePos),
              Reason::kOutOfOrder);
  });
  // and it goes on: a regular stream with its wrenches is published once
  // the derivatives have refilled after the break (3 states more)
  const long before = sink.n;
  for (int i = 1; i <= 6; i++) {
    const double t = 3e9 + 0.01 * i;
    ASSERT_EQ(p.on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
    ASSERT_EQ(p.on_wrench(1, wrench(t, "plate", kPlateWrench), ros::Time(t), kRot30z, kPlatePos), Reason::kNone);
    EXPECT_EQ(p.on_joint_state(js(t), ros::Time(t)), i <= 3 ? Reason::kRestarting : Reason::kNone) << p.message();
  }
  EXPECT_EQ(sink.n, before + 3);
}

// ---------------------------------------------------------------- mimic

// test/urdf/gripper_mimic.urdf: shoulder, elbow, wrist and left_finger_joint
// are independent; right_finger_joint = left, knuckle_joint = 12.5 left + 0.1,
// tip_joint = 0.8 knuckle - 0.05 = 10 left + 0.03 (by hand from the file).
const std::vector<std::string> kGripperIndependent = {"shoulder", "elbow", "wrist", "left_finger_joint"};
struct Follower {
  const char *joint, *master;
  double mult, offset;
};
const Follower kGripperFollowers[] = {{"right_finger_joint", "left_finger_joint", 1.0, 0.0},
                                      {"knuckle_joint", "left_finger_joint", 12.5, 0.1},
                                      {"tip_joint", "left_finger_joint", 10.0, 0.03}};

jk::ModelPtr gripper() {
  jk::UrdfOptions opts;
  opts.warn = [](const std::string &) {};  // its lost visual and fixed-joint mimic
  return jk::model_from_urdf_file(std::string(JK_SOURCE_DIR) + "/test/urdf/gripper_mimic.urdf", opts);
}

// The pipeline gets the independent joints (and, if `with_followers`, the
// followers' positions, + `follower_error` on the tip) on a quadratic motion;
// the oracle is the core's tree RNEA at the full state made by hand, folded
// by hand (virtual work: master += multiplier * follower).
TEST(Pipeline, MimicJointsFollowTheirMastersAndFoldTheirEfforts) {
  for (bool with_followers : {false, true}) {
    SCOPED_TRACE(with_followers ? "followers given" : "followers absent");
    CountingSink sink;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 100.0;
    cfg.publish_induced = true;
    cfg.wrenches = {{"tip_wrench", "tip"}};
    jk::KineticsPipeline p(gripper(), cfg, &sink);
    const jk_model &m = p.model();
    const std::vector<std::string> &names = p.joint_names();
    ASSERT_EQ(names.size(), 7u);
    auto index = [&](const std::string &j) {
      return static_cast<int>(std::find(names.begin(), names.end(), j) - names.begin());
    };
    const double q0[4] = {0.3, -0.8, 0.4, 0.01}, a[4] = {0.5, -0.7, 1.1, 0.02}, b[4] = {-1.0, 0.8, 2.0, -0.05};
    const double tip_wrench[6] = {0.01, -0.02, 0.005, 0.5, -1.0, 2.0};
    std::vector<double> q(7), qd(7), qdd(7);
    auto motion = [&](double s) {  // full state in output (model) order
      for (int k = 0; k < 4; k++) {
        const int i = index(kGripperIndependent[k]);
        q[i] = q0[k] + a[k] * s + b[k] * s * s;
        qd[i] = a[k] + 2 * b[k] * s;
        qdd[i] = 2 * b[k];
      }
      for (const Follower &f : kGripperFollowers) {
        const int i = index(f.joint), j = index(f.master);
        q[i] = f.mult * q[j] + f.offset;
        qd[i] = f.mult * qd[j];
        qdd[i] = f.mult * qdd[j];
      }
    };
    const int n = 6;
    for (int s = 0; s < n; s++) {
      const double t = 50.0 + 0.01 * s;
      motion(0.01 * s);
      sensor_msgs::JointState js;
      js.header.stamp = ros::Time(t);
      for (const std::string &j : kGripperIndependent) {
        js.name.push_back(j);
        js.position.push_back(q[index(j)]);
      }
      if (with_followers)
        for (const Follower &f : kGripperFollowers) {
          js.name.push_back(f.joint);
          js.position.push_back(q[index(f.joint)]);
        }
      ASSERT_EQ(p.on_wrench(0, wrench(t, "tip", tip_wrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
      ASSERT_EQ(p.on_joint_state(js, ros::Time(t)), Reason::kNone) << p.message();
    }
    ASSERT_EQ(sink.n, n);

    // the oracle, in model coordinates (1-dof joints only: q and v indices agree)
    jk_data *d = jk_data_create(&m);
    std::vector<double> qm(m.nq), qdm(m.nv), qddm(m.nv), fext(6 * m.nbody, 0.0), tau(m.nv);
    for (int k = 0; k < 7; k++) {
      const int b = jk_model_joint(&m, names[k].c_str());
      qm[m.body_qadr[b]] = q[k];
      qdm[m.body_dofadr[b]] = qd[k];
      qddm[m.body_dofadr[b]] = qdd[k];
    }
    const int tip = jk_model_link(&m, "tip");
    ASSERT_EQ(jk_wrench_link(&m, tip, tip_wrench, &fext[6 * m.link_body[tip]]), JK_OK);
    ASSERT_EQ(jk_rnea(&m, d, qm.data(), qdm.data(), qddm.data(), fext.data(), tau.data()), JK_OK);
    std::vector<double> want(7);
    for (int k = 0; k < 7; k++) want[k] = tau[m.body_dofadr[jk_model_joint(&m, names[k].c_str())]];
    for (const Follower &f : kGripperFollowers) want[index(f.master)] += f.mult * want[index(f.joint)];
    jk_data_destroy(d);

    double scale = 1.0;
    for (double x : want) scale = std::max(scale, std::abs(x));
    const sensor_msgs::JointState &e = p.efforts();
    const joint_kinetics::JointKinetics &k = p.kinetics();
    for (int j = 0; j < 7; j++) {
      SCOPED_TRACE(names[j]);
      EXPECT_NEAR(e.position[j], q[j], 1e-12);
      EXPECT_NEAR(e.velocity[j], qd[j], 1e-9);  // the three-point differentiator: exact for quadratics
      EXPECT_NEAR(k.acceleration[j], qdd[j], 1e-7);
      EXPECT_NEAR(e.effort[j], want[j], 1e-7 * scale);  // through qdd's 1e-7
      EXPECT_NEAR(k.effort_inertial[j] + k.effort_velocity[j] + k.effort_gravity[j] + k.effort_external[j],
                  k.effort[j], 1e-9 * scale);
      EXPECT_EQ(p.powers().power[j], e.effort[j] * e.velocity[j]);
    }
    for (const Follower &f : kGripperFollowers) {  // exactly on the coupling
      EXPECT_EQ(e.position[index(f.joint)], f.mult * e.position[index(f.master)] + f.offset) << f.joint;
      EXPECT_EQ(e.velocity[index(f.joint)], f.mult * e.velocity[index(f.master)]) << f.joint;
    }
    // induced accelerations: rows sum to the acceleration used, a follower's
    // row is its multiplier times its master's
    const joint_kinetics::InducedAccelerations &ia = p.induced();
    const size_t ns = ia.source.size();
    for (int j = 0; j < 7; j++) {
      double sum = 0.0;
      for (size_t c = 0; c < ns; c++) sum += ia.acceleration[j * ns + c];
      EXPECT_NEAR(sum, k.acceleration[j], 1e-6 * (1 + std::abs(k.acceleration[j]))) << names[j];
    }
    for (const Follower &f : kGripperFollowers)
      for (size_t c = 0; c < ns; c++)
        EXPECT_NEAR(ia.acceleration[index(f.joint) * ns + c], f.mult * ia.acceleration[index(f.master) * ns + c],
                    1e-9 * (1 + std::abs(ia.acceleration[index(f.joint) * ns + c])))
            << f.joint << " " << ia.source[c];
  }
}

// A follower's position, when given, must agree with its master's within
// mimic_tolerance; the value used is always the master's.
TEST(Pipeline, MimicPositionIsCheckedAgainstItsMaster) {
  for (double error : {5e-5, 2e-4}) {
    CountingSink sink;
    jk::PipelineConfig cfg;
    cfg.sample_rate_hz = 100.0;
    jk::KineticsPipeline p(gripper(), cfg, &sink);
    sensor_msgs::JointState js;
    js.header.stamp = ros::Time(5.0);
    js.name = {"shoulder", "elbow", "wrist", "left_finger_joint", "tip_joint"};
    js.position = {0.1, 0.2, 0.3, 0.02, 10.0 * 0.02 + 0.03 + error};
    const Reason r = p.on_joint_state(js, ros::Time(5.0));
    if (error < cfg.mimic_tolerance) {
      EXPECT_EQ(r, Reason::kNone) << p.message();
      const auto &names = p.joint_names();
      const int tip = static_cast<int>(std::find(names.begin(), names.end(), "tip_joint") - names.begin());
      EXPECT_DOUBLE_EQ(p.efforts().position[tip], 10.0 * 0.02 + 0.03);
    } else {
      EXPECT_EQ(r, Reason::kMimicMismatch);
      EXPECT_EQ(p.count(Reason::kMimicMismatch), 1);
      EXPECT_EQ(sink.n, 0);
      const std::string msg = p.message();
      for (const char *needle : {"'tip_joint'", "'left_finger_joint'", "mimic_tolerance"})
        EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  }
  // an independent joint is still required
  CountingSink sink;
  jk::KineticsPipeline p(gripper(), jk::PipelineConfig(), &sink);
  sensor_msgs::JointState js;
  js.header.stamp = ros::Time(5.0);
  js.name = {"shoulder", "elbow", "wrist", "right_finger_joint"};
  js.position = {0.1, 0.2, 0.3, 0.02};
  EXPECT_EQ(p.on_joint_state(js, ros::Time(5.0)), Reason::kMissingJoint);
  EXPECT_NE(std::string(p.message()).find("'left_finger_joint'"), std::string::npos) << p.message();
}

// A wrench input on a link welded to the fixed world loads no joint: a
// warning naming it, not a refusal, and the outputs of the other inputs only.
TEST(Pipeline, WrenchOnALinkWeldedToTheWorldIsAWarning) {
  CountingSink with_sink, without_sink;
  jk::PipelineConfig with = two_inputs(), without = two_inputs();
  with.publish_induced = without.publish_induced = true;
  with.wrenches.push_back({"base_wrench", "base"});
  jk::KineticsPipeline pw(arm(), with, &with_sink), po(arm(), without, &without_sink);
  ASSERT_EQ(pw.warnings().size(), 1u);
  EXPECT_NE(pw.warnings()[0].find("link 'base'"), std::string::npos) << pw.warnings()[0];
  EXPECT_NE(pw.warnings()[0].find("loads no joint"), std::string::npos) << pw.warnings()[0];
  EXPECT_TRUE(po.warnings().empty());
  const double big[6] = {50, -40, 30, 500, 600, -700};
  for (int i = 0; i < 3; i++) {
    const double t = 7.0 + 0.01 * i;
    for (jk::KineticsPipeline *p : {&pw, &po}) {
      ASSERT_EQ(p->on_wrench(0, wrench(t, "hand", kHandWrench), ros::Time(t), nullptr, nullptr), Reason::kNone);
      ASSERT_EQ(p->on_wrench(1, wrench(t, "plate", kPlateWrench), ros::Time(t), kRot30z, kPlatePos), Reason::kNone);
    }
    ASSERT_EQ(pw.on_wrench(2, wrench(t, "base", big), ros::Time(t), nullptr, nullptr), Reason::kNone);
    ASSERT_EQ(pw.on_joint_state(joint_state(t, kPose), ros::Time(t)), Reason::kNone) << pw.message();
    ASSERT_EQ(po.on_joint_state(joint_state(t, kPose), ros::Time(t)), Reason::kNone) << po.message();
  }
  ASSERT_EQ(with_sink.n, 3);
  EXPECT_EQ(pw.efforts().effort, po.efforts().effort);
  const auto &ia = pw.induced();
  ASSERT_EQ(ia.source.back(), "wrench:base_wrench");
  const size_t ns = ia.source.size();
  for (size_t j = 0; j < ia.name.size(); j++) {
    EXPECT_EQ(ia.acceleration[j * ns + ns - 1], 0.0);
    for (size_t c = 0; c + 1 < ns; c++)
      EXPECT_EQ(ia.acceleration[j * ns + c], po.induced().acceleration[j * (ns - 1) + c]);
  }
}

// ---- human and device

sensor_msgs::JointState device(double t, const std::vector<std::string> &names, const std::vector<double> &effort) {
  sensor_msgs::JointState d;
  d.header.stamp = ros::Time(t);
  d.name = names;
  d.effort = effort;
  return d;
}

jk::PipelineConfig with_device(jk::DeviceSource source) {
  jk::PipelineConfig c;
  c.sample_rate_hz = 100.0;
  c.device = source;
  c.device_joints = {"wrist_flexion", "elbow_flexion"};
  return c;
}

// biological = total - device at the device joints (the device's samples
// bracketing each stamp interpolated: a line, so exactly its value at the
// stamp up to rounding, 1e-12 N m), the total elsewhere; powers =
// biological * velocity; names, positions, velocities and stamps as the
// total's. The device message names its joints in its own order, with a
// joint it does not drive (ignored).
TEST(Pipeline, BiologicalEffortsAreTotalMinusDevice) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), with_device(jk::DeviceSource::kTopic), &sink);
  EXPECT_TRUE(p.has_device());
  EXPECT_EQ(p.device_joints(), (std::vector<std::string>{"wrist_flexion", "elbow_flexion"}));
  auto elbow = [](double t) { return 3.0 - 2.0 * (t - 10.0); };
  auto wrist = [](double t) { return -0.5 + 4.0 * (t - 10.0); };
  auto push = [&](double t) {
    return p.on_device(device(t, {"elbow_flexion", "shoulder_flexion", "wrist_flexion"}, {elbow(t), 99.0, wrist(t)}),
                       ros::Time(t));
  };
  ASSERT_EQ(push(9.995), Reason::kNone) << p.message();
  sensor_msgs::JointState js = joint_state(0, kPose);
  js.velocity = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6, -0.7};
  for (int i = 0; i < 5; i++) {
    const double t = 10.0 + 0.01 * i;
    ASSERT_EQ(push(t + 0.005), Reason::kNone) << p.message();
    js.header.stamp = ros::Time(t);
    ASSERT_EQ(p.on_joint_state(js, ros::Time(t + 0.005)), Reason::kNone) << p.message();
    ASSERT_EQ(sink.n, i + 1);
    const sensor_msgs::JointState &total = p.efforts(), &bio = p.biological_efforts();
    EXPECT_EQ(bio.header.stamp, total.header.stamp);
    EXPECT_EQ(bio.name, kJoints);
    EXPECT_EQ(bio.position, total.position);
    EXPECT_EQ(bio.velocity, total.velocity);
    EXPECT_EQ(p.biological_powers().name, kJoints);
    EXPECT_EQ(p.biological_powers().header.stamp, total.header.stamp);
    for (int k = 0; k < 7; k++) {
      const double dev = kJoints[k] == "elbow_flexion" ? elbow(t) : kJoints[k] == "wrist_flexion" ? wrist(t) : 0.0;
      EXPECT_NEAR(bio.effort[k], total.effort[k] - dev, 1e-12) << kJoints[k];
      EXPECT_NEAR(p.biological_powers().power[k], bio.effort[k] * js.velocity[k], 1e-15) << kJoints[k];
    }
  }
  EXPECT_EQ(p.device_stale(), 0);
}

// From the joint states' own effort field (same stamp: exact); a joint state
// without efforts of the names' length is rejected, saying why
TEST(Pipeline, DeviceEffortsFromTheJointStates) {
  CountingSink sink;
  jk::KineticsPipeline p(arm(), with_device(jk::DeviceSource::kJointStates), &sink);
  sensor_msgs::JointState js = joint_state(20.0, kPose);
  js.effort = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_EQ(p.on_joint_state(js, ros::Time(20.0)), Reason::kNone) << p.message();
  ASSERT_EQ(sink.n, 1);
  for (int k = 0; k < 7; k++) {
    const bool driven = kJoints[k] == "elbow_flexion" || kJoints[k] == "wrist_flexion";
    EXPECT_EQ(p.biological_efforts().effort[k], p.efforts().effort[k] - (driven ? js.effort[k] : 0.0)) << kJoints[k];
  }
  js.header.stamp = ros::Time(20.01);
  js.effort.clear();
  EXPECT_EQ(p.on_joint_state(js, ros::Time(20.01)), Reason::kLengthMismatch);
  EXPECT_STREQ(p.message(), "joint_states: 0 efforts for 7 names (the device efforts)");
  js.effort.assign(7, 0.0);
  js.effort[3] = NAN;  // elbow_flexion
  EXPECT_EQ(p.on_joint_state(js, ros::Time(20.01)), Reason::kNonFinite);
  EXPECT_STREQ(p.message(), "device 'joint_states': effort of 'elbow_flexion' is nan");
  EXPECT_EQ(sink.n, 1);
  // not a topic input: a device message is refused
  EXPECT_EQ(p.on_device(device(20.02, {"elbow_flexion"}, {1.0}), ros::Time(20.02)), Reason::kNoDevice);
}

// Device messages are checked like the others; without a sample in reach a
// joint state is skipped (stale_wrench skip, the default) or taken with no
// device effort (zero)
TEST(Pipeline, DeviceMessagesAreValidatedAndStaleFollowsThePolicy) {
  for (bool skip : {true, false}) {
    CountingSink sink;
    jk::PipelineConfig cfg = with_device(jk::DeviceSource::kTopic);
    cfg.stale_skip = skip;
    cfg.device_max_age = 0.02;
    jk::KineticsPipeline p(arm(), cfg, &sink);
    const std::vector<std::string> both = {"elbow_flexion", "wrist_flexion"};
    EXPECT_EQ(p.on_device(device(30.0, both, {1.0, 2.0}), ros::Time()), Reason::kNoClock);
    EXPECT_EQ(p.on_device(device(0.0, both, {1.0, 2.0}), ros::Time(30.0)), Reason::kZeroStamp);
    EXPECT_EQ(p.on_device(device(30.0, {"elbow_flexion"}, {1.0}), ros::Time(30.0)), Reason::kMissingJoint);
    EXPECT_STREQ(p.message(), "device_efforts: device joint 'wrist_flexion' is missing");
    EXPECT_EQ(p.on_device(device(30.0, {"elbow_flexion", "elbow_flexion"}, {1.0, 2.0}), ros::Time(30.0)),
              Reason::kDuplicateName);
    EXPECT_EQ(p.on_device(device(30.0, both, {1.0}), ros::Time(30.0)), Reason::kLengthMismatch);
    EXPECT_EQ(p.on_device(device(30.0, both, {1.0, INFINITY}), ros::Time(30.0)), Reason::kNonFinite);
    EXPECT_STREQ(p.message(), "device 'device_efforts': effort of 'wrist_flexion' is inf");
    ASSERT_EQ(p.on_device(device(30.0, both, {1.0, 2.0}), ros::Time(30.0)), Reason::kNone) << p.message();
    EXPECT_EQ(p.on_device(device(29.0, both, {1.0, 2.0}), ros::Time(30.0)), Reason::kOutOfOrder);
    EXPECT_EQ(p.on_joint_state(joint_state(30.01, kPose), ros::Time(30.01)), Reason::kNone) << p.message();
    EXPECT_EQ(p.on_joint_state(joint_state(30.03, kPose), ros::Time(30.03)), Reason::kStaleDevice);
    EXPECT_EQ(p.device_stale(), 1);
    EXPECT_EQ(sink.n, skip ? 1 : 2);
    if (!skip) {
      EXPECT_EQ(p.biological_efforts().effort, p.efforts().effort);
    }
  }
  jk::PipelineConfig cfg = with_device(jk::DeviceSource::kTopic);
  cfg.device_joints = {"elbow_flexion", "knee"};
  try {
    jk::KineticsPipeline p(arm(), cfg, nullptr);
    ADD_FAILURE() << "an unknown device joint was accepted";
  } catch (const std::invalid_argument &e) {
    EXPECT_STREQ(e.what(), "device_joints: 'knee' is not a moving joint of the URDF");
  }
  cfg.device_joints = {"elbow_flexion", "elbow_flexion"};
  EXPECT_THROW(jk::KineticsPipeline(arm(), cfg, nullptr), std::invalid_argument);
  // without a device: no device input, the biological outputs stay empty
  jk::KineticsPipeline none(arm(), two_inputs(), nullptr);
  EXPECT_FALSE(none.has_device());
  EXPECT_EQ(none.on_device(device(30.0, {"elbow_flexion"}, {1.0}), ros::Time(30.0)), Reason::kNoDevice);
  EXPECT_TRUE(none.biological_efforts().name.empty());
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

class PipelineAllocDevice : public ::testing::TestWithParam<jk::DeviceSource> {};

TEST_P(PipelineAllocDevice, NoAllocationPerJointStateAfterWarmUp) {
  CountingSink sink;
  jk::PipelineConfig cfg = two_inputs();
  cfg.device = GetParam();  // none, a topic (a message each step), the joint states' efforts
  cfg.device_joints = {"elbow_flexion"};
  cfg.sample_rate_hz = 0.0;  // estimated
  cfg.cutoff_hz = 6.0;
  cfg.publish_induced = true;
  cfg.wrench_wait = 0.002;
  FakeClock clock;  // the wait is timed on it as in the node
  jk::KineticsPipeline p(arm(), cfg, &sink, nullptr, &clock);
  // everything built before counting; the loop only changes numbers
  sensor_msgs::JointState js = joint_state(90.0, kPose);
  js.velocity.assign(7, 0.1);
  js.effort.assign(7, 0.5);
  sensor_msgs::JointState dev = device(90.0, {"wrist_flexion", "elbow_flexion"}, {0.1, 0.2});
  int bad_device = 0;
  geometry_msgs::WrenchStamped w0 = wrench(90.0, "hand", kHandWrench), w1 = wrench(90.0, "plate", kPlateWrench);
  auto step = [&](int i) {
    const double t = 90.0 + 0.001 * i;
    clock.t = t;
    js.header.stamp = ros::Time(t);
    for (int k = 0; k < 7; k++) js.position[k] = kPose[k] + 0.1 * (t - 90.0);
    for (int j = 0; j < 3; j++) {  // 3 kHz wrenches bracketing each stamp
      const double tw = t + 0.0003 + 0.00033 * j;
      w0.header.stamp = w1.header.stamp = ros::Time(tw);
      w0.wrench.force.z = 12.0 + std::sin(tw);
      p.on_wrench(0, w0, ros::Time(tw), nullptr, nullptr);
      p.on_wrench(1, w1, ros::Time(tw), kRot30z, kPlatePos);
    }
    if (cfg.device == jk::DeviceSource::kTopic) {
      dev.header.stamp = ros::Time(t + 0.0005);
      dev.effort[1] = std::cos(t);
      bad_device += p.on_device(dev, ros::Time(t + 0.00098)) != Reason::kNone;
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
  EXPECT_EQ(bad_device, 0) << p.message();
}

INSTANTIATE_TEST_SUITE_P(Sources, PipelineAllocDevice,
                         ::testing::Values(jk::DeviceSource::kNone, jk::DeviceSource::kTopic,
                                           jk::DeviceSource::kJointStates));
#endif

}  // namespace
