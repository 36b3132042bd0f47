// src/core/integrate.c: jk_rk4 and jk_integrate_q (with mimic joints:
// test_mimic). Oracles: a passive double pendulum (the primer's model)
// conserves energy, and RK4's drift shrinks ~16x when dt halves (fourth
// order); a torque-free floating body keeps its kinetic energy on the
// configuration manifold; a bad time step is refused. (jk_integrate_q is also
// the finite-difference step of test_coriolis and test_energy.)
#include "jk_test_util.h"

namespace {

// Passive double pendulum (the primer's model, no damping): total energy is
// conserved; RK4's drift must shrink ~16x when dt halves (fourth order).
TEST(Integrate, Rk4EnergyDriftOfPassiveDoublePendulum) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  jkt::Data d(jk_data_create(m.get()));
  auto drift = [&](double dt) {
    double q[2] = {0.3, 1.2}, qd[2] = {0, 0}, tau[2] = {0, 0}, ke, pe;
    jk_energy(m.get(), d.get(), q, qd, &ke, &pe);
    double e0 = ke + pe, worst = 0;
    int steps = (int)std::lround(5.0 / dt);
    for (int s = 0; s < steps; s++) {
      EXPECT_EQ(jk_rk4(m.get(), d.get(), q, qd, tau, nullptr, dt, q, qd), JK_OK);
      jk_energy(m.get(), d.get(), q, qd, &ke, &pe);
      worst = std::max(worst, std::fabs(ke + pe - e0));
    }
    return worst;
  };
  double e1 = drift(2e-3), e2 = drift(1e-3);
  // energy scale ~ (m1 r1 + m2 l1) g ~ 26 J; this chaotic large-swing motion
  // drifts ~7e-7 J at dt = 1 ms over 5 s: bound at 1e-7 of the scale
  EXPECT_LT(e2, 2.6e-6);
  EXPECT_GT(e1 / e2, 10.0) << e1 << " " << e2;
}

// A torque-free floating rigid body conserves energy and spatial momentum
// under RK4 on the configuration manifold.
TEST(Integrate, Rk4FreeFloatingBodyConservesEnergy) {
  std::mt19937 rng(17);
  auto m = jkt::random_model(rng, 0, 1, true);
  double g0[3] = {0, 0, 0};
  jk_model_set_gravity(m.get(), g0);
  jkt::Data d(jk_data_create(m.get()));
  auto q = jkt::random_q(rng, m.get());
  auto qd = jkt::random_vec(rng, 6, 2.0);
  double ke0, ke, tau[6] = {0};
  jk_energy(m.get(), d.get(), q.data(), qd.data(), &ke0, nullptr);
  for (int s = 0; s < 2000; s++)
    ASSERT_EQ(jk_rk4(m.get(), d.get(), q.data(), qd.data(), tau, nullptr, 1e-3, q.data(), qd.data()), JK_OK);
  jk_energy(m.get(), d.get(), q.data(), qd.data(), &ke, nullptr);
  EXPECT_NEAR(ke, ke0, 1e-6 * ke0);
}

TEST(Integrate, Rk4RejectsZeroTimeStep) {
  jkt::BadInputCase b;
  b.expect(jk_rk4(b.m.get(), b.d.get(), b.q.data(), b.qd.data(), b.tau.data(), nullptr, 0.0, b.q.data(),
                  b.qd.data()),
           JK_E_ARG, "time step");
}

}  // namespace
