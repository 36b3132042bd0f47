/* Model building: links and mimic couplings recorded and checked
 * (jk_builder_*), then the model laid out in one allocation with the fixed
 * joints welded, every body's inertia checked and the mimic chains composed
 * (jk_builder_finish). The only place that allocates besides jk_data_create. */
#include <stdio.h>
#include <stdlib.h>

#include "core.h"

jk_link_def jk_default_link_def(void) {
  jk_link_def d;
  memset(&d, 0, sizeof d);
  d.parent = -1;
  d.joint_type = JK_JOINT_FIXED;
  d.joint_rot[0] = d.joint_rot[4] = d.joint_rot[8] = 1;
  d.axis[2] = 1;
  return d;
}

typedef struct {
  jk_link_def def; /* name pointers replaced by offsets into names */
  size_t name_off, jname_off;
} link_rec;

typedef struct {
  size_t joint_off, master_off; /* into names */
  double mult, offset;
} mimic_rec;

struct jk_builder {
  link_rec *links;
  int nlink, cap;
  mimic_rec *mimics;
  int nmimic, mimic_cap;
  char *names;
  size_t names_len, names_cap;
  double gravity[3];
  int repair_inertia;
  char *warnings; /* lines of the last finish, NUL-terminated */
  size_t warnings_len, warnings_cap;
  char error[256];
};

jk_builder *jk_builder_create(void) {
  jk_builder *b = calloc(1, sizeof *b);
  if (!b) return NULL;
  b->gravity[2] = -9.81;
  return b;
}

void jk_builder_destroy(jk_builder *b) {
  if (!b) return;
  free(b->links);
  free(b->mimics);
  free(b->names);
  free(b->warnings);
  free(b);
}

const char *jk_builder_error(const jk_builder *b) { return b ? b->error : "no builder"; }

const char *jk_builder_warnings(const jk_builder *b) { return b && b->warnings ? b->warnings : ""; }

/* appends one line to the warnings; an allocation failure drops the line
 * (the model is still right) */
static void bwarn(jk_builder *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void bwarn(jk_builder *b, const char *fmt, ...) {
  char line[1024];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  size_t len = strlen(line);
  if (b->warnings_len + len + 2 > b->warnings_cap) {
    size_t cap = 2 * (b->warnings_len + len + 2) + 256;
    char *p = realloc(b->warnings, cap);
    if (!p) return;
    b->warnings = p;
    b->warnings_cap = cap;
  }
  memcpy(b->warnings + b->warnings_len, line, len);
  b->warnings_len += len;
  b->warnings[b->warnings_len++] = '\n';
  b->warnings[b->warnings_len] = 0;
}

static int bfail(jk_builder *b, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int bfail(jk_builder *b, int code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(b->error, sizeof b->error, fmt, ap);
  va_end(ap);
  return code;
}

static const char *bname(const jk_builder *b, size_t off) { return b->names + off; }

static int push_name(jk_builder *b, const char *s, size_t *off) {
  size_t n = strlen(s) + 1;
  if (b->names_len + n > b->names_cap) {
    size_t cap = 2 * (b->names_len + n) + 64;
    char *p = realloc(b->names, cap);
    if (!p) return JK_E_NOMEM;
    b->names = p;
    b->names_cap = cap;
  }
  memcpy(b->names + b->names_len, s, n);
  *off = b->names_len;
  b->names_len += n;
  return JK_OK;
}

int jk_builder_set_gravity(jk_builder *b, const double g[3]) {
  if (!b || !g) return JK_E_ARG;
  if (!jk_vec_finite(g, 3)) return bfail(b, JK_E_NONFINITE, "gravity is not finite");
  memcpy(b->gravity, g, sizeof b->gravity);
  return JK_OK;
}

int jk_builder_set_repair_inertia(jk_builder *b, int repair) {
  if (!b) return JK_E_ARG;
  b->repair_inertia = repair != 0;
  return JK_OK;
}

int jk_builder_set_mimic(jk_builder *b, const char *joint, const char *master, double multiplier,
                         double offset) {
  if (!b) return JK_E_ARG;
  if (!joint || !*joint || !master || !*master)
    return bfail(b, JK_E_NAME, "mimic: empty joint or master name");
  if (!isfinite(multiplier) || !isfinite(offset))
    return bfail(b, JK_E_NONFINITE, "joint '%s': mimic multiplier %g or offset %g is not finite",
                 joint, multiplier, offset);
  if (!strcmp(joint, master)) return bfail(b, JK_E_JOINT, "joint '%s' mimics itself", joint);
  for (int i = 0; i < b->nmimic; i++)
    if (!strcmp(bname(b, b->mimics[i].joint_off), joint))
      return bfail(b, JK_E_NAME, "joint '%s' has two mimic definitions", joint);
  if (b->nmimic == b->mimic_cap) {
    int cap = 2 * b->mimic_cap + 4;
    mimic_rec *p = realloc(b->mimics, (size_t)cap * sizeof *p);
    if (!p) return bfail(b, JK_E_NOMEM, "out of memory");
    b->mimics = p;
    b->mimic_cap = cap;
  }
  mimic_rec *r = &b->mimics[b->nmimic];
  if (push_name(b, joint, &r->joint_off) || push_name(b, master, &r->master_off))
    return bfail(b, JK_E_NOMEM, "out of memory");
  r->mult = multiplier;
  r->offset = offset;
  b->nmimic++;
  return JK_OK;
}

/* exactly the identity (a rotation within rounding of it is not) */
static int is_identity(const double R[9]) {
  for (int k = 0; k < 9; k++)
    if (R[k] != (k % 4 == 0 ? 1.0 : 0.0)) return 0;
  return 1;
}

static int check_rotation(const double R[9]) {
  double RtR[9];
  jk33_mulT(RtR, R, R);
  for (int i = 0; i < 9; i++)
    if (fabs(RtR[i] - (i % 4 == 0 ? 1.0 : 0.0)) > 1e-9) return 0;
  double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
               R[2] * (R[3] * R[7] - R[4] * R[6]);
  return det > 0;
}

static const char *type_name(jk_joint_type t) {
  switch (t) {
    case JK_JOINT_FIXED: return "fixed";
    case JK_JOINT_REVOLUTE: return "revolute";
    case JK_JOINT_PRISMATIC: return "prismatic";
    case JK_JOINT_FLOATING: return "floating";
    case JK_JOINT_PLANAR: return "planar";
  }
  return "unknown";
}

int jk_builder_add_link(jk_builder *b, const jk_link_def *def) {
  if (!b) return JK_E_ARG;
  if (!def) return bfail(b, JK_E_ARG, "link definition is NULL");
  const char *ln = def->name;
  if (!ln || !*ln) return bfail(b, JK_E_NAME, "link %d has an empty name", b->nlink);
  for (int i = 0; i < b->nlink; i++)
    if (!strcmp(bname(b, b->links[i].name_off), ln))
      return bfail(b, JK_E_NAME, "link '%s' is defined twice", ln);

  /* topology: the root first, then children of earlier links */
  if (b->nlink == 0 && def->parent != -1)
    return bfail(b, JK_E_TOPOLOGY, "link '%s': the first link must be the root (parent -1)", ln);
  if (b->nlink > 0 && (def->parent < 0 || def->parent >= b->nlink))
    return bfail(b, JK_E_TOPOLOGY,
                 def->parent < 0 ? "link '%s': second root (parent -1); the tree has one root"
                                 : "link '%s': parent index %d is not an earlier link",
                 ln, def->parent);

  char jbuf[160];
  const char *jn = def->joint_name;
  if (!jn || !*jn) {
    if (def->parent >= 0) return bfail(b, JK_E_NAME, "link '%s': its joint has no name", ln);
    snprintf(jbuf, sizeof jbuf, "%s_root", ln);
    jn = jbuf;
  }
  for (int i = 0; i < b->nlink; i++)
    if (!strcmp(bname(b, b->links[i].jname_off), jn))
      return bfail(b, JK_E_NAME, "joint '%s' (of link '%s') is defined twice", jn, ln);

  jk_joint_type t = def->joint_type;
  if (t < JK_JOINT_FIXED || t > JK_JOINT_PLANAR)
    return bfail(b, JK_E_JOINT, "joint '%s': unknown joint type %d", jn, (int)t);
  if (def->parent < 0 && (t == JK_JOINT_REVOLUTE || t == JK_JOINT_PRISMATIC))
    return bfail(
        b, JK_E_JOINT,
        "joint '%s': the root attaches to the world by a fixed, floating or planar joint, not %s",
        jn, type_name(t));

  /* numbers */
  const struct {
    const char *what;
    const double *x;
    int n;
  } nums[] = {{"joint origin", def->joint_pos, 3},
              {"joint rotation", def->joint_rot, 9},
              {"axis", def->axis, 3},
              {"mass", &def->mass, 1},
              {"centre of mass", def->com, 3},
              {"inertia", def->inertia, 6}};
  for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++)
    if (!jk_vec_finite(nums[k].x, nums[k].n))
      return bfail(b, JK_E_NONFINITE, "link '%s' (joint '%s'): %s is not finite", ln, jn,
                   nums[k].what);
  if (!check_rotation(def->joint_rot))
    return bfail(b, JK_E_ROTATION, "joint '%s': origin rotation is not a proper orthonormal matrix",
                 jn);

  jk_link_def rec = *def;
  if (t == JK_JOINT_REVOLUTE || t == JK_JOINT_PRISMATIC || t == JK_JOINT_PLANAR) {
    double n = sqrt(jk3_dot(def->axis, def->axis));
    if (!(n > 1e-12))
      return bfail(b, JK_E_AXIS, "joint '%s': axis (%g %g %g) has zero length", jn, def->axis[0],
                   def->axis[1], def->axis[2]);
    for (int k = 0; k < 3; k++) rec.axis[k] = def->axis[k] / n;
  }

  /* a negative mass is wrong whatever it is welded to; the inertia is
   * checked per body in jk_builder_finish */
  if (def->mass < 0) return bfail(b, JK_E_MASS, "link '%s': negative mass %g kg", ln, def->mass);

  /* record */
  if (b->nlink == b->cap) {
    int cap = 2 * b->cap + 8;
    link_rec *p = realloc(b->links, (size_t)cap * sizeof *p);
    if (!p) return bfail(b, JK_E_NOMEM, "out of memory");
    b->links = p;
    b->cap = cap;
  }
  link_rec *r = &b->links[b->nlink];
  r->def = rec;
  r->def.name = r->def.joint_name = NULL;
  if (push_name(b, ln, &r->name_off) || push_name(b, jn, &r->jname_off))
    return bfail(b, JK_E_NOMEM, "out of memory");
  b->error[0] = 0;
  return b->nlink++;
}

/* ------------------------------------------------------------------ model */

static char *model_layout(jk_arena *a, jk_model *m, size_t names_len) {
  size_t nb = (size_t)m->nbody, nv = (size_t)m->nv, nl = (size_t)m->nlink;
  m->body_parent = jk_carve(a, nb * sizeof(int));
  m->body_jnttype = jk_carve(a, nb * sizeof(int));
  m->body_qadr = jk_carve(a, nb * sizeof(int));
  m->body_dofadr = jk_carve(a, nb * sizeof(int));
  m->body_nv = jk_carve(a, nb * sizeof(int));
  m->body_link = jk_carve(a, nb * sizeof(int));
  m->body_pos = jk_carve(a, nb * 3 * sizeof(double));
  m->body_rot = jk_carve(a, nb * 9 * sizeof(double));
  m->body_axis = jk_carve(a, nb * 3 * sizeof(double));
  m->body_axis_code = jk_carve(a, nb * sizeof(int));
  m->body_plane = jk_carve(a, nb * 6 * sizeof(double));
  m->body_mass = jk_carve(a, nb * sizeof(double));
  m->body_mcom = jk_carve(a, nb * 3 * sizeof(double));
  m->body_inertia = jk_carve(a, nb * 6 * sizeof(double));
  m->body_jntname = jk_carve(a, nb * sizeof(char *));
  m->body_mimic = jk_carve(a, nb * sizeof(int));
  m->body_mimic_mult = jk_carve(a, nb * sizeof(double));
  m->body_mimic_offset = jk_carve(a, nb * sizeof(double));
  m->dof_body = jk_carve(a, (nv ? nv : 1) * sizeof(int));
  m->dof_parent = jk_carve(a, (nv ? nv : 1) * sizeof(int));
  m->dof_chain = jk_carve(a, (nv ? nv : 1) * sizeof(int));
  m->link_body = jk_carve(a, nl * sizeof(int));
  m->link_pos = jk_carve(a, nl * 3 * sizeof(double));
  m->link_rot = jk_carve(a, nl * 9 * sizeof(double));
  m->link_name = jk_carve(a, nl * sizeof(char *));
  m->body_rotaxis = jk_carve(a, nb * sizeof(int));
  return jk_carve(a, names_len + 1); /* name pool */
}

/* compose placements: (R, p) = (R1, p1) o (R2, p2) */
static void compose(double R[9], double p[3], const double R1[9], const double p1[3],
                    const double R2[9], const double p2[3]) {
  double t[3];
  jk3_mul(t, R1, p2);
  jk33_mul(R, R1, R2);
  for (int k = 0; k < 3; k++) p[k] = p1[k] + t[k];
}

/* in-plane axes of a planar joint: u1 = projection of x (or y) on the plane */
static void plane_axes(double u[6], const double n[3]) {
  double e[3] = {1, 0, 0};
  if (fabs(n[0]) > 0.9) {
    e[0] = 0;
    e[1] = 1;
  }
  double d = jk3_dot(e, n);
  double u1[3] = {e[0] - d * n[0], e[1] - d * n[1], e[2] - d * n[2]};
  double l = sqrt(jk3_dot(u1, u1));
  for (int k = 0; k < 3; k++) u[k] = u1[k] / l;
  jk3_cross(u + 3, n, u);
}

/* "link 'a'" or "links 'a', 'b' (welded into one body)": the links of body
 * i, for messages (truncated past len) */
static void body_links(const jk_model *m, int i, char *buf, size_t len) {
  int n = 0;
  for (int l = 0; l < m->nlink; l++) n += m->link_body[l] == i;
  size_t used = (size_t)snprintf(buf, len, n == 1 ? "link " : "links ");
  int k = 0;
  for (int l = 0; l < m->nlink && used < len; l++)
    if (m->link_body[l] == i)
      used += (size_t)snprintf(buf + used, len - used, "%s'%s'", k++ ? ", " : "", m->link_name[l]);
  if (n > 1 && used < len) snprintf(buf + used, len - used, " (welded into one body)");
}

/* Physical validity of body i's composite (mass, h = m c, I about the body
 * origin), after welding: refuse what breaks the mathematics, warn about
 * the physically impossible, repair on request. */
static int check_body(jk_builder *b, jk_model *m, int i) {
  double mass = m->body_mass[i], *h = m->body_mcom + 3 * i, *I = m->body_inertia + 6 * i;
  char links[512];
  body_links(m, i, links, sizeof links);
  if (!isfinite(mass) || !jk_vec_finite(h, 3) || !jk_vec_finite(I, 6))
    return bfail(b, JK_E_NONFINITE, "%s: the composite mass or inertia overflows", links);
  /* about the centre of mass: I_c = I - m S(c), S(c) = |c|^2 1 - c c^T */
  double c[3] = {0, 0, 0}, Ic[6];
  if (mass > 0)
    for (int k = 0; k < 3; k++) c[k] = h[k] / mass;
  double cc = jk3_dot(c, c);
  const double S[6] = {cc - c[0] * c[0], cc - c[1] * c[1], cc - c[2] * c[2],
                       -c[0] * c[1],     -c[0] * c[2],     -c[1] * c[2]};
  for (int k = 0; k < 6; k++) Ic[k] = I[k] - mass * S[k];
  double ev[3];
  jk_sym_eig(ev, Ic);
  double tol = 1e-9 * (fabs(ev[0]) + fabs(ev[1]) + fabs(ev[2]));
  int psd = 1, triangle = 1;
  for (int k = 0; k < 3; k++) {
    psd &= ev[k] >= -tol;
    triangle &= ev[k] <= ev[(k + 1) % 3] + ev[(k + 2) % 3] + tol;
  }
  if (psd && triangle) return JK_OK;
  if (b->repair_inertia) {
    double mean = (ev[0] + ev[1] + ev[2]) / 3;
    if (!(mean > 0)) mean = 0;
    for (int k = 0; k < 6; k++) I[k] = (k < 3 ? mean : 0) + mass * S[k];
    bwarn(b,
          "%s: principal moments of inertia %g %g %g kg m^2 about the centre of mass %s; "
          "repaired to %g %g %g kg m^2 (repair_inertia)",
          links, ev[0], ev[1], ev[2],
          psd ? "break the triangle inequality" : "are not positive semi-definite", mean, mean,
          mean);
    return JK_OK;
  }
  if (!psd)
    return bfail(b, JK_E_INERTIA,
                 "%s: inertia about the centre of mass is not positive semi-definite (principal "
                 "moments %g %g %g kg m^2, tolerance %g); repair_inertia replaces it by the "
                 "isotropic inertia of the same trace",
                 links, ev[0], ev[1], ev[2], tol);
  bwarn(b,
        "%s: principal moments of inertia %g %g %g kg m^2 about the centre of mass break the "
        "triangle inequality (physically impossible; the dynamics stay well-defined)",
        links, ev[0], ev[1], ev[2]);
  return JK_OK;
}

/* the moving body of a one-dof joint named jn, or a JK_E code */
static int mimic_body(jk_builder *b, const jk_model *m, const char *jn, const char *role) {
  int i = jk_model_joint(m, jn);
  if (i < 0) {
    for (int l = 0; l < b->nlink; l++)
      if (!strcmp(bname(b, b->links[l].jname_off), jn))
        return bfail(b, JK_E_JOINT, "mimic: %s '%s' is a fixed joint", role, jn);
    return bfail(b, JK_E_NAME, "mimic: %s '%s' is not a joint of the model", role, jn);
  }
  int t = m->body_jnttype[i];
  if (t != JK_JOINT_REVOLUTE && t != JK_JOINT_PRISMATIC)
    return bfail(b, JK_E_JOINT, "mimic: %s '%s' is %s, not revolute or prismatic", role, jn,
                 type_name((jk_joint_type)t));
  return i;
}

/* body_mimic* from the builder's records, chains composed:
 * q_i = k_i (k_j q_m + o_j) + o_i; then the factor's sparsity */
static int resolve_mimics(jk_builder *b, jk_model *m) {
  for (int i = 0; i < m->nbody; i++) {
    m->body_mimic[i] = -1;
    m->body_mimic_mult[i] = 1;
  }
  for (int r = 0; r < b->nmimic; r++) {
    const mimic_rec *rec = &b->mimics[r];
    const char *jn = bname(b, rec->joint_off), *mn = bname(b, rec->master_off);
    int i = mimic_body(b, m, jn, "joint"), mb = i < 0 ? i : mimic_body(b, m, mn, "master");
    if (i < 0 || mb < 0) return i < 0 ? i : mb;
    m->body_mimic[i] = mb;
    m->body_mimic_mult[i] = rec->mult;
    m->body_mimic_offset[i] = rec->offset;
  }
  m->nmimic = b->nmimic;
  for (int pass = 0, changed = 1; changed; pass++) {
    if (pass > b->nmimic)
      return bfail(b, JK_E_JOINT, "mimic: the joints follow each other in a cycle");
    changed = 0;
    for (int i = 1; i < m->nbody; i++) {
      int j = m->body_mimic[i];
      if (j < 0 || m->body_mimic[j] < 0) continue;
      if (m->body_mimic[j] == i)
        return bfail(b, JK_E_JOINT, "mimic: joints '%s' and '%s' follow each other in a cycle",
                     m->body_jntname[i], m->body_jntname[j]);
      m->body_mimic_offset[i] += m->body_mimic_mult[i] * m->body_mimic_offset[j];
      m->body_mimic_mult[i] *= m->body_mimic_mult[j];
      m->body_mimic[i] = m->body_mimic[j];
      changed = 1;
    }
  }
  for (int k = 0, prev = -1; k < m->nv; k++) {
    if (!m->nmimic) {
      m->dof_chain[k] = m->dof_parent[k];
    } else if (m->body_mimic[m->dof_body[k]] >= 0) {
      m->dof_chain[k] = -1;
    } else {
      m->dof_chain[k] = prev;
      prev = k;
    }
  }
  return JK_OK;
}

jk_model *jk_builder_finish(jk_builder *b) {
  if (!b) return NULL;
  if (b->nlink == 0) {
    bfail(b, JK_E_TOPOLOGY, "the model has no links");
    return NULL;
  }
  const jk_link_def *root = &b->links[0].def;
  int world_extra = root->joint_type != JK_JOINT_FIXED; /* world body besides the root link */

  /* count bodies and coordinates */
  jk_model shape;
  memset(&shape, 0, sizeof shape);
  shape.nlink = b->nlink;
  shape.nbody = 1;
  for (int l = 0; l < b->nlink; l++) {
    jk_joint_type t = b->links[l].def.joint_type;
    if (t != JK_JOINT_FIXED) {
      shape.nbody++;
      shape.nq += jk_joint_nq(t);
      shape.nv += jk_joint_nv(t);
    }
  }
  jk_arena a = {NULL, 0};
  model_layout(&a, &shape, b->names_len);
  size_t head = (sizeof(jk_model) + 15) & ~(size_t)15;
  char *block = calloc(1, head + a.used + 16);
  if (!block) {
    bfail(b, JK_E_NOMEM, "out of memory");
    return NULL;
  }
  jk_model *m = (jk_model *)block;
  *m = shape;
  a.base = block + head;
  a.used = 0;
  char *pool = model_layout(&a, m, b->names_len);
  memcpy(pool, b->names, b->names_len);
  memcpy(m->gravity, b->gravity, sizeof m->gravity);

  /* body 0: the world (= root link if welded) */
  static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  static const double Z3[3] = {0, 0, 0};
  m->body_parent[0] = -1;
  m->body_jnttype[0] = JK_JOINT_FIXED;
  m->body_link[0] = world_extra ? -1 : 0;
  memcpy(m->body_rot, I3, sizeof I3);
  m->body_jntname[0] = pool + b->names_len; /* the empty string after the pool */
  *m->body_jntname[0] = 0;

  int nb = 1, qadr = 0, dofadr = 0;
  for (int l = 0; l < b->nlink; l++) {
    const link_rec *r = &b->links[l];
    const jk_link_def *def = &r->def;
    m->link_name[l] = pool + r->name_off;
    int pl = def->parent;
    /* placement of the joint frame in the parent body */
    double R[9], p[3];
    if (pl < 0) {
      memcpy(R, def->joint_rot, sizeof R);
      memcpy(p, def->joint_pos, sizeof p);
    } else {
      compose(R, p, m->link_rot + 9 * pl, m->link_pos + 3 * pl, def->joint_rot, def->joint_pos);
    }
    int body;
    if (def->joint_type == JK_JOINT_FIXED) {
      body = pl < 0 ? 0 : m->link_body[pl];
      memcpy(m->link_rot + 9 * l, R, sizeof R);
      memcpy(m->link_pos + 3 * l, p, sizeof p);
    } else {
      body = nb++;
      m->body_parent[body] = pl < 0 ? 0 : m->link_body[pl];
      m->body_jnttype[body] = def->joint_type;
      m->body_qadr[body] = qadr;
      m->body_dofadr[body] = dofadr;
      m->body_nv[body] = jk_joint_nv(def->joint_type);
      m->body_link[body] = l;
      memcpy(m->body_rot + 9 * body, R, sizeof R);
      memcpy(m->body_pos + 3 * body, p, sizeof p);
      memcpy(m->body_axis + 3 * body, def->axis, sizeof def->axis);
      /* a coordinate axis only if the others are exactly 0: an axis like
       * (1.3e-8, -1.0000003, 0) normalises to y = -1 exactly, and its 1.3e-8
       * must not be dropped */
      for (int k = 0; k < 3; k++)
        if (fabs(def->axis[k]) == 1 && def->axis[(k + 1) % 3] == 0 && def->axis[(k + 2) % 3] == 0)
          m->body_axis_code[body] = def->axis[k] > 0 ? k + 1 : -(k + 1);
      int code = m->body_axis_code[body];
      if (def->joint_type == JK_JOINT_REVOLUTE && code && is_identity(R))
        m->body_rotaxis[body] = code > 0 ? code : -code;
      if (def->joint_type == JK_JOINT_PLANAR) plane_axes(m->body_plane + 6 * body, def->axis);
      m->body_jntname[body] = pool + r->jname_off;
      /* the nearest ancestor coordinate for the sparse factorisation */
      int anc = m->body_parent[body];
      while (anc > 0 && m->body_nv[anc] == 0) anc = m->body_parent[anc];
      int prev = anc > 0 ? m->body_dofadr[anc] + m->body_nv[anc] - 1 : -1;
      for (int k = 0; k < m->body_nv[body]; k++) {
        m->dof_body[dofadr + k] = body;
        m->dof_parent[dofadr + k] = k == 0 ? prev : dofadr + k - 1;
      }
      qadr += jk_joint_nq(def->joint_type);
      dofadr += m->body_nv[body];
      memcpy(m->link_rot + 9 * l, I3, sizeof I3);
      memcpy(m->link_pos + 3 * l, Z3, sizeof Z3);
    }
    m->link_body[l] = body;

    /* fold the link's inertia into its body */
    double h[3] = {def->mass * def->com[0], def->mass * def->com[1], def->mass * def->com[2]};
    double Io[6];
    memcpy(Io, def->inertia, sizeof Io);
    /* about the link origin: I_c + m S(c), S(c) = |c|^2 1 - c c^T */
    const double *c = def->com;
    double mm = def->mass, cc = jk3_dot(c, c);
    Io[0] += mm * (cc - c[0] * c[0]);
    Io[1] += mm * (cc - c[1] * c[1]);
    Io[2] += mm * (cc - c[2] * c[2]);
    Io[3] -= mm * c[0] * c[1];
    Io[4] -= mm * c[0] * c[2];
    Io[5] -= mm * c[1] * c[2];
    double hb[3], Ib[6];
    jk_inertia_to_parent(hb, Ib, mm, h, Io, m->link_rot + 9 * l, m->link_pos + 3 * l);
    m->body_mass[body] += mm;
    for (int k = 0; k < 3; k++) m->body_mcom[3 * body + k] += hb[k];
    for (int k = 0; k < 6; k++) m->body_inertia[6 * body + k] += Ib[k];
  }

  /* per body after welding; body 0 is the world: nothing of it moves */
  b->warnings_len = 0;
  if (b->warnings) b->warnings[0] = 0;
  int rc = JK_OK;
  for (int i = 1; i < m->nbody && rc == JK_OK; i++) rc = check_body(b, m, i);
  if (rc == JK_OK) rc = resolve_mimics(b, m);
  if (rc != JK_OK) {
    free(m);
    return NULL;
  }
  b->error[0] = 0;
  return m;
}
