// KineticsPipeline with a moving base (PipelineConfig::world_frame): the root
// pose from a BasePoseSource, differentiated into the core's floating-joint
// velocities and accelerations, and the base residual. Checked against
//   - Newton-Euler of one rigid body worked out by hand (no core dynamics),
//   - static equilibrium of the whole lower limb (residual 0 when a ground
//     force balances gravity through the centre of mass, -m g without it),
//   - the core's jk_rnea on the analytic q, qd, qdd of a moving stream,
//   - the induced accelerations (with the base_residual source) against the
//     articulated-body algorithm source by source, summing to the
//     acceleration used, gravity inducing none, the residual's ~0 standing,
// plus bad and missing poses, waiting for a pose, sign flips of the
// quaternion, restarts, and (built with JK_COUNT_ALLOC) no heap allocation.
// Built into the same programs as test_kinetics_pipeline.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "base_motion.h"
#include "joint_kinetics/wrench_msg.h"
#include "kinetics_pipeline.h"

#ifdef JK_COUNT_ALLOC
// the counting allocator lives in test_kinetics_pipeline.cpp (one per program)
void jk_test_count_start();
long jk_test_count_stop();
#endif

namespace {

using jk::Reason;
using jkt::V3;
using jkt::BaseMotion;
using jkt::add;
using jkt::sub;
using jkt::scale;
using jkt::cross;
using jkt::mul;
using jkt::mulT;

// The test's own quaternion is the rotation it claims to be (the package's
// one conversion, include/jk/model.h).
TEST(MovingBase, MotionHelperIsConsistent) {
  const BaseMotion::State x = BaseMotion().at(0.13);
  double R[9];
  jk_quat_to_rot(R, x.quat);
  for (int i = 0; i < 9; i++) EXPECT_NEAR(R[i], x.R[i], 1e-15) << i;
}

// A pose source for the tests: the analytic motion at the stamp, or a fixed
// pose, or nothing. No allocation (the no-allocation proof calls it).
struct TestBase : jk::BasePoseSource {
  BaseMotion motion;
  ros::Time t0;
  bool available = true;
  bool fixed = false;
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};  // used when fixed: x y z qx qy qz qw
  long calls = 0;
  bool base_pose(const ros::Time &t, double p[3], double quat[4], char *why, size_t len) override {
    calls++;
    if (!available) {
      std::snprintf(why, len, "test: no pose yet");
      return false;
    }
    if (fixed) {
      std::memcpy(p, pose, 3 * sizeof(double));
      std::memcpy(quat, pose + 3, 4 * sizeof(double));
      return true;
    }
    const BaseMotion::State x = motion.at((t - t0).toSec());
    std::memcpy(p, x.p.data(), 3 * sizeof(double));
    std::memcpy(quat, x.quat, 4 * sizeof(double));
    return true;
  }
};

struct CountingSink : jk::OutputSink {
  long n = 0;
  void on_output() override { n++; }
};

jk::ModelPtr floating(const std::string &xml) {
  jk::UrdfOptions o;
  o.base_joint = "floating";
  return jk::model_from_urdf_string(xml, o);
}
jk::ModelPtr floating_file(const char *name) {
  jk::UrdfOptions o;
  o.base_joint = "floating";
  return jk::model_from_urdf_file(std::string(JK_SOURCE_DIR) + "/urdf/" + name, o);
}

jk::PipelineConfig moving(const char *world = "world") {
  jk::PipelineConfig c;
  c.world_frame = world;
  return c;
}

sensor_msgs::JointState joint_state(const ros::Time &t, const std::vector<std::string> &names,
                                    const std::vector<double> &q) {
  sensor_msgs::JointState js;
  js.header.stamp = t;
  js.name = names;
  js.position = q;
  return js;
}

std::array<double, 6> residual(const jk::KineticsPipeline &p) {
  std::array<double, 6> r;
  jk::wrench_from_msg(p.base_residual().wrench, r.data());
  return r;
}

// One rigid body (a massless link on a hinge held still, so that the joint
// state has a joint) with an offset centre of mass and a full inertia tensor.
const char *kBody = R"(<robot name="body">
  <link name="box">
    <inertial><origin xyz="0.1 -0.05 0.2"/><mass value="2.0"/>
      <inertia ixx="0.05" iyy="0.08" izz="0.06" ixy="0.01" ixz="-0.005" iyz="0.002"/></inertial>
  </link>
  <joint name="hinge" type="revolute"><parent link="box"/><child link="tip"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="tip"/>
</robot>)";

// The residual of a free rigid body is the wrench that produces its motion
// (nothing else acts on it): Newton-Euler about the centre of mass c, moved
// to the body origin, all in body coordinates:
//   F = m (a_c - R^T g),  a_c = R^T p'' + domega x c + omega x (omega x c)
//   n_O = I_c domega + omega x I_c omega + c x F
// The pipeline gets only the poses. Position is quadratic in time (exact
// derivatives); the rotation is not, so the three-point differentiator is
// low by h^2 f''' / 3 per stage (include/jk/filter.h): with h = 1 ms and
// |f'''| < 20 (rates ~1 rad/s, 2 rad/s^2, speeds ~1 m/s) about 1e-5 in omega
// and the accelerations, times m = 2 kg: tolerance 1e-4 N and N m. The
// convention matters far above it: the core's qdd is d/dt of the body-frame
// [omega; v], which differs from the classical acceleration of the origin,
// R^T p'', by omega x v (checked to exceed 100x the tolerance).
TEST(MovingBase, SingleBodyResidualIsNewtonEuler) {
  const double m = 2.0, tol = 1e-4;
  const V3 c{{0.1, -0.05, 0.2}}, g{{0.0, 0.0, -9.81}};
  const double I[9] = {0.05, 0.01, -0.005, 0.01, 0.08, 0.002, -0.005, 0.002, 0.06};  // about c
  TestBase base;
  base.t0 = ros::Time(100.0);
  CountingSink sink;
  jk::KineticsPipeline p(floating(kBody), moving(), &sink, &base);
  EXPECT_STREQ(p.root_frame(), "box");
  EXPECT_STREQ(p.world_frame(), "world");
  double worst = 0.0, convention = INFINITY;
  for (int i = 0; i < 200; i++) {
    const ros::Time t = base.t0 + ros::Duration().fromNSec(i * 1000000L);
    ASSERT_EQ(p.on_joint_state(joint_state(t, {"hinge"}, {0.3}), t), Reason::kNone) << p.message();
    ASSERT_EQ(sink.n, i + 1);
    if (i < 4) continue;  // the first samples start from rest
    const BaseMotion::State x = base.motion.at((t - base.t0).toSec());
    const V3 ac = add(mulT(x.R, x.pdd), add(cross(x.wd, c), cross(x.w, cross(x.w, c))));
    const V3 F = scale(m, sub(ac, mulT(x.R, g)));
    const V3 n = add(add(mul(I, x.wd), cross(x.w, mul(I, x.w))), cross(c, F));
    const std::array<double, 6> got = residual(p);
    for (int e = 0; e < 3; e++) {
      worst = std::max(worst, std::max(std::abs(got[e] - n[e]), std::abs(got[3 + e] - F[e])));
      ASSERT_NEAR(got[e], n[e], tol) << i << " torque " << e;
      ASSERT_NEAR(got[3 + e], F[e], tol) << i << " force " << e;
    }
    const V3 wv = cross(x.w, x.v);
    convention = std::min(convention, m * std::sqrt(wv[0] * wv[0] + wv[1] * wv[1] + wv[2] * wv[2]));
    ASSERT_EQ(p.base_residual().header.stamp, t);
    ASSERT_EQ(p.base_residual().header.frame_id, "box");
  }
  EXPECT_GT(convention, 100 * tol) << "the motion must tell the velocity conventions apart";
  EXPECT_EQ(p.joint_names(), std::vector<std::string>{"hinge"});
  EXPECT_NEAR(p.efforts().effort[0], 0.0, 1e-12) << "a massless link needs no effort";
  RecordProperty("worst_error", std::to_string(worst));
}

// in the model's (and so the outputs') order
const std::vector<std::string> kLegJoints = {
    "hip_flexion_l", "hip_adduction_l", "hip_rotation_l", "knee_angle_l", "ankle_angle_l", "subtalar_angle_l",
    "hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"};
const std::vector<double> kLegPose = {0.3, -0.1, 0.2, -0.6, 0.2, 0.1, -0.2, 0.15, -0.1, -0.3, -0.1, 0.05};

// The core's model of the floating lower limb, for kinematics and references.
struct Leg {
  jk::ModelPtr m = floating_file("lower_limb.urdf");
  jk_data *d = jk_data_create(m.get());
  ~Leg() { jk_data_destroy(d); }
  // model q: the base pose, then the joints (the pipeline's joint order is the model's)
  std::vector<double> q(const double pose[7], const std::vector<double> &joints) const {
    std::vector<double> out(pose, pose + 7);
    out.insert(out.end(), joints.begin(), joints.end());
    return out;
  }
  double mass() const {
    double s = 0;
    for (int b = 1; b < m->nbody; b++) s += m->body_mass[b];
    return s;
  }
  // centre of mass in the world (after jk_kinematics)
  V3 com() const {
    V3 s{{0, 0, 0}};
    for (int b = 1; b < m->nbody; b++) {
      const V3 x{{d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]}};
      const V3 h{{m->body_mcom[3 * b], m->body_mcom[3 * b + 1], m->body_mcom[3 * b + 2]}};
      s = add(s, add(scale(m->body_mass[b], x), mul(d->xrot + 9 * b, h)));
    }
    return scale(1.0 / mass(), s);
  }
};

geometry_msgs::WrenchStamped wrench(const ros::Time &t, const std::string &frame, const V3 &n, const V3 &f) {
  geometry_msgs::WrenchStamped w;
  w.header.stamp = t;
  w.header.frame_id = frame;
  const double nf[6] = {n[0], n[1], n[2], f[0], f[1], f[2]};
  jk::wrench_to_msg(nf, w.wrench);
  return w;
}

// The forward dynamics from rest (qd = 0) at q under gravity g, efforts tau
// (nv) and body forces fext (6 nbody, NULL: none), by the articulated-body
// algorithm: no mass matrix and no factorisation, unlike jk_induced's CRBA and
// Cholesky. From rest a source acts alone: that is its induced acceleration.
// The model's own gravity is restored after.
std::vector<double> from_rest(Leg &leg, const std::vector<double> &q, const V3 &g, const std::vector<double> &tau,
                              const double *fext) {
  const std::vector<double> rest(leg.m->nv, 0.0);
  std::vector<double> qdd(leg.m->nv, NAN);
  const V3 own{{leg.m->gravity[0], leg.m->gravity[1], leg.m->gravity[2]}};
  EXPECT_EQ(jk_model_set_gravity(leg.m.get(), g.data()), JK_OK);
  EXPECT_EQ(jk_aba(leg.m.get(), leg.d, q.data(), rest.data(), tau.data(), fext, qdd.data()), JK_OK) << leg.d->error;
  EXPECT_EQ(jk_model_set_gravity(leg.m.get(), own.data()), JK_OK);
  return qdd;
}

// The last sample's induced accelerations: the sources' names, every column
// but "velocity" against from_rest with that source alone (effort:<joint> its
// published effort, base_residual the published residual, wrench:<topic> the
// body forces fext[input]), and each row summing to the acceleration used,
// which covers "velocity" too (it needs the base velocities, not published).
// Returns the largest difference relative to the largest entry.
// Tolerance kInducedTol of the largest entry (~3e4 rad/s^2 on the moving
// stream: the light feet and the massless links of the 3-dof hips):
// rounding only, two backward-stable algorithms on the 18 coordinates of the
// floating limb differing by ~cond(M) eps; measured below 3e-14, 1e-11
// leaves 300x for other compilers (FMA) and states.
constexpr double kInducedTol = 1e-11;
double expect_induced(const jk::KineticsPipeline &p, Leg &leg, const std::vector<double> &q, const V3 &g,
                      const std::vector<std::vector<double>> &fext, const std::vector<std::string> &topics) {
  const joint_kinetics::InducedAccelerations &ia = p.induced();
  const int nv = leg.m->nv, nj = nv - 6, nw = static_cast<int>(topics.size());
  const size_t ns = nj + 2 + nw + 1;
  EXPECT_EQ(ia.header.stamp, p.efforts().header.stamp);
  EXPECT_EQ(ia.name, kLegJoints) << "rows: the URDF's joints, not the base coordinates";
  EXPECT_EQ(ia.source.size(), ns);
  EXPECT_EQ(ia.acceleration.size(), nj * ns);
  if (ia.source.size() != ns || ia.acceleration.size() != nj * ns) return INFINITY;
  for (int k = 0; k < nj; k++) EXPECT_EQ(ia.source[k], "effort:" + kLegJoints[k]);
  EXPECT_EQ(ia.source[nj], "gravity");
  EXPECT_EQ(ia.source[nj + 1], "velocity");
  for (int w = 0; w < nw; w++) EXPECT_EQ(ia.source[nj + 2 + w], "wrench:" + topics[w]);
  EXPECT_EQ(ia.source[ns - 1], "base_residual");
  double biggest = 0.0;
  for (double x : ia.acceleration) biggest = std::max(biggest, std::abs(x));
  const double tol = kInducedTol * biggest;
  double worst = 0.0;
  const V3 none{{0.0, 0.0, 0.0}};
  const std::array<double, 6> res = residual(p);
  for (size_t j = 0; j < ns; j++) {
    if (j == static_cast<size_t>(nj + 1)) continue;  // velocity: by the row sums
    std::vector<double> tau(nv, 0.0);
    if (j < static_cast<size_t>(nj)) tau[6 + j] = p.efforts().effort[j];
    if (j == ns - 1) std::copy(res.begin(), res.end(), tau.begin());
    const int w = static_cast<int>(j) - (nj + 2);
    const std::vector<double> want =
        from_rest(leg, q, j == static_cast<size_t>(nj) ? g : none, tau, w >= 0 && w < nw ? fext[w].data() : nullptr);
    for (int k = 0; k < nj; k++) {
      const double got = ia.acceleration[k * ns + j];
      worst = std::max(worst, std::abs(got - want[6 + k]));
      EXPECT_NEAR(got, want[6 + k], tol) << kLegJoints[k] << " <- " << ia.source[j];
    }
  }
  for (int k = 0; k < nj; k++) {
    // a free body in uniform gravity falls without moving its joints: gravity
    // alone induces no joint acceleration (it does with a fixed base)
    EXPECT_NEAR(ia.acceleration[k * ns + nj], 0.0, tol) << kLegJoints[k] << " <- gravity";
    double sum = 0.0;
    for (size_t j = 0; j < ns; j++) sum += ia.acceleration[k * ns + j];
    worst = std::max(worst, std::abs(sum - p.kinetics().acceleration[k]));
    EXPECT_NEAR(sum, p.kinetics().acceleration[k], tol) << kLegJoints[k] << ": the row sum";
  }
  return worst / biggest;
}

// A force plate's pose in the world (a tf frame): rotated 30 deg about z.
const double kPlateR[9] = {std::cos(0.5236), -std::sin(0.5236), 0, std::sin(0.5236), std::cos(0.5236), 0, 0, 0, 1};
const V3 kPlateP{{0.3, 0.2, 0.0}};

// Standing still, the whole body is in equilibrium: a ground force equal to
// -m g acting through the centre of mass leaves nothing for the base (whether
// the force comes in a tf frame, resolved into world_frame, or in a URDF link
// frame, resolved with the model's kinematics including the base pose).
// Without it the world must hold the body up: F = -m g (world) in root
// coordinates, about the root origin (c - p) x F. At rest every derivative
// is exactly 0 (constant input), so the only error is rounding: 1e-9 of
// m g ~ 360 N.
TEST(MovingBase, StandingStillResidualIsZeroWithBalancingForceAndWeightWithout) {
  Leg leg;
  const V3 g{{0.0, 0.0, -9.81}};
  const double M = leg.mass(), tol = 1e-9 * M * 9.81;
  TestBase base;
  base.fixed = true;
  const double pose[7] = {0.1, -0.2, 0.93, 0.05, -0.08, 0.3, std::sqrt(1 - 0.05 * 0.05 - 0.08 * 0.08 - 0.3 * 0.3)};
  std::memcpy(base.pose, pose, sizeof pose);
  const std::vector<double> q = leg.q(pose, kLegPose);
  ASSERT_EQ(jk_kinematics(leg.m.get(), leg.d, q.data()), JK_OK);
  const V3 c = leg.com(), F = scale(-M, g);
  // the balancing force in the plate frame about its origin, and in foot_sole_r's
  const V3 f_plate = mulT(kPlateR, F), n_plate = mulT(kPlateR, cross(sub(c, kPlateP), F));
  double Rs[9], ps[3];
  jk_link_pose(leg.m.get(), leg.d, jk_model_link(leg.m.get(), "foot_sole_r"), Rs, ps);
  const V3 sole{{ps[0], ps[1], ps[2]}};
  const V3 f_sole = mulT(Rs, F), n_sole = mulT(Rs, cross(sub(c, sole), F));
  const double *Rroot = leg.d->xrot + 9;
  const V3 proot{{leg.d->xpos[3], leg.d->xpos[4], leg.d->xpos[5]}};
  const V3 F_held = mulT(Rroot, F), n_held = mulT(Rroot, cross(sub(c, proot), F));
  // the balancing force on the foot's body, for the induced accelerations
  std::vector<double> f_foot(6 * leg.m->nbody, 0.0);
  const int foot = leg.m->link_body[jk_model_link(leg.m.get(), "foot_r")];
  ASSERT_EQ(jk_wrench_world(leg.m.get(), leg.d, foot, F.data(), c.data(), nullptr, &f_foot[6 * foot]), JK_OK);
  const std::vector<double> no_force(6 * leg.m->nbody, 0.0);

  enum Case { kPlate, kSole, kNone };
  for (Case cs : {kPlate, kSole, kNone}) {
    jk::PipelineConfig cfg = moving();
    cfg.wrenches = {{"grf", "foot_r"}};
    cfg.stale_skip = false;  // "without": no ground force sample is no contact
    cfg.publish_induced = true;
    CountingSink sink;
    jk::KineticsPipeline p(floating_file("lower_limb.urdf"), cfg, &sink, &base);
    for (int i = 0; i < 5; i++) {
      const ros::Time t = ros::Time(10.0) + ros::Duration(0.01 * i);
      if (cs == kPlate) {
        ASSERT_EQ(p.on_wrench(0, wrench(t, "plate", n_plate, f_plate), t, kPlateR, kPlateP.data()), Reason::kNone);
      } else if (cs == kSole) {
        ASSERT_EQ(p.on_wrench(0, wrench(t, "foot_sole_r", n_sole, f_sole), t, nullptr, nullptr), Reason::kNone);
      }
      const Reason r = p.on_joint_state(joint_state(t, kLegJoints, kLegPose), t);
      ASSERT_EQ(r, cs == kNone ? Reason::kStaleWrench : Reason::kNone) << p.message();
    }
    ASSERT_EQ(sink.n, 5);
    const std::array<double, 6> got = residual(p);
    for (int e = 0; e < 3; e++) {
      EXPECT_NEAR(got[e], cs == kNone ? n_held[e] : 0.0, tol) << cs << " torque " << e;
      EXPECT_NEAR(got[3 + e], cs == kNone ? F_held[e] : 0.0, tol) << cs << " force " << e;
    }
    EXPECT_EQ(p.base_residual().header.frame_id, "pelvis");
    EXPECT_EQ(p.efforts().name, kLegJoints) << "only the URDF's joints, not the base coordinates";
    EXPECT_EQ(p.kinetics().effort.size(), 12u);
    EXPECT_EQ(p.reactions().size(), 12u);
    EXPECT_EQ(p.markers().markers.size(), 12u);
    for (int k = 0; k < 12; k++) EXPECT_EQ(p.efforts().position[k], kLegPose[k]);
    // induced accelerations: at rest the sources cancel. Without the ground
    // force the residual holds the weight up; with it the residual is rounding
    // of efforts whose accelerations are the other columns, so its column is
    // rounding of their largest entry (kInducedTol of it)
    expect_induced(p, leg, q, g, {cs == kNone ? no_force : f_foot}, {"grf"});
    const auto &ia = p.induced();
    const size_t ns = ia.source.size();
    ASSERT_EQ(ns, 12u + 2 + 1 + 1);
    double biggest = 0.0, residual_max = 0.0;
    for (double x : ia.acceleration) biggest = std::max(biggest, std::abs(x));
    for (int k = 0; k < 12; k++) residual_max = std::max(residual_max, std::abs(ia.acceleration[k * ns + ns - 1]));
    if (cs == kNone)
      EXPECT_GT(residual_max, 0.5 * biggest) << "holding the weight up by the pelvis is the largest source";
    else
      EXPECT_LE(residual_max, kInducedTol * biggest) << cs << ": the ground force leaves the residual nothing";
  }
  EXPECT_GT(std::abs(F_held[2]) + std::abs(F_held[0]), 300.0) << "the weight is what the test is about";
}

// Joints quadratic in time (exact derivatives) on the moving base of
// BaseMotion, with a ground force in a tf frame: every effort against jk_rnea
// on the analytic q, qd, qdd of the floating model. Errors: the
// differentiator's on the rotation (see SingleBodyResidualIsNewtonEuler),
// ~1e-5 in the base accelerations, times the limb's ~36 kg and ~1 m lever
// arms: tolerance 1e-3 N, N m on efforts of order 100.
TEST(MovingBase, MovingStreamEqualsRneaOnTheAnalyticMotion) {
  const double tol = 1e-3;
  Leg leg;
  TestBase base;
  base.t0 = ros::Time(200.0);
  jk::PipelineConfig cfg = moving("mocap");
  cfg.gravity = {{0.3, -0.2, -9.81}};  // world_frame's gravity
  cfg.wrenches = {{"grf", "foot_r"}};
  cfg.publish_induced = true;
  ASSERT_EQ(jk_model_set_gravity(leg.m.get(), cfg.gravity.data()), JK_OK);
  const V3 own_gravity{{cfg.gravity[0], cfg.gravity[1], cfg.gravity[2]}};
  CountingSink sink;
  jk::KineticsPipeline p(floating_file("lower_limb.urdf"), cfg, &sink, &base);
  const V3 n_plate{{2.0, -1.0, 0.5}}, f_plate{{20.0, -10.0, 300.0}};
  const int nv = leg.m->nv;
  char name[64];
  for (int k = 0; k < 12; k++) {
    ASSERT_EQ(jk_model_dof_name(leg.m.get(), 6 + k, name, sizeof name), JK_OK);
    ASSERT_EQ(kLegJoints[k], name) << "the test's joint order is the model's";
  }
  std::vector<double> qd(nv), qdd(nv), fext(6 * leg.m->nbody), tau(nv);
  double worst = 0.0, worst_induced = 0.0;
  for (int i = 0; i < 300; i++) {
    const ros::Time t = base.t0 + ros::Duration().fromNSec(i * 1000000L);
    const double s = (t - base.t0).toSec();
    std::vector<double> qj(12);
    for (int k = 0; k < 12; k++) {
      qj[k] = kLegPose[k] + (0.5 - 0.1 * k) * s + (0.8 - 0.15 * k) * s * s;
      qd[6 + k] = 0.5 - 0.1 * k + 2 * (0.8 - 0.15 * k) * s;
      qdd[6 + k] = 2 * (0.8 - 0.15 * k);
    }
    ASSERT_EQ(p.on_wrench(0, wrench(t, "plate", n_plate, f_plate), t, kPlateR, kPlateP.data()), Reason::kNone);
    ASSERT_EQ(p.on_joint_state(joint_state(t, kLegJoints, qj), t), Reason::kNone) << p.message();
    if (i < 4) continue;
    const BaseMotion::State x = base.motion.at(s);
    for (int e = 0; e < 3; e++) {
      qd[e] = x.w[e];
      qd[3 + e] = x.v[e];
      qdd[e] = x.wd[e];
      qdd[3 + e] = x.vd[e];
    }
    double pose[7];
    std::memcpy(pose, x.p.data(), sizeof(double) * 3);
    std::memcpy(pose + 3, x.quat, sizeof(double) * 4);
    const std::vector<double> q = leg.q(pose, qj);
    // the plate wrench: R f at the point p plus the free moment R n (world)
    ASSERT_EQ(jk_kinematics(leg.m.get(), leg.d, q.data()), JK_OK);
    std::fill(fext.begin(), fext.end(), 0.0);
    const int foot = leg.m->link_body[jk_model_link(leg.m.get(), "foot_r")];
    const V3 fw = mul(kPlateR, f_plate), nw = mul(kPlateR, n_plate);
    ASSERT_EQ(jk_wrench_world(leg.m.get(), leg.d, foot, fw.data(), kPlateP.data(), nw.data(), &fext[6 * foot]),
              JK_OK);
    ASSERT_EQ(jk_rnea(leg.m.get(), leg.d, q.data(), qd.data(), qdd.data(), fext.data(), tau.data()), JK_OK);
    const std::array<double, 6> got = residual(p);
    for (int e = 0; e < 6; e++) {
      worst = std::max(worst, std::abs(got[e] - tau[e]));
      ASSERT_NEAR(got[e], tau[e], tol) << i << " base " << e;
    }
    for (int k = 0; k < 12; k++) {
      worst = std::max(worst, std::abs(p.efforts().effort[k] - tau[6 + k]));
      ASSERT_NEAR(p.efforts().effort[k], tau[6 + k], tol) << i << " " << kLegJoints[k];
      ASSERT_NEAR(p.efforts().velocity[k], qd[6 + k], 1e-9) << i << " " << kLegJoints[k];
    }
    // the induced accelerations of the pipeline's own q, efforts and residual
    // (rounding only: kInducedTol), the ground force among the sources
    worst_induced = std::max(worst_induced, expect_induced(p, leg, q, own_gravity, {fext}, {"grf"}));
    ASSERT_FALSE(HasFailure()) << i;
  }
  EXPECT_EQ(sink.n, 300);
  RecordProperty("worst_error", std::to_string(worst));
  char rel[32];
  std::snprintf(rel, sizeof rel, "%.3g", worst_induced);  // ~1e-14: to_string would say 0
  RecordProperty("worst_induced_relative", rel);
}

// Bad poses are rejected at once with their reason, naming the root link and
// world_frame; a missing one (no wait) too; nothing is published for them,
// and the stream goes on.
TEST(MovingBase, BadOrMissingPoseIsRejectedAndNothingPublished) {
  TestBase base;
  base.fixed = true;
  CountingSink sink;
  jk::KineticsPipeline p(floating_file("lower_limb.urdf"), moving("mocap"), &sink, &base);
  long t_ms = 0;
  auto send = [&] {
    const ros::Time t = ros::Time(30.0) + ros::Duration().fromNSec(++t_ms * 10000000L);
    return p.on_joint_state(joint_state(t, kLegJoints, kLegPose), t);
  };
  ASSERT_EQ(send(), Reason::kNone) << p.message();
  struct Case {
    const char *what;
    std::array<double, 7> pose;
    bool available;
    Reason want;
    const char *says;
  };
  const std::vector<Case> cases = {
      {"nan position", {{0, NAN, 0, 0, 0, 0, 1}}, true, Reason::kNonFinite, "y is nan"},
      {"inf quaternion", {{0, 0, 0, 0, 0, INFINITY, 1}}, true, Reason::kNonFinite, "qz is inf"},
      {"zero quaternion", {{0, 0, 0, 0, 0, 0, 0}}, true, Reason::kBadBasePose, "has norm 0, not 1"},
      {"norm 2", {{0, 0, 0, 0, 0, 0, 2}}, true, Reason::kBadBasePose, "has norm 2, not 1"},
      {"missing", {{0, 0, 0, 0, 0, 0, 1}}, false, Reason::kNoBasePose, "test: no pose yet"},
  };
  for (const Case &c : cases) {
    std::memcpy(base.pose, c.pose.data(), sizeof base.pose);
    base.available = c.available;
    EXPECT_EQ(send(), c.want) << c.what;
    EXPECT_NE(std::strstr(p.message(), c.says), nullptr) << c.what << ": " << p.message();
    EXPECT_NE(std::strstr(p.message(), "'pelvis'"), nullptr) << c.what << ": " << p.message();
    EXPECT_NE(std::strstr(p.message(), "'mocap'"), nullptr) << c.what << ": " << p.message();
  }
  EXPECT_EQ(sink.n, 1) << "a rejected joint state produced an output";
  EXPECT_EQ(p.count(Reason::kNonFinite), 2);
  EXPECT_EQ(p.count(Reason::kBadBasePose), 2);
  EXPECT_EQ(p.count(Reason::kNoBasePose), 1);
  EXPECT_STREQ(jk::reason_name(Reason::kNoBasePose), "no base pose");
  // a tolerably non-unit quaternion (within 1e-3) is renormalised and used
  const double pose[7] = {0, 0, 0.9, 0, 0, 0, 1.0005};
  std::memcpy(base.pose, pose, sizeof pose);
  base.available = true;
  EXPECT_EQ(send(), Reason::kNone) << p.message();
  EXPECT_EQ(sink.n, 2);
  for (double v : residual(p)) EXPECT_TRUE(std::isfinite(v));
}

// With wrench_wait the joint state waits for its pose like for a wrench: held
// while the source has none, released when it has (on poll), rejected when the
// wait expires without one.
TEST(MovingBase, JointStateWaitsForItsPoseThenGivesUp) {
  TestBase base;
  base.fixed = true;
  jk::PipelineConfig cfg = moving();
  cfg.wrench_wait = 0.02;
  CountingSink sink;
  jk::KineticsPipeline p(floating_file("lower_limb.urdf"), cfg, &sink, &base);
  base.available = false;
  EXPECT_EQ(p.on_joint_state(joint_state(ros::Time(40.0), kLegJoints, kLegPose), ros::Time(40.0)), Reason::kNone);
  p.poll(ros::Time(40.01));
  EXPECT_EQ(sink.n, 0) << "held while there is no pose";
  base.available = true;
  p.poll(ros::Time(40.015));
  EXPECT_EQ(sink.n, 1) << "released once the pose is there";
  EXPECT_EQ(p.count(Reason::kNoBasePose), 0);
  base.available = false;
  EXPECT_EQ(p.on_joint_state(joint_state(ros::Time(40.01), kLegJoints, kLegPose), ros::Time(40.02)), Reason::kNone);
  p.poll(ros::Time(40.039));
  EXPECT_EQ(p.count(Reason::kNoBasePose), 0);
  p.poll(ros::Time(40.04));  // waited 20 ms
  EXPECT_EQ(p.count(Reason::kNoBasePose), 1);
  EXPECT_NE(std::strstr(p.message(), "no pose of root link 'pelvis' in world_frame 'world'"), nullptr)
      << p.message();
  EXPECT_EQ(sink.n, 1);
}

// q and -q are one rotation: a source that flips the sign on every other
// sample gives, through the low-pass and the differentiator, exactly the
// outputs of one that does not.
TEST(MovingBase, QuaternionSignFlipsChangeNothing) {
  struct Flipping : TestBase {
    bool base_pose(const ros::Time &t, double p[3], double quat[4], char *why, size_t len) override {
      const bool ok = TestBase::base_pose(t, p, quat, why, len);
      if (calls % 2)
        for (int c = 0; c < 4; c++) quat[c] = -quat[c];
      return ok;
    }
  };
  TestBase plain;
  Flipping flip;
  plain.t0 = flip.t0 = ros::Time(50.0);
  jk::PipelineConfig cfg = moving();
  cfg.cutoff_hz = 6.0;
  cfg.sample_rate_hz = 1000.0;
  CountingSink sa, sb;
  jk::KineticsPipeline a(floating_file("lower_limb.urdf"), cfg, &sa, &plain),
      b(floating_file("lower_limb.urdf"), cfg, &sb, &flip);
  for (int i = 0; i < 100; i++) {
    const ros::Time t = plain.t0 + ros::Duration().fromNSec(i * 1000000L);
    ASSERT_EQ(a.on_joint_state(joint_state(t, kLegJoints, kLegPose), t), Reason::kNone) << a.message();
    ASSERT_EQ(b.on_joint_state(joint_state(t, kLegJoints, kLegPose), t), Reason::kNone) << b.message();
    EXPECT_EQ(residual(a), residual(b)) << i;
    EXPECT_EQ(a.efforts().effort, b.efforts().effort) << i;
  }
  EXPECT_GT(flip.calls, 50);
}

// A restart (here a clock jump back) resets the base chains with the joint
// chains: the first output after it is at rest, i.e. the static residual and
// efforts at that pose (jk_rnea with qd = qdd = 0).
TEST(MovingBase, RestartPutsTheBaseAtRest) {
  Leg leg;
  TestBase base;
  base.t0 = ros::Time(60.0);
  CountingSink sink;
  jk::KineticsPipeline p(floating_file("lower_limb.urdf"), moving(), &sink, &base);
  for (int i = 0; i < 20; i++) {
    const ros::Time t = base.t0 + ros::Duration(0.001 * i);
    ASSERT_EQ(p.on_joint_state(joint_state(t, kLegJoints, kLegPose), t), Reason::kNone) << p.message();
  }
  const ros::Time t = base.t0 + ros::Duration(0.005);
  EXPECT_EQ(p.on_joint_state(joint_state(t, kLegJoints, kLegPose), t), Reason::kClockJump);
  const BaseMotion::State x = base.motion.at(0.005);
  double pose[7];
  std::memcpy(pose, x.p.data(), sizeof(double) * 3);
  std::memcpy(pose + 3, x.quat, sizeof(double) * 4);
  const std::vector<double> q = leg.q(pose, kLegPose), zero(leg.m->nv, 0.0);
  std::vector<double> tau(leg.m->nv);
  ASSERT_EQ(jk_rnea(leg.m.get(), leg.d, q.data(), zero.data(), zero.data(), nullptr, tau.data()), JK_OK);
  const std::array<double, 6> got = residual(p);
  // rounding only (same recursions), 1e-9 of efforts of order 400
  for (int e = 0; e < 6; e++) EXPECT_NEAR(got[e], tau[e], 1e-9 * 400) << e;
  for (int k = 0; k < 12; k++) EXPECT_NEAR(p.efforts().effort[k], tau[6 + k], 1e-9 * 400) << kLegJoints[k];
}

TEST(MovingBase, ConfigurationErrorsAreNamed) {
  TestBase base;
  CountingSink sink;
  auto message = [&](jk::ModelPtr m, const jk::PipelineConfig &cfg, jk::BasePoseSource *src) -> std::string {
    try {
      jk::KineticsPipeline p(std::move(m), cfg, &sink, src);
    } catch (const std::exception &e) {
      return e.what();
    }
    return "";
  };
  const std::string fixed_file = std::string(JK_SOURCE_DIR) + "/urdf/lower_limb.urdf";
  EXPECT_NE(message(jk::model_from_urdf_file(fixed_file), moving(), &base).find("needs a floating root joint"),
            std::string::npos);
  EXPECT_NE(message(floating_file("lower_limb.urdf"), moving(), nullptr).find("no base pose source"),
            std::string::npos);
  EXPECT_NE(message(floating_file("lower_limb.urdf"), moving("thigh_r"), &base).find("'thigh_r' is a URDF link"),
            std::string::npos);
  EXPECT_NE(message(floating_file("lower_limb.urdf"), jk::PipelineConfig(), &base).find("pelvis_root"),
            std::string::npos)
      << "a floating model without world_frame";
}

#ifdef JK_COUNT_ALLOC
// The moving-base path allocates nothing per joint state either: pose source,
// low-pass of the pose, link- and tf-frame wrenches, waiting, induced
// accelerations.
TEST(PipelineAlloc, NoAllocationPerJointStateWithMovingBase) {
  TestBase base;
  base.t0 = ros::Time(90.0);
  jk::PipelineConfig cfg = moving();
  cfg.cutoff_hz = 6.0;
  cfg.wrench_wait = 0.002;
  cfg.publish_induced = true;
  cfg.wrenches = {{"grf_r", "foot_r"}, {"grf_l", "foot_l"}};
  CountingSink sink;
  jk::KineticsPipeline p(floating_file("lower_limb.urdf"), cfg, &sink, &base);
  sensor_msgs::JointState js = joint_state(base.t0, kLegJoints, kLegPose);
  geometry_msgs::WrenchStamped w0 = wrench(base.t0, "foot_sole_r", {{0, 0, 1}}, {{1, 2, 300}}),
                               w1 = wrench(base.t0, "plate", {{0, 0, 0}}, {{0, 0, 100}});
  auto step = [&](int i) {
    const ros::Time t = base.t0 + ros::Duration().fromNSec(i * 1000000L);
    js.header.stamp = t;
    for (int k = 0; k < 12; k++) js.position[k] = kLegPose[k] + 0.1 * (t - base.t0).toSec();
    for (int j = 0; j < 3; j++) {
      const ros::Time tw = t + ros::Duration().fromNSec(300000 + 330000 * j);
      w0.header.stamp = w1.header.stamp = tw;
      p.on_wrench(0, w0, tw, nullptr, nullptr);
      p.on_wrench(1, w1, tw, kPlateR, kPlateP.data());
    }
    return p.on_joint_state(js, t + ros::Duration().fromNSec(990000));
  };
  for (int i = 0; i < 20; i++) step(i);  // names resolved, rate estimated
  const long before = sink.n;
  jk_test_count_start();
  int bad = 0;
  for (int i = 20; i < 1020; i++) bad += step(i) != Reason::kNone;
  EXPECT_EQ(jk_test_count_stop(), 0);
  EXPECT_EQ(bad, 0) << p.message();
  EXPECT_GE(sink.n - before, 999);
  const auto &ia = p.induced().acceleration;
  EXPECT_TRUE(std::any_of(ia.begin(), ia.end(), [](double x) { return x != 0.0; }))
      << "the induced accelerations were computed";
}
#endif

}  // namespace
