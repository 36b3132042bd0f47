// The primer's planar two-link system in closed form (section 3.1, expanded
// equations; absolute segment angles th1 = q1, th2 = q1 + q2) against the
// core's RNEA, M, C, G, joint reactions and segment powers.
#include "jk_test_util.h"

namespace {

using jkt::TwoLink;

struct Closed {
  double tau[2], M[2][2], C[2], G[2];
};

// The primer's expanded tau1 and tau2 (not the short form with the C-term
// sign slip), written for absolute angles and mapped to the URDF
// coordinates: M_rel = M_abs T with thdd = T qdd, T = [1 0; 1 1].
Closed closed_form(const TwoLink &p, const double q[2], const double qd[2], const double qdd[2]) {
  double th1 = q[0], th2 = q[0] + q[1], w1 = qd[0], w2 = qd[0] + qd[1];
  double a1 = qdd[0], a2 = qdd[0] + qdd[1];
  double c12 = std::cos(th1 - th2), s12 = std::sin(th1 - th2), k = p.m2 * p.r2 * p.l1;
  double Ma[2][2] = {{p.I1 + k * c12 + p.m1 * p.r1 * p.r1 + p.m2 * p.l1 * p.l1,
                      p.I2 + p.m2 * p.r2 * p.r2 + k * c12},
                     {k * c12, p.I2 + p.m2 * p.r2 * p.r2}};
  Closed c;
  c.C[0] = -k * s12 * w1 * w1 + k * s12 * w2 * w2;
  c.C[1] = -k * s12 * w1 * w1;
  c.G[0] = (p.m2 * p.r2 * std::cos(th2) + p.m1 * p.r1 * std::cos(th1) + p.m2 * p.l1 * std::cos(th1)) * p.g;
  c.G[1] = p.m2 * p.r2 * std::cos(th2) * p.g;
  for (int i = 0; i < 2; i++) {
    c.M[i][0] = Ma[i][0] + Ma[i][1];
    c.M[i][1] = Ma[i][1];
    c.tau[i] = Ma[i][0] * a1 + Ma[i][1] * a2 + c.C[i] + c.G[i];
  }
  return c;
}

// Rounding only: every term is O(1..10) and computed in a handful of
// operations on both sides, so agreement to 1e-12 relative is expected.
constexpr double kTol = 1e-12;

TEST(TwoLink, RneaMatchesPrimerExpandedEquations) {
  TwoLink p;
  auto m = jkt::make_two_link(p);
  jkt::Data d(jk_data_create(m.get()));
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; trial++) {
    auto q = jkt::random_vec(rng, 2, 3.0), qd = jkt::random_vec(rng, 2, 5.0),
         qdd = jkt::random_vec(rng, 2, 20.0);
    Closed c = closed_form(p, q.data(), qd.data(), qdd.data());
    double tau[2];
    ASSERT_EQ(jk_rnea(m.get(), d.get(), q.data(), qd.data(), qdd.data(), nullptr, tau), JK_OK);
    for (int i = 0; i < 2; i++) EXPECT_NEAR(tau[i], c.tau[i], kTol * (1 + std::fabs(c.tau[i])));
  }
}

TEST(TwoLink, MassCoriolisGravityMatchPrimer) {
  TwoLink p;
  auto m = jkt::make_two_link(p);
  jkt::Data d(jk_data_create(m.get()));
  std::mt19937 rng(2);
  for (int trial = 0; trial < 100; trial++) {
    auto q = jkt::random_vec(rng, 2, 3.0), qd = jkt::random_vec(rng, 2, 5.0);
    double zero[2] = {0, 0};
    Closed c = closed_form(p, q.data(), qd.data(), zero);
    double G[2], C[2];
    ASSERT_EQ(jk_crba(m.get(), d.get(), q.data()), JK_OK);
    ASSERT_EQ(jk_gravity(m.get(), d.get(), q.data(), G), JK_OK);
    ASSERT_EQ(jk_coriolis(m.get(), d.get(), q.data(), qd.data(), C), JK_OK);
    for (int i = 0; i < 2; i++) {
      for (int j = 0; j < 2; j++) EXPECT_NEAR(d->M[2 * i + j], c.M[i][j], kTol);
      EXPECT_NEAR(G[i], c.G[i], kTol * 10);
      EXPECT_NEAR(C[i], c.C[i], kTol * 10);
    }
  }
}

// Link-by-link Newton-Euler as in the primer's section 2.1, with an external
// force F_E at the tip of link 2: the reaction at joint 2 is
// F2 = m2 (a_cg2 - g) - F_E, and the joint power equals the sum of the
// proximal and distal segment powers JP = P_prox + P_dist.
TEST(TwoLink, JointReactionAndSegmentPowerMatchNewtonEuler) {
  TwoLink p;
  auto m = jkt::make_two_link(p);
  jkt::Data d(jk_data_create(m.get()));
  std::mt19937 rng(3);
  const double l2 = 0.4;
  for (int trial = 0; trial < 50; trial++) {
    auto q = jkt::random_vec(rng, 2, 3.0), qd = jkt::random_vec(rng, 2, 5.0),
         qdd = jkt::random_vec(rng, 2, 20.0), FE = jkt::random_vec(rng, 3, 50.0);
    FE[2] = 0;
    double th1 = q[0], th2 = q[0] + q[1], w1 = qd[0], w2 = qd[0] + qd[1];
    double a1 = qdd[0], a2 = qdd[0] + qdd[1];
    // relative motion equations (primer appendix): joint 2 position, cg 2
    double acg2[2] = {-p.l1 * std::sin(th1) * a1 - p.l1 * std::cos(th1) * w1 * w1 -
                          p.r2 * std::sin(th2) * a2 - p.r2 * std::cos(th2) * w2 * w2,
                      p.l1 * std::cos(th1) * a1 - p.l1 * std::sin(th1) * w1 * w1 +
                          p.r2 * std::cos(th2) * a2 - p.r2 * std::sin(th2) * w2 * w2};
    double F2[2] = {p.m2 * acg2[0] - FE[0], p.m2 * (acg2[1] + p.g) - FE[1]};
    // moment on link 2 about joint 2: I2 a2 + r2 x m2 (a_cg2 + g) - l2 x FE
    double rc[2] = {p.r2 * std::cos(th2), p.r2 * std::sin(th2)};
    double re[2] = {l2 * std::cos(th2), l2 * std::sin(th2)};
    double n2 = p.I2 * a2 + p.m2 * (rc[0] * (acg2[1] + p.g) - rc[1] * acg2[0]) -
                (re[0] * FE[1] - re[1] * FE[0]);

    ASSERT_EQ(jk_kinematics(m.get(), d.get(), q.data()), JK_OK);
    std::vector<double> fext(6 * m->nbody, 0.0);
    double tip[3] = {p.l1 * std::cos(th1) + re[0], p.l1 * std::sin(th1) + re[1], 0};
    ASSERT_EQ(jk_wrench_world(m.get(), d.get(), 2, FE.data(), tip, nullptr, &fext[12]), JK_OK);
    double tau[2];
    ASSERT_EQ(jk_rnea(m.get(), d.get(), q.data(), qd.data(), qdd.data(), fext.data(), tau), JK_OK);
    // d->f[2] is in link-2 coords about joint 2: rotate the force to world
    const double *f = d->f + 12, *R = d->xrot + 18;
    double Fw[2] = {R[0] * f[3] + R[1] * f[4] + R[2] * f[5], R[3] * f[3] + R[4] * f[4] + R[5] * f[5]};
    EXPECT_NEAR(Fw[0], F2[0], 1e-10);
    EXPECT_NEAR(Fw[1], F2[1], 1e-10);
    EXPECT_NEAR(f[2], n2, 1e-10);
    EXPECT_NEAR(tau[1], n2, 1e-10);

    double prox[3], dist[3], jp[2];
    ASSERT_EQ(jk_segment_power(m.get(), d.get(), prox, dist), JK_OK);
    jk_joint_power(m.get(), tau, qd.data(), jp);
    for (int i = 1; i <= 2; i++)
      EXPECT_NEAR(prox[i] + dist[i], jp[i - 1], 1e-9 * (1 + std::fabs(jp[i - 1])));
    // the primer's JP_2 = tau_2 (w_1 - w_2) with tau_2 the moment on the
    // proximal segment (-n2): equals tau * qd in URDF sign
    EXPECT_NEAR(-n2 * (w1 - w2), jp[1], 1e-9 * (1 + std::fabs(jp[1])));
  }
}

}  // namespace
