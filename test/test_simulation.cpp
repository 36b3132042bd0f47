// src/sim/simulation.{h,cpp}: the simulator's dynamics, contact, trajectory
// and controller, checked against physics and closed forms (energy, static
// equilibrium, Coulomb sliding, the stated contact law computed here
// independently) and for bad configuration; built a second time with
// JK_COUNT_ALLOC for the no-allocation proof.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "simulation.h"

#ifdef JK_COUNT_ALLOC
#include "alloc_counter.h"
#endif

namespace {

using jk::sim::ConfigError;
using jk::sim::ContactConfig;
using jk::sim::SimConfig;
using jk::sim::Simulation;
using jk::sim::Trajectory;
using jk::sim::TrackingController;
using jk::sim::Vec3;

const std::string kLeg3 = std::string(JK_SOURCE_DIR) + "/urdf/leg3.urdf";
const std::string kWalk = std::string(JK_SOURCE_DIR) + "/data/leg3_walk_fourier.csv";
constexpr double kG = 9.81;

jk::ModelPtr leg3() { return jk::model_from_urdf_file(kLeg3); }

// leg3 with config/sim_leg3.yaml's contact (heel and ball of the foot on the
// sole, ground 0.90 m below the hip, belt at -1 m/s)
SimConfig leg3_contact() {
  SimConfig c;
  c.gravity = {{0, -kG, 0}};
  c.contact.link = "foot";
  c.contact.points = {{{-0.04, -0.06825, 0}}, {{0.17, -0.06825, 0}}};
  c.contact.ground_point = {{0, -0.90, 0}};
  c.contact.ground_normal = {{0, 1, 0}};
  c.contact.ground_velocity = {{-1.0, 0, 0}};
  return c;
}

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

// The plate wrench equals the stated contact law applied to each point,
// computed here from the core's forward kinematics and central differences
// of the point positions (for the velocities), summed, moved to the plate
// origin and turned into plate axes. Tolerance: the central differences with
// eps = 1e-6 are exact to ~1e-12 m/s, the damper turns that into ~1e-9 N.
TEST(Simulation, PlateWrenchIsTheSumOfPointForcesAboutThePlateOrigin) {
  SimConfig c = leg3_contact();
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
      for (int i = 0; i < 3; i++) x[i] = R[3 * i] * p_link[0] + R[3 * i + 1] * p_link[1] + R[3 * i + 2] * p_link[2] + p[i];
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
      for (int i = 0; i < 3; i++) v[i] = (xp[i] - xm[i]) / (2 * eps) - c.contact.ground_velocity[i];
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
      EXPECT_NEAR(w[i], Np[i], tol) << "moment " << i << " at t = " << t;
      EXPECT_NEAR(w[3 + i], Fp[i], tol) << "force " << i << " at t = " << t;
    }
  }
  EXPECT_GE(checked, 4) << "the poses must load both points";
  jk_data_destroy(d);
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

  const Trajectory traj = Trajectory::load(kWalk, *m);
  expect_config_error([&] { TrackingController c(*m, traj, {1, 2}, {1, 2, 3}); }, "kp");
  expect_config_error([&] { TrackingController c(*m, traj, {1, 2, 3}, {1, 2, -3}); }, "kd");
  expect_config_error([&] { TrackingController c(*m, traj, {1, NAN, 3}, {1, 2, 3}); }, "kp");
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
#endif

}  // namespace
