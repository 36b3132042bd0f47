/* joint_kinetics C core: algorithms.
 *
 * Every algorithm is int jk_xxx(const jk_model *m, jk_data *d, ...): it
 * validates its inputs (sizes are implied by the model; values must be
 * finite), returns JK_OK or a JK_E code with a message in d->error, and makes
 * no heap allocation. Optional inputs may be NULL and then mean zero; an
 * array of length 0 (a model without coordinates) may be NULL.
 *
 * External forces `fext` are (nbody x 6) spatial forces applied ON each body
 * BY the environment, in that body's coordinates about its origin (row 0, the
 * world, is ignored). Build them with jk_wrench_world / jk_wrench_link.
 */
#ifndef JK_DYNAMICS_H
#define JK_DYNAMICS_H

#include "jk/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Forward kinematics: d->xrot, xpos, Xrot, Xpos, S at q (nq). The algorithms
 * below that take q compute Xrot, Xpos and S themselves; the world poses
 * xrot, xpos are filled only by this function, jk_aba, jk_energy and
 * jk_coriolis_matrix. */
int jk_kinematics(const jk_model *m, jk_data *d, const double *q);

/* Recursive Newton-Euler inverse dynamics (Featherstone RBDA Table 5.1), with
 * gravity as a fictitious base acceleration.
 * q (nq), qd (nv), qdd (nv), fext (nbody x 6) -> tau (nv), N or N*m.
 * Also leaves d->v, d->a and d->f (joint reaction wrenches). fext in body
 * coordinates does not depend on the world poses: build it with
 * jk_wrench_world after jk_kinematics at the same q. */
int jk_rnea(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *qdd,
            const double *fext, double *tau);

/* The parts of the inverse dynamics (the primer's tau = M qdd + C + G, plus
 * the external wrenches), from one kinematics pass: tau as jk_rnea (and its
 * d->v, d->a, d->f), inertial = M(q) qdd, velocity = C(q, qd), gravity =
 * G(q), external = -J^T fext (the effort the wrenches take off the joints).
 * tau = inertial + velocity + gravity + external up to rounding. Each part
 * (nv) may be NULL (not computed); qd, qdd, fext may be NULL (zero). */
int jk_effort_split(const jk_model *m, jk_data *d, const double *q, const double *qd,
                    const double *qdd, const double *fext, double *tau, double *inertial,
                    double *velocity, double *gravity, double *external);

/* Gravity vector G(q) (nv): effort that holds the model still. */
int jk_gravity(const jk_model *m, jk_data *d, const double *q, double *g);

/* Coriolis/centrifugal vector C(q, qd) (nv), gravity and qdd excluded. */
int jk_coriolis(const jk_model *m, jk_data *d, const double *q, const double *qd, double *c);

/* Coriolis matrix Cm (nv x nv, row-major) with Cm qd = C(q, qd) and
 * dM/dt - 2 Cm skew-symmetric (Christoffel-consistent factorisation,
 * Echeandia & Wensing 2021). */
int jk_coriolis_matrix(const jk_model *m, jk_data *d, const double *q, const double *qd,
                       double *Cm);

/* Composite rigid body algorithm: joint-space mass matrix into d->M
 * (RBDA Table 6.2). */
int jk_crba(const jk_model *m, jk_data *d, const double *q);

/* Factor d->M = L^T L exploiting the tree's sparsity (RBDA Table 6.3), into
 * d->L. JK_E_SINGULAR (naming the joint) if M is not positive definite.
 * With mimic joints it factors the mass matrix of the independent
 * coordinates, G^T M G (G: d q_full / d q_independent), densely (couplings
 * cross branches of the tree), in the rows and columns of the independent
 * coordinates. */
int jk_factor(const jk_model *m, jk_data *d);

/* x <- M^-1 x using d->L (after jk_factor). x (nv). With mimic joints
 * x <- G (G^T M G)^-1 G^T x: an effort on a follower acts on its master by
 * virtual work, and the followers' accelerations follow their masters'. */
void jk_solve(const jk_model *m, const jk_data *d, double *x);

/* Mimic joints (jk_builder_set_mimic). Each is a no-op without them.
 * q (nq): followers' positions from their masters, multiplier and offset. */
void jk_mimic_q(const jk_model *m, double *q);
/* v (nv), a velocity or acceleration: followers' = multiplier * master's. */
void jk_mimic_v(const jk_model *m, double *v);
/* tau (nv), full-tree efforts (jk_rnea) -> each master's entry becomes the
 * generalized force of its independent coordinate, tau_master + sum of
 * multiplier * tau_follower (virtual work); followers keep their own effort
 * (what their joint transmits about its axis). Linear: fold each part of a
 * split alike. */
void jk_mimic_fold(const jk_model *m, double *tau);

/* Articulated body algorithm forward dynamics (RBDA Table 7.1):
 * q, qd, tau (nv), fext -> qdd (nv). With mimic joints (ABA has no place
 * for a coupling across the tree) the constrained dynamics by CRBA and
 * jk_solve instead: qdd = G (G^T M G)^-1 G^T (tau - C - G(q) + J^T f);
 * q and qd must satisfy the couplings. */
int jk_aba(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *tau,
           const double *fext, double *qdd);

/* Induced accelerations (the primer's qdd = M^-1 tau - M^-1 C - M^-1 G, split
 * further): out is nv x (nv + 2 + nw), stored column by column (column k is
 * the nv-vector out + k*nv):
 *   columns 0..nv-1: acceleration caused by effort tau[j] alone,
 *   column nv:       gravity (-M^-1 G),
 *   column nv+1:     velocity terms (-M^-1 C),
 *   column nv+2+w:   external wrench w (M^-1 J^T f), w < nw.
 * The columns sum to the ABA qdd. Wrench w acts on body w_body[w] with the
 * spatial force w_f + 6*w (body coords, as fext). Leaves M and L in d. */
int jk_induced(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *tau,
               int nw, const int *w_body, const double *w_f, double *out);

/* Kinetic and potential energy (J) at q, qd. PE = -sum m_i g . c_i with the
 * world origin as reference. Either output may be NULL. */
int jk_energy(const jk_model *m, jk_data *d, const double *q, const double *qd, double *kinetic,
              double *potential);

/* Joint power tau[k] * qd[k] (W) for every velocity coordinate. */
void jk_joint_power(const jk_model *m, const double *tau, const double *qd, double *power);

/* Segment powers at the joints, after jk_rnea (uses d->f, d->v): for joint i,
 * proximal[i] = power flowing into body i through its proximal end,
 * f_i . v_i, and distal[i] = power flowing into the parent at its distal end,
 * -f_i . (X_i v_parent). proximal[i] + distal[i] = joint power of joint i
 * (summed over its coordinates). Arrays (nbody); entry 0 is 0. */
int jk_segment_power(const jk_model *m, const jk_data *d, double *proximal, double *distal);

/* Spatial force in body coords (about the body origin) of a wrench given in
 * the world frame: force (N) acting at world point (m) plus free moment
 * (N*m). point and moment may be NULL (origin of body / zero). Needs
 * jk_kinematics at the current q. */
int jk_wrench_world(const jk_model *m, const jk_data *d, int body, const double force[3],
                    const double point[3], const double moment[3], double f_body[6]);

/* The spatial force [n; f] given in a frame B, about B's origin, expressed in
 * frame A about A's origin, where B has rotation R (B axes in A, row-major)
 * and origin p in A: f_A = R f, n_A = R n + p x f_A. f_B and f_A may alias. */
void jk_wrench_to_parent(const double R[9], const double p[3], const double f_B[6], double f_A[6]);

/* Spatial force in coords of link's body of a wrench [n; f] expressed in the
 * link frame about the link origin. Position-independent. */
int jk_wrench_link(const jk_model *m, int link, const double f_link[6], double f_body[6]);

/* Pose of a link in the world after jk_kinematics: rot (9), pos (3). */
void jk_link_pose(const jk_model *m, const jk_data *d, int link, double rot[9], double pos[3]);

/* q_out = q (+) v * dt: adds on the configuration manifold (quaternions of
 * floating joints are moved along the exponential map and stay unit). */
void jk_integrate_q(const jk_model *m, const double *q, const double *v, double dt, double *q_out);

/* One classical Runge-Kutta 4 step of the forward dynamics (ABA) with tau
 * and fext held constant over the step. q, qd -> q_out, qd_out (may alias).
 * Fourth order for every joint: a floating joint's orientation by RKMK (the
 * exponential map with the dexp^-1 correction), its position with each
 * stage's rotation. */
int jk_rk4(const jk_model *m, jk_data *d, const double *q, const double *qd, const double *tau,
           const double *fext, double dt, double *q_out, double *qd_out);

#ifdef __cplusplus
}
#endif
#endif
