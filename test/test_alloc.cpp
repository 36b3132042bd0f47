// The no-allocation proof for the whole core, in one program because it
// replaces malloc for the whole program (test/alloc_counter.h): every
// compute function of kinematics.c, rnea.c, energy.c, coriolis.c, crba.c,
// aba.c, induced.c, integrate.c and filter.c, and an error path, runs with
// every allocation counted and every return code checked (a call that
// returned early would allocate nothing and prove nothing).
#include "jk_test_util.h"

extern "C" {
#include "jk/filter.h"
}
#include "alloc_counter.h"

namespace {

TEST(Alloc, HookCountsAllocations) {
  // the hook itself must work, or the test below proves nothing
  g_allocs = 0;
  g_counting = true;
  void *volatile p = malloc(16);
  g_counting = false;
  free(p);
  EXPECT_EQ(g_allocs.load(), 1);
}

TEST(Alloc, HookSeesTheCoresAllocations) {
  // jk_core is a shared library: its malloc calls reach this program's
  // malloc only through symbol interposition, which this proves (a core
  // whose allocations went around the hook would pass the test below
  // whatever it did)
  std::mt19937 rng(7);
  auto m = jkt::random_model(rng, 3, 1, false);
  g_allocs = 0;
  g_counting = true;
  jk_data *d = jk_data_create(m.get());
  g_counting = false;
  ASSERT_NE(d, nullptr);
  jk_data_destroy(d);
  EXPECT_GE(g_allocs.load(), 1) << "jk_data_create's allocation was not counted";
}

TEST(Alloc, ComputeFunctionsDoNotAllocate) {
  std::mt19937 rng(31);
  auto m = jkt::random_model(rng, 8, 1 | 2 | 4 | 8 | 16, true);
  jkt::Data d(jk_data_create(m.get()));
  const jk_model *M = m.get();
  jk_data *D = d.get();
  int nv = M->nv;
  auto q = jkt::random_q(rng, M), qd = jkt::random_vec(rng, nv), qdd = jkt::random_vec(rng, nv);
  std::vector<double> tau(nv), out(nv * (nv + 3)), Cm(nv * nv), fext(6 * M->nbody, 0.5), prox(M->nbody),
      dist(M->nbody), power(nv), q2(M->nq), bad = q;
  bad[M->nq - 1] = NAN;
  int wb = 1;
  double wf[6] = {1, 2, 3, 4, 5, 6}, fb[6], R[9], p[3], ke, pe;
  jk_butter bw;
  ASSERT_EQ(jk_butter_lowpass(&bw, 4, 6.0, 100.0), JK_OK);
  jk_butter_state st;
  std::vector<double> sig(64, 1.0), filt(64), work(JK_FILTFILT_WORK(64)), tt(64), dx(64);
  for (int k = 0; k < 64; k++) tt[k] = 0.01 * k;

  // every call's return code is checked (counted after the loop, so that
  // gtest's own bookkeeping allocates nothing while counting): a call that
  // returned early would allocate nothing and prove nothing
  std::vector<double> in(nv), vel(nv), grav(nv), ext(nv);
  int bad_rc = 0, ok = 0;
  const auto check = [&](int rc) { rc == JK_OK ? ok++ : bad_rc++; };
  g_allocs = 0;
  g_counting = true;
  for (int rep = 0; rep < 3; rep++) {
    check(jk_kinematics(M, D, q.data()));
    check(jk_rnea(M, D, q.data(), qd.data(), qdd.data(), fext.data(), tau.data()));
    check(jk_effort_split(M, D, q.data(), qd.data(), qdd.data(), fext.data(), tau.data(), in.data(), vel.data(),
                          grav.data(), ext.data()));
    check(jk_segment_power(M, D, prox.data(), dist.data()));
    jk_joint_power(M, tau.data(), qd.data(), power.data());
    check(jk_gravity(M, D, q.data(), tau.data()));
    check(jk_coriolis(M, D, q.data(), qd.data(), tau.data()));
    check(jk_coriolis_matrix(M, D, q.data(), qd.data(), Cm.data()));
    check(jk_crba(M, D, q.data()));
    check(jk_factor(M, D));
    jk_solve(M, D, tau.data());
    check(jk_aba(M, D, q.data(), qd.data(), tau.data(), fext.data(), qdd.data()));
    check(jk_induced(M, D, q.data(), qd.data(), tau.data(), 1, &wb, wf, out.data()));
    check(jk_energy(M, D, q.data(), qd.data(), &ke, &pe));
    check(jk_wrench_world(M, D, 1, wf, wf + 3, nullptr, fb));
    check(jk_wrench_link(M, 0, wf, fb));
    jk_link_pose(M, D, 1, R, p);
    jk_integrate_q(M, q.data(), qd.data(), 1e-3, q2.data());
    check(jk_rk4(M, D, q.data(), qd.data(), tau.data(), fext.data(), 1e-3, q2.data(), qd.data()));
    const int rc_bad = jk_rnea(M, D, bad.data(), qd.data(), qdd.data(), nullptr, tau.data());  // the error path too
    if (rc_bad == JK_OK) bad_rc++;
    jk_butter_reset(&bw, &st, 1.0);
    jk_butter_step(&bw, &st, 2.0);
    check(jk_filtfilt(&bw, sig.data(), 64, filt.data(), work.data()));
    check(jk_diff(tt.data(), sig.data(), 64, dx.data()));
    check(jk_diff2(tt.data(), sig.data(), 64, dx.data()));
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(bad_rc, 0) << "a counted call failed (or the bad q was accepted): " << D->error;
  EXPECT_EQ(ok, 3 * 18);
  EXPECT_NE(std::string(D->error), "");  // the error path ran
}

}  // namespace
