/* joint_kinetics estimator: the node's causal pipeline as a C API, for a
 * control loop (250 Hz - 1 kHz and more) with no ROS, no C++, no allocation
 * after jk_estimator_create.
 *
 * Joint states and wrench samples in, inverse dynamics out, sample by sample:
 *   validate -> positions through the causal low-pass (optional) ->
 *   velocities (measured, through the same low-pass; else the causal
 *   differentiator of the filtered positions) -> accelerations (causal
 *   differentiator of the velocities) -> each wrench input aligned at the
 *   state's stamp, in the world frame, through the same low-pass -> inverse
 *   dynamics, its split (inertial + velocity + gravity + external), joint
 *   reactions, powers, induced accelerations; with device efforts (aligned
 *   and low-passed like a wrench) the biological part tau - device and its
 *   powers.
 *
 * Units and frames: SI (include/jk/model.h). q, qd are the model's coordinate
 * vectors (nq, nv: model order; the caller maps its joint names once, e.g.
 * with jk_model_joint). "The world" is body 0's frame for a fixed base, else
 * the frame the floating root moves in. Times are int64 nanoseconds, so any
 * two stamps subtract exactly; stamps must be positive and below 2^62 ns
 * (146 years: any Unix or ROS time).
 *
 * Timing and delay. The nominal interval h is 1 / sample_rate_hz, or (0) the
 * median of the first JK_EST_RATE_WINDOW (16) intervals after every reset (a
 * median ignores up to 7 bursts or pauses). An interval longer than
 * JK_EST_BREAK_INTERVALS (10) h restarts the chains (JK_EST_TIMING_BREAK: the
 * filters at rest at that sample, zero derivatives unless measured). A
 * stream broken off mid-motion is not at rest, so that state and the next 1
 * (every velocity measured) or 3 (else) are not output, their derivatives
 * still refilling (JK_EST_RESTARTING); a fresh stream (the first state, or
 * after jk_estimator_reset or a clock jump) is output from its first state,
 * taken to start at rest. An
 * interval above 1.5 h counts round(dt / h) - 1 dropped states. Without
 * low-pass the differentiator takes the actual stamp differences (exact for
 * motion up to quadratic in time, whatever the jitter) and every sample of
 * the warm-up is output. With the low-pass (a fixed-rate Butterworth
 * designed for h, its output differentiated with the uniform step h) and an
 * estimated rate nothing is output during the warm-up: its samples are kept
 * and replayed through the designed filter, so the first output already has
 * the filter's full history. The low-pass delays everything by
 *   delay = h / (2 tan(pi fc h) sin(pi / (2 order)))  seconds,
 * and outputs are stamped input stamp - delay (jk_est_output.stamp).
 *
 * Wrench alignment. Each input keeps its last JK_EST_WRENCH_CAPACITY samples
 * (the device efforts too, aligned the same way: their own stale reason,
 * device_max_age, no frame).
 * At a state's stamp t, samples within the input's max_age of t are
 * candidates: the two that bracket t are interpolated linearly (if both are
 * in the same frame), otherwise the nearest one is taken. No candidate =
 * stale: stale_skip 0 treats the input as no contact, 1 outputs nothing for
 * that state (JK_EST_STALE_WRENCH either way); so is a state before the
 * input's only sample when nothing tells how far is a gap (a later sample
 * is not its value). Each input's own interval is the median of its first
 * JK_EST_RATE_WINDOW intervals after a reset, until then the median of its
 * intervals so far, or with one sample the interval it had before the
 * reset (a looping bag's new lap): two bracketing samples more than 10 of them
 * apart, or a single candidate farther than that from t, mean samples lost
 * or late (a player dropping messages, a transport falling behind, a stream
 * joined late): JK_EST_INPUT_GAP, nothing output for that state whatever
 * stale_skip says (a hole in a stream is not "no contact"). jk_estimator_lost counts the samples
 * missing between stored ones (intervals above 1.5 of its own). With wrench_wait > 0 a state for
 * which some input has no sample at or after t yet is held (FIFO of JK_EST_HELD_CAPACITY) until
 * every input has one or it has waited wrench_wait since its arrival, on the caller's time `now`
 * and (with steady_clock) on the steady clock both: transport delay passes on a steady clock, while
 * a paused simulator stops `now` and the wrenches' producer alike. Call jk_estimator_poll
 * periodically to release expired states.
 *
 * Moving base (moving_base 1): the model's root joint is floating, q =
 * [x y z qx qy qz qw] of the root link in the world, then the joints. The
 * root pose at each state's stamp comes from the base_pose callback (the
 * state's own q entries for it are ignored); a state without a pose waits
 * like one waiting for wrenches, then is rejected (JK_EST_NO_BASE_POSE). The
 * quaternion is checked (unit norm within 1e-3), made sign-continuous, goes
 * through the low-pass (renormalised after it) and the differentiator; then
 * omega = 2 vec(conj(u) du/dt), v = R^T dp/dt, and their differentiator gives
 * the floating joint's qdd. The six base efforts are the residual: the wrench
 * the world would have to apply to the root (root frame, about its origin) to
 * make the motion and the wrenches consistent, zero for exact data.
 *
 * Guarantees: every input is validated (a reason code, counted, and a
 * one-line message naming what is wrong); no output is ever non-finite (a
 * sample whose outputs overflow is rejected, JK_EST_NON_FINITE, and the
 * chains restart); nothing is allocated after jk_estimator_create.
 *
 * Ownership and threads: an estimator is not thread-safe (one thread, or the
 * caller's lock, for all calls on it); two estimators are independent. It
 * keeps pointers to the model (which must outlive it; the estimator sets the
 * model's gravity at create and changes nothing else) and to the callbacks'
 * user data; it copies the configuration and the input names.
 */
#ifndef JK_ESTIMATOR_H
#define JK_ESTIMATOR_H

#include <stddef.h>
#include <stdint.h>

#include "jk/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JK_EST_WRENCH_CAPACITY 8192 /* samples kept per input: 0.8 s of a 10 kHz force plate */
#define JK_EST_HELD_CAPACITY 64     /* states waiting for wrenches or a base pose */
#define JK_EST_RATE_WINDOW 16       /* intervals whose median is h (estimated rate) */
#define JK_EST_BREAK_INTERVALS 10   /* a longer interval (in h) restarts the chains */

/* Why an input was not used, or what happened to the stream. The calls
 * return one of these; the events (CLOCK_JUMP, TIMING_BREAK, HELD_OVERFLOW,
 * EXTRA_NAMES, BAD_VELOCITY, STALE_WRENCH with stale_skip 0) leave the sample
 * used. Codes the estimator itself never returns (the caller's message-level
 * checks: names, empty frames) are recorded with jk_estimator_note, so that
 * one set of counts and one last message describe the stream. */
typedef enum jk_est_reason {
  JK_EST_NONE = 0,
  JK_EST_NO_CLOCK,        /* now is 0: no clock yet */
  JK_EST_ZERO_STAMP,      /* a stamp is 0 (or negative) */
  JK_EST_EMPTY_POSITION,  /* (caller) a state with no positions */
  JK_EST_LENGTH_MISMATCH, /* (caller) names and positions differ in number */
  JK_EST_DUPLICATE_NAME,  /* (caller) a joint name appears twice */
  JK_EST_MISSING_JOINT,   /* (caller) a moving joint is not in the state */
  JK_EST_NON_FINITE,      /* NaN or Inf in a used value, or outputs overflowed */
  JK_EST_DUPLICATE_STAMP, /* same stamp as the previous sample of that input */
  JK_EST_OUT_OF_ORDER,    /* stamp earlier than the previous sample of that input */
  JK_EST_EMPTY_FRAME,     /* (caller) a wrench without a frame name */
  JK_EST_UNKNOWN_FRAME,   /* a wrench frame that is no link, without a pose */
  JK_EST_STALE_WRENCH,    /* an input had no sample within its max_age */
  JK_EST_FILTER_DESIGN,   /* cutoff_hz / filter_order impossible at the rate */
  JK_EST_CLOCK_JUMP,      /* now went back: everything restarted (event) */
  JK_EST_TIMING_BREAK,    /* interval > JK_EST_BREAK_INTERVALS h: restart (event) */
  JK_EST_HELD_OVERFLOW,   /* held queue full: oldest released early (event) */
  JK_EST_EXTRA_NAMES,     /* (caller) names not in the model, ignored (event) */
  JK_EST_BAD_VELOCITY,    /* velocity unusable: differentiated instead (event) */
  JK_EST_NO_BASE_POSE,    /* moving base: no root pose at the stamp in time */
  JK_EST_BAD_BASE_POSE,   /* moving base: quaternion not of unit norm */
  JK_EST_MIMIC_MISMATCH,  /* a mimic joint's position is not mult * master + offset */
  JK_EST_STALE_DEVICE,    /* the device efforts had no sample within device_max_age */
  JK_EST_NO_DEVICE,       /* device efforts pushed, but none configured (or NULL) */
  JK_EST_INPUT_GAP,       /* an input's samples around the stamp were lost: nothing output */
  JK_EST_RESTARTING,      /* after a timing break, until the derivatives refill: nothing output */
  JK_EST_BEFORE_JUMP,     /* sent before a clock jump back, came after the new timeline began */
  JK_EST_REASON_COUNT
} jk_est_reason;

/* Short name of a reason ("stale wrench", ...). Never NULL. */
const char *jk_est_reason_name(int reason);

/* The outputs of one state (valid inside the on_output callback and until
 * the next call on the estimator). Vectors in model order, the model's
 * coordinates (nq, nv); with a moving base the first six entries of the nv
 * vectors are the floating joint's: qd its body-frame velocity, tau the base
 * residual. Every value is finite. */
typedef struct jk_est_output {
  int64_t stamp;          /* ns: input stamp - delay, the time the values refer to */
  int64_t input_stamp;    /* ns: the state's own stamp */
  const double *q;        /* (nq) positions used (filtered) */
  const double *qd;       /* (nv) velocities */
  const double *qdd;      /* (nv) accelerations */
  const double *tau;      /* (nv) inverse-dynamics efforts, N m or N (mimic folded) */
  const double *inertial; /* (nv) the split of tau: M qdd */
  const double *velocity; /* (nv) C(q, qd) */
  const double *gravity;  /* (nv) G(q) */
  const double *external; /* (nv) the wrenches' part */
  const double *power;    /* (nv) tau * qd, W */
  /* (nbody x 6) joint reactions: [n; f] the parent applies to body i, body-i
   * coordinates about its origin (jk_data.f) */
  const double *reaction;
  /* induced accelerations (config induced), jk_induced's layout: column-major
   * nv x (nv + 2 + nload), nload = inputs whose link is not welded to the
   * fixed world (jk_estimator_induced_column maps an input to its column);
   * NULL without induced */
  const double *induced;
  /* device efforts (config ndevice > 0; else all three NULL): device the
   * actuators' efforts used (aligned and low-passed like a wrench, 0 at the
   * coordinates without one), biological = tau - device (what the human
   * applies), biological_power = biological * qd (W) */
  const double *device;           /* (nv) */
  const double *biological;       /* (nv) */
  const double *biological_power; /* (nv) */
} jk_est_output;

typedef struct jk_est_wrench_input {
  const char *name; /* names the input in messages (copied; NULL: "wrench <i>") */
  int link;         /* model link the environment's wrench acts on */
  double max_age;   /* s: candidates lie within this of a state's stamp; 0 = wrench_max_age */
} jk_est_wrench_input;

/* Moving base: the root link's pose in the world at stamp t (ns). p: origin
 * (m); quat: orientation (x y z w, root axes in the world, unit norm). Returns
 * 1 with the pose, or 0 if there is none (yet) at t with the reason in why
 * (NUL-terminated, at most len bytes). Called from the push calls and poll:
 * it must not block. */
typedef int (*jk_est_base_pose_fn)(void *user, int64_t t, double p[3], double quat[4], char *why,
                                   size_t len);
/* Receives every output, from inside the push calls and poll (zero or more
 * per call). */
typedef void (*jk_est_output_fn)(void *user, const jk_est_output *out);

typedef struct jk_est_config {
  double gravity[3];      /* world frame, m/s^2 */
  double cutoff_hz;       /* causal Butterworth cutoff; 0 = no low-pass */
  int filter_order;       /* 1..JK_BUTTER_MAX_ORDER */
  double sample_rate_hz;  /* 0 = median of the first JK_EST_RATE_WINDOW intervals */
  double wrench_max_age;  /* s (> 0): the inputs' default max_age */
  int stale_skip;         /* stale wrench: 1 no output, 0 no contact */
  double wrench_wait;     /* s (>= 0) a state may wait for wrenches / a base pose */
  int steady_clock;       /* 1: wrench_wait also on the steady times given; 0: on now alone */
  double mimic_tolerance; /* rad or m: a given mimic position may differ this much */
  int moving_base;        /* 1: floating root, pose from base_pose */
  int induced;            /* 1: compute induced accelerations */
  /* also reject outputs with |tau| * effort_scale not finite (the node's
   * marker arrow lengths); 0 = no such check */
  double effort_scale;
  const char *state_name; /* names the state input in messages ("state"; copied) */
  const char *world_name; /* names the world frame in messages ("world"; copied) */
  int nwrench;            /* wrench inputs */
  const jk_est_wrench_input *external_wrenches; /* (nwrench), copied */
  jk_est_base_pose_fn base_pose;                /* moving base only */
  void *base_pose_user;
  jk_est_output_fn on_output; /* may be NULL: outputs then only by jk_estimator_output */
  void *on_output_user;
  /* device efforts (an exoskeleton's or prosthesis's actuators): the velocity
   * coordinates (model order; not a moving base's six) they drive, each at
   * most once; 0 = no device input */
  int ndevice;
  const int *device_dofs;  /* (ndevice), copied */
  double device_max_age;   /* s: as a wrench input's max_age; 0 = wrench_max_age */
  const char *device_name; /* names the input in messages ("device"; copied) */
} jk_est_config;

/* The defaults: gravity (0, 0, -9.81), no low-pass, order 2, estimated
 * rate, wrench_max_age 0.05 s, stale_skip 1, no wait, mimic_tolerance 1e-4,
 * fixed base, no induced accelerations, no inputs, no device, names
 * "state", "world" and "device". */
jk_est_config jk_estimator_defaults(void);

typedef struct jk_estimator jk_estimator;

/* Validates the configuration against the model and allocates everything.
 * The model: every moving joint one-dof but the root's with moving_base (a
 * floating joint). Returns NULL with a message naming the field in err (at
 * most errlen bytes; err may be NULL). */
jk_estimator *jk_estimator_create(jk_model *m, const jk_est_config *c, char *err, size_t errlen);
void jk_estimator_destroy(jk_estimator *e);

/* One joint state: stamp t (ns), received at the caller's time now (ns, >
 * 0) and steady time (ns, any origin, never decreasing; ignored without
 * steady_clock). q: (nq) model order; a moving base's 7 root entries are
 * ignored (the pose comes from base_pose); mimic joints not measured (see
 * jk_estimator_set_measured) are ignored and follow their masters. qd: (nv)
 * or NULL = differentiate the positions; its floating-root and mimic
 * entries are ignored. A `now` earlier than the last one given to any call
 * (a clock jump back) resets everything and is returned (JK_EST_CLOCK_JUMP)
 * in preference to the sample's own outcome, which is counted as usual.
 * With steady_clock and wrench_wait > 0, samples sent before the jump may
 * still arrive for wrench_wait after it (a looping bag's /clock overtaking
 * the lap's last samples): one whose stamp continues its stream (after that
 * stream's newest at the jump) and lies more than half the jump ahead of
 * the new `now` still goes on the old timeline, so that held states get
 * their inputs (they then wait on the steady clock alone). The old timeline
 * ends, its held states released as if their wait had expired, at the
 * first other sample, at the end of that window (seen by any call,
 * jk_estimator_poll included) or at another jump; such a sample after that
 * is refused (JK_EST_BEFORE_JUMP). Returns the reason the state was
 * rejected, an event, or JK_EST_NONE. */
int jk_estimator_push_state(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                            const double *q, const double *qd);

/* One sample of wrench input `input`: w = [moment; force] (N m, N) in the
 * frame of model link `link` about its origin, or (link < 0) in a frame whose
 * pose in the world at t is R (row-major 3x3, frame axes in the world) and p
 * (m); R, p NULL with link < 0, or an input not configured, is
 * JK_EST_UNKNOWN_FRAME. Times as for jk_estimator_push_state. May release
 * held states. */
int jk_estimator_push_wrench(jk_estimator *e, int64_t now, int64_t steady, int input, int64_t t,
                             const double w[6], int link, const double R[9], const double p[3]);

/* One sample of the device efforts: stamp t (ns), tau_device (nv) in model
 * order, N m or N, what the actuators apply to the joints (the same sign as
 * tau); only the device_dofs entries are read. Aligned to each state's
 * stamp as a wrench input is (max_age device_max_age, interpolation,
 * stale_skip: JK_EST_STALE_DEVICE, then skipped or taken as 0; wrench_wait
 * holds states for it). A device measured with the states: see
 * jk_estimator_push_state_device. Times as for
 * jk_estimator_push_state. May release held states. */
int jk_estimator_push_device(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                             const double *tau_device);

/* A state and the device efforts measured with it (one stamp t, e.g. a
 * driver's joint torques): the device sample is checked and kept first (its
 * rejection is returned and the state is not used), then the state is
 * pushed as by jk_estimator_push_state; it aligns to that sample exactly. */
int jk_estimator_push_state_device(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                                   const double *q, const double *qd, const double *tau_device);

/* Releases held states whose wait has expired at now / steady (call
 * periodically when wrench_wait > 0). A `now` of 0 or earlier than the last
 * one does nothing. Returns the last reason of what it released. */
int jk_estimator_poll(jk_estimator *e, int64_t now, int64_t steady);

/* Releases every held state now, waited or not (for a caller that knows its
 * input will not come: a played bag that has ended, a watchdog): each is
 * output with what has arrived, or withheld and counted as stale. Returns
 * the last reason of what it released. */
int jk_estimator_flush(jk_estimator *e);

/* Which mimic joints the states measure: measured[b] for every body b whose
 * joint is a mimic follower (other entries unused); (nbody) or NULL = all.
 * A measured follower's position is checked against its master (within
 * mimic_tolerance); all followers then move as their masters. */
void jk_estimator_set_measured(jk_estimator *e, const unsigned char *measured);

/* Records a rejection or event the caller found in its own message-level
 * checks (names, frames, lengths): counted, its message the last one. */
int jk_estimator_note(jk_estimator *e, int reason, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Drops every held sample and history; the next state starts afresh (and,
 * with an estimated rate, estimates it again). Held states dropped count as
 * dropped (jk_estimator_drops): they never get an output. Also ends the
 * window after a clock jump in which samples sent before it are still used
 * (jk_estimator_push_state). */
void jk_estimator_reset(jk_estimator *e);

/* The last message of a non-NONE reason ("" before any). */
const char *jk_estimator_message(const jk_estimator *e);
long jk_estimator_count(const jk_estimator *e, int reason);
long jk_estimator_outputs(const jk_estimator *e);                  /* outputs delivered */
long jk_estimator_drops(const jk_estimator *e);                    /* states missing or reset */
long jk_estimator_stale(const jk_estimator *e, int input);         /* stale alignments */
long jk_estimator_lost(const jk_estimator *e, int input);          /* samples lost in its stream */
long jk_estimator_device_stale(const jk_estimator *e);             /* stale device alignments */
int jk_estimator_held(const jk_estimator *e);                      /* states held now */
int jk_estimator_wrench_samples(const jk_estimator *e, int input); /* kept now */
double jk_estimator_max_age(const jk_estimator *e, int input);     /* s, resolved */
double jk_estimator_delay(const jk_estimator *e);                  /* s, the low-pass delay */
double jk_estimator_interval(const jk_estimator *e);               /* s, h; 0 until known */
/* The stamp (ns) of the last state that went through the chains (output or
 * not: a state rejected for its wrenches still advanced the derivatives),
 * 0 if none since the last reset or restart. */
int64_t jk_estimator_last_state(const jk_estimator *e);
/* The induced-acceleration column of wrench input `input` (nv + 2 + its rank
 * among the loading inputs), or -1 for an input on a link welded to the
 * fixed world, which loads nothing. */
int jk_estimator_induced_column(const jk_estimator *e, int input);
/* The last output (stamp 0 before any). */
const jk_est_output *jk_estimator_output(const jk_estimator *e);

#ifdef __cplusplus
}
#endif
#endif
