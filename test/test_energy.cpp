// src/core/energy.c: jk_energy, jk_segment_power, jk_joint_power. Oracles:
// the power balance d(KE + PE)/dt = sum tau qd + external power by central
// differences along ABA's motion on random trees with every joint type; the
// primer's link-by-link Newton-Euler for the two-link system with a force at
// the tip (joint power = proximal + distal segment power, and the primer's
// JP_2); bad inputs. (RK4's energy drift: test_integrate.)
#include "jk_test_util.h"

namespace {

// d(KE + PE)/dt along the motion = effort power + external power. The
// derivative is a central difference along (qd, qdd) from ABA: independent
// of how RNEA/ABA organise their terms, it catches any wrong term in them.
TEST(Energy, PowerBalance) {
  std::mt19937 rng(15);
  const double h = 1e-5;
  for (int trial = 0; trial < 200; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    int nv = c.m->nv, nq = c.m->nq;
    std::vector<double> qdd(nv), qp(nq), qm(nq), vp(nv), vm(nv);
    ASSERT_EQ(jk_aba(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.tau.data(), c.fext.data(), qdd.data()), JK_OK);
    // external power with body velocities at the current state
    double ke, pe, ext = 0, eff = 0;
    ASSERT_EQ(jk_energy(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), &ke, &pe), JK_OK);
    for (int i = 1; i < c.m->nbody; i++)
      for (int e = 0; e < 6; e++) ext += c.fext[6 * i + e] * c.d->v[6 * i + e];
    for (int k = 0; k < nv; k++) eff += c.tau[k] * c.qd[k];
    jk_integrate_q(c.m.get(), c.q.data(), c.qd.data(), h, qp.data());
    jk_integrate_q(c.m.get(), c.q.data(), c.qd.data(), -h, qm.data());
    for (int k = 0; k < nv; k++) {
      vp[k] = c.qd[k] + h * qdd[k];
      vm[k] = c.qd[k] - h * qdd[k];
    }
    double kp, pp, km, pm;
    ASSERT_EQ(jk_energy(c.m.get(), c.d.get(), qp.data(), vp.data(), &kp, &pp), JK_OK);
    ASSERT_EQ(jk_energy(c.m.get(), c.d.get(), qm.data(), vm.data(), &km, &pm), JK_OK);
    double dEdt = ((kp + pp) - (km + pm)) / (2 * h);
    // O(h^2) truncation plus energy rounding / h: 1e-5 relative to the
    // size of the power terms
    double sc = 1 + std::fabs(eff) + std::fabs(ext) + std::fabs(ke) + std::fabs(pe);
    EXPECT_NEAR(dEdt, eff + ext, 1e-5 * sc) << "trial " << trial;
  }
}

// The primer's Newton-Euler with a force at the tip of link 2
// (jkt::two_link_tip_force; the joint reaction at the same states:
// Rnea.TwoLinkJointReactionMatchesNewtonEuler): the joint power equals the
// sum of the proximal and distal segment powers JP = P_prox + P_dist.
TEST(Energy, TwoLinkSegmentPowerMatchesNewtonEuler) {
  jkt::TwoLink p;
  auto m = jkt::make_two_link(p);
  jkt::Data d(jk_data_create(m.get()));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; trial++) {
    jkt::TwoLinkTipForce t = jkt::two_link_tip_force(p, rng);
    ASSERT_NO_FATAL_FAILURE(jkt::two_link_tip_force_rnea(m.get(), d.get(), t));
    double prox[3], dist[3], jp[2];
    ASSERT_EQ(jk_segment_power(m.get(), d.get(), prox, dist), JK_OK);
    jk_joint_power(m.get(), t.tau, t.qd.data(), jp);
    for (int i = 1; i <= 2; i++)
      EXPECT_NEAR(prox[i] + dist[i], jp[i - 1], 1e-9 * (1 + std::fabs(jp[i - 1])));
    // the primer's JP_2 = tau_2 (w_1 - w_2) with tau_2 the moment on the
    // proximal segment (-n2): equals tau * qd in URDF sign
    EXPECT_NEAR(-t.n2 * (t.w1 - t.w2), jp[1], 1e-9 * (1 + std::fabs(jp[1])));
  }
}

TEST(Energy, RejectsNonFiniteInputs) {
  jkt::BadInputCase b;
  const jk_model *M = b.m.get();
  jk_data *D = b.d.get();
  auto bad_q = b.bad_q();
  b.expect(jk_energy(M, D, bad_q.data(), b.qd.data(), nullptr, nullptr), JK_E_NONFINITE, b.bad_q_name().c_str());
  auto bad_v = b.bad_qd();
  b.expect(jk_energy(M, D, b.q.data(), bad_v.data(), nullptr, nullptr), JK_E_NONFINITE, "qd[2]");
}

}  // namespace
