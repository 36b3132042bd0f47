// The assist loop closed in process, with no ROS: the simulated walking leg
// (src/sim: the trajectory controller is the human, jk::sim::Exoskeleton the
// device at the ankle) -> the estimator (include/jk/estimator.h: joint
// states, the force plate, the device's applied torque) -> the assist
// controller (include/jk/assist.h) -> the device command, applied from the
// next step on (one sample of transport, as through jk_simulator's topics).
//
// Checked: at gain 0.3 the human's own ankle moment and positive work fall
// to about 1 / (1 + 0.3) of the total, against the same walk at gain 0,
// while the motion keeps tracking (tolerances in the tests, with their
// reasons); the estimator's biological moment matches the human's true
// part in the loop; a silent or non-finite joint-state stream stops the
// device within one watchdog period; built a second time with the
// counting malloc (JK_COUNT_ALLOC): the estimator and the assist allocate
// nothing per sample in the loop. Prints the figures docs/assist.md quotes.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jk/assist.h"
#include "jk/estimator.h"
#include "sim_leg3.h"
#include "simulation.h"

#ifdef JK_COUNT_ALLOC
#include "alloc_counter.h"
#endif

namespace {

using jk::sim::Exoskeleton;
using jk::sim::Simulation;
using jk::sim::TrackingController;
using jk::sim::Trajectory;

constexpr int64_t kMs = 1000000;        // ns
constexpr int64_t kT0 = 1000000 * kMs;  // the stamps start at 1000 s
constexpr double kStride = 1.1;         // s, data/leg3_walk_fourier.csv
constexpr int kStrides = 6;             // simulated; the first is left out
constexpr double kWatchdog = 0.02;      // s, the assist's

struct Faults {
  int silent_from = -1, silent_to = -1;  // steps whose joint state never reaches the estimator
  int nan_from = -1, nan_to = -1;        // steps whose joint state reaches it as NaN
};

// what the run measured over strides 2..6 at the ankle
struct Figures {
  double human_rms = 0, human_peak = 0, human_pos_work = 0;  // N m, N m, J per stride
  double total_rms = 0, device_rms = 0, device_peak = 0;     // N m
  double bio_err_rms = 0;  // estimator's biological - the human's true part, N m
  double track_rms = 0;    // ankle angle - the commanded trajectory, rad
  double track_max = 0;    // rad
  long samples = 0, clamped = 0, rate_limited = 0;
  double loop_ns = 0;  // mean wall time of estimator + assist per sample
  long allocs = -1;    // counted (JK_COUNT_ALLOC), over the whole loop after warm-up
  // the faults: the step of the last joint state the estimator took before
  // them and the first step from which the device was at 0
  int last_good = -1, zero_from = -1;
  std::string stop_message;
};

struct Loop {
  jk::ModelPtr est_model = jkt::leg3();
  Simulation sim{jkt::leg3(), jkt::leg3_contact()};
  Trajectory traj = Trajectory::load(jkt::kWalk, sim.model());
  TrackingController human{
      sim.model(), traj, {300, 300, 100}, {30, 15, 5}};  // config/sim_leg3.yaml
  Exoskeleton exo{sim.model(), {"ankle_joint"}, 50.0, 0.05};
  jk_estimator *est = nullptr;
  jk_assist *assist = nullptr;
  int ankle = jk::joint_dof(sim.model(), "ankle_joint");

  bool adapts;  // the human relieves itself by the device's torque (Exoskeleton::relieve)

  Loop(double gain, bool adapts_) : adapts(adapts_) {
    // the estimator as config/assist_leg3.yaml configures jk_assist's
    const jk_est_wrench_input plate = {"force_plate", jk_model_link(est_model.get(), "foot"), 0.0};
    jk_est_config c = jk_estimator_defaults();
    c.gravity[0] = 0;
    c.gravity[1] = -jkt::kG;
    c.gravity[2] = 0;
    c.sample_rate_hz = 1000.0;
    c.nwrench = 1;
    c.external_wrenches = &plate;
    c.ndevice = 1;
    c.device_dofs = &ankle;
    char err[256];
    est = jk_estimator_create(est_model.get(), &c, err, sizeof err);
    EXPECT_NE(est, nullptr) << err;
    const char *const joints[] = {"ankle_joint"};
    jk_assist_config a = jk_assist_defaults();
    a.njoint = 1;
    a.joints = joints;
    a.gain = gain;
    a.watchdog = kWatchdog;
    assist = jk_assist_create(est_model.get(), &a, err, sizeof err);
    EXPECT_NE(assist, nullptr) << err;
    double q[3], qd[3];
    traj.eval(0.0, q, qd, nullptr);
    sim.set_state(q, qd);
  }
  ~Loop() {
    jk_assist_destroy(assist);
    jk_estimator_destroy(est);
  }

  Figures run(const Faults &f = Faults()) {
    Figures out;
    const int n = sim.model().nv, steps = static_cast<int>(std::lround(kStrides * kStride / 1e-3));
    const int from = static_cast<int>(std::lround(kStride / 1e-3));  // the first stride left out
    std::vector<double> h(n), total(n), q(n), qd(n), qdes(n), bio_prev(n, 0.0);
    const std::vector<std::string> names = {"ankle_joint"};
    std::vector<double> cmd(1, 0.0);
    const double nan = std::nan("");
    double loop_s = 0, sum_h2 = 0, sum_t2 = 0, sum_d2 = 0, sum_e2 = 0, sum_x2 = 0;
    long outputs_before = 0, nbio = 0;
    bool have_bio = false;
    for (int k = 0; k < steps; k++) {
      if (k == from) {
#ifdef JK_COUNT_ALLOC
        g_allocs = 0;
        g_counting = true;
#endif
      }
      const double t = sim.time();
      const int64_t now = kT0 + k * kMs;
      EXPECT_EQ(human.effort(t, sim.q(), sim.qd(), h.data()), JK_OK) << human.error();
      if (adapts) exo.relieve(h.data());
      exo.apply(h.data(), t, total.data());
      const std::vector<double> &device = exo.last_effort();
      // the "sensors": what the loop gets at t_k (the plate wrench in the
      // plate frame, the joint state, the torque the device applies)
      const auto wall0 = std::chrono::steady_clock::now();
      jk_estimator_push_wrench(est, now, now, 0, now, sim.plate_wrench().data(), -1,
                               sim.plate_rotation().data(), sim.plate_origin().data());
      const bool silent = k >= f.silent_from && k < f.silent_to;
      const bool bad = k >= f.nan_from && k < f.nan_to;
      for (int j = 0; j < n; j++) q[j] = bad ? nan : sim.q()[j], qd[j] = sim.qd()[j];
      if (!silent)
        jk_estimator_push_state_device(est, now, now, now, q.data(), qd.data(), device.data());
      if (jk_estimator_outputs(est) > outputs_before) {
        outputs_before = jk_estimator_outputs(est);
        const jk_est_output *o = jk_estimator_output(est);
        jk_assist_sample(assist, now, o->biological, cmd.data());
        // the estimate at t_k against the human's part applied over [t_k, t_k+1)
        if (k >= from) sum_e2 += std::pow(o->biological[ankle] - h[ankle], 2), nbio++;
        have_bio = true;
        if (!silent && !bad && out.zero_from < 0) out.last_good = k;
      } else {
        jk_assist_tick(assist, now, cmd.data());
      }
      loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      if (out.zero_from < 0 && out.last_good >= 0 && (silent || bad) && cmd[0] == 0.0) {
        out.zero_from = k;
        out.stop_message = jk_assist_message(assist);
      }
      // the device takes the command for the next step
      EXPECT_EQ(exo.command(names, cmd, t), "");
      if (k >= from) {
        traj.eval(t, qdes.data(), nullptr, nullptr);
        const double e = sim.q()[ankle] - qdes[ankle];
        sum_h2 += h[ankle] * h[ankle];
        sum_t2 += total[ankle] * total[ankle];
        sum_d2 += device[ankle] * device[ankle];
        sum_x2 += e * e;
        out.human_peak = std::max(out.human_peak, std::fabs(h[ankle]));
        out.device_peak = std::max(out.device_peak, std::fabs(device[ankle]));
        out.track_max = std::max(out.track_max, std::fabs(e));
        out.human_pos_work += std::max(0.0, h[ankle] * sim.qd()[ankle]) * 1e-3;
        out.samples++;
      }
      EXPECT_EQ(sim.step(total.data()), JK_OK) << sim.error();
    }
#ifdef JK_COUNT_ALLOC
    g_counting = false;
    out.allocs = g_allocs.load();
#endif
    EXPECT_TRUE(have_bio);
    const double ns = static_cast<double>(out.samples);
    out.human_rms = std::sqrt(sum_h2 / ns);
    out.total_rms = std::sqrt(sum_t2 / ns);
    out.device_rms = std::sqrt(sum_d2 / ns);
    out.track_rms = std::sqrt(sum_x2 / ns);
    out.bio_err_rms = nbio ? std::sqrt(sum_e2 / nbio) : nan;
    out.human_pos_work /= kStrides - 1;
    out.loop_ns = 1e9 * loop_s / steps;
    out.clamped = jk_assist_clamped(assist);
    out.rate_limited = jk_assist_rate_limited(assist);
    return out;
  }
};

void print(const char *what, const Figures &r) {
  std::printf(
      "%s: ankle human rms %.3f N m, peak %.3f N m, positive work %.4f J/stride; total rms %.3f; "
      "device rms %.3f, peak %.3f; biological - true human rms %.4f N m; tracking rms %.5f rad, "
      "max %.5f rad; estimator + assist %.0f ns/sample; %ld samples clamped, %ld rate-limited\n",
      what, r.human_rms, r.human_peak, r.human_pos_work, r.total_rms, r.device_rms, r.device_peak,
      r.bio_err_rms, r.track_rms, r.track_max, r.loop_ns, r.clamped, r.rate_limited);
}

// Expected: with device = g x biological and biological = total - device,
// the human's part is total / (1 + g), 0.769 of the total at g = 0.3, if the
// total stays the same. A human who adapts (relieves itself by the device's
// torque) keeps the motion, hence the total: its ankle moment falls to
// ~0.769 of gain 0's. Tolerances: 0.03 on the rms ratio (the command's
// low-pass lags 11.2 ms behind a stance moment rising over ~0.1 s: up to
// g x 0.011 / 0.1 = 3 %; the estimator's error, 2.5 % of the moment, enters
// times g), 0.05 on the peak and the positive work (a peak and a
// rectified integral feel the lag at their single instant, and the zero
// crossings of power); the total and the tracking within 1 % (the motion
// is the human's, the device changes it over one step only). A human who
// does not adapt (its tracking controller meets the device as a
// disturbance) is not relieved: in stance the foot passes the device's
// torque into the ground, the total grows by the device's part, and the
// human's moment does not fall.
TEST(AssistLoop, GainReducesTheHumansAnkleMomentAndWorkWhileTracking) {
  Loop off(0.0, true), on(0.3, true), rigid(0.3, false);
  const Figures r0 = off.run(), r3 = on.run(), rr = rigid.run();
  print("gain 0", r0);
  print("gain 0.3, adapting human", r3);
  print("gain 0.3, non-adapting human", rr);
  for (const Figures *r : {&r3, &rr})
    std::printf(
        "%s / gain 0: human rms %.3f, peak %.3f, positive work %.3f; total rms %.3f; "
        "tracking rms %.3f; expected 1 / (1 + 0.3) = %.3f of an unchanged total\n",
        r == &r3 ? "adapting" : "non-adapting", r->human_rms / r0.human_rms,
        r->human_peak / r0.human_peak, r->human_pos_work / r0.human_pos_work,
        r->total_rms / r0.total_rms, r->track_rms / r0.track_rms, 1 / 1.3);
  const double expect = 1 / 1.3;
  EXPECT_EQ(r0.device_rms, 0.0);
  EXPECT_NEAR(r3.human_rms / r0.human_rms, expect, 0.03);
  EXPECT_NEAR(r3.human_peak / r0.human_peak, expect, 0.05);
  EXPECT_NEAR(r3.human_pos_work / r0.human_pos_work, expect, 0.05);
  EXPECT_NEAR(r3.total_rms / r0.total_rms, 1.0, 0.01);
  EXPECT_NEAR(r3.track_rms / r0.track_rms, 1.0, 0.01);
  EXPECT_NEAR(r3.track_max / r0.track_max, 1.0, 0.01);
  // the estimate the assist acts on: within 5 % of the human's moment (rms)
  for (const Figures *r : {&r0, &r3, &rr}) EXPECT_LT(r->bio_err_rms, 0.05 * r->human_rms);
  EXPECT_GT(rr.total_rms / r0.total_rms, 1.2);
  EXPECT_GT(rr.human_rms / r0.human_rms, 1.0);
#ifdef JK_COUNT_ALLOC
  for (const Figures *r : {&r0, &r3, &rr}) EXPECT_EQ(r->allocs, 0);
#endif
}

// The estimator gets no joint state (silent) or NaN ones for 100 ms in mid
// stance: no biological moment comes out, and the device command is 0 from
// exactly one watchdog (20 ms, 20 steps) after the last good state; the
// device applies that 0 from the next step. Afterwards the assist comes
// back, from rest.
TEST(AssistLoop, SilentOrNonFiniteJointStatesStopTheDeviceWithinTheWatchdog) {
  const int from = 3685, to = 3785;  // 35 % of the fourth stride: mid stance
  for (int kind = 0; kind < 2; kind++) {
    Loop loop(0.3, true);
    Faults f;
    (kind == 0 ? f.silent_from : f.nan_from) = from;
    (kind == 0 ? f.silent_to : f.nan_to) = to;
    const Figures r = loop.run(f);
    const char *what = kind == 0 ? "silent" : "non-finite";
    std::printf(
        "%s joint states from step %d: last good state %d, device command 0 from step %d (%s)\n",
        what, from, r.last_good, r.zero_from, r.stop_message.c_str());
    EXPECT_EQ(r.last_good, from - 1) << what;
    EXPECT_EQ(r.zero_from - r.last_good, static_cast<int>(std::lround(kWatchdog / 1e-3))) << what;
    EXPECT_NE(r.stop_message.find("no biological moment for 0.020000 s"), std::string::npos)
        << r.stop_message;
    EXPECT_EQ(jk_assist_stops(loop.assist, JK_ASSIST_STALE), 1) << what;
    EXPECT_EQ(jk_assist_state_now(loop.assist), JK_ASSIST_ON) << what;  // back after the fault
    if (kind == 1) {
      EXPECT_EQ(jk_estimator_count(loop.est, JK_EST_NON_FINITE), to - from);
    }
  }
}

}  // namespace
