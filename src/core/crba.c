/* Composite rigid body algorithm and the sparse L^T L factorisation of M. */
#include "core.h"
#include "jk/dynamics.h"

int jk_crba(const jk_model *m, jk_data *d, const double *q) {
  if (!m || !d) return JK_E_ARG;
  int rc = jk_joint_kinematics(m, d, q);
  if (rc) return rc;
  jk_crba_pass(m, d);
  return JK_OK;
}

/* F = Ic S for S = [sg e_k; 0]: sg times [column k of I; e_k x h] */
static inline void inertia_axis(double F[6], const double *c, int k, double sg) {
  static const int col[3][3] = {{4, 7, 8}, {7, 5, 9}, {8, 9, 6}}; /* c + 4 = xx yy zz xy xz yz */
  const double *h = c + 1;
  int i1 = jk_axis_next[k], i2 = jk_axis_next[k + 1];
  for (int e = 0; e < 3; e++) F[e] = sg * c[col[k][e]];
  F[3 + k] = 0;
  F[3 + i1] = -sg * h[i2];
  F[3 + i2] = sg * h[i1];
}

/* F = Ic S_k: column k of body i's joint times its composite inertia c */
static JK_INLINE void column_force(const jk_model *m, const jk_data *d, int i, int k,
                                   const double *c, double F[6]) {
  int code = m->body_jnttype[i] == JK_JOINT_REVOLUTE ? m->body_axis_code[i] : 0;
  double sg = code > 0 ? 1.0 : -1.0;
  switch (code > 0 ? code : -code) {
    case 1: inertia_axis(F, c, 0, sg); break;
    case 2: inertia_axis(F, c, 1, sg); break;
    case 3: inertia_axis(F, c, 2, sg); break;
    default: jk_inertia_mul(F, c[0], c + 1, c + 4, d->S + 6 * (m->body_dofadr[i] + k));
  }
}

/* M's entries (row, dofs of body j) = S_j . F, and their mirror images */
static JK_INLINE void project(const jk_model *m, jk_data *d, int j, int row, const double F[6]) {
  int nv = m->nv, adr = m->body_dofadr[j];
  if (m->body_nv[j] == 1) {
    d->M[row * nv + adr] = d->M[adr * nv + row] = jk_S_dot(m, d, j, 0, F);
    return;
  }
  for (int k = 0; k < m->body_nv[j]; k++)
    d->M[row * nv + adr + k] = d->M[(adr + k) * nv + row] = jk_S_dot(m, d, j, k, F);
}

/* the n forces F (n = 1 or 2 once inlined) from body j's coordinates to its
 * parent's; k as for jk_rot_apply */
static JK_INLINE void forces_to_parent_k(const double *E, int k, const double *r, int n,
                                         double F[][6]) {
  for (int c = 0; c < n; c++) {
    double Ft[6];
    jkXT_force_k(Ft, E, k, r, F[c]);
    memcpy(F[c], Ft, sizeof Ft);
  }
}

/* one step of the walk of n columns of M (rows row[c]), as forces F[c] in
 * body j's coordinates: to j's parent, and projected on its joint */
static JK_INLINE void walk_step(const jk_model *m, jk_data *d, int j, int n, double F[][6],
                                const int row[]) {
  const double *E = d->Xrot + 9 * j, *r = d->Xpos + 3 * j;
  switch (m->body_rotaxis[j]) {
    case 1: forces_to_parent_k(E, 0, r, n, F); break;
    case 2: forces_to_parent_k(E, 1, r, n, F); break;
    case 3: forces_to_parent_k(E, 2, r, n, F); break;
    default: forces_to_parent_k(E, -1, r, n, F); break;
  }
  for (int c = 0; c < n; c++) project(m, d, m->body_parent[j], row[c], F[c]);
}

/* the walk from body j to the root, projecting on every joint on the way.
 * Two columns walk one path together: two independent chains of
 * transforms, one dispatch per step */
static JK_INLINE void walk(const jk_model *m, jk_data *d, int j, int n, double F[][6],
                           const int row[]) {
  for (; m->body_parent[j] > 0; j = m->body_parent[j]) walk_step(m, d, j, n, F, row);
}

/* Ic_parent += X^T Ic X, with the child pose R = E^T, r in the parent */
static JK_INLINE void composite_to_parent(const jk_model *m, const jk_data *d, double *Ic, int i) {
  const double *c = Ic + 10 * i;
  double h[3], I[6], *cp = Ic + 10 * m->body_parent[i];
  jk_body_inertia_to_parent(m, d, i, h, I, c[0], c + 1, c + 4);
  cp[0] += c[0];
  for (int e = 0; e < 3; e++) cp[1 + e] += h[e];
  for (int e = 0; e < 6; e++) cp[4 + e] += I[e];
}

JK_CLONES void jk_crba_pass(const jk_model *m, jk_data *d) {
  int nb = m->nbody, nv = m->nv;
  /* composite inertias (m, h, I) per body, in body coords: 10 per body */
  size_t mark = jk_stack_mark(d);
  double *Ic = jk_stack_alloc(d, 10 * (size_t)nb);
  for (int i = 0; i < nb; i++) {
    double *c = Ic + 10 * i;
    c[0] = m->body_mass[i];
    memcpy(c + 1, m->body_mcom + 3 * i, 3 * sizeof(double));
    memcpy(c + 4, m->body_inertia + 6 * i, 6 * sizeof(double));
  }
  /* only the entries of coordinates on one path to the root are written;
   * the others stay the zeros of jk_data_create (clearing all nv^2 took
   * 5 % of humanoid30's call) */
  for (int i = nb - 1; i > 0; i--) {
    int p = m->body_parent[i], adr = m->body_dofadr[i];
    /* each composite inertia goes to the parent before the walks below,
     * which do not need it, so that their chain to the root runs beside
     * them */
    if (p > 0) composite_to_parent(m, d, Ic, i);
    if (p > 0 && p == i - 1 && m->body_nv[i] == 1 && m->body_nv[p] == 1) {
      /* a one-dof body on a one-dof parent i - 1, whose composite inertia
       * is now complete (its children are i and above): i's column takes
       * its first step, then both columns walk from p together */
      double F[2][6];
      int row[2] = {adr, m->body_dofadr[p]};
      column_force(m, d, i, 0, Ic + 10 * i, F[0]);
      project(m, d, i, row[0], F[0]);
      walk_step(m, d, i, 1, F, row);
      if (m->body_parent[p] > 0) composite_to_parent(m, d, Ic, p);
      column_force(m, d, p, 0, Ic + 10 * p, F[1]);
      project(m, d, p, row[1], F[1]);
      walk(m, d, p, 2, F, row);
      i--;
      continue;
    }
    for (int k = 0; k < m->body_nv[i]; k++) {
      /* F = Ic S_k, then walk it to the root, projecting on every joint */
      double F[1][6];
      int row = adr + k;
      column_force(m, d, i, k, Ic + 10 * i, F[0]);
      for (int kk = 0; kk <= k; kk++)
        d->M[row * nv + adr + kk] = d->M[(adr + kk) * nv + row] = jk_S_dot(m, d, i, kk, F[0]);
      walk(m, d, i, 1, F, &row);
    }
  }
  jk_stack_free(d, mark);
}

/* G^T M G into the independent rows and columns of L (followers' rows and
 * columns folded into their masters'; the followers' own are left over) */
static void fold_mass_matrix(const jk_model *m, double *L) {
  int nv = m->nv;
  for (int i = 1; i < m->nbody; i++) {
    int j = m->body_mimic[i];
    if (j < 0) continue;
    int r = m->body_dofadr[i], a = m->body_dofadr[j];
    double k = m->body_mimic_mult[i];
    for (int c = 0; c < nv; c++) L[a * nv + c] += k * L[r * nv + c];
  }
  for (int i = 1; i < m->nbody; i++) {
    int j = m->body_mimic[i];
    if (j < 0) continue;
    int r = m->body_dofadr[i], a = m->body_dofadr[j];
    double k = m->body_mimic_mult[i];
    for (int c = 0; c < nv; c++) L[c * nv + a] += k * L[c * nv + r];
  }
}

int jk_factor(const jk_model *m, jk_data *d) {
  if (!m || !d) return JK_E_ARG;
  int nv = m->nv;
  /* the tree's sparsity, or dense over the independent coordinates */
  const int *lambda = m->dof_chain;
  double *L = d->L;
  memcpy(L, d->M, (size_t)nv * (size_t)nv * sizeof(double));
  if (m->nmimic) fold_mass_matrix(m, L);
  /* RBDA Table 6.3: only entries (k, ancestors of k) are non-zero */
  for (int k = nv - 1; k >= 0; k--) {
    if (m->nmimic && m->body_mimic[m->dof_body[k]] >= 0) continue; /* follower */
    double dk = L[k * nv + k];
    if (!(dk > 0) || !isfinite(dk)) {
      int b = m->dof_body[k];
      return jk_fail(d, JK_E_SINGULAR,
                     "mass matrix is not positive definite at coordinate %d (joint '%s'): "
                     "the subtree moved by it has no inertia about its axis",
                     k, m->body_jntname[b]);
    }
    dk = sqrt(dk);
    L[k * nv + k] = dk;
    for (int i = lambda[k]; i >= 0; i = lambda[i]) L[k * nv + i] /= dk;
    for (int i = lambda[k]; i >= 0; i = lambda[i])
      for (int j = i; j >= 0; j = lambda[j]) L[i * nv + j] -= L[k * nv + i] * L[k * nv + j];
  }
  return JK_OK;
}

void jk_solve(const jk_model *m, const jk_data *d, double *x) {
  int nv = m->nv;
  const int *lambda = m->dof_chain;
  const double *L = d->L;
  int mimic = m->nmimic != 0;
  if (mimic) jk_mimic_fold(m, x); /* G^T x */
  /* M = L^T L: solve L^T y = x, then L x = y (RBDA Table 6.4) */
  for (int k = nv - 1; k >= 0; k--) {
    if (mimic && m->body_mimic[m->dof_body[k]] >= 0) continue;
    x[k] /= L[k * nv + k];
    for (int i = lambda[k]; i >= 0; i = lambda[i]) x[i] -= L[k * nv + i] * x[k];
  }
  for (int k = 0; k < nv; k++) {
    if (mimic && m->body_mimic[m->dof_body[k]] >= 0) continue;
    for (int i = lambda[k]; i >= 0; i = lambda[i]) x[k] -= L[k * nv + i] * x[i];
    x[k] /= L[k * nv + k];
  }
  if (mimic) jk_mimic_v(m, x); /* G y */
}
