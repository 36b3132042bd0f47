// Shared by the core's tests: hand-built models (no URDF), random states and
// comparison helpers.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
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
      for (int k = 0; k < 4; k++) s += (qu[k] = nd(rng)) * qu[k];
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

}  // namespace jkt
