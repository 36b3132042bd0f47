// src/core/data.c: jk_data. Oracles: on random models of every joint type
// (mimic joints too), every field means one thing whatever ran last (the
// reactions jk_rnea leaves are the same after every other algorithm), and
// the stack every algorithm takes its temporaries from is given back (also on
// the error path) and never outgrown.
#include "jk_test_util.h"

#include <algorithm>

namespace {

// A random tree, or the same with two mimic couplings (the constrained
// forward dynamics use the stack differently).
jkt::Model random_tree(std::mt19937 &rng, int n, bool mimic) {
  if (!mimic) return jkt::random_model(rng, n, 1 | 2 | 4 | 8 | 16, rng() % 2);
  jk_builder *b = jk_builder_create();
  std::vector<std::string> names;
  for (int i = 0; i <= n; i++) names.push_back(std::to_string(i));
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i <= n; i++) {
    jk_link_def d = jk_default_link_def();
    const std::string ln = "l" + names[i], jn = "j" + names[i];
    d.name = ln.c_str();
    d.joint_name = jn.c_str();
    d.parent = i ? std::uniform_int_distribution<int>(0, i - 1)(rng) : -1;
    d.joint_type = i ? JK_JOINT_REVOLUTE : JK_JOINT_FIXED;
    for (double &x : d.joint_pos) x = u(rng);
    jkt::random_rotation(rng, d.joint_rot);
    for (double &x : d.axis) x = u(rng);
    d.mass = 1 + u(rng);
    jkt::random_inertia(rng, d.inertia);
    EXPECT_GE(jk_builder_add_link(b, &d), 0) << jk_builder_error(b);
  }
  EXPECT_EQ(jk_builder_set_mimic(b, "j2", "j1", 1.5, 0.1), JK_OK);
  EXPECT_EQ(jk_builder_set_mimic(b, ("j" + names[n]).c_str(), "j3", -0.5, 0), JK_OK);
  jk_model *m = jk_builder_finish(b);
  EXPECT_NE(m, nullptr) << jk_builder_error(b);
  jk_builder_destroy(b);
  return jkt::Model(m);
}

std::vector<double> snapshot(const jk_model *m, const jk_data *d) {
  const size_t n = 6 * static_cast<size_t>(m->nbody);
  std::vector<double> s(d->v, d->v + n);
  s.insert(s.end(), d->a, d->a + n);
  s.insert(s.end(), d->f, d->f + n);
  return s;
}

TEST(Data, StackIsGivenBackAndNeverOutgrownAndRneaFieldsKeepTheirMeaning) {
  std::mt19937 rng(17);
  size_t worst_use = 0;
  double worst_fraction = 0;
  for (int trial = 0; trial < 40; trial++) {
    jkt::Model m = random_tree(rng, 4 + trial % 9, trial % 3 == 2);
    jkt::Data d(jk_data_create(m.get()));
    const jk_model *M = m.get();
    jk_data *D = d.get();
    const int nv = M->nv;
    std::vector<double> q = jkt::random_q(rng, M), qd = jkt::random_vec(rng, nv), qdd = jkt::random_vec(rng, nv),
                        tau(nv), out((size_t)nv * (nv + 3)), Cm((size_t)nv * nv), fext(6 * M->nbody, 0.3),
                        p1(nv), p2(nv), p3(nv), p4(nv);
    jk_mimic_q(M, q.data());
    jk_mimic_v(M, qd.data());
    int wb = M->nbody - 1;
    ASSERT_EQ(jk_rnea(M, D, q.data(), qd.data(), qdd.data(), fext.data(), tau.data()), JK_OK) << D->error;
    const std::vector<double> after_rnea = snapshot(M, D);
    // none of these write v, a, f (the joint reactions a caller reads)
    ASSERT_EQ(jk_crba(M, D, q.data()), JK_OK);
    ASSERT_EQ(jk_factor(M, D), JK_OK) << D->error;
    ASSERT_EQ(jk_aba(M, D, q.data(), qd.data(), tau.data(), fext.data(), p1.data()), JK_OK) << D->error;
    ASSERT_EQ(jk_induced(M, D, q.data(), qd.data(), tau.data(), 1, &wb, fext.data() + 6 * wb, out.data()), JK_OK);
    ASSERT_EQ(jk_coriolis_matrix(M, D, q.data(), qd.data(), Cm.data()), JK_OK);
    std::vector<double> q2(M->nq), qd2(nv);
    ASSERT_EQ(jk_rk4(M, D, q.data(), qd.data(), tau.data(), fext.data(), 1e-3, q2.data(), qd2.data()), JK_OK);
    EXPECT_EQ(snapshot(M, D), after_rnea) << "trial " << trial;
    // the effort split's full tau leaves what jk_rnea leaves
    ASSERT_EQ(jk_effort_split(M, D, q.data(), qd.data(), qdd.data(), fext.data(), p1.data(), p2.data(),
                              p3.data(), p4.data(), out.data()),
              JK_OK);
    EXPECT_EQ(snapshot(M, D), after_rnea) << "trial " << trial;
    // the error path gives the stack back too
    std::vector<double> bad = q;
    bad[0] = NAN;
    EXPECT_NE(jk_rk4(M, D, bad.data(), qd.data(), tau.data(), nullptr, 1e-3, q2.data(), qd2.data()), JK_OK);
    EXPECT_EQ(D->pstack, 0u);
    EXPECT_LE(D->maxstack, D->nstack);
    worst_use = std::max(worst_use, D->maxstack);
    worst_fraction = std::max(worst_fraction, double(D->maxstack) / double(D->nstack));
  }
  std::printf("stack: at most %zu doubles in use, %.0f%% of the size\n", worst_use, 100 * worst_fraction);
}

// The singular error (a massless subtree) comes from the middle of the
// algorithms that solve for accelerations, after they took temporaries:
// each gives them back, so a loop that keeps calling keeps getting the
// error (jk_aba once kept them, and the ~30th call aborted).
TEST(Data, SingularModelGivesTheStackBack) {
  jkt::Model m = jkt::make_massless_revolute();
  ASSERT_TRUE(m);
  jkt::Data d(jk_data_create(m.get()));
  const jk_model *M = m.get();
  jk_data *D = d.get();
  double q = 0.3, qd = 0.1, tau = 1, qdd = 0, q2 = 0, qd2 = 0, out[4] = {0}, fw[6] = {0, 0, 0, 1, 0, 0};
  int wb = 1;
  for (int call = 0; call < 200; call++) {
    ASSERT_EQ(jk_aba(M, D, &q, &qd, &tau, nullptr, &qdd), JK_E_SINGULAR);
    ASSERT_EQ(D->pstack, 0u) << "jk_aba, call " << call;
    ASSERT_EQ(jk_rk4(M, D, &q, &qd, &tau, nullptr, 1e-3, &q2, &qd2), JK_E_SINGULAR);
    ASSERT_EQ(D->pstack, 0u) << "jk_rk4, call " << call;
    ASSERT_EQ(jk_induced(M, D, &q, &qd, &tau, 1, &wb, fw, out), JK_E_SINGULAR);
    ASSERT_EQ(D->pstack, 0u) << "jk_induced, call " << call;
    ASSERT_EQ(jk_crba(M, D, &q), JK_OK);
    ASSERT_EQ(jk_factor(M, D), JK_E_SINGULAR);
    ASSERT_EQ(D->pstack, 0u) << "jk_factor, call " << call;
  }
}

}  // namespace
