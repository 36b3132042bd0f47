/* Energy and power. */
#include "core.h"
#include "jk/dynamics.h"

int jk_energy(const jk_model *m, jk_data *d, const double *q, const double *qd, double *kinetic,
              double *potential) {
  if (!m || !d) return JK_E_ARG;
  int rc = jk_kinematics(m, d, q);
  if (!rc && !qd && kinetic) rc = jk_fail(d, JK_E_ARG, "qd is NULL");
  if (!rc && qd) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (rc) return rc;
  double ke = 0, pe = 0;
  memset(d->v, 0, 6 * sizeof(double));
  for (int i = 1; i < m->nbody; i++) {
    double mass = m->body_mass[i], t[3];
    const double *h = m->body_mcom + 3 * i;
    /* potential: -g . (m x_origin + R h) */
    jk3_mul(t, d->xrot + 9 * i, h);
    for (int k = 0; k < 3; k++) pe -= m->gravity[k] * (mass * d->xpos[3 * i + k] + t[k]);
    if (!qd) continue;
    int adr = m->body_dofadr[i];
    double *vi = d->v + 6 * i, Iv[6];
    jkX_motion(vi, d->Xrot + 9 * i, d->Xpos + 3 * i, d->v + 6 * m->body_parent[i]);
    for (int k = 0; k < m->body_nv[i]; k++)
      for (int e = 0; e < 6; e++) vi[e] += d->S[6 * (adr + k) + e] * qd[adr + k];
    jk_inertia_mul(Iv, mass, h, m->body_inertia + 6 * i, vi);
    ke += 0.5 * jk6_dot(vi, Iv);
  }
  if (kinetic) *kinetic = ke;
  if (potential) *potential = pe;
  return JK_OK;
}

void jk_joint_power(const jk_model *m, const double *tau, const double *qd, double *power) {
  for (int k = 0; k < m->nv; k++) power[k] = tau[k] * qd[k];
}

int jk_segment_power(const jk_model *m, const jk_data *d, double *proximal, double *distal) {
  if (!m || !d || !proximal || !distal) return JK_E_ARG;
  proximal[0] = distal[0] = 0;
  for (int i = 1; i < m->nbody; i++) {
    const double *fi = d->f + 6 * i;
    double vp[6];
    jkX_motion(vp, d->Xrot + 9 * i, d->Xpos + 3 * i, d->v + 6 * m->body_parent[i]);
    proximal[i] = jk6_dot(fi, d->v + 6 * i);
    distal[i] = -jk6_dot(fi, vp);
  }
  return JK_OK;
}
