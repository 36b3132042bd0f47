/* The estimator: validation, held-sample alignment, causal chains, rate
 * estimate and restarts around the core's inverse dynamics (the behaviour is
 * specified in include/jk/estimator.h). Everything is carved from one block
 * at create; no call after it allocates. */
#include "jk/estimator.h"

#include <stdio.h>
#include <stdlib.h>

#include "core.h"
#include "jk/dynamics.h"
#include "jk/filter.h"

#define NAME_LEN 64

/* Relative deviation of a quaternion's norm from 1 beyond which it is not
 * taken for a rotation (a field order mix-up, an uninitialised pose): far
 * above the rounding of any real source (tf2 itself refuses |norm^2 - 1| >
 * 1e-5). */
#define QUAT_NORM_TOL 1e-3

/* One timed input, a vector of `width` values per sample: a wrench input
 * (width 6, each sample in its own frame) or the device efforts (width
 * ndevice, no frame). Both are aligned to the states' stamps alike. */
typedef struct {
  int width;
  int64_t *stamp; /* (JK_EST_WRENCH_CAPACITY) ns */
  int *link;      /* (JK_EST_WRENCH_CAPACITY) wrench: the sample's frame's model link, or -1:
                     already world [n_O; f]; NULL for the device (no frame) */
  double *val;    /* (JK_EST_WRENCH_CAPACITY x width) */
  int head, size; /* newest at head - 1 */
  double max_age; /* s, resolved (> 0) */
  /* the input's own interval: the median of its first JK_EST_RATE_WINDOW
   * intervals after each reset (0 until known), for finding lost samples */
  double h, intervals[JK_EST_RATE_WINDOW];
  int nintervals;
  double h_prior;      /* s, h before the last reset (0: none): judges gaps until known again */
  int64_t before_jump; /* ns: the newest stamp at the last clock jump back (0: none) */
  long lost;           /* samples missing between stored ones (intervals above 1.5 h) */
  long stale;
  int stale_reason;
  const char *stale_zero; /* what stale_skip 0 does, for the message */
  jk_butter_state *filt;  /* (width) */
  int filt_ready;
  char label[NAME_LEN + 16]; /* "wrench 'name'", "device 'name'" */
} est_stream;

typedef struct {
  est_stream s;
  int link, body;
  int column; /* induced-acceleration column, -1 loads nothing */
} est_input;

typedef struct {
  int64_t stamp, arrival, arrival_steady; /* ns: state stamp, now and steady at arrival */
  int has_qd;
  int has_pose; /* moving base: the pose is in the slot's q */
} est_held;

struct jk_estimator {
  jk_model *m;
  jk_data *d;
  jk_est_config cfg; /* external_wrenches not kept: inputs below */
  char state_name[NAME_LEN], world_name[NAME_LEN];
  int floating, first; /* first: the first body moved by a joint of the tree */
  int root_link, nq, nv, nw, nload, ndev;

  /* timing and chains */
  int64_t last_stamp, last_now, prev_t; /* ns */
  /* after a clock jump back (timeline()): for wrench_wait from jump_steady
   * samples sent before it may still come; old_open: the old timeline still
   * runs, at old_now */
  int64_t old_now, jump_steady, state_before_jump; /* ns */
  int draining, old_open;
  double jump;             /* s, the last clock jump back */
  int have_last, nsamples; /* nsamples: since the last (re)start */
  int withhold;            /* states still not output after a timing break: their stencils refill */
  double h, delay;         /* s */
  int64_t delay_ns;
  int filter_on;
  jk_butter bw;
  jk_butter_state *fq, *fv; /* (nq), (nv) low-pass states */
  jk_causal_vdiff *dq, *dv; /* (nq): dq/dt, (nv): qdd */
  double prev_quat[4];      /* last base quaternion taken */
  char why[256];            /* the pose callback's reason */
  int prev_has_qd;
  double intervals[JK_EST_RATE_WINDOW]; /* warm-up: intervals so far */
  int nintervals;
  double *warm_q, *warm_qd; /* ((W + 1) x nq), ((W + 1) x nv): warm-up samples */
  unsigned char *warm_has_qd;

  /* held states (ring), values in model order */
  est_held held[JK_EST_HELD_CAPACITY];
  double *held_q, *held_qd; /* (HELD x nq), (HELD x nv) */
  int held_head, held_size;

  est_input *in;           /* (nw) */
  est_stream dev;          /* device efforts (width ndevice; unused without) */
  int *dev_dof;            /* (ndevice) the velocity coordinates the device drives */
  unsigned char *measured; /* (nbody) mimic followers given in the states */

  /* work arrays */
  double *q, *rate;                                          /* (nq) */
  double *qd, *qdd, *tau, *grav, *cor, *ext, *inert, *power; /* (nv) */
  double *device, *bio, *bio_power;                          /* (nv) */
  double *dval;                                              /* (ndevice) */
  double *fext;                                              /* (nbody x 6) */
  double *wf;                                                /* (nload x 6) */
  double *wworld;                                            /* (nw x 6) */
  int *wbody;                                                /* (nload) */
  int *winput;                                               /* (nload) */
  double *induced;                                           /* nv x (nv + 2 + nload) */

  jk_est_output out;
  long counts[JK_EST_REASON_COUNT];
  long outputs, drops;
  char msg[512];
};

const char *jk_est_reason_name(int reason) {
  switch (reason) {
    case JK_EST_NONE: return "none";
    case JK_EST_NO_CLOCK: return "no clock";
    case JK_EST_ZERO_STAMP: return "zero stamp";
    case JK_EST_EMPTY_POSITION: return "empty position";
    case JK_EST_LENGTH_MISMATCH: return "length mismatch";
    case JK_EST_DUPLICATE_NAME: return "duplicate name";
    case JK_EST_MISSING_JOINT: return "missing joint";
    case JK_EST_NON_FINITE: return "non-finite value";
    case JK_EST_DUPLICATE_STAMP: return "duplicate stamp";
    case JK_EST_OUT_OF_ORDER: return "out-of-order stamp";
    case JK_EST_EMPTY_FRAME: return "empty frame_id";
    case JK_EST_UNKNOWN_FRAME: return "unknown frame_id";
    case JK_EST_STALE_WRENCH: return "stale wrench";
    case JK_EST_FILTER_DESIGN: return "filter design";
    case JK_EST_CLOCK_JUMP: return "clock jump back";
    case JK_EST_TIMING_BREAK: return "timing break";
    case JK_EST_HELD_OVERFLOW: return "held queue overflow";
    case JK_EST_EXTRA_NAMES: return "extra joint names";
    case JK_EST_BAD_VELOCITY: return "unusable velocity";
    case JK_EST_NO_BASE_POSE: return "no base pose";
    case JK_EST_BAD_BASE_POSE: return "bad base pose";
    case JK_EST_MIMIC_MISMATCH: return "mimic mismatch";
    case JK_EST_STALE_DEVICE: return "stale device effort";
    case JK_EST_NO_DEVICE: return "no device input";
    case JK_EST_INPUT_GAP: return "input gap";
    case JK_EST_RESTARTING: return "restarting";
    case JK_EST_BEFORE_JUMP: return "sent before a clock jump";
    default: return "unknown reason";
  }
}

jk_est_config jk_estimator_defaults(void) {
  jk_est_config c;
  memset(&c, 0, sizeof c);
  c.gravity[2] = -9.81;
  c.filter_order = 2;
  c.wrench_max_age = 0.05;
  c.stale_skip = 1;
  c.mimic_tolerance = 1e-4;
  c.state_name = "state";
  c.world_name = "world";
  c.device_name = "device";
  return c;
}

/* a - b in seconds from integer nanoseconds: exact integer difference, then
 * whole seconds plus the fraction (as ros::Duration::toSec) */
static double seconds(int64_t a, int64_t b) {
  int64_t dd = a - b, sec = dd / 1000000000, nsec = dd % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    sec--;
  }
  return (double)sec + 1e-9 * (double)nsec;
}

static double stamp_seconds(int64_t t) { return seconds(t, 0); }

static int vreject(jk_estimator *e, int r, const char *fmt, va_list ap) {
  e->counts[r]++;
  vsnprintf(e->msg, sizeof e->msg, fmt, ap);
  return r;
}

static int reject(jk_estimator *e, int r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int reject(jk_estimator *e, int r, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vreject(e, r, fmt, ap);
  va_end(ap);
  return r;
}

int jk_estimator_note(jk_estimator *e, int reason, const char *fmt, ...) {
  if (reason <= JK_EST_NONE || reason >= JK_EST_REASON_COUNT) return JK_EST_NONE;
  va_list ap;
  va_start(ap, fmt);
  vreject(e, reason, fmt, ap);
  va_end(ap);
  return reason;
}

/* ------------------------------------------------------------------ setup */

static void stream_layout(jk_arena *a, est_stream *s, int width, int framed) {
  const size_t C = JK_EST_WRENCH_CAPACITY, w = (size_t)width;
  int64_t *stamp = jk_carve(a, C * sizeof(int64_t));
  int *link = framed ? jk_carve(a, C * sizeof(int)) : NULL;
  double *val = jk_carve(a, C * w * sizeof(double));
  jk_butter_state *filt = jk_carve(a, w * sizeof(jk_butter_state));
  if (!a->base) return; /* sizing only */
  s->width = width;
  s->stamp = stamp;
  s->link = link;
  s->val = val;
  s->filt = filt;
}

static void est_layout(jk_arena *a, jk_estimator *e, const jk_model *m, int nw, int nload,
                       int ndev) {
  size_t nq = (size_t)m->nq, nv = (size_t)m->nv, nb = (size_t)m->nbody, dbl = sizeof(double);
  size_t W = JK_EST_RATE_WINDOW + 1, H = JK_EST_HELD_CAPACITY;
  e->fq = jk_carve(a, nq * sizeof(jk_butter_state));
  e->fv = jk_carve(a, nv * sizeof(jk_butter_state));
  e->dq = jk_carve(a, nq * sizeof(jk_causal_vdiff));
  e->dv = jk_carve(a, nv * sizeof(jk_causal_vdiff));
  e->warm_q = jk_carve(a, W * nq * dbl);
  e->warm_qd = jk_carve(a, W * nv * dbl);
  e->warm_has_qd = jk_carve(a, W);
  e->held_q = jk_carve(a, H * nq * dbl);
  e->held_qd = jk_carve(a, H * nv * dbl);
  e->in = jk_carve(a, (size_t)nw * sizeof(est_input));
  /* sizing: e->in is not carved yet (NULL), and its streams are not touched */
  for (int i = 0; i < nw; i++) stream_layout(a, e->in ? &e->in[i].s : NULL, 6, 1);
  if (ndev > 0) stream_layout(a, &e->dev, ndev, 0);
  e->dev_dof = jk_carve(a, (size_t)ndev * sizeof(int));
  e->dval = jk_carve(a, (size_t)ndev * dbl);
  e->measured = jk_carve(a, nb);
  e->q = jk_carve(a, nq * dbl);
  e->rate = jk_carve(a, nq * dbl);
  double **vn[] = {&e->qd,    &e->qdd,   &e->tau,    &e->grav, &e->cor,      &e->ext,
                   &e->inert, &e->power, &e->device, &e->bio,  &e->bio_power};
  for (size_t k = 0; k < sizeof vn / sizeof vn[0]; k++) *vn[k] = jk_carve(a, nv * dbl);
  e->fext = jk_carve(a, 6 * nb * dbl);
  e->wf = jk_carve(a, 6 * (size_t)nload * dbl);
  e->wworld = jk_carve(a, 6 * (size_t)nw * dbl);
  e->wbody = jk_carve(a, (size_t)nload * sizeof(int));
  e->winput = jk_carve(a, (size_t)nload * sizeof(int));
  e->induced = jk_carve(a, nv * (nv + 2 + (size_t)nload) * dbl);
}

static int design(jk_estimator *e, double h) {
  if (!e->filter_on) {
    e->delay = 0.0;
    e->delay_ns = 0;
    return 1;
  }
  if (jk_butter_lowpass(&e->bw, e->cfg.filter_order, e->cfg.cutoff_hz, 1.0 / h) != JK_OK) return 0;
  /* low-frequency group delay of the causal Butterworth (include/jk/filter.h) */
  e->delay = jk_butter_delay(&e->bw);
  /* whole seconds and rounded nanoseconds, as ros::Duration(delay) */
  double sec = floor(e->delay);
  e->delay_ns = (int64_t)sec * 1000000000 + llround((e->delay - sec) * 1e9);
  return 1;
}

static void restart(jk_estimator *e) {
  e->nsamples = 0;
  e->withhold = 0;
  for (int i = 0; i < e->nw; i++) e->in[i].s.filt_ready = 0;
  e->dev.filt_ready = 0;
}

static int setup_fail(char *err, size_t len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int setup_fail(char *err, size_t len, const char *fmt, ...) {
  if (err && len) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
  }
  return 0;
}

static int finite_at_least(double x, double lo) { return isfinite(x) && x >= lo; }

/* every configuration field against the model; names the first bad one */
static int check_config(const jk_model *m, const jk_est_config *c, char *err, size_t len) {
  if (!m || !c) return setup_fail(err, len, "jk_estimator_create: model or config is NULL");
  if (c->moving_base &&
      !(m->nbody > 1 && m->body_parent[1] == 0 && m->body_jnttype[1] == JK_JOINT_FLOATING))
    return setup_fail(err, len, "moving_base: the model needs a floating root joint");
  if (c->moving_base && !c->base_pose)
    return setup_fail(err, len, "moving_base: no base_pose callback (no base pose source)");
  const int first = c->moving_base ? 2 : 1;
  for (int b = first; b < m->nbody; b++)
    if (m->body_nv[b] != 1)
      return setup_fail(err, len,
                        "joint '%s': floating and planar joints are not supported by the "
                        "estimator (only a floating base, with moving_base)",
                        m->body_jntname[b]);
  if (m->nv - (c->moving_base ? 6 : 0) <= 0)
    return setup_fail(err, len, "the model has no moving joint");
  if (!(isfinite(c->gravity[0]) && isfinite(c->gravity[1]) && isfinite(c->gravity[2])))
    return setup_fail(err, len, "gravity: not finite");
  if (!finite_at_least(c->cutoff_hz, 0)) return setup_fail(err, len, "cutoff_hz: must be >= 0");
  if (c->filter_order < 1 || c->filter_order > JK_BUTTER_MAX_ORDER)
    return setup_fail(err, len, "filter_order: must be 1..%d", JK_BUTTER_MAX_ORDER);
  if (!finite_at_least(c->sample_rate_hz, 0))
    return setup_fail(err, len, "sample_rate_hz: must be >= 0");
  if (!(finite_at_least(c->wrench_max_age, 0) && c->wrench_max_age > 0))
    return setup_fail(err, len, "wrench_max_age: must be > 0");
  if (!finite_at_least(c->wrench_wait, 0)) return setup_fail(err, len, "wrench_wait: must be >= 0");
  if (!finite_at_least(c->mimic_tolerance, 0))
    return setup_fail(err, len, "mimic_tolerance: must be >= 0");
  if (!finite_at_least(c->effort_scale, 0))
    return setup_fail(err, len, "effort_scale: must be >= 0");
  if (c->nwrench < 0 || (c->nwrench > 0 && !c->external_wrenches))
    return setup_fail(err, len, "external_wrenches: %d inputs but no array", c->nwrench);
  for (int i = 0; i < c->nwrench; i++) {
    const jk_est_wrench_input *w = &c->external_wrenches[i];
    if (w->link < 0 || w->link >= m->nlink)
      return setup_fail(err, len,
                        "external_wrenches[%d]: link %d is not a link of the model (0..%d)", i,
                        w->link, m->nlink - 1);
    if (!finite_at_least(w->max_age, 0))
      return setup_fail(err, len, "external_wrenches[%d]: max_age must be >= 0 (0: wrench_max_age)",
                        i);
  }
  if (c->ndevice < 0 || (c->ndevice > 0 && !c->device_dofs))
    return setup_fail(err, len, "device_dofs: %d device coordinates but no array", c->ndevice);
  const int first_dof = c->moving_base ? 6 : 0; /* the base is driven by no actuator */
  for (int k = 0; k < c->ndevice; k++) {
    const int i = c->device_dofs[k];
    if (i < first_dof || i >= m->nv)
      return setup_fail(err, len,
                        "device_dofs[%d]: %d is not a joint's velocity coordinate (%d..%d)", k, i,
                        first_dof, m->nv - 1);
    for (int j = 0; j < k; j++)
      if (c->device_dofs[j] == i)
        return setup_fail(err, len, "device_dofs[%d]: coordinate %d appears twice (also at %d)", k,
                          i, j);
  }
  if (!finite_at_least(c->device_max_age, 0))
    return setup_fail(err, len, "device_max_age: must be >= 0 (0: wrench_max_age)");
  return 1;
}

static void copy_name(char dst[NAME_LEN], const char *src, const char *fallback) {
  snprintf(dst, NAME_LEN, "%s", src ? src : fallback);
}

jk_estimator *jk_estimator_create(jk_model *m, const jk_est_config *c, char *err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!check_config(m, c, err, errlen)) return NULL;
  const int nw = c->nwrench;
  int nload = 0;
  for (int i = 0; i < nw; i++) nload += m->link_body[c->external_wrenches[i].link] > 0;
  const int ndev = c->ndevice;

  jk_estimator shape;
  jk_arena a = {NULL, 0};
  est_layout(&a, &shape, m, nw, nload, ndev);
  size_t head = (sizeof(jk_estimator) + 15) & ~(size_t)15;
  char *block = calloc(1, head + a.used);
  jk_data *d = jk_data_create(m);
  if (!block || !d) {
    free(block);
    jk_data_destroy(d);
    setup_fail(err, errlen, "jk_estimator_create: out of memory");
    return NULL;
  }
  jk_estimator *e = (jk_estimator *)block;
  a.base = block + head;
  a.used = 0;
  est_layout(&a, e, m, nw, nload, ndev);

  e->m = m;
  e->d = d;
  e->cfg = *c;
  e->cfg.external_wrenches = NULL;
  e->cfg.device_dofs = NULL;
  copy_name(e->state_name, c->state_name, "state");
  copy_name(e->world_name, c->world_name, "world");
  e->cfg.state_name = e->state_name;
  e->cfg.world_name = e->world_name;
  e->floating = c->moving_base != 0;
  e->first = e->floating ? 2 : 1;
  e->root_link = m->body_link[e->first - 1];
  e->nq = m->nq;
  e->nv = m->nv;
  e->nw = nw;
  e->nload = nload;
  jk_model_set_gravity(m, c->gravity);
  e->filter_on = c->cutoff_hz > 0;
  e->prev_quat[3] = 1.0;
  if (c->sample_rate_hz > 0) {
    e->h = 1.0 / c->sample_rate_hz;
    if (!design(e, e->h)) {
      setup_fail(err, errlen,
                 "cutoff_hz %g: needs 1e-6 sample_rate_hz <= cutoff_hz < sample_rate_hz / 2",
                 c->cutoff_hz);
      jk_estimator_destroy(e);
      return NULL;
    }
  }
  for (int i = 0, l = 0; i < nw; i++) {
    est_input *in = &e->in[i];
    const jk_est_wrench_input *w = &c->external_wrenches[i];
    char fallback[NAME_LEN];
    snprintf(fallback, sizeof fallback, "wrench %d", i);
    snprintf(in->s.label, sizeof in->s.label, "wrench '%.*s'", NAME_LEN - 1,
             w->name ? w->name : fallback);
    in->s.max_age = w->max_age > 0 ? w->max_age : c->wrench_max_age;
    in->s.stale_reason = JK_EST_STALE_WRENCH;
    in->s.stale_zero = "treated as no contact";
    in->link = w->link;
    in->body = m->link_body[w->link];
    in->column = -1;
    if (in->body == 0) continue; /* welded to the fixed world: loads nothing */
    in->column = e->nv + 2 + l;
    e->winput[l] = i;
    e->wbody[l++] = in->body;
  }
  snprintf(e->dev.label, sizeof e->dev.label, "device '%.*s'", NAME_LEN - 1,
           c->device_name ? c->device_name : "device");
  if (ndev > 0) {
    e->dev.max_age = c->device_max_age > 0 ? c->device_max_age : c->wrench_max_age;
    e->dev.stale_reason = JK_EST_STALE_DEVICE;
    e->dev.stale_zero = "treated as no device effort";
    memcpy(e->dev_dof, c->device_dofs, (size_t)ndev * sizeof(int));
  }
  e->ndev = ndev;
  memset(e->measured, 1, (size_t)m->nbody);
  e->out.q = e->q;
  e->out.qd = e->qd;
  e->out.qdd = e->qdd;
  e->out.tau = e->tau;
  e->out.inertial = e->inert;
  e->out.velocity = e->cor;
  e->out.gravity = e->grav;
  e->out.external = e->ext;
  e->out.power = e->power;
  e->out.reaction = d->f;
  e->out.induced = c->induced ? e->induced : NULL;
  e->out.device = ndev > 0 ? e->device : NULL;
  e->out.biological = ndev > 0 ? e->bio : NULL;
  e->out.biological_power = ndev > 0 ? e->bio_power : NULL;
  restart(e);
  return e;
}

void jk_estimator_destroy(jk_estimator *e) {
  if (!e) return;
  jk_data_destroy(e->d);
  free(e);
}

void jk_estimator_set_measured(jk_estimator *e, const unsigned char *measured) {
  for (int b = 0; b < e->m->nbody; b++) e->measured[b] = measured ? measured[b] : 1;
}

/* everything but a clock jump's drain window */
static void restart_all(jk_estimator *e) {
  e->drops += e->held_size; /* never output */
  e->held_head = e->held_size = 0;
  e->old_open = 0;
  /* a new stream, perhaps at another rate: each input's interval estimated again */
  for (int i = 0; i <= e->nw; i++) {
    est_stream *s = i < e->nw ? &e->in[i].s : &e->dev;
    s->head = s->size = s->nintervals = 0;
    if (s->h > 0) s->h_prior = s->h;
    s->h = 0.0;
  }
  e->have_last = 0;
  restart(e);
  /* a new stream, perhaps at another rate: estimate again */
  if (e->cfg.sample_rate_hz == 0) {
    e->h = e->delay = 0.0;
    e->delay_ns = 0;
    e->nintervals = 0;
  }
}

void jk_estimator_reset(jk_estimator *e) {
  restart_all(e);
  e->draining = 0;
}

/* ----------------------------------------------------------------- chains */

static void start_chains(jk_estimator *e, const double *q, const double *qd, int has_qd) {
  /* at rest at this sample: zero derivatives unless measured */
  memcpy(e->q, q, (size_t)e->nq * sizeof(double)); /* the held q keeps the couplings */
  memset(e->qd, 0, (size_t)e->nv * sizeof(double));
  memset(e->qdd, 0, (size_t)e->nv * sizeof(double));
  const int nb = e->floating ? 6 : 0; /* the base's velocity is never measured */
  for (int i = nb; i < e->nv && has_qd; i++) {
    e->qd[i] = qd[i];
    if (e->filter_on) jk_butter_reset(&e->bw, &e->fv[i], qd[i]);
  }
  for (int c = 0; c < e->nq; c++) {
    if (e->filter_on) jk_butter_reset(&e->bw, &e->fq[c], e->q[c]);
    jk_causal_vdiff_reset(&e->dq[c], e->q[c]);
  }
  for (int i = 0; i < e->nv; i++) jk_causal_vdiff_reset(&e->dv[i], e->qd[i]);
  e->prev_has_qd = has_qd;
}

static void step_chains(jk_estimator *e, double dt, const double *q, const double *qd, int has_qd) {
  for (int c = 0; c < e->nq; c++)
    e->q[c] = e->filter_on ? jk_butter_step(&e->bw, &e->fq[c], q[c]) : q[c];
  if (e->floating && e->filter_on) {
    /* the filtered quaternion is near unit (its input is): back onto the sphere */
    double *u = &e->q[3];
    const double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
    for (int c = 0; c < 4; c++) u[c] /= n;
  }
  for (int c = 0; c < e->nq; c++) e->rate[c] = jk_causal_vdiff_step(&e->dq[c], dt, e->q[c]);
  const jk_model *m = e->m;
  for (int b = e->first; b < m->nbody; b++) {
    const int iv = m->body_dofadr[b];
    double v = e->rate[m->body_qadr[b]];
    if (has_qd) {
      if (e->filter_on && !e->prev_has_qd) jk_butter_reset(&e->bw, &e->fv[iv], qd[iv]);
      v = e->filter_on ? jk_butter_step(&e->bw, &e->fv[iv], qd[iv]) : qd[iv];
    }
    e->qd[iv] = v;
  }
  /* the root's body-frame velocity from the rates of its pose coordinates */
  if (e->floating) jk_floating_rates(e->q, e->rate, NULL, e->qd, NULL);
  for (int i = 0; i < e->nv; i++) e->qdd[i] = jk_causal_vdiff_step(&e->dv[i], dt, e->qd[i]);
  e->prev_has_qd = has_qd;
  /* mimic joints: their chains see inputs that follow the masters', so their
   * outputs do too up to rounding; set exactly, the tree dynamics see a
   * motion that keeps every coupling */
  jk_mimic_q(m, e->q);
  jk_mimic_v(m, e->qd);
  jk_mimic_v(m, e->qdd);
}

/* the median of JK_EST_RATE_WINDOW intervals (even count: the middle two) */
static double median_interval(const double *intervals, int n) {
  double v[JK_EST_RATE_WINDOW];
  memcpy(v, intervals, (size_t)n * sizeof(double));
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && v[j - 1] > v[j]; j--) {
      double x = v[j];
      v[j] = v[j - 1];
      v[j - 1] = x;
    }
  const int mid = n / 2;
  return n % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

static int estimate_rate(jk_estimator *e) {
  e->h = median_interval(e->intervals, JK_EST_RATE_WINDOW);
  if (design(e, e->h)) return JK_EST_NONE;
  const double rate = 1.0 / e->h;
  e->h = 0.0;
  e->nintervals = 0;
  e->nsamples = 0;
  return reject(e, JK_EST_FILTER_DESIGN,
                "cutoff_hz %g with filter_order %d is impossible at the estimated %.3f Hz "
                "(needs cutoff < rate / 2): set sample_rate_hz or cutoff_hz; estimating again",
                e->cfg.cutoff_hz, e->cfg.filter_order, rate);
}

/* ------------------------------------------------------ aligned inputs */

static int64_t newest_stamp(const est_stream *s) {
  return s->stamp[(s->head - 1 + JK_EST_WRENCH_CAPACITY) % JK_EST_WRENCH_CAPACITY];
}

/* Bracketing samples farther apart than this many of the input's intervals
 * mean samples between them were lost (in transport, or by the source): not
 * interpolated across; and a single candidate farther than this from the
 * stamp means the samples nearer to it were lost or are late: not held over
 * that span. Wide enough for the jitter of sources stamping on receipt (a
 * 200 Hz Python publisher on a loaded machine was seen 27 ms apart: 4 was
 * too tight), the same as a timing break of the joint states; a plate
 * whose transport drops messages loses them by the dozen. */
#define GAP_INTERVALS 10.0

/* The interval a gap is judged by: the input's own once known; before, the
 * median of its intervals so far (a hole among them does not widen it);
 * with a single sample, the one it had before the last reset (a looping
 * bag's new lap), else 0 (none to judge by). */
static double gap_interval(const est_stream *s) {
  if (s->h > 0) return s->h;
  return s->nintervals > 0 ? median_interval(s->intervals, s->nintervals) : s->h_prior;
}

/* The stream's value at t into v (width), and the frame it is in (-1: the
 * world, or no frame): the two samples bracketing t interpolated linearly
 * (if in the same frame), else the nearest candidate; 0 if none lies within
 * max_age, or t precedes every sample and no interval judges the gap
 * (stale: a later sample is not its value unless near enough); -1 if
 * the two bracketing t lie more than GAP_INTERVALS of the input's intervals
 * (gap_interval) apart, or the only candidate lies farther than that from t
 * (samples lost, or late), *gap then the span in s; *h that interval always. */
static int align(const est_stream *s, int64_t t, double *v, int *link, double *gap, double *h) {
  /* a = newest sample at or before t, b = the one after it: a binary search
   * from the oldest sample (stamps strictly increase towards the newest: see
   * stream_store), 13 steps for a full ring */
  const int oldest = (s->head - s->size + JK_EST_WRENCH_CAPACITY) % JK_EST_WRENCH_CAPACITY;
  int lo = 0, hi = s->size; /* samples [oldest, oldest + lo) are <= t, [hi, size) are > t */
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (s->stamp[(oldest + mid) % JK_EST_WRENCH_CAPACITY] <= t)
      lo = mid + 1;
    else
      hi = mid;
  }
  int a = lo > 0 ? (oldest + lo - 1) % JK_EST_WRENCH_CAPACITY : -1;
  const int b = lo < s->size ? (oldest + lo) % JK_EST_WRENCH_CAPACITY : -1;
  const double da = a >= 0 ? seconds(t, s->stamp[a]) : (double)INFINITY;
  const double db = b >= 0 ? seconds(s->stamp[b], t) : (double)INFINITY;
  const int a_ok = da <= s->max_age, b_ok = db <= s->max_age;
  *h = gap_interval(s);
  if (!a_ok && !b_ok) return 0;
  if (a < 0 && *h == 0) return 0;
  const double span = a_ok && b_ok ? da + db : a_ok ? da : db;
  if (*h > 0 && span > GAP_INTERVALS * *h) {
    *gap = span;
    return -1;
  }
  const int w = s->width;
  if (a_ok && b_ok && (!s->link || s->link[a] == s->link[b])) {
    const double f = da / (da + db);
    const double *va = &s->val[a * w], *vb = &s->val[b * w];
    for (int c = 0; c < w; c++) v[c] = va[c] + f * (vb[c] - va[c]);
  } else {
    a = a_ok && (!b_ok || da <= db) ? a : b;
    memcpy(v, &s->val[a * w], (size_t)w * sizeof(double));
  }
  *link = s->link ? s->link[a] : -1;
  return 1;
}

/* Stream s at state stamp t into v: aligned, link-frame wrenches into the
 * world (at the positions of the last jk_kinematics), then the low-pass.
 * Stale: counted and reported in *event; 0 if the state is then skipped,
 * else zeros (stale_skip 0). */
static int stream_at(jk_estimator *e, est_stream *s, int64_t t, double *v, int *event) {
  int link = -1;
  double gap = 0.0, h = 0.0;
  const int found = align(s, t, v, &link, &gap, &h);
  if (found < 0) {
    /* lost samples are not "no contact" whatever stale_skip says */
    *event = reject(e, JK_EST_INPUT_GAP,
                    "%s: samples lost or late around stamp %.9f: a span of %.6f s without one, "
                    "%.0f of its %.6f s intervals (playback too fast? wrench_wait too short?): "
                    "nothing published",
                    s->label, stamp_seconds(t), gap, gap / h, h);
    s->filt_ready = 0;
    return 0;
  }
  if (!found) {
    s->stale++;
    const int first = s->size == 1 && newest_stamp(s) > t && h == 0;
    *event = reject(e, s->stale_reason, "%s: no sample within max_age %.3f s of stamp %.9f%s: %s",
                    s->label, s->max_age, stamp_seconds(t),
                    first ? ", which precedes its first sample" : "",
                    e->cfg.stale_skip ? "nothing published" : s->stale_zero);
    if (e->cfg.stale_skip) {
      s->filt_ready = 0;
      return 0;
    }
    memset(v, 0, (size_t)s->width * sizeof(double));
  } else if (link >= 0) {
    double R[9], p[3], w[6];
    jk_link_pose(e->m, e->d, link, R, p);
    jk_wrench_to_parent(R, p, v, w);
    memcpy(v, w, sizeof w);
  }
  if (e->filter_on) {
    if (!s->filt_ready)
      for (int c = 0; c < s->width; c++) jk_butter_reset(&e->bw, &s->filt[c], v[c]);
    s->filt_ready = 1;
    for (int c = 0; c < s->width; c++) v[c] = jk_butter_step(&e->bw, &s->filt[c], v[c]);
  }
  return 1;
}

/* ------------------------------------------------------------------ compute */

/* Every value output, before it is: finite inputs can still overflow (a
 * velocity of 1e110 rad/s gives efforts of ~1e220 and powers of inf). */
static int outputs_finite(const jk_estimator *e) {
  const jk_model *m = e->m;
  const int nq = e->nq, nv = e->nv;
  if (!jk_vec_finite(e->q, nq)) return 0;
  const double *vs[] = {e->qd, e->qdd, e->tau, e->inert, e->cor, e->grav, e->ext, e->power};
  for (size_t k = 0; k < sizeof vs / sizeof vs[0]; k++)
    if (!jk_vec_finite(vs[k], nv)) return 0;
  if (!jk_vec_finite(e->d->f + 6 * e->first, 6 * (m->nbody - e->first))) return 0;
  if (e->cfg.induced && !jk_vec_finite(e->induced, nv * (nv + 2 + e->nload))) return 0;
  const double *dv[] = {e->device, e->bio, e->bio_power};
  for (size_t k = 0; k < sizeof dv / sizeof dv[0] && e->ndev > 0; k++)
    if (!jk_vec_finite(dv[k], nv)) return 0;
  for (int b = e->first; b < m->nbody && e->cfg.effort_scale > 0; b++)
    if (!isfinite(e->tau[m->body_dofadr[b]] * e->cfg.effort_scale)) return 0;
  return 1;
}

static int compute(jk_estimator *e, int64_t t, const double *q_raw) {
  const jk_model *m = e->m;
  int event = JK_EST_NONE, skip = 0;
  if (e->nw > 0) {
    /* link-frame wrenches are resolved at the sample's own (raw) positions */
    jk_kinematics(m, e->d, q_raw);
    for (int i = 0; i < e->nw; i++)
      skip |= !stream_at(e, &e->in[i].s, t, &e->wworld[6 * i], &event);
  }
  /* the device's efforts through the same alignment and low-pass, so that
   * they refer to the same time as the efforts they are taken from */
  if (e->ndev > 0) skip |= !stream_at(e, &e->dev, t, e->dval, &event);
  if (skip) return event;

  /* external forces in body coordinates at the positions used */
  memset(e->fext, 0, 6 * (size_t)m->nbody * sizeof(double));
  if (e->nw > 0) {
    if (e->filter_on) jk_kinematics(m, e->d, e->q);
    const double origin[3] = {0.0, 0.0, 0.0};
    for (int l = 0; l < e->nload; l++) { /* inputs on welded-to-world links load nothing */
      const double *w = &e->wworld[6 * e->winput[l]];
      double *f = &e->wf[6 * l];
      jk_wrench_world(m, e->d, e->wbody[l], w + 3, origin, w, f);
      for (int c = 0; c < 6; c++) e->fext[6 * e->wbody[l] + c] += f[c];
    }
  }

  /* the effort and its split (d->f: the joint reactions, which no later call
   * changes), then the induced accelerations of this sample's tau (all of
   * it: with a moving base its six base entries are the residual; the
   * tree's efforts: jk_induced folds mimic joints' onto their masters) */
  int rc = jk_effort_split(m, e->d, e->q, e->qd, e->qdd, e->fext, e->tau, e->inert, e->cor, e->grav,
                           e->ext);
  if (rc == JK_OK && e->cfg.induced)
    rc = jk_induced(m, e->d, e->q, e->qd, e->tau, e->nload, e->wbody, e->wf, e->induced);
  /* mimic joints: each master's efforts become its coordinate's generalized
   * forces (a follower keeps its own); the split folds alike, and still sums */
  if (rc == JK_OK) {
    double *parts[] = {e->tau, e->inert, e->cor, e->grav, e->ext};
    for (int k = 0; k < 5; k++) jk_mimic_fold(m, parts[k]);
    jk_joint_power(m, e->tau, e->qd, e->power);
    if (e->ndev > 0) { /* what the human applies: the total less the device's part */
      memset(e->device, 0, (size_t)e->nv * sizeof(double));
      for (int k = 0; k < e->ndev; k++) e->device[e->dev_dof[k]] = e->dval[k];
      for (int i = 0; i < e->nv; i++) e->bio[i] = e->tau[i] - e->device[i];
      jk_joint_power(m, e->bio, e->qd, e->bio_power);
    }
  }
  if (rc != JK_OK || !outputs_finite(e)) {
    /* the filters and differentiators hold the values that overflowed (an
     * IIR keeps them for long): the next sample starts the chains afresh */
    restart(e);
    return reject(e, JK_EST_NON_FINITE, "%s at %.9f: dynamics failed (%s): nothing published",
                  e->state_name, stamp_seconds(t), rc == JK_OK ? "non-finite result" : e->d->error);
  }
  /* values refer to the stamp minus the low-pass delay */
  e->out.input_stamp = t;
  e->out.stamp = t > e->delay_ns ? t - e->delay_ns : t;
  e->outputs++;
  if (e->cfg.on_output) e->cfg.on_output(e->cfg.on_output_user, &e->out);
  return event;
}

static int process(jk_estimator *e, int slot) {
  const est_held *hs = &e->held[slot];
  const double *q = &e->held_q[slot * e->nq], *qd = &e->held_qd[slot * e->nv];
  int event = JK_EST_NONE;
  double dt = 0.0; /* s since the previous sample (exact: integer nanoseconds) */
  if (e->nsamples > 0) {
    dt = seconds(hs->stamp, e->prev_t);
    /* one state missing makes 2 h: counted (live jitter stays well below 0.5 h) */
    const long missing = e->h > 0 && dt > 1.5 * e->h ? lround(dt / e->h) - 1 : 0;
    e->drops += missing;
    if (e->h > 0 && dt > JK_EST_BREAK_INTERVALS * e->h) {
      /* a stream broken off mid-motion is not at rest: the derivatives are
       * wrong until their 3-sample stencils have refilled (qdd from measured
       * velocities: 2 states; from positions, through qd: 4), and those
       * states are not output */
      const int withhold = hs->has_qd && !e->floating ? 2 : 4;
      event = reject(e, JK_EST_TIMING_BREAK,
                     "%s: %.6f s since the previous one (%ld missing at %.6f s): "
                     "derivatives restart; this state and the next %d not published",
                     e->state_name, dt, missing, e->h, withhold - 1);
      restart(e);
      e->withhold = withhold;
    } else if (e->h == 0) {
      e->intervals[e->nintervals++] = dt; /* h == 0: fewer than the window so far */
    }
  }
  e->prev_t = hs->stamp;
  if (e->h == 0 && e->filter_on) {
    /* warm-up with low-pass: keep the sample; at the last one design and replay */
    const int i = e->nsamples++;
    memcpy(&e->warm_q[i * e->nq], q, (size_t)e->nq * sizeof(double));
    memcpy(&e->warm_qd[i * e->nv], qd, (size_t)e->nv * sizeof(double));
    e->warm_has_qd[i] = (unsigned char)hs->has_qd;
    if (e->nintervals < JK_EST_RATE_WINDOW) return event;
    const int r = estimate_rate(e);
    if (r != JK_EST_NONE) return r;
    start_chains(e, &e->warm_q[0], &e->warm_qd[0], e->warm_has_qd[0]);
    for (int j = 1; j <= i; j++)
      step_chains(e, e->h, &e->warm_q[j * e->nq], &e->warm_qd[j * e->nv], e->warm_has_qd[j]);
  } else {
    /* the low-pass output lives on its uniform grid (estimator.h) */
    if (e->nsamples == 0)
      start_chains(e, q, qd, hs->has_qd);
    else
      step_chains(e, e->filter_on ? e->h : dt, q, qd, hs->has_qd);
    e->nsamples++;
    if (e->h == 0 && e->nintervals == JK_EST_RATE_WINDOW) estimate_rate(e); /* cannot fail */
  }
  if (e->withhold > 0) {
    e->withhold--;
    if (event == JK_EST_TIMING_BREAK) return event; /* the break's state: its message says so */
    return reject(e, JK_EST_RESTARTING,
                  "%s at %.9f: derivatives restarting after a timing break: nothing published",
                  e->state_name, stamp_seconds(hs->stamp));
  }
  const int r = compute(e, hs->stamp, q);
  return r != JK_EST_NONE ? r : event;
}

/* ------------------------------------------------------------ held states */

static int stream_ready(const est_stream *s, int64_t t) {
  return s->size > 0 && newest_stamp(s) >= t;
}

static int inputs_ready(const jk_estimator *e, int64_t t) {
  for (int i = 0; i < e->nw; i++)
    if (!stream_ready(&e->in[i].s, t)) return 0;
  return e->ndev == 0 || stream_ready(&e->dev, t);
}

/* Fills the base pose into the slot's q: checked, renormalised, and made
 * sign-continuous with the previous one taken (q and -q are the same
 * rotation; the low-pass and the differentiator need the nearer one). NONE
 * when done; NO_BASE_POSE when the callback has none (yet; not counted, why
 * says why); otherwise the pose is bad and rejected (counted). */
static int take_pose(jk_estimator *e, int slot) {
  const int64_t t = e->held[slot].stamp;
  double *x = &e->held_q[slot * e->nq];
  const char *root = e->m->link_name[e->root_link];
  e->why[0] = 0;
  if (!e->cfg.base_pose(e->cfg.base_pose_user, t, x, x + 3, e->why, sizeof e->why))
    return JK_EST_NO_BASE_POSE;
  static const char *const comp[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  for (int c = 0; c < 7; c++)
    if (!isfinite(x[c]))
      return reject(e, JK_EST_NON_FINITE, "base pose of '%s' in '%s' at %.9f: %s is %g", root,
                    e->world_name, stamp_seconds(t), comp[c], x[c]);
  double *u = x + 3;
  const double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
  if (!(fabs(n - 1.0) <= QUAT_NORM_TOL))
    return reject(
        e, JK_EST_BAD_BASE_POSE,
        "base pose of '%s' in '%s' at %.9f: quaternion (%g, %g, %g, %g) has norm %g, not 1", root,
        e->world_name, stamp_seconds(t), u[0], u[1], u[2], u[3], n);
  const double dot = u[0] * e->prev_quat[0] + u[1] * e->prev_quat[1] + u[2] * e->prev_quat[2] +
                     u[3] * e->prev_quat[3];
  const double s = (dot < 0 ? -1.0 : 1.0) / n;
  for (int c = 0; c < 4; c++) e->prev_quat[c] = u[c] *= s;
  return JK_EST_NONE;
}

static int release(jk_estimator *e, int64_t now, int64_t steady, int force_one) {
  int last = JK_EST_NONE;
  const double wait = e->cfg.wrench_wait;
  while (e->held_size > 0) {
    est_held *hs = &e->held[e->held_head];
    /* on both clocks (estimator.h says why); before a clock jump back still
     * being served, on the steady one alone (`now` is another timeline's) */
    const int expired = (e->old_open || seconds(now, hs->arrival) >= wait) &&
                        (!e->cfg.steady_clock || seconds(steady, hs->arrival_steady) >= wait);
    const int pose = !e->floating || hs->has_pose ? JK_EST_NONE : take_pose(e, e->held_head);
    hs->has_pose = pose == JK_EST_NONE;
    /* a bad pose is dropped at once; a missing one may still come */
    const int waiting =
        pose == JK_EST_NO_BASE_POSE || (hs->has_pose && !inputs_ready(e, hs->stamp));
    if (!force_one && !expired && waiting) break;
    int r = pose;
    if (hs->has_pose)
      r = process(e, e->held_head);
    else if (pose == JK_EST_NO_BASE_POSE)
      r = reject(e, JK_EST_NO_BASE_POSE,
                 "%s at %.9f: no pose of root link '%s' in world_frame '%s' (%s): not used",
                 e->state_name, stamp_seconds(hs->stamp), e->m->link_name[e->root_link],
                 e->world_name, e->why);
    e->held_head = (e->held_head + 1) % JK_EST_HELD_CAPACITY;
    e->held_size--;
    if (r != JK_EST_NONE) last = r;
    if (force_one) break;
  }
  return last;
}

/* ------------------------------------------------------------------ inputs */

/* every held state released, waited or not; the last reason */
static int release_all(jk_estimator *e, int64_t now) {
  int last = JK_EST_NONE;
  while (e->held_size > 0) {
    const int r = release(e, now, 0, 1);
    if (r != JK_EST_NONE) last = r;
  }
  return last;
}

/* The timeline before a clock jump back ends: its held states released as
 * if their wait had expired, then everything restarts. */
static int close_old(jk_estimator *e) {
  const int r = release_all(e, e->old_now);
  restart_all(e);
  return r;
}

/* the window after a jump in which samples sent before it come: its end */
static int window_ended(const jk_estimator *e, int64_t steady) {
  return seconds(steady, e->jump_steady) >= e->cfg.wrench_wait;
}
static int end_drain(jk_estimator *e) {
  const int r = e->old_open ? close_old(e) : JK_EST_NONE;
  e->draining = 0;
  return r;
}

/* The timeline of a sample of stamp t arriving at *now / steady, `before`
 * its stream's newest stamp at the last jump. A `now` before the last one
 * is a clock jump back (1 returned): everything restarts. With the steady
 * clock and a wrench_wait, samples sent before the jump may still come for
 * wrench_wait (a looping bag's /clock overtakes the lap's last samples):
 * those that continue their streams (after `before`) and lie more than half
 * the jump ahead of the new clock (a new timeline's samples lie about at
 * its clock, and may overtake `before` within the window) go on the old
 * timeline (*now set to its last now) while it runs; it ends, its held
 * states released as expired, at the first other sample, at the window's
 * end or at another jump. Once it has ended they are not used (*late = 1). */
static int timeline(jk_estimator *e, int64_t *now, int64_t steady, int64_t t, const int64_t *before,
                    int *late) {
  *late = 0;
  const int back = e->last_now != 0 && *now < e->last_now;
  if (back) {
    e->jump = seconds(e->last_now, *now);
    if (e->old_open) close_old(e);
    if (e->cfg.steady_clock && e->cfg.wrench_wait > 0) {
      for (int i = 0; i <= e->nw; i++) {
        est_stream *s = i < e->nw ? &e->in[i].s : &e->dev;
        s->before_jump = s->size > 0 ? newest_stamp(s) : 0;
      }
      e->state_before_jump = e->have_last ? e->last_stamp : 0;
      e->old_now = e->last_now;
      e->jump_steady = steady;
      e->draining = e->old_open = 1;
    } else {
      jk_estimator_reset(e);
    }
  }
  e->last_now = *now;
  if (!e->draining) return back;
  if (window_ended(e, steady)) {
    end_drain(e);
    return back;
  }
  if (*before > 0 && t > *before && seconds(t, *now) > 0.5 * e->jump) {
    if (e->old_open)
      *now = e->old_now;
    else
      *late = 1;
  } else if (e->old_open) {
    close_old(e);
  }
  return back;
}

/* a sample sent before the clock jump back, after the old timeline ended */
static int late_sample(jk_estimator *e, const char *what, int64_t t) {
  return reject(e, JK_EST_BEFORE_JUMP,
                "%s: stamp %.9f was sent before the clock went back, and came after the new "
                "timeline began: not used",
                what, stamp_seconds(t));
}

/* A jump is reported last (message and return value) so that the sample's
 * own outcome, counted as usual, cannot hide the once-per-jump warning. */
static int jump_reported(jk_estimator *e, int r, int jumped) {
  if (!jumped) return r;
  return reject(e, JK_EST_CLOCK_JUMP, "time jumped back by %.6f s: filters and alignment restarted",
                e->jump);
}

/* t after the previous stamp of that input, else the rejection */
static int order_check(jk_estimator *e, const char *what, int64_t t, int64_t last) {
  if (t > last) return JK_EST_NONE;
  if (t == last)
    return reject(e, JK_EST_DUPLICATE_STAMP, "%s: stamp %.9f repeats the previous one", what,
                  stamp_seconds(t));
  return reject(e, JK_EST_OUT_OF_ORDER, "%s: stamp %.9f is %.6f s before the previous one", what,
                stamp_seconds(t), seconds(last, t));
}

static int accept_state(jk_estimator *e, int64_t now, int64_t steady, int64_t t, const double *q_in,
                        const double *qd_in) {
  const jk_model *m = e->m;
  const char *sn = e->state_name;
  int event = JK_EST_NONE;
  if (t <= 0)
    return reject(e, JK_EST_ZERO_STAMP, "%s: stamp is %lld ns, not positive", sn, (long long)t);
  if (!q_in) return reject(e, JK_EST_EMPTY_POSITION, "%s: q is NULL", sn);
  if (e->held_size == JK_EST_HELD_CAPACITY) {
    release(e, now, steady, 1);
    event = reject(e, JK_EST_HELD_OVERFLOW, "%s: %d held for wrenches, oldest released early", sn,
                   JK_EST_HELD_CAPACITY);
  }
  const int slot = (e->held_head + e->held_size) % JK_EST_HELD_CAPACITY;
  double *q = &e->held_q[slot * e->nq], *qd = &e->held_qd[slot * e->nv];
  memcpy(q, q_in, (size_t)e->nq * sizeof(double));
  if (e->floating) { /* the pose comes from base_pose; a valid placeholder until then */
    memset(q, 0, 7 * sizeof(double));
    q[6] = 1.0;
  }
  for (int b = e->first; b < m->nbody; b++) {
    if (m->body_mimic[b] >= 0 && !e->measured[b]) continue; /* follows its master */
    const double x = q[m->body_qadr[b]];
    if (!isfinite(x))
      return reject(e, JK_EST_NON_FINITE, "%s: position of '%s' is %g", sn, m->body_jntname[b], x);
  }
  /* mimic joints: what is given is checked, what is used follows the master */
  for (int b = e->first; b < m->nbody; b++) {
    const int mb = m->body_mimic[b];
    if (mb < 0 || !e->measured[b]) continue;
    const double qm = q[m->body_qadr[mb]], qf = q[m->body_qadr[b]];
    const double expect = m->body_mimic_mult[b] * qm + m->body_mimic_offset[b];
    if (!(fabs(qf - expect) <= e->cfg.mimic_tolerance))
      return reject(e, JK_EST_MIMIC_MISMATCH,
                    "%s: mimic joint '%s' at %.9g, but %.9g * '%s' (%.9g) + %.9g = %.9g "
                    "(mimic_tolerance %g)",
                    sn, m->body_jntname[b], qf, m->body_mimic_mult[b], m->body_jntname[mb], qm,
                    m->body_mimic_offset[b], expect, e->cfg.mimic_tolerance);
  }
  jk_mimic_q(m, q);
  if (e->have_last) {
    const int r = order_check(e, sn, t, e->last_stamp);
    if (r != JK_EST_NONE) return r;
  }
  /* velocity: used when given and finite; otherwise differentiated, which is
   * not a rejection but is made visible */
  int has_qd = qd_in != NULL;
  if (has_qd) {
    memcpy(qd, qd_in, (size_t)e->nv * sizeof(double));
    if (e->floating) memset(qd, 0, 6 * sizeof(double));
  }
  for (int b = e->first; b < m->nbody && has_qd; b++) {
    if (m->body_mimic[b] >= 0) continue; /* follows the master's (below) */
    const double v = qd[m->body_dofadr[b]];
    if (!isfinite(v)) {
      has_qd = 0;
      event =
          reject(e, JK_EST_BAD_VELOCITY, "%s: velocity of '%s' is %g: velocities differentiated",
                 sn, m->body_jntname[b], v);
    }
  }
  if (has_qd) jk_mimic_v(m, qd);
  e->have_last = 1;
  e->last_stamp = t;
  e->held[slot] = (est_held){t, now, steady, has_qd, 0};
  e->held_size++;
  const int r = release(e, now, steady, 0);
  return r != JK_EST_NONE ? r : event;
}

int jk_estimator_push_state(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                            const double *q, const double *qd) {
  if (now <= 0)
    return reject(e, JK_EST_NO_CLOCK, "%s: time is 0 (no clock yet): waiting", e->state_name);
  int late;
  const int jumped = timeline(e, &now, steady, t, &e->state_before_jump, &late);
  const int r = late ? late_sample(e, e->state_name, t) : accept_state(e, now, steady, t, q, qd);
  return jump_reported(e, r, jumped);
}

/* After the input's own checks: the stamp's order, then the sample into its
 * ring (v: width values, in frame `link` for a wrench). */
static int stream_store(jk_estimator *e, est_stream *s, int64_t t, const double *v, int link) {
  if (s->size > 0) {
    const int r = order_check(e, s->label, t, newest_stamp(s));
    if (r != JK_EST_NONE) return r;
    const double dt = seconds(t, newest_stamp(s));
    if (s->h > 0 && dt > 1.5 * s->h) s->lost += lround(dt / s->h) - 1;
    if (s->h == 0) {
      s->intervals[s->nintervals++] = dt;
      if (s->nintervals == JK_EST_RATE_WINDOW)
        s->h = median_interval(s->intervals, JK_EST_RATE_WINDOW);
    }
  }
  s->stamp[s->head] = t;
  if (s->link) s->link[s->head] = link;
  memcpy(&s->val[s->head * s->width], v, (size_t)s->width * sizeof(double));
  s->head = (s->head + 1) % JK_EST_WRENCH_CAPACITY;
  if (s->size < JK_EST_WRENCH_CAPACITY) s->size++;
  return JK_EST_NONE;
}

/* stored, then held states released */
static int stream_push(jk_estimator *e, est_stream *s, int64_t now, int64_t steady, int64_t t,
                       const double *v, int link) {
  const int r = stream_store(e, s, t, v, link);
  return r != JK_EST_NONE ? r : release(e, now, steady, 0);
}

static int accept_wrench(jk_estimator *e, int64_t now, int64_t steady, int input, int64_t t,
                         const double w[6], int link, const double R[9], const double p[3]) {
  const char *label = e->in[input].s.label;
  if (t <= 0)
    return reject(e, JK_EST_ZERO_STAMP, "%s: stamp is %lld ns, not positive", label, (long long)t);
  static const char *const comp[6] = {"torque.x", "torque.y", "torque.z",
                                      "force.x",  "force.y",  "force.z"};
  for (int c = 0; c < 6; c++)
    if (!isfinite(w[c])) return reject(e, JK_EST_NON_FINITE, "%s: %s is %g", label, comp[c], w[c]);
  if (link >= e->m->nlink || (link < 0 && (!R || !p)))
    return reject(e, JK_EST_UNKNOWN_FRAME,
                  "%s: frame is neither a link of the model (0..%d) nor given a pose in "
                  "'%s' at %.9f",
                  label, e->m->nlink - 1, e->world_name, stamp_seconds(t));
  double v[6];
  if (link >= 0) {
    memcpy(v, w, sizeof v);
  } else {
    double Rp[12];
    memcpy(Rp, R, 9 * sizeof(double));
    memcpy(Rp + 9, p, 3 * sizeof(double));
    if (!jk_vec_finite(Rp, 12))
      return reject(e, JK_EST_NON_FINITE, "%s: the pose of its frame is not finite", label);
    jk_wrench_to_parent(R, p, w, v);
  }
  return stream_push(e, &e->in[input].s, now, steady, t, v, link);
}

int jk_estimator_push_wrench(jk_estimator *e, int64_t now, int64_t steady, int input, int64_t t,
                             const double w[6], int link, const double R[9], const double p[3]) {
  if (input < 0 || input >= e->nw)
    return reject(e, JK_EST_UNKNOWN_FRAME, "wrench input %d: not configured (0..%d)", input,
                  e->nw - 1);
  if (now <= 0)
    return reject(e, JK_EST_NO_CLOCK, "%s: time is 0 (no clock yet): waiting",
                  e->in[input].s.label);
  int late;
  const est_stream *s = &e->in[input].s;
  const int jumped = timeline(e, &now, steady, t, &s->before_jump, &late);
  const int r =
      late ? late_sample(e, s->label, t) : accept_wrench(e, now, steady, input, t, w, link, R, p);
  return jump_reported(e, r, jumped);
}

/* the device sample checked and stored (nothing released) */
static int store_device(jk_estimator *e, int64_t t, const double *tau) {
  const est_stream *s = &e->dev;
  if (e->ndev == 0 || !tau)
    return reject(e, JK_EST_NO_DEVICE, "device efforts: %s",
                  e->ndev == 0 ? "no device_dofs configured" : "tau_device is NULL");
  if (t <= 0)
    return reject(e, JK_EST_ZERO_STAMP, "%s: stamp is %lld ns, not positive", s->label,
                  (long long)t);
  for (int k = 0; k < e->ndev; k++) {
    const int i = e->dev_dof[k];
    if (!isfinite(tau[i]))
      return reject(e, JK_EST_NON_FINITE, "%s: effort of '%s' is %g", s->label,
                    e->m->body_jntname[e->m->dof_body[i]], tau[i]);
    e->dval[k] = tau[i];
  }
  return stream_store(e, &e->dev, t, e->dval, -1);
}

int jk_estimator_push_device(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                             const double *tau_device) {
  if (now <= 0)
    return reject(e, JK_EST_NO_CLOCK, "%s: time is 0 (no clock yet): waiting", e->dev.label);
  int late;
  const int jumped = timeline(e, &now, steady, t, &e->dev.before_jump, &late);
  int r = late ? late_sample(e, e->dev.label, t) : store_device(e, t, tau_device);
  if (r == JK_EST_NONE) r = release(e, now, steady, 0);
  return jump_reported(e, r, jumped);
}

int jk_estimator_push_state_device(jk_estimator *e, int64_t now, int64_t steady, int64_t t,
                                   const double *q, const double *qd, const double *tau_device) {
  if (now <= 0)
    return reject(e, JK_EST_NO_CLOCK, "%s: time is 0 (no clock yet): waiting", e->state_name);
  int late;
  const int jumped = timeline(e, &now, steady, t, &e->state_before_jump, &late);
  int r = late ? late_sample(e, e->state_name, t) : store_device(e, t, tau_device);
  if (r == JK_EST_NONE) r = accept_state(e, now, steady, t, q, qd);
  return jump_reported(e, r, jumped);
}

int jk_estimator_poll(jk_estimator *e, int64_t now, int64_t steady) {
  const int closed = e->draining && window_ended(e, steady) ? end_drain(e) : JK_EST_NONE;
  if (now <= 0 || now < e->last_now) return closed;
  const int r = release(e, now, steady, 0);
  return r != JK_EST_NONE ? r : closed;
}

int jk_estimator_flush(jk_estimator *e) {
  return release_all(e, e->old_open ? e->old_now : e->last_now);
}

/* ---------------------------------------------------------------- queries */

const char *jk_estimator_message(const jk_estimator *e) { return e->msg; }
long jk_estimator_count(const jk_estimator *e, int reason) {
  return reason >= 0 && reason < JK_EST_REASON_COUNT ? e->counts[reason] : 0;
}
long jk_estimator_outputs(const jk_estimator *e) { return e->outputs; }
long jk_estimator_drops(const jk_estimator *e) { return e->drops; }
long jk_estimator_stale(const jk_estimator *e, int input) { return e->in[input].s.stale; }
long jk_estimator_lost(const jk_estimator *e, int input) { return e->in[input].s.lost; }
long jk_estimator_device_stale(const jk_estimator *e) { return e->dev.stale; }
int jk_estimator_held(const jk_estimator *e) { return e->held_size; }
int jk_estimator_wrench_samples(const jk_estimator *e, int input) { return e->in[input].s.size; }
double jk_estimator_max_age(const jk_estimator *e, int input) { return e->in[input].s.max_age; }
double jk_estimator_delay(const jk_estimator *e) { return e->delay; }
double jk_estimator_interval(const jk_estimator *e) { return e->h; }
int64_t jk_estimator_last_state(const jk_estimator *e) { return e->nsamples > 0 ? e->prev_t : 0; }
int jk_estimator_induced_column(const jk_estimator *e, int input) { return e->in[input].column; }
const jk_est_output *jk_estimator_output(const jk_estimator *e) { return &e->out; }
