// Mimic joints (src/core/mimic.c and the constrained solve in crba.c, aba.c).
// Oracles: a follower with multiplier 0 is a weld at its offset (a model with
// a fixed joint there, no mimic involved); the constrained forward dynamics
// satisfy the inverse dynamics of the tree projected on the independent
// coordinates (virtual work); a passive mimic model conserves the energy of
// the tree under RK4. (The builder's mimic errors: test_builder,
// Builder.MimicErrorsNameTheJoints.)
#include "jk_test_util.h"

#include <algorithm>

namespace {

// Relative tolerance between two algorithms: a few hundred floating-point
// operations on O(1) numbers, through solves of condition up to ~1e4.
constexpr double kRel = 1e-9;

// Rotation by angle about a unit coordinate axis (Rodrigues, by hand).
void axis_rotation(double R[9], const double a[3], double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double M[9] = {t * a[0] * a[0] + c,        t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1],
                       t * a[0] * a[1] + s * a[2], t * a[1] * a[1] + c,        t * a[1] * a[2] - s * a[0],
                       t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], t * a[2] * a[2] + c};
  std::copy(M, M + 9, R);
}

// base -j1(z)- l1 -j2(y)- l2 -j3(x)- l3, revolute; j2 either welded at theta
// (a fixed joint) or following j1 with multiplier 0 and offset theta.
jkt::Model three_links(bool weld, double theta) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  jk_builder_add_link(b, &root);
  const char *names[] = {"l1", "l2", "l3"}, *joints[] = {"j1", "j2", "j3"};
  const double axes[3][3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
  std::mt19937 rng(5);
  for (int i = 0; i < 3; i++) {
    jk_link_def d = jk_default_link_def();
    d.name = names[i];
    d.parent = i;
    d.joint_name = joints[i];
    d.joint_type = JK_JOINT_REVOLUTE;
    std::copy(axes[i], axes[i] + 3, d.axis);
    d.joint_pos[0] = i ? 0.3 : 0.0;
    d.joint_pos[2] = 0.05 * i;
    d.mass = 1.0 + i;
    d.com[0] = 0.15;
    d.com[1] = 0.02 * i;
    jkt::random_inertia(rng, d.inertia);
    if (i == 1 && weld) {
      d.joint_type = JK_JOINT_FIXED;
      axis_rotation(d.joint_rot, axes[i], theta);
    }
    EXPECT_GE(jk_builder_add_link(b, &d), 0) << jk_builder_error(b);
  }
  if (!weld) {
    EXPECT_EQ(jk_builder_set_mimic(b, "j2", "j1", 0.0, theta), JK_OK);
  }
  jk_model *m = jk_builder_finish(b);
  EXPECT_NE(m, nullptr) << jk_builder_error(b);
  jk_builder_destroy(b);
  return jkt::Model(m);
}

void expect_near_rel(double a, double b, const char *what) {
  EXPECT_NEAR(a, b, kRel * std::max(1.0, std::fabs(b))) << what;
}

// Multiplier 0 locks the follower at its offset: folded inverse dynamics,
// constrained forward dynamics and induced accelerations of the independent
// joints equal those of the model welded there.
TEST(Mimic, ZeroMultiplierIsAWeld) {
  const double theta = 0.7;
  jkt::Model mm = three_links(false, theta), mw = three_links(true, theta);
  ASSERT_EQ(mm->nv, 3);
  ASSERT_EQ(mw->nv, 2);
  EXPECT_EQ(mm->nmimic, 1);
  jkt::Data dm(jk_data_create(mm.get())), dw(jk_data_create(mw.get()));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; trial++) {
    const std::vector<double> qw = jkt::random_q(rng, mw.get()), qdw = jkt::random_vec(rng, 2, 2),
                              qddw = jkt::random_vec(rng, 2, 3), tauw = jkt::random_vec(rng, 2, 5);
    // mimic model: j1, j2 (follows), j3
    std::vector<double> q = {qw[0], 0, qw[1]}, qd = {qdw[0], 0, qdw[1]}, qdd = {qddw[0], 0, qddw[1]};
    jk_mimic_q(mm.get(), q.data());
    jk_mimic_v(mm.get(), qd.data());
    jk_mimic_v(mm.get(), qdd.data());
    EXPECT_EQ(q[1], theta);
    EXPECT_EQ(qd[1], 0.0);

    std::vector<double> tm(3), tw(2);
    ASSERT_EQ(jk_rnea(mm.get(), dm.get(), q.data(), qd.data(), qdd.data(), nullptr, tm.data()), JK_OK);
    ASSERT_EQ(jk_rnea(mw.get(), dw.get(), qw.data(), qdw.data(), qddw.data(), nullptr, tw.data()), JK_OK);
    jk_mimic_fold(mm.get(), tm.data());  // multiplier 0: the masters' entries unchanged
    expect_near_rel(tm[0], tw[0], "rnea j1");
    expect_near_rel(tm[2], tw[1], "rnea j3");

    // an effort on the follower does nothing through multiplier 0
    std::vector<double> tau = {tauw[0], 3.0, tauw[1]}, am(3), aw(2);
    ASSERT_EQ(jk_aba(mm.get(), dm.get(), q.data(), qd.data(), tau.data(), nullptr, am.data()), JK_OK)
        << dm->error;
    ASSERT_EQ(jk_aba(mw.get(), dw.get(), qw.data(), qdw.data(), tauw.data(), nullptr, aw.data()), JK_OK);
    expect_near_rel(am[0], aw[0], "aba j1");
    EXPECT_EQ(am[1], 0.0);
    expect_near_rel(am[2], aw[1], "aba j3");

    std::vector<double> im(3 * 5), iw(2 * 4);
    ASSERT_EQ(jk_induced(mm.get(), dm.get(), q.data(), qd.data(), tau.data(), 0, nullptr, nullptr, im.data()), JK_OK);
    ASSERT_EQ(jk_induced(mw.get(), dw.get(), qw.data(), qdw.data(), tauw.data(), 0, nullptr, nullptr, iw.data()), JK_OK);
    // columns: effort j1, (j2), j3, gravity, velocity; rows j1, (j2), j3
    const int cm[] = {0, 2, 3, 4}, cw[] = {0, 1, 2, 3};
    for (int c = 0; c < 4; c++) {
      expect_near_rel(im[3 * cm[c] + 0], iw[2 * cw[c] + 0], "induced row j1");
      expect_near_rel(im[3 * cm[c] + 2], iw[2 * cw[c] + 1], "induced row j3");
    }
    for (int r = 0; r < 3; r++) EXPECT_EQ(im[3 * 1 + r], 0.0);  // effort on j2: nothing
  }
}

// A random tree with followers across branches and a chain of them: the
// forward dynamics keep every coupling, and the inverse dynamics of the tree
// at that acceleration, folded, give back the folded efforts.
TEST(Mimic, ForwardDynamicsSatisfyProjectedInverseDynamics) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 30; trial++) {
    // a random one-dof tree (revolute and prismatic), fixed or floating root
    std::mt19937 rng_model(100 + trial);
    jk_builder *b = jk_builder_create();
    std::vector<std::string> names, jnames;
    for (int i = 0; i <= 9; i++) {
      names.push_back("l" + std::to_string(i));
      jnames.push_back("j" + std::to_string(i));
    }
    std::uniform_real_distribution<double> u(-0.5, 0.5), mass(0.1, 5);
    for (int i = 0; i <= 9; i++) {
      jk_link_def d = jk_default_link_def();
      d.name = names[i].c_str();
      d.joint_name = jnames[i].c_str();
      d.parent = i == 0 ? -1 : std::uniform_int_distribution<int>(0, i - 1)(rng_model);
      d.joint_type = i == 0 ? (trial % 2 ? JK_JOINT_FLOATING : JK_JOINT_FIXED)
                            : (rng_model() % 3 ? JK_JOINT_REVOLUTE : JK_JOINT_PRISMATIC);
      for (double &x : d.joint_pos) x = u(rng_model);
      jkt::random_rotation(rng_model, d.joint_rot);
      for (double &x : d.axis) x = u(rng_model);
      d.mass = mass(rng_model);
      for (double &x : d.com) x = u(rng_model);
      jkt::random_inertia(rng_model, d.inertia);
      ASSERT_GE(jk_builder_add_link(b, &d), 0) << jk_builder_error(b);
    }
    // j3 follows j7 (masters may come later), j5 follows j3 (a chain: j7),
    // j9 follows j1
    const double k3 = u(rng_model) * 4, o3 = u(rng_model), k5 = u(rng_model) * 4,
                 o5 = u(rng_model);
    ASSERT_EQ(jk_builder_set_mimic(b, "j3", "j7", k3, o3), JK_OK);
    ASSERT_EQ(jk_builder_set_mimic(b, "j5", "j3", k5, o5), JK_OK);
    ASSERT_EQ(jk_builder_set_mimic(b, "j9", "j1", u(rng_model) * 4, u(rng_model)), JK_OK);
    jkt::Model m(jk_builder_finish(b));
    ASSERT_TRUE(m) << jk_builder_error(b);
    jk_builder_destroy(b);
    EXPECT_EQ(m->nmimic, 3);
    const int j3 = jk_model_joint(m.get(), "j3"), j5 = jk_model_joint(m.get(), "j5"),
              j7 = jk_model_joint(m.get(), "j7");
    EXPECT_EQ(m->body_mimic[j3], j7);
    EXPECT_EQ(m->body_mimic[j5], j7);  // the chain composed

    jkt::Data d(jk_data_create(m.get()));
    const int nv = m->nv;
    std::vector<double> q = jkt::random_q(rng, m.get()), qd = jkt::random_vec(rng, nv, 1.5),
                        tau = jkt::random_vec(rng, nv, 4), fext(6 * m->nbody);
    for (double &x : fext) x = u(rng);
    jk_mimic_q(m.get(), q.data());
    jk_mimic_v(m.get(), qd.data());
    // the chain composed by hand: q5 = k5 (k3 q7 + o3) + o5
    EXPECT_NEAR(q[m->body_qadr[j5]], k5 * (k3 * q[m->body_qadr[j7]] + o3) + o5, 1e-14);
    EXPECT_NEAR(q[m->body_qadr[j3]], k3 * q[m->body_qadr[j7]] + o3, 1e-14);

    std::vector<double> qdd(nv), back(nv);
    ASSERT_EQ(jk_aba(m.get(), d.get(), q.data(), qd.data(), tau.data(), fext.data(), qdd.data()), JK_OK)
        << d->error;
    for (int i = 1; i < m->nbody; i++) {
      if (m->body_mimic[i] >= 0) {
        EXPECT_NEAR(qdd[m->body_dofadr[i]],
                    m->body_mimic_mult[i] * qdd[m->body_dofadr[m->body_mimic[i]]],
                    kRel * (1 + std::fabs(qdd[m->body_dofadr[i]])));
      }
    }
    ASSERT_EQ(jk_rnea(m.get(), d.get(), q.data(), qd.data(), qdd.data(), fext.data(), back.data()), JK_OK);
    std::vector<double> folded = tau;
    jk_mimic_fold(m.get(), folded.data());
    jk_mimic_fold(m.get(), back.data());
    const double scale = 1 + jkt::max_abs(folded);
    for (int k = 0; k < nv; k++) {
      if (m->body_mimic[m->dof_body[k]] < 0) {
        EXPECT_NEAR(back[k], folded[k], kRel * scale * 10) << "trial " << trial << " dof " << k;
      }
    }

    // virtual work: the folded efforts do the power of the full ones
    double p_full = 0, p_folded = 0;
    std::vector<double> t2 = tau;
    jk_mimic_fold(m.get(), t2.data());
    for (int k = 0; k < nv; k++) {
      p_full += tau[k] * qd[k];
      if (m->body_mimic[m->dof_body[k]] < 0) p_folded += t2[k] * qd[k];
    }
    EXPECT_NEAR(p_folded, p_full, 1e-12 * (1 + std::fabs(p_full)));

    // induced accelerations still sum to the forward dynamics
    const int ncol = nv + 2 + 1;
    std::vector<double> ind((size_t)nv * ncol);
    const int wbody = m->nbody - 1;
    ASSERT_EQ(jk_induced(m.get(), d.get(), q.data(), qd.data(), tau.data(), 1, &wbody,
                         fext.data() + 6 * wbody, ind.data()),
              JK_OK);
    std::vector<double> fonly(6 * m->nbody, 0.0), qdd1(nv);
    std::copy(fext.begin() + 6 * wbody, fext.begin() + 6 * wbody + 6, fonly.begin() + 6 * wbody);
    ASSERT_EQ(jk_aba(m.get(), d.get(), q.data(), qd.data(), tau.data(), fonly.data(), qdd1.data()), JK_OK);
    for (int r = 0; r < nv; r++) {
      double s = 0;
      for (int c = 0; c < ncol; c++) s += ind[(size_t)c * nv + r];
      EXPECT_NEAR(s, qdd1[r], kRel * 10 * (1 + jkt::max_abs(qdd1)));
    }
  }
}

// Passive motion under gravity keeps kinetic + potential energy (of the
// whole tree, followers included) to RK4's accuracy.
TEST(Mimic, PassiveMotionConservesEnergy) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "palm";
  jk_builder_add_link(b, &root);
  // a two-finger gripper on a wrist: the right finger follows the left one
  // (multiplier -1, the usual parallel gripper), both hang from the wrist
  const char *names[] = {"wrist", "left", "right"}, *joints[] = {"wrist_joint", "left_joint", "right_joint"};
  const int parents[] = {0, 1, 1};
  std::mt19937 rng(8);
  for (int i = 0; i < 3; i++) {
    jk_link_def d = jk_default_link_def();
    d.name = names[i];
    d.parent = parents[i];
    d.joint_name = joints[i];
    d.joint_type = JK_JOINT_REVOLUTE;
    d.axis[0] = i == 0 ? 1 : 0;
    d.axis[2] = i == 0 ? 0 : 1;
    d.joint_pos[1] = i == 0 ? 0 : (i == 1 ? 0.04 : -0.04);
    d.joint_pos[2] = i == 0 ? 0 : -0.1;
    d.mass = i == 0 ? 1.0 : 0.2;
    d.com[2] = i == 0 ? -0.05 : -0.03;
    d.com[1] = i == 2 ? -0.01 : 0.01;
    jkt::random_inertia(rng, d.inertia);
    for (double &x : d.inertia) x *= i == 0 ? 0.01 : 0.001;
    ASSERT_GE(jk_builder_add_link(b, &d), 0) << jk_builder_error(b);
  }
  ASSERT_EQ(jk_builder_set_mimic(b, "right_joint", "left_joint", -1.0, 0.0), JK_OK);
  jkt::Model m(jk_builder_finish(b));
  ASSERT_TRUE(m) << jk_builder_error(b);
  jk_builder_destroy(b);
  jkt::Data d(jk_data_create(m.get()));
  std::vector<double> q = {0.4, 0.3, 0}, qd = {1.0, -2.0, 0};
  jk_mimic_q(m.get(), q.data());
  jk_mimic_v(m.get(), qd.data());
  double ke0, pe0;
  ASSERT_EQ(jk_energy(m.get(), d.get(), q.data(), qd.data(), &ke0, &pe0), JK_OK);
  const double dt = 1e-3;
  for (int k = 0; k < 2000; k++)
    ASSERT_EQ(jk_rk4(m.get(), d.get(), q.data(), qd.data(), nullptr, nullptr, dt, q.data(), qd.data()), JK_OK);
  double ke, pe;
  ASSERT_EQ(jk_energy(m.get(), d.get(), q.data(), qd.data(), &ke, &pe), JK_OK);
  // RK4's energy error is O(dt^4) per unit time: ~1e-12 of the energy here;
  // 1e-9 leaves room for rounding over 2000 steps
  EXPECT_NEAR(ke + pe, ke0 + pe0, 1e-9 * (ke0 + std::fabs(pe0)));
  EXPECT_GT(std::fabs(q[0] - 0.4), 0.01);  // it moved
  EXPECT_NEAR(q[2], -q[1], 1e-12);         // and kept the coupling
  EXPECT_NEAR(qd[2], -qd[1], 1e-12);
}

}  // namespace
