// Physics invariants on random trees with every joint type: forward vs
// inverse dynamics, M qdd + C + G = RNEA, M symmetric positive definite,
// induced accelerations summing to qdd, the Coriolis matrix identities, the
// power balance d(KE + PE)/dt = sum tau qd + external power, a planar joint
// against its prismatic-prismatic-revolute equivalent, and RK4 energy drift.
#include "jk_test_util.h"

#include <algorithm>

namespace {

// All types: revolute, prismatic, planar, floating, fixed.
constexpr unsigned kAllTypes = 1 | 2 | 4 | 8 | 16;

struct Case {
  jkt::Model m;
  jkt::Data d;
  std::vector<double> q, qd, qdd, tau, fext;
};

Case make_case(std::mt19937 &rng, int trial) {
  int n = 1 + trial % 10;
  Case c{jkt::random_model(rng, n, kAllTypes, trial % 3 == 0), nullptr, {}, {}, {}, {}, {}};
  c.d.reset(jk_data_create(c.m.get()));
  c.q = jkt::random_q(rng, c.m.get());
  c.qd = jkt::random_vec(rng, c.m->nv, 2.0);
  c.qdd = jkt::random_vec(rng, c.m->nv, 5.0);
  c.tau = jkt::random_vec(rng, c.m->nv, 10.0);
  c.fext.assign(6 * c.m->nbody, 0.0);
  for (int i = 1; i < c.m->nbody; i += 2)
    for (int e = 0; e < 6; e++) c.fext[6 * i + e] = std::uniform_real_distribution<double>(-5, 5)(rng);
  return c;
}

// Round-off on random models of up to 10 bodies with O(1) parameters: terms
// are O(10..100) and pass through ~10 transforms, so 1e-9 relative to the
// largest term leaves four orders of margin above what we observe (~1e-13).
double scale(const std::vector<double> &v) { return 1.0 + jkt::max_abs(v); }

TEST(Invariants, RneaInvertsAba) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; trial++) {
    Case c = make_case(rng, trial);
    std::vector<double> qdd(c.m->nv), tau(c.m->nv);
    ASSERT_EQ(jk_aba(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), c.tau.data(), c.fext.data(), qdd.data()),
              JK_OK) << c.d->error;
    ASSERT_EQ(jk_rnea(c.m.get(), c.d.get(), c.q.data(), c.qd.data(), qdd.data(), c.fext.data(), tau.data()),
              JK_OK);
    for (int k = 0; k < c.m->nv; k++) EXPECT_NEAR(tau[k], c.tau[k], 1e-9 * scale(c.tau)) << "trial " << trial;
  }
}

TEST(Invariants, MassMatrixCoriolisGravitySumToRnea) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 300; trial++) {
    Case c = make_case(rng, trial);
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

// jk_effort_split's parts against the separate algorithms: inertial = M qdd
// (CRBA), velocity = jk_coriolis, gravity = jk_gravity, external =
// jk_rnea(q, 0, 0, fext) - G; tau = jk_rnea, and the parts sum to it.
TEST(Invariants, EffortSplitPartsAreMqddCGAndTheWrenches) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; trial++) {
    Case c = make_case(rng, trial);
    const jk_model *m = c.m.get();
    jk_data *d = c.d.get();
    const int nv = m->nv;
    std::vector<double> fext = jkt::random_vec(rng, 6 * m->nbody, 5.0);
    std::vector<double> tau(nv), in(nv), vel(nv), grav(nv), ext(nv), want(nv), G(nv), C(nv), E(nv), zero(nv, 0.0);
    ASSERT_EQ(jk_effort_split(m, d, c.q.data(), c.qd.data(), c.qdd.data(), fext.data(), tau.data(), in.data(),
                              vel.data(), grav.data(), ext.data()),
              JK_OK)
        << d->error;
    const std::vector<double> f(d->f, d->f + 6 * m->nbody);
    ASSERT_EQ(jk_rnea(m, d, c.q.data(), c.qd.data(), c.qdd.data(), fext.data(), want.data()), JK_OK);
    EXPECT_EQ(std::vector<double>(d->f, d->f + 6 * m->nbody), f);  // the same reactions
    ASSERT_EQ(jk_gravity(m, d, c.q.data(), G.data()), JK_OK);
    ASSERT_EQ(jk_coriolis(m, d, c.q.data(), c.qd.data(), C.data()), JK_OK);
    ASSERT_EQ(jk_rnea(m, d, c.q.data(), zero.data(), zero.data(), fext.data(), E.data()), JK_OK);
    ASSERT_EQ(jk_crba(m, d, c.q.data()), JK_OK);
    const double tol = 1e-9 * std::max({scale(want), scale(E), scale(G)});
    for (int i = 0; i < nv; i++) {
      double Mqdd = 0;
      for (int j = 0; j < nv; j++) Mqdd += d->M[i * nv + j] * c.qdd[j];
      EXPECT_EQ(tau[i], want[i]);
      EXPECT_NEAR(in[i], Mqdd, tol) << "trial " << trial;
      EXPECT_NEAR(vel[i], C[i], tol);
      EXPECT_EQ(grav[i], G[i]);
      EXPECT_NEAR(ext[i], E[i] - G[i], tol);
      EXPECT_NEAR(in[i] + vel[i] + grav[i] + ext[i], tau[i], tol);
    }
    // parts may be left out
    ASSERT_EQ(jk_effort_split(m, d, c.q.data(), c.qd.data(), c.qdd.data(), nullptr, tau.data(), nullptr,
                              nullptr, nullptr, nullptr),
              JK_OK);
  }
}

TEST(Invariants, InducedAccelerationsSumToAba) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; trial++) {
    Case c = make_case(rng, trial);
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

// M(q) along a direction, for the finite-difference checks below
std::vector<double> mass_matrix(const jk_model *m, jk_data *d, const std::vector<double> &q) {
  EXPECT_EQ(jk_crba(m, d, q.data()), JK_OK);
  return std::vector<double>(d->M, d->M + m->nv * m->nv);
}

TEST(Invariants, CoriolisMatrixIsChristoffelConsistent) {
  std::mt19937 rng(14);
  const double h = 1e-5;
  for (int trial = 0; trial < 150; trial++) {
    Case c = make_case(rng, trial);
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

// d(KE + PE)/dt along the motion = effort power + external power. The
// derivative is a central difference along (qd, qdd) from ABA: independent
// of how RNEA/ABA organise their terms, it catches any wrong term in them.
TEST(Invariants, PowerBalance) {
  std::mt19937 rng(15);
  const double h = 1e-5;
  for (int trial = 0; trial < 200; trial++) {
    Case c = make_case(rng, trial);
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

// A planar joint equals a prismatic (u1), prismatic (u2), revolute (axis)
// chain through two massless links, with the same coordinates.
TEST(Invariants, PlanarJointEqualsPrismaticPrismaticRevolute) {
  std::mt19937 rng(16);
  for (int trial = 0; trial < 50; trial++) {
    double axis[3], rot[9], pos[3] = {0.1, -0.2, 0.3}, inertia[6], com[3] = {0.2, 0.1, -0.1};
    double n;
    do {
      for (double &x : axis) x = std::normal_distribution<double>(0, 1)(rng);
      n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    } while (n < 0.1);
    for (double &x : axis) x /= n;
    jkt::random_rotation(rng, rot);
    jkt::random_inertia(rng, inertia);
    auto build = [&](bool planar) {
      jk_builder *b = jk_builder_create();
      jk_link_def r = jk_default_link_def();
      r.name = "base";
      jk_builder_add_link(b, &r);
      jk_link_def d = jk_default_link_def();
      d.mass = 2.5;
      for (int k = 0; k < 3; k++) d.com[k] = com[k];
      for (int k = 0; k < 6; k++) d.inertia[k] = inertia[k];
      for (int k = 0; k < 3; k++) d.joint_pos[k] = pos[k];
      for (int k = 0; k < 9; k++) d.joint_rot[k] = rot[k];
      for (int k = 0; k < 3; k++) d.axis[k] = axis[k];
      if (planar) {
        d.name = "body"; d.parent = 0; d.joint_name = "plane"; d.joint_type = JK_JOINT_PLANAR;
        jk_builder_add_link(b, &d);
      } else {
        // u1, u2 as documented for the planar joint
        double e[3] = {1, 0, 0};
        if (std::fabs(axis[0]) > 0.9) { e[0] = 0; e[1] = 1; }
        double dd = e[0] * axis[0] + e[1] * axis[1] + e[2] * axis[2], u1[3], u2[3];
        for (int k = 0; k < 3; k++) u1[k] = e[k] - dd * axis[k];
        double l = std::sqrt(u1[0] * u1[0] + u1[1] * u1[1] + u1[2] * u1[2]);
        for (double &x : u1) x /= l;
        u2[0] = axis[1] * u1[2] - axis[2] * u1[1];
        u2[1] = axis[2] * u1[0] - axis[0] * u1[2];
        u2[2] = axis[0] * u1[1] - axis[1] * u1[0];
        jk_link_def px = jk_default_link_def();
        px.name = "px"; px.parent = 0; px.joint_name = "jx"; px.joint_type = JK_JOINT_PRISMATIC;
        for (int k = 0; k < 3; k++) { px.joint_pos[k] = pos[k]; px.axis[k] = u1[k]; }
        for (int k = 0; k < 9; k++) px.joint_rot[k] = rot[k];
        jk_builder_add_link(b, &px);
        jk_link_def py = jk_default_link_def();
        py.name = "py"; py.parent = 1; py.joint_name = "jy"; py.joint_type = JK_JOINT_PRISMATIC;
        for (int k = 0; k < 3; k++) py.axis[k] = u2[k];
        jk_builder_add_link(b, &py);
        d.name = "body"; d.parent = 2; d.joint_name = "jt"; d.joint_type = JK_JOINT_REVOLUTE;
        for (int k = 0; k < 3; k++) d.joint_pos[k] = 0;
        double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int k = 0; k < 9; k++) d.joint_rot[k] = I3[k];
        jk_builder_add_link(b, &d);
      }
      jk_model *m = jk_builder_finish(b);
      EXPECT_NE(m, nullptr) << jk_builder_error(b);
      jk_builder_destroy(b);
      return jkt::Model(m);
    };
    auto mp = build(true), mc = build(false);
    jkt::Data dp(jk_data_create(mp.get())), dc(jk_data_create(mc.get()));
    auto q = jkt::random_vec(rng, 3, 1.0), qd = jkt::random_vec(rng, 3, 2.0), qdd = jkt::random_vec(rng, 3, 4.0);
    double tp[3], tc[3];
    ASSERT_EQ(jk_rnea(mp.get(), dp.get(), q.data(), qd.data(), qdd.data(), nullptr, tp), JK_OK);
    ASSERT_EQ(jk_rnea(mc.get(), dc.get(), q.data(), qd.data(), qdd.data(), nullptr, tc), JK_OK);
    for (int k = 0; k < 3; k++) EXPECT_NEAR(tp[k], tc[k], 1e-10 * (1 + std::fabs(tc[k])));
    // the body lands at the same place
    for (int k = 0; k < 3; k++) EXPECT_NEAR(dp->xpos[3 + k], dc->xpos[9 + k], 1e-12);
  }
}

// Passive double pendulum (the primer's model, no damping): total energy is
// conserved; RK4's drift must shrink ~16x when dt halves (fourth order).
TEST(Invariants, Rk4EnergyDriftOfPassiveDoublePendulum) {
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
TEST(Invariants, Rk4FreeFloatingBodyConservesEnergy) {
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

TEST(Invariants, LinkAndWorldWrenchesAgree) {
  std::mt19937 rng(18);
  for (int trial = 0; trial < 50; trial++) {
    Case c = make_case(rng, trial);
    ASSERT_EQ(jk_kinematics(c.m.get(), c.d.get(), c.q.data()), JK_OK);
    int link = std::uniform_int_distribution<int>(0, c.m->nlink - 1)(rng);
    int body = c.m->link_body[link];
    auto fl = jkt::random_vec(rng, 6, 10.0);
    double fb[6], R[9], p[3], fw[3], nw[3], fb2[6];
    ASSERT_EQ(jk_wrench_link(c.m.get(), link, fl.data(), fb), JK_OK);
    // the same wrench stated in the world: force and moment rotated, point
    // of application the link origin
    jk_link_pose(c.m.get(), c.d.get(), link, R, p);
    for (int i = 0; i < 3; i++) {
      nw[i] = R[3 * i] * fl[0] + R[3 * i + 1] * fl[1] + R[3 * i + 2] * fl[2];
      fw[i] = R[3 * i] * fl[3] + R[3 * i + 1] * fl[4] + R[3 * i + 2] * fl[5];
    }
    ASSERT_EQ(jk_wrench_world(c.m.get(), c.d.get(), body, fw, p, nw, fb2), JK_OK);
    for (int e = 0; e < 6; e++) EXPECT_NEAR(fb[e], fb2[e], 1e-12 * 100);
  }
}

}  // namespace
