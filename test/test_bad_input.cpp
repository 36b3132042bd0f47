// Bad input at the edges of the core: each case, its error code and a
// message that names the link, joint or argument.
#include "jk_test_util.h"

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
      {"negative inertia", [](jk_link_def &d) { d.inertia[0] = -0.1; }, JK_E_INERTIA, "'arm'"},
      {"indefinite products", [](jk_link_def &d) { d.inertia[3] = 0.5; }, JK_E_INERTIA, "'arm'"},
      {"triangle", [](jk_link_def &d) { d.inertia[2] = 0.5; }, JK_E_TRIANGLE, "triangle"},
  };
  for (const auto &c : cases) {
    jk_builder *b = jk_builder_create();
    jk_link_def root = jk_default_link_def();
    root.name = "base";
    ASSERT_EQ(jk_builder_add_link(b, &root), 0);
    jk_link_def d = jk_default_link_def();
    d.name = "arm";
    d.parent = 0;
    d.joint_name = "elbow";
    d.joint_type = JK_JOINT_REVOLUTE;
    d.mass = 1;
    d.inertia[0] = d.inertia[1] = d.inertia[2] = 0.1;
    c.spoil(d);
    EXPECT_EQ(jk_builder_add_link(b, &d), c.code) << c.what;
    EXPECT_NE(std::string(jk_builder_error(b)).find(c.mentions), std::string::npos)
        << c.what << ": " << jk_builder_error(b);
    EXPECT_STRNE(jk_strerror(c.code), "unknown error");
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
