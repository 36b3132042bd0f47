/* Articulated body algorithm (RBDA Table 7.1) for joints of 1 to 6 dofs,
 * in world coordinates (RBDA sec. 7.3): articulated inertias of children
 * then add to their parent's without a coordinate transform, which is what
 * makes this cheaper than the body-coordinate form. Positions stay within a
 * few metres of the world origin in this package's use, so the loss of
 * precision of world-frame inertias is negligible (checked against RNEA and
 * KDL to 1e-9 relative in the tests). */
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

static int singular(const jk_model *m, jk_data *d, int i) {
  return jk_fail(d, JK_E_SINGULAR,
                 "articulated inertia of joint '%s' is not positive definite: the subtree "
                 "it moves has no inertia along its axis",
                 m->body_jntname[i]);
}

int jk_aba(const jk_model *m, jk_data *d, const double *q, const double *qd,
           const double *tau, const double *fext, double *qdd) {
  if (!m || !d) return JK_E_ARG;
  if (!qdd) return jk_fail(d, JK_E_ARG, "output array is NULL");
  int rc = jk_kinematics(m, d, q);
  if (!rc && qd) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (!rc && tau) rc = jk_check_finite(d, "tau", tau, m->nv);
  if (!rc && fext) rc = jk_check_fext(m, d, fext);
  if (rc) return rc;

  int nb = m->nbody, nv = m->nv;
  double *IA = jk_scratch_aba(m, d);   /* (nbody x 36) articulated inertias */
  double *pA = IA + 36 * nb;           /* (nbody x 6) bias forces */
  double *Dinv = pA + 6 * nb;          /* (nbody x 36) (S^T IA S)^-1 */
  double *U = Dinv + 36 * nb;          /* (nv x 6) IA S */
  double *u = U + 6 * nv;              /* (nv) tau - S^T pA */
  double *Sw = u + nv;                 /* (nv x 6) motion subspace */
  double *V = d->v, *A = d->a;         /* world velocities, accelerations */
  double *c = d->f;                    /* (nbody x 6) velocity-product accelerations */

  /* pass 1: velocities, velocity-product accelerations, bias forces */
  memset(V, 0, 6 * sizeof(double));
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *R = d->xrot + 9 * i, *o = d->xpos + 3 * i;
    double *Vi = V + 6 * i, *ci = c + 6 * i, vJ[6] = {0}, Iv[6], h[3], I[6], cJ[6], cJw[6];
    for (int k = 0; k < nd; k++) {
      double *s = Sw + 6 * (adr + k);
      jk_motion_to_world(s, R, o, d->S + 6 * (adr + k));
      if (qd)
        for (int e = 0; e < 6; e++) vJ[e] += s[e] * qd[adr + k];
    }
    for (int e = 0; e < 6; e++) Vi[e] = V[6 * p + e] + vJ[e];
    /* dS/dt = V x S (+ the body-frame rate of S for planar joints) */
    jk_cross_motion(ci, Vi, vJ);
    if (qd && m->body_jnttype[i] == JK_JOINT_PLANAR) {
      jk_joint_cJ(m, d, i, qd + adr, cJ);
      jk_motion_to_world(cJw, R, o, cJ);
      for (int e = 0; e < 6; e++) ci[e] += cJw[e];
    }
    double mass = m->body_mass[i];
    jk_inertia_to_parent(h, I, mass, m->body_mcom + 3 * i, m->body_inertia + 6 * i, R, o);
    jk_inertia_dense(IA + 36 * i, mass, h, I);
    jk_inertia_mul(Iv, mass, h, I, Vi);
    jk_cross_force(pA + 6 * i, Vi, Iv);
    if (fext) {
      double fw[6];
      jk_force_to_world(fw, R, o, fext + 6 * i);
      for (int e = 0; e < 6; e++) pA[6 * i + e] -= fw[e];
    }
  }

  /* pass 2: articulated inertias and bias forces, leaves to root */
  for (int i = nb - 1; i > 0; i--) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = Sw + 6 * adr;
    double *IAi = IA + 36 * i, *pAi = pA + 6 * i, *Ui = U + 6 * adr, *ui = u + adr;
    double *Di = Dinv + 36 * i, *IAp = IA + 36 * p, *pAp = pA + 6 * p;
    if (nd == 1) {
      /* one dof, unrolled: D is a scalar; locals so that the compiler need
       * not reload them after every store into the parent's rows */
      double Uv[6], ci[6], s[6];
      memcpy(s, S, sizeof s);
      memcpy(ci, c + 6 * i, sizeof ci);
      for (int e = 0; e < 6; e++) Uv[e] = jk6_dot(IAi + 6 * e, s);
      double D = jk6_dot(s, Uv);
      if (!(D > 0)) return singular(m, d, i);
      double Dinv1 = 1 / D, uk = (tau ? tau[adr] : 0) - jk6_dot(s, pAi);
      Di[0] = Dinv1;
      ui[0] = uk;
      memcpy(Ui, Uv, sizeof Uv);
      if (p == 0) continue;
      /* IA_p += IA - U U^T / D and, with Ia c = IA c - U (U.c) / D,
       * pA_p += pA + IA c + U (u - U.c) / D, in one pass over IA */
      double k = (uk - jk6_dot(Uv, ci)) * Dinv1, rowc[6], Ia[36];
      for (int e = 0; e < 6; e++) {
        double Ue = Uv[e] * Dinv1;
        rowc[e] = pAi[e] + jk6_dot(IAi + 6 * e, ci) + Uv[e] * k;
        for (int f = 0; f < 6; f++) Ia[6 * e + f] = IAi[6 * e + f] - Ue * Uv[f];
      }
      for (int e = 0; e < 6; e++) pAp[e] += rowc[e];
      for (int e = 0; e < 36; e++) IAp[e] += Ia[e];
      continue;
    }
    double D[36];
    for (int k = 0; k < nd; k++) {
      for (int e = 0; e < 6; e++) Ui[6 * k + e] = jk6_dot(IAi + 6 * e, S + 6 * k);
      ui[k] = (tau ? tau[adr + k] : 0) - jk6_dot(S + 6 * k, pAi);
    }
    for (int k = 0; k < nd; k++)
      for (int l = 0; l < nd; l++) D[k * nd + l] = jk6_dot(S + 6 * k, Ui + 6 * l);
    if (!spd_inverse(Di, D, nd)) return singular(m, d, i);
    if (p == 0) continue;
    double UD[36] = {0}, Duk[6] = {0};
    for (int e = 0; e < 6; e++)
      for (int l = 0; l < nd; l++)
        for (int k = 0; k < nd; k++) UD[6 * l + e] += Ui[6 * k + e] * Di[k * nd + l];
    for (int e = 0; e < 6; e++)
      for (int f = 0; f < 6; f++)
        for (int l = 0; l < nd; l++) IAi[6 * e + f] -= UD[6 * l + e] * Ui[6 * l + f];
    for (int l = 0; l < nd; l++)
      for (int k = 0; k < nd; k++) Duk[l] += Di[l * nd + k] * ui[k];
    for (int e = 0; e < 6; e++) {
      double s = pAi[e] + jk6_dot(IAi + 6 * e, c + 6 * i);
      for (int l = 0; l < nd; l++) s += Ui[6 * l + e] * Duk[l];
      pAp[e] += s;
    }
    for (int e = 0; e < 36; e++) IAp[e] += IAi[e];
  }

  /* pass 3: accelerations, root to leaves (A_0 = -g) */
  A[0] = A[1] = A[2] = 0;
  A[3] = -m->gravity[0];
  A[4] = -m->gravity[1];
  A[5] = -m->gravity[2];
  for (int i = 1; i < nb; i++) {
    int p = m->body_parent[i], nd = m->body_nv[i], adr = m->body_dofadr[i];
    const double *S = Sw + 6 * adr, *Ui = U + 6 * adr, *Di = Dinv + 36 * i;
    double *Ai = A + 6 * i, x[6];
    for (int e = 0; e < 6; e++) Ai[e] = A[6 * p + e] + c[6 * i + e];
    for (int k = 0; k < nd; k++) x[k] = u[adr + k] - jk6_dot(Ui + 6 * k, Ai);
    for (int k = 0; k < nd; k++) {
      double s = 0;
      for (int l = 0; l < nd; l++) s += Di[k * nd + l] * x[l];
      qdd[adr + k] = s;
    }
    for (int k = 0; k < nd; k++)
      for (int e = 0; e < 6; e++) Ai[e] += S[6 * k + e] * qdd[adr + k];
  }
  return JK_OK;
}
