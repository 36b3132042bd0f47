// rostest case a (rostest_static.test): a static pose of arm7 with two
// external wrenches, one expressed in a URDF link frame (resolved by the node
// with the model's kinematics) and one in a tf2 frame published as a static
// transform (a force plate). The published efforts must equal both
//   - the C core's: jk_rnea with the wrenches mapped by jk_wrench_world, and
//   - Orocos KDL's: TreeIdSolver_RNE with the wrenches moved onto their
//     segments by KDL's own forward kinematics and Frame * Wrench,
// within 1e-9 relative. The node does the same double-precision recursions
// as the core (and KDL in another order), so the difference is rounding
// (~1e-15 of the largest term, see test/test_rnea.cpp); a wrong frame, point
// or sign shows up at O(1).
//
// The node runs with stale_wrench "skip" and a huge wrench_max_age: until
// both wrench inputs have a usable sample (the tf frame needs /tf_static to
// have arrived) it publishes nothing, so every output it does publish must
// carry both wrenches, and the test checks every one.
// rostest_late_plate_tf.test runs the second case (the transform arrives
// after the plate's first wrenches) against a node of its own, whose joint
// states may wait for their wrenches.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <tf2_ros/static_transform_broadcaster.h>

#include "kdl_model.h"
#include "rostest_util.h"

namespace {

constexpr double kRelTol = 1e-9;
constexpr size_t kOutputs = 5;  // outputs checked

// the wrenches as the sensors report them: [n; f] in their frame about its origin
const double kToolN[3] = {0.3, -0.7, 0.2}, kToolF[3] = {5.0, -3.0, 8.0};
const double kPlateN[3] = {1.5, -2.0, 0.5}, kPlateF[3] = {10.0, 20.0, 150.0};
const std::string kToolFrame = "forearm";  // a URDF link other than the loaded one
const std::string kPlateFrame = "force_plate";
// the plate's pose in the root link frame
const double kPlateRpy[3] = {0.1, -0.2, 0.7}, kPlateXyz[3] = {0.4, -0.2, -0.9};

geometry_msgs::TransformStamped plate_transform(const std::string &root) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now();
  t.header.frame_id = root;
  t.child_frame_id = kPlateFrame;
  t.transform.translation.x = kPlateXyz[0];
  t.transform.translation.y = kPlateXyz[1];
  t.transform.translation.z = kPlateXyz[2];
  KDL::Rotation::RPY(kPlateRpy[0], kPlateRpy[1], kPlateRpy[2])
      .GetQuaternion(t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                     t.transform.rotation.w);
  return t;
}

// KDL's efforts, in our velocity-coordinate order.
std::vector<double> kdl_efforts(const jk::KdlModel &km, const std::vector<double> &q,
                                const std::string &tool_link, const std::string &plate_link) {
  KDL::JntArray kq = km.to_tree(q.data()), zero(km.nj()), tau(km.nj());
  KDL::TreeFkSolverPos_recursive fk(km.tree());
  KDL::Frame tool_frame, tool_link_frame, plate_link_frame;
  EXPECT_GE(fk.JntToCart(kq, tool_frame, kToolFrame), 0);
  EXPECT_GE(fk.JntToCart(kq, tool_link_frame, tool_link), 0);
  EXPECT_GE(fk.JntToCart(kq, plate_link_frame, plate_link), 0);
  const KDL::Frame plate(KDL::Rotation::RPY(kPlateRpy[0], kPlateRpy[1], kPlateRpy[2]),
                         KDL::Vector(kPlateXyz[0], kPlateXyz[1], kPlateXyz[2]));
  // Frame * Wrench re-expresses a wrench in the parent frame about its origin
  const KDL::Wrench tool(KDL::Vector(kToolF[0], kToolF[1], kToolF[2]),
                         KDL::Vector(kToolN[0], kToolN[1], kToolN[2]));
  const KDL::Wrench plate_w(KDL::Vector(kPlateF[0], kPlateF[1], kPlateF[2]),
                            KDL::Vector(kPlateN[0], kPlateN[1], kPlateN[2]));
  KDL::WrenchMap wrenches;
  wrenches[tool_link] = tool_link_frame.Inverse() * (tool_frame * tool);
  wrenches[plate_link] = plate_link_frame.Inverse() * (plate * plate_w);
  const jk_model *m = km.model();
  KDL::TreeIdSolver_RNE solver(km.tree(), KDL::Vector(m->gravity[0], m->gravity[1], m->gravity[2]));
  EXPECT_GE(solver.CartToJnt(kq, zero, zero, wrenches, tau), 0);
  std::vector<double> out(m->nv);
  km.from_tree(tau, out.data());
  return out;
}

// The node's two wrench inputs, the pose, both references and the
// publishers, shared by the cases below.
struct TwoWrenches {
  TwoWrenches()
      : inputs(jkr::wrench_inputs("/joint_kinetics")), q(jkr::fixed_random(7, rig.ref.nv(), 1.2)),
        zero(rig.ref.nv(), 0.0) {
    const jkr::Reference &ref = rig.ref;
    if (inputs.size() != 2) return;  // checked by start()
    const jkr::WrenchInput &tool = inputs[0], &plate = inputs[1];
    // reference 1: the C core
    std::vector<double> fext = ref.no_wrench();
    double R[9], p[3];
    ref.link_pose(q, ref.link(kToolFrame), R, p);
    ref.add_wrench(ref.link(tool.link), R, p, kToolN, kToolF, fext);
    jkr::rpy_matrix(kPlateRpy[0], kPlateRpy[1], kPlateRpy[2], R);
    ref.add_wrench(ref.link(plate.link), R, kPlateXyz, kPlateN, kPlateF, fext);
    core = ref.efforts(q, zero, zero, fext);
    unloaded = ref.efforts(q, zero, zero);
    // reference 2: KDL
    jk::KdlModel km(ref.model(), jk::kdl_tree_from_urdf_string(jkr::robot_description()));
    kdl = kdl_efforts(km, q, tool.link, plate.link);
    tool_pub.reset(new jkr::Outbox<geometry_msgs::WrenchStamped>(rig.nh, tool.topic));
    plate_pub.reset(new jkr::Outbox<geometry_msgs::WrenchStamped>(rig.nh, plate.topic));
  }
  // The references agree and the wrenches matter; the node has subscribed.
  void start() {
    ASSERT_EQ(inputs.size(), 2u) << "the launch file configures two wrench inputs";
    double wrench_effect = 0;
    for (int j = 0; j < rig.ref.nv(); j++) {
      EXPECT_NEAR(core[j], kdl[j], kRelTol * std::max(1.0, std::fabs(kdl[j]))) << rig.ref.joints()[j];
      wrench_effect = std::max(wrench_effect, std::fabs(core[j] - unloaded[j]));
    }
    ASSERT_GT(wrench_effect, 1.0) << "the wrenches must change the efforts for this test to mean anything";
    ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
    ASSERT_TRUE(tool_pub->wait_subscriber(20.0)) << "the node did not subscribe to " << inputs[0].topic;
    ASSERT_TRUE(plate_pub->wait_subscriber(20.0)) << "the node did not subscribe to " << inputs[1].topic;
  }
  // One sample at 100 Hz stamps: the wrenches carry the joint state's stamp
  // and go first. Returns the stamp.
  ros::Time send() {
    const ros::Time t = rig.next_stamp(0.01);
    tool_pub->publish(jkr::wrench(kToolFrame, t, kToolN, kToolF));
    plate_pub->publish(jkr::wrench(kPlateFrame, t, kPlateN, kPlateF));
    rig.states.publish(jkr::joint_state(rig.ref.joints(), q, zero, t));
    return t;
  }
  // Every output so far carries both wrenches: equal to both references.
  void expect_outputs() {
    const std::vector<sensor_msgs::JointState> out = rig.efforts.messages();
    for (size_t i = 0; i < out.size(); i++) {
      const std::string what = "output " + std::to_string(i);
      jkr::expect_efforts(out[i], rig.ref, core, kRelTol, what + " vs C core");
      jkr::expect_efforts(out[i], rig.ref, kdl, kRelTol, what + " vs KDL");
      ASSERT_EQ(out[i].position.size(), q.size()) << what;
      ASSERT_EQ(out[i].velocity.size(), q.size()) << what;
      for (size_t j = 0; j < q.size(); j++) {
        EXPECT_EQ(out[i].position[j], q[j]) << what << ": position echo of " << out[i].name[j];
        EXPECT_EQ(out[i].velocity[j], 0.0) << what << ": velocity of " << out[i].name[j];
      }
    }
  }

  jkr::Rig rig;
  std::vector<jkr::WrenchInput> inputs;
  std::vector<double> q, zero, core, unloaded, kdl;
  std::unique_ptr<jkr::Outbox<geometry_msgs::WrenchStamped>> tool_pub, plate_pub;
};

TEST(StaticPose, TwoWrenchesMatchCoreAndKdl) {
  TwoWrenches c;
  // the force plate's pose, latched on /tf_static before any wrench is sent
  tf2_ros::StaticTransformBroadcaster tf_static;
  tf_static.sendTransform(plate_transform(c.rig.ref.root_link()));
  ASSERT_NO_FATAL_FAILURE(c.start());
  ASSERT_TRUE(jkr::send_until(c.rig.efforts, kOutputs, [&] { c.send(); }, 20.0))
      << "too few joint_efforts within 20 s";
  c.expect_outputs();
}

// The force plate's static transform appears only after its first wrenches
// (a plate driver that starts before the calibration's broadcaster). Those
// wrenches wait in the node until tf can place them, and the joint states of
// that time wait for them (this case's launch file: wrench_wait 10 s): once
// /tf_static has the plate, every joint state is answered, the early ones
// included, each output carrying both wrenches; nothing is refused or stale.
TEST(LatePlateTransform, EarlyWrenchesWaitForTheTransform) {
  TwoWrenches c;
  ASSERT_NO_FATAL_FAILURE(c.start());
  jkr::Inbox<diagnostic_msgs::DiagnosticArray> diag(c.rig.nh, "/diagnostics");
  constexpr size_t kEarly = 20;
  std::vector<ros::Time> early;
  for (size_t i = 0; i < kEarly; i++) early.push_back(c.send());
  ros::WallDuration(1.0).sleep();
  EXPECT_EQ(c.rig.efforts.size(), 0u) << "joint states answered before the plate's wrenches could be placed";

  tf2_ros::StaticTransformBroadcaster tf_static;
  tf_static.sendTransform(plate_transform(c.rig.ref.root_link()));
  ASSERT_TRUE(jkr::send_until(c.rig.efforts, kEarly + kOutputs, [&] { c.send(); }, 20.0))
      << "too few joint_efforts within 20 s of the plate's transform";
  const std::vector<sensor_msgs::JointState> out = c.rig.efforts.messages();
  for (size_t i = 0; i < kEarly; i++) EXPECT_EQ(out[i].header.stamp, early[i]) << "early joint state " << i;
  c.expect_outputs();
  // the node's own counts, in a /diagnostics message after the outputs
  // (paced by the watchdog's timer: a quarter of its 20 s in this case)
  auto count = [](const diagnostic_msgs::DiagnosticArray &a, const std::string &key) {
    const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(a);
    return s ? std::atol(jkr::status_value(*s, key).c_str()) : -1L;
  };
  const size_t seen = diag.size();
  long outputs = -1;
  EXPECT_TRUE(diag.wait(
      [&](const std::vector<diagnostic_msgs::DiagnosticArray> &v) {
        if (v.size() <= seen) return false;
        outputs = count(v.back(), "outputs (total)");
        return outputs >= static_cast<long>(out.size());
      },
      15.0))
      << "no /diagnostics counting the outputs: last " << outputs;
  const diagnostic_msgs::DiagnosticArray last = diag.messages().back();
  EXPECT_EQ(count(last, "count: unknown frame_id"), 0);
  EXPECT_EQ(count(last, c.inputs[1].topic + " stale samples (total)"), 0);
  EXPECT_EQ(count(last, "lost joint states (total)"), 0);
}

}  // namespace
