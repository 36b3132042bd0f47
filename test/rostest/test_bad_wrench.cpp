// rostest case c, wrenches (rostest_bad_wrench_zero.test,
// rostest_bad_wrench_skip.test; the node's and this test's ~stale_wrench
// come from one launch argument): arm7 at rest with one wrench input on the
// hand, expressed in the forearm link frame.
//
// Each bad case stamps its joint state 1 s after the last good wrench sample,
// far beyond wrench_max_age (0.05 s) on either side, and sends with it either
// no wrench (stale) or a wrench the node must reject (unknown or empty
// frame_id, NaN). The input then has no usable sample at that stamp:
//   "zero": the output is the no-wrench efforts (jk_rnea without fext);
//   "skip": there is no output for that stamp.
// Then a good wrench and joint state 1 s later again must give the efforts
// with the wrench (jk_rnea with jk_wrench_world), so the node kept working.
// The node holds joint states up to wrench_wait (0.1 s) for a wrench sample
// at or after their stamp, so a wrench published just before its joint state
// is always in time. Efforts within 1e-9 relative (rounding only, as in
// test_static.cpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rostest_util.h"

namespace {

constexpr double kRelTol = 1e-9;
constexpr double kGap = 1.0;  // s between a bad case and its neighbours
const std::string kFrame = "forearm";
const double kN[3] = {0.4, 0.1, -0.3}, kF[3] = {-6.0, 4.0, 12.0};

class BadWrench : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string policy;
    ASSERT_TRUE(ros::param::get("~stale_wrench", policy)) << "the .test sets ~stale_wrench";
    ASSERT_TRUE(policy == "zero" || policy == "skip") << policy;
    skip_ = policy == "skip";
    rig_.reset(new jkr::Rig);
    const std::vector<jkr::WrenchInput> inputs = jkr::wrench_inputs("/joint_kinetics");
    ASSERT_EQ(inputs.size(), 1u) << "the .test configures one wrench input";
    link_ = rig_->ref.link(inputs[0].link);
    wrenches_.reset(new jkr::Outbox<geometry_msgs::WrenchStamped>(rig_->nh, inputs[0].topic));
    ASSERT_TRUE(rig_->connect(20.0)) << "the node did not subscribe to joint_states";
    ASSERT_TRUE(wrenches_->wait_subscriber(20.0)) << "the node did not subscribe to " << inputs[0].topic;
    q_ = jkr::fixed_random(5, rig_->ref.nv(), 1.0);
    ASSERT_TRUE(jkr::send_until(rig_->efforts, 1, [] { send_good(rig_->next_stamp(0.01)); }, 20.0))
        << "no joint_efforts within 20 s";
    ready_ = true;
  }
  static void TearDownTestSuite() {
    wrenches_.reset();
    rig_.reset();
  }
  void SetUp() override { ASSERT_TRUE(ready_) << "the suite's set-up failed"; }

  static void send_good(const ros::Time &t) {
    wrenches_->publish(jkr::wrench(kFrame, t, kN, kF));
    rig_->states.publish(state(t));
  }
  static sensor_msgs::JointState state(const ros::Time &t) {
    return jkr::joint_state(rig_->ref.joints(), q_, std::vector<double>(q_.size(), 0.0), t);
  }
  static std::vector<double> efforts(bool with_wrench) {
    const jkr::Reference &ref = rig_->ref;
    const std::vector<double> zero(ref.nv(), 0.0);
    std::vector<double> fext = ref.no_wrench();
    if (with_wrench) {
      double R[9], p[3];
      ref.link_pose(q_, ref.link(kFrame), R, p);
      ref.add_wrench(link_, R, p, kN, kF, fext);
    }
    return ref.efforts(q_, zero, zero, fext);
  }

  // The bad case (bad may be null: no wrench at all), then a good sample.
  void expect_no_usable_wrench(geometry_msgs::WrenchStamped *bad, const std::string &what) {
    const size_t before = rig_->efforts.size();
    const ros::Time t = rig_->next_stamp(kGap);
    if (bad) {
      bad->header.stamp = t;
      wrenches_->publish(*bad);
    }
    rig_->states.publish(state(t));
    if (!skip_)  // "zero": the sample goes out without the wrench
      jkr::expect_next_output(rig_->efforts, before, t, rig_->ref, efforts(false), kRelTol,
                              what + " with stale_wrench zero");
    const size_t after = rig_->efforts.size();
    const ros::Time t2 = rig_->next_stamp(kGap);
    send_good(t2);
    // "skip": expect_next_output fails if anything came out for t
    jkr::expect_next_output(rig_->efforts, skip_ ? before : after, t2, rig_->ref, efforts(true),
                            kRelTol, "good sample after: " + what);
  }

  static std::unique_ptr<jkr::Rig> rig_;
  static std::unique_ptr<jkr::Outbox<geometry_msgs::WrenchStamped>> wrenches_;
  static std::vector<double> q_;
  static int link_;
  static bool skip_, ready_;
};

std::unique_ptr<jkr::Rig> BadWrench::rig_;
std::unique_ptr<jkr::Outbox<geometry_msgs::WrenchStamped>> BadWrench::wrenches_;
std::vector<double> BadWrench::q_;
int BadWrench::link_ = -1;
bool BadWrench::skip_ = false, BadWrench::ready_ = false;

TEST_F(BadWrench, GoodWrenchInLinkFrame) {
  const std::vector<double> loaded = efforts(true), unloaded = efforts(false);
  double effect = 0;
  for (size_t j = 0; j < loaded.size(); j++) effect = std::max(effect, std::fabs(loaded[j] - unloaded[j]));
  ASSERT_GT(effect, 1.0) << "the wrench must change the efforts for these tests to mean anything";
  const size_t before = rig_->efforts.size();
  const ros::Time t = rig_->next_stamp(0.01);
  send_good(t);
  jkr::expect_next_output(rig_->efforts, before, t, rig_->ref, loaded, kRelTol, "good wrench");
}

TEST_F(BadWrench, StaleWrench) { expect_no_usable_wrench(nullptr, "no wrench within wrench_max_age"); }

TEST_F(BadWrench, UnknownFrame) {
  geometry_msgs::WrenchStamped w = jkr::wrench("no_such_frame", ros::Time(), kN, kF);
  expect_no_usable_wrench(&w, "wrench in unknown frame 'no_such_frame'");
}

TEST_F(BadWrench, EmptyFrame) {
  geometry_msgs::WrenchStamped w = jkr::wrench("", ros::Time(), kN, kF);
  expect_no_usable_wrench(&w, "wrench with empty frame_id");
}

TEST_F(BadWrench, NaNForce) {
  geometry_msgs::WrenchStamped w = jkr::wrench(kFrame, ros::Time(), kN, kF);
  w.wrench.force.y = std::numeric_limits<double>::quiet_NaN();
  expect_no_usable_wrench(&w, "NaN force");
}

}  // namespace
