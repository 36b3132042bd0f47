// src/core/induced.c: jk_induced, the accelerations induced by each effort,
// gravity, velocity and each wrench (with mimic joints: test_mimic).
// Oracles: on random trees with every joint type the columns sum to ABA's
// acceleration, and the acceleration induced by an effort does not depend on
// velocity (the primer's point 3); bad inputs.
// Tolerance: jk_test_util.h (scale).
#include "jk_test_util.h"

namespace {

using jkt::scale;

TEST(Induced, InducedAccelerationsSumToAba) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    int nv = c.m->nv;
    std::vector<int> wb;
    std::vector<double> wf;
    for (int i = 1; i < c.m->nbody; i++)
      if (c.fext[6 * i] != 0) {
        wb.push_back(i);
        wf.insert(wf.end(), &c.fext[6 * i], &c.fext[6 * i] + 6);
      }
    int nw = (int)wb.size();
    std::vector<double> out((size_t)nv * (nv + 2 + nw)), qdd(nv);
    ASSERT_EQ(jk_induced(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.tau.data(), nw, wb.data(), wf.data(),
                         out.data()), JK_OK) << c.d->error;
    ASSERT_EQ(jk_aba(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.tau.data(), c.fext.data(), qdd.data()), JK_OK);
    for (int k = 0; k < nv; k++) {
      double s = 0;
      for (int col = 0; col < nv + 2 + nw; col++) s += out[(size_t)col * nv + k];
      EXPECT_NEAR(s, qdd[k], 1e-9 * scale(qdd)) << "trial " << trial;
    }
    // the primer's point 3: the acceleration induced by an effort does not
    // depend on velocity
    std::vector<double> qd2 = jkt::random_vec(rng, nv, 3.0), out2(out.size());
    ASSERT_EQ(jk_induced(c.m.get(), c.d.get(), c.q.data(), qd2.data(), c.tau.data(), nw, wb.data(), wf.data(),
                         out2.data()), JK_OK);
    for (size_t k = 0; k < (size_t)nv * nv; k++) EXPECT_NEAR(out2[k], out[k], 1e-12 * scale(out));
  }
}

TEST(Induced, RejectsBadInputs) {
  jkt::BadInputCase b;
  const jk_model *M = b.m.get();
  jk_data *D = b.d.get();
  auto bad_t = b.bad_tau();
  b.expect(jk_induced(M, D, b.q.data(), b.qd.data(), bad_t.data(), 0, nullptr, nullptr, b.out.data()),
           JK_E_NONFINITE, "tau[0]");
  int body = 99;
  double wf[6] = {0};
  b.expect(jk_induced(M, D, b.q.data(), b.qd.data(), b.tau.data(), 1, &body, wf, b.out.data()), JK_E_ARG,
           "body 99");
}

}  // namespace
