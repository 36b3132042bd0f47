// rostest case c, joint states (rostest_bad_joint_states.test): each TEST
// sends one bad JointState, then a good one, and checks that
//   - no output appeared for the bad message (the node publishes in order on
//     one connection, so once the good message's output has arrived, any
//     output for the bad one would already be here),
//   - the good message's efforts are right (jk_rnea at its pose) and
//   - nothing non-finite was ever published.
// Good messages hold a pose (velocity 0, so the acceleration is 0 whatever
// the node's timing restarts do) that changes from message to message, so a
// stale output cannot pass for a fresh one. Efforts within 1e-9 relative: the
// node runs the same recursions as jk_rnea (rounding only).
// Stamps advance 10 ms per message; a rejected message leaves a gap, which the
// node may treat as a timing break (restart from rest): harmless at rest.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rostest_util.h"

namespace {

constexpr double kRelTol = 1e-9;
constexpr double kStep = 0.01;  // s between stamps

class BadJointStates : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_.reset(new jkr::Rig);
    ASSERT_TRUE(rig_->connect(20.0)) << "the node did not subscribe to joint_states";
    ASSERT_TRUE(jkr::send_until(rig_->efforts, 1, [] { rig_->states.publish(good(next())); }, 20.0))
        << "no joint_efforts within 20 s";
    ready_ = true;
  }
  static void TearDownTestSuite() { rig_.reset(); }
  void SetUp() override { ASSERT_TRUE(ready_) << "the suite's set-up failed"; }

  static ros::Time next() { return rig_->next_stamp(kStep); }
  // the pose of the good message stamped t
  static std::vector<double> pose(const ros::Time &t) {
    std::vector<double> q = jkr::fixed_random(3, rig_->ref.nv(), 1.0);
    const double s = t.toSec();
    for (size_t j = 0; j < q.size(); j++) q[j] += 0.3 * std::sin(7.0 * s + j);
    return q;
  }
  // a good message: every joint, model order, at rest
  static sensor_msgs::JointState good(const ros::Time &t) {
    return jkr::joint_state(rig_->ref.joints(), pose(t), std::vector<double>(rig_->ref.nv(), 0.0), t);
  }

  // Publishes msg (which must be used) and checks its output is the next one.
  void expect_used(const sensor_msgs::JointState &msg, size_t before, const std::string &what) {
    rig_->states.publish(msg);
    const std::vector<double> zero(rig_->ref.nv(), 0.0);
    jkr::expect_next_output(rig_->efforts, before, msg.header.stamp, rig_->ref,
                            rig_->ref.efforts(pose(msg.header.stamp), zero, zero), kRelTol, what);
  }
  // Publishes bad (unless null), then a good message, whose output must be the
  // next one and right. Returns the good message's stamp.
  ros::Time expect_rejected(const sensor_msgs::JointState *bad, const std::string &what) {
    const size_t before = rig_->efforts.size();
    if (bad) rig_->states.publish(*bad);
    const sensor_msgs::JointState msg = good(next());
    expect_used(msg, before, "good message after: " + what);
    return msg.header.stamp;
  }

  static std::unique_ptr<jkr::Rig> rig_;
  static bool ready_;
};

std::unique_ptr<jkr::Rig> BadJointStates::rig_;
bool BadJointStates::ready_ = false;

TEST_F(BadJointStates, GoodMessagesGiveCorrectEfforts) { expect_rejected(nullptr, "nothing"); }

TEST_F(BadJointStates, NamePositionLengthMismatch) {
  sensor_msgs::JointState m = good(next());
  m.position.pop_back();
  expect_rejected(&m, "7 names, 6 positions");
}

TEST_F(BadJointStates, EmptyPosition) {
  sensor_msgs::JointState m = good(next());
  m.position.clear();
  expect_rejected(&m, "empty position");
}

TEST_F(BadJointStates, MissingJoint) {
  sensor_msgs::JointState m = good(next());
  m.name.pop_back();
  m.position.pop_back();
  m.velocity.pop_back();
  expect_rejected(&m, "last joint missing");
}

TEST_F(BadJointStates, DuplicateName) {
  // every joint present, and joint 2 a second time with another value
  sensor_msgs::JointState m = good(next());
  m.name.push_back(m.name[2]);
  m.position.push_back(m.position[2] + 0.5);
  m.velocity.push_back(0.0);
  expect_rejected(&m, "duplicate joint name");
}

TEST_F(BadJointStates, NaNPosition) {
  sensor_msgs::JointState m = good(next());
  m.position[3] = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(&m, "NaN position");
}

TEST_F(BadJointStates, InfPosition) {
  sensor_msgs::JointState m = good(next());
  m.position[1] = -std::numeric_limits<double>::infinity();
  expect_rejected(&m, "-Inf position");
}

TEST_F(BadJointStates, ZeroStamp) {
  sensor_msgs::JointState m = good(ros::Time(0));
  expect_rejected(&m, "zero stamp");
}

TEST_F(BadJointStates, OutOfOrderStamp) {
  const ros::Time last = expect_rejected(nullptr, "nothing");
  sensor_msgs::JointState m = good(last - ros::Duration(0.005));
  expect_rejected(&m, "stamp 5 ms before the previous one");
}

TEST_F(BadJointStates, DuplicateStamp) {
  const ros::Time last = expect_rejected(nullptr, "nothing");
  sensor_msgs::JointState m = good(last);
  m.position[0] += 0.25;  // another pose at the same time
  expect_rejected(&m, "duplicate stamp");
}

// Not rejections: names the URDF lacks are ignored, and order is free.
TEST_F(BadJointStates, ExtraNameIgnored) {
  sensor_msgs::JointState m = good(next());
  m.name.insert(m.name.begin() + 1, "not_a_urdf_joint");
  m.position.insert(m.position.begin() + 1, 123.0);
  m.velocity.insert(m.velocity.begin() + 1, 4.0);
  expect_used(m, rig_->efforts.size(), "extra name");
  expect_rejected(nullptr, "extra name");
}

TEST_F(BadJointStates, ReversedOrderResolvedByName) {
  sensor_msgs::JointState m = good(next());
  std::reverse(m.name.begin(), m.name.end());
  std::reverse(m.position.begin(), m.position.end());
  std::reverse(m.velocity.begin(), m.velocity.end());
  expect_used(m, rig_->efforts.size(), "reversed name order");
  expect_rejected(nullptr, "reversed name order");
}

}  // namespace
