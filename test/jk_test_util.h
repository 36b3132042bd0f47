// Shared by the core's tests (test/test_<source>.cpp, one per src/core/
// source): hand-built models (no URDF), random states, the primer's two-link
// equations in closed form, the random cases of the invariant tests, the
// state of the bad-input tests and comparison helpers. The KDL comparison
// machinery is in kdl_compare.h.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"

namespace jkt {

using Model = jk::ModelPtr;
using Data = jk::DataPtr;

// The primer's planar two-link system (section 3.1): link i of length l_i,
// centre of mass at r_i from its proximal joint, mass m_i, central inertia
// I_i about z; revolute +z joints, links along +x at q = 0, gravity -y.
struct TwoLink {
  double l1 = 0.42, r1 = 0.18, m1 = 7.2, I1 = 0.13;
  double r2 = 0.19, m2 = 3.3, I2 = 0.05, g = 9.81;
};

inline Model make_two_link(const TwoLink &p) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  jk_builder_add_link(b, &root);
  jk_link_def l1 = jk_default_link_def();
  l1.name = "link1";
  l1.parent = 0;
  l1.joint_name = "joint1";
  l1.joint_type = JK_JOINT_REVOLUTE;
  l1.mass = p.m1;
  l1.com[0] = p.r1;
  l1.inertia[0] = 1e-4;  // a thin rod about its length
  l1.inertia[1] = p.I1;
  l1.inertia[2] = p.I1;
  jk_builder_add_link(b, &l1);
  jk_link_def l2 = l1;
  l2.name = "link2";
  l2.parent = 1;
  l2.joint_name = "joint2";
  l2.joint_pos[0] = p.l1;
  l2.mass = p.m2;
  l2.com[0] = p.r2;
  l2.inertia[1] = p.I2;
  l2.inertia[2] = p.I2;
  jk_builder_add_link(b, &l2);
  double g[3] = {0, -p.g, 0};
  jk_builder_set_gravity(b, g);
  jk_model *m = jk_builder_finish(b);
  EXPECT_NE(m, nullptr) << jk_builder_error(b);
  jk_builder_destroy(b);
  return Model(m);
}

inline void random_rotation(std::mt19937 &rng, double R[9]) {
  std::normal_distribution<double> n(0, 1);
  const double q[4] = {n(rng), n(rng), n(rng), n(rng)};
  jk_quat_to_rot(R, q);  // normalises
}

// Random full inertia about the com: random principal moments obeying the
// triangle inequality, rotated by a random rotation.
inline void random_inertia(std::mt19937 &rng, double out[6]) {
  std::uniform_real_distribution<double> u(0.01, 0.5);
  double a = u(rng), b = u(rng), c;
  do c = u(rng); while (c > a + b || a > b + c || b > a + c);
  double R[9];
  random_rotation(rng, R);
  double D[3] = {a, b, c}, I[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      I[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) I[3 * i + j] += R[3 * i + k] * D[k] * R[3 * j + k];
    }
  out[0] = I[0]; out[1] = I[4]; out[2] = I[8]; out[3] = I[1]; out[4] = I[2]; out[5] = I[5];
}

// Random tree of n moving links with every joint type (types bitmask of
// allowed: 1 revolute, 2 prismatic, 4 planar, 8 floating, 16 fixed) and a
// floating or fixed root.
inline Model random_model(std::mt19937 &rng, int n, unsigned types, bool floating_root) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), mass(0.1, 5);
  std::normal_distribution<double> nd(0, 1);
  jk_builder *b = jk_builder_create();
  std::vector<std::string> names;
  for (int i = 0; i <= n; i++) names.push_back("l" + std::to_string(i));
  std::vector<std::string> jnames;
  for (int i = 0; i <= n; i++) jnames.push_back("j" + std::to_string(i));
  std::vector<jk_joint_type> allowed;
  if (types & 1) allowed.push_back(JK_JOINT_REVOLUTE);
  if (types & 2) allowed.push_back(JK_JOINT_PRISMATIC);
  if (types & 4) allowed.push_back(JK_JOINT_PLANAR);
  if (types & 8) allowed.push_back(JK_JOINT_FLOATING);
  if (types & 16) allowed.push_back(JK_JOINT_FIXED);
  for (int i = 0; i <= n; i++) {
    jk_link_def d = jk_default_link_def();
    d.name = names[i].c_str();
    d.joint_name = jnames[i].c_str();
    if (i == 0) {
      d.parent = -1;
      d.joint_type = floating_root ? JK_JOINT_FLOATING : JK_JOINT_FIXED;
    } else {
      d.parent = std::uniform_int_distribution<int>(0, i - 1)(rng);
      d.joint_type = allowed[std::uniform_int_distribution<size_t>(0, allowed.size() - 1)(rng)];
      // a fixed joint as the only joint would leave a model without dofs
      if (i == 1 && d.joint_type == JK_JOINT_FIXED && !floating_root) d.joint_type = JK_JOINT_REVOLUTE;
    }
    for (double &x : d.joint_pos) x = u(rng);
    random_rotation(rng, d.joint_rot);
    for (double &x : d.axis) x = nd(rng);
    if (rng() % 2) {  // half the joints on a coordinate axis, either sign
      int k = (int)(rng() % 3);
      d.axis[0] = d.axis[1] = d.axis[2] = 0;
      d.axis[k] = rng() % 2 ? 1 : -1;
    }
    d.mass = mass(rng);
    for (double &x : d.com) x = u(rng);
    random_inertia(rng, d.inertia);
    int rc = jk_builder_add_link(b, &d);
    EXPECT_GE(rc, 0) << jk_builder_error(b);
  }
  double g[3] = {u(rng), u(rng), -9.81};
  jk_builder_set_gravity(b, g);
  jk_model *m = jk_builder_finish(b);
  EXPECT_NE(m, nullptr) << jk_builder_error(b);
  jk_builder_destroy(b);
  return Model(m);
}

// Random configuration (unit quaternions for floating joints).
inline std::vector<double> random_q(std::mt19937 &rng, const jk_model *m) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::normal_distribution<double> nd(0, 1);
  std::vector<double> q(m->nq);
  for (double &x : q) x = u(rng);
  for (int i = 1; i < m->nbody; i++)
    if (m->body_jnttype[i] == JK_JOINT_FLOATING) {
      double *qu = q.data() + m->body_qadr[i] + 3, s = 0;
      for (int k = 0; k < 4; k++) {
        qu[k] = nd(rng);
        s += qu[k] * qu[k];
      }
      for (int k = 0; k < 4; k++) qu[k] /= std::sqrt(s);
    }
  return q;
}

inline std::vector<double> random_vec(std::mt19937 &rng, int n, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double &x : v) x = u(rng);
  return v;
}

inline double max_abs(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s = std::max(s, std::fabs(x));
  return s;
}

// The primer's two-link equations in closed form (section 3.1, expanded
// equations; absolute segment angles th1 = q1, th2 = q1 + q2): tau, M, C, G
// in the URDF coordinates. Used by test_rnea (tau, C, G) and test_crba (M).
struct TwoLinkClosed {
  double tau[2], M[2][2], C[2], G[2];
};

// The primer's expanded tau1 and tau2 (not the short form with the C-term
// sign slip), written for absolute angles and mapped to the URDF
// coordinates: M_rel = M_abs T with thdd = T qdd, T = [1 0; 1 1].
inline TwoLinkClosed two_link_closed_form(const TwoLink &p, const double q[2], const double qd[2],
                                          const double qdd[2]) {
  double th1 = q[0], th2 = q[0] + q[1], w1 = qd[0], w2 = qd[0] + qd[1];
  double a1 = qdd[0], a2 = qdd[0] + qdd[1];
  double c12 = std::cos(th1 - th2), s12 = std::sin(th1 - th2), k = p.m2 * p.r2 * p.l1;
  double Ma[2][2] = {{p.I1 + k * c12 + p.m1 * p.r1 * p.r1 + p.m2 * p.l1 * p.l1,
                      p.I2 + p.m2 * p.r2 * p.r2 + k * c12},
                     {k * c12, p.I2 + p.m2 * p.r2 * p.r2}};
  TwoLinkClosed c;
  c.C[0] = -k * s12 * w1 * w1 + k * s12 * w2 * w2;
  c.C[1] = -k * s12 * w1 * w1;
  c.G[0] = (p.m2 * p.r2 * std::cos(th2) + p.m1 * p.r1 * std::cos(th1) + p.m2 * p.l1 * std::cos(th1)) * p.g;
  c.G[1] = p.m2 * p.r2 * std::cos(th2) * p.g;
  for (int i = 0; i < 2; i++) {
    c.M[i][0] = Ma[i][0] + Ma[i][1];
    c.M[i][1] = Ma[i][1];
    c.tau[i] = Ma[i][0] * a1 + Ma[i][1] * a2 + c.C[i] + c.G[i];
  }
  return c;
}

// Against the closed form: rounding only. Every term is O(1..10) and computed
// in a handful of operations on both sides, so agreement to 1e-12 relative
// is expected.
constexpr double kTwoLinkTol = 1e-12;

// Link-by-link Newton-Euler as in the primer's section 2.1, with an external
// force F_E at the tip of link 2 (l2 = 0.4 from joint 2), for test_rnea (the
// joint reaction) and test_energy (the segment powers). The reaction at joint
// 2 is F2 = m2 (a_cg2 - g) - F_E; n2 is the moment on link 2 about joint 2.
// The core's side, run by two_link_tip_force_rnea: jk_kinematics,
// jk_wrench_world of F_E at the tip, jk_rnea with it.
struct TwoLinkTipForce {
  std::vector<double> q, qd, qdd, FE;
  double th1, th2, w1, w2, a1, a2;
  double F2[2], n2;
  double tip[3];
  double tau[2];  // jk_rnea's efforts
};

// One trial's random state (the draws of the original test, in its order)
// and the hand computation.
inline TwoLinkTipForce two_link_tip_force(const TwoLink &p, std::mt19937 &rng) {
  const double l2 = 0.4;
  TwoLinkTipForce t;
  t.q = random_vec(rng, 2, 3.0);
  t.qd = random_vec(rng, 2, 5.0);
  t.qdd = random_vec(rng, 2, 20.0);
  t.FE = random_vec(rng, 3, 50.0);
  t.FE[2] = 0;
  t.th1 = t.q[0]; t.th2 = t.q[0] + t.q[1]; t.w1 = t.qd[0]; t.w2 = t.qd[0] + t.qd[1];
  t.a1 = t.qdd[0]; t.a2 = t.qdd[0] + t.qdd[1];
  const double th1 = t.th1, th2 = t.th2, w1 = t.w1, w2 = t.w2, a1 = t.a1, a2 = t.a2;
  // relative motion equations (primer appendix): joint 2 position, cg 2
  double acg2[2] = {-p.l1 * std::sin(th1) * a1 - p.l1 * std::cos(th1) * w1 * w1 -
                        p.r2 * std::sin(th2) * a2 - p.r2 * std::cos(th2) * w2 * w2,
                    p.l1 * std::cos(th1) * a1 - p.l1 * std::sin(th1) * w1 * w1 +
                        p.r2 * std::cos(th2) * a2 - p.r2 * std::sin(th2) * w2 * w2};
  t.F2[0] = p.m2 * acg2[0] - t.FE[0];
  t.F2[1] = p.m2 * (acg2[1] + p.g) - t.FE[1];
  // moment on link 2 about joint 2: I2 a2 + r2 x m2 (a_cg2 + g) - l2 x FE
  double rc[2] = {p.r2 * std::cos(th2), p.r2 * std::sin(th2)};
  double re[2] = {l2 * std::cos(th2), l2 * std::sin(th2)};
  t.n2 = p.I2 * a2 + p.m2 * (rc[0] * (acg2[1] + p.g) - rc[1] * acg2[0]) -
         (re[0] * t.FE[1] - re[1] * t.FE[0]);
  t.tip[0] = p.l1 * std::cos(th1) + re[0];
  t.tip[1] = p.l1 * std::sin(th1) + re[1];
  t.tip[2] = 0;
  return t;
}

// The core's side of two_link_tip_force: F_E at the tip as a body wrench,
// then jk_rnea (efforts in t.tau, reactions in d->f).
inline void two_link_tip_force_rnea(const jk_model *m, jk_data *d, TwoLinkTipForce &t) {
  ASSERT_EQ(jk_kinematics(m, d, t.q.data()), JK_OK);
  std::vector<double> fext(6 * m->nbody, 0.0);
  ASSERT_EQ(jk_wrench_world(m, d, 2, t.FE.data(), t.tip, nullptr, &fext[12]), JK_OK);
  ASSERT_EQ(jk_rnea(m, d, t.q.data(), t.qd.data(), t.qdd.data(), fext.data(), t.tau), JK_OK);
}

// The invariant tests' random cases: trees of 1..10 bodies with every joint
// type (revolute, prismatic, planar, floating, fixed), a floating root every
// third trial, a random state and wrenches on every other body.
constexpr unsigned kAllTypes = 1 | 2 | 4 | 8 | 16;

struct RandomCase {
  Model m;
  Data d;
  std::vector<double> q, qd, qdd, tau, fext;
};

inline RandomCase make_case(std::mt19937 &rng, int trial) {
  int n = 1 + trial % 10;
  RandomCase c{random_model(rng, n, kAllTypes, trial % 3 == 0), nullptr, {}, {}, {}, {}, {}};
  c.d.reset(jk_data_create(c.m.get()));
  c.q = random_q(rng, c.m.get());
  c.qd = random_vec(rng, c.m->nv, 2.0);
  c.qdd = random_vec(rng, c.m->nv, 5.0);
  c.tau = random_vec(rng, c.m->nv, 10.0);
  c.fext.assign(6 * c.m->nbody, 0.0);
  for (int i = 1; i < c.m->nbody; i += 2)
    for (int e = 0; e < 6; e++) c.fext[6 * i + e] = std::uniform_real_distribution<double>(-5, 5)(rng);
  return c;
}

// Round-off on random models of up to 10 bodies with O(1) parameters: terms
// are O(10..100) and pass through ~10 transforms, so 1e-9 relative to the
// largest term leaves four orders of margin above what we observe (~1e-13).
inline double scale(const std::vector<double> &v) { return 1.0 + max_abs(v); }

// The bad-input tests' model and valid state, for each algorithm's file to
// spoil: a random tree of 4 bodies (revolute and floating joints) on a
// floating root.
struct BadInputCase {
  Model m;
  Data d;
  std::vector<double> q, qd, qdd, tau, out, fext, Cm;
  BadInputCase() {
    std::mt19937 rng(21);
    m = random_model(rng, 4, 1 | 8, true);
    d.reset(jk_data_create(m.get()));
    q = random_q(rng, m.get());
    const int nv = m->nv;
    qd.assign(nv, 0.1);
    qdd.assign(nv, 0.2);
    tau.assign(nv, 1);
    out.resize(nv * (nv + 3));
    fext.assign(6 * m->nbody, 0.0);
    Cm.resize(nv * nv);
  }
  // the call's code, a message that mentions the argument, and every
  // temporary given back (a refused call must not use up jk_data's stack)
  void expect(int rc, int code, const char *mentions) const {
    EXPECT_EQ(rc, code) << d->error;
    EXPECT_NE(std::string(d->error).find(mentions), std::string::npos) << d->error;
    EXPECT_EQ(d->pstack, 0u) << d->error;
  }
  // q with a NaN at its last coordinate (not a quaternion's), and its name
  std::vector<double> bad_q() const {
    std::vector<double> b = q;
    b[m->nq - 1] = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
  std::string bad_q_name() const { return "q[" + std::to_string(m->nq - 1) + "]"; }
  // qd with an Inf at [2], qdd with a NaN at [1], tau with a NaN at [0],
  // fext with a NaN on body 2
  std::vector<double> bad_qd() const {
    std::vector<double> b = qd;
    b[2] = std::numeric_limits<double>::infinity();
    return b;
  }
  std::vector<double> bad_qdd() const {
    std::vector<double> b = qdd;
    b[1] = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
  std::vector<double> bad_tau() const {
    std::vector<double> b = tau;
    b[0] = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
  std::vector<double> bad_fext() const {
    std::vector<double> b = fext;
    b[6 * 2 + 4] = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
};

// A revolute joint "ghost_joint" whose subtree is massless: no inertia about
// its axis (forward dynamics and the factorisation of M refuse it by name).
inline Model make_massless_revolute() {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  jk_builder_add_link(b, &root);
  jk_link_def d = jk_default_link_def();
  d.name = "ghost";
  d.parent = 0;
  d.joint_name = "ghost_joint";
  d.joint_type = JK_JOINT_REVOLUTE;
  jk_builder_add_link(b, &d);
  jk_model *m = jk_builder_finish(b);
  jk_builder_destroy(b);
  return Model(m);
}

}  // namespace jkt
