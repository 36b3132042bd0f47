/* Private helpers of the C core: spatial algebra and the scratch layout.
 * Spatial vectors are [angular; linear]; E is the 3x3 rotation taking parent
 * coordinates to child coordinates and r the child origin in parent
 * coordinates (Featherstone's X = rot(E) xlt(r)). */
#ifndef JK_CORE_H
#define JK_CORE_H

#include <math.h>
#include <stdarg.h>
#include <string.h>

#include "jk/model.h"

/* 3-vectors and row-major 3x3 matrices */
static inline void jk3_cross(double res[3], const double a[3], const double b[3]) {
  double x = a[1] * b[2] - a[2] * b[1];
  double y = a[2] * b[0] - a[0] * b[2];
  double z = a[0] * b[1] - a[1] * b[0];
  res[0] = x; res[1] = y; res[2] = z;
}
static inline double jk3_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
/* res = R a */
static inline void jk3_mul(double res[3], const double R[9], const double a[3]) {
  double x = R[0] * a[0] + R[1] * a[1] + R[2] * a[2];
  double y = R[3] * a[0] + R[4] * a[1] + R[5] * a[2];
  double z = R[6] * a[0] + R[7] * a[1] + R[8] * a[2];
  res[0] = x; res[1] = y; res[2] = z;
}
/* res = R^T a */
static inline void jk3_mulT(double res[3], const double R[9], const double a[3]) {
  double x = R[0] * a[0] + R[3] * a[1] + R[6] * a[2];
  double y = R[1] * a[0] + R[4] * a[1] + R[7] * a[2];
  double z = R[2] * a[0] + R[5] * a[1] + R[8] * a[2];
  res[0] = x; res[1] = y; res[2] = z;
}
/* res = A B (res must not alias) */
static inline void jk33_mul(double res[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      res[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}
/* res = A^T B (res must not alias) */
static inline void jk33_mulT(double res[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      res[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}
/* rotation by angle about unit axis (Rodrigues) */
void jk_axis_angle(double R[9], const double axis[3], double angle);
/* rotation of a unit quaternion (x y z w) */
void jk_quat_to_rot(double R[9], const double quat[4]);

/* motion transform: res = X m (child coords from parent coords) */
static inline void jkX_motion(double res[6], const double E[9], const double r[3],
                              const double mv[6]) {
  double t[3], rw[3];
  jk3_cross(rw, r, mv);
  t[0] = mv[3] - rw[0]; t[1] = mv[4] - rw[1]; t[2] = mv[5] - rw[2];
  jk3_mul(res, E, mv);
  jk3_mul(res + 3, E, t);
}
/* force transform to the parent: res = X^T f (parent coords from child coords) */
static inline void jkXT_force(double res[6], const double E[9], const double r[3],
                              const double f[6]) {
  double n[3], fp[3], rf[3];
  jk3_mulT(n, E, f);
  jk3_mulT(fp, E, f + 3);
  jk3_cross(rf, r, fp);
  res[0] = n[0] + rf[0]; res[1] = n[1] + rf[1]; res[2] = n[2] + rf[2];
  res[3] = fp[0]; res[4] = fp[1]; res[5] = fp[2];
}
/* inverse motion transform: res = X^-1 m (parent coords from child coords) */
static inline void jkXinv_motion(double res[6], const double E[9], const double r[3],
                                 const double mv[6]) {
  double w[3], v[3], rw[3];
  jk3_mulT(w, E, mv);
  jk3_mulT(v, E, mv + 3);
  jk3_cross(rw, r, w);
  res[0] = w[0]; res[1] = w[1]; res[2] = w[2];
  res[3] = v[0] + rw[0]; res[4] = v[1] + rw[1]; res[5] = v[2] + rw[2];
}
/* motion vector from body coords to world coords, body pose R, p */
static inline void jk_motion_to_world(double res[6], const double R[9], const double p[3],
                                      const double mv[6]) {
  double pw[3];
  jk3_mul(res, R, mv);
  jk3_mul(res + 3, R, mv + 3);
  jk3_cross(pw, p, res);
  res[3] += pw[0]; res[4] += pw[1]; res[5] += pw[2];
}
/* force vector from body coords to world coords (about the world origin) */
static inline void jk_force_to_world(double res[6], const double R[9], const double p[3],
                                     const double f[6]) {
  double pf[3];
  jk3_mul(res, R, f);
  jk3_mul(res + 3, R, f + 3);
  jk3_cross(pf, p, res + 3);
  res[0] += pf[0]; res[1] += pf[1]; res[2] += pf[2];
}
/* res = a x_m b (motion cross product, crm(a) b) */
static inline void jk_cross_motion(double res[6], const double a[6], const double b[6]) {
  double w[3], v1[3], v2[3];
  jk3_cross(w, a, b);
  jk3_cross(v1, a, b + 3);
  jk3_cross(v2, a + 3, b);
  res[0] = w[0]; res[1] = w[1]; res[2] = w[2];
  res[3] = v1[0] + v2[0]; res[4] = v1[1] + v2[1]; res[5] = v1[2] + v2[2];
}
/* res = a x_f f (force cross product, crf(a) f) */
static inline void jk_cross_force(double res[6], const double a[6], const double f[6]) {
  double n1[3], n2[3], fl[3];
  jk3_cross(n1, a, f);
  jk3_cross(n2, a + 3, f + 3);
  jk3_cross(fl, a, f + 3);
  res[0] = n1[0] + n2[0]; res[1] = n1[1] + n2[1]; res[2] = n1[2] + n2[2];
  res[3] = fl[0]; res[4] = fl[1]; res[5] = fl[2];
}
static inline double jk6_dot(const double a[6], const double b[6]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}
/* rigid-body inertia (mass m, h = m c, rotational inertia I about the origin,
 * xx yy zz xy xz yz) times motion: res = I v */
static inline void jk_inertia_mul(double res[6], double m, const double h[3],
                                  const double I[6], const double v[6]) {
  double hv[3], wh[3];
  jk3_cross(hv, h, v + 3);
  jk3_cross(wh, v, h);
  res[0] = I[0] * v[0] + I[3] * v[1] + I[4] * v[2] + hv[0];
  res[1] = I[3] * v[0] + I[1] * v[1] + I[5] * v[2] + hv[1];
  res[2] = I[4] * v[0] + I[5] * v[1] + I[2] * v[2] + hv[2];
  res[3] = m * v[3] + wh[0];
  res[4] = m * v[4] + wh[1];
  res[5] = m * v[5] + wh[2];
}
/* express a rigid-body inertia given in child coords in parent coords:
 * (m, h, I) -> (m, h', I'), child pose R (child->parent) and p */
void jk_inertia_to_parent(double h_out[3], double I_out[6], double m, const double h[3],
                          const double I[6], const double R[9], const double p[3]);
/* 6x6 dense spatial inertia (row-major) of (m, h, I) */
void jk_inertia_dense(double res[36], double m, const double h[3], const double I[6]);

/* message into d->error; returns code */
int jk_fail(jk_data *d, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* checks that n values are finite; names the argument and index on failure */
int jk_check_finite(jk_data *d, const char *what, const double *x, int n);
/* checks rows 1.. of an (nbody x 6) external force array; names the body */
int jk_check_fext(const jk_model *m, jk_data *d, const double *fext);
/* validates q (finite, quaternions of unit norm) */
int jk_check_q(const jk_model *m, jk_data *d, const double *q);

/* jk_kinematics without the world poses (d->Xrot, Xpos, S only) */
int jk_joint_kinematics(const jk_model *m, jk_data *d, const double *q);

/* joint motion: fills S columns (nv_i x 6) and cJ of body i for velocity qd_i
 * (may be NULL) and q_i; used by the kinematics and by ABA/RNEA */
void jk_joint_cJ(const jk_model *m, const jk_data *d, int i, const double *qd_i, double cJ[6]);

/* scratch regions, disjoint so that algorithms may call one another */
double *jk_scratch_aba(const jk_model *m, jk_data *d);      /* 78 nbody + 13 nv */
double *jk_scratch_cormat(const jk_model *m, jk_data *d);   /* 24 nv + 16 nbody */
double *jk_scratch_induced(const jk_model *m, jk_data *d);  /* 3 nv */
double *jk_scratch_rk4(const jk_model *m, jk_data *d);      /* 10 nv + 2 nq */

/* x * 0 is 0 for finite x and NaN for NaN or Inf: one branch for the array */
static inline int jk_vec_finite(const double *x, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += x[i] * 0.0;
  return s == 0;
}

#endif
