/* The assist controller (include/jk/assist.h): gain, low-pass, torque limit,
 * rate limit and the stops. One block at create; no call after it
 * allocates. */
#include "jk/assist.h"

#include <stdio.h>
#include <stdlib.h>

#include "core.h"
#include "jk/filter.h"

struct jk_assist {
  jk_assist_config cfg; /* joints not kept: names from the model */
  const char **names;   /* (njoint) the model's joint names */
  int *dof;             /* (njoint) velocity coordinate */
  jk_butter bw;
  jk_butter_state *filt; /* (njoint) */
  double *cmd;           /* (njoint) the command applied now */
  int filter_on;
  int state;
  int64_t last_sample; /* ns: now of the last sample taken (valid when ON) */
  int64_t last_now;    /* ns: the latest now of any call */
  int have_now;
  long stops[JK_ASSIST_STATE_COUNT];
  long clamped, rate_limited;
  char msg[256];
};

static const char *const state_names[JK_ASSIST_STATE_COUNT] = {"waiting", "on", "stale",
                                                               "non-finite", "clock jump"};

const char *jk_assist_state_name(int state) {
  return state >= 0 && state < JK_ASSIST_STATE_COUNT ? state_names[state] : "unknown";
}

jk_assist_config jk_assist_defaults(void) {
  jk_assist_config c;
  memset(&c, 0, sizeof c);
  c.cutoff_hz = 20.0;
  c.filter_order = 2;
  c.sample_rate_hz = 1000.0;
  c.max_effort = 30.0;
  c.max_rate = 1000.0;
  c.watchdog = 0.02;
  return c;
}

static void *create_fail(char *err, size_t len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static void *create_fail(char *err, size_t len, const char *fmt, ...) {
  if (err && len) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
  }
  return NULL;
}

static int positive(double x) { return isfinite(x) && x > 0.0; }

/* the model's moving one-dof joints, "a, b, c", into buf */
static void joint_list(const jk_model *m, char *buf, size_t len) {
  size_t used = 0;
  buf[0] = '\0';
  for (int b = 1; b < m->nbody && used < len; b++) {
    if (m->body_jnttype[b] != JK_JOINT_REVOLUTE && m->body_jnttype[b] != JK_JOINT_PRISMATIC)
      continue;
    int n = snprintf(buf + used, len - used, "%s%s", used ? ", " : "", m->body_jntname[b]);
    if (n < 0) break;
    used += (size_t)n;
  }
}

/* the velocity coordinate of device joint i, or -1 with the reason in err */
static int device_dof(const jk_model *m, const jk_assist_config *c, int i, char *err, size_t len) {
  const char *name = c->joints[i];
  if (!name || !name[0]) {
    create_fail(err, len, "joints[%d]: empty joint name", i);
    return -1;
  }
  for (int k = 0; k < i; k++)
    if (c->joints[k] && strcmp(c->joints[k], name) == 0) {
      create_fail(err, len, "joints[%d]: device joint '%s' named twice", i, name);
      return -1;
    }
  int b = jk_model_joint(m, name);
  if (b < 0 ||
      (m->body_jnttype[b] != JK_JOINT_REVOLUTE && m->body_jnttype[b] != JK_JOINT_PRISMATIC)) {
    char list[160];
    joint_list(m, list, sizeof list);
    create_fail(err, len,
                "joints[%d]: device joint '%s' is not a revolute or prismatic joint of the "
                "model (its joints: %s)",
                i, name, list);
    return -1;
  }
  if (m->body_mimic[b] >= 0) {
    create_fail(err, len, "joints[%d]: device joint '%s' follows '%s' by <mimic>: drive its master",
                i, name, m->body_jntname[m->body_mimic[b]]);
    return -1;
  }
  return m->body_dofadr[b];
}

static void layout(jk_arena *a, jk_assist *s, int n) {
  s->names = jk_carve(a, (size_t)n * sizeof(char *));
  s->dof = jk_carve(a, (size_t)n * sizeof(int));
  s->filt = jk_carve(a, (size_t)n * sizeof(jk_butter_state));
  s->cmd = jk_carve(a, (size_t)n * sizeof(double));
}

jk_assist *jk_assist_create(const jk_model *m, const jk_assist_config *c, char *err,
                            size_t errlen) {
  if (!m || !c) return create_fail(err, errlen, "jk_assist_create: model or config is NULL");
  if (c->njoint < 1 || !c->joints)
    return create_fail(err, errlen, "joints: the device must drive at least one joint (njoint %d)",
                       c->njoint);
  if (!isfinite(c->gain)) return create_fail(err, errlen, "gain: %g is not finite", c->gain);
  if (!positive(c->sample_rate_hz))
    return create_fail(err, errlen, "sample_rate_hz: %g, must be finite and > 0",
                       c->sample_rate_hz);
  jk_butter bw;
  memset(&bw, 0, sizeof bw);
  if (!(isfinite(c->cutoff_hz) && c->cutoff_hz >= 0.0))
    return create_fail(err, errlen, "cutoff_hz: %g, must be >= 0 (0: no low-pass)", c->cutoff_hz);
  if (c->cutoff_hz > 0.0 &&
      jk_butter_lowpass(&bw, c->filter_order, c->cutoff_hz, c->sample_rate_hz) != JK_OK)
    return create_fail(err, errlen,
                       "cutoff_hz / filter_order: no order %d Butterworth low-pass at %g Hz for "
                       "%g Hz samples (order 1..%d, cutoff below %g Hz)",
                       c->filter_order, c->cutoff_hz, c->sample_rate_hz, JK_BUTTER_MAX_ORDER,
                       0.5 * c->sample_rate_hz);
  if (!positive(c->max_effort))
    return create_fail(err, errlen, "max_effort: %g, must be finite and > 0", c->max_effort);
  if (!positive(c->max_rate))
    return create_fail(err, errlen, "max_rate: %g, must be finite and > 0", c->max_rate);
  if (!positive(c->watchdog))
    return create_fail(err, errlen, "watchdog: %g s, must be finite and > 0", c->watchdog);
  for (int i = 0; i < c->njoint; i++)
    if (device_dof(m, c, i, err, errlen) < 0) return NULL;

  jk_arena a = {NULL, sizeof(jk_assist)};
  jk_assist probe;
  layout(&a, &probe, c->njoint);
  char *block = calloc(1, a.used);
  if (!block) return create_fail(err, errlen, "jk_assist_create: out of memory");
  jk_assist *s = (jk_assist *)block;
  a.base = block;
  a.used = sizeof(jk_assist);
  layout(&a, s, c->njoint);
  s->cfg = *c;
  s->cfg.joints = NULL;
  s->bw = bw;
  s->filter_on = c->cutoff_hz > 0.0;
  for (int i = 0; i < c->njoint; i++) {
    s->dof[i] = device_dof(m, c, i, NULL, 0);
    s->names[i] = m->body_jntname[m->dof_body[s->dof[i]]];
  }
  s->state = JK_ASSIST_WAITING;
  return s;
}

void jk_assist_destroy(jk_assist *a) { free(a); }

/* command 0, filters at rest at 0: the next sample starts the assist anew */
static int stop(jk_assist *a, int why) {
  for (int i = 0; i < a->cfg.njoint; i++) {
    a->cmd[i] = 0.0;
    memset(&a->filt[i], 0, sizeof a->filt[i]);
  }
  if (why != JK_ASSIST_WAITING) a->stops[why]++;
  a->state = why;
  return why;
}

static void note(jk_assist *a, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void note(jk_assist *a, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(a->msg, sizeof a->msg, fmt, ap);
  va_end(ap);
}

static void write_command(const jk_assist *a, double *command) {
  if (command) memcpy(command, a->cmd, (size_t)a->cfg.njoint * sizeof(double));
}

/* the clock and the watchdog, common to samples and ticks: 1 if the call
 * may go on, 0 if it stopped the assist */
static int check_time(jk_assist *a, int64_t now) {
  if (a->have_now && now < a->last_now) {
    double back = 1e-9 * (double)(a->last_now - now);
    a->last_now = now;
    note(a, "assist stopped, command 0: the clock went back by %.6f s", back);
    stop(a, JK_ASSIST_CLOCK_JUMP);
    return 0;
  }
  a->last_now = now;
  a->have_now = 1;
  if (a->state != JK_ASSIST_ON) return 1;
  double age = 1e-9 * (double)(now - a->last_sample);
  if (age >= a->cfg.watchdog) {
    note(a, "assist stopped, command 0: no biological moment for %.6f s (watchdog %g s)", age,
         a->cfg.watchdog);
    stop(a, JK_ASSIST_STALE);
    return 0;
  }
  return 1;
}

int jk_assist_sample(jk_assist *a, int64_t now, const double *biological, double *command) {
  if (!check_time(a, now) && a->state == JK_ASSIST_CLOCK_JUMP) {
    write_command(a, command);
    return a->state;
  }
  const int n = a->cfg.njoint;
  /* every driven joint's value first: nothing of a bad sample enters the filters */
  for (int i = 0; i < n; i++) {
    double x = biological ? a->cfg.gain * biological[a->dof[i]] : (double)NAN;
    if (!isfinite(x)) {
      note(a, "assist stopped, command 0: biological moment at '%s' is %g (gain x it: %g)",
           a->names[i], biological ? biological[a->dof[i]] : (double)NAN, x);
      stop(a, JK_ASSIST_NON_FINITE);
      write_command(a, command);
      return a->state;
    }
  }
  /* the time the previous command was held; from rest, one nominal period */
  double dt = a->state == JK_ASSIST_ON ? 1e-9 * (double)(now - a->last_sample)
                                       : 1.0 / a->cfg.sample_rate_hz;
  double step = a->cfg.max_rate * dt;
  for (int i = 0; i < n; i++) {
    double x = a->cfg.gain * biological[a->dof[i]];
    double y = a->filter_on ? jk_butter_step(&a->bw, &a->filt[i], x) : x;
    if (fabs(y) > a->cfg.max_effort) {
      y = copysign(a->cfg.max_effort, y);
      a->clamped++;
    }
    double prev = a->cmd[i];
    if (y > prev + step) {
      y = prev + step;
      a->rate_limited++;
    } else if (y < prev - step) {
      y = prev - step;
      a->rate_limited++;
    }
    a->cmd[i] = y;
  }
  a->state = JK_ASSIST_ON;
  a->last_sample = now;
  write_command(a, command);
  return a->state;
}

int jk_assist_tick(jk_assist *a, int64_t now, double *command) {
  check_time(a, now);
  write_command(a, command);
  return a->state;
}

const double *jk_assist_command(const jk_assist *a) { return a->cmd; }
int jk_assist_state_now(const jk_assist *a) { return a->state; }
const char *jk_assist_message(const jk_assist *a) { return a->msg; }
long jk_assist_stops(const jk_assist *a, int state) {
  return state >= 0 && state < JK_ASSIST_STATE_COUNT ? a->stops[state] : 0;
}
long jk_assist_clamped(const jk_assist *a) { return a->clamped; }
long jk_assist_rate_limited(const jk_assist *a) { return a->rate_limited; }
double jk_assist_delay(const jk_assist *a) { return a->filter_on ? jk_butter_delay(&a->bw) : 0.0; }
int jk_assist_njoint(const jk_assist *a) { return a->cfg.njoint; }
int jk_assist_dof(const jk_assist *a, int joint) {
  return joint >= 0 && joint < a->cfg.njoint ? a->dof[joint] : -1;
}
