// src/core/integrate.c: jk_rk4 and jk_integrate_q (with mimic joints:
// test_mimic). Oracles: a passive double pendulum (the primer's model)
// conserves energy, and RK4's drift shrinks ~16x when dt halves (fourth
// order); a torque-free floating body keeps its kinetic energy on the
// configuration manifold, and a tumbling one is integrated to fourth order in
// position and orientation; a bad time step is refused. (jk_integrate_q is also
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

// A floating body tumbling under gravity (unequal moments, com off the
// origin, so its body-frame velocities turn): RK4's errors in position and in
// orientation after 1 s must both fall ~16x when dt halves (fourth order),
// against the same integration at dt = 1/8192 s. The position moves with
// R v_lin at each stage and the orientation by RKMK's dexp^-1: with the
// initial R for the whole step, and without the correction, the orders
// were 1 and 2 (ratios 2.0 and 4.0, errors 5.8 cm and 5e-5 rad at 1/128 s).
TEST(Integrate, Rk4FloatingBodyIsFourthOrder) {
  jk_builder *b = jk_builder_create();
  jk_link_def world = jk_default_link_def(), body = jk_default_link_def();
  world.name = "world";
  ASSERT_GE(jk_builder_add_link(b, &world), 0);
  body.name = "body";
  body.parent = 0;
  body.joint_name = "free";
  body.joint_type = JK_JOINT_FLOATING;
  body.mass = 2.0;
  const double com[3] = {0.1, -0.05, 0.2}, moments[3] = {0.3, 0.2, 0.1};
  std::copy(com, com + 3, body.com);
  std::copy(moments, moments + 3, body.inertia);
  ASSERT_GE(jk_builder_add_link(b, &body), 0);
  jkt::Model m(jk_builder_finish(b));
  jk_builder_destroy(b);
  ASSERT_TRUE(m);
  jkt::Data d(jk_data_create(m.get()));
  auto run = [&](double dt, std::vector<double> *q) {
    *q = {0.1, 0.2, 0.3, 0, 0, std::sin(0.2), std::cos(0.2)};
    std::vector<double> v = {1.0, -2.0, 3.0, 0.5, 0.2, -0.3}, tau(6, 0.0);
    for (long s = 0, n = std::lround(1.0 / dt); s < n; s++)
      ASSERT_EQ(jk_rk4(m.get(), d.get(), q->data(), v.data(), tau.data(), nullptr, dt, q->data(), v.data()),
                JK_OK);
  };
  std::vector<double> ref, q;
  run(1.0 / 8192, &ref);
  auto errors = [&](double dt, double *ep, double *eq) {  // m, rad
    run(dt, &q);
    double p2 = 0, dot = 0, u2 = 0;
    for (int k = 0; k < 3; k++) p2 += (q[k] - ref[k]) * (q[k] - ref[k]);
    for (int k = 3; k < 7; k++) dot += q[k] * ref[k];
    for (int k = 3; k < 7; k++) u2 += std::pow(q[k] - (dot < 0 ? -1 : 1) * ref[k], 2);
    *ep = std::sqrt(p2);
    *eq = 2 * std::sqrt(u2);
  };
  double p1, r1, p2, r2;
  errors(1.0 / 128, &p1, &r1);
  errors(1.0 / 256, &p2, &r2);
  // measured: 9.3e-8 m and 1.6e-9 rad at 1/128 s, ratios 16.0
  EXPECT_LT(p1, 1e-6);
  EXPECT_LT(r1, 1e-7);
  EXPECT_GT(p1 / p2, 12.0) << p1 << " " << p2;
  EXPECT_GT(r1 / r2, 12.0) << r1 << " " << r2;
}

TEST(Integrate, Rk4RejectsZeroTimeStep) {
  jkt::BadInputCase b;
  b.expect(jk_rk4(b.m.get(), b.d.get(), b.q.data(), b.qd.data(), b.tau.data(), nullptr, 0.0, b.q.data(),
                  b.qd.data()),
           JK_E_ARG, "time step");
}

}  // namespace
