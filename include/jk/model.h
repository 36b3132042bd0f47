/* joint_kinetics C core: model, data and error codes.
 *
 * Conventions (stated once, used everywhere):
 * - SI units: m, kg, s, rad, N, N*m, W.
 * - Spatial vectors are 6-vectors [angular; linear]. A motion vector is
 *   [omega; v] (v = velocity of the point at the frame origin); a force vector
 *   is [n; f] (n = moment about the frame origin).
 * - Rotation matrices are row-major 3x3 (double[9]). A body's rotation R and
 *   position p in its parent map child coordinates to parent coordinates:
 *   x_parent = R x_child + p.
 * - Body 0 is the world: the URDF root link when the base is fixed. Bodies are
 *   stored in topological order (body_parent[i] < i). Body i > 0 is moved by
 *   exactly one joint, "joint i", from body_parent[i]; fixed joints do not make
 *   bodies: their links are welded into the parent body and kept as frames.
 * - A joint effort is what the parent applies to the child along/about the
 *   joint axis (URDF sign); positive effort accelerates the joint positively.
 *
 * The model is built once (jk_builder or the URDF adapter) and never written by
 * the algorithms; jk_data holds every mutable array, allocated once.
 */
#ifndef JK_MODEL_H
#define JK_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* error codes: every fallible function returns 0 or one of these */
enum {
  JK_OK = 0,
  JK_E_ARG = -1,       /* NULL pointer or argument out of range */
  JK_E_SIZE = -2,      /* wrong size or count */
  JK_E_NONFINITE = -3, /* NaN or Inf in an input */
  JK_E_MASS = -4,      /* negative mass */
  JK_E_INERTIA = -5,   /* rotational inertia not positive semi-definite */
  JK_E_TRIANGLE = -6,  /* principal moments break the triangle inequality */
  JK_E_TOPOLOGY = -7,  /* unknown parent, second root, parent after child */
  JK_E_AXIS = -8,      /* zero or non-finite joint axis */
  JK_E_ROTATION = -9,  /* rotation matrix not orthonormal with det +1 */
  JK_E_SINGULAR = -10, /* mass matrix / articulated inertia not positive definite */
  JK_E_NOMEM = -11,    /* allocation failed (setup only) */
  JK_E_NAME = -12,     /* empty, duplicate or unknown name */
  JK_E_JOINT = -13     /* unsupported joint type for this operation */
};

/* Short description of an error code ("negative mass", ...). Never NULL. */
const char *jk_strerror(int code);

typedef enum {
  JK_JOINT_FIXED = 0, /* nq 0, nv 0: link welded into its parent body */
  JK_JOINT_REVOLUTE,  /* nq 1, nv 1: rotation about axis (continuous too) */
  JK_JOINT_PRISMATIC, /* nq 1, nv 1: translation along axis */
  JK_JOINT_FLOATING,  /* nq 7 (x y z qx qy qz qw), nv 6: body-frame [omega; v] */
  JK_JOINT_PLANAR     /* nq 3 (x y theta), nv 3: d/dt of q, see below */
} jk_joint_type;
/* Planar joint: the plane is normal to `axis` (joint frame). With u1 the unit
 * projection of the joint-frame x axis on the plane (y axis if axis is along
 * x) and u2 = axis x u1, the child frame is translated by x u1 + y u2 and then
 * rotated by theta about axis. Velocities are the time derivatives of
 * (x, y, theta). Floating joint: position in the joint frame, unit quaternion
 * (ROS order x y z w) of the child orientation; velocity is the child's spatial
 * velocity in child coordinates [omega; v], so nv = 6 != nq = 7. */

int jk_joint_nq(jk_joint_type t);
int jk_joint_nv(jk_joint_type t);

/* Rotation matrix (row-major, child axes in the parent) of the quaternion
 * q / |q|, q = (x y z w) in ROS order: the one conversion of the package
 * (floating joints, the URDF adapter, the tests). |q| > 0 and finite. */
void jk_quat_to_rot(double R[9], const double quat[4]);

/* Floating joint: its velocity coordinates [omega; v] (the child's spatial
 * velocity in child coordinates, rad/s and m/s) from the time derivatives
 * dq (7) of its position coordinates q = [p; u] (7: m, and u a unit
 * quaternion x y z w):
 *   omega = 2 vec(conj(u) du),  v = R(u)^T dp.
 * With ddq (7, the second derivatives; may be NULL) also their derivative
 * a (6, the floating joint's qdd):
 *   d omega/dt = 2 vec(conj(u) ddu)  (conj(du) du is real),
 *   dv/dt = R^T ddp - omega x v      (d/dt R^T = -[omega] R^T).
 * Exact for exact derivatives of a unit u; u is not renormalised here. v, a
 * must not overlap the inputs; a is untouched when ddq is NULL. */
void jk_floating_rates(const double q[7], const double dq[7], const double *ddq, double v[6],
                       double *a);

/* One URDF link and the joint that attaches it to its parent. */
typedef struct jk_link_def {
  const char *name;         /* link name, unique, copied */
  int parent;               /* link index returned by jk_builder_add_link, or -1
                               for the root (exactly one root, added first) */
  const char *joint_name;   /* joint name, unique, copied; NULL allowed for the
                               root (then "<link>_root") */
  jk_joint_type joint_type; /* root: FIXED (welded to world), FLOATING or PLANAR */
  double joint_pos[3];      /* joint frame origin in the parent link frame (m) */
  double joint_rot[9];      /* joint frame orientation in the parent link frame */
  double axis[3];           /* joint axis in the joint frame, any length > 0 */
  double mass;              /* kg, >= 0; 0 with zero inertia = massless link */
  double com[3];            /* centre of mass in the link frame (m) */
  double inertia[6];        /* about the com, link axes: ixx iyy izz ixy ixz iyz */
} jk_link_def;

/* A link def with identity rotation, z axis, zero mass: fill the rest. */
jk_link_def jk_default_link_def(void);

typedef struct jk_builder jk_builder;

jk_builder *jk_builder_create(void);
void jk_builder_destroy(jk_builder *b);

/* Validates and records a link. Returns its link index (>= 0) or a JK_E code;
 * on error jk_builder_error() names the link or joint and what is wrong.
 * Checks: finite numbers, unit-able axis, orthonormal rotation, mass >= 0,
 * parent already added. The inertia is checked per body, after welding, by
 * jk_builder_finish: a small link welded into a heavy one only matters as
 * part of the composite. */
int jk_builder_add_link(jk_builder *b, const jk_link_def *def);

/* Joint `joint` follows joint `master` (URDF <mimic>):
 * q_joint = multiplier * q_master + offset (rad or m). Both must be revolute
 * or prismatic; resolved by name in jk_builder_finish (the master may be
 * added later, and may itself follow another joint: the chain is composed).
 * The model keeps every joint's coordinate (see jk_model.body_mimic). */
int jk_builder_set_mimic(jk_builder *b, const char *joint, const char *master, double multiplier,
                         double offset);

/* repair != 0: a body whose inertia is not positive semi-definite or breaks
 * the triangle inequality gets its rotational inertia about its centre of
 * mass replaced by the isotropic one of the same trace (MuJoCo's
 * balanceinertia; zero if the trace is not positive), with a warning saying
 * what changed. Default 0: refuse the first, warn about the second. */
int jk_builder_set_repair_inertia(jk_builder *b, int repair);

/* Gravity in the world frame (m/s^2); default (0, 0, -9.81). */
int jk_builder_set_gravity(jk_builder *b, const double g[3]);

/* Message for the last error ("" if none). */
const char *jk_builder_error(const jk_builder *b);

/* Warnings of the last jk_builder_finish, one per line ("" if none): bodies
 * whose inertia breaks the triangle inequality (physically impossible, but
 * the dynamics stay well-defined), repairs made. */
const char *jk_builder_warnings(const jk_builder *b);

/* Builds the model (one allocation). Returns NULL on error (see
 * jk_builder_error). The builder may be destroyed afterwards.
 * Checks per body, after welding its fixed-joint links, never for body 0
 * (the world; with a fixed base the root link and what is welded to it):
 * finite composite mass and inertia, and the rotational inertia about the
 * composite's centre of mass positive semi-definite (principal moments
 * >= -1e-9 of their absolute sum: rounding of a parallel-axis shift) --
 * else JK_E_INERTIA naming the links, unless repaired (above). Principal
 * moments breaking the triangle inequality (by more than the same
 * tolerance) give a warning naming the links. Resolves the mimic joints. */
typedef struct jk_model jk_model;
jk_model *jk_builder_finish(jk_builder *b);

struct jk_model {
  int nbody;         /* bodies including the world body 0 */
  int nq;            /* position coordinates */
  int nv;            /* velocity coordinates (degrees of freedom) */
  int nlink;         /* URDF links, including welded ones */
  int nmimic;        /* joints that follow another joint (URDF <mimic>) */
  double gravity[3]; /* world frame, m/s^2 */

  /* bodies */
  int *body_parent;     /* (nbody) parent body, -1 for body 0 */
  int *body_jnttype;    /* (nbody) jk_joint_type of joint i (FIXED for 0) */
  int *body_qadr;       /* (nbody) first position coordinate of joint i */
  int *body_dofadr;     /* (nbody) first velocity coordinate of joint i */
  int *body_nv;         /* (nbody) velocity coordinates of joint i */
  int *body_link;       /* (nbody) link whose frame is the body frame */
  double *body_pos;     /* (nbody x 3) joint frame origin in parent body frame */
  double *body_rot;     /* (nbody x 9) joint frame rotation in parent body frame */
  double *body_axis;    /* (nbody x 3) unit joint axis (joint frame = body frame at q = 0) */
  int *body_axis_code;  /* (nbody) axis along +-x, +-y, +-z: +-1, +-2, +-3; 0 other */
  double *body_plane;   /* (nbody x 6) planar joints: u1, u2 in the joint frame */
  double *body_mass;    /* (nbody) kg, welded links included */
  double *body_mcom;    /* (nbody x 3) mass * com in body frame (kg m) */
  double *body_inertia; /* (nbody x 6) rotational inertia about the body
                           origin, body axes: xx yy zz xy xz yz */
  char **body_jntname;  /* (nbody) joint i's name ("" for body 0) */
  /* mimic joints: joint i follows joint body_mimic[i] (an independent joint,
   * chains composed), q_i = body_mimic_mult[i] q_master + body_mimic_offset[i].
   * Every joint keeps its coordinate: q, qd, qdd and tau are full vectors.
   * jk_rnea, jk_crba, jk_gravity, jk_coriolis and the energies are those of
   * the tree and take the followers' values as given (make them consistent
   * with jk_mimic_q / jk_mimic_v); jk_factor, jk_solve, jk_aba, jk_rk4 and
   * jk_induced solve the constrained dynamics (see jk_factor). */
  int *body_mimic;           /* (nbody) master body, -1 if joint i is independent */
  double *body_mimic_mult;   /* (nbody) multiplier (1 if independent) */
  double *body_mimic_offset; /* (nbody) rad or m (0 if independent) */

  /* velocity coordinates */
  int *dof_body;   /* (nv) body moved by this coordinate */
  int *dof_parent; /* (nv) previous coordinate towards the root, -1 none */
  int *dof_chain;  /* (nv) the factor's sparsity (jk_factor): dof_parent
                      without mimic joints; with them the previous
                      independent coordinate (dense), -1 for followers */

  /* links: every URDF link is a frame fixed in some body */
  int *link_body;   /* (nlink) */
  double *link_pos; /* (nlink x 3) link origin in its body frame */
  double *link_rot; /* (nlink x 9) link axes in its body frame */
  char **link_name; /* (nlink) */

  /* (nbody) k + 1 when joint i is revolute about +-e_k and its frame is
   * not rotated in the parent (body_rot the identity): E is then a rotation
   * about e_k, which the algorithms apply in 4 products instead of 9. 0
   * otherwise. Appended after the link arrays, so that the fields before
   * it keep their offsets */
  int *body_rotaxis;
};

void jk_model_destroy(jk_model *m);

/* Gravity may be changed between computations (world frame, m/s^2). */
int jk_model_set_gravity(jk_model *m, const double g[3]);

/* Index by name, or -1. Setup-time helpers (string compares). */
int jk_model_link(const jk_model *m, const char *link_name);
int jk_model_joint(const jk_model *m, const char *joint_name); /* body index */

/* Name of velocity coordinate k: the joint name for 1-dof joints, else
 * "<joint>/<c>" with c in x y theta (planar) or wx wy wz vx vy vz (floating).
 * Writes at most len bytes including the terminator; returns JK_OK or code. */
int jk_model_dof_name(const jk_model *m, int k, char *buf, size_t len);
/* Same for position coordinate k: planar x y theta; floating x y z qx qy qz qw. */
int jk_model_q_name(const jk_model *m, int k, char *buf, size_t len);

/* Neutral configuration: zeros and identity quaternions. q: (nq). */
void jk_model_neutral(const jk_model *m, double *q);

/* All mutable state. Arrays are sized from the model in one allocation;
 * nothing is allocated after jk_data_create. */
typedef struct jk_data {
  /* position-dependent (jk_kinematics). The parts of Xrot, Xpos and S that
   * no q changes (revolute joints about a coordinate axis) are written once
   * by jk_data_create, the rest by every call that takes q: read them, never
   * write them */
  double *xrot; /* (nbody x 9) body axes in world */
  double *xpos; /* (nbody x 3) body origin in world */
  double *Xrot; /* (nbody x 9) E: parent coords -> body coords */
  double *Xpos; /* (nbody x 3) r: body origin in parent coords */
  double *S;    /* (nv x 6) motion subspace columns, body coords */
  /* velocity-, acceleration- and force-dependent: as left by the last
   * inverse dynamics (jk_rnea, jk_gravity, jk_coriolis, jk_effort_split: its
   * full tau); jk_energy leaves v the same. No other algorithm writes them. */
  double *v; /* (nbody x 6) body spatial velocity, body coords */
  double *a; /* (nbody x 6) body spatial acceleration minus gravity
                (Featherstone's fictitious base acceleration), body coords */
  double *f; /* (nbody x 6) joint reaction: spatial force that body's
                parent applies to body i through joint i, body-i
                coords, about body i's origin (jk_rnea) */
  /* mass matrix (jk_crba) and its factor (jk_factor): M = L^T L */
  double *M; /* (nv x nv) row-major, full symmetric */
  double *L; /* (nv x nv) row-major, lower triangle used */
  /* temporaries: a stack that each call takes from and gives back before it
   * returns (MuJoCo's mjData stack); between calls pstack is 0 */
  double *stack;   /* (nstack) */
  size_t nstack;   /* doubles */
  size_t pstack;   /* doubles in use */
  size_t maxstack; /* the most ever in use (high-water mark), doubles */
  char error[256]; /* message of the last failed call ("" if none) */
} jk_data;

jk_data *jk_data_create(const jk_model *m);
void jk_data_destroy(jk_data *d);

#ifdef __cplusplus
}
#endif
#endif
