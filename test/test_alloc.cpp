// The no-allocation proof for the whole core, in one program because it
// replaces malloc for the whole program (test/alloc_counter.h): every
// compute function of kinematics.c, rnea.c, energy.c, coriolis.c, crba.c,
// aba.c, induced.c, integrate.c and filter.c, and an error path, runs with
// every allocation counted and every return code checked (a call that
// returned early would allocate nothing and prove nothing); then the
// estimator's every call (estimator.c) on a stream that takes each path,
// and the assist controller's (assist.c) through each of its paths.
#include "jk_test_util.h"

extern "C" {
#include "jk/assist.h"
#include "jk/estimator.h"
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

// The estimator after create: low-pass with the warm-up replay, a held
// state released by its wrench and one by poll, link- and pose-frame
// wrenches, stale inputs, induced accelerations, a timing break, a clock
// jump, rejections; every output counted by the callback (a stream that
// output nothing would prove nothing).
void count_outputs(void *user, const jk_est_output *) { ++*static_cast<long *>(user); }

TEST(Alloc, EstimatorDoesNotAllocate) {
  std::mt19937 rng(5);
  auto m = jkt::random_model(rng, 6, 1 | 2, false);
  long outputs = 0;
  const int link = m->nlink - 1;
  const jk_est_wrench_input in[2] = {{"a", link, 0.0}, {"b", link, 0.2}};
  jk_est_config c = jk_estimator_defaults();
  c.cutoff_hz = 20;
  c.wrench_wait = 0.004;
  c.steady_clock = 1;
  c.stale_skip = 0;
  c.induced = 1;
  c.nwrench = 2;
  c.external_wrenches = in;
  c.on_output = count_outputs;
  c.on_output_user = &outputs;
  const int dofs[2] = {1, 4};  // device efforts at two joints
  c.ndevice = 2;
  c.device_dofs = dofs;
  char err[256];
  jk_estimator *e = jk_estimator_create(m.get(), &c, err, sizeof err);
  ASSERT_NE(e, nullptr) << err;
  auto q = jkt::random_q(rng, m.get()), qd = jkt::random_vec(rng, m->nv);
  const double w[6] = {0.1, 0.2, 0.3, 4, 5, 6}, R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, p[3] = {1, 2, 3};
  const int64_t h = 1000000, t0 = 4000000000LL * 1000000000LL;  // 1 kHz, 4e9 s
  long rejected = 0;
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < 300; k++) {
    int64_t t = t0 + k * h + (k >= 200 ? 50 * h : 0);  // a timing break at 200
    if (k == 250) jk_estimator_push_state(e, t - 100 * h, t, t, q.data(), nullptr);  // clock jump
    const bool gap = k >= 100 && k < 160;  // input a silent for 60 ms: stale
    if (k % 3 != 2 && !gap) jk_estimator_push_wrench(e, t, t, 0, t, w, link, nullptr, nullptr);
    if (k % 4 != 3) jk_estimator_push_wrench(e, t, t, 1, t, w, -1, R, p);
    const bool device_gap = k >= 20 && k < 90;  // device silent for 70 ms: stale
    if (k % 2 == 0 && !device_gap) jk_estimator_push_device(e, t, t, t + h / 2, qd.data());
    q[0] += 1e-3;
    rejected += jk_estimator_push_state(e, t, t, t, q.data(), k % 2 ? qd.data() : nullptr) != JK_EST_NONE;
    jk_estimator_poll(e, t + h / 2, t + 5 * h);
  }
  q[0] = NAN;
  rejected += jk_estimator_push_state(e, t0 + 400 * h, t0, t0 + 400 * h, q.data(), nullptr) == JK_EST_NON_FINITE;
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GT(outputs, 150);  // of 300: the warm-ups, gaps and stale spans above withhold the rest
  EXPECT_GT(jk_estimator_count(e, JK_EST_INPUT_GAP), 0);  // the device's hole before its interval is known
  EXPECT_GT(jk_estimator_count(e, JK_EST_STALE_WRENCH), 0);
  EXPECT_GT(jk_estimator_count(e, JK_EST_STALE_DEVICE), 0);
  EXPECT_GT(jk_estimator_count(e, JK_EST_TIMING_BREAK), 0);
  EXPECT_GT(jk_estimator_count(e, JK_EST_CLOCK_JUMP), 0);
  EXPECT_EQ(jk_estimator_count(e, JK_EST_NON_FINITE), 1);
  EXPECT_GT(rejected, 0);
  jk_estimator_destroy(e);
}

TEST(Alloc, AssistDoesNotAllocate) {
  std::mt19937 rng(7);
  auto m = jkt::random_model(rng, 5, 1 | 2, false);
  const char *joints[2] = {m->body_jntname[m->dof_body[3]], m->body_jntname[m->dof_body[1]]};
  jk_assist_config c = jk_assist_defaults();
  c.njoint = 2;
  c.joints = joints;
  c.gain = 0.3;
  c.max_effort = 5.0;  // reached: clamped
  c.max_rate = 200.0;  // reached: rate-limited
  char err[256];
  jk_assist *a = jk_assist_create(m.get(), &c, err, sizeof err);
  ASSERT_NE(a, nullptr) << err;
  std::vector<double> bio(m->nv, 0.0);
  double cmd[2];
  const int64_t h = 1000000;
  long on = 0;
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < 400; k++) {
    const int64_t now = 7 * h + k * h + (k >= 300 ? 100 * h : 0);  // silent 100 ms at 300
    for (int j = 0; j < m->nv; j++) bio[j] = 40.0 * std::sin(0.02 * k + j);
    if (k == 150) bio[3] = NAN;
    if (k == 200) jk_assist_sample(a, now - 50 * h, bio.data(), cmd);  // clock back
    if (k % 5 != 4) on += jk_assist_sample(a, now, bio.data(), cmd) == JK_ASSIST_ON;
    jk_assist_tick(a, now + h / 2, cmd);
    if (k == 299)
      for (int i = 1; i <= 30; i++) jk_assist_tick(a, now + i * h, cmd);  // stale
  }
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GT(on, 250);
  EXPECT_EQ(jk_assist_stops(a, JK_ASSIST_NON_FINITE), 1);
  EXPECT_EQ(jk_assist_stops(a, JK_ASSIST_CLOCK_JUMP), 1);
  EXPECT_EQ(jk_assist_stops(a, JK_ASSIST_STALE), 1);
  EXPECT_GT(jk_assist_clamped(a), 0);
  EXPECT_GT(jk_assist_rate_limited(a), 0);
  jk_assist_destroy(a);
}

}  // namespace
