// The estimator's C API where the node's pipeline tests (test_kinetics_pipeline*.cpp,
// which run every behaviour through it) do not reach: configuration errors,
// reason names, the caller's notes, the steady clock of wrench_wait, mimic
// joints not measured, the low-pass warm-up and its delay in integer
// nanoseconds, the moving base's pose callback. The closed-form check from plain C is test_estimator_c.c; the
// no-allocation proof is test_alloc.cpp. The device efforts (biological =
// total - device, their alignment, validation and stale policy) are here.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>

#include "jk_test_util.h"

extern "C" {
#include "jk/estimator.h"
}

namespace {

constexpr int64_t kSec = 1000000000;

struct Outputs {
  int n = 0;
  jk_est_output last{};
  std::vector<double> q;
};

void count_output(void *user, const jk_est_output *o) {
  auto *s = static_cast<Outputs *>(user);
  s->n++;
  s->last = *o;
  s->q.assign(o->q, o->q + 2);
}

struct Estimator {
  jk_estimator *e = nullptr;
  char err[256] = "";
  Estimator(jk_model *m, const jk_est_config &c) { e = jk_estimator_create(m, &c, err, sizeof err); }
  ~Estimator() { jk_estimator_destroy(e); }
};

TEST(Estimator, ReasonNamesAreDistinct) {
  std::set<std::string> names;
  for (int r = 0; r < JK_EST_REASON_COUNT; r++) {
    const std::string name = jk_est_reason_name(r);
    EXPECT_NE(name, "unknown reason") << r;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(JK_EST_REASON_COUNT));
  EXPECT_STREQ(jk_est_reason_name(JK_EST_REASON_COUNT), "unknown reason");
  EXPECT_STREQ(jk_est_reason_name(-1), "unknown reason");
}

TEST(Estimator, ConfigurationErrorsNameTheField) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  const jk_est_wrench_input good{"w", 2, 0.0};
  struct Case {
    const char *says;
    void (*edit)(jk_est_config &, jk_est_wrench_input &);
  };
  const Case cases[] = {
      {"moving_base: the model needs a floating root joint", [](jk_est_config &c, jk_est_wrench_input &) { c.moving_base = 1; }},
      {"gravity", [](jk_est_config &c, jk_est_wrench_input &) { c.gravity[0] = NAN; }},
      {"cutoff_hz", [](jk_est_config &c, jk_est_wrench_input &) { c.cutoff_hz = INFINITY; }},
      {"filter_order", [](jk_est_config &c, jk_est_wrench_input &) { c.filter_order = 0; }},
      {"sample_rate_hz", [](jk_est_config &c, jk_est_wrench_input &) { c.sample_rate_hz = -1; }},
      {"wrench_max_age", [](jk_est_config &c, jk_est_wrench_input &) { c.wrench_max_age = 0; }},
      {"wrench_wait", [](jk_est_config &c, jk_est_wrench_input &) { c.wrench_wait = NAN; }},
      {"mimic_tolerance", [](jk_est_config &c, jk_est_wrench_input &) { c.mimic_tolerance = -1; }},
      {"effort_scale", [](jk_est_config &c, jk_est_wrench_input &) { c.effort_scale = -1; }},
      {"external_wrenches[0]: link 7", [](jk_est_config &, jk_est_wrench_input &w) { w.link = 7; }},
      {"external_wrenches[0]: max_age", [](jk_est_config &, jk_est_wrench_input &w) { w.max_age = -0.1; }},
      {"cutoff_hz 60", [](jk_est_config &c, jk_est_wrench_input &) {
         c.cutoff_hz = 60;  // above Nyquist of 100 Hz
         c.sample_rate_hz = 100;
       }},
  };
  for (const Case &k : cases) {
    jk_est_config c = jk_estimator_defaults();
    jk_est_wrench_input w = good;
    c.nwrench = 1;
    c.external_wrenches = &w;
    k.edit(c, w);
    Estimator est(m.get(), c);
    EXPECT_EQ(est.e, nullptr) << k.says;
    EXPECT_NE(std::strstr(est.err, k.says), nullptr) << k.says << ": " << est.err;
  }
  jk_est_config c = jk_estimator_defaults();
  c.nwrench = 1;
  c.external_wrenches = &good;
  Estimator ok(m.get(), c);
  EXPECT_NE(ok.e, nullptr) << ok.err;
  EXPECT_STREQ(ok.err, "");
}

TEST(Estimator, NotesAreCountedWithTheirMessage) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Estimator est(m.get(), jk_estimator_defaults());
  ASSERT_NE(est.e, nullptr) << est.err;
  EXPECT_STREQ(jk_estimator_message(est.e), "");
  EXPECT_EQ(jk_estimator_note(est.e, JK_EST_MISSING_JOINT, "joint '%s' is missing", "joint2"),
            JK_EST_MISSING_JOINT);
  EXPECT_EQ(jk_estimator_count(est.e, JK_EST_MISSING_JOINT), 1);
  EXPECT_STREQ(jk_estimator_message(est.e), "joint 'joint2' is missing");
  // not a reason: nothing recorded
  EXPECT_EQ(jk_estimator_note(est.e, JK_EST_REASON_COUNT, "x"), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_note(est.e, JK_EST_NONE, "x"), JK_EST_NONE);
  EXPECT_STREQ(jk_estimator_message(est.e), "joint 'joint2' is missing");
}

// wrench_wait runs on `now` and on the steady clock both: a state waits
// until both have passed it (or its wrench comes)
TEST(Estimator, WrenchWaitOnBothClocks) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Outputs out;
  const jk_est_wrench_input w{"hand", jk_model_link(m.get(), "link2"), 0.0};
  jk_est_config c = jk_estimator_defaults();
  c.nwrench = 1;
  c.external_wrenches = &w;
  c.wrench_wait = 0.02;
  c.steady_clock = 1;
  c.stale_skip = 0;
  c.on_output = count_output;
  c.on_output_user = &out;
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const double q[2] = {0.1, 0.2}, f[6] = {0, 0, 0, 1, 2, 3};
  const int64_t t = 5 * kSec, s0 = 77 * kSec, ms = kSec / 1000;
  // a wrench at or after the stamp releases it at once
  EXPECT_EQ(jk_estimator_push_state(est.e, t, s0, t, q, nullptr), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 1);
  EXPECT_EQ(jk_estimator_push_wrench(est.e, t + ms, s0 + ms, 0, t, f, w.link, nullptr, nullptr), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 0);
  EXPECT_EQ(out.n, 1);
  // without one: held while either clock is short of the wait
  EXPECT_EQ(jk_estimator_push_state(est.e, t + 10 * ms, s0 + 10 * ms, t + 10 * ms, q, nullptr), JK_EST_NONE);
  jk_estimator_poll(est.e, t + 40 * ms, s0 + 15 * ms);  // now ran ahead (a bag catching up)
  EXPECT_EQ(jk_estimator_held(est.e), 1);
  jk_estimator_poll(est.e, t + 15 * ms, s0 + 40 * ms);  // the steady clock ran ahead
  EXPECT_EQ(jk_estimator_held(est.e), 1);
  // both passed: released, aligned to the sample 10 ms before (within max_age)
  EXPECT_EQ(jk_estimator_poll(est.e, t + 40 * ms, s0 + 40 * ms), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 0);
  EXPECT_EQ(out.n, 2);
  EXPECT_EQ(out.last.input_stamp, t + 10 * ms);
  // a poll at an earlier now than the last push is ignored, not a clock jump
  EXPECT_EQ(jk_estimator_push_state(est.e, t + 100 * ms, s0 + 100 * ms, t + 100 * ms, q, nullptr), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_poll(est.e, t + 50 * ms, s0 + 200 * ms), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 1);
  EXPECT_EQ(jk_estimator_count(est.e, JK_EST_CLOCK_JUMP), 0);
  // then stale (the wrench 100 ms old, max_age 50 ms): stale_skip 0 outputs it as no contact
  EXPECT_EQ(jk_estimator_poll(est.e, t + 130 * ms, s0 + 130 * ms), JK_EST_STALE_WRENCH);
  EXPECT_EQ(out.n, 3);
  EXPECT_EQ(jk_estimator_stale(est.e, 0), 1);
}

// jk_estimator_last_state: the node's watchdog asks it whether a stream
// that resumes continues the derivatives' history
TEST(Estimator, LastStateIsTheLastThroughTheChains) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Outputs out;
  const jk_est_wrench_input w{"hand", jk_model_link(m.get(), "link2"), 0.05};
  jk_est_config c = jk_estimator_defaults();
  c.nwrench = 1;
  c.external_wrenches = &w;
  c.stale_skip = 1;
  c.on_output = count_output;
  c.on_output_user = &out;
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const double q[2] = {0.1, 0.2}, bad[2] = {NAN, 0.2}, f[6] = {0, 0, 0, 1, 2, 3};
  const int64_t t = 5 * kSec, ms = kSec / 1000;
  EXPECT_EQ(jk_estimator_last_state(est.e), 0);
  EXPECT_EQ(jk_estimator_push_wrench(est.e, t, t, 0, t, f, w.link, nullptr, nullptr), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_push_state(est.e, t, t, t, q, nullptr), JK_EST_NONE);
  EXPECT_EQ(out.n, 1);
  EXPECT_EQ(jk_estimator_last_state(est.e), t);
  // no wrench within max_age: no output, but the state advanced the derivatives
  EXPECT_EQ(jk_estimator_push_state(est.e, t + 60 * ms, t + 60 * ms, t + 60 * ms, q, nullptr), JK_EST_STALE_WRENCH);
  EXPECT_EQ(out.n, 1);
  EXPECT_EQ(jk_estimator_last_state(est.e), t + 60 * ms);
  // an invalid state does not
  EXPECT_EQ(jk_estimator_push_state(est.e, t + 61 * ms, t + 61 * ms, t + 61 * ms, bad, nullptr), JK_EST_NON_FINITE);
  EXPECT_EQ(jk_estimator_last_state(est.e), t + 60 * ms);
  jk_estimator_reset(est.e);
  EXPECT_EQ(jk_estimator_last_state(est.e), 0);
}

// Followers not measured are ignored (even NaN) and follow their masters;
// measured ones are checked
TEST(Estimator, MimicJointsMeasuredOrNot) {
  auto m = jk::model_from_urdf_file(std::string(JK_SOURCE_DIR) + "/test/urdf/gripper_mimic.urdf");
  jk_est_config c = jk_estimator_defaults();
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const int master = jk_model_joint(m.get(), "left_finger_joint");
  const int follower = jk_model_joint(m.get(), "right_finger_joint");
  ASSERT_GE(master, 0);
  ASSERT_GE(follower, 0);
  ASSERT_EQ(m->body_mimic[follower], master);
  std::vector<double> q(m->nq, 0.01);
  q[m->body_qadr[follower]] = NAN;
  std::vector<unsigned char> measured(m->nbody, 0);
  jk_estimator_set_measured(est.e, measured.data());
  EXPECT_EQ(jk_estimator_push_state(est.e, kSec, 0, kSec, q.data(), nullptr), JK_EST_NONE)
      << jk_estimator_message(est.e);
  const jk_est_output *o = jk_estimator_output(est.e);
  EXPECT_DOUBLE_EQ(o->q[m->body_qadr[follower]],
                   m->body_mimic_mult[follower] * 0.01 + m->body_mimic_offset[follower]);
  jk_estimator_set_measured(est.e, nullptr);  // all measured
  EXPECT_EQ(jk_estimator_push_state(est.e, kSec, 0, 2 * kSec, q.data(), nullptr), JK_EST_NON_FINITE);
  EXPECT_NE(std::strstr(jk_estimator_message(est.e), "'right_finger_joint'"), nullptr) << jk_estimator_message(est.e);
  q[m->body_qadr[follower]] = 0.5;
  EXPECT_EQ(jk_estimator_push_state(est.e, kSec, 0, 2 * kSec, q.data(), nullptr), JK_EST_MIMIC_MISMATCH);
}

// With a low-pass and an estimated rate nothing is output until the rate is
// known (JK_EST_RATE_WINDOW intervals); the first output is stamped the
// input stamp minus the group delay, in whole nanoseconds
TEST(Estimator, LowPassWarmUpAndDelay) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Outputs out;
  jk_est_config c = jk_estimator_defaults();
  c.cutoff_hz = 5.0;
  c.on_output = count_output;
  c.on_output_user = &out;
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const double q[2] = {0.4, -0.3};
  const int64_t t0 = 3 * kSec * kSec, h = kSec / 1000;  // 3e9 s (> 2^31 s), 1 kHz
  for (int k = 0; k <= JK_EST_RATE_WINDOW; k++) {
    EXPECT_EQ(out.n, 0) << k;
    EXPECT_EQ(jk_estimator_push_state(est.e, t0 + k * h, 0, t0 + k * h, q, nullptr), JK_EST_NONE) << k;
  }
  ASSERT_EQ(out.n, 1);
  EXPECT_EQ(jk_estimator_interval(est.e), 1e-3);  // exact: every interval is 1e6 ns
  const double delay = 1e-3 / (2 * std::tan(M_PI * 5.0 * 1e-3) * std::sin(M_PI / 4));
  EXPECT_NEAR(jk_estimator_delay(est.e), delay, 1e-15);
  EXPECT_EQ(out.last.input_stamp, t0 + JK_EST_RATE_WINDOW * h);
  EXPECT_EQ(out.last.stamp, out.last.input_stamp - std::llround(delay * 1e9));
  // a constant input through a filter started at rest: the constant (rounding)
  EXPECT_NEAR(out.q[0], q[0], 1e-12);
  EXPECT_NEAR(out.q[1], q[1], 1e-12);
  EXPECT_NEAR(out.last.qd[0], 0.0, 1e-9);
}

// Moving base: the root pose from the callback at each stamp (the state's
// own root entries ignored); at rest the outputs are the static inverse
// dynamics at that pose, the six base efforts the weight the world would
// have to carry; no pose, or a quaternion off the unit sphere, is rejected
struct Pose {
  int have = 1;
  double p[3] = {0.1, -0.2, 0.9}, quat[4] = {0.0, 0.0, std::sin(0.2), std::cos(0.2)};
};

int pose_of(void *user, int64_t, double p[3], double quat[4], char *why, size_t len) {
  const Pose *s = static_cast<const Pose *>(user);
  if (!s->have) {
    std::snprintf(why, len, "tf has none yet");
    return 0;
  }
  std::copy(s->p, s->p + 3, p);
  std::copy(s->quat, s->quat + 4, quat);
  return 1;
}

TEST(Estimator, MovingBasePoseFromTheCallback) {
  std::mt19937 rng(11);
  auto m = jkt::random_model(rng, 3, 1 | 2, true);
  jkt::Data d(jk_data_create(m.get()));
  Pose pose;
  jk_est_config c = jk_estimator_defaults();
  c.moving_base = 1;
  c.base_pose = pose_of;
  c.base_pose_user = &pose;
  c.world_name = "odom";
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  std::vector<double> q = jkt::random_q(rng, m.get()), zero(m->nv, 0.0), tau(m->nv);
  q[0] = 99;  // ignored: the callback's pose is used
  for (int k = 1; k <= 3; k++)
    ASSERT_EQ(jk_estimator_push_state(est.e, k * kSec, 0, k * kSec, q.data(), nullptr), JK_EST_NONE)
        << jk_estimator_message(est.e);
  std::copy(pose.p, pose.p + 3, q.begin());
  std::copy(pose.quat, pose.quat + 4, q.begin() + 3);
  ASSERT_EQ(jk_rnea(m.get(), d.get(), q.data(), zero.data(), zero.data(), nullptr, tau.data()), JK_OK);
  const jk_est_output *o = jk_estimator_output(est.e);
  for (int i = 0; i < m->nv; i++) EXPECT_NEAR(o->tau[i], tau[i], 1e-9 * jkt::scale(tau)) << i;
  for (int i = 0; i < 7; i++) EXPECT_NEAR(o->q[i], q[i], 1e-15) << i;  // renormalised: rounding

  pose.have = 0;  // no wait: rejected at once, saying why
  EXPECT_EQ(jk_estimator_push_state(est.e, 4 * kSec, 0, 4 * kSec, q.data(), nullptr), JK_EST_NO_BASE_POSE);
  EXPECT_NE(std::strstr(jk_estimator_message(est.e), "in world_frame 'odom' (tf has none yet)"), nullptr)
      << jk_estimator_message(est.e);
  pose.have = 1;
  pose.quat[3] = 2.0;
  EXPECT_EQ(jk_estimator_push_state(est.e, 5 * kSec, 0, 5 * kSec, q.data(), nullptr), JK_EST_BAD_BASE_POSE);
  EXPECT_EQ(jk_estimator_outputs(est.e), 3);
}

// Device efforts: configuration errors name the field
TEST(Estimator, DeviceConfigurationErrorsNameTheField) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  struct Case {
    const char *says;
    std::vector<int> dofs;
    double max_age;
  };
  const Case cases[] = {
      {"device_dofs[0]: 2 is not a joint's velocity coordinate (0..1)", {2}, 0.0},
      {"device_dofs[0]: -1", {-1}, 0.0},
      {"device_dofs[1]: coordinate 1 appears twice (also at 0)", {1, 1}, 0.0},
      {"device_max_age", {1}, -1.0},
      {"device_dofs: 1 device coordinates but no array", {}, 0.0},
  };
  for (const Case &k : cases) {
    jk_est_config c = jk_estimator_defaults();
    c.ndevice = k.dofs.empty() ? 1 : static_cast<int>(k.dofs.size());
    c.device_dofs = k.dofs.empty() ? nullptr : k.dofs.data();
    c.device_max_age = k.max_age;
    Estimator est(m.get(), c);
    EXPECT_EQ(est.e, nullptr) << k.says;
    EXPECT_NE(std::strstr(est.err, k.says), nullptr) << k.says << ": " << est.err;
  }
}

// The two-link arm moving on a quadratic in time (measured velocities: the
// differentiated accelerations are exact after the chain's start), a device
// at joint2 only whose effort is linear in time and sampled half a step off
// the states (so the bracketing interpolation is exact too): biological =
// the closed-form effort minus the device's at the state's stamp, its power
// biological * qd, joint1's untouched. Tolerance 1e-9 N m: the accelerations'
// rounding (eps |qd| / h ~ 1e-13 rad/s^2 times inertias < 2 kg m^2) with a
// wide margin.
// the defaults with device efforts at the `n` coordinates `dofs`, outputs to `out`
jk_est_config device_config(const int *dofs, int n, Outputs *out) {
  jk_est_config c = jk_estimator_defaults();
  c.ndevice = n;
  c.device_dofs = dofs;
  c.on_output = count_output;
  c.on_output_user = out;
  return c;
}

struct Motion {
  static constexpr double a[2] = {0.3, -0.7}, b[2] = {0.8, 1.1}, c[2] = {-0.9, 0.6};
  double q(int i, double t) const { return a[i] + b[i] * t + c[i] * t * t; }
  double qd(int i, double t) const { return b[i] + 2 * c[i] * t; }
  static double device(double t) { return 0.5 + 2.0 * t; }  // N m at joint2
};

TEST(Estimator, BiologicalIsTotalMinusDeviceAligned) {
  const jkt::TwoLink p;
  auto m = jkt::make_two_link(p);
  Outputs out;
  const int dof[1] = {1};
  jk_est_config c = device_config(dof, 1, &out);
  c.gravity[1] = -p.g;  // the arm's plane is x-y
  c.gravity[2] = 0.0;
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const Motion mo;
  const int64_t t0 = 2 * kSec, h = kSec / 100;  // 100 Hz
  auto at = [&](int64_t t) { return 1e-9 * static_cast<double>(t - t0); };
  auto push_device = [&](int64_t t) {
    const double tau[2] = {123.0, Motion::device(at(t))};  // joint1's entry is not read
    return jk_estimator_push_device(est.e, t, 0, t, tau);
  };
  ASSERT_EQ(push_device(t0 - h / 2), JK_EST_NONE) << jk_estimator_message(est.e);
  double worst = 0;
  for (int k = 0; k < 50; k++) {
    const int64_t t = t0 + k * h;
    ASSERT_EQ(push_device(t + h / 2), JK_EST_NONE) << jk_estimator_message(est.e);
    const double s = at(t), q[2] = {mo.q(0, s), mo.q(1, s)}, qd[2] = {mo.qd(0, s), mo.qd(1, s)};
    ASSERT_EQ(jk_estimator_push_state(est.e, t + h / 2, 0, t, q, qd), JK_EST_NONE) << jk_estimator_message(est.e);
    ASSERT_EQ(out.n, k + 1);
    const jk_est_output &o = out.last;
    ASSERT_NE(o.device, nullptr);
    ASSERT_NE(o.biological, nullptr);
    ASSERT_NE(o.biological_power, nullptr);
    EXPECT_EQ(o.device[0], 0.0);
    EXPECT_NEAR(o.device[1], Motion::device(s), 1e-12) << k;  // interpolation of a line: rounding
    for (int i = 0; i < 2; i++) {
      EXPECT_EQ(o.biological[i], o.tau[i] - o.device[i]);
      EXPECT_EQ(o.biological_power[i], o.biological[i] * o.qd[i]);
    }
    if (k < 2) continue;  // the chain's start: accelerations from rest
    const double qdd[2] = {2 * Motion::c[0], 2 * Motion::c[1]};
    const jkt::TwoLinkClosed cf = jkt::two_link_closed_form(p, q, qd, qdd);
    worst = std::max({worst, std::fabs(o.biological[0] - cf.tau[0]),
                      std::fabs(o.biological[1] - (cf.tau[1] - Motion::device(s)))});
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(jk_estimator_device_stale(est.e), 0);
}

// A state with the device efforts measured with it: exact alignment (the
// same stamp), and a bad device sample rejects the state
TEST(Estimator, StateAndDeviceTogether) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Outputs out;
  const int dof[1] = {1};
  jk_est_config c = device_config(dof, 1, &out);
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  const double q[2] = {0.1, 0.2};
  double tau[2] = {0, 0.75};
  ASSERT_EQ(jk_estimator_push_state_device(est.e, kSec, 0, kSec, q, nullptr, tau), JK_EST_NONE)
      << jk_estimator_message(est.e);
  ASSERT_EQ(out.n, 1);
  EXPECT_EQ(out.last.device[1], 0.75);
  EXPECT_EQ(out.last.biological[1], out.last.tau[1] - 0.75);
  tau[1] = INFINITY;
  EXPECT_EQ(jk_estimator_push_state_device(est.e, kSec, 0, 2 * kSec, q, nullptr, tau), JK_EST_NON_FINITE);
  EXPECT_EQ(out.n, 1);
  EXPECT_EQ(jk_estimator_push_state_device(est.e, 0, 0, 3 * kSec, q, nullptr, tau), JK_EST_NO_CLOCK);
}

// Without a device the three outputs are NULL and pushing one is refused
TEST(Estimator, NoDeviceConfigured) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  Estimator est(m.get(), jk_estimator_defaults());
  ASSERT_NE(est.e, nullptr) << est.err;
  const double q[2] = {0.1, 0.2}, tau[2] = {1, 2};
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, kSec, tau), JK_EST_NO_DEVICE);
  EXPECT_STREQ(jk_estimator_message(est.e), "device efforts: no device_dofs configured");
  ASSERT_EQ(jk_estimator_push_state(est.e, kSec, 0, kSec, q, nullptr), JK_EST_NONE);
  const jk_est_output *o = jk_estimator_output(est.e);
  EXPECT_EQ(o->device, nullptr);
  EXPECT_EQ(o->biological, nullptr);
  EXPECT_EQ(o->biological_power, nullptr);
}

// Each device sample is validated like a wrench's: a stamp of 0, a non-finite
// value (naming the joint), a repeated or earlier stamp
TEST(Estimator, DeviceSamplesAreValidated) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  const int dof[2] = {0, 1};
  Outputs out;
  jk_est_config c = device_config(dof, 2, &out);
  c.device_name = "exo";
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  double tau[2] = {1, 2};
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, 0, tau), JK_EST_ZERO_STAMP);
  EXPECT_EQ(jk_estimator_push_device(est.e, 0, 0, kSec, tau), JK_EST_NO_CLOCK);
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, kSec, nullptr), JK_EST_NO_DEVICE);
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, 2 * kSec, tau), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, 2 * kSec, tau), JK_EST_DUPLICATE_STAMP);
  EXPECT_STREQ(jk_estimator_message(est.e), "device 'exo': stamp 2.000000000 repeats the previous one");
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, kSec, tau), JK_EST_OUT_OF_ORDER);
  tau[1] = NAN;
  EXPECT_EQ(jk_estimator_push_device(est.e, kSec, 0, 3 * kSec, tau), JK_EST_NON_FINITE);
  EXPECT_STREQ(jk_estimator_message(est.e), "device 'exo': effort of 'joint2' is nan");
}

// Stale device efforts follow stale_skip: skip (the default) outputs
// nothing, 0 outputs the state with no device effort (biological = tau);
// with wrench_wait a state waits for the device as for a wrench
TEST(Estimator, StaleDeviceFollowsThePolicy) {
  auto m = jkt::make_two_link(jkt::TwoLink());
  const int dof[1] = {0};
  const double q[2] = {0.1, 0.2}, tau[2] = {4, 0};
  const int64_t ms = kSec / 1000, t = 10 * kSec;
  for (int skip = 0; skip <= 1; skip++) {
    Outputs out;
    jk_est_config c = device_config(dof, 1, &out);
    c.device_max_age = 0.02;
    c.stale_skip = skip;
    Estimator est(m.get(), c);
    ASSERT_NE(est.e, nullptr) << est.err;
    ASSERT_EQ(jk_estimator_push_device(est.e, t, 0, t, tau), JK_EST_NONE);
    ASSERT_EQ(jk_estimator_push_state(est.e, t, 0, t + 20 * ms, q, nullptr), JK_EST_NONE);  // at max_age
    EXPECT_EQ(out.last.device[0], 4.0);
    EXPECT_EQ(jk_estimator_push_state(est.e, t, 0, t + 21 * ms, q, nullptr), JK_EST_STALE_DEVICE);
    EXPECT_EQ(jk_estimator_device_stale(est.e), 1);
    EXPECT_NE(std::strstr(jk_estimator_message(est.e), skip ? "device 'device': no sample within max_age 0.020 s of "
                                                              "stamp 10.021000000: nothing published"
                                                            : "treated as no device effort"),
              nullptr)
        << jk_estimator_message(est.e);
    EXPECT_EQ(out.n, skip ? 1 : 2);
    if (!skip) {
      EXPECT_EQ(out.last.device[0], 0.0);
      EXPECT_EQ(out.last.biological[0], out.last.tau[0]);
    }
  }
  // wrench_wait: held until a device sample at or after its stamp
  Outputs out;
  jk_est_config c = device_config(dof, 1, &out);
  c.wrench_wait = 0.05;
  Estimator est(m.get(), c);
  ASSERT_NE(est.e, nullptr) << est.err;
  ASSERT_EQ(jk_estimator_push_state(est.e, t, 0, t, q, nullptr), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 1);
  const double tau2[2] = {6, 0};
  ASSERT_EQ(jk_estimator_push_device(est.e, t + ms, 0, t - 10 * ms, tau), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 1);  // before the stamp: still waiting
  ASSERT_EQ(jk_estimator_push_device(est.e, t + 2 * ms, 0, t + 10 * ms, tau2), JK_EST_NONE);
  EXPECT_EQ(jk_estimator_held(est.e), 0);
  ASSERT_EQ(out.n, 1);
  EXPECT_NEAR(out.last.device[0], 5.0, 1e-12);  // halfway between 4 and 6
}

}  // namespace
