/* Recursive Newton-Euler inverse dynamics and the vectors built from it. */
#include "core.h"
#include "jk/dynamics.h"

/* the vector inputs of RNEA-like calls: finite where given */
static int check_inputs(const jk_model *m, jk_data *d, const double *qd, const double *qdd,
                        const double *fext) {
  int rc = JK_OK;
  if (qd) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (!rc && qdd) rc = jk_check_finite(d, "qdd", qdd, m->nv);
  if (!rc && fext) rc = jk_check_fext(m, d, fext);
  return rc;
}

/* RBDA Table 5.1; gravity enters as the base acceleration -g when use_gravity */
void jk_rnea_pass(const jk_model *m, const jk_data *d, const double *qd, const double *qdd,
                  const double *fext, int use_gravity, double *tau, double *v, double *a,
                  double *f) {
  memset(v, 0, 6 * sizeof(double));
  memset(a, 0, 6 * sizeof(double));
  if (use_gravity) {
    a[3] = -m->gravity[0];
    a[4] = -m->gravity[1];
    a[5] = -m->gravity[2];
  }
  /* forward: velocities, accelerations and the net force of each body,
   * computed in locals (no aliasing with the arrays) and stored once */
  for (int i = 1; i < m->nbody; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *E = d->Xrot + 9 * i, *r = d->Xpos + 3 * i, *S = d->S + 6 * adr;
    double vi[6], ai[6], fi[6], Iv[6], c[6];
    jkX_motion(vi, E, r, v + 6 * p);
    jkX_motion(ai, E, r, a + 6 * p);
    if (m->body_jnttype[i] == JK_JOINT_REVOLUTE) {
      /* S = [axis; 0]: v += S qd, a += S qdd + v x (S qd) */
      double qdk = qd ? qd[adr] : 0, qddk = qdd ? qdd[adr] : 0, t[3];
      for (int e = 0; e < 3; e++) {
        vi[e] += S[e] * qdk;
        ai[e] += S[e] * qddk;
      }
      jk3_cross(t, vi, S);
      jk3_cross(c, vi + 3, S);
      for (int e = 0; e < 3; e++) {
        ai[e] += t[e] * qdk;
        ai[3 + e] += c[e] * qdk;
      }
    } else if (m->body_jnttype[i] == JK_JOINT_PRISMATIC) {
      /* S = [0; axis] */
      double qdk = qd ? qd[adr] : 0, qddk = qdd ? qdd[adr] : 0, t[3];
      for (int e = 0; e < 3; e++) {
        vi[3 + e] += S[3 + e] * qdk;
        ai[3 + e] += S[3 + e] * qddk;
      }
      jk3_cross(t, vi, S + 3);
      for (int e = 0; e < 3; e++) ai[3 + e] += t[e] * qdk;
    } else {
      double vJ[6] = {0};
      for (int k = 0; k < nd; k++) {
        double qdk = qd ? qd[adr + k] : 0, qddk = qdd ? qdd[adr + k] : 0;
        for (int e = 0; e < 6; e++) {
          vJ[e] += S[6 * k + e] * qdk;
          ai[e] += S[6 * k + e] * qddk;
        }
      }
      for (int e = 0; e < 6; e++) vi[e] += vJ[e];
      double cJ[6];
      jk_joint_cJ(m, d, i, qd ? qd + adr : NULL, cJ);
      jk_cross_motion(c, vi, vJ);
      for (int e = 0; e < 6; e++) ai[e] += c[e] + cJ[e];
    }
    double mass = m->body_mass[i];
    const double *h = m->body_mcom + 3 * i, *I = m->body_inertia + 6 * i;
    jk_inertia_mul(fi, mass, h, I, ai);
    if (qd) {
      jk_inertia_mul(Iv, mass, h, I, vi);
      jk_cross_force(c, vi, Iv);
      for (int e = 0; e < 6; e++) fi[e] += c[e];
    }
    if (fext)
      for (int e = 0; e < 6; e++) fi[e] -= fext[6 * i + e];
    memcpy(v + 6 * i, vi, sizeof vi);
    memcpy(a + 6 * i, ai, sizeof ai);
    memcpy(f + 6 * i, fi, sizeof fi);
  }
  /* backward: efforts, and each body's force passed on to its parent */
  memset(f, 0, 6 * sizeof(double));
  for (int i = m->nbody - 1; i > 0; i--) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *fi = f + 6 * i, *S = d->S + 6 * adr;
    for (int k = 0; k < nd; k++) tau[adr + k] = jk6_dot(S + 6 * k, fi);
    if (p > 0) {
      double fp[6];
      jkXT_force(fp, d->Xrot + 9 * i, d->Xpos + 3 * i, fi);
      for (int e = 0; e < 6; e++) f[6 * p + e] += fp[e];
    }
  }
}

static int rnea_checked(const jk_model *m, jk_data *d, const double *q, const double *qd,
                        const double *qdd, const double *fext, int use_gravity, double *tau) {
  if (!m || !d) return JK_E_ARG;
  if (!tau && m->nv) return jk_fail(d, JK_E_ARG, "output array is NULL");
  int rc = jk_joint_kinematics(m, d, q);
  if (!rc) rc = check_inputs(m, d, qd, qdd, fext);
  if (rc) return rc;
  jk_rnea_pass(m, d, qd, qdd, fext, use_gravity, tau, d->v, d->a, d->f);
  return JK_OK;
}

void jk_rnea_temp(const jk_model *m, jk_data *d, const double *qd, const double *qdd,
                  const double *fext, int use_gravity, double *tau) {
  size_t mark = jk_stack_mark(d), nb6 = 6 * (size_t)m->nbody;
  double *v = jk_stack_alloc(d, nb6), *a = jk_stack_alloc(d, nb6), *f = jk_stack_alloc(d, nb6);
  jk_rnea_pass(m, d, qd, qdd, fext, use_gravity, tau, v, a, f);
  jk_stack_free(d, mark);
}

int jk_rnea(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *qdd,
            const double *fext, double *tau) {
  return rnea_checked(m, d, q, qd, qdd, fext, 1, tau);
}

int jk_gravity(const jk_model *m, jk_data *d, const double *q, double *g) {
  return rnea_checked(m, d, q, NULL, NULL, NULL, 1, g);
}

int jk_coriolis(const jk_model *m, jk_data *d, const double *q, const double *qd, double *c) {
  if (m && d && !qd && m->nv) return jk_fail(d, JK_E_ARG, "qd is NULL");
  return rnea_checked(m, d, q, qd, NULL, NULL, 0, c);
}

int jk_effort_split(const jk_model *m, jk_data *d, const double *q, const double *qd,
                    const double *qdd, const double *fext, double *tau, double *inertial,
                    double *velocity, double *gravity, double *external) {
  if (!m || !d) return JK_E_ARG;
  if (!tau && m->nv) return jk_fail(d, JK_E_ARG, "tau is NULL");
  int rc = jk_joint_kinematics(m, d, q);
  if (!rc) rc = check_inputs(m, d, qd, qdd, fext);
  if (rc) return rc;
  /* one kinematics pass; RNEA is linear in qdd, gravity and fext and its
   * velocity terms depend on qd alone, so each part is an RNEA with only its
   * input (the inertial one is M(q) qdd without forming M) */
  if (inertial) jk_rnea_temp(m, d, NULL, qdd, NULL, 0, inertial);
  if (velocity) jk_rnea_temp(m, d, qd, NULL, NULL, 0, velocity);
  if (gravity) jk_rnea_temp(m, d, NULL, NULL, NULL, 1, gravity);
  if (external) jk_rnea_temp(m, d, NULL, NULL, fext, 0, external);
  jk_rnea_pass(m, d, qd, qdd, fext, 1, tau, d->v, d->a, d->f);
  return JK_OK;
}
