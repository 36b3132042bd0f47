/* Forward kinematics: joint transforms, parent-to-child transforms, world
 * poses and motion subspaces. */
#include <assert.h>
#include <stdint.h>

#include "core.h"
#include "jk/dynamics.h"

/* joint transform of body i at its coordinates qi: child pose in the joint
 * frame (RJ, pJ), and the motion subspace columns S (body coords) */
static void joint_transform(const jk_model *m, int i, const double *qi, double sn, double cs,
                            double RJ[9], double pJ[3], double *S) {
  const double *a = m->body_axis + 3 * i;
  switch (m->body_jnttype[i]) {
    case JK_JOINT_REVOLUTE: /* sn, cs: sine and cosine of qi[0] */
      jk_axis_rot(RJ, a, sn, cs);
      pJ[0] = pJ[1] = pJ[2] = 0;
      S[0] = a[0];
      S[1] = a[1];
      S[2] = a[2];
      S[3] = S[4] = S[5] = 0;
      break;
    default: /* prismatic; fixed joints make no bodies */
      assert(m->body_jnttype[i] == JK_JOINT_PRISMATIC);
      memset(RJ, 0, 9 * sizeof(double));
      RJ[0] = RJ[4] = RJ[8] = 1;
      pJ[0] = a[0] * qi[0];
      pJ[1] = a[1] * qi[0];
      pJ[2] = a[2] * qi[0];
      S[0] = S[1] = S[2] = 0;
      S[3] = a[0];
      S[4] = a[1];
      S[5] = a[2];
      break;
    case JK_JOINT_FLOATING:
      jk_quat_to_rot(RJ, qi + 3);
      pJ[0] = qi[0];
      pJ[1] = qi[1];
      pJ[2] = qi[2];
      memset(S, 0, 36 * sizeof(double));
      for (int k = 0; k < 6; k++) S[6 * k + k] = 1;
      break;
    case JK_JOINT_PLANAR: {
      const double *u1 = m->body_plane + 6 * i, *u2 = u1 + 3;
      jk_axis_angle(RJ, a, qi[2]);
      for (int k = 0; k < 3; k++) pJ[k] = qi[0] * u1[k] + qi[1] * u2[k];
      /* translations are along u1, u2 of the joint frame, seen from the child */
      memset(S, 0, 18 * sizeof(double));
      jk3_mulT(S + 3, RJ, u1);
      jk3_mulT(S + 9, RJ, u2);
      S[12] = a[0];
      S[13] = a[1];
      S[14] = a[2];
      break;
    }
  }
}

void jk_joint_cJ(const jk_model *m, const jk_data *d, int i, const double *qd_i, double cJ[6]) {
  memset(cJ, 0, 6 * sizeof(double));
  if (m->body_jnttype[i] != JK_JOINT_PLANAR || !qd_i) return;
  /* S of the in-plane translations turns with theta: cJ = [0; -w_J x v_J] */
  const double *S = d->S + 6 * m->body_dofadr[i];
  const double *a = m->body_axis + 3 * i;
  double vJ[3], w[3] = {a[0] * qd_i[2], a[1] * qd_i[2], a[2] * qd_i[2]}, c[3];
  for (int k = 0; k < 3; k++) vJ[k] = S[3 + k] * qd_i[0] + S[9 + k] * qd_i[1];
  jk3_cross(c, w, vJ);
  cJ[3] = -c[0];
  cJ[4] = -c[1];
  cJ[5] = -c[2];
}

/* E = (Rt Rot(e_k, angle))^T, s and c the angle's sine and cosine: the
 * rotation only mixes two columns of Rt */
static JK_INLINE void revolute_axis_aligned(double E[9], const double Rt[9], int code, double s,
                                            double c) {
  int k = (code > 0 ? code : -code) - 1, i1 = jk_axis_next[k], i2 = jk_axis_next[k + 1];
  if (code < 0) s = -s;
  for (int e = 0; e < 3; e++) {
    double a = Rt[3 * e + i1], b = Rt[3 * e + i2];
    E[3 * i1 + e] = c * a + s * b;
    E[3 * i2 + e] = c * b - s * a;
    E[3 * k + e] = Rt[3 * e + k];
  }
}

/* c[0] + c[1] z + ... + c[7] z^7 and the same to c[8] z^8, by Estrin's
 * scheme: pairs, then pairs of pairs, so that the products do not wait on
 * each other as they do in Horner's */
static inline double estrin8(double z, double z2, double z4, const double *c) {
  double a = (c[0] + c[1] * z) + z2 * (c[2] + c[3] * z);
  double b = (c[4] + c[5] * z) + z2 * (c[6] + c[7] * z);
  return a + z4 * b;
}
static inline double estrin9(double z, double z2, double z4, const double *c) {
  return estrin8(z, z2, z4, c) + (z4 * z4) * c[8];
}

JK_CLONES void jk_sincos(const double *x, int n, double *s, double *c) {
  /* k = x / (pi/2) rounded, r = x - k pi/2 in [-pi/4, pi/4] with pi/2 split
   * into 33 + 33 + 53 bits (Cody and Waite), so that k p1 and k p2 are exact
   * for |k| < 2^20; then Taylor series to r^17 and r^18 (the next terms are
   * below 1e-19 on that interval) */
  static const double two_over_pi = 0.6366197723675814, round = 0x1.8p52;
  static const double p1 = 0x1.921fb54400000p+0, p2 = 0x1.0b4611a600000p-34,
                      p3 = 0x1.3198a2e037073p-69;
  /* (-1)^k / (2k+1)! and (-1)^k / (2k)!, k >= 1 */
  static const double sin_coef[8] = {-1.0 / 6,
                                     1.0 / 120,
                                     -1.0 / 5040,
                                     1.0 / 362880,
                                     -1.0 / 39916800,
                                     1.0 / 6227020800.0,
                                     -1.0 / 1307674368000.0,
                                     1.0 / 355687428096000.0};
  static const double cos_coef[9] = {-1.0 / 2,
                                     1.0 / 24,
                                     -1.0 / 720,
                                     1.0 / 40320,
                                     -1.0 / 3628800,
                                     1.0 / 479001600,
                                     -1.0 / 87178291200.0,
                                     1.0 / 20922789888000.0,
                                     -1.0 / 6402373705728000.0};
  for (int i = 0; i < n; i++) {
    double big = x[i] * two_over_pi + round, kd = big - round;
    double r = ((x[i] - kd * p1) - kd * p2) - kd * p3, z = r * r, z2 = z * z, z4 = z2 * z2;
    double sr = r + r * z * estrin8(z, z2, z4, sin_coef);
    double cr = 1.0 + z * estrin9(z, z2, z4, cos_coef);
    /* the quadrant from the bits (no branch, so the loop vectorizes): big
     * = 1.5 2^52 + k holds k mod 4 in its lowest bits; odd k swaps sine and
     * cosine, and the signs are (-1)^floor(k/2) and (-1)^floor((k+1)/2) */
    uint64_t kb, sb, cb;
    memcpy(&kb, &big, sizeof kb);
    double sv = (kb & 1) ? cr : sr, cv = (kb & 1) ? sr : cr;
    memcpy(&sb, &sv, sizeof sb);
    memcpy(&cb, &cv, sizeof cb);
    sb ^= (kb & 2) << 62;
    cb ^= ((kb + 1) & 2) << 62;
    memcpy(s + i, &sb, sizeof sb);
    memcpy(c + i, &cb, sizeof cb);
  }
  /* the rare large argument: one vector test, then libm for those */
  int large = 0;
  for (int i = 0; i < n; i++) large |= !(fabs(x[i]) <= 1e5);
  if (large)
    for (int i = 0; i < n; i++)
      if (!(fabs(x[i]) <= 1e5)) {
        s[i] = sin(x[i]);
        c[i] = cos(x[i]);
      }
}

/* bodies whose joint sines and cosines are taken together (jk_sincos) */
#define JK_SINCOS_CHUNK 16

void jk_kinematics_constants(const jk_model *m, jk_data *d) {
  for (int i = 1; i < m->nbody; i++) {
    if (m->body_jnttype[i] != JK_JOINT_REVOLUTE || !m->body_axis_code[i]) continue;
    const double *a = m->body_axis + 3 * i;
    double *E = d->Xrot + 9 * i, *S = d->S + 6 * m->body_dofadr[i];
    memcpy(d->Xpos + 3 * i, m->body_pos + 3 * i, 3 * sizeof(double));
    S[0] = a[0];
    S[1] = a[1];
    S[2] = a[2];
    S[3] = S[4] = S[5] = 0;
    int ax = m->body_rotaxis[i];
    if (ax) {
      memset(E, 0, 9 * sizeof(double));
      E[4 * (ax - 1)] = 1;
    }
  }
}

JK_CLONES int jk_joint_kinematics(const jk_model *m, jk_data *d, const double *q) {
  if (!m || !d) return JK_E_ARG;
  int rc = jk_check_q(m, d, q);
  if (rc) return rc;
  static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  memcpy(d->Xrot, I3, sizeof I3);
  memset(d->Xpos, 0, 3 * sizeof(double));
  for (int i0 = 1; i0 < m->nbody; i0 += JK_SINCOS_CHUNK) {
    int n = m->nbody - i0 < JK_SINCOS_CHUNK ? m->nbody - i0 : JK_SINCOS_CHUNK;
    double angle[JK_SINCOS_CHUNK] = {0}, sn[JK_SINCOS_CHUNK], cs[JK_SINCOS_CHUNK];
    for (int k = 0; k < n; k++)
      angle[k] = m->body_jnttype[i0 + k] == JK_JOINT_REVOLUTE ? q[m->body_qadr[i0 + k]] : 0;
    /* whole vectors: a scalar remainder of this loop costs more than lanes */
    jk_sincos(angle, (n + 3) & ~3, sn, cs);
    for (int k = 0; k < n; k++) {
      int i = i0 + k;
      const double *Rt = m->body_rot + 9 * i, *pt = m->body_pos + 3 * i;
      double *E = d->Xrot + 9 * i, *r = d->Xpos + 3 * i, *S = d->S + 6 * m->body_dofadr[i];
      int code = m->body_axis_code[i], ax = m->body_rotaxis[i];
      /* the common cases, without the general rotation product; r and S are
       * constant for them (jk_kinematics_constants) */
      if (ax) {
        /* E a rotation about e_k: four entries change */
        int i1 = jk_axis_next[ax - 1], i2 = jk_axis_next[ax];
        double sg = code > 0 ? sn[k] : -sn[k];
        E[4 * i1] = E[4 * i2] = cs[k];
        E[3 * i1 + i2] = sg;
        E[3 * i2 + i1] = -sg;
        continue;
      }
      if (m->body_jnttype[i] == JK_JOINT_REVOLUTE && code) {
        revolute_axis_aligned(E, Rt, code, sn[k], cs[k]);
        continue;
      }
      double RJ[9], pJ[3], R[9], t[3];
      joint_transform(m, i, q + m->body_qadr[i], sn[k], cs[k], RJ, pJ, S);
      /* child pose in parent: tree placement then joint motion */
      jk33_mul(R, Rt, RJ);
      jk3_mul(t, Rt, pJ);
      for (int a = 0; a < 3; a++) {
        r[a] = pt[a] + t[a];
        for (int b = 0; b < 3; b++) E[3 * a + b] = R[3 * b + a];
      }
    }
  }
  d->error[0] = 0;
  return JK_OK;
}

int jk_kinematics(const jk_model *m, jk_data *d, const double *q) {
  int rc = jk_joint_kinematics(m, d, q);
  if (rc) return rc;
  static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  memcpy(d->xrot, I3, sizeof I3);
  memset(d->xpos, 0, 3 * sizeof(double));
  for (int i = 1; i < m->nbody; i++) {
    int p = m->body_parent[i];
    jk_body_world_pose(m, d, i, d->xrot + 9 * i, d->xpos + 3 * i, d->xrot + 9 * p, d->xpos + 3 * p);
  }
  return JK_OK;
}

int jk_wrench_world(const jk_model *m, const jk_data *d, int body, const double force[3],
                    const double point[3], const double moment[3], double f_body[6]) {
  if (!m || !d || !force || !f_body) return JK_E_ARG;
  if (body < 0 || body >= m->nbody) return JK_E_ARG;
  if (!jk_vec_finite(force, 3) || (point && !jk_vec_finite(point, 3)) ||
      (moment && !jk_vec_finite(moment, 3)))
    return JK_E_NONFINITE;
  const double *R = d->xrot + 9 * body, *o = d->xpos + 3 * body;
  /* moment about the body origin, world axes: (point - origin) x F + M */
  double n[3] = {0, 0, 0};
  if (point) {
    double r[3] = {point[0] - o[0], point[1] - o[1], point[2] - o[2]};
    jk3_cross(n, r, force);
  }
  if (moment)
    for (int k = 0; k < 3; k++) n[k] += moment[k];
  jk3_mulT(f_body, R, n);
  jk3_mulT(f_body + 3, R, force);
  return JK_OK;
}

void jk_wrench_to_parent(const double R[9], const double p[3], const double f_B[6], double f_A[6]) {
  double n[3], f[3], pf[3];
  jk3_mul(n, R, f_B);
  jk3_mul(f, R, f_B + 3);
  jk3_cross(pf, p, f);
  for (int k = 0; k < 3; k++) {
    f_A[k] = n[k] + pf[k];
    f_A[3 + k] = f[k];
  }
}

int jk_wrench_link(const jk_model *m, int link, const double f_link[6], double f_body[6]) {
  if (!m || !f_link || !f_body || link < 0 || link >= m->nlink) return JK_E_ARG;
  if (!jk_vec_finite(f_link, 6)) return JK_E_NONFINITE;
  jk_wrench_to_parent(m->link_rot + 9 * link, m->link_pos + 3 * link, f_link, f_body);
  return JK_OK;
}

void jk_link_pose(const jk_model *m, const jk_data *d, int link, double rot[9], double pos[3]) {
  int b = m->link_body[link];
  const double *R = d->xrot + 9 * b;
  double t[3];
  jk33_mul(rot, R, m->link_rot + 9 * link);
  jk3_mul(t, R, m->link_pos + 3 * link);
  for (int k = 0; k < 3; k++) pos[k] = d->xpos[3 * b + k] + t[k];
}
