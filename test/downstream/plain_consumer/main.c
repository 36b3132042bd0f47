/* A C program on the installed C core and estimator: a one-link pendulum
 * built by hand with jk_builder_* (a rod of mass m with its centre of mass at
 * r from a revolute joint about z, gravity (0, -g, 0)), whose static joint
 * torque must be m g r cos(q) to 1e-12 N m at every q tried: from jk_rnea,
 * and from the estimator fed a stream of joint states held at each q (the
 * causal differentiators of a constant are exactly 0); and the assist
 * controller on the estimator's moment (no low-pass, limits out of reach):
 * its command exactly 0.3 x it.
 * Built by test/downstream/run.sh twice: through CMake (CMakeLists.txt,
 * find_package(joint_kinetics)) and through pkg-config jk_estimator
 * jk_assist. */
#include <math.h>
#include <stdio.h>

#include "jk/assist.h"
#include "jk/dynamics.h"
#include "jk/estimator.h"
#include "jk/model.h"

int main(void) {
  const double m = 2.5, r = 0.35, g = 9.81, gravity[3] = {0.0, -9.81, 0.0};
  const double qs[] = {-2.0, -0.6, 0.0, 0.4, 1.3, 3.0};
  jk_builder *b = jk_builder_create();
  jk_link_def base = jk_default_link_def();
  jk_link_def rod = jk_default_link_def();
  jk_model *model;
  jk_data *d;
  jk_estimator *e;
  jk_est_config cfg = jk_estimator_defaults();
  jk_assist *a;
  jk_assist_config acfg = jk_assist_defaults();
  const char *const assisted[] = {"pivot"};
  char err[256];
  double worst = 0.0, worst_est = 0.0, worst_assist = 0.0;
  long outputs;
  size_t i;
  int k;
  if (!b) return 1;
  base.name = "base"; /* the root, welded to the world */
  rod.name = "rod";
  rod.joint_name = "pivot";
  rod.joint_type = JK_JOINT_REVOLUTE; /* about the default axis z */
  rod.mass = m;
  rod.com[0] = r;
  rod.inertia[0] = 1e-4; /* ixx iyy izz (about the com) */
  rod.inertia[1] = rod.inertia[2] = 0.03;
  rod.parent = jk_builder_add_link(b, &base);
  if (rod.parent < 0 || jk_builder_add_link(b, &rod) < 0 || jk_builder_set_gravity(b, gravity) != JK_OK) {
    fprintf(stderr, "pendulum: %s\n", jk_builder_error(b));
    jk_builder_destroy(b);
    return 1;
  }
  model = jk_builder_finish(b);
  if (!model) fprintf(stderr, "pendulum: %s\n", jk_builder_error(b));
  jk_builder_destroy(b);
  if (!model) return 1;
  d = jk_data_create(model);
  if (!d || model->nv != 1) return 1;
  for (i = 0; i < sizeof qs / sizeof qs[0]; i++) {
    double tau, err;
    if (jk_rnea(model, d, &qs[i], NULL, NULL, NULL, &tau) != JK_OK) {
      fprintf(stderr, "pendulum: jk_rnea: %s\n", d->error);
      return 1;
    }
    err = fabs(tau - m * g * r * cos(qs[i]));
    if (err > worst) worst = err;
  }
  /* the estimator: 100 Hz stamps (ns) from 1e9 s, 5 states per angle */
  cfg.gravity[1] = -g;
  cfg.gravity[2] = 0.0;
  e = jk_estimator_create(model, &cfg, err, sizeof err);
  if (!e) {
    fprintf(stderr, "pendulum: jk_estimator_create: %s\n", err);
    return 1;
  }
  acfg.njoint = 1;
  acfg.joints = assisted;
  acfg.gain = 0.3;
  acfg.cutoff_hz = 0.0;
  acfg.max_effort = 1e3;
  acfg.max_rate = 1e9;
  acfg.sample_rate_hz = 100.0;
  acfg.watchdog = 1.0; /* one sample per angle, 50 ms apart */
  a = jk_assist_create(model, &acfg, err, sizeof err);
  if (!a) {
    fprintf(stderr, "pendulum: jk_assist_create: %s\n", err);
    return 1;
  }
  for (i = 0; i < sizeof qs / sizeof qs[0]; i++) {
    for (k = 0; k < 5; k++) {
      const int64_t t = (int64_t)1000000000 * 1000000000 + (int64_t)(5 * i + k) * 10000000;
      const int r_est = jk_estimator_push_state(e, t, t, t, &qs[i], NULL);
      double err_est, command;
      if (r_est != JK_EST_NONE) {
        fprintf(stderr, "pendulum: jk_estimator_push_state: %s\n", jk_estimator_message(e));
        return 1;
      }
      /* the step to this angle leaves the differentiators of q and qd for
       * two samples each: the fifth is at rest */
      if (k < 4) continue;
      err_est = fabs(jk_estimator_output(e)->tau[0] - m * g * r * cos(qs[i]));
      if (err_est > worst_est) worst_est = err_est;
      /* no device: the biological moment is the total */
      if (jk_assist_sample(a, t, jk_estimator_output(e)->tau, &command) != JK_ASSIST_ON) {
        fprintf(stderr, "pendulum: jk_assist_sample: %s\n", jk_assist_message(a));
        return 1;
      }
      if (fabs(command - 0.3 * jk_estimator_output(e)->tau[0]) > worst_assist)
        worst_assist = fabs(command - 0.3 * jk_estimator_output(e)->tau[0]);
    }
  }
  outputs = jk_estimator_outputs(e);
  jk_estimator_destroy(e);
  jk_assist_destroy(a);
  printf("pendulum: m g r cos(q) at %zu angles, largest |error| %.2g N m (jk_rnea), %.2g N m "
         "(estimator, %ld outputs), assist 0.3 x it to %.2g N m\n",
         sizeof qs / sizeof qs[0], worst, worst_est, outputs, worst_assist);
  jk_data_destroy(d);
  jk_model_destroy(model);
  return worst <= 1e-12 && worst_est <= 1e-12 && worst_assist == 0.0 &&
                 outputs == 5 * (long)(sizeof qs / sizeof qs[0])
             ? 0
             : 1;
}
