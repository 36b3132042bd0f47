// The compute functions make no heap allocation: every allocation is
// counted while they run (test/alloc_counter.h).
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

  g_allocs = 0;
  g_counting = true;
  for (int rep = 0; rep < 3; rep++) {
    jk_kinematics(M, D, q.data());
    jk_rnea(M, D, q.data(), qd.data(), qdd.data(), fext.data(), tau.data());
    jk_segment_power(M, D, prox.data(), dist.data());
    jk_joint_power(M, tau.data(), qd.data(), power.data());
    jk_gravity(M, D, q.data(), tau.data());
    jk_coriolis(M, D, q.data(), qd.data(), tau.data());
    jk_coriolis_matrix(M, D, q.data(), qd.data(), Cm.data());
    jk_crba(M, D, q.data());
    jk_factor(M, D);
    jk_solve(M, D, tau.data());
    jk_aba(M, D, q.data(), qd.data(), tau.data(), fext.data(), qdd.data());
    jk_induced(M, D, q.data(), qd.data(), tau.data(), 1, &wb, wf, out.data());
    jk_energy(M, D, q.data(), qd.data(), &ke, &pe);
    jk_wrench_world(M, D, 1, wf, wf + 3, nullptr, fb);
    jk_wrench_link(M, 0, wf, fb);
    jk_link_pose(M, D, 1, R, p);
    jk_integrate_q(M, q.data(), qd.data(), 1e-3, q2.data());
    jk_rk4(M, D, q.data(), qd.data(), tau.data(), fext.data(), 1e-3, q2.data(), qd.data());
    jk_rnea(M, D, bad.data(), qd.data(), qdd.data(), nullptr, tau.data());  // the error path too
    jk_butter_reset(&bw, &st, 1.0);
    jk_butter_step(&bw, &st, 2.0);
    jk_filtfilt(&bw, sig.data(), 64, filt.data(), work.data());
    jk_diff(tt.data(), sig.data(), 64, dx.data());
    jk_diff2(tt.data(), sig.data(), 64, dx.data());
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_NE(std::string(D->error), "");  // the error path ran
}

}  // namespace
