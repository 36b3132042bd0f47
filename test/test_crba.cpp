// src/core/crba.c: jk_crba (the mass matrix M), jk_factor and jk_solve.
// Oracles: the primer's two-link M in closed form; the invariants M
// symmetric positive definite (the factorisation succeeds and solves
// M x = b) and M qdd + C + G = RNEA on random trees with every joint type;
// Orocos KDL's ChainDynParam M on random chains and on the bundled and
// test/urdf models; which entries a call writes (the tree's ancestry); bad
// inputs, and a singular M named by its joint.
// Tolerances: jk_test_util.h (kTwoLinkTol, scale) and kdl_compare.h.
#include "jk_test_util.h"
#include "kdl_compare.h"

namespace {

using jkt::TwoLink;
using jkt::kTwoLinkTol;
using jkt::scale;

// The primer's M (its G and C at the same states: Rnea.TwoLinkGravityCoriolisMatchPrimer).
TEST(Crba, TwoLinkMassMatchesPrimer) {
  TwoLink p;
  auto m = jkt::make_two_link(p);
  jkt::Data d(jk_data_create(m.get()));
  std::mt19937 rng(2);
  for (int trial = 0; trial < 100; trial++) {
    auto q = jkt::random_vec(rng, 2, 3.0), qd = jkt::random_vec(rng, 2, 5.0);
    double zero[2] = {0, 0};
    jkt::TwoLinkClosed c = jkt::two_link_closed_form(p, q.data(), qd.data(), zero);
    ASSERT_EQ(jk_crba(m.get(), d.get(), q.data()), JK_OK);
    for (int i = 0; i < 2; i++)
      for (int j = 0; j < 2; j++) EXPECT_NEAR(d->M[2 * i + j], c.M[i][j], kTwoLinkTol);
  }
}

TEST(Crba, MassMatrixCoriolisGravitySumToRnea) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 300; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    int nv = c.m->nv;
    std::vector<double> tau(nv), G(nv), C(nv);
    ASSERT_EQ(jk_rnea(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.qdd.data(), nullptr, tau.data()), JK_OK);
    ASSERT_EQ(jk_gravity(c.m.get(), c.d.get(), c.q.data(), G.data()), JK_OK);
    ASSERT_EQ(jk_coriolis(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), C.data()), JK_OK);
    ASSERT_EQ(jk_crba(c.m.get(), c.d.get(), c.q.data()), JK_OK);
    for (int i = 0; i < nv; i++) {
      double s = G[i] + C[i];
      for (int j = 0; j < nv; j++) {
        s += c.d->M[i * nv + j] * c.qdd[j];
        EXPECT_EQ(c.d->M[i * nv + j], c.d->M[j * nv + i]);
      }
      EXPECT_NEAR(s, tau[i], 1e-9 * scale(tau)) << "trial " << trial;
    }
    // positive definite: the factorisation succeeds and solves M x = b
    ASSERT_EQ(jk_factor(c.m.get(), c.d.get()), JK_OK) << c.d->error;
    std::vector<double> x = c.qdd;
    jk_solve(c.m.get(), c.d.get(), x.data());
    for (int i = 0; i < nv; i++) {
      double s = 0;
      for (int j = 0; j < nv; j++) s += c.d->M[i * nv + j] * x[j];
      EXPECT_NEAR(s, c.qdd[i], 1e-9 * scale(c.qdd));
    }
  }
}

// ---- Orocos KDL (the same chains and states as test_rnea's G and C and
// test_aba's forward dynamics) ---------------------------------------------

namespace kdl = jkt::kdl;

class RandomChain : public ::testing::TestWithParam<int> {};

TEST_P(RandomChain, MassMatchesKdl) { kdl::check_random_chain(GetParam(), kdl::kMass); }
INSTANTIATE_TEST_SUITE_P(Kdl, RandomChain, ::testing::Range(0, kdl::kChains));

class BundledModel : public ::testing::TestWithParam<const char *> {};

TEST_P(BundledModel, MassMatchesKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/urdf/" + GetParam() + ".urdf", 77, kdl::kMass);
}
INSTANTIATE_TEST_SUITE_P(Kdl, BundledModel, ::testing::ValuesIn(kdl::kBundledModels));

class CategoryModel : public ::testing::TestWithParam<const char *> {};

TEST_P(CategoryModel, MassMatchesKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/test/urdf/" + GetParam() + ".urdf", 78, kdl::kMass);
}
INSTANTIATE_TEST_SUITE_P(Kdl, CategoryModel, ::testing::ValuesIn(kdl::kCategoryModels));

// jk_crba writes exactly the entries of coordinates on one path to the root
// (RBDA's sparsity: an ancestor's, its own body's, a descendant's) and never
// the others, which jk_data_create leaves 0 (core.md: what jk_data holds).
// Oracle: the tree's ancestry, on random trees with every joint type; M
// filled with NaN first shows what the call writes.
TEST(Crba, WritesThePathEntriesAndLeavesTheStructuralZeros) {
  std::mt19937 rng(31);
  long zeros = 0;  // structural zeros seen: the trees must have branches
  for (int trial = 0; trial < 200; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    const jk_model *m = c.m.get();
    int nv = m->nv;
    auto on_path = [m](int a, int b) {  // body a is b or one of b's ancestors
      for (; b > 0; b = m->body_parent[b])
        if (a == b) return true;
      return false;
    };
    std::vector<bool> linked(static_cast<size_t>(nv) * nv);
    for (int i = 0; i < nv; i++)
      for (int j = 0; j < nv; j++) {
        int bi = m->dof_body[i], bj = m->dof_body[j];
        linked[i * nv + j] = on_path(bi, bj) || on_path(bj, bi);
      }
    ASSERT_EQ(jk_crba(m, c.d.get(), c.q.data()), JK_OK);
    for (int k = 0; k < nv * nv; k++) {
      if (!linked[k]) {
        EXPECT_EQ(c.d->M[k], 0.0) << "trial " << trial << " entry " << k;
        zeros++;
      }
    }
    std::fill(c.d->M, c.d->M + nv * nv, std::nan(""));
    ASSERT_EQ(jk_crba(m, c.d.get(), c.q.data()), JK_OK);
    for (int k = 0; k < nv * nv; k++)
      EXPECT_EQ(std::isfinite(c.d->M[k]), static_cast<bool>(linked[k]))
          << "trial " << trial << " entry " << k;
  }
  EXPECT_GT(zeros, 1000);
}

// ---- bad input --------------------------------------------------------------

TEST(Crba, RejectsNonFiniteInputs) {
  jkt::BadInputCase b;
  auto bad_q = b.bad_q();
  b.expect(jk_crba(b.m.get(), b.d.get(), bad_q.data()), JK_E_NONFINITE, b.bad_q_name().c_str());
}

// A revolute joint whose subtree is massless has no inertia about its axis:
// M is singular, and the factorisation says which joint (jk_aba the same:
// Aba.SingularModelIsNamed).
TEST(Crba, SingularModelIsNamedByFactor) {
  jkt::Model m = jkt::make_massless_revolute();
  ASSERT_TRUE(m);
  jkt::Data data(jk_data_create(m.get()));
  double q = 0.3;
  ASSERT_EQ(jk_crba(m.get(), data.get(), &q), JK_OK);
  EXPECT_EQ(jk_factor(m.get(), data.get()), JK_E_SINGULAR);
  EXPECT_NE(std::string(data->error).find("ghost_joint"), std::string::npos) << data->error;
}

}  // namespace
