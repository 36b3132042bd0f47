/* Mimic joints: followers' coordinates from their masters, and efforts
 * folded onto the independent coordinates by virtual work. */
#include "core.h"
#include "jk/dynamics.h"

void jk_mimic_q(const jk_model *m, double *q) {
  for (int i = 1; i < m->nbody && m->nmimic; i++) {
    int j = m->body_mimic[i];
    if (j >= 0)
      q[m->body_qadr[i]] = m->body_mimic_mult[i] * q[m->body_qadr[j]] + m->body_mimic_offset[i];
  }
}

void jk_mimic_v(const jk_model *m, double *v) {
  for (int i = 1; i < m->nbody && m->nmimic; i++) {
    int j = m->body_mimic[i];
    if (j >= 0) v[m->body_dofadr[i]] = m->body_mimic_mult[i] * v[m->body_dofadr[j]];
  }
}

void jk_mimic_fold(const jk_model *m, double *tau) {
  for (int i = 1; i < m->nbody && m->nmimic; i++) {
    int j = m->body_mimic[i];
    if (j >= 0) tau[m->body_dofadr[j]] += m->body_mimic_mult[i] * tau[m->body_dofadr[i]];
  }
}
