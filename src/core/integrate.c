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

/* out = qu exp(w dt), the body-frame rotation w dt applied on the right, normalised */
static void quat_step(double out[4], const double qu[4], const double w[3], double dt) {
  double dq[4], qn[4];
  double th = sqrt(jk3_dot(w, w)) * dt;
  double s = th > 1e-12 ? sin(th / 2) / (th / dt) : dt / 2;
  dq[0] = w[0] * s;
  dq[1] = w[1] * s;
  dq[2] = w[2] * s;
  dq[3] = cos(th / 2);
  quat_mul(qn, qu, dq);
  double n = sqrt(qn[0] * qn[0] + qn[1] * qn[1] + qn[2] * qn[2] + qn[3] * qn[3]);
  for (int k = 0; k < 4; k++) out[k] = qn[k] / n;
}

/* q_out = q0 moved by t K: q0 + t K, but for a floating joint the
 * orientation by exp(t w) and the position by t p', where p' is K's linear
 * part turned by q0's rotation (body_linear: jk_integrate_q's body-frame
 * velocity) or that part as it is (jk_rk4's slopes, already in the parent's
 * axes) */
static void move_q(const jk_model *m, const double *q0, const double *K, double t, int body_linear,
                   double *q_out) {
  for (int i = 1; i < m->nbody; i++) {
    int qa = m->body_qadr[i], va = m->body_dofadr[i];
    if (m->body_jnttype[i] != JK_JOINT_FLOATING) {
      for (int k = 0; k < m->body_nv[i]; k++) q_out[qa + k] = q0[qa + k] + K[va + k] * t;
      continue;
    }
    double R[9], turned[3], qn[4];
    const double *qu = q0 + qa + 3, *dp = K + va + 3;
    if (body_linear) {
      jk_quat_to_rot(R, qu);
      jk3_mul(turned, R, dp);
      dp = turned;
    }
    quat_step(qn, qu, K + va, t);
    for (int k = 0; k < 3; k++) q_out[qa + k] = q0[qa + k] + dp[k] * t;
    memcpy(q_out + qa + 3, qn, sizeof qn);
  }
}

void jk_integrate_q(const jk_model *m, const double *q, const double *v, double dt, double *q_out) {
  move_q(m, q, v, dt, 1, q_out);
}

/* The slope of the configuration at a stage (q, v) of jk_rk4, in v's
 * coordinates: v itself, but for a floating joint [w'; p'] with p' = R v_lin
 * in the parent's axes and w' = dexp^-1 of the body angular velocity at the
 * stage's rotation vector u (R = R_0 exp(u), u in K_u; RKMK, Munthe-Kaas
 * 1998: w' = w + u x w / 2 + u x (u x w) / 12, the terms that fourth order
 * needs). */
static void rk4_slope(const jk_model *m, const double *q, const double *v, const double *K_prev,
                      double t, double *K) {
  if (m->nv) memcpy(K, v, (size_t)m->nv * sizeof(double));
  for (int i = 1; i < m->nbody; i++) {
    if (m->body_jnttype[i] != JK_JOINT_FLOATING) continue;
    int va = m->body_dofadr[i];
    const double *w = v + va;
    double R[9], u[3] = {0, 0, 0}, uw[3], uuw[3];
    jk_quat_to_rot(R, q + m->body_qadr[i] + 3);
    jk3_mul(K + va + 3, R, v + va + 3);
    if (K_prev)
      for (int k = 0; k < 3; k++) u[k] = t * K_prev[va + k]; /* the stage's u */
    jk3_cross(uw, u, w);
    jk3_cross(uuw, u, uw);
    for (int k = 0; k < 3; k++) K[va + k] = w[k] + 0.5 * uw[k] + uuw[k] / 12;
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
  /* accelerations k, velocities v and configuration slopes K of the four
   * stages (rk4_slope), K's weighted mean Ks, the stage configuration qs */
  double *k1 = jk_stack_alloc(d, 13 * (size_t)nv + 2 * (size_t)nq), *k2 = k1 + nv, *k3 = k2 + nv,
         *k4 = k3 + nv;
  double *v0 = k4 + nv, *v2 = v0 + nv, *v3 = v2 + nv, *v4 = v3 + nv;
  double *K1 = v4 + nv, *K2 = K1 + nv, *K3 = K2 + nv, *K4 = K3 + nv, *Ks = K4 + nv;
  double *qs = Ks + nv, *q0 = qs + nq;
  /* copies so that q_out, qd_out may alias q, qd */
  if (nq) memcpy(q0, q, (size_t)nq * sizeof(double)); /* NULL when empty */
  if (nv) memcpy(v0, qd, (size_t)nv * sizeof(double));
  int rc = jk_aba(m, d, q0, v0, tau, fext, k1);
  if (!rc) {
    rk4_slope(m, q0, v0, NULL, 0, K1);
    for (int k = 0; k < nv; k++) v2[k] = v0[k] + 0.5 * dt * k1[k];
    move_q(m, q0, K1, 0.5 * dt, 0, qs);
    rk4_slope(m, qs, v2, K1, 0.5 * dt, K2);
    rc = jk_aba(m, d, qs, v2, tau, fext, k2);
  }
  if (!rc) {
    for (int k = 0; k < nv; k++) v3[k] = v0[k] + 0.5 * dt * k2[k];
    move_q(m, q0, K2, 0.5 * dt, 0, qs);
    rk4_slope(m, qs, v3, K2, 0.5 * dt, K3);
    rc = jk_aba(m, d, qs, v3, tau, fext, k3);
  }
  if (!rc) {
    for (int k = 0; k < nv; k++) v4[k] = v0[k] + dt * k3[k];
    move_q(m, q0, K3, dt, 0, qs);
    rk4_slope(m, qs, v4, K3, dt, K4);
    rc = jk_aba(m, d, qs, v4, tau, fext, k4);
  }
  if (rc) {
    jk_stack_free(d, mark);
    return rc;
  }
  for (int k = 0; k < nv; k++) {
    Ks[k] = (K1[k] + 2 * K2[k] + 2 * K3[k] + K4[k]) / 6;
    qd_out[k] = v0[k] + dt * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]) / 6;
  }
  move_q(m, q0, Ks, dt, 0, q_out);
  jk_stack_free(d, mark);
  return JK_OK;
}
