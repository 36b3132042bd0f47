/* A C program on the installed C core alone: a one-link pendulum built by
 * hand with jk_builder_* (a rod of mass m with its centre of mass at r from a
 * revolute joint about z, gravity (0, -g, 0)), whose static joint torque from
 * jk_rnea must be m g r cos(q) to 1e-12 N m at every q tried.
 * Built by test/downstream/run.sh twice: through CMake (CMakeLists.txt,
 * find_package(joint_kinetics)) and through pkg-config jk_core. */
#include <math.h>
#include <stdio.h>

#include "jk/dynamics.h"
#include "jk/model.h"

int main(void) {
  const double m = 2.5, r = 0.35, g = 9.81, gravity[3] = {0.0, -9.81, 0.0};
  const double qs[] = {-2.0, -0.6, 0.0, 0.4, 1.3, 3.0};
  jk_builder *b = jk_builder_create();
  jk_link_def base = jk_default_link_def();
  jk_link_def rod = jk_default_link_def();
  jk_model *model;
  jk_data *d;
  double worst = 0.0;
  size_t i;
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
  printf("pendulum: m g r cos(q) at %zu angles, largest |error| %.2g N m\n", sizeof qs / sizeof qs[0], worst);
  jk_data_destroy(d);
  jk_model_destroy(model);
  return worst <= 1e-12 ? 0 : 1;
}
