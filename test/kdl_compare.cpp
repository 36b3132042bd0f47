// The KDL comparison machinery of kdl_compare.h: random URDFs, states and
// wrenches, each built by both libraries, and the comparisons with the scale
// each quantity is measured against.
#include "kdl_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>

namespace jkt {
namespace kdl {

namespace {

// worst relative error seen per quantity, printed after all tests
std::map<std::string, double> &worst() {
  static std::map<std::string, double> w;
  return w;
}

class SummaryEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    if (worst().empty()) return;  // a filter ran none of the comparisons
    std::printf("worst relative error vs KDL (tolerance %.0e):\n", kTol);
    for (const auto &q : worst()) std::printf("  %-22s %.3e\n", q.first.c_str(), q.second);
  }
};
[[maybe_unused]] ::testing::Environment *const summary_env =
    ::testing::AddGlobalTestEnvironment(new SummaryEnvironment);

double max_abs(const std::vector<double> &x) {
  double s = 0;
  for (double v : x) s = std::max(s, std::fabs(v));
  return s;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
std::string triple(const double v[3]) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); }

}  // namespace

void expect_close(const std::string &what, const std::vector<double> &ours,
                  const std::vector<double> &kdl, double scale, const std::string &label) {
  double &w = worst()[what];
  bool ok = true;
  for (size_t i = 0; i < ours.size(); i++) {
    double rel = std::fabs(ours[i] - kdl[i]) / std::max({1.0, std::fabs(kdl[i]), scale});
    w = std::max(w, rel);
    if (!(rel <= kTol) && ok) {
      ADD_FAILURE() << what << "[" << i << "]: ours " << ours[i] << ", KDL " << kdl[i]
                    << ", scale " << scale << ", relative error " << rel << "\nmodel: "
                    << label;
      ok = false;
    }
  }
}

void Random::rpy(double v[3]) {
  v[0] = uniform(-M_PI, M_PI);
  v[1] = uniform(-M_PI / 2, M_PI / 2);
  v[2] = uniform(-M_PI, M_PI);
}
void Random::unit(double v[3]) {
  std::normal_distribution<double> n;
  double s;
  do {
    for (int i = 0; i < 3; i++) v[i] = n(rng_);
    s = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  } while (s < 1e-3);
  for (int i = 0; i < 3; i++) v[i] /= s;
}
void Random::rotation(double R[9]) {
  double q[4];
  std::normal_distribution<double> n;
  for (double &c : q) c = n(rng_);
  jk_quat_to_rot(R, q);  // normalises
}

namespace {

// <inertial> of a random link: massless (omitted or zero) sometimes, else a
// random mass with a full inertia tensor, rotated principal moments that obey
// the triangle inequality by construction (I_xx = s_y + s_z, ... with s >= 0
// the second moments of the mass distribution), at a random pose.
std::string random_inertial(Random &r, bool massless_allowed) {
  if (massless_allowed && r.chance(0.15))
    return r.chance(0.5) ? ""
                         : "<inertial><mass value=\"0\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" "
                           "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  double mass = r.uniform(0.1, 10), s[3], xyz[3], rpy[3], Q[9];
  for (double &c : s) c = mass * r.uniform(0.001, 0.05);
  double p[3] = {s[1] + s[2], s[0] + s[2], s[0] + s[1]};
  r.rotation(Q);
  double I[9];  // Q diag(p) Q^T
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      I[3 * i + j] = Q[3 * i] * p[0] * Q[3 * j] + Q[3 * i + 1] * p[1] * Q[3 * j + 1] +
                     Q[3 * i + 2] * p[2] * Q[3 * j + 2];
  r.box(xyz, 0.3);
  r.rpy(rpy);
  return "<inertial><origin xyz=\"" + triple(xyz) + "\" rpy=\"" + triple(rpy) +
         "\"/><mass value=\"" + num(mass) + "\"/><inertia ixx=\"" + num(I[0]) + "\" iyy=\"" +
         num(I[4]) + "\" izz=\"" + num(I[8]) + "\" ixy=\"" + num(I[1]) + "\" ixz=\"" +
         num(I[2]) + "\" iyz=\"" + num(I[5]) + "\"/></inertial>";
}

}  // namespace

std::string random_urdf(Random &r, bool serial, int moving_joints) {
  // the joint sequence first: moving joints with fixed ones mixed in
  std::vector<bool> fixed;
  for (int moving = moving_joints > 0 ? moving_joints : r.integer(1, 12); moving > 0; moving--) {
    if (r.chance(0.2)) fixed.push_back(true);
    fixed.push_back(false);
  }
  if (r.chance(0.3)) fixed.push_back(true);

  std::ostringstream body;
  for (size_t i = 0; i < fixed.size(); i++) {
    int parent = serial ? int(i) : r.integer(0, int(i));
    std::string name = "l" + std::to_string(i + 1);
    bool tip = serial && i + 1 == fixed.size();
    const char *type = "fixed";
    if (!fixed[i]) {
      double u = r.uniform(0, 1);
      type = u < 0.4 ? "revolute" : u < 0.65 ? "continuous" : "prismatic";
    }
    double xyz[3], rpy[3], axis[3] = {0, 0, 0};
    r.box(xyz, 0.5);
    // an unrotated origin, as most URDF joints have, with a coordinate axis
    // below: the core's shorter kernels for those (body_rotaxis)
    if (r.chance(0.3))
      rpy[0] = rpy[1] = rpy[2] = 0;
    else
      r.rpy(rpy);
    if (r.chance(0.3))
      axis[r.integer(0, 2)] = r.chance(0.5) ? 1 : -1;
    else
      r.unit(axis);
    body << "<link name=\"" << name << "\">" << random_inertial(r, !tip) << "</link>\n"
         << "<joint name=\"j" << i + 1 << "\" type=\"" << type << "\"><parent link=\""
         << "l" << parent << "\"/><child link=\"" << name << "\"/><origin xyz=\""
         << triple(xyz) << "\" rpy=\"" << triple(rpy) << "\"/>";
    if (!fixed[i]) body << "<axis xyz=\"" << triple(axis) << "\"/>";
    if (!fixed[i] && std::string(type) != "continuous")
      body << "<limit lower=\"-3.2\" upper=\"3.2\" effort=\"100\" velocity=\"10\"/>";
    body << "</joint>\n";
  }
  return "<robot name=\"random\">\n<link name=\"l0\"/>\n" + body.str() + "</robot>\n";
}

namespace {

// Random joint state: revolute angles in [-pi, pi], prismatic in [-0.5, 0.5] m.
struct State {
  std::vector<double> q, qd, qdd, tau;
};
State random_state(Random &r, const jk_model &m) {
  State s;
  for (int k = 0; k < m.nv; k++) {
    bool rev = m.body_jnttype[m.dof_body[k]] == JK_JOINT_REVOLUTE;
    s.q.push_back(rev ? r.uniform(-M_PI, M_PI) : r.uniform(-0.5, 0.5));
    s.qd.push_back(r.uniform(-3, 3));
    s.qdd.push_back(r.uniform(-10, 10));
    s.tau.push_back(r.uniform(-50, 50));
  }
  return s;
}

// 1..3 wrenches on random non-root links (welded ones included, also those
// welded to the world, which neither library lets reach a joint): a force at a
// random point of the link frame plus a free moment. Returned both as KDL's
// map (link frame, about the link origin) and as our fext (nbody x 6).
struct Wrenches {
  KDL::WrenchMap kdl;
  std::vector<double> fext;
};
Wrenches random_wrenches(Random &r, const jk_model &m, const std::vector<std::string> &links) {
  Wrenches w;
  w.fext.assign(6 * m.nbody, 0.0);
  int n = r.integer(1, 3);
  for (int i = 0; i < n; i++) {
    const std::string &name = links[r.integer(1, int(links.size()) - 1)];
    double f[3], p[3], mfree[3];
    r.box(f, 50);
    r.box(p, 0.5);
    r.box(mfree, 10);
    KDL::Vector F(f[0], f[1], f[2]), P(p[0], p[1], p[2]), M(mfree[0], mfree[1], mfree[2]);
    KDL::Wrench wl(F, P * F + M);
    w.kdl[name] = w.kdl.count(name) ? w.kdl[name] + wl : wl;

    int link = jk::link_index(m, name);
    double fb[6], f_link[6] = {wl.torque(0), wl.torque(1), wl.torque(2),
                               wl.force(0),  wl.force(1),  wl.force(2)}, fc[6];
    jk::kdl_wrench_to_body(&m, link, wl, fb);
    // the core's own link-to-body transform must agree with ours, and ours
    // round-trip, up to rounding: 1e-10 absolute is 1e-12 of values ~100
    // (forces to 87 N at up to ~1.5 m from the body origin)
    EXPECT_EQ(jk_wrench_link(&m, link, f_link, fc), JK_OK);
    for (int c = 0; c < 6; c++) EXPECT_NEAR(fc[c], fb[c], 1e-10) << name << " " << c;
    KDL::Wrench back = jk::kdl_wrench_on_link(&m, link, fb);
    EXPECT_TRUE(KDL::Equal(back, wl, 1e-10)) << name;
    for (int c = 0; c < 6; c++) w.fext[6 * m.link_body[link] + c] += fb[c];
  }
  return w;
}

}  // namespace

void build_case(const std::string &urdf, const std::string &label, Case &c) {
  c.urdf = urdf;
  c.label = label;
  c.model = jk::model_from_urdf_string(urdf);
  for (int l = 0; l < c.model->nlink; l++) c.links.push_back(c.model->link_name[l]);
  c.data.reset(jk_data_create(c.model.get()));
  ASSERT_NE(c.data, nullptr);
  c.kdl.reset(new jk::KdlModel(c.model.get(), jk::kdl_tree_from_urdf_string(urdf)));
}

void build_case_from_file(const std::string &path, Case &c) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path << ": model missing";
  std::stringstream ss;
  ss << in.rdbuf();
  build_case(ss.str(), path, c);
}

namespace {

KDL::Vector kvec(const double g[3]) { return KDL::Vector(g[0], g[1], g[2]); }

std::vector<double> kdl_tree_rnea(const Case &c, const double g[3], const State &s,
                                  const std::vector<double> &qd, const std::vector<double> &qdd,
                                  const KDL::WrenchMap &f) {
  KDL::TreeIdSolver_RNE solver(c.kdl->tree(), kvec(g));
  KDL::JntArray tau(c.kdl->nj());
  EXPECT_EQ(solver.CartToJnt(c.kdl->to_tree(s.q.data()), c.kdl->to_tree(qd.data()),
                             c.kdl->to_tree(qdd.data()), f, tau),
            0);
  std::vector<double> out(c.model->nv);
  c.kdl->from_tree(tau, out.data());
  return out;
}

// RNEA with wrenches at one gravity. scale: the largest of the separately
// computed inertial (M qdd), velocity (C), gravity (G) and external (J^T f)
// terms, whose sum tau is and which may cancel.
void check_rnea(const Case &c, const double g[3], const State &s, const Wrenches &w,
                const std::string &what) {
  jk_model *m = c.model.get();
  ASSERT_EQ(jk_model_set_gravity(m, g), JK_OK);
  std::vector<double> tau(m->nv), zero(m->nv, 0.0);
  ASSERT_EQ(jk_rnea(m, c.data.get(), s.q.data(), s.qd.data(), s.qdd.data(), w.fext.data(),
                    tau.data()),
            JK_OK)
      << c.data->error;
  std::vector<double> kdl = kdl_tree_rnea(c, g, s, s.qd, s.qdd, w.kdl);

  const double g0[3] = {0, 0, 0};
  double scale = std::max({max_abs(kdl_tree_rnea(c, g0, s, zero, s.qdd, {})),
                           max_abs(kdl_tree_rnea(c, g0, s, s.qd, zero, {})),
                           max_abs(kdl_tree_rnea(c, g, s, zero, zero, {})),
                           max_abs(kdl_tree_rnea(c, g0, s, zero, zero, w.kdl))});
  expect_close(what, tau, kdl, scale, c.label);

  // our fext handed to KDL through kdl_model's body -> segment conversion
  // must act as the link wrenches it was made from
  std::vector<double> via = kdl_tree_rnea(c, g, s, s.qd, s.qdd, c.kdl->to_wrench_map(w.fext.data()));
  expect_close("kdl_model wrench map", via, kdl, scale, c.label);
}

void random_gravity(Random &r, double g[3]) {
  r.unit(g);
  double s = r.uniform(0, 20);
  for (int i = 0; i < 3; i++) g[i] *= s;
}

}  // namespace

// RNEA at a random state with random wrenches, at standard and random gravity.
void check_tree(const Case &c, Random &r, unsigned what) {
  State s = random_state(r, *c.model);
  Wrenches w = random_wrenches(r, *c.model, c.links);
  const double g_std[3] = {0, 0, -9.81};
  double g_rand[3];
  random_gravity(r, g_rand);
  if (!(what & kRnea)) return;
  check_rnea(c, g_std, s, w, "rnea (g = -9.81 z)");
  check_rnea(c, g_rand, s, w, "rnea (random g)");
}

// KDL's chain solvers against ours at a random state with random wrenches.
void check_chain(const Case &c, Random &r, bool random_g, unsigned what) {
  jk_model *m = c.model.get();
  jk_data *d = c.data.get();
  const int nv = m->nv;
  State s = random_state(r, *m);
  Wrenches w = random_wrenches(r, *m, c.links);
  double g[3] = {0, 0, -9.81};
  if (random_g) random_gravity(r, g);
  ASSERT_EQ(jk_model_set_gravity(m, g), JK_OK);

  const KDL::Chain &chain = c.kdl->chain();
  KDL::ChainDynParam dyn(chain, kvec(g));
  KDL::JntArray q = c.kdl->to_chain(s.q.data()), qd = c.kdl->to_chain(s.qd.data());

  // M: scale max |M_ij|, its largest entry
  if (what & kMass) {
    KDL::JntSpaceInertiaMatrix H(nv);
    ASSERT_EQ(dyn.JntToMass(q, H), 0);
    std::vector<double> Mk(nv * nv), M(nv * nv);
    c.kdl->mass_from_chain(H, Mk.data());
    ASSERT_EQ(jk_crba(m, d, s.q.data()), JK_OK) << d->error;
    std::copy(d->M, d->M + nv * nv, M.begin());
    expect_close("crba M", M, Mk, max_abs(Mk), c.label);
  }

  // G and C: scale their own largest component
  KDL::JntArray out(nv);
  std::vector<double> ours(nv), kdl(nv);
  if (what & kGravity) {
    ASSERT_EQ(dyn.JntToGravity(q, out), 0);
    c.kdl->from_chain(out, kdl.data());
    ASSERT_EQ(jk_gravity(m, d, s.q.data(), ours.data()), JK_OK) << d->error;
    expect_close("gravity G", ours, kdl, max_abs(kdl), c.label);
  }

  if (what & kCoriolis) {
    ASSERT_EQ(dyn.JntToCoriolis(q, qd, out), 0);
    c.kdl->from_chain(out, kdl.data());
    ASSERT_EQ(jk_coriolis(m, d, s.q.data(), s.qd.data(), ours.data()), JK_OK) << d->error;
    expect_close("coriolis C", ours, kdl, max_abs(kdl), c.label);
  }

  // forward dynamics with wrenches: scale max |qdd|; both solve M qdd = b,
  // KDL by dense LDL^T, we by ABA, so they differ by ~cond(M) eps |qdd|
  if (what & kForward) {
    KDL::ChainFdSolver_RNE fd(chain, kvec(g));
    ASSERT_EQ(fd.CartToJnt(q, qd, c.kdl->to_chain(s.tau.data()),
                           c.kdl->to_chain_wrenches(w.fext.data()), out),
              0);
    c.kdl->from_chain(out, kdl.data());
    ASSERT_EQ(jk_aba(m, d, s.q.data(), s.qd.data(), s.tau.data(), w.fext.data(), ours.data()),
              JK_OK)
        << d->error;
    expect_close("aba qdd", ours, kdl, max_abs(kdl), c.label);
  }
}

void check_random_tree(int index) {
  Random r(1000 + index);
  Case c;
  std::string urdf = random_urdf(r, false);
  build_case(urdf, urdf, c);
  if (::testing::Test::HasFatalFailure()) return;
  check_tree(c, r);
}

void check_random_chain(int index, unsigned what) {
  Random r(5000 + index);
  Case c;
  std::string urdf = random_urdf(r, true);
  build_case(urdf, urdf, c);
  if (::testing::Test::HasFatalFailure()) return;
  ASSERT_TRUE(c.kdl->is_chain()) << urdf;
  check_chain(c, r, index % 2, what);
}

void check_model_file(const std::string &path, unsigned seed, unsigned what) {
  Case c;
  build_case_from_file(path, c);
  if (::testing::Test::HasFatalFailure()) return;
  Random r(seed);
  for (int i = 0; i < 10; i++) {
    check_tree(c, r, what);
    if (c.kdl->is_chain()) check_chain(c, r, i % 2, what);
  }
}

}  // namespace kdl
}  // namespace jkt
