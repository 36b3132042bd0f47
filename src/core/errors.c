/* Error codes, messages and the input checks at the core's entry points. */
#include <stdio.h>

#include "core.h"

const char *jk_strerror(int code) {
  switch (code) {
    case JK_OK: return "ok";
    case JK_E_ARG: return "invalid argument";
    case JK_E_SIZE: return "wrong size";
    case JK_E_NONFINITE: return "non-finite number";
    case JK_E_MASS: return "negative mass";
    case JK_E_INERTIA: return "inertia not positive semi-definite";
    case JK_E_TRIANGLE: return "inertia breaks the triangle inequality";
    case JK_E_TOPOLOGY: return "bad tree topology";
    case JK_E_AXIS: return "bad joint axis";
    case JK_E_ROTATION: return "rotation not orthonormal";
    case JK_E_SINGULAR: return "mass matrix not positive definite";
    case JK_E_NOMEM: return "out of memory";
    case JK_E_NAME: return "bad name";
    case JK_E_JOINT: return "unsupported joint type";
    default: return "unknown error";
  }
}

int jk_fail(jk_data *d, int code, const char *fmt, ...) {
  if (d) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->error, sizeof d->error, fmt, ap);
    va_end(ap);
  }
  return code;
}

int jk_check_finite(jk_data *d, const char *what, const double *x, int n) {
  if (jk_vec_finite(x, n)) return JK_OK;
  for (int i = 0; i < n; i++)
    if (!isfinite(x[i]))
      return jk_fail(d, JK_E_NONFINITE, "%s[%d] is not finite (%g)", what, i, x[i]);
  return JK_OK;
}

int jk_check_fext(const jk_model *m, jk_data *d, const double *fext) {
  if (jk_vec_finite(fext + 6, 6 * (m->nbody - 1))) return JK_OK;
  for (int i = 1; i < m->nbody; i++)
    if (!jk_vec_finite(fext + 6 * i, 6))
      return jk_fail(d, JK_E_NONFINITE, "fext of body %d (joint '%s') is not finite", i,
                     m->body_jntname[i]);
  return JK_OK;
}

int jk_check_q(const jk_model *m, jk_data *d, const double *q) {
  if (!q && m->nq) return jk_fail(d, JK_E_ARG, "q is NULL");
  int rc = jk_check_finite(d, "q", q, m->nq);
  if (rc) return rc;
  for (int i = 1; i < m->nbody; i++)
    if (m->body_jnttype[i] == JK_JOINT_FLOATING) {
      const double *qu = q + m->body_qadr[i] + 3;
      double n = qu[0] * qu[0] + qu[1] * qu[1] + qu[2] * qu[2] + qu[3] * qu[3];
      if (!(fabs(n - 1) < 1e-6))
        return jk_fail(d, JK_E_ARG, "joint '%s': quaternion q[%d..%d] has norm %g, not 1",
                       m->body_jntname[i], m->body_qadr[i] + 3, m->body_qadr[i] + 6, sqrt(n));
    }
  return JK_OK;
}
