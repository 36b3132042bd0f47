/* Articulated body algorithm (RBDA Table 7.1) for joints of 1 to 6 dofs,
 * in world coordinates (RBDA sec. 7.3): articulated inertias of children
 * then add to their parent's without a coordinate transform, which is what
 * makes this cheaper than the body-coordinate form. Articulated inertias are
 * symmetric and kept as their upper triangle (21 numbers), which nearly
 * halves the work of the rank-nd updates. Positions stay within a few metres
 * of the world origin in this package's use, so the loss of precision of
 * world-frame inertias is negligible (checked against RNEA and KDL to 1e-9
 * relative in the tests). */
#include "core.h"
#include "jk/dynamics.h"

/* inverse of a small symmetric positive definite matrix by Cholesky;
 * 0 if not positive definite */
static int spd_inverse(double *inv, const double *D, int n) {
  double Lc[36];
  memcpy(Lc, D, (size_t)(n * n) * sizeof(double));
  for (int j = 0; j < n; j++) {
    double s = Lc[j * n + j];
    for (int k = 0; k < j; k++) s -= Lc[j * n + k] * Lc[j * n + k];
    if (!(s > 0)) return 0;
    Lc[j * n + j] = sqrt(s);
    for (int i = j + 1; i < n; i++) {
      double t = Lc[i * n + j];
      for (int k = 0; k < j; k++) t -= Lc[i * n + k] * Lc[j * n + k];
      Lc[i * n + j] = t / Lc[j * n + j];
    }
  }
  for (int c = 0; c < n; c++) { /* solve L L^T x = e_c */
    double y[6];
    for (int i = 0; i < n; i++) {
      double t = i == c ? 1 : 0;
      for (int k = 0; k < i; k++) t -= Lc[i * n + k] * y[k];
      y[i] = t / Lc[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
      double t = y[i];
      for (int k = i + 1; k < n; k++) t -= Lc[k * n + i] * inv[k * n + c];
      inv[i * n + c] = t / Lc[i * n + i];
    }
  }
  return 1;
}

/* symmetric 6x6 matrices are stored as the upper triangle, row by row;
 * sym_idx gives the position of entry (e, f) */
static const int sym_idx[36] = {0, 1, 2,  3,  4,  5,  1, 6, 7,  8,  9,  10, 2, 7,  11, 12, 13, 14,
                                3, 8, 12, 15, 16, 17, 4, 9, 13, 16, 18, 19, 5, 10, 14, 17, 19, 20};

/* a . b summed as angular plus linear part: two short chains of additions
 * instead of one long one, since passes 2 and 3 are recursions whose speed
 * is set by the latency of these sums */
static inline double dot6(const double a[6], const double b[6]) {
  return (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) + (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]);
}

/* res = P x */
static inline void sym6_mul(double res[6], const double P[21], const double x[6]) {
  for (int e = 0; e < 6; e++) {
    const int *row = sym_idx + 6 * e;
    res[e] = (P[row[0]] * x[0] + P[row[1]] * x[1] + P[row[2]] * x[2]) +
             (P[row[3]] * x[3] + P[row[4]] * x[4] + P[row[5]] * x[5]);
  }
}

/* rigid-body inertia (mass m, h = m c, I about the origin) as a symmetric
 * 6x6 [I hx; hx^T m1], written in place (assembling it in a local array
 * and copying costs store-to-load forwarding stalls) */
static inline void sym6_rigid(double P[21], double m, const double h[3], const double I[6]) {
  P[0] = I[0];
  P[1] = I[3];
  P[2] = I[4];
  P[3] = 0;
  P[4] = -h[2];
  P[5] = h[1];
  P[6] = I[1];
  P[7] = I[5];
  P[8] = h[2];
  P[9] = 0;
  P[10] = -h[0];
  P[11] = I[2];
  P[12] = -h[1];
  P[13] = h[0];
  P[14] = 0;
  P[15] = m;
  P[16] = 0;
  P[17] = 0;
  P[18] = m;
  P[19] = 0;
  P[20] = m;
}

/* what body i passes to its parent (RBDA Table 7.1, no coordinate transform
 * in world coordinates): IA_p += Ia = IA - U D^-1 U^T and
 * pA_p += pA + Ia c + U D^-1 u = pA + IA c + U x with x = D^-1 (u - U^T c);
 * U and UD = U D^-1 are nd x 6 */
static inline void to_parent(double *restrict IAp, double *restrict pAp, const double *restrict P,
                             const double pa[6], const double c[6], const double *U,
                             const double *UD, const double *x, int nd) {
  double Ic[6];
  sym6_mul(Ic, P, c);
  for (int e = 0; e < 6; e++) {
    double s = pa[e] + Ic[e];
    for (int l = 0; l < nd; l++) s += U[6 * l + e] * x[l];
    pAp[e] += s;
  }
  for (int e = 0, j = 0; e < 6; e++)
    for (int f = e; f < 6; f++, j++) {
      double s = P[j];
      for (int l = 0; l < nd; l++) s -= UD[6 * l + e] * U[6 * l + f];
      IAp[j] += s;
    }
}

/* the error of pass 2, which gives back the temporaries from mark */
static int singular(const jk_model *m, jk_data *d, int i, size_t mark) {
  jk_stack_free(d, mark);
  return jk_fail(d, JK_E_SINGULAR,
                 "articulated inertia of joint '%s' is not positive definite: the subtree "
                 "it moves has no inertia along its axis",
                 m->body_jntname[i]);
}

/* mimic joints couple coordinates across the tree, where ABA has no place
 * for them: qdd = G (G^T M G)^-1 G^T (tau - bias), bias = RNEA(q, qd, 0, fext),
 * on the transforms of q already in d */
static int constrained_fd(const jk_model *m, jk_data *d, const double *qd, const double *tau,
                          const double *fext, double *qdd) {
  jk_rnea_temp(m, d, qd, NULL, fext, 1, qdd);
  jk_crba_pass(m, d);
  int rc = jk_factor(m, d);
  if (rc) return rc;
  for (int k = 0; k < m->nv; k++) qdd[k] = (tau ? tau[k] : 0) - qdd[k];
  jk_solve(m, d, qdd);
  return JK_OK;
}

JK_CLONES int jk_aba(const jk_model *m, jk_data *d, const double *q, const double *qd,
                     const double *tau, const double *fext, double *qdd) {
  if (!m || !d) return JK_E_ARG;
  if (!qdd && m->nv) return jk_fail(d, JK_E_ARG, "output array is NULL");
  int rc = jk_joint_kinematics(m, d, q);
  if (!rc && qd) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (!rc && tau) rc = jk_check_finite(d, "tau", tau, m->nv);
  if (!rc && fext) rc = jk_check_fext(m, d, fext);
  if (rc) return rc;
  if (m->nmimic) return constrained_fd(m, d, qd, tau, fext, qdd);

  int nb = m->nbody, nv = m->nv;
  size_t mark = jk_stack_mark(d), NB = (size_t)nb, NV = (size_t)nv;
  double *IA = jk_stack_alloc(d, 21 * NB); /* (nbody x 21) articulated inertias */
  double *pA = jk_stack_alloc(d, 6 * NB);  /* (nbody x 6) bias forces */
  double *UD = jk_stack_alloc(d, 6 * NV);  /* (nv x 6) IA S D^-1, D = S^T IA S */
  double *x = jk_stack_alloc(d, NV);       /* (nv) D^-1 (u - U^T c), u = tau - S^T pA */
  double *Sw = jk_stack_alloc(d, 6 * NV);  /* (nv x 6) motion subspace */
  double *V = jk_stack_alloc(d, 6 * NB);   /* (nbody x 6) world velocities */
  double *A = jk_stack_alloc(d, 6 * NB);   /* (nbody x 6) world accelerations */
  double *c = jk_stack_alloc(d, 6 * NB);   /* (nbody x 6) velocity-product accelerations */

  /* pass 1: world poses, velocities, velocity-product accelerations, rigid
   * inertias and bias forces, root to leaves; results are written in place
   * (restrict: they do not overlap the parent's rows that are read) */
  static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  memcpy(d->xrot, I3, sizeof I3);
  memset(d->xpos, 0, 3 * sizeof(double));
  memset(V, 0, 6 * sizeof(double));
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    double *restrict R = d->xrot + 9 * i, *restrict o = d->xpos + 3 * i;
    double *restrict Vi = V + 6 * i, *restrict ci = c + 6 * i, *restrict pAi = pA + 6 * i;
    const double *Vp = V + 6 * p;
    double vJ[6] = {0}, Iv[6], h[3], I[6];
    jk_body_world_pose(m, d, i, R, o, d->xrot + 9 * p, d->xpos + 3 * p);
    jk_body_world_S(m, d, i, R, o, Sw + 6 * adr);
    if (qd)
      for (int k = 0; k < nd; k++)
        for (int e = 0; e < 6; e++) vJ[e] += Sw[6 * (adr + k) + e] * qd[adr + k];
    for (int e = 0; e < 6; e++) Vi[e] = Vp[e] + vJ[e];
    /* dS/dt = V x S (+ the body-frame rate of S for planar joints), and
     * Vi x vJ = Vp x vJ */
    jk_cross_motion(ci, Vp, vJ);
    if (qd && m->body_jnttype[i] == JK_JOINT_PLANAR) {
      double cJ[6], cJw[6];
      jk_joint_cJ(m, d, i, qd + adr, cJ);
      jk_motion_to_world(cJw, R, o, cJ);
      for (int e = 0; e < 6; e++) ci[e] += cJw[e];
    }
    double mass = m->body_mass[i];
    jk_inertia_to_parent(h, I, mass, m->body_mcom + 3 * i, m->body_inertia + 6 * i, R, o);
    sym6_rigid(IA + 21 * i, mass, h, I);
    jk_inertia_mul(Iv, mass, h, I, Vi);
    jk_cross_force(pAi, Vi, Iv);
    /* most bodies carry no external force: skip their transform */
    const double *fe = fext ? fext + 6 * i : NULL;
    if (fe && (fe[0] != 0 || fe[1] != 0 || fe[2] != 0 || fe[3] != 0 || fe[4] != 0 || fe[5] != 0)) {
      double fw[6];
      jk_force_to_world(fw, R, o, fe);
      for (int e = 0; e < 6; e++) pAi[e] -= fw[e];
    }
  }

  /* pass 2: articulated inertias and bias forces, leaves to root */
  for (int i = nb - 1; i > 0; i--) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = Sw + 6 * adr, *P = IA + 21 * i, *pa = pA + 6 * i, *ci = c + 6 * i;
    double *UDi = UD + 6 * adr, *xi = x + adr;
    if (nd == 1) {
      /* one dof: D is a scalar */
      double Ui[6];
      sym6_mul(Ui, P, S);
      double D = dot6(S, Ui);
      if (!(D > 0)) return singular(m, d, i, mark);
      double Dinv = 1 / D, u = (tau ? tau[adr] : 0) - dot6(S, pa);
      for (int e = 0; e < 6; e++) UDi[e] = Ui[e] * Dinv;
      xi[0] = (u - dot6(Ui, ci)) * Dinv;
      if (p > 0) to_parent(IA + 21 * p, pA + 6 * p, P, pa, ci, Ui, UDi, xi, 1);
      continue;
    }
    double Ui[36], D[36], Dinv[36], u[6];
    for (int k = 0; k < nd; k++) {
      sym6_mul(Ui + 6 * k, P, S + 6 * k);
      u[k] = (tau ? tau[adr + k] : 0) - dot6(S + 6 * k, pa);
    }
    for (int k = 0; k < nd; k++)
      for (int l = 0; l < nd; l++) D[k * nd + l] = dot6(S + 6 * k, Ui + 6 * l);
    if (!spd_inverse(Dinv, D, nd)) return singular(m, d, i, mark);
    for (int l = 0; l < nd; l++) {
      for (int e = 0; e < 6; e++) {
        double s = 0;
        for (int k = 0; k < nd; k++) s += Ui[6 * k + e] * Dinv[k * nd + l];
        UDi[6 * l + e] = s;
      }
    }
    /* x = D^-1 u - (U D^-1)^T c */
    for (int l = 0; l < nd; l++) {
      double s = -dot6(UDi + 6 * l, ci);
      for (int k = 0; k < nd; k++) s += Dinv[l * nd + k] * u[k];
      xi[l] = s;
    }
    if (p > 0) to_parent(IA + 21 * p, pA + 6 * p, P, pa, ci, Ui, UDi, xi, nd);
  }

  /* pass 3: accelerations, root to leaves (A_0 = -g):
   * qdd = D^-1 (u - U^T (A_p + c)) = x - (U D^-1)^T A_p, A = A_p + c + S qdd */
  A[0] = A[1] = A[2] = 0;
  A[3] = -m->gravity[0];
  A[4] = -m->gravity[1];
  A[5] = -m->gravity[2];
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = Sw + 6 * adr, *UDi = UD + 6 * adr, *Ap = A + 6 * p, *ci = c + 6 * i;
    double *restrict Ai = A + 6 * i; /* written once: no store-forwarding stalls */
    if (nd == 1) {
      double y = qdd[adr] = x[adr] - dot6(UDi, Ap);
      for (int e = 0; e < 6; e++) Ai[e] = Ap[e] + ci[e] + S[e] * y;
      continue;
    }
    double y[6];
    for (int k = 0; k < nd; k++) y[k] = qdd[adr + k] = x[adr + k] - dot6(UDi + 6 * k, Ap);
    for (int e = 0; e < 6; e++) {
      double s = Ap[e] + ci[e];
      for (int k = 0; k < nd; k++) s += S[6 * k + e] * y[k];
      Ai[e] = s;
    }
  }
  jk_stack_free(d, mark);
  return JK_OK;
}
