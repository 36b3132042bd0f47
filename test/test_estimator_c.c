/* The estimator from plain C (compiled as C11, linked with jk_estimator and
 * jk_core only: no ROS, no C++), on a two-link planar arm built with
 * jk_builder, against an independent reference: the textbook closed-form
 * dynamics of the two-link arm (e.g. Spong, Hutchinson & Vidyasagar, Robot
 * Modeling and Control, 7.4.1) along a quadratic trajectory, whose exact
 * velocities and accelerations the causal differentiator reproduces from
 * the third sample on. Two wrench inputs: a constant force at the tip given
 * in the world (a frame pose supplied by the caller, as tf would), and one
 * given in the forearm's link frame, pushed half a step off the states'
 * stamps (interpolated). A device at the elbow, its effort linear in time
 * and pushed half a step off the states too: biological = the closed form
 * minus the device. Stamps start at 4e9 s (> 2^31 s). Then the reason codes
 * of bad input. Exits non-zero on the first failed check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jk/estimator.h"

static int failures = 0;

#define CHECK(cond, ...)                              \
  do {                                                \
    if (!(cond)) {                                    \
      fprintf(stderr, "%s:%d: ", __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                   \
      fputc('\n', stderr);                            \
      failures++;                                     \
    }                                                 \
  } while (0)

/* the arm: joints about z, gravity along -y, links along their x axes */
static const double L1 = 0.4, LC1 = 0.2, M1 = 2.0, I1 = 0.03; /* m, m, kg, kg m^2 about the com */
static const double L2 = 0.3, LC2 = 0.15, M2 = 1.5, I2 = 0.012;
static const double G = 9.81;
static const double FTIP[2] = {4.0, -2.5};  /* N, world, at the forearm's tip (input 0) */
static const double FLINK[2] = {-1.0, 3.0}; /* N, forearm coordinates, at its tip (input 1) */
/* q(t) = A + B t + C t^2 (t s after the first stamp) */
static const double A[2] = {0.3, -0.5}, B[2] = {0.8, 1.1}, C[2] = {-0.6, 0.9};

/* a link moved by a revolute joint about z at x = x0 of its parent, its
 * centre of mass at xc along its x axis */
static int add_arm_link(jk_builder *b, const char *name, int parent, const char *joint, double x0,
                        double mass, double xc, double inertia) {
  jk_link_def d = jk_default_link_def();
  d.name = name;
  d.parent = parent;
  d.joint_name = joint;
  d.joint_type = JK_JOINT_REVOLUTE;
  d.joint_pos[0] = x0;
  d.mass = mass;
  d.com[0] = xc;
  d.inertia[0] = d.inertia[1] = d.inertia[2] = inertia;
  return jk_builder_add_link(b, &d);
}

static jk_model *two_link(void) {
  jk_builder *b = jk_builder_create();
  const double g[3] = {0, -G, 0};
  jk_builder_set_gravity(b, g);
  jk_link_def d = jk_default_link_def();
  d.name = "base";
  d.parent = -1;
  d.joint_type = JK_JOINT_FIXED;
  const int base = jk_builder_add_link(b, &d);
  const int upper = add_arm_link(b, "upper", base, "shoulder", 0.0, M1, LC1, I1);
  add_arm_link(b, "fore", upper, "elbow", L1, M2, LC2, I2);
  jk_model *m = jk_builder_finish(b);
  if (!m) fprintf(stderr, "builder: %s\n", jk_builder_error(b));
  jk_builder_destroy(b);
  return m;
}

/* the closed form: tau = M(q) qdd + C(q, qd) + G(q) - J(q)^T F, F the tip
 * forces in the world */
static void reference(const double q[2], const double qd[2], const double qdd[2], const double F[2],
                      double tau[2]) {
  const double c2 = cos(q[1]), s2 = sin(q[1]);
  const double m11 = I1 + I2 + M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2 * L1 * LC2 * c2);
  const double m12 = I2 + M2 * (LC2 * LC2 + L1 * LC2 * c2), m22 = I2 + M2 * LC2 * LC2;
  const double h = M2 * L1 * LC2 * s2;
  const double g1 = (M1 * LC1 + M2 * L1) * G * cos(q[0]) + M2 * LC2 * G * cos(q[0] + q[1]);
  const double g2 = M2 * LC2 * G * cos(q[0] + q[1]);
  const double s1 = sin(q[0]), c1 = cos(q[0]), s12 = sin(q[0] + q[1]), c12 = cos(q[0] + q[1]);
  /* tip Jacobian (world x, y rows) */
  const double j11 = -L1 * s1 - L2 * s12, j12 = -L2 * s12, j21 = L1 * c1 + L2 * c12, j22 = L2 * c12;
  tau[0] = m11 * qdd[0] + m12 * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + g1 -
           (j11 * F[0] + j21 * F[1]);
  tau[1] = m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + g2 - (j12 * F[0] + j22 * F[1]);
}

/* the elbow actuator's effort (N m), linear in t (s): interpolation is exact */
static double device_at(double t) { return 0.4 - 1.5 * t; }

typedef struct {
  int n;         /* outputs seen */
  double err;    /* largest |tau - reference| from the fifth output on, N m */
  double split;  /* largest |tau - (inertial + velocity + gravity + external)| */
  double power;  /* largest |power - tau qd| */
  double bio;    /* largest |biological - (reference - device)| from the fifth output on */
  int nonfinite; /* outputs with a non-finite value */
  int64_t t0;    /* ns, the first stamp */
} tally;

static void on_output(void *user, const jk_est_output *o) {
  tally *s = user;
  const double t = 1e-9 * (double)(o->input_stamp - s->t0);
  double q[2], qd[2], qdd[2], F[2], tau[2];
  for (int i = 0; i < 2; i++) {
    q[i] = A[i] + B[i] * t + C[i] * t * t;
    qd[i] = B[i] + 2 * C[i] * t;
    qdd[i] = 2 * C[i];
  }
  /* both inputs' forces in the world: input 1's rotated by q1 + q2 */
  const double c12 = cos(q[0] + q[1]), s12 = sin(q[0] + q[1]);
  F[0] = FTIP[0] + c12 * FLINK[0] - s12 * FLINK[1];
  F[1] = FTIP[1] + s12 * FLINK[0] + c12 * FLINK[1];
  reference(q, qd, qdd, F, tau);
  const double dev[2] = {0.0, device_at(t)}; /* the device drives the elbow only */
  for (int i = 0; i < 2; i++) {
    const double want = tau[i] - dev[i];
    if (s->n >= 4 && fabs(o->biological[i] - want) > s->bio) s->bio = fabs(o->biological[i] - want);
    if (fabs(o->biological_power[i] - o->biological[i] * o->qd[i]) > s->power)
      s->power = fabs(o->biological_power[i] - o->biological[i] * o->qd[i]);
    s->nonfinite += !isfinite(o->biological[i]) + !isfinite(o->biological_power[i]);
    const double vals[] = {o->q[i], o->qd[i], o->qdd[i], o->tau[i], o->power[i]};
    for (int k = 0; k < 5; k++) s->nonfinite += !isfinite(vals[k]);
    if (s->n >= 4 && fabs(o->tau[i] - tau[i]) > s->err) s->err = fabs(o->tau[i] - tau[i]);
    const double sum = o->inertial[i] + o->velocity[i] + o->gravity[i] + o->external[i];
    if (fabs(o->tau[i] - sum) > s->split) s->split = fabs(o->tau[i] - sum);
    if (fabs(o->power[i] - o->tau[i] * o->qd[i]) > s->power)
      s->power = fabs(o->power[i] - o->tau[i] * o->qd[i]);
  }
  s->n++;
}

int main(void) {
  jk_model *m = two_link();
  if (!m) return 1;
  CHECK(m->nq == 2 && m->nv == 2, "model: nq %d nv %d", m->nq, m->nv);
  tally s = {0, 0, 0, 0, 0, 0, 4000000000LL * 1000000000LL};
  jk_est_wrench_input in[2] = {{"tip_world", jk_model_link(m, "fore"), 0.0},
                               {"tip_link", jk_model_link(m, "fore"), 0.0}};
  jk_est_config c = jk_estimator_defaults();
  c.gravity[1] = -G;
  c.gravity[2] = 0.0;
  c.nwrench = 2;
  c.external_wrenches = in;
  c.on_output = on_output;
  c.on_output_user = &s;
  const int elbow = 1;
  c.ndevice = 1;
  c.device_dofs = &elbow;
  char err[256];
  jk_estimator *e = jk_estimator_create(m, &c, err, sizeof err);
  CHECK(e != NULL, "create: %s", err);
  if (!e) return 1;

  /* 100 Hz, estimated rate: no low-pass, so every sample is output */
  const int64_t h = 10000000; /* ns */
  const int n = 200;
  for (int k = 0; k < n; k++) {
    const int64_t t = s.t0 + k * h;
    const double ts = 1e-9 * (double)(k * h);
    double q[2];
    for (int i = 0; i < 2; i++) q[i] = A[i] + B[i] * ts + C[i] * ts * ts;
    /* input 0: a frame at the tip with world axes (R = I), pose at t */
    const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double p[3] = {L1 * cos(q[0]) + L2 * cos(q[0] + q[1]),
                         L1 * sin(q[0]) + L2 * sin(q[0] + q[1]), 0};
    /* the device half a step off the states, one sample ahead: interpolated */
    for (int64_t td = k == 0 ? t - h / 2 : t + h / 2; td <= t + h / 2; td += h) {
      const double tau_dev[2] = {0.0, device_at(1e-9 * (double)(td - s.t0))};
      const int r0 = jk_estimator_push_device(e, t, 0, td, tau_dev);
      CHECK(r0 == JK_EST_NONE, "device at %d: %s", k, jk_estimator_message(e));
    }
    const double w0[6] = {0, 0, 0, FTIP[0], FTIP[1], 0};
    int r = jk_estimator_push_wrench(e, t, 0, 0, t, w0, -1, R, p);
    CHECK(r == JK_EST_NONE, "wrench 0 at %d: %s", k, jk_estimator_message(e));
    /* input 1: forearm coordinates about its origin, the force at (L2, 0, 0);
     * like the device, half a step off the states (a state before an
     * input's first sample would be stale) */
    const double w1[6] = {0, 0, L2 * FLINK[1], FLINK[0], FLINK[1], 0};
    for (int64_t tw = k == 0 ? t - h / 2 : t + h / 2; tw <= t + h / 2; tw += h) {
      r = jk_estimator_push_wrench(e, t, 0, 1, tw, w1, jk_model_link(m, "fore"), NULL, NULL);
      CHECK(r == JK_EST_NONE, "wrench 1 at %d: %s", k, jk_estimator_message(e));
    }
    r = jk_estimator_push_state(e, t, 0, t, q, NULL);
    CHECK(r == JK_EST_NONE, "state %d: %s (%s)", k, jk_est_reason_name(r), jk_estimator_message(e));
  }
  /* rounding only: the differentiator is exact for quadratics; its
   * cancellation costs ~eps |q| / h^2 = 2e-12 rad/s^2 at 100 Hz, times
   * M ~ 0.5 kg m^2, far below 1e-8 N m */
  CHECK(s.n == n, "%d outputs of %d states", s.n, n);
  CHECK(s.err < 1e-8, "effort off the closed form by %g N m", s.err);
  CHECK(s.bio < 1e-8, "biological effort off the closed form minus the device by %g N m", s.bio);
  CHECK(s.split < 1e-12, "split does not sum to tau: %g", s.split);
  CHECK(s.power < 1e-12, "power is not tau qd: %g", s.power);
  CHECK(s.nonfinite == 0, "%d non-finite outputs", s.nonfinite);
  CHECK(fabs(jk_estimator_interval(e) - 0.01) < 1e-15, "interval %.17g, not 0.01 s",
        jk_estimator_interval(e));
  printf("closed form: %d outputs, largest effort error %.3g N m, biological %.3g N m\n", s.n,
         s.err, s.bio);

  /* bad input: each rejected with its reason and a message naming it */
  const int64_t t = s.t0 + n * h;
  const double bad_q[2] = {0.1, NAN}, ok_q[2] = {0.1, 0.2};
  int r = jk_estimator_push_state(e, t, 0, t, bad_q, NULL);
  CHECK(r == JK_EST_NON_FINITE && strstr(jk_estimator_message(e), "'elbow'"), "NaN: %d %s", r,
        jk_estimator_message(e));
  r = jk_estimator_push_state(e, t, 0, t - 5 * h, ok_q, NULL);
  CHECK(r == JK_EST_OUT_OF_ORDER, "earlier stamp: %d %s", r, jk_estimator_message(e));
  r = jk_estimator_push_state(e, t, 0, 0, ok_q, NULL);
  CHECK(r == JK_EST_ZERO_STAMP, "zero stamp: %d %s", r, jk_estimator_message(e));
  r = jk_estimator_push_state(e, 0, 0, t, ok_q, NULL);
  CHECK(r == JK_EST_NO_CLOCK, "no clock: %d %s", r, jk_estimator_message(e));
  const double w_nan[6] = {0, 0, 0, NAN, 0, 0};
  r = jk_estimator_push_wrench(e, t, 0, 1, t, w_nan, jk_model_link(m, "fore"), NULL, NULL);
  CHECK(r == JK_EST_NON_FINITE && strstr(jk_estimator_message(e), "'tip_link'"), "NaN wrench: %s",
        jk_estimator_message(e));
  const double w_ok[6] = {0, 0, 0, 1, 0, 0};
  r = jk_estimator_push_wrench(e, t, 0, 0, t, w_ok, -1, NULL, NULL);
  CHECK(r == JK_EST_UNKNOWN_FRAME, "no frame: %d %s", r, jk_estimator_message(e));
  /* 80 ms on (8 intervals: no timing break): both inputs and the device are
   * stale (max_age 0.05 s), policy skip; the device, checked last, is the
   * reason returned */
  r = jk_estimator_push_state(e, t + 8 * h, 0, t + 8 * h, ok_q, NULL);
  CHECK(r == JK_EST_STALE_DEVICE && jk_estimator_stale(e, 0) == 1 &&
            jk_estimator_count(e, JK_EST_STALE_WRENCH) == 2 && jk_estimator_device_stale(e) == 1,
        "stale: %d %s", r, jk_estimator_message(e));
  CHECK(s.n == n, "a rejected state was output");
  /* the clock going back restarts everything and says so */
  r = jk_estimator_push_state(e, t, 0, t + 101 * h, ok_q, NULL);
  CHECK(r == JK_EST_CLOCK_JUMP && jk_estimator_count(e, JK_EST_CLOCK_JUMP) == 1, "jump: %d %s", r,
        jk_estimator_message(e));

  /* configuration errors name the field */
  c.cutoff_hz = -1;
  CHECK(!jk_estimator_create(m, &c, err, sizeof err) && strstr(err, "cutoff_hz"), "cutoff: %s",
        err);
  c.cutoff_hz = 0;
  in[1].max_age = -1;
  CHECK(!jk_estimator_create(m, &c, err, sizeof err) && strstr(err, "external_wrenches[1]"),
        "max_age: %s", err);

  jk_estimator_destroy(e);
  jk_model_destroy(m);
  if (failures) fprintf(stderr, "%d checks failed\n", failures);
  return failures ? 1 : 0;
}
