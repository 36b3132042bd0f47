// Bad input at the edges of the core: each case, its error code and a
// message that names the link, joint or argument.
#include "jk_test_util.h"

#include <algorithm>
#include <functional>
#include <limits>

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

struct BuilderCase {
  const char *what;
  std::function<void(jk_link_def &)> spoil;  // applied to the second link
  int code;
  const char *mentions;
};

// A builder holding link "base" (the root); *arm is the second link's
// valid definition (revolute joint "elbow"), for the caller to spoil.
jk_builder *base_and_arm(jk_link_def *arm) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  EXPECT_EQ(jk_builder_add_link(b, &root), 0);
  *arm = jk_default_link_def();
  arm->name = "arm";
  arm->parent = 0;
  arm->joint_name = "elbow";
  arm->joint_type = JK_JOINT_REVOLUTE;
  arm->mass = 1;
  arm->inertia[0] = arm->inertia[1] = arm->inertia[2] = 0.1;
  return b;
}

TEST(BadInput, BuilderRejectsEachBadLink) {
  const BuilderCase cases[] = {
      {"empty name", [](jk_link_def &d) { d.name = ""; }, JK_E_NAME, "empty name"},
      {"duplicate link", [](jk_link_def &d) { d.name = "base"; }, JK_E_NAME, "'base'"},
      {"duplicate joint", [](jk_link_def &d) { d.joint_name = "base_root"; }, JK_E_NAME, "'base_root'"},
      {"no joint name", [](jk_link_def &d) { d.joint_name = nullptr; }, JK_E_NAME, "'arm'"},
      {"second root", [](jk_link_def &d) { d.parent = -1; }, JK_E_TOPOLOGY, "second root"},
      {"parent later", [](jk_link_def &d) { d.parent = 5; }, JK_E_TOPOLOGY, "parent index 5"},
      {"bad type", [](jk_link_def &d) { d.joint_type = (jk_joint_type)42; }, JK_E_JOINT, "'elbow'"},
      {"NaN origin", [](jk_link_def &d) { d.joint_pos[1] = kNaN; }, JK_E_NONFINITE, "joint origin"},
      {"Inf mass", [](jk_link_def &d) { d.mass = kInf; }, JK_E_NONFINITE, "mass"},
      {"NaN inertia", [](jk_link_def &d) { d.inertia[4] = kNaN; }, JK_E_NONFINITE, "inertia"},
      {"NaN com", [](jk_link_def &d) { d.com[0] = kNaN; }, JK_E_NONFINITE, "centre of mass"},
      {"skewed rotation", [](jk_link_def &d) { d.joint_rot[1] = 0.1; }, JK_E_ROTATION, "'elbow'"},
      {"reflection", [](jk_link_def &d) { d.joint_rot[8] = -1; }, JK_E_ROTATION, "'elbow'"},
      {"zero axis", [](jk_link_def &d) { d.axis[0] = d.axis[1] = d.axis[2] = 0; }, JK_E_AXIS, "'elbow'"},
      {"negative mass", [](jk_link_def &d) { d.mass = -1; }, JK_E_MASS, "'arm'"},
  };
  for (const auto &c : cases) {
    jk_link_def d;
    jk_builder *b = base_and_arm(&d);
    c.spoil(d);
    EXPECT_EQ(jk_builder_add_link(b, &d), c.code) << c.what;
    EXPECT_NE(std::string(jk_builder_error(b)).find(c.mentions), std::string::npos)
        << c.what << ": " << jk_builder_error(b);
    EXPECT_STRNE(jk_strerror(c.code), "unknown error");
    jk_builder_destroy(b);
  }
}

// The inertia is checked per body after welding (jk_builder_finish), never
// for the world body: what breaks the mathematics is refused, what is only
// physically impossible is warned about, and repair_inertia repairs both.
struct BodyCase {
  const char *what;
  std::function<void(jk_link_def &)> spoil;  // applied to link "arm"
  bool refused;
  const char *mentions;  // in the error, or in the warnings ("" = none)
};

// base_and_arm with the arm spoiled, finished
jk_model *finish_arm(const std::function<void(jk_link_def &)> &spoil, int repair,
                     std::string *error, std::string *warnings) {
  jk_link_def d;
  jk_builder *b = base_and_arm(&d);
  jk_builder_set_repair_inertia(b, repair);
  spoil(d);
  EXPECT_EQ(jk_builder_add_link(b, &d), 1);
  jk_model *m = jk_builder_finish(b);
  *error = jk_builder_error(b);
  *warnings = jk_builder_warnings(b);
  jk_builder_destroy(b);
  return m;
}

TEST(BadInput, BuilderChecksEachBodyInertia) {
  const BodyCase cases[] = {
      {"negative inertia", [](jk_link_def &d) { d.inertia[0] = -0.1; }, true, "link 'arm'"},
      {"indefinite products", [](jk_link_def &d) { d.inertia[3] = 0.5; }, true, "positive semi-definite"},
      {"overflow", [](jk_link_def &d) { d.mass = 1e300; d.com[0] = 1e200; }, true, "overflows"},
      {"triangle", [](jk_link_def &d) { d.inertia[2] = 0.5; }, false, "triangle inequality"},
      {"valid", [](jk_link_def &) {}, false, ""},
  };
  for (const auto &c : cases) {
    std::string error, warnings;
    jk_model *m = finish_arm(c.spoil, 0, &error, &warnings);
    EXPECT_EQ(m == nullptr, c.refused) << c.what;
    const std::string &text = c.refused ? error : warnings;
    if (*c.mentions)
      EXPECT_NE(text.find(c.mentions), std::string::npos) << c.what << ": " << text;
    else
      EXPECT_EQ(text, "") << c.what;
    if (!c.refused) EXPECT_NE(warnings.find(*c.mentions ? "'arm'" : ""), std::string::npos);
    jk_model_destroy(m);
  }
  EXPECT_STRNE(jk_strerror(JK_E_INERTIA), "unknown error");
}

// repair_inertia: the rotational inertia about the com becomes trace / 3
// times the identity (here com = (0.2, 0, 0), mass 2: body inertia about the
// origin = mean 1 + 2 (|c|^2 1 - c c^T), by hand), and says so.
TEST(BadInput, BuilderRepairsInertiaOnRequest) {
  struct Case {
    const char *what;
    double I[6];
    double mean;
  };
  const Case cases[] = {{"triangle", {0.1, 0.1, 0.5, 0, 0, 0}, 0.7 / 3},
                        {"negative", {-0.1, 0.1, 0.1, 0, 0, 0}, 0.1 / 3},
                        {"negative trace", {-0.3, 0.1, 0.1, 0, 0, 0}, 0.0}};
  for (const Case &c : cases) {
    std::string error, warnings;
    jk_model *m = finish_arm(
        [&](jk_link_def &d) {
          d.mass = 2;
          d.com[0] = 0.2;
          std::copy(c.I, c.I + 6, d.inertia);
        },
        1, &error, &warnings);
    ASSERT_NE(m, nullptr) << c.what << ": " << error;
    EXPECT_NE(warnings.find("repaired to"), std::string::npos) << c.what << ": " << warnings;
    EXPECT_NE(warnings.find("link 'arm'"), std::string::npos) << warnings;
    const double expect[6] = {c.mean, c.mean + 2 * 0.04, c.mean + 2 * 0.04, 0, 0, 0};
    for (int k = 0; k < 6; k++) EXPECT_NEAR(m->body_inertia[6 + k], expect[k], 1e-15) << c.what << k;
    jk_model_destroy(m);
  }
}

// Only the welded composite matters: a link that is impossible alone (a
// sensor's rounded-off numbers) welded into a heavy body passes, and so does
// a dummy inertia on the root link of a fixed base (body 0, the world),
// which is checked when that link moves (floating base).
TEST(BadInput, BuilderChecksCompositesNotLinks) {
  for (jk_joint_type base : {JK_JOINT_FIXED, JK_JOINT_FLOATING}) {
    jk_builder *b = jk_builder_create();
    jk_link_def root = jk_default_link_def();
    root.name = "base";
    root.joint_type = base;
    root.mass = 1e-6;  // principal moments 0, 3e-6, 0: breaks the triangle inequality
    root.inertia[1] = 3e-6;
    ASSERT_EQ(jk_builder_add_link(b, &root), 0);
    jk_link_def arm = jk_default_link_def();
    arm.name = "arm";
    arm.parent = 0;
    arm.joint_name = "elbow";
    arm.joint_type = JK_JOINT_REVOLUTE;
    arm.mass = 5;
    arm.inertia[0] = arm.inertia[1] = arm.inertia[2] = 0.1;
    ASSERT_EQ(jk_builder_add_link(b, &arm), 1);
    jk_link_def imu = jk_default_link_def();
    imu.name = "imu";
    imu.parent = 1;
    imu.joint_name = "imu_weld";
    imu.mass = 0.01;
    imu.inertia[0] = -1e-7;  // not positive semi-definite alone
    imu.joint_pos[0] = 0.1;
    ASSERT_EQ(jk_builder_add_link(b, &imu), 2);
    jk_model *m = jk_builder_finish(b);
    ASSERT_NE(m, nullptr) << jk_builder_error(b);
    const std::string w = jk_builder_warnings(b);
    if (base == JK_JOINT_FIXED) {
      EXPECT_EQ(w, "");
    } else {
      EXPECT_NE(w.find("link 'base'"), std::string::npos) << w;
      EXPECT_NE(w.find("triangle"), std::string::npos) << w;
      EXPECT_EQ(w.find("'arm'"), std::string::npos) << w;
    }
    jk_model_destroy(m);
    jk_builder_destroy(b);
  }
}

TEST(BadInput, BuilderRootRules) {
  jk_builder *b = jk_builder_create();
  EXPECT_EQ(jk_builder_finish(b), nullptr);
  EXPECT_NE(std::string(jk_builder_error(b)).find("no links"), std::string::npos);
  jk_link_def d = jk_default_link_def();
  d.name = "base";
  d.parent = 2;
  EXPECT_EQ(jk_builder_add_link(b, &d), JK_E_TOPOLOGY);
  d.parent = -1;
  d.joint_type = JK_JOINT_REVOLUTE;
  EXPECT_EQ(jk_builder_add_link(b, &d), JK_E_JOINT);
  EXPECT_EQ(jk_builder_add_link(b, nullptr), JK_E_ARG);
  double g[3] = {0, kNaN, 0};
  EXPECT_EQ(jk_builder_set_gravity(b, g), JK_E_NONFINITE);
  jk_builder_destroy(b);
}

TEST(BadInput, AlgorithmsRejectNonFiniteInputs) {
  std::mt19937 rng(21);
  auto m = jkt::random_model(rng, 4, 1 | 8, true);
  jkt::Data d(jk_data_create(m.get()));
  const jk_model *M = m.get();
  jk_data *D = d.get();
  auto q = jkt::random_q(rng, M);
  std::vector<double> qd(M->nv, 0.1), qdd(M->nv, 0.2), tau(M->nv, 1), out(M->nv * (M->nv + 3)),
      fext(6 * M->nbody, 0.0), Cm(M->nv * M->nv);
  auto expect = [&](int rc, int code, const char *mentions) {
    EXPECT_EQ(rc, code) << D->error;
    EXPECT_NE(std::string(D->error).find(mentions), std::string::npos) << D->error;
  };
  // NaN in q at a non-quaternion coordinate
  auto bad_q = q;
  bad_q[M->nq - 1] = kNaN;
  char want[32];
  snprintf(want, sizeof want, "q[%d]", M->nq - 1);
  expect(jk_rnea(M, D, bad_q.data(), qd.data(), qdd.data(), nullptr, tau.data()), JK_E_NONFINITE, want);
  expect(jk_crba(M, D, bad_q.data()), JK_E_NONFINITE, want);
  expect(jk_aba(M, D, bad_q.data(), qd.data(), tau.data(), nullptr, qdd.data()), JK_E_NONFINITE, want);
  expect(jk_gravity(M, D, bad_q.data(), tau.data()), JK_E_NONFINITE, want);
  expect(jk_energy(M, D, bad_q.data(), qd.data(), nullptr, nullptr), JK_E_NONFINITE, want);
  // non-unit quaternion of the floating root
  auto bad_quat = q;
  bad_quat[3] += 0.5;
  expect(jk_kinematics(M, D, bad_quat.data()), JK_E_ARG, "quaternion");
  // Inf qd, NaN qdd, NaN tau, NaN fext
  auto bad_v = qd;
  bad_v[2] = kInf;
  expect(jk_rnea(M, D, q.data(), bad_v.data(), qdd.data(), nullptr, tau.data()), JK_E_NONFINITE, "qd[2]");
  expect(jk_coriolis(M, D, q.data(), bad_v.data(), tau.data()), JK_E_NONFINITE, "qd[2]");
  expect(jk_coriolis_matrix(M, D, q.data(), bad_v.data(), Cm.data()), JK_E_NONFINITE, "qd[2]");
  expect(jk_energy(M, D, q.data(), bad_v.data(), nullptr, nullptr), JK_E_NONFINITE, "qd[2]");
  auto bad_a = qdd;
  bad_a[1] = kNaN;
  expect(jk_rnea(M, D, q.data(), qd.data(), bad_a.data(), nullptr, tau.data()), JK_E_NONFINITE, "qdd[1]");
  auto bad_t = tau;
  bad_t[0] = kNaN;
  expect(jk_aba(M, D, q.data(), qd.data(), bad_t.data(), nullptr, qdd.data()), JK_E_NONFINITE, "tau[0]");
  expect(jk_induced(M, D, q.data(), qd.data(), bad_t.data(), 0, nullptr, nullptr, out.data()), JK_E_NONFINITE,
         "tau[0]");
  fext[6 * 2 + 4] = kNaN;
  expect(jk_rnea(M, D, q.data(), qd.data(), qdd.data(), fext.data(), tau.data()), JK_E_NONFINITE, "body 2");
  expect(jk_aba(M, D, q.data(), qd.data(), tau.data(), fext.data(), qdd.data()), JK_E_NONFINITE, "body 2");
  // NULL outputs and bad arguments
  expect(jk_rnea(M, D, q.data(), qd.data(), qdd.data(), nullptr, nullptr), JK_E_ARG, "NULL");
  expect(jk_kinematics(M, D, nullptr), JK_E_ARG, "q is NULL");
  int body = 99;
  double wf[6] = {0};
  expect(jk_induced(M, D, q.data(), qd.data(), tau.data(), 1, &body, wf, out.data()), JK_E_ARG, "body 99");
  expect(jk_rk4(M, D, q.data(), qd.data(), tau.data(), nullptr, 0.0, q.data(), qd.data()), JK_E_ARG,
         "time step");
  EXPECT_EQ(jk_rnea(nullptr, D, q.data(), qd.data(), qdd.data(), nullptr, tau.data()), JK_E_ARG);
  double f3[3] = {kNaN, 0, 0}, fb[6];
  EXPECT_EQ(jk_wrench_world(M, D, 1, f3, nullptr, nullptr, fb), JK_E_NONFINITE);
  EXPECT_EQ(jk_wrench_world(M, D, M->nbody, wf, nullptr, nullptr, fb), JK_E_ARG);
  EXPECT_EQ(jk_wrench_link(M, -1, wf, fb), JK_E_ARG);
  // a good call afterwards clears nothing it should not: it succeeds
  EXPECT_EQ(jk_rnea(M, D, q.data(), qd.data(), qdd.data(), nullptr, tau.data()), JK_OK);
}

// A revolute joint whose subtree is massless has no inertia about its axis:
// forward dynamics must refuse it by name rather than divide by zero.
TEST(BadInput, SingularModelIsNamed) {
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
  ASSERT_NE(m, nullptr);
  jk_data *data = jk_data_create(m);
  double q = 0.3, qd = 0, tau = 1, qdd = 0;
  EXPECT_EQ(jk_aba(m, data, &q, &qd, &tau, nullptr, &qdd), JK_E_SINGULAR);
  EXPECT_NE(std::string(data->error).find("ghost_joint"), std::string::npos) << data->error;
  EXPECT_EQ(qdd, 0.0);
  ASSERT_EQ(jk_crba(m, data, &q), JK_OK);
  EXPECT_EQ(jk_factor(m, data), JK_E_SINGULAR);
  EXPECT_NE(std::string(data->error).find("ghost_joint"), std::string::npos) << data->error;
  jk_data_destroy(data);
  jk_model_destroy(m);
}

}  // namespace
