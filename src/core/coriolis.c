/* Christoffel-consistent Coriolis matrix (Echeandia & Wensing 2021,
 * "Numerical methods to compute the Coriolis matrix and Christoffel symbols
 * for rigid-body systems", J. Comput. Nonlinear Dyn. 16(9)):
 *   C = sum_i J_i^T (I_i dJ_i/dt + B_i J_i),
 *   B_i s = 1/2 [V_i x* (I_i s) + s x* (I_i V_i) - I_i (V_i x s)],
 * everything in world coordinates, so that C qd = C(q, qd) and
 * dM/dt - 2C is skew-symmetric. */
#include "core.h"
#include "jk/dynamics.h"

int jk_coriolis_matrix(const jk_model *m, jk_data *d, const double *q, const double *qd,
                       double *Cm) {
  if (!m || !d) return JK_E_ARG;
  if ((!qd || !Cm) && m->nv) return jk_fail(d, JK_E_ARG, "qd and Cm must not be NULL");
  int rc = jk_kinematics(m, d, q);
  if (!rc) rc = jk_check_finite(d, "qd", qd, m->nv);
  if (rc) return rc;
  int nb = m->nbody, nv = m->nv;
  size_t mark = jk_stack_mark(d), NB = (size_t)nb, NV = (size_t)nv;
  double *Sw = jk_stack_alloc(d, 6 * NV);  /* (nv x 6) S in world coords */
  double *Sdw = jk_stack_alloc(d, 6 * NV); /* (nv x 6) its time derivative */
  double *F = jk_stack_alloc(d, 6 * NV);   /* (nv x 6) per-column forces of one body */
  double *Vw = jk_stack_alloc(d, 6 * NB);  /* (nbody x 6) world velocities */
  double *Iw = jk_stack_alloc(d, 10 * NB); /* (nbody x 10) world inertias m, h, I */
  memset(Vw, 0, 6 * sizeof(double));
  if (nv) memset(Cm, 0, (size_t)nv * (size_t)nv * sizeof(double)); /* Cm NULL when empty */

  /* velocities in the world, S and dS/dt = V x S + X dS/dt|body */
  for (int i = 1; i < nb; i++) {
    int adr = m->body_dofadr[i], nd = m->body_nv[i];
    const double *R = d->xrot + 9 * i, *p = d->xpos + 3 * i;
    double *V = Vw + 6 * i, cJw[6];
    memcpy(V, Vw + 6 * m->body_parent[i], 6 * sizeof(double));
    jk_body_world_S(m, d, i, R, p, Sw + 6 * adr);
    for (int k = 0; k < nd; k++)
      for (int e = 0; e < 6; e++) V[e] += Sw[6 * (adr + k) + e] * qd[adr + k];
    for (int k = 0; k < nd; k++) jk_cross_motion(Sdw + 6 * (adr + k), V, Sw + 6 * (adr + k));
    if (m->body_jnttype[i] == JK_JOINT_PLANAR) {
      /* dS/dt in body coords of the in-plane columns: -theta_dot a x S_lin */
      const double *a = m->body_axis + 3 * i;
      for (int k = 0; k < 2; k++) {
        double c[3], w[3] = {a[0] * qd[adr + 2], a[1] * qd[adr + 2], a[2] * qd[adr + 2]};
        jk3_cross(c, w, d->S + 6 * (adr + k) + 3);
        double sd[6] = {0, 0, 0, -c[0], -c[1], -c[2]};
        jk_motion_to_world(cJw, R, p, sd);
        for (int e = 0; e < 6; e++) Sdw[6 * (adr + k) + e] += cJw[e];
      }
    }
    double *Ii = Iw + 10 * i;
    Ii[0] = m->body_mass[i];
    jk_inertia_to_parent(Ii + 1, Ii + 4, Ii[0], m->body_mcom + 3 * i, m->body_inertia + 6 * i, R,
                         p);
  }

  /* accumulate body by body over the coordinates on its path to the root */
  for (int i = 1; i < nb; i++) {
    const double *Ii = Iw + 10 * i, *V = Vw + 6 * i;
    double IV[6];
    jk_inertia_mul(IV, Ii[0], Ii + 1, Ii + 4, V);
    for (int j = i; j > 0; j = m->body_parent[j])
      for (int k = m->body_dofadr[j]; k < m->body_dofadr[j] + m->body_nv[j]; k++) {
        const double *s = Sw + 6 * k;
        double Is[6], Isd[6], t1[6], t2[6], vs[6], Ivs[6], *Fk = F + 6 * k;
        jk_inertia_mul(Is, Ii[0], Ii + 1, Ii + 4, s);
        jk_inertia_mul(Isd, Ii[0], Ii + 1, Ii + 4, Sdw + 6 * k);
        jk_cross_force(t1, V, Is);
        jk_cross_force(t2, s, IV);
        jk_cross_motion(vs, V, s);
        jk_inertia_mul(Ivs, Ii[0], Ii + 1, Ii + 4, vs);
        for (int e = 0; e < 6; e++) Fk[e] = Isd[e] + 0.5 * (t1[e] + t2[e] - Ivs[e]);
      }
    for (int j = i; j > 0; j = m->body_parent[j])
      for (int r = m->body_dofadr[j]; r < m->body_dofadr[j] + m->body_nv[j]; r++)
        for (int jj = i; jj > 0; jj = m->body_parent[jj])
          for (int k = m->body_dofadr[jj]; k < m->body_dofadr[jj] + m->body_nv[jj]; k++)
            Cm[r * nv + k] += jk6_dot(Sw + 6 * r, F + 6 * k);
  }
  jk_stack_free(d, mark);
  return JK_OK;
}
