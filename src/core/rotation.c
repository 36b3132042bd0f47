/* Rotations and the symmetric 3x3 eigenvalues the builder's checks need. */
#include "core.h"

void jk_axis_angle(double R[9], const double a[3], double angle) {
  jk_axis_rot(R, a, sin(angle), cos(angle));
}

void jk_axis_rot(double R[9], const double a[3], double s, double c) {
  double t = 1 - c;
  R[0] = t * a[0] * a[0] + c;
  R[1] = t * a[0] * a[1] - s * a[2];
  R[2] = t * a[0] * a[2] + s * a[1];
  R[3] = t * a[0] * a[1] + s * a[2];
  R[4] = t * a[1] * a[1] + c;
  R[5] = t * a[1] * a[2] - s * a[0];
  R[6] = t * a[0] * a[2] - s * a[1];
  R[7] = t * a[1] * a[2] + s * a[0];
  R[8] = t * a[2] * a[2] + c;
}

void jk_quat_to_rot(double R[9], const double q[4]) {
  double x = q[0], y = q[1], z = q[2], w = q[3];
  double n = x * x + y * y + z * z + w * w, s = 2 / n;
  R[0] = 1 - s * (y * y + z * z);
  R[1] = s * (x * y - z * w);
  R[2] = s * (x * z + y * w);
  R[3] = s * (x * y + z * w);
  R[4] = 1 - s * (x * x + z * z);
  R[5] = s * (y * z - x * w);
  R[6] = s * (x * z - y * w);
  R[7] = s * (y * z + x * w);
  R[8] = 1 - s * (x * x + y * y);
}

/* R^T x = x - 2 w (u x x) + 2 u x (u x x), u the vector part, w the scalar */
static void quat_rotT(double res[3], const double u[4], const double x[3]) {
  double c[3], t[3];
  jk3_cross(c, u, x);
  jk3_cross(t, u, c);
  for (int k = 0; k < 3; k++) res[k] = x[k] - 2.0 * u[3] * c[k] + 2.0 * t[k];
}

/* 2 vec(conj(u) x) for quaternions u, x (x y z w) */
static void quat_rate(double res[3], const double u[4], const double x[4]) {
  double c[3];
  jk3_cross(c, u, x);
  for (int k = 0; k < 3; k++) res[k] = 2.0 * (u[3] * x[k] - x[3] * u[k] - c[k]);
}

void jk_floating_rates(const double q[7], const double dq[7], const double *ddq, double v[6],
                       double *a) {
  const double *u = q + 3;
  quat_rate(v, u, dq + 3);
  quat_rotT(v + 3, u, dq);
  if (!ddq) return;
  double wv[3];
  quat_rate(a, u, ddq + 3);
  quat_rotT(a + 3, u, ddq);
  jk3_cross(wv, v, v + 3);
  for (int k = 0; k < 3; k++) a[3 + k] -= wv[k];
}

/* eigenvalues of a symmetric 3x3 (cyclic Jacobi; setup-time only) */
void jk_sym_eig(double ev[3], const double I[6]) {
  double A[9];
  jk_sym_full(A, I);
  for (int sweep = 0; sweep < 50; sweep++) {
    double off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
    if (off < 1e-300) break;
    for (int p = 0; p < 2; p++)
      for (int q = p + 1; q < 3; q++) {
        double apq = A[3 * p + q];
        if (apq == 0) continue;
        double theta = (A[3 * q + q] - A[3 * p + p]) / (2 * apq);
        double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
        double c = 1 / sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; k++) { /* columns */
          double akp = A[3 * k + p], akq = A[3 * k + q];
          A[3 * k + p] = c * akp - s * akq;
          A[3 * k + q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; k++) { /* rows */
          double apk = A[3 * p + k], aqk = A[3 * q + k];
          A[3 * p + k] = c * apk - s * aqk;
          A[3 * q + k] = s * apk + c * aqk;
        }
      }
  }
  ev[0] = A[0];
  ev[1] = A[4];
  ev[2] = A[8];
}
