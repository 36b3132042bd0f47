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

/* a revolute joint about s e_k (s = +-1): v += S qd and a += S qdd + v x (S qd)
 * with S = [s e_k; 0], sqd = s qd, sqdd = s qdd; w x e_k has only the
 * components i1 = w[i2] and i2 = -w[i1]. Constant indices once inlined, so
 * that the vectors stay in registers */
static inline void axis_terms(double v[6], double a[6], int k, int i1, int i2, double sqd,
                              double sqdd) {
  v[k] += sqd;
  a[k] += sqdd;
  a[i1] += v[i2] * sqd;
  a[i2] -= v[i1] * sqd;
  a[3 + i1] += v[3 + i2] * sqd;
  a[3 + i2] -= v[3 + i1] * sqd;
}

/* one body of the forward pass: its velocity, acceleration and net force
 * from its parent's vp, ap (has_v: qd given, else v = 0 throughout); vp, ap
 * are then overwritten with the body's own, for its successor */
static JK_INLINE void forward_body(const jk_model *m, const jk_data *d, int i, const double *qd,
                                   const double *qdd, const double *fext, int has_v, double vp[6],
                                   double ap[6], double vo[6], double ao[6], double fo[6]) {
  int nd = m->body_nv[i], adr = m->body_dofadr[i], code = m->body_axis_code[i];
  const double *S = d->S + 6 * adr;
  double vi[6] = {0}, ai[6], fi[6];
  if (has_v) jk_body_motion(m, d, i, vi, vp);
  jk_body_motion(m, d, i, ai, ap);
  if (m->body_jnttype[i] == JK_JOINT_REVOLUTE && code) {
    double sg = code > 0 ? 1.0 : -1.0;
    double sqd = has_v ? sg * qd[adr] : 0, sqdd = qdd ? sg * qdd[adr] : 0;
    switch (code > 0 ? code : -code) {
      case 1: axis_terms(vi, ai, 0, 1, 2, sqd, sqdd); break;
      case 2: axis_terms(vi, ai, 1, 2, 0, sqd, sqdd); break;
      default: axis_terms(vi, ai, 2, 0, 1, sqd, sqdd); break;
    }
  } else if (m->body_jnttype[i] == JK_JOINT_REVOLUTE) {
    /* S = [axis; 0]: v += S qd, a += S qdd + v x (S qd) */
    double qdk = has_v ? qd[adr] : 0, qddk = qdd ? qdd[adr] : 0, t[3], c[3];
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
    double qdk = has_v ? qd[adr] : 0, qddk = qdd ? qdd[adr] : 0, t[3];
    for (int e = 0; e < 3; e++) {
      vi[3 + e] += S[3 + e] * qdk;
      ai[3 + e] += S[3 + e] * qddk;
    }
    jk3_cross(t, vi, S + 3);
    for (int e = 0; e < 3; e++) ai[3 + e] += t[e] * qdk;
  } else {
    double vJ[6] = {0}, cJ[6], c[6];
    for (int k = 0; k < nd; k++) {
      double qdk = has_v ? qd[adr + k] : 0, qddk = qdd ? qdd[adr + k] : 0;
      for (int e = 0; e < 6; e++) {
        vJ[e] += S[6 * k + e] * qdk;
        ai[e] += S[6 * k + e] * qddk;
      }
    }
    for (int e = 0; e < 6; e++) vi[e] += vJ[e];
    jk_joint_cJ(m, d, i, has_v ? qd + adr : NULL, cJ);
    jk_cross_motion(c, vi, vJ);
    for (int e = 0; e < 6; e++) ai[e] += c[e] + cJ[e];
  }
  double mass = m->body_mass[i];
  const double *h = m->body_mcom + 3 * i, *I = m->body_inertia + 6 * i;
  jk_inertia_mul(fi, mass, h, I, ai);
  if (has_v) {
    double Iv[6], c[6];
    jk_inertia_mul(Iv, mass, h, I, vi);
    jk_cross_force(c, vi, Iv);
    for (int e = 0; e < 6; e++) fi[e] += c[e];
  }
  if (fext)
    for (int e = 0; e < 6; e++) fi[e] -= fext[6 * i + e];
  for (int e = 0; e < 6; e++) {
    vo[e] = vp[e] = vi[e];
    ao[e] = ap[e] = ai[e];
    fo[e] = fi[e];
  }
}

/* RBDA Table 5.1; gravity enters as the base acceleration -g when use_gravity */
JK_CLONES void jk_rnea_pass(const jk_model *m, const jk_data *d, const double *qd,
                            const double *qdd, const double *fext, int use_gravity,
                            double *restrict tau, double *restrict v, double *restrict a,
                            double *restrict f) {
  double vp[6] = {0}, ap[6] = {0};
  if (use_gravity) {
    ap[3] = -m->gravity[0];
    ap[4] = -m->gravity[1];
    ap[5] = -m->gravity[2];
  }
  memcpy(v, vp, sizeof vp);
  memcpy(a, ap, sizeof ap);
  /* forward: velocities, accelerations and the net force of each body; the
   * two copies let the compiler drop the velocity terms when qd is NULL.
   * vp, ap hold the previous body's, so along a chain (parent i - 1) they
   * pass in registers, not through a store and a load of v, a */
  for (int i = 1; i < m->nbody; i++) {
    int p = m->body_parent[i];
    if (p != i - 1) {
      memcpy(vp, v + 6 * p, sizeof vp);
      memcpy(ap, a + 6 * p, sizeof ap);
    }
    if (qd)
      forward_body(m, d, i, qd, qdd, fext, 1, vp, ap, v + 6 * i, a + 6 * i, f + 6 * i);
    else
      forward_body(m, d, i, qd, qdd, fext, 0, vp, ap, v + 6 * i, a + 6 * i, f + 6 * i);
  }
  /* backward: efforts, and each body's force passed on to its parent. What
   * body i + 1 passes to its parent i (a chain) stays in registers, fc, and
   * is added last, as it would be in f: the same sums in the same order
   * (FMA contraction may still round one differently, by an ulp). Otherwise
   * fc is -0, which x + fc leaves as it is (x = -0 too) */
  memset(f, 0, 6 * sizeof(double));
  double fc[6] = {-0.0, -0.0, -0.0, -0.0, -0.0, -0.0};
  for (int i = m->nbody - 1; i > 0; i--) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    double fi[6];
    for (int e = 0; e < 6; e++) f[6 * i + e] = fi[e] = f[6 * i + e] + fc[e];
    for (int k = 0; k < nd; k++) tau[adr + k] = jk_S_dot(m, d, i, k, fi);
    double fp[6] = {-0.0, -0.0, -0.0, -0.0, -0.0, -0.0};
    if (p > 0) jk_body_force_to_parent(m, d, i, fp, fi);
    if (p == i - 1) {
      memcpy(fc, fp, sizeof fc);
    } else {
      for (int e = 0; e < 6; e++) {
        f[6 * p + e] += fp[e];
        fc[e] = -0.0;
      }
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
