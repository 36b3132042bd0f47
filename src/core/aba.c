/* Articulated body algorithm (RBDA Table 7.1) for joints of 1 to 6 dofs. */
#include "core.h"
#include "jk/dynamics.h"

/* B = X^T A X for a symmetric 6x6 A, X = (E, r); column j of B is
 * X^T (A (X e_j)) */
static void congruence(double B[36], const double A[36], const double E[9], const double r[3]) {
  for (int j = 0; j < 6; j++) {
    double e[6] = {0}, xe[6], axe[6], col[6];
    e[j] = 1;
    jkX_motion(xe, E, r, e);
    for (int a = 0; a < 6; a++) axe[a] = jk6_dot(A + 6 * a, xe);
    jkXT_force(col, E, r, axe);
    for (int a = 0; a < 6; a++) B[6 * a + j] = col[a];
  }
}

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

int jk_aba(const jk_model *m, jk_data *d, const double *q, const double *qd,
           const double *tau, const double *fext, double *qdd) {
  if (!m || !d) return JK_E_ARG;
  if (!qdd) return jk_fail(d, JK_E_ARG, "output array is NULL");
  int rc = jk_joint_kinematics(m, d, q);
  if (!rc && qd) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (!rc && tau) rc = jk_check_finite(d, "tau", tau, m->nv);
  if (!rc && fext)
    for (int i = 1; i < m->nbody && !rc; i++)
      if (!jk_vec_finite(fext + 6 * i, 6))
        rc = jk_fail(d, JK_E_NONFINITE, "fext of body %d (joint '%s') is not finite", i,
                     m->body_jntname[i]);
  if (rc) return rc;

  int nb = m->nbody, nv = m->nv;
  double *IA = jk_scratch_aba(m, d);   /* (nbody x 36) articulated inertias */
  double *pA = IA + 36 * nb;           /* (nbody x 6) bias forces */
  double *Dinv = pA + 6 * nb;          /* (nbody x 36) (S^T IA S)^-1 */
  double *U = Dinv + 36 * nb;          /* (nv x 6) IA S */
  double *u = U + 6 * nv;              /* (nv) tau - S^T pA */
  double *v = d->v, *c = d->a;         /* d->a holds c_i until pass 3 */

  /* pass 1: velocities, velocity-product accelerations, bias forces */
  memset(v, 0, 6 * sizeof(double));
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = d->S + 6 * adr;
    double *vi = v + 6 * i, vJ[6] = {0}, Iv[6];
    jkX_motion(vi, d->Xrot + 9 * i, d->Xpos + 3 * i, v + 6 * p);
    if (qd)
      for (int k = 0; k < nd; k++)
        for (int e = 0; e < 6; e++) vJ[e] += S[6 * k + e] * qd[adr + k];
    for (int e = 0; e < 6; e++) vi[e] += vJ[e];
    jk_joint_cJ(m, d, i, qd ? qd + adr : NULL, d->cJ + 6 * i);
    jk_cross_motion(c + 6 * i, vi, vJ);
    for (int e = 0; e < 6; e++) c[6 * i + e] += d->cJ[6 * i + e];
    const double *h = m->body_mcom + 3 * i, *I = m->body_inertia + 6 * i;
    jk_inertia_dense(IA + 36 * i, m->body_mass[i], h, I);
    jk_inertia_mul(Iv, m->body_mass[i], h, I, vi);
    jk_cross_force(pA + 6 * i, vi, Iv);
    if (fext)
      for (int e = 0; e < 6; e++) pA[6 * i + e] -= fext[6 * i + e];
  }

  /* pass 2: articulated inertias and bias forces, leaves to root */
  for (int i = nb - 1; i > 0; i--) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = d->S + 6 * adr, *IAi = IA + 36 * i;
    double *Ui = U + 6 * adr, *ui = u + adr, *Di = Dinv + 36 * i, D[36];
    for (int k = 0; k < nd; k++) {
      for (int e = 0; e < 6; e++) Ui[6 * k + e] = jk6_dot(IAi + 6 * e, S + 6 * k);
      ui[k] = (tau ? tau[adr + k] : 0) - jk6_dot(S + 6 * k, pA + 6 * i);
    }
    for (int k = 0; k < nd; k++)
      for (int l = 0; l < nd; l++) D[k * nd + l] = jk6_dot(S + 6 * k, Ui + 6 * l);
    if (nd && !spd_inverse(Di, D, nd))
      return jk_fail(d, JK_E_SINGULAR,
                     "articulated inertia of joint '%s' is not positive definite: the subtree "
                     "it moves has no inertia along its axis",
                     m->body_jntname[i]);
    if (p == 0) continue;
    /* Ia = IA - U D^-1 U^T, pa = pA + Ia c + U D^-1 u */
    double Ia[36], pa[6], UD[36] = {0}, Duk[6] = {0};
    memcpy(Ia, IAi, sizeof Ia);
    for (int e = 0; e < 6; e++)
      for (int l = 0; l < nd; l++)
        for (int k = 0; k < nd; k++) UD[6 * l + e] += Ui[6 * k + e] * Di[k * nd + l];
    for (int e = 0; e < 6; e++)
      for (int f = 0; f < 6; f++)
        for (int l = 0; l < nd; l++) Ia[6 * e + f] -= UD[6 * l + e] * Ui[6 * l + f];
    for (int l = 0; l < nd; l++)
      for (int k = 0; k < nd; k++) Duk[l] += Di[l * nd + k] * ui[k];
    for (int e = 0; e < 6; e++) {
      pa[e] = pA[6 * i + e] + jk6_dot(Ia + 6 * e, c + 6 * i);
      for (int l = 0; l < nd; l++) pa[e] += Ui[6 * l + e] * Duk[l];
    }
    double B[36], fp[6];
    congruence(B, Ia, d->Xrot + 9 * i, d->Xpos + 3 * i);
    for (int e = 0; e < 36; e++) IA[36 * p + e] += B[e];
    jkXT_force(fp, d->Xrot + 9 * i, d->Xpos + 3 * i, pa);
    for (int e = 0; e < 6; e++) pA[6 * p + e] += fp[e];
  }

  /* pass 3: accelerations, root to leaves (a_0 = -g) */
  double *a = d->a;
  a[0] = a[1] = a[2] = 0;
  a[3] = -m->gravity[0];
  a[4] = -m->gravity[1];
  a[5] = -m->gravity[2];
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = d->S + 6 * adr, *Ui = U + 6 * adr, *Di = Dinv + 36 * i;
    double ap[6], x[6];
    jkX_motion(ap, d->Xrot + 9 * i, d->Xpos + 3 * i, a + 6 * p);
    for (int e = 0; e < 6; e++) ap[e] += c[6 * i + e]; /* c_i read before a_i is written */
    for (int k = 0; k < nd; k++) x[k] = u[adr + k] - jk6_dot(Ui + 6 * k, ap);
    for (int k = 0; k < nd; k++) {
      double s = 0;
      for (int l = 0; l < nd; l++) s += Di[k * nd + l] * x[l];
      qdd[adr + k] = s;
    }
    for (int e = 0; e < 6; e++) {
      double s = ap[e];
      for (int k = 0; k < nd; k++) s += S[6 * k + e] * qdd[adr + k];
      a[6 * i + e] = s;
    }
  }
  return JK_OK;
}
