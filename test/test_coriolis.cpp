// src/core/coriolis.c: jk_coriolis_matrix, the Coriolis matrix C(q, qd)
// (the vector C(q, qd) qd, jk_coriolis, is rnea.c's: test_rnea). Oracles on
// random trees with every joint type: C qd equals jk_coriolis, and
// dM/dt - 2C is skew-symmetric (Christoffel symbols; dM/dt by central
// differences of CRBA along qd); bad inputs.
// Tolerance: jk_test_util.h (scale), and the finite differences' below.
#include "jk_test_util.h"

namespace {

using jkt::scale;

// M(q) along a direction, for the finite-difference checks below
std::vector<double> mass_matrix(const jk_model *m, jk_data *d, const std::vector<double> &q) {
  EXPECT_EQ(jk_crba(m, d, q.data()), JK_OK);
  return std::vector<double>(d->M, d->M + m->nv * m->nv);
}

TEST(Coriolis, MatrixIsChristoffelConsistent) {
  std::mt19937 rng(14);
  const double h = 1e-5;
  for (int trial = 0; trial < 150; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    int nv = c.m->nv;
    std::vector<double> Cm(nv * nv), C(nv), qp(c.m->nq), qm(c.m->nq);
    ASSERT_EQ(jk_coriolis_matrix(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), Cm.data()), JK_OK);
    ASSERT_EQ(jk_coriolis(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), C.data()), JK_OK);
    for (int i = 0; i < nv; i++) {
      double s = 0;
      for (int j = 0; j < nv; j++) s += Cm[i * nv + j] * c.qd[j];
      EXPECT_NEAR(s, C[i], 1e-9 * scale(C)) << "trial " << trial;
    }
    // dM/dt by central differences along qd: O(h^2) ~ 1e-9 truncation and
    // ~1e-11 rounding; 1e-6 relative to the largest entry is a safe bound
    jk_integrate_q(c.m.get(), c.q.data(), c.qd.data(), h, qp.data());
    jk_integrate_q(c.m.get(), c.q.data(), c.qd.data(), -h, qm.data());
    auto Mp = mass_matrix(c.m.get(), c.d.get(), qp), Mm = mass_matrix(c.m.get(), c.d.get(), qm);
    double big = 1;
    for (int k = 0; k < nv * nv; k++) big = std::max(big, std::fabs(Cm[k]));
    for (int i = 0; i < nv; i++)
      for (int j = 0; j < nv; j++) {
        double Nij = (Mp[i * nv + j] - Mm[i * nv + j]) / (2 * h) - 2 * Cm[i * nv + j];
        double Nji = (Mp[j * nv + i] - Mm[j * nv + i]) / (2 * h) - 2 * Cm[j * nv + i];
        EXPECT_NEAR(Nij, -Nji, 1e-6 * big) << "trial " << trial << " (" << i << "," << j << ")";
      }
  }
}

TEST(Coriolis, MatrixRejectsNonFiniteInputs) {
  jkt::BadInputCase b;
  auto bad_v = b.bad_qd();
  b.expect(jk_coriolis_matrix(b.m.get(), b.d.get(), b.q.data(), bad_v.data(), b.Cm.data()), JK_E_NONFINITE,
           "qd[2]");
}

}  // namespace
