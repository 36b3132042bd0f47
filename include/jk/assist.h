/* joint_kinetics assist: an example exoskeleton controller on the estimator's
 * biological moments, for a control loop (C11, no ROS, no allocation after
 * jk_assist_create).
 *
 * Per sample, at each joint the device drives:
 *   command = rate_limit(clamp(lowpass(gain * biological), +-max_effort))
 * - biological: the estimator's biological effort (jk_est_output.biological:
 *   inverse-dynamics total minus the device's own part), N m or N, the URDF
 *   sign (the effort the parent applies to the child about the joint axis),
 *   which is also the sign the device applies its command in;
 * - lowpass: a causal Butterworth (include/jk/filter.h) at sample_rate_hz,
 *   delaying the command by jk_assist_delay() seconds at low frequency; off
 *   with cutoff_hz 0;
 * - clamp: the actuator's torque limit;
 * - rate_limit: the command moves by at most max_rate * dt from the previous
 *   one, dt the loop time since the previous sample (1 / sample_rate_hz for
 *   the first after a start), so no step ever reaches the device.
 *
 * Why gain * biological lowers the human's share by 1 / (1 + gain), not by
 * gain: the biological moment is total - device. With device = g *
 * biological (in steady state, ignoring the low-pass), human = biological =
 * total - g * human, so human = total / (1 + g): 23 % less at g = 0.3
 * (the assist takes g / (1 + g) of the total) if the motion, hence the
 * total, stays the same. docs/assist.md has the measured figures.
 *
 * Stops. The command is 0, and the low-pass and the rate limit restart from
 * rest at 0 (so the assist ramps in again through the rate limit), when
 * - no sample has come for watchdog seconds (JK_ASSIST_STALE): checked on
 *   every call, samples and ticks (jk_assist_tick, for a loop period without
 *   a new sample), so a loop that ticks every period applies 0 from the
 *   first call at or after last sample + watchdog;
 * - a sample holds NaN or Inf at a driven joint, or gain * it overflows
 *   (JK_ASSIST_NON_FINITE): 0 at once;
 * - the loop's clock went back (JK_ASSIST_CLOCK_JUMP): 0 at once.
 * The next good sample starts the assist again. jk_assist_message() says
 * why the last stop happened (joint, value, age).
 *
 * Times are int64 nanoseconds of the loop's own monotonic clock (`now`: when
 * the sample reached the controller, not its stamp). Not thread-safe; two
 * controllers are independent. The model is only read at create.
 */
#ifndef JK_ASSIST_H
#define JK_ASSIST_H

#include <stddef.h>
#include <stdint.h>

#include "jk/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the controller is doing (the calls return it). */
typedef enum jk_assist_state {
  JK_ASSIST_WAITING = 0, /* no sample yet: command 0 */
  JK_ASSIST_ON,          /* assisting */
  JK_ASSIST_STALE,       /* stopped: no sample within watchdog */
  JK_ASSIST_NON_FINITE,  /* stopped: NaN or Inf in the last sample */
  JK_ASSIST_CLOCK_JUMP,  /* stopped: now went back */
  JK_ASSIST_STATE_COUNT
} jk_assist_state;

/* Short name of a state ("on", "stale", ...). Never NULL. */
const char *jk_assist_state_name(int state);

typedef struct jk_assist_config {
  /* the joints the device drives, as the device names them, in the order of
   * its commands: each a revolute or prismatic joint of the model, not a
   * mimic follower, named once */
  int njoint;
  const char *const *joints; /* (njoint), copied */
  double gain;               /* device = gain * biological; finite (0: transparent) */
  double cutoff_hz;          /* causal low-pass of the command; 0 = none */
  int filter_order;          /* 1..JK_BUTTER_MAX_ORDER */
  double sample_rate_hz;     /* the samples' nominal rate, Hz (> 0) */
  double max_effort;         /* |command| limit, N m or N (> 0) */
  double max_rate;           /* |d command / dt| limit, N m/s or N/s (> 0) */
  double watchdog;           /* s (> 0): no sample this long stops the assist */
} jk_assist_config;

/* Defaults: no joints, gain 0, a 20 Hz second-order low-pass at 1 kHz,
 * max_effort 30 N m, max_rate 1000 N m/s, watchdog 0.02 s. */
jk_assist_config jk_assist_defaults(void);

typedef struct jk_assist jk_assist;

/* Checks the configuration against the model and allocates everything.
 * Returns NULL with a one-line message in err (at most errlen bytes; err may
 * be NULL) naming the field or the joint: a device joint that is not a
 * joint of the model is refused with the model's joint names listed. */
jk_assist *jk_assist_create(const jk_model *m, const jk_assist_config *c, char *err, size_t errlen);
void jk_assist_destroy(jk_assist *a);

/* One sample: biological (nv, model order: jk_est_output.biological; only
 * the driven joints are read) that reached the loop at now (ns). Writes the
 * command to apply from now on into command (njoint, the configured order;
 * may be NULL) and returns the state (JK_ASSIST_ON, or why it stopped). */
int jk_assist_sample(jk_assist *a, int64_t now, const double *biological, double *command);

/* A loop period without a new sample: the watchdog. Writes the command to
 * apply now (the last one held, or 0 once stopped) and returns the state. */
int jk_assist_tick(jk_assist *a, int64_t now, double *command);

/* The last command written (njoint). */
const double *jk_assist_command(const jk_assist *a);
int jk_assist_state_now(const jk_assist *a);
/* Why the assist last stopped ("" if it never did). */
const char *jk_assist_message(const jk_assist *a);
long jk_assist_stops(const jk_assist *a, int state); /* stops of that kind so far */
long jk_assist_clamped(const jk_assist *a);          /* joint samples at max_effort */
long jk_assist_rate_limited(const jk_assist *a);     /* joint samples held to max_rate */
double jk_assist_delay(const jk_assist *a);          /* s, the low-pass delay (0: none) */
int jk_assist_njoint(const jk_assist *a);
int jk_assist_dof(const jk_assist *a, int joint); /* velocity coordinate of a driven joint */

#ifdef __cplusplus
}
#endif
#endif
