// rostest case (rostest_moving_base.test): the node with ~world_frame set on
// lower_limb.urdf. For every joint-state stamp the test broadcasts the pelvis
// pose world -> pelvis on /tf and a ground force on grf (in the frame
// "plate", a static transform from world, so the node must resolve it into
// world_frame, not into the moving pelvis) first, then the joint state
// (positions only).
//   1. Connection: the pose and joints at the motion's start (static), until
//      joint_efforts, base_residual, joint_kinetics and induced_accelerations
//      arrive (our subscriptions and the node's tf listener may connect late:
//      provoked, not awaited once).
//   2. Stream: 100 samples, 5 ms apart, of jkt::BaseMotion for the pelvis and
//      joints quadratic in time. Every sample gives an output; from the fifth
//      on (three positions for a velocity, three velocities for an
//      acceleration, all on the motion) base_residual and joint_efforts
//      equal jk_rnea of the floating model at the analytic q, qd, qdd.
//      Tolerance: the three-point differentiator is exact for the quadratic
//      joints and the base position but low by h^2 f''' / 3 for the rotation
//      (include/jk/filter.h); the pipeline test measures 2.4e-4 N m at
//      h = 1 ms with this motion, i.e. ~6e-3 at 5 ms, on efforts of order
//      100: 1e-3 relative to max(1, max |effort|) leaves a margin of ~10.
//      induced_accelerations (publish_induced): rows the joints, sources
//      effort:<joint> per joint, gravity, velocity, wrench:grf, base_residual,
//      each row summing to joint_kinetics' acceleration of that stamp.
//      Tolerance kInducedTol: rounding only (float64 goes over the wire
//      unchanged): the sum of the columns is M^-1 applied to the split of
//      the full tau, ~cond(M) eps of the largest entry off the acceleration
//      used; measured 7e-16 here (test_kinetics_pipeline_base: below 3e-14
//      on other states of this model), 1e-11 as there.
//   3. No pose: 5 joint states with no transform on /tf (later than the last
//      one: tf would have to extrapolate), as when the mocap system stops.
//      Each waits wrench_wait and is rejected; /diagnostics counts exactly 5
//      more "no base pose", at ERROR ("... got no output"), with as many
//      more "lost joint states (total)". (The watchdog would drop held
//      joint states as "dropped", not "no base pose": a few good samples
//      come first, so that it has not been idle.)
//   4. Recovery: the stream resumes with poses; nothing was ever published
//      for a phase-3 stamp, and phase 4 is right again from its fifth sample.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <joint_kinetics/InducedAccelerations.h>
#include <joint_kinetics/JointKinetics.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "base_motion.h"
#include "rostest_util.h"

namespace {

constexpr double kRel = 1e-3;
constexpr double kInducedTol = 1e-11;  // of max(1, largest induced entry): rounding (above)
constexpr double kStep = 0.005;  // s between stamps
constexpr int kStream = 100, kRewarm = 10, kMissing = 5, kResume = 20;
// the force plate in world (rotated 30 deg about z) and the force on the
// right foot, in the plate frame about its origin
const double kPlateYaw = 0.5236, kPlateXyz[3] = {0.3, -0.1, 0.0};
const double kGrfN[3] = {1.0, -2.0, 0.5}, kGrfF[3] = {15.0, -20.0, 250.0};

struct Floating {
  jk::ModelPtr m;
  jk_data *d;
  explicit Floating(const std::string &urdf) {
    jk::UrdfOptions o;
    o.base_joint = "floating";
    m = jk::model_from_urdf_string(urdf, o);
    d = jk_data_create(m.get());
  }
  ~Floating() { jk_data_destroy(d); }
};

class MovingBase : public ::testing::Test {
 protected:
  MovingBase()
      : ref(jkr::robot_description()), grf(rig.nh, "grf"), residual(rig.nh, "base_residual"),
        kinetics(rig.nh, "joint_kinetics"), induced(rig.nh, "induced_accelerations"), diag(rig.nh, "/diagnostics") {
    jkr::rpy_matrix(0.0, 0.0, kPlateYaw, plate_R);
    geometry_msgs::TransformStamped T;
    T.header.stamp = ros::Time::now();
    T.header.frame_id = "world";
    T.child_frame_id = "plate";
    T.transform.translation.x = kPlateXyz[0];
    T.transform.translation.y = kPlateXyz[1];
    T.transform.translation.z = kPlateXyz[2];
    T.transform.rotation.z = std::sin(kPlateYaw / 2);
    T.transform.rotation.w = std::cos(kPlateYaw / 2);
    tf_static.sendTransform(T);
  }

  // the analytic state at s seconds into the motion (s < 0: held at its start)
  void state(double s, std::vector<double> &q, std::vector<double> &qd, std::vector<double> &qdd,
             jkt::BaseMotion::State &x) const {
    s = std::max(s, 0.0);
    x = motion.at(s);
    const int nj = rig.ref.nv();
    q.assign(7 + nj, 0.0);
    qd.assign(6 + nj, 0.0);
    qdd.assign(6 + nj, 0.0);
    std::copy(x.p.begin(), x.p.end(), q.begin());
    std::copy(x.quat, x.quat + 4, q.begin() + 3);
    for (int e = 0; e < 3; e++) {
      qd[e] = x.w[e];
      qd[3 + e] = x.v[e];
      qdd[e] = x.wd[e];
      qdd[3 + e] = x.vd[e];
    }
    const std::vector<double> c = jkr::fixed_random(21, nj, 0.5);
    for (int k = 0; k < nj; k++) {
      q[7 + k] = c[k] + (0.5 - 0.1 * k) * s + (0.8 - 0.15 * k) * s * s;
      qd[6 + k] = 0.5 - 0.1 * k + 2 * (0.8 - 0.15 * k) * s;
      qdd[6 + k] = 2 * (0.8 - 0.15 * k);
    }
  }
  // Sends the sample at stamp t (motion time s): the pose on /tf unless
  // with_pose is false, then the joint state.
  void send(const ros::Time &t, double s, bool with_pose) {
    std::vector<double> q, qd, qdd;
    jkt::BaseMotion::State x;
    state(s, q, qd, qdd, x);
    if (with_pose) {
      geometry_msgs::TransformStamped T;
      T.header.stamp = t;
      T.header.frame_id = "world";
      T.child_frame_id = "pelvis";
      T.transform.translation.x = x.p[0];
      T.transform.translation.y = x.p[1];
      T.transform.translation.z = x.p[2];
      T.transform.rotation.x = x.quat[0];
      T.transform.rotation.y = x.quat[1];
      T.transform.rotation.z = x.quat[2];
      T.transform.rotation.w = x.quat[3];
      tf.sendTransform(T);
    }
    grf.publish(jkr::wrench("plate", t, kGrfN, kGrfF));
    rig.states.publish(jkr::joint_state(rig.ref.joints(), std::vector<double>(q.begin() + 7, q.end()), {}, t));
  }
  // Streams n samples from stamp t0 (motion time s0), 200 Hz wall clock, and
  // waits for the output of the last one unless with_pose is false.
  void stream(const ros::Time &t0, double s0, int n, bool with_pose) {
    ros::WallRate rate(1.0 / kStep);
    for (int i = 0; i < n; i++) {
      send(t0 + ros::Duration(i * kStep), s0 + i * kStep, with_pose);
      rate.sleep();
    }
    if (with_pose) {
      ASSERT_GE(rig.efforts.wait_stamp(t0 + ros::Duration((n - 1) * kStep), 10.0), 0)
          << "no joint_efforts for the last sample";
      ASSERT_GE(residual.wait_stamp(t0 + ros::Duration((n - 1) * kStep), 10.0), 0)
          << "no base_residual for the last sample";
      ASSERT_GE(kinetics.wait_stamp(t0 + ros::Duration((n - 1) * kStep), 10.0), 0)
          << "no joint_kinetics for the last sample";
      ASSERT_GE(induced.wait_stamp(t0 + ros::Duration((n - 1) * kStep), 10.0), 0)
          << "no induced_accelerations for the last sample";
    }
  }
  // Checks the outputs for samples `from`..n-1 of a stream from t0 / s0.
  void check(const ros::Time &t0, double s0, int from, int n, const std::string &what) {
    const std::vector<sensor_msgs::JointState> eff = rig.efforts.messages();
    const std::vector<geometry_msgs::WrenchStamped> res = residual.messages();
    const std::vector<joint_kinetics::JointKinetics> kin = kinetics.messages();
    const std::vector<joint_kinetics::InducedAccelerations> ind = induced.messages();
    std::vector<double> q, qd, qdd, tau(ref.m->nv);
    jkt::BaseMotion::State x;
    int compared = 0;
    for (int i = from; i < n; i++) {
      const ros::Time t = t0 + ros::Duration(i * kStep);
      const auto e = std::find_if(eff.begin(), eff.end(), [&](const sensor_msgs::JointState &m) {
        return m.header.stamp == t;
      });
      const auto r = std::find_if(res.begin(), res.end(), [&](const geometry_msgs::WrenchStamped &m) {
        return m.header.stamp == t;
      });
      ASSERT_TRUE(e != eff.end() && r != res.end()) << what << ": no output for sample " << i;
      state(s0 + i * kStep, q, qd, qdd, x);
      // the plate force: R f at the plate origin plus the free moment R n (world)
      std::vector<double> fext(6 * ref.m->nbody, 0.0);
      double fw[3], nw[3];
      for (int a = 0; a < 3; a++) {
        fw[a] = plate_R[3 * a] * kGrfF[0] + plate_R[3 * a + 1] * kGrfF[1] + plate_R[3 * a + 2] * kGrfF[2];
        nw[a] = plate_R[3 * a] * kGrfN[0] + plate_R[3 * a + 1] * kGrfN[1] + plate_R[3 * a + 2] * kGrfN[2];
      }
      const int foot = ref.m->link_body[jk::link_index(*ref.m, "foot_r")];
      ASSERT_EQ(jk_kinematics(ref.m.get(), ref.d, q.data()), JK_OK);
      ASSERT_EQ(jk_wrench_world(ref.m.get(), ref.d, foot, fw, kPlateXyz, nw, &fext[6 * foot]), JK_OK);
      ASSERT_EQ(jk_rnea(ref.m.get(), ref.d, q.data(), qd.data(), qdd.data(), fext.data(), tau.data()), JK_OK);
      const std::vector<double> joints(tau.begin() + 6, tau.end());
      jkr::expect_efforts(*e, rig.ref, joints, kRel, what + " sample " + std::to_string(i));
      double scale = 1.0;
      for (int c = 0; c < 6; c++) scale = std::max(scale, std::abs(tau[c]));
      double got[6];
      jk::wrench_from_msg(r->wrench, got);
      for (int c = 0; c < 6; c++) EXPECT_NEAR(got[c], tau[c], kRel * scale) << what << " sample " << i << " " << c;
      EXPECT_EQ(r->header.frame_id, "pelvis");
      const auto k = std::find_if(kin.begin(), kin.end(), [&](const joint_kinetics::JointKinetics &m) {
        return m.header.stamp == t;
      });
      const auto a = std::find_if(ind.begin(), ind.end(), [&](const joint_kinetics::InducedAccelerations &m) {
        return m.header.stamp == t;
      });
      ASSERT_TRUE(k != kin.end() && a != ind.end()) << what << ": no joint_kinetics or induced for sample " << i;
      expect_induced(*a, *k, what + " sample " + std::to_string(i));
      compared++;
    }
    EXPECT_EQ(compared, n - from);
  }
  // Rows the joints; sources effort:<joint> per joint, gravity, velocity,
  // wrench:grf, base_residual; each row sums to the acceleration used.
  void expect_induced(const joint_kinetics::InducedAccelerations &a, const joint_kinetics::JointKinetics &k,
                      const std::string &what) const {
    const std::vector<std::string> &joints = rig.ref.joints();
    const size_t nj = joints.size(), ns = nj + 4;
    EXPECT_EQ(a.name, joints) << what;
    ASSERT_EQ(a.source.size(), ns) << what;
    for (size_t j = 0; j < nj; j++) EXPECT_EQ(a.source[j], "effort:" + joints[j]) << what;
    const std::vector<std::string> tail(a.source.end() - 4, a.source.end());
    EXPECT_EQ(tail, (std::vector<std::string>{"gravity", "velocity", "wrench:grf", "base_residual"})) << what;
    ASSERT_EQ(a.acceleration.size(), nj * ns) << what;
    ASSERT_EQ(k.acceleration.size(), nj) << what;
    double biggest = 1.0;
    for (double x : a.acceleration) biggest = std::max(biggest, std::abs(x));
    for (size_t i = 0; i < nj; i++) {
      double sum = 0.0;
      for (size_t s = 0; s < ns; s++) sum += a.acceleration[i * ns + s];
      EXPECT_NEAR(sum, k.acceleration[i], kInducedTol * biggest) << what << " " << joints[i];
    }
  }
  // "count: no base pose" of the node's status in a diagnostics message (-1: no status)
  static long no_pose_count(const diagnostic_msgs::DiagnosticArray &a) {
    const diagnostic_msgs::DiagnosticStatus *s = jkr::kinetics_status(a);
    return s ? std::atol(jkr::status_value(*s, "count: no base pose").c_str()) : -1;
  }
  // the count in a diagnostics message the node published after this call
  long fresh_no_pose_count() {
    long n = -1;
    for (int k = 0; k < 2; k++) {  // the second one surely was published after the call
      const size_t had = diag.size();
      EXPECT_TRUE(diag.wait_more_than(had, 10.0)) << "no /diagnostics";
      n = no_pose_count(diag.messages().back());
    }
    return n;
  }

  jkr::Rig rig;
  Floating ref;
  jkt::BaseMotion motion;
  double plate_R[9];
  tf2_ros::TransformBroadcaster tf;
  tf2_ros::StaticTransformBroadcaster tf_static;
  jkr::Outbox<geometry_msgs::WrenchStamped> grf;
  jkr::Inbox<geometry_msgs::WrenchStamped> residual;
  jkr::Inbox<joint_kinetics::JointKinetics> kinetics;
  jkr::Inbox<joint_kinetics::InducedAccelerations> induced;
  jkr::Inbox<diagnostic_msgs::DiagnosticArray> diag;
};

TEST_F(MovingBase, ResidualAndEffortsFromTfPoseAndNoPoseRejected) {
  bool induced_on = false;
  ASSERT_TRUE(ros::param::get("/joint_kinetics/publish_induced", induced_on) && induced_on)
      << "the .test sets publish_induced";
  char name[64];
  for (int k = 0; k < rig.ref.nv(); k++) {
    ASSERT_EQ(jk_model_dof_name(ref.m.get(), 6 + k, name, sizeof name), JK_OK);
    ASSERT_EQ(rig.ref.joints()[k], name) << "the floating model's joints follow the base, in the same order";
  }
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";
  ASSERT_TRUE(grf.wait_subscriber(20.0)) << "the node did not subscribe to grf";
  // 1. connection
  auto still = [&] { send(rig.next_stamp(kStep), -1.0, true); };
  ASSERT_TRUE(jkr::send_until(rig.efforts, 1, still, 20.0)) << "no joint_efforts within 20 s";
  ASSERT_TRUE(jkr::send_until(residual, 1, still, 20.0)) << "no base_residual within 20 s";
  ASSERT_TRUE(jkr::send_until(kinetics, 1, still, 20.0)) << "no joint_kinetics within 20 s";
  ASSERT_TRUE(jkr::send_until(induced, 1, still, 20.0)) << "no induced_accelerations within 20 s";

  // 2. stream
  const ros::Time t0 = rig.next_stamp(kStep);
  stream(t0, 0.0, kStream, true);
  check(t0, 0.0, 4, kStream, "stream");

  // 3. no pose on tf. The count so far (the connection phase may have had
  // rejections); then a few good samples, so that the watchdog, which would
  // drop held joint states, does not trip while phase 3 waits
  const long before = fresh_no_pose_count();
  ASSERT_GE(before, 0) << "no kinetics status in /diagnostics";
  const ros::Time t2 = t0 + ros::Duration(kStream * kStep);
  stream(t2, kStream * kStep, kRewarm, true);
  const ros::Time t3 = t2 + ros::Duration(kRewarm * kStep);
  const double s3 = (kStream + kRewarm) * kStep;
  stream(t3, s3, kMissing, false);
  auto counted = [&](const std::vector<diagnostic_msgs::DiagnosticArray> &v) {
    return !v.empty() && no_pose_count(v.back()) >= before + kMissing;
  };
  ASSERT_TRUE(diag.wait(counted, 15.0)) << "/diagnostics did not count " << kMissing << " more 'no base pose'";
  const diagnostic_msgs::DiagnosticArray last = diag.messages().back();
  EXPECT_EQ(no_pose_count(last), before + kMissing);
  EXPECT_EQ(std::atol(jkr::status_value(*jkr::kinetics_status(last), "base pose rejections (total)").c_str()),
            before + kMissing);
  EXPECT_EQ(jkr::kinetics_status(last)->level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_NE(jkr::kinetics_status(last)->message.find("got no output"), std::string::npos)
      << jkr::kinetics_status(last)->message;
  EXPECT_GE(std::atol(jkr::status_value(*jkr::kinetics_status(last), "lost joint states (total)").c_str()),
            before + kMissing);
  // the warning's text, as /diagnostics reports the last problem
  const std::string problem = jkr::status_value(*jkr::kinetics_status(last), "last problem");
  EXPECT_NE(problem.find("no pose of root link 'pelvis' in world_frame 'world' (tf: "), std::string::npos) << problem;

  // 4. recovery
  const ros::Time t4 = t3 + ros::Duration(kMissing * kStep);
  const double s4 = s3 + kMissing * kStep;
  stream(t4, s4, kResume, true);
  check(t4, s4, 4, kResume, "resumed");
  std::set<ros::Time> missing;
  for (int i = 0; i < kMissing; i++) missing.insert(t3 + ros::Duration(i * kStep));
  for (const auto &m : rig.efforts.messages()) {
    EXPECT_EQ(missing.count(m.header.stamp), 0u) << "joint_efforts for a joint state without pose";
    EXPECT_TRUE(jkr::finite(m));
  }
  for (const auto &m : residual.messages())
    EXPECT_EQ(missing.count(m.header.stamp), 0u) << "base_residual for a joint state without pose";
}

}  // namespace
