/* The built model: sizes of joint types, gravity, names and lookups. */
#include <stdio.h>
#include <stdlib.h>

#include "core.h"

int jk_joint_nq(jk_joint_type t) {
  switch (t) {
    case JK_JOINT_REVOLUTE:
    case JK_JOINT_PRISMATIC: return 1;
    case JK_JOINT_FLOATING: return 7;
    case JK_JOINT_PLANAR: return 3;
    default: return 0;
  }
}

int jk_joint_nv(jk_joint_type t) {
  switch (t) {
    case JK_JOINT_REVOLUTE:
    case JK_JOINT_PRISMATIC: return 1;
    case JK_JOINT_FLOATING: return 6;
    case JK_JOINT_PLANAR: return 3;
    default: return 0;
  }
}

void jk_model_destroy(jk_model *m) { free(m); }

int jk_model_set_gravity(jk_model *m, const double g[3]) {
  if (!m || !g) return JK_E_ARG;
  if (!jk_vec_finite(g, 3)) return JK_E_NONFINITE;
  memcpy(m->gravity, g, sizeof m->gravity);
  return JK_OK;
}

int jk_model_link(const jk_model *m, const char *name) {
  if (!m || !name) return -1;
  for (int l = 0; l < m->nlink; l++)
    if (!strcmp(m->link_name[l], name)) return l;
  return -1;
}

int jk_model_joint(const jk_model *m, const char *name) {
  if (!m || !name || !*name) return -1;
  for (int i = 1; i < m->nbody; i++)
    if (!strcmp(m->body_jntname[i], name)) return i;
  return -1;
}

static int coord_name(const jk_model *m, int k, int position, char *buf, size_t len) {
  static const char *planar[] = {"x", "y", "theta"};
  static const char *floating_q[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  static const char *floating_v[] = {"wx", "wy", "wz", "vx", "vy", "vz"};
  if (!m || !buf || len == 0) return JK_E_ARG;
  if (k < 0 || k >= (position ? m->nq : m->nv)) return JK_E_ARG;
  int body = 1;
  while (body + 1 < m->nbody && (position ? m->body_qadr[body + 1] : m->body_dofadr[body + 1]) <= k)
    body++;
  while (body < m->nbody && m->body_nv[body] == 0) body++;
  int j = k - (position ? m->body_qadr[body] : m->body_dofadr[body]);
  const char *jn = m->body_jntname[body];
  int n;
  switch (m->body_jnttype[body]) {
    case JK_JOINT_PLANAR: n = snprintf(buf, len, "%s/%s", jn, planar[j]); break;
    case JK_JOINT_FLOATING:
      n = snprintf(buf, len, "%s/%s", jn, position ? floating_q[j] : floating_v[j]);
      break;
    default: n = snprintf(buf, len, "%s", jn); break;
  }
  return n < 0 || (size_t)n >= len ? JK_E_SIZE : JK_OK;
}

int jk_model_dof_name(const jk_model *m, int k, char *buf, size_t len) {
  return coord_name(m, k, 0, buf, len);
}

int jk_model_q_name(const jk_model *m, int k, char *buf, size_t len) {
  return coord_name(m, k, 1, buf, len);
}

void jk_model_neutral(const jk_model *m, double *q) {
  if (m->nq == 0) return; /* q may then be NULL (an empty vector's data()) */
  memset(q, 0, (size_t)m->nq * sizeof(double));
  for (int i = 1; i < m->nbody; i++)
    if (m->body_jnttype[i] == JK_JOINT_FLOATING) q[m->body_qadr[i] + 6] = 1;
}
