/* Integration on the configuration space and the RK4 step. */
#include "core.h"
#include "jk/dynamics.h"

/* quaternion product r = a b (x y z w) */
static void quat_mul(double r[4], const double a[4], const double b[4]) {
  double x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  double y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  double z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  double w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
  r[0] = x;
  r[1] = y;
  r[2] = z;
  r[3] = w;
}

void jk_integrate_q(const jk_model *m, const double *q, const double *v, double dt, double *q_out) {
  for (int i = 1; i < m->nbody; i++) {
    int qa = m->body_qadr[i], va = m->body_dofadr[i];
    if (m->body_jnttype[i] != JK_JOINT_FLOATING) {
      for (int k = 0; k < m->body_nv[i]; k++) q_out[qa + k] = q[qa + k] + v[va + k] * dt;
      continue;
    }
    /* position moves with the body-frame linear velocity seen in the parent;
     * orientation by the exponential map of the body-frame angular velocity */
    double R[9], dp[3], dq[4], qn[4];
    const double *w = v + va, *lin = v + va + 3, *qu = q + qa + 3;
    jk_quat_to_rot(R, qu);
    jk3_mul(dp, R, lin);
    double th = sqrt(jk3_dot(w, w)) * dt;
    double s = th > 1e-12 ? sin(th / 2) / (th / dt) : dt / 2;
    dq[0] = w[0] * s;
    dq[1] = w[1] * s;
    dq[2] = w[2] * s;
    dq[3] = cos(th / 2);
    quat_mul(qn, qu, dq);
    double n = sqrt(qn[0] * qn[0] + qn[1] * qn[1] + qn[2] * qn[2] + qn[3] * qn[3]);
    for (int k = 0; k < 3; k++) q_out[qa + k] = q[qa + k] + dp[k] * dt;
    for (int k = 0; k < 4; k++) q_out[qa + 3 + k] = qn[k] / n;
  }
}

int jk_rk4(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *tau,
           const double *fext, double dt, double *q_out, double *qd_out) {
  if (!m || !d) return JK_E_ARG;
  if (((!q || !q_out) && m->nq) || ((!qd || !qd_out) && m->nv))
    return jk_fail(d, JK_E_ARG, "state array is NULL");
  if (!isfinite(dt) || dt <= 0) return jk_fail(d, JK_E_ARG, "time step %g is not positive", dt);
  int nv = m->nv, nq = m->nq;
  size_t mark = jk_stack_mark(d);
  double *k1 = jk_stack_alloc(d, 10 * (size_t)nv + 2 * (size_t)nq), *k2 = k1 + nv, *k3 = k2 + nv,
         *k4 = k3 + nv;
  double *v2 = k4 + nv, *v3 = v2 + nv, *v4 = v3 + nv, *vs = v4 + nv, *v0 = vs + nv;
  double *qs = v0 + nv, *q0 = qs + nq;
  /* copies so that q_out, qd_out may alias q, qd */
  if (nq) memcpy(q0, q, (size_t)nq * sizeof(double)); /* NULL when empty */
  if (nv) memcpy(v0, qd, (size_t)nv * sizeof(double));
  int rc = jk_aba(m, d, q0, v0, tau, fext, k1);
  if (!rc) {
    for (int k = 0; k < nv; k++) v2[k] = v0[k] + 0.5 * dt * k1[k];
    jk_integrate_q(m, q0, v0, 0.5 * dt, qs);
    rc = jk_aba(m, d, qs, v2, tau, fext, k2);
  }
  if (!rc) {
    for (int k = 0; k < nv; k++) v3[k] = v0[k] + 0.5 * dt * k2[k];
    jk_integrate_q(m, q0, v2, 0.5 * dt, qs);
    rc = jk_aba(m, d, qs, v3, tau, fext, k3);
  }
  if (!rc) {
    for (int k = 0; k < nv; k++) v4[k] = v0[k] + dt * k3[k];
    jk_integrate_q(m, q0, v3, dt, qs);
    rc = jk_aba(m, d, qs, v4, tau, fext, k4);
  }
  if (rc) {
    jk_stack_free(d, mark);
    return rc;
  }
  for (int k = 0; k < nv; k++) {
    vs[k] = (v0[k] + 2 * v2[k] + 2 * v3[k] + v4[k]) / 6;
    qd_out[k] = v0[k] + dt * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]) / 6;
  }
  jk_integrate_q(m, q0, vs, dt, q_out);
  jk_stack_free(d, mark);
  return JK_OK;
}
