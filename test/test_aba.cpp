// src/core/aba.c: jk_aba, the forward dynamics (with mimic joints:
// test_mimic). Oracles: RNEA(ABA(tau)) = tau on random trees with every
// joint type and wrenches; Orocos KDL's ChainFdSolver_RNE with wrenches on
// random chains and on the bundled and test/urdf models; bad inputs, and a
// massless subtree refused by its joint's name.
// Tolerances: jk_test_util.h (scale) and kdl_compare.h.
#include "jk_test_util.h"
#include "kdl_compare.h"

namespace {

using jkt::scale;

TEST(Aba, RneaInvertsAba) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    std::vector<double> qdd(c.m->nv), tau(c.m->nv);
    ASSERT_EQ(jk_aba(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.tau.data(), c.fext.data(), qdd.data()),
              JK_OK) << c.d->error;
    ASSERT_EQ(jk_rnea(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), qdd.data(), c.fext.data(), tau.data()),
              JK_OK);
    for (int k = 0; k < c.m->nv; k++) EXPECT_NEAR(tau[k], c.tau[k], 1e-9 * scale(c.tau)) << "trial " << trial;
  }
}

// ---- Orocos KDL (the same chains and states as test_rnea's G and C and
// test_crba's M) -------------------------------------------------------------

namespace kdl = jkt::kdl;

class RandomChain : public ::testing::TestWithParam<int> {};

TEST_P(RandomChain, ForwardDynamicsMatchKdl) { kdl::check_random_chain(GetParam(), kdl::kForward); }
INSTANTIATE_TEST_SUITE_P(Kdl, RandomChain, ::testing::Range(0, kdl::kChains));

class BundledModel : public ::testing::TestWithParam<const char *> {};

TEST_P(BundledModel, ForwardDynamicsMatchKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/urdf/" + GetParam() + ".urdf", 77, kdl::kForward);
}
INSTANTIATE_TEST_SUITE_P(Kdl, BundledModel, ::testing::ValuesIn(kdl::kBundledModels));

class CategoryModel : public ::testing::TestWithParam<const char *> {};

TEST_P(CategoryModel, ForwardDynamicsMatchKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/test/urdf/" + GetParam() + ".urdf", 78, kdl::kForward);
}
INSTANTIATE_TEST_SUITE_P(Kdl, CategoryModel, ::testing::ValuesIn(kdl::kCategoryModels));

// ---- bad input --------------------------------------------------------------

TEST(Aba, RejectsNonFiniteInputs) {
  jkt::BadInputCase b;
  const jk_model *M = b.m.get();
  jk_data *D = b.d.get();
  auto bad_q = b.bad_q();
  b.expect(jk_aba(M, D, bad_q.data(), b.qd.data(), b.tau.data(), nullptr, b.qdd.data()), JK_E_NONFINITE,
           b.bad_q_name().c_str());
  auto bad_t = b.bad_tau();
  b.expect(jk_aba(M, D, b.q.data(), b.qd.data(), bad_t.data(), nullptr, b.qdd.data()), JK_E_NONFINITE, "tau[0]");
  auto fext = b.bad_fext();
  b.expect(jk_aba(M, D, b.q.data(), b.qd.data(), b.tau.data(), fext.data(), b.qdd.data()), JK_E_NONFINITE,
           "body 2");
}

// A revolute joint whose subtree is massless has no inertia about its axis:
// forward dynamics must refuse it by name rather than divide by zero (the
// factorisation of M the same: Crba.SingularModelIsNamedByFactor), and give
// its temporaries back: a loop that keeps calling (a simulator stepping a
// bad model) must keep getting the error, not exhaust jk_data's stack.
TEST(Aba, SingularModelIsNamed) {
  jkt::Model m = jkt::make_massless_revolute();
  ASSERT_TRUE(m);
  jkt::Data data(jk_data_create(m.get()));
  double q = 0.3, qd = 0, tau = 1, qdd = 0;
  for (int call = 0; call < 1000; call++) {
    ASSERT_EQ(jk_aba(m.get(), data.get(), &q, &qd, &tau, nullptr, &qdd), JK_E_SINGULAR) << "call " << call;
    ASSERT_EQ(data->pstack, 0u) << "call " << call;
  }
  EXPECT_NE(std::string(data->error).find("ghost_joint"), std::string::npos) << data->error;
  EXPECT_EQ(qdd, 0.0);
}

}  // namespace
