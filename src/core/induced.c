/* Induced accelerations: qdd split into the parts caused by each effort,
 * gravity, velocity terms and each external wrench (the primer's
 * qdd = M^-1 tau - M^-1 C - M^-1 G). */
#include "core.h"
#include "jk/dynamics.h"

int jk_induced(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *tau,
               int nw, const int *w_body, const double *w_f, double *out) {
  if (!m || !d) return JK_E_ARG;
  if ((!out || !tau || !qd) && m->nv)
    return jk_fail(d, JK_E_ARG, "qd, tau and out must not be NULL");
  if (nw < 0 || (nw > 0 && (!w_body || !w_f)))
    return jk_fail(d, JK_E_ARG, "%d wrenches but no wrench arrays", nw);
  int nv = m->nv;
  int rc = jk_check_finite(d, "tau", tau, nv);
  if (!rc) rc = jk_check_finite(d, "wrench", w_f, 6 * nw);
  for (int w = 0; w < nw && !rc; w++)
    if (w_body[w] < 1 || w_body[w] >= m->nbody)
      rc = jk_fail(d, JK_E_ARG, "wrench %d acts on body %d, not a moving body (1..%d)", w,
                   w_body[w], m->nbody - 1);
  if (rc) return rc;

  /* one kinematics pass for G, C and M at this q */
  if ((rc = jk_joint_kinematics(m, d, q)) || (rc = jk_check_finite(d, "qd", qd, nv))) return rc;
  size_t mark = jk_stack_mark(d);
  double *g = jk_stack_alloc(d, (size_t)nv), *c = jk_stack_alloc(d, (size_t)nv);
  jk_rnea_temp(m, d, NULL, NULL, NULL, 1, g);
  jk_rnea_temp(m, d, qd, NULL, NULL, 0, c);
  jk_crba_pass(m, d);
  if ((rc = jk_factor(m, d))) {
    jk_stack_free(d, mark);
    return rc;
  }

  /* effort columns: M^-1 e_j tau_j */
  for (int j = 0; j < nv; j++) {
    double *col = out + (size_t)j * (size_t)nv;
    memset(col, 0, (size_t)nv * sizeof(double));
    col[j] = tau[j];
    jk_solve(m, d, col);
  }
  double *cg = out + (size_t)nv * (size_t)nv, *cc = cg + nv;
  for (int k = 0; k < nv; k++) {
    cg[k] = -g[k];
    cc[k] = -c[k];
  }
  jk_solve(m, d, cg);
  jk_solve(m, d, cc);

  /* wrench columns: M^-1 J^T f, J^T f by carrying f towards the root
   * (d->S, Xrot, Xpos are still those of q) */
  for (int w = 0; w < nw; w++) {
    double *col = cc + (size_t)(w + 1) * (size_t)nv, f[6], ft[6];
    memset(col, 0, (size_t)nv * sizeof(double));
    memcpy(f, w_f + 6 * w, sizeof f);
    for (int i = w_body[w]; i > 0; i = m->body_parent[i]) {
      int adr = m->body_dofadr[i];
      for (int k = 0; k < m->body_nv[i]; k++) col[adr + k] = jk6_dot(d->S + 6 * (adr + k), f);
      jkXT_force(ft, d->Xrot + 9 * i, d->Xpos + 3 * i, f);
      memcpy(f, ft, sizeof f);
    }
    jk_solve(m, d, col);
  }
  jk_stack_free(d, mark);
  return JK_OK;
}
