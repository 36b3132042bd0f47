// src/sim/simulation.{h,cpp}: the simulator's dynamics, contact, trajectory
// and controller, checked against physics and closed forms (energy, static
// equilibrium, Coulomb sliding, the stated contact law computed here
// independently), on a model with mimic joints (energy, couplings, the fold
// of follower efforts, the round trip through folded inverse dynamics) and
// for bad configuration, the exoskeleton (its commands, limits and timeout;
// human + device applied, inverse dynamics minus the device giving the
// human's part back); built a second time with JK_COUNT_ALLOC for the
// no-allocation proof.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "sim_leg3.h"
#include "simulation.h"

#ifdef JK_COUNT_ALLOC
#include "alloc_counter.h"
#endif

namespace {

using jk::sim::ConfigError;
using jk::sim::ContactConfig;
using jk::sim::Exoskeleton;
using jk::sim::SimConfig;
using jk::sim::Simulation;
using jk::sim::Trajectory;
using jk::sim::TrackingController;
using jk::sim::Vec3;

using jkt::kG;
using jkt::kLeg3;
using jkt::kWalk;
using jkt::leg3;
using jkt::leg3_contact;

double energy(const Simulation &s, jk_data *d) {
  double ke, pe;
  EXPECT_EQ(jk_energy(&s.model(), d, s.q(), s.qd(), &ke, &pe), JK_OK);
  return ke + pe;
}

// Largest |E(t) - E(0)| over `seconds` of passive swing (no effort, no
// contact, no damping) of leg3 released at rest from a bent pose.
double energy_drift(double dt, double seconds) {
  SimConfig c;
  c.dt = dt;
  c.substeps = 1;
  c.gravity = {{0, -kG, 0}};
  Simulation s(leg3(), c);
  const double q0[3] = {0.6, -0.5, 0.3}, qd0[3] = {0, 0, 0}, tau[3] = {0, 0, 0};
  s.set_state(q0, qd0);
  jk_data *d = jk_data_create(&s.model());
  const double e0 = energy(s, d);
  double drift = 0;
  const long n = std::lround(seconds / dt);
  for (long k = 0; k < n; k++) {
    EXPECT_EQ(s.step(tau), JK_OK);
    drift = std::max(drift, std::fabs(energy(s, d) - e0));
  }
  jk_data_destroy(d);
  return drift;
}

// Passive swing conserves energy up to RK4's error: O(h^4) globally, so
// halving the step must shrink the drift ~16x (>= 10x allowed: the drift of
// a few seconds is not yet in the asymptotic regime to the last digit), and
// at 1 kHz the drift stays below 1e-6 of m g l (11.27 kg x 9.81 x 0.93 m ~
// 103 J: the scale of the potential energy exchanged), i.e. 1e-4 J.
TEST(Simulation, PassiveSwingConservesEnergyToRk4Order) {
  const double seconds = 4.0;
  const double coarse = energy_drift(2e-3, seconds), fine = energy_drift(1e-3, seconds);
  std::printf("energy drift over %g s: %.3g J at 2 ms, %.3g J at 1 ms\n", seconds, coarse, fine);
  EXPECT_LT(fine, 1e-4) << "energy drift at 1 kHz over " << seconds << " s";
  EXPECT_GT(coarse / fine, 10.0) << "drift " << coarse << " J at 2 ms, " << fine << " J at 1 ms";
}

const char *kBoxUrdf = R"(<robot name="box">
  <link name="box">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.0104" iyy="0.0067" izz="0.0137" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>)";

// A free 2 kg box (floating base) with contact points at the corners of its
// 0.2 x 0.14 m bottom face, gravity -z.
SimConfig box_config() {
  SimConfig c;
  c.contact.link = "box";
  for (double x : {-0.1, 0.1})
    for (double y : {-0.07, 0.07}) c.contact.points.push_back({{x, y, -0.05}});
  c.contact.ground_point = {{0.3, -0.2, 0.0}};
  c.contact.ground_normal = {{0, 0, 2.0}};  // any length
  return c;
}

jk::ModelPtr box_model() {
  jk::UrdfOptions o;
  o.base_joint = "floating";
  return jk::model_from_urdf_string(kBoxUrdf, o);
}

// Dropped from 2 cm, the box comes to rest on the ground: the plate force is
// then its weight, pointing up (+z in plate axes = the normal), and the
// moment about the plate origin is that of the weight at the box's centre,
// r x (m g) with r from the plate origin (closed form). Settling: the four
// springs (1.2e5 N/m in all on 2 kg) are damped at zeta ~ 1.2, so after 1.5 s
// the motion has decayed by e^-300: what remains is rounding, and the
// tolerance 1e-9 of the weight leaves room for it.
TEST(Simulation, BoxAtRestCarriesItsWeight) {
  Simulation s(box_model(), box_config());
  const double m = 2.0;
  const double q0[7] = {0.5, 0.1, 0.07, 0, 0, 0, 1}, qd0[6] = {0, 0, 0, 0, 0, 0}, tau[6] = {0};
  s.set_state(q0, qd0);
  for (int k = 0; k < 1500; k++) ASSERT_EQ(s.step(tau), JK_OK) << s.error();
  for (int k = 0; k < 6; k++) EXPECT_NEAR(s.qd()[k], 0.0, 1e-9) << "velocity " << k;
  const auto &w = s.plate_wrench();
  const double W = m * kG, tol = 1e-9 * W;
  EXPECT_NEAR(w[5], W, tol) << "normal force";
  EXPECT_NEAR(w[3], 0.0, tol);
  EXPECT_NEAR(w[4], 0.0, tol);
  // plate axes: z = +z, x = world x, y = z cross x = world y (the normal is
  // the world z axis); the weight's line passes through the box centre
  const double r[3] = {s.q()[0] - 0.3, s.q()[1] + 0.2, s.q()[2]};
  EXPECT_NEAR(w[0], r[1] * W, tol) << "moment x = r_y F_z";
  EXPECT_NEAR(w[1], -r[0] * W, tol) << "moment y = -r_x F_z";
  EXPECT_NEAR(w[2], 0.0, tol);
  // it rests at the spring compression that carries the weight: d = W / (4 k)
  const double d = W / (4 * box_config().contact.stiffness);
  EXPECT_NEAR(s.q()[2], 0.05 - d, 1e-12) << "rest height";
}

// Sliding at v >> v_s, the regularised friction is Coulomb friction to within
// 1 - v / sqrt(v^2 + v_s^2) <= 0.5 % (v >= 1 m/s, v_s = 0.1 m/s): the box
// decelerates at mu g, v(t) = v0 - mu g t (closed form). Checked over 0.2 s
// from 3 m/s, which ends at 1.43 m/s (factor 0.9976); the tolerance is 0.5 %
// of the velocity lost.
TEST(Simulation, SlidingBoxDeceleratesAtMuG) {
  SimConfig c = box_config();
  Simulation s(box_model(), c);
  const double v0 = 3.0, mu = c.contact.friction;
  // resting height first, so that the normal force is the weight throughout
  const double rest = 0.05 - 2.0 * kG / (4 * c.contact.stiffness);
  const double q0[7] = {0.5, 0.1, rest, 0, 0, 0, 1}, qd0[6] = {0, 0, 0, v0, 0, 0}, tau[6] = {0};
  s.set_state(q0, qd0);
  const int n = 200;
  for (int k = 0; k < n; k++) ASSERT_EQ(s.step(tau), JK_OK) << s.error();
  const double t = n * c.dt, expected = v0 - mu * kG * t;
  // floating-base velocity is in body coordinates; the box does not turn
  EXPECT_NEAR(s.qd()[3], expected, 0.005 * (v0 - expected));
}

// A base path moving the hip forward, up and sideways (m; period 1.1 s, a
// few mm and cm/s at t = 0, so that the walk's stance poses still load the
// foot); scale multiplies every coefficient.
Trajectory test_base_path(double scale = 1.0) {
  std::vector<std::vector<double>> coef = {
      {0.0, 0.0, 0.01}, {-0.004, 0.003, 0.004, -0.002, 0.001}, {0.0, 0.0, 0.002}};
  for (std::vector<double> &row : coef)
    for (double &v : row) v *= scale;
  return Trajectory(1.1, coef);
}

// The plate wrench equals the stated contact law applied to each point,
// computed here from the core's forward kinematics and central differences
// of the point positions (for the velocities), summed, moved to the plate
// origin and turned into plate axes. With a base path the points' world
// positions and velocities are the root-frame ones plus the base's, at the
// simulation's time (0 here). Tolerance: the central differences with
// eps = 1e-6 are exact to ~1e-12 m/s, the damper turns that into ~1e-9 N.
TEST(Simulation, PlateWrenchIsTheSumOfPointForcesAboutThePlateOrigin) {
  for (bool moving : {false, true}) {
  SimConfig c = leg3_contact();
  if (moving) c.base_path = test_base_path();
  double pb[3] = {0, 0, 0}, vb[3] = {0, 0, 0};
  if (moving) c.base_path->eval(0.0, pb, vb, nullptr);
  Simulation s(leg3(), c);
  const Trajectory traj = Trajectory::load(kWalk, s.model());
  jk::ModelPtr m = leg3();
  jk_data *d = jk_data_create(m.get());
  const int link = jk::link_index(*m, "foot");
  int checked = 0;
  for (double t : {0.20, 0.30, 0.45, 0.55}) {  // heel, both, ball of the foot loaded
    double q[3], qd[3];
    traj.eval(t, q, qd, nullptr);
    s.set_state(q, qd);
    auto point = [&](const double *qq, const Vec3 &p_link, double x[3]) {
      double R[9], p[3];
      EXPECT_EQ(jk_kinematics(m.get(), d, qq), JK_OK);
      jk_link_pose(m.get(), d, link, R, p);
      for (int i = 0; i < 3; i++)
        x[i] = R[3 * i] * p_link[0] + R[3 * i + 1] * p_link[1] + R[3 * i + 2] * p_link[2] + p[i] + pb[i];
    };
    double F[3] = {0, 0, 0}, N[3] = {0, 0, 0};
    const double eps = 1e-6;
    for (const Vec3 &pl : c.contact.points) {
      double x[3] = {0, 0, 0}, xp[3] = {0, 0, 0}, xm[3] = {0, 0, 0}, qp[3], qm[3];
      for (int j = 0; j < 3; j++) {
        qp[j] = q[j] + eps * qd[j];
        qm[j] = q[j] - eps * qd[j];
      }
      point(q, pl, x);
      point(qp, pl, xp);
      point(qm, pl, xm);
      double v[3];
      for (int i = 0; i < 3; i++) v[i] = (xp[i] - xm[i]) / (2 * eps) + vb[i] - c.contact.ground_velocity[i];
      // normal +y, ground at y = -0.90
      const double pen = -0.90 - x[1];
      if (pen <= 0) continue;
      const double fn = std::max(0.0, c.contact.stiffness * pen - c.contact.damping * v[1]);
      const double vt[3] = {v[0], 0, v[2]};
      const double s_t = -c.contact.friction * fn / std::sqrt(vt[0] * vt[0] + vt[2] * vt[2] +
                                                               c.contact.slip_velocity * c.contact.slip_velocity);
      const double f[3] = {s_t * vt[0], fn, s_t * vt[2]};
      const double r[3] = {x[0] - 0.0, x[1] + 0.90, x[2]};
      const double n[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
      for (int i = 0; i < 3; i++) {
        F[i] += f[i];
        N[i] += n[i];
      }
      if (fn > 0) checked++;
    }
    // plate axes for normal +y: z = +y, x = +x, y = z cross x = -z
    const double Fp[3] = {F[0], -F[2], F[1]}, Np[3] = {N[0], -N[2], N[1]};
    const auto &w = s.plate_wrench();
    const double tol = 1e-9 * std::max(1.0, std::fabs(F[1]));
    for (int i = 0; i < 3; i++) {
      EXPECT_NEAR(w[i], Np[i], tol) << "moment " << i << " at t = " << t << (moving ? ", moving base" : "");
      EXPECT_NEAR(w[3 + i], Fp[i], tol) << "force " << i << " at t = " << t << (moving ? ", moving base" : "");
    }
  }
  EXPECT_GE(checked, 4) << "the poses must load both points" << (moving ? ", moving base" : "");
  jk_data_destroy(d);
  }
}

// With a base path the simulation works in the root frame, which translates
// in the world, with the effective gravity g - a_b(t) (simulation.h).
// Checked against the world-frame dynamics of the same leg on a floating root
// (the adapter's base_joint "floating") by another algorithm: after stepping
// to t, the simulation model's forward dynamics (jk_aba, with the gravity the
// simulation left in it) at (q, qd, tau) give qdd; inverse dynamics (jk_rnea)
// of the floating-root leg in the world, under g, its root at p_b(t) moving
// with v_b and a_b, at that qdd, must give tau back at the leg's joints.
// Tolerance 1e-9 N m: the rounding of two computations of efforts of
// O(10 N m). Without the base's acceleration the same check misses by
// m a_b l (asserted > 0.05 N m: the test can fail).
TEST(Simulation, BasePathIsTheWorldDynamicsOfATranslatingRoot) {
  SimConfig c;
  c.gravity = {{0, -kG, 0}};
  c.base_path = test_base_path();
  Simulation s(leg3(), c);
  const double q0[3] = {0.4, -0.6, 0.2}, qd0[3] = {0.5, -1.0, 2.0}, tau[3] = {5.0, -3.0, 1.0};
  s.set_state(q0, qd0);
  jk::UrdfOptions opts;
  opts.base_joint = "floating";
  jk::ModelPtr world = jk::model_from_urdf_file(kLeg3, opts);
  ASSERT_EQ(jk_model_set_gravity(world.get(), c.gravity.data()), JK_OK);
  ASSERT_EQ(world->nv, 9);
  jk_data *d = jk_data_create(&s.model()), *dw = jk_data_create(world.get());
  int checked = 0;
  for (int k = 1; k <= 600; k++) {
    ASSERT_EQ(s.step(tau), JK_OK);
    if (k % 150) continue;
    double qdd[3], pb[3], vb[3], ab[3];
    ASSERT_EQ(jk_aba(&s.model(), d, s.q(), s.qd(), tau, nullptr, qdd), JK_OK);
    s.base_motion(s.time(), pb, vb, ab);
    for (int e = 0; e < 3; e++) EXPECT_EQ(s.base_position()[e], pb[e]) << "the base at time()";
    // floating root: q = [p, quaternion (x y z w)], qd and qdd body-frame
    // [omega; v] (identity orientation: the world's axes)
    double qw[10] = {pb[0], pb[1], pb[2], 0, 0, 0, 1}, qdw[9] = {0, 0, 0, vb[0], vb[1], vb[2]},
           qddw[9] = {0, 0, 0, ab[0], ab[1], ab[2]}, tauw[9];
    for (int j = 0; j < 3; j++) {
      qw[7 + j] = s.q()[j];
      qdw[6 + j] = s.qd()[j];
      qddw[6 + j] = qdd[j];
    }
    ASSERT_EQ(jk_rnea(world.get(), dw, qw, qdw, qddw, nullptr, tauw), JK_OK);
    for (int j = 0; j < 3; j++) EXPECT_NEAR(tauw[6 + j], tau[j], 1e-9) << "joint " << j << " at t = " << s.time();
    for (int e = 3; e < 6; e++) qddw[e] = 0;  // the base's acceleration left out
    ASSERT_EQ(jk_rnea(world.get(), dw, qw, qdw, qddw, nullptr, tauw), JK_OK);
    EXPECT_GT(std::fabs(tauw[6] - tau[0]), 0.05) << "the base's acceleration must matter at t = " << s.time();
    checked++;
  }
  EXPECT_EQ(checked, 4);
  jk_data_destroy(d);
  jk_data_destroy(dw);
}

// The base's fictitious force is held over each sub-step at its midpoint,
// as the contact is: a midpoint rule, second order in the sub-step h while
// RK4 is fourth order in the rest. Passive swing under a moving base
// (test_base_path scaled 4x: up to ~3 m/s^2), 1 s at 1 kHz with 2, 4 and 8
// sub-steps against 64: halving h must shrink the error ~4x (asserted > 3;
// the sub-step's start time instead of its midpoint would give 2x, first
// order), and with the simulator's 10 sub-steps the joints stay within
// 1e-6 rad of the reference.
double base_path_error(int substeps, const std::vector<double> &ref, std::vector<double> *q_out) {
  SimConfig c;
  c.gravity = {{0, -kG, 0}};
  c.substeps = substeps;
  c.base_path = test_base_path(4.0);
  Simulation s(leg3(), c);
  const double q0[3] = {0.4, -0.6, 0.2}, qd0[3] = {0, 0, 0}, tau[3] = {0, 0, 0};
  s.set_state(q0, qd0);
  for (int k = 0; k < 1000; k++) EXPECT_EQ(s.step(tau), JK_OK);
  if (q_out) q_out->assign(s.q(), s.q() + 3);
  double e = 0;
  for (size_t j = 0; j < ref.size(); j++) e = std::max(e, std::fabs(s.q()[j] - ref[j]));
  return e;
}

TEST(Simulation, BasePathIsHeldAtSubStepMidpoints) {
  std::vector<double> ref;
  base_path_error(64, {}, &ref);
  const double e2 = base_path_error(2, ref, nullptr), e4 = base_path_error(4, ref, nullptr),
               e8 = base_path_error(8, ref, nullptr), e10 = base_path_error(10, ref, nullptr);
  std::printf("moving base, passive swing after 1 s: error %.3g, %.3g, %.3g rad at 2, 4, 8 sub-steps "
              "(ratios %.2f, %.2f), %.3g at 10\n", e2, e4, e8, e2 / e4, e4 / e8, e10);
  EXPECT_GT(e2 / e4, 3.0);
  EXPECT_GT(e4 / e8, 3.0);
  EXPECT_LT(e10, 1e-6);
}

// Tracking without contact. With the model's own inverse dynamics as
// feed-forward the only disturbance is the zero-order hold: tau_ff(t_k) is
// held while tau_ff(t) moves on, an error of at most h |dtau_ff/dt| whose
// mean (h/2) |dtau_ff/dt| the PD loop meets with e ~ (h/2) |dtau_ff/dt| / kp
// (quasi-static; the gains put the loop above the stride's main harmonics).
// Allowed: 4x that, max over the stride per joint (dtau_ff/dt by central
// differences of RNEA on the trajectory). And halving the step must halve
// the error (first order in h), ratio within [1.6, 2.4].
double tracking_error(double dt, int joint, const std::vector<double> &kp) {
  SimConfig c;
  c.dt = dt;
  c.gravity = {{0, -kG, 0}};
  Simulation s(leg3(), c);
  const Trajectory traj = Trajectory::load(kWalk, s.model());
  TrackingController ctl(s.model(), traj, kp, {30, 15, 5});
  double q[3], qd[3], tau[3];
  traj.eval(0, q, qd, nullptr);
  s.set_state(q, qd);
  double worst = 0;
  const long n = std::lround(2 * traj.period() / dt);
  for (long k = 0; k < n; k++) {
    EXPECT_EQ(ctl.effort(s.time(), s.q(), s.qd(), tau), JK_OK);
    EXPECT_EQ(s.step(tau), JK_OK);
    traj.eval(s.time(), q, nullptr, nullptr);
    worst = std::max(worst, std::fabs(q[joint] - s.q()[joint]));
  }
  return worst;
}

TEST(Controller, TracksTheTrajectoryWithinTheHoldError) {
  const std::vector<double> kp = {300, 300, 100};
  jk::ModelPtr m = leg3();
  const double g[3] = {0, -kG, 0};
  jk_model_set_gravity(m.get(), g);
  jk_data *d = jk_data_create(m.get());
  const Trajectory traj = Trajectory::load(kWalk, *m);
  std::vector<double> rate(3, 0.0);
  const double e = 1e-5;
  for (double t = 0; t < traj.period(); t += 1e-3) {
    double tp[3], tm[3];
    for (double *out : {tp, tm}) {
      double q[3], qd[3], qdd[3];
      traj.eval(out == tp ? t + e : t - e, q, qd, qdd);
      ASSERT_EQ(jk_rnea(m.get(), d, q, qd, qdd, nullptr, out), JK_OK);
    }
    for (int j = 0; j < 3; j++) rate[j] = std::max(rate[j], std::fabs(tp[j] - tm[j]) / (2 * e));
  }
  jk_data_destroy(d);
  for (int j = 0; j < 3; j++) {
    const double h = 1e-3, bound = 4 * (h / 2) * rate[j] / kp[j];
    const double err = tracking_error(h, j, kp), err_half = tracking_error(h / 2, j, kp);
    std::printf("joint %d: tracking error %.3g rad at 1 ms (bound %.3g), %.3g at 0.5 ms\n", j, err, bound, err_half);
    EXPECT_LT(err, bound) << "joint " << j << ": |dtau_ff/dt| <= " << rate[j] << " N*m/s";
    EXPECT_GT(err / err_half, 1.6) << "joint " << j;
    EXPECT_LT(err / err_half, 2.4) << "joint " << j;
  }
}

// The same inputs give bit-identical states (no hidden state, no
// uninitialised memory), with contact and the controller running.
TEST(Simulation, Deterministic) {
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 2; r++) {
    Simulation s(leg3(), leg3_contact());
    const Trajectory traj = Trajectory::load(kWalk, s.model());
    TrackingController ctl(s.model(), traj, {300, 300, 100}, {30, 15, 5});
    double q[3], qd[3], tau[3];
    traj.eval(0, q, qd, nullptr);
    s.set_state(q, qd);
    for (int k = 0; k < 400; k++) {  // into mid-stance
      ASSERT_EQ(ctl.effort(s.time(), s.q(), s.qd(), tau), JK_OK);
      ASSERT_EQ(s.step(tau), JK_OK);
    }
    EXPECT_GT(s.plate_wrench()[5], 100.0) << "in stance at 0.4 s";
    runs.push_back({s.q(), s.q() + 3});
    runs.back().insert(runs.back().end(), s.qd(), s.qd() + 3);
    runs.back().insert(runs.back().end(), s.plate_wrench().begin(), s.plate_wrench().end());
  }
  EXPECT_EQ(runs[0], runs[1]);
}

// Fourier series: the derivatives are those of the series (checked against
// central differences of eval's own positions), and the stride repeats.
TEST(Trajectory, PeriodicWithConsistentDerivatives) {
  jk::ModelPtr m = leg3();
  const Trajectory traj = Trajectory::load(kWalk, *m);
  EXPECT_DOUBLE_EQ(traj.period(), 1.1);
  const double e = 1e-4;
  for (double t : {0.0, 0.31, 0.77, 1.05}) {
    double q[3], qd[3], qdd[3], qp[3], qm[3], qT[3];
    traj.eval(t, q, qd, qdd);
    traj.eval(t + e, qp, nullptr, nullptr);
    traj.eval(t - e, qm, nullptr, nullptr);
    traj.eval(t + 3 * traj.period(), qT, nullptr, nullptr);
    for (int j = 0; j < 3; j++) {
      // central-difference errors: e^2/6 q''' and e^2/12 q'''' (|q'''| < 1e3)
      EXPECT_NEAR(qd[j], (qp[j] - qm[j]) / (2 * e), 1e-4);
      EXPECT_NEAR(qdd[j], (qp[j] - 2 * q[j] + qm[j]) / (e * e), 1e-2);
      EXPECT_NEAR(qT[j], q[j], 1e-12);
    }
  }
}

// ---------------------------------------------------------------- bad config

// The error message must start with what is wrong (the parameter's name).
template <class F>
void expect_config_error(F f, const std::string &starts_with) {
  try {
    f();
    ADD_FAILURE() << "no ConfigError; expected one starting with '" << starts_with << "'";
  } catch (const ConfigError &e) {
    EXPECT_EQ(std::string(e.what()).rfind(starts_with, 0), 0u) << "message: " << e.what();
  }
}

TEST(BadConfig, SimulationNamesTheParameter) {
  struct Case {
    std::string expect;
    void (*edit)(SimConfig &);
  };
  const Case cases[] = {
      {"contact_link", [](SimConfig &c) { c.contact.link = "no_such_link"; }},
      {"contact_points", [](SimConfig &c) { c.contact.points.clear(); }},
      {"contact_points[1]", [](SimConfig &c) { c.contact.points[1][0] = NAN; }},
      {"ground_point", [](SimConfig &c) { c.contact.ground_point[2] = INFINITY; }},
      {"ground_normal", [](SimConfig &c) { c.contact.ground_normal = {{0, 0, 0}}; }},
      {"ground_normal", [](SimConfig &c) { c.contact.ground_normal[0] = NAN; }},
      {"ground_velocity", [](SimConfig &c) { c.contact.ground_velocity = {{0, 0.5, 0}}; }},
      {"stiffness", [](SimConfig &c) { c.contact.stiffness = -1; }},
      {"damping", [](SimConfig &c) { c.contact.damping = NAN; }},
      {"friction", [](SimConfig &c) { c.contact.friction = -0.1; }},
      {"slip_velocity", [](SimConfig &c) { c.contact.slip_velocity = 0; }},
      {"dt", [](SimConfig &c) { c.dt = 0; }},
      {"dt", [](SimConfig &c) { c.dt = NAN; }},
      {"substeps", [](SimConfig &c) { c.substeps = 0; }},
      {"gravity", [](SimConfig &c) { c.gravity[1] = INFINITY; }},
      {"base_trajectory", [](SimConfig &c) { c.base_path = Trajectory(1.1, {{0.0}, {0.0}}); }},
  };
  for (const Case &k : cases) {
    SimConfig c = leg3_contact();
    k.edit(c);
    expect_config_error([&] { Simulation s(leg3(), c); }, k.expect);
  }
  Simulation s(leg3(), leg3_contact());
  const double bad[3] = {0, NAN, 0}, ok[3] = {0, 0, 0};
  expect_config_error([&] { s.set_state(bad, ok); }, "initial state");
  expect_config_error([&] { s.set_state(ok, bad); }, "initial state");
  const double tau[3] = {0, NAN, 0};
  EXPECT_NE(s.step(tau), JK_OK) << "non-finite effort";
  EXPECT_EQ(s.steps(), 0) << "a failed step leaves the state";
}

TEST(BadConfig, TrajectoryFileAndGains) {
  jk::ModelPtr m = leg3();
  const std::string dir = testing::TempDir();
  auto file = [&](const std::string &name, const std::string &text) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << text;
    return path;
  };
  const std::string head = "# comment\njoint,period,c0,c1,s1\n";
  const std::string rows = "hip_joint,1.1,0.1,0.2,0.3\nknee_joint,1.1,0.1,0.2,0.3\n";
  expect_config_error([&] { Trajectory::load(dir + "/missing.csv", *m); }, "trajectory " + dir + "/missing.csv: cannot open");
  const std::string no_ankle = file("no_ankle.csv", head + rows);
  expect_config_error([&] { Trajectory::load(no_ankle, *m); }, "trajectory " + no_ankle + ": no row for joint ankle_joint");
  const std::string text = file("text.csv", head + rows + "ankle_joint,1.1,0.1,x,0.3\n");
  expect_config_error([&] { Trajectory::load(text, *m); }, "trajectory " + text + ":5: column 4");
  const std::string unknown = file("unknown.csv", head + rows + "toe_joint,1.1,0,0,0\n");
  expect_config_error([&] { Trajectory::load(unknown, *m); }, "trajectory " + unknown + ":5:");
  const std::string period = file("period.csv", head + rows + "ankle_joint,1.2,0,0,0\n");
  expect_config_error([&] { Trajectory::load(period, *m); }, "trajectory " + period + ":5: period differs");
  const std::string zero = file("zero.csv", "joint,period,c0\nhip_joint,0,0\nknee_joint,0,0\nankle_joint,0,0\n");
  expect_config_error([&] { Trajectory::load(zero, *m); }, "trajectory " + zero + ": period must be");
  const std::string header = file("header.csv", rows);
  expect_config_error([&] { Trajectory::load(header, *m); }, "trajectory " + header + ":1: expected the header");
  // a base path: rows x, y, z under "axis", a missing one 0
  const std::string path = file("path.csv", "axis,period,c0,c1,s1\ny,1.1,0.1,0.2,0.3\n");
  double p[3];
  Trajectory::load_path(path).eval(0.0, p, nullptr, nullptr);
  EXPECT_EQ(p[0], 0.0);
  EXPECT_NEAR(p[1], 0.3, 1e-15);
  EXPECT_EQ(p[2], 0.0);
  const std::string axis = file("axis.csv", "axis,period,c0\nw,1.1,0\n");
  expect_config_error([&] { Trajectory::load_path(axis); }, "base_trajectory " + axis + ":2: unknown axis 'w'");
  expect_config_error([&] { Trajectory::load_path(no_ankle); }, "base_trajectory " + no_ankle + ":2: expected the header axis");

  const Trajectory traj = Trajectory::load(kWalk, *m);
  expect_config_error([&] { TrackingController c(*m, traj, {1, 2}, {1, 2, 3}); }, "kp");
  expect_config_error([&] { TrackingController c(*m, traj, {1, 2, 3}, {1, 2, -3}); }, "kd");
  expect_config_error([&] { TrackingController c(*m, traj, {1, NAN, 3}, {1, 2, 3}); }, "kp");
}

// ---------------------------------------------------------------- mimic joints

// test/urdf/gripper_mimic.urdf: shoulder, elbow, wrist (revolute), the left
// finger (prismatic, master) with three followers: the right finger
// (multiplier 1), the knuckle (12.5, offset 0.1 rad) and the tip (following
// the knuckle: composed 10, offset 0.03 rad). Its expected adapter warnings
// (dummy inertias, a mimic on a fixed joint, an unnamed material) are
// silenced here (the adapter's tests are about them).
const std::string kGripper = std::string(JK_SOURCE_DIR) + "/test/urdf/gripper_mimic.urdf";

jk::ModelPtr gripper() {
  jk::UrdfOptions o;
  o.warn = [](const std::string &) {};
  return jk::model_from_urdf_file(kGripper, o);
}

bool is_follower(const jk_model &m, int k) { return m.body_mimic[m.dof_body[k]] >= 0; }

// How exactly the simulation keeps the couplings: it re-imposes them after
// every sub-step with the expression coupling_residual checks, so the
// residual is 0 up to a compiler's contraction of a * b + c into one fma
// (1 ulp of a value <= ~2 rad or m here). 1e-14 is a few ulps, and far below
// what the step leaves without the re-imposition: RK4's rounding, 5.7e-13
// after 1.5 s (measured), which a 1e-12 tolerance would let through.
constexpr double kCoupling = 1e-14;

// Largest coupling residual of the simulation's state over all followers:
// |q_f - (mult q_m + offset)| and |qd_f - mult qd_m|.
double coupling_residual(const Simulation &s) {
  const jk_model &m = s.model();
  double worst = 0;
  for (int i = 1; i < m.nbody; i++) {
    const int j = m.body_mimic[i];
    if (j < 0) continue;
    const int f = m.body_dofadr[i], k = m.body_dofadr[j];
    worst = std::max(worst, std::fabs(s.q()[f] - (m.body_mimic_mult[i] * s.q()[k] + m.body_mimic_offset[i])));
    worst = std::max(worst, std::fabs(s.qd()[f] - m.body_mimic_mult[i] * s.qd()[k]));
  }
  return worst;
}

// A start of the gripper off its rest, the masters moving; the followers'
// entries deliberately inconsistent (set_state must replace them).
void gripper_start(const jk_model &m, std::vector<double> &q, std::vector<double> &qd) {
  q.assign(m.nv, 5.0);
  qd.assign(m.nv, -3.0);
  const char *names[] = {"shoulder", "elbow", "wrist", "left_finger_joint"};
  const double q0[] = {0.8, -0.6, 0.4, 0.01}, qd0[] = {0.5, -1.0, 2.0, 0.02};
  for (int i = 0; i < 4; i++) {
    q[jk::joint_dof(m, names[i])] = q0[i];
    qd[jk::joint_dof(m, names[i])] = qd0[i];
  }
}

// Passive swing of the gripper; returns the largest |E(t) - E(0)| and the
// largest coupling residual over all steps (and the initial state).
void mimic_swing(double dt, double seconds, double *drift, double *coupling) {
  SimConfig c;
  c.dt = dt;
  c.substeps = 1;
  Simulation s(gripper(), c);
  std::vector<double> q, qd;
  gripper_start(s.model(), q, qd);
  s.set_state(q.data(), qd.data());
  const std::vector<double> tau(s.model().nv, 0.0);
  jk_data *d = jk_data_create(&s.model());
  const double e0 = energy(s, d);
  *drift = 0;
  *coupling = coupling_residual(s);
  const long n = std::lround(seconds / dt);
  for (long k = 0; k < n; k++) {
    ASSERT_EQ(s.step(tau.data()), JK_OK) << s.error();
    *drift = std::max(*drift, std::fabs(energy(s, d) - e0));
    *coupling = std::max(*coupling, coupling_residual(s));
  }
  jk_data_destroy(d);
}

// A passive model with mimic joints (the tree's energy with consistent
// followers is the constrained system's energy) conserves it to RK4's order:
// halving the step shrinks the drift >= 10x (16x asymptotically), and at
// 1 kHz the drift over 1.5 s stays below 1e-6 of m g l (3.9 kg x 9.81 x
// 0.75 m ~ 29 J, the scale of the potential energy exchanged), 3e-5 J. The
// couplings hold at every step to kCoupling, from an initial state whose
// followers were given inconsistent values (set_state must replace them).
TEST(Mimic, PassiveSwingConservesEnergyAndKeepsTheCouplings) {
  const double seconds = 1.5;
  double coarse, fine, c_coarse, c_fine;
  mimic_swing(2e-3, seconds, &coarse, &c_coarse);
  mimic_swing(1e-3, seconds, &fine, &c_fine);
  std::printf("mimic energy drift over %g s: %.3g J at 2 ms, %.3g J at 1 ms; coupling residual %.3g, %.3g\n",
              seconds, coarse, fine, c_coarse, c_fine);
  EXPECT_LT(fine, 3e-5) << "energy drift at 1 kHz over " << seconds << " s";
  EXPECT_GT(coarse / fine, 10.0) << "drift " << coarse << " J at 2 ms, " << fine << " J at 1 ms";
  EXPECT_LE(c_coarse, kCoupling);
  EXPECT_LE(c_fine, kCoupling);
}

// States (q then qd) after each of n steps of the gripper from
// gripper_start with tau held; also checks the couplings at every step.
std::vector<std::vector<double>> gripper_run(const std::vector<double> &tau, int n) {
  Simulation s(gripper(), SimConfig());
  const int nv = s.model().nv;
  std::vector<double> q, qd;
  gripper_start(s.model(), q, qd);
  s.set_state(q.data(), qd.data());
  std::vector<std::vector<double>> out;
  for (int k = 0; k < n; k++) {
    EXPECT_EQ(s.step(tau.data()), JK_OK) << s.error();
    EXPECT_LE(coupling_residual(s), kCoupling) << "step " << k;
    out.emplace_back(s.q(), s.q() + nv);
    out.back().insert(out.back().end(), s.qd(), s.qd() + nv);
  }
  return out;
}

double max_difference(const std::vector<std::vector<double>> &a, const std::vector<std::vector<double>> &b) {
  double d = 0;
  for (size_t k = 0; k < a.size(); k++)
    for (size_t i = 0; i < a[k].size(); i++) d = std::max(d, std::fabs(a[k][i] - b[k][i]));
  return d;
}

// An effort at a follower acts on its master by virtual work: tau_a at the
// knuckle (multiplier 12.5) and tau_b at the tip (composed multiplier 10)
// move the gripper as 12.5 tau_a + 10 tau_b at the left finger would (with
// the same effort at the shoulder in both runs). The constrained solve folds
// the first into the second before anything else, so the runs differ by at
// most the rounding of that sum: 1e-12 on O(1) states. And the follower
// efforts must matter: without them the finger ends > 1e-4 m elsewhere
// (0.04 N on ~0.1 kg for 0.5 s would move it centimetres).
TEST(Mimic, EffortAtAFollowerActsOnItsMasterTimesTheMultiplier) {
  jk::ModelPtr probe = gripper();
  const jk_model &m = *probe;
  const int finger = jk::joint_dof(m, "left_finger_joint"), knuckle = jk::joint_dof(m, "knuckle_joint"),
            tip = jk::joint_dof(m, "tip_joint");
  const double ka = m.body_mimic_mult[m.dof_body[knuckle]], kb = m.body_mimic_mult[m.dof_body[tip]];
  ASSERT_EQ(ka, 12.5);
  ASSERT_DOUBLE_EQ(kb, 10.0);
  ASSERT_EQ(m.body_mimic[m.dof_body[tip]], m.dof_body[finger]) << "the chain is composed";
  const double tau_a = 0.004, tau_b = -0.001;  // N*m: 0.04 N at the finger
  std::vector<double> at_followers(m.nv, 0.0);
  at_followers[jk::joint_dof(m, "shoulder")] = 1.5;
  std::vector<double> at_master = at_followers, without = at_followers;
  at_followers[knuckle] = tau_a;
  at_followers[tip] = tau_b;
  at_master[finger] = ka * tau_a + kb * tau_b;
  const int n = 500;
  const auto a = gripper_run(at_followers, n), b = gripper_run(at_master, n), c = gripper_run(without, n);
  const double diff = max_difference(a, b), moved = std::fabs(a.back()[finger] - c.back()[finger]);
  std::printf("follower efforts vs folded at the master: max state difference %.3g over 0.5 s; "
              "without them the finger ends %.3g m elsewhere\n", diff, moved);
  EXPECT_LE(diff, 1e-12);
  EXPECT_GT(moved, 1e-4);
}

// A trajectory for the gripper's masters (shoulder, elbow, wrist, finger),
// period 1 s; the followers' rows are nonsense (large, and inconsistent with
// the couplings) unless `zero_followers`: the controller must ignore them.
Trajectory gripper_trajectory(const jk_model &m, bool zero_followers) {
  std::vector<std::vector<double>> coef(m.nv);
  for (int k = 0; k < m.nv; k++)
    coef[k] = zero_followers && is_follower(m, k) ? std::vector<double>{0.0} : std::vector<double>{0.7, 0.5, 0.3};
  coef[jk::joint_dof(m, "shoulder")] = {0.3, 0.4, -0.2, 0.05, 0.1};
  coef[jk::joint_dof(m, "elbow")] = {-0.5, 0.3, 0.2};
  coef[jk::joint_dof(m, "wrist")] = {0.0, 0.0, 1.0};
  coef[jk::joint_dof(m, "left_finger_joint")] = {0.02, 0.01, 0.005};
  return Trajectory(1.0, coef);
}

// PD gains per joint, about critically damped on each coordinate's own
// inertia (shoulder ~0.5 kg m^2, elbow ~0.1, wrist ~5e-4, finger ~0.15 kg
// with its followers): loop frequencies 14 to 30 rad/s, kd h / inertia <=
// 0.07 at h = 1 ms (well inside the hold's stability). The followers' gains
// are absurd (1e6: kd h / inertia ~ 1e5 would explode at once) to show they
// are ignored.
std::vector<double> gripper_gains(const jk_model &m, bool kd) {
  std::vector<double> g(m.nv, 1e6);
  const char *names[] = {"shoulder", "elbow", "wrist", "left_finger_joint"};
  const double kp[] = {100, 50, 0.5, 100}, kdv[] = {15, 5, 0.03, 5};
  for (int i = 0; i < 4; i++) g[jk::joint_dof(m, names[i])] = kd ? kdv[i] : kp[i];
  return g;
}

// The controller's feed-forward on a mimic model. On the reference (q = q_d,
// qd = qd_d: the PD terms vanish) its efforts give exactly the reference
// acceleration, followers included (made consistent from the masters'
// references), through the constrained forward dynamics: to 1e-9 relative
// (the folded RNEA and the constrained solve are two algorithms, a few
// hundred operations through a solve of condition ~1e4). This fails if the
// feed-forward is not folded, if the followers keep efforts besides the
// fold (counted twice), or if the followers' reference rows are used. Those
// rows change nothing (bit-identical efforts), and the followers get 0.
TEST(Mimic, ControllerFeedForwardGivesTheReferenceAcceleration) {
  jk::ModelPtr m = gripper();
  const int nv = m->nv;
  const Trajectory traj = gripper_trajectory(*m, false);
  TrackingController ctl(*m, traj, gripper_gains(*m, false), gripper_gains(*m, true));
  TrackingController ctl0(*m, gripper_trajectory(*m, true), gripper_gains(*m, false), gripper_gains(*m, true));
  jk_model_set_gravity(m.get(), SimConfig().gravity.data());
  jk_data *d = jk_data_create(m.get());
  for (double t : {0.0, 0.17, 0.5, 0.83}) {
    std::vector<double> q(nv), qd(nv), qdd(nv), tau(nv), tau0(nv), a(nv);
    traj.eval(t, q.data(), qd.data(), qdd.data());
    jk_mimic_q(m.get(), q.data());
    jk_mimic_v(m.get(), qd.data());
    jk_mimic_v(m.get(), qdd.data());
    ASSERT_EQ(ctl.effort(t, q.data(), qd.data(), tau.data()), JK_OK) << ctl.error();
    ASSERT_EQ(ctl0.effort(t, q.data(), qd.data(), tau0.data()), JK_OK) << ctl0.error();
    EXPECT_EQ(tau, tau0) << "a follower's reference row must be ignored, t = " << t;
    ASSERT_EQ(jk_aba(m.get(), d, q.data(), qd.data(), tau.data(), nullptr, a.data()), JK_OK) << d->error;
    for (int k = 0; k < nv; k++) {
      if (is_follower(*m, k)) {
        EXPECT_EQ(tau[k], 0.0) << "follower " << k << " is not commanded";
      }
      EXPECT_NEAR(a[k], qdd[k], 1e-9 * std::max(1.0, std::fabs(qdd[k]))) << "joint " << k << ", t = " << t;
    }
  }
  jk_data_destroy(d);
}

// Round trip on a mimic model: simulate the tracking controller, and at
// every step the folded inverse dynamics (jk_rnea at the simulated q, qd and
// jk_aba's qdd, then jk_mimic_fold) give back the folded applied efforts at
// the independent joints. Tolerance 1e-9 of the largest folded effort
// (rounding of the two algorithms; the finger's generalized force is ~1e-3
// of the shoulder's, so a per-joint relative bound would measure the
// shoulder's rounding against the finger's size). The controller also
// tracks: each joint stays within 0.02 rad (revolute) or 2 mm (the finger)
// of the reference, times the multiplier for a follower -- a loose bound
// (measured: 4 % of it; the zero-order hold's lag, see
// Controller.TracksTheTrajectoryWithinTheHoldError), there to catch a
// controller that fights the couplings or uses the followers' gains (1e6),
// which diverges within steps.
TEST(Mimic, RoundTripThroughFoldedInverseDynamics) {
  Simulation s(gripper(), SimConfig());
  const jk_model &m = s.model();
  const int nv = m.nv;
  const Trajectory traj = gripper_trajectory(m, false);
  TrackingController ctl(m, traj, gripper_gains(m, false), gripper_gains(m, true));
  jk_data *d = jk_data_create(&m);
  std::vector<double> q(nv), qd(nv), tau(nv), qdd(nv), id(nv), folded(nv);
  traj.eval(0, q.data(), qd.data(), nullptr);
  s.set_state(q.data(), qd.data());  // the followers from the masters
  const int finger = jk::joint_dof(m, "left_finger_joint");
  double worst_id = 0, worst_track = 0;
  for (int k = 0; k < 1000; k++) {
    ASSERT_EQ(ctl.effort(s.time(), s.q(), s.qd(), tau.data()), JK_OK) << ctl.error();
    ASSERT_EQ(jk_aba(&m, d, s.q(), s.qd(), tau.data(), nullptr, qdd.data()), JK_OK) << d->error;
    ASSERT_EQ(jk_rnea(&m, d, s.q(), s.qd(), qdd.data(), nullptr, id.data()), JK_OK) << d->error;
    jk_mimic_fold(&m, id.data());
    folded = tau;
    jk_mimic_fold(&m, folded.data());
    double scale = 1.0;
    for (int j = 0; j < nv; j++) scale = std::max(scale, std::fabs(folded[j]));
    for (int j = 0; j < nv; j++) {
      if (is_follower(m, j)) continue;
      EXPECT_NEAR(id[j], folded[j], 1e-9 * scale) << "joint " << j << ", step " << k;
      worst_id = std::max(worst_id, std::fabs(id[j] - folded[j]) / scale);
    }
    ASSERT_EQ(s.step(tau.data()), JK_OK) << s.error();
    traj.eval(s.time(), q.data(), nullptr, nullptr);
    jk_mimic_q(&m, q.data());
    for (int j = 0; j < nv; j++) {
      const bool f = is_follower(m, j);
      const int master = f ? m.body_dofadr[m.body_mimic[m.dof_body[j]]] : j;
      const double mult = f ? std::fabs(m.body_mimic_mult[m.dof_body[j]]) : 1.0;
      const double bound = (master == finger ? 2e-3 : 2e-2) * mult;
      EXPECT_LT(std::fabs(q[j] - s.q()[j]), bound) << "joint " << j << ", step " << k;
      worst_track = std::max(worst_track, std::fabs(q[j] - s.q()[j]) / bound);
    }
  }
  std::printf("mimic round trip: inverse dynamics vs folded applied efforts %.3g (relative); "
              "worst tracking error %.3g of its bound\n", worst_id, worst_track);
  jk_data_destroy(d);
}

// Trajectory files for a mimic model: the followers' rows may be left out
// (the controller ignores them anyway); an independent joint's may not.
TEST(Trajectory, MimicFollowerRowsAreOptional) {
  jk::ModelPtr m = gripper();
  const std::string dir = testing::TempDir();
  const std::string masters = "joint,period,c0,c1,s1\nshoulder,1,0.1,0.2,0.3\nelbow,1,0,0,0\nwrist,1,0,0,0\n";
  const std::string ok = dir + "/gripper_ok.csv", bad = dir + "/gripper_bad.csv";
  std::ofstream(ok) << masters << "left_finger_joint,1,0.02,0,0.01\ntip_joint,1,3,0,0\n";
  std::ofstream(bad) << masters << "right_finger_joint,1,0.02,0,0.01\n";
  const Trajectory t = Trajectory::load(ok, *m);
  EXPECT_EQ(t.size(), m->nv);
  std::vector<double> q(m->nv);
  t.eval(0.25, q.data(), nullptr, nullptr);
  EXPECT_NEAR(q[jk::joint_dof(*m, "shoulder")], 0.1 + 0.3, 1e-15);
  EXPECT_EQ(q[jk::joint_dof(*m, "knuckle_joint")], 0.0) << "a missing follower row is 0";
  expect_config_error([&] { Trajectory::load(bad, *m); }, "trajectory " + bad + ": no row for joint left_finger_joint");
}

// The exoskeleton's configuration errors name the parameter
TEST(Exoskeleton, BadConfigNamesTheParameter) {
  jk::ModelPtr m = leg3();
  expect_config_error([&] { Exoskeleton(*m, {}, 50, 0.05); }, "device_joints: empty");
  expect_config_error([&] { Exoskeleton(*m, {"knee_joint", "elbow"}, 50, 0.05); }, "device_joints: ");
  expect_config_error([&] { Exoskeleton(*m, {"knee_joint", "knee_joint"}, 50, 0.05); }, "device_joints: joint knee_joint named twice");
  expect_config_error([&] { Exoskeleton(*m, {"knee_joint"}, 0, 0.05); }, "device_max_effort: must be finite and > 0");
  expect_config_error([&] { Exoskeleton(*m, {"knee_joint"}, 50, NAN); }, "device_command_timeout: must be finite and > 0");
}

// A command names some of the device's joints (the others 0), is clamped to
// the limit, held, and dropped to 0 after the timeout; a bad one is refused
// with the reason and the previous one stays
TEST(Exoskeleton, CommandsLimitsAndTimeout) {
  jk::ModelPtr m = leg3();
  const int hip = jk::joint_dof(*m, "hip_joint"), knee = jk::joint_dof(*m, "knee_joint"), ankle = jk::joint_dof(*m, "ankle_joint");
  Exoskeleton exo(*m, {"knee_joint", "ankle_joint"}, 40.0, 0.05);
  EXPECT_TRUE(exo.driven(knee) && exo.driven(ankle) && !exo.driven(hip));
  for (double e : exo.effort(0.0)) EXPECT_EQ(e, 0.0);  // nothing commanded yet
  EXPECT_EQ(exo.command({"ankle_joint"}, {-12.5}, 1.0), "");
  EXPECT_EQ(exo.effort(1.0)[ankle], -12.5);
  EXPECT_EQ(exo.effort(1.0)[knee], 0.0);
  EXPECT_EQ(exo.command({"knee_joint", "ankle_joint"}, {55.0, -3.0}, 2.0), "");
  EXPECT_EQ(exo.effort(2.0)[knee], 40.0);  // clamped to the actuator's limit
  EXPECT_EQ(exo.saturated(), 1);
  EXPECT_EQ(exo.command({"hip_joint"}, {1.0}, 2.01), "joint 'hip_joint' has no actuator");
  EXPECT_EQ(exo.command({"toe"}, {1.0}, 2.01), "unknown joint 'toe'");
  EXPECT_EQ(exo.command({"knee_joint", "knee_joint"}, {1.0, 2.0}, 2.01), "joint 'knee_joint' named twice");
  EXPECT_EQ(exo.command({"knee_joint"}, {NAN}, 2.01), "non-finite effort for joint 'knee_joint'");
  EXPECT_EQ(exo.command({"knee_joint"}, {}, 2.01), "0 efforts for 1 names");
  EXPECT_EQ(exo.effort(2.05)[knee], 40.0);  // the last good one, still within the timeout
  EXPECT_EQ(exo.effort(2.0501)[knee], 0.0);  // then nothing
  EXPECT_EQ(exo.effort(2.0501)[ankle], 0.0);
  const double human[3] = {1, 2, 3};
  double total[3];
  exo.apply(human, 2.02, total);
  EXPECT_EQ(total[hip], 1.0);
  EXPECT_EQ(total[knee], 2.0 + 40.0);
  EXPECT_EQ(total[ankle], 3.0 - 3.0);
  // an adapting human lowers its efforts by what the device applied
  double adapted[3] = {1, 2, 3};
  exo.relieve(adapted);
  EXPECT_EQ(adapted[hip], 1.0);
  EXPECT_EQ(adapted[knee], 2.0 - 40.0);
  EXPECT_EQ(adapted[ankle], 3.0 + 3.0);
}

// leg3 tracking its walk (the controller is the human) with the exoskeleton
// adding a torque at the knee and the ankle: the motion is that of human +
// device (inverse dynamics of the simulated acceleration gives the total
// applied, 1e-9 of the largest effort: ABA and RNEA rounding), so inverse
// dynamics minus the device's effort is the human's; and the human's
// tracking feedback takes the assist over: the motion stays on its
// trajectory, so the human's own mean ankle effort falls by about the
// device's constant 5 N m there (within 10 %: the knee's oscillating device
// torque and the changed tracking errors couple into the ankle).
TEST(Exoskeleton, HumanPlusDeviceMovesTheModel) {
  SimConfig c;
  c.gravity = {{0, -kG, 0}};
  Simulation s(leg3(), c);
  const jk_model &m = s.model();
  const Trajectory traj = Trajectory::load(kWalk, m);
  TrackingController human(m, traj, {300, 300, 100}, {30, 15, 5});
  Exoskeleton exo(m, {"knee_joint", "ankle_joint"}, 30.0, 0.05);
  const int knee = jk::joint_dof(m, "knee_joint"), ankle = jk::joint_dof(m, "ankle_joint");
  jk_data *d = jk_data_create(&m);
  double q[3], qd[3], h[3], total[3], qdd[3], id[3];
  traj.eval(0, q, qd, nullptr);
  s.set_state(q, qd);
  double worst = 0, human_ankle_with = 0;
  for (int k = 0; k < 1000; k++) {
    const double t = s.time();
    ASSERT_EQ(exo.command({"knee_joint", "ankle_joint"}, {2.0 * std::sin(6 * t), 5.0}, t), "");
    ASSERT_EQ(human.effort(t, s.q(), s.qd(), h), JK_OK);
    exo.apply(h, t, total);
    ASSERT_EQ(jk_aba(&m, d, s.q(), s.qd(), total, nullptr, qdd), JK_OK);
    ASSERT_EQ(jk_rnea(&m, d, s.q(), s.qd(), qdd, nullptr, id), JK_OK);
    const std::vector<double> &dev = exo.last_effort();
    double scale = 1.0;
    for (int j = 0; j < 3; j++) scale = std::max(scale, std::fabs(total[j]));
    for (int j = 0; j < 3; j++) worst = std::max(worst, std::fabs((id[j] - dev[j]) - h[j]) / scale);
    if (k >= 500) human_ankle_with += h[ankle];
    ASSERT_EQ(s.step(total), JK_OK) << s.error();
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NE(exo.effort(s.time())[knee], 0.0);
  // the same walk without the device, over the same last half second
  Simulation s0(leg3(), c);
  TrackingController human0(m, traj, {300, 300, 100}, {30, 15, 5});
  s0.set_state(q, qd);
  double human_ankle_without = 0;
  for (int k = 0; k < 1000; k++) {
    ASSERT_EQ(human0.effort(s0.time(), s0.q(), s0.qd(), h), JK_OK);
    if (k >= 500) human_ankle_without += h[ankle];
    ASSERT_EQ(s0.step(h), JK_OK);
  }
  const double drop = (human_ankle_without - human_ankle_with) / 500;
  std::printf("exoskeleton: human's mean ankle effort lower by %.3f N m with a 5 N m device torque\n", drop);
  EXPECT_NEAR(drop, 5.0, 0.5);
  jk_data_destroy(d);
}

#ifdef JK_COUNT_ALLOC
TEST(SimulationAlloc, HookCountsAllocations) {
  g_allocs = 0;
  g_counting = true;
  void *volatile ptr = malloc(16);
  g_counting = false;
  free(ptr);
  EXPECT_EQ(g_allocs.load(), 1);
}

// Steps with contact and the controller, through swing and stance, allocate
// nothing.
TEST(SimulationAlloc, StepAndControllerDoNotAllocate) {
  Simulation s(leg3(), leg3_contact());
  const Trajectory traj = Trajectory::load(kWalk, s.model());
  TrackingController ctl(s.model(), traj, {300, 300, 100}, {30, 15, 5});
  double q[3], qd[3], tau[3];
  traj.eval(0, q, qd, nullptr);
  s.set_state(q, qd);
  double loaded = 0;
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < 1100; k++) {
    ctl.effort(s.time(), s.q(), s.qd(), tau);
    s.step(tau);
    loaded = std::max(loaded, s.plate_wrench()[5]);
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GT(loaded, 100.0) << "the stride must include stance";
}

// The exoskeleton's commands and its sum allocate nothing either.
TEST(SimulationAlloc, ExoskeletonDoesNotAllocate) {
  jk::ModelPtr m = leg3();
  Exoskeleton exo(*m, {"knee_joint", "ankle_joint"}, 30.0, 0.05);
  const std::vector<std::string> names = {"ankle_joint", "knee_joint"};
  std::vector<double> effort = {1.0, 2.0};
  const double human[3] = {1, 2, 3};
  double total[3];
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < 100; k++) {
    effort[0] = 0.1 * k;
    exo.command(names, effort, 0.001 * k);
    exo.apply(human, 0.001 * k, total);
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(total[jk::joint_dof(*m, "ankle_joint")], 3.0 + 9.9);
}

// The same for a model with mimic joints (constrained solve, couplings
// re-imposed, folded feed-forward).
TEST(SimulationAlloc, MimicStepAndControllerDoNotAllocate) {
  Simulation s(gripper(), SimConfig());
  const Trajectory traj = gripper_trajectory(s.model(), false);
  TrackingController ctl(s.model(), traj, gripper_gains(s.model(), false), gripper_gains(s.model(), true));
  std::vector<double> q(s.model().nv), qd(s.model().nv), tau(s.model().nv);
  traj.eval(0, q.data(), qd.data(), nullptr);
  s.set_state(q.data(), qd.data());
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < 500; k++) {
    ctl.effort(s.time(), s.q(), s.qd(), tau.data());
    s.step(tau.data());
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(s.steps(), 500) << "every step must have succeeded";
}
#endif

}  // namespace
