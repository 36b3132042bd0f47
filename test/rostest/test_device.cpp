// rostest case (rostest_device.test): biological = total - device over ROS.
// A static arm7 pose with constant measured velocities (so the accelerations
// are 0 and the total effort is jk_rnea(q, qd, 0), and the powers are not
// trivially 0). The device drives elbow_flexion and wrist_flexion:
//   - node /joint_kinetics reads device_efforts (sent just before each joint
//     state with the same stamp; it names a joint the device does not drive,
//     which is ignored);
//   - node /from_js/joint_kinetics reads the joint states' effort field.
// For every stamp both nodes publish: joint_efforts against the C core (1e-9
// of the largest effort: rounding, as test_static); biological_efforts =
// joint_efforts - device at the driven joints and = joint_efforts elsewhere
// (1e-12 N m: one subtraction), with the same names, positions, velocities
// and stamp; biological_powers = biological effort x velocity (1e-12 W).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <joint_kinetics/JointPowers.h>

#include "rostest_util.h"

namespace {

constexpr double kRel = 1e-9, kAbs = 1e-12;
constexpr size_t kOutputs = 5, kMore = 10;

struct Node {
  Node(ros::NodeHandle &nh, const std::string &ns)
      : efforts(nh, ns + "joint_efforts"), bio(nh, ns + "biological_efforts"), powers(nh, ns + "biological_powers") {}
  jkr::Inbox<sensor_msgs::JointState> efforts, bio;
  jkr::Inbox<joint_kinetics::JointPowers> powers;
};

template <class M>
const M *at_stamp(const std::vector<M> &v, const ros::Time &t) {
  for (const M &m : v)
    if (m.header.stamp == t) return &m;
  return nullptr;
}

TEST(Device, BiologicalIsTotalMinusDevice) {
  jkr::Rig rig;
  const jkr::Reference &ref = rig.ref;
  const std::vector<std::string> &joints = ref.joints();
  const std::vector<double> q = jkr::fixed_random(3, ref.nv(), 1.0), qd = jkr::fixed_random(4, ref.nv(), 0.5),
                            zero(ref.nv(), 0.0);
  const std::vector<double> total = ref.efforts(q, qd, zero);
  // the device's efforts by joint (N m); the joint states carry the same in
  // their effort field (0 for the joints it does not drive)
  std::vector<double> device(ref.nv(), 0.0);
  for (int j = 0; j < ref.nv(); j++) {
    if (joints[j] == "elbow_flexion") device[j] = 2.5;
    if (joints[j] == "wrist_flexion") device[j] = -1.25;
  }
  Node topic(rig.nh, ""), from_js(rig.nh, "from_js/");
  jkr::Outbox<sensor_msgs::JointState> device_pub(rig.nh, "device_efforts");
  ASSERT_TRUE(rig.connect(20.0)) << "no node subscribed to joint_states";
  ASSERT_TRUE(device_pub.wait_subscriber(20.0)) << "the node did not subscribe to device_efforts";

  auto send = [&] {
    const ros::Time t = rig.next_stamp(0.01);
    sensor_msgs::JointState d;
    d.header.stamp = t;
    d.name = {"wrist_flexion", "shoulder_flexion", "elbow_flexion"};
    for (const std::string &n : d.name)
      d.effort.push_back(n == "shoulder_flexion" ? 99.0 : device[std::find(joints.begin(), joints.end(), n) - joints.begin()]);
    device_pub.publish(d);
    sensor_msgs::JointState js = jkr::joint_state(joints, q, qd, t);
    js.effort = device;
    rig.states.publish(js);
  };
  // both nodes' outputs: provoked until each has delivered, then kMore
  // samples that both must answer on all three topics
  ASSERT_TRUE(jkr::send_until(topic.powers, kOutputs, send, 20.0)) << "too few biological_powers within 20 s";
  ASSERT_TRUE(jkr::send_until(from_js.powers, kOutputs, send, 20.0)) << "too few from_js biological_powers";
  ros::WallRate rate(100.0);
  for (size_t i = 0; i < kMore; i++) {
    send();
    rate.sleep();
  }
  const ros::Time last = rig.next_stamp(0.0);

  for (Node *node : {&topic, &from_js}) {
    const std::string which = node == &topic ? "device_efforts topic" : "joint_states effort";
    ASSERT_GE(node->efforts.wait_stamp(last, 10.0), 0) << which << ": no joint_efforts for the last stamp";
    ASSERT_GE(node->bio.wait_stamp(last, 5.0), 0) << which << ": no biological_efforts for the last stamp";
    ASSERT_GE(node->powers.wait_stamp(last, 5.0), 0) << which << ": no biological_powers for the last stamp";
    const auto efforts = node->efforts.messages();
    const auto bio = node->bio.messages();
    const auto powers = node->powers.messages();
    // our three subscriptions connected at different times: compared from
    // the first stamp all three have (from then on none misses one: one
    // connection each, in order)
    const ros::Time common =
        std::max({efforts.front().header.stamp, bio.front().header.stamp, powers.front().header.stamp});
    size_t checked = 0;
    for (const sensor_msgs::JointState &b : bio) {
      if (b.header.stamp < common) continue;
      const std::string what = which + " at " + std::to_string(b.header.stamp.toSec());
      const sensor_msgs::JointState *e = at_stamp(efforts, b.header.stamp);
      const joint_kinetics::JointPowers *p = at_stamp(powers, b.header.stamp);
      ASSERT_NE(e, nullptr) << what << ": no joint_efforts";
      ASSERT_NE(p, nullptr) << what << ": no biological_powers";
      jkr::expect_efforts(*e, ref, total, kRel, what + " joint_efforts vs C core");
      ASSERT_EQ(b.name, joints) << what;
      ASSERT_EQ(p->name, joints) << what;
      EXPECT_EQ(b.position, e->position) << what;
      EXPECT_EQ(b.velocity, e->velocity) << what;
      ASSERT_EQ(b.effort.size(), joints.size()) << what;
      ASSERT_EQ(p->power.size(), joints.size()) << what;
      for (size_t j = 0; j < joints.size(); j++) {
        EXPECT_NEAR(b.effort[j], e->effort[j] - device[j], kAbs) << what << ": " << joints[j];
        EXPECT_NEAR(p->power[j], b.effort[j] * b.velocity[j], kAbs) << what << ": " << joints[j];
      }
      checked++;
    }
    // and no biological_powers without its biological_efforts
    for (const joint_kinetics::JointPowers &p : powers) {
      if (p.header.stamp < common) continue;
      EXPECT_NE(at_stamp(bio, p.header.stamp), nullptr)
          << which << ": biological_powers at " << p.header.stamp << " without biological_efforts";
    }
    EXPECT_GE(checked, kMore) << which;
  }
}

}  // namespace
