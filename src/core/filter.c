/* Butterworth design and filtering, differentiation. See include/jk/filter.h. */
#include "jk/filter.h"

#include <limits.h>
#include <math.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

static int butter_valid(const jk_butter *f) {
  return f && f->order >= 1 && f->order <= JK_BUTTER_MAX_ORDER && f->nsec == (f->order + 1) / 2;
}

/* Designs the low-pass whose single-pass -3 dB point satisfies
 * tan(pi fc/fs) = omega (the prewarped analog cutoff, with the bilinear map
 * s = (1 - 1/z) / (1 + 1/z) absorbing its 2 fs factor). */
static void butter_design(jk_butter *f, int order, double omega, double sample_hz) {
  int k, nsec = 0;
  f->order = order;
  f->sample_hz = sample_hz;
  f->cutoff_hz = sample_hz / pi * atan(omega);

  /* Numerators come from the stored denominators, b0 = A(1)/4 (A(1)/2 for
   * first order; analytically omega^2/d, omega/d): at low cutoffs, where
   * a1 ~ -2 and a2 ~ 1, 1 + a1 + a2 is computed exactly (Sterbenz), so each
   * section's DC gain is 1 to rounding instead of 1 + O(eps / omega^2). */

  /* odd order: real pole -omega, H(s) = omega / (s + omega) */
  if (order % 2) {
    double a1 = (omega - 1.0) / (1.0 + omega);
    double b0 = 0.5 * (1.0 + a1);
    f->sec[nsec++] = (jk_biquad){b0, b0, 0.0, a1, 0.0};
  }
  /* pole pairs omega (-sin th_k +- j cos th_k), th_k = (2k - 1) pi / (2 order),
   * k = order/2 .. 1: most damped first, the pair nearest the unit circle
   * last; H(s) = omega^2 / (s^2 + 2 sin(th_k) omega s + omega^2) */
  for (k = order / 2; k >= 1; k--) {
    double c = 2.0 * sin((2 * k - 1) * pi / (2.0 * order)) * omega;
    double w2 = omega * omega;
    double d = 1.0 + c + w2;
    double a1 = 2.0 * (w2 - 1.0) / d, a2 = (1.0 - c + w2) / d;
    double b0 = 0.25 * (1.0 + a1 + a2);
    f->sec[nsec++] = (jk_biquad){b0, 2.0 * b0, b0, a1, a2};
  }
  f->nsec = nsec;
}

static int design_args_ok(const jk_butter *f, int order, double cutoff_hz, double sample_hz) {
  return f && order >= 1 && order <= JK_BUTTER_MAX_ORDER && isfinite(sample_hz) &&
         sample_hz > 0.0 && isfinite(cutoff_hz) && cutoff_hz >= JK_BUTTER_MIN_RATIO * sample_hz &&
         cutoff_hz < 0.5 * sample_hz;
}

int jk_butter_lowpass(jk_butter *f, int order, double cutoff_hz, double sample_hz) {
  if (!design_args_ok(f, order, cutoff_hz, sample_hz)) {
    return JK_E_ARG;
  }
  butter_design(f, order, tan(pi * cutoff_hz / sample_hz), sample_hz);
  return JK_OK;
}

int jk_butter_lowpass_zerolag(jk_butter *f, int order, double cutoff_hz, double sample_hz) {
  if (!design_args_ok(f, order, cutoff_hz, sample_hz)) {
    return JK_E_ARG;
  }
  /* |H(fc)|^2 = 1 / (1 + (tan(pi fc/fs) / omega)^(2N)) = 1/sqrt(2) */
  double corr = pow(sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
  butter_design(f, order, tan(pi * cutoff_hz / sample_hz) / corr, sample_hz);
  return JK_OK;
}

/* Steady state of the input x0 + slope * k (slope per sample; k = 0 is the
 * next sample). Each section has unit DC gain, so its steady output to the
 * line c + s k is c + s (k - tau) with tau its DC group delay; the registers
 * are those left by that line's (virtual) samples k = -1, -2. */
static void reset_line(const jk_butter *f, jk_butter_state *st, double x0, double slope) {
  int i;
  double c = 0.0; /* the line relative to the offset, at k = 0 */
  st->offset = x0;
  for (i = 0; i < f->nsec; i++) {
    const jk_biquad *q = &f->sec[i];
    /* tau = sum(k b_k) / sum(b_k) - sum(k a_k) / sum(a_k), a_0 = 1 */
    double tau = (q->b1 + 2.0 * q->b2) / (q->b0 + q->b1 + q->b2) -
                 (q->a1 + 2.0 * q->a2) / (1.0 + q->a1 + q->a2);
    double u1 = c - slope, u2 = c - 2.0 * slope;
    double y1 = u1 - slope * tau, y2 = u2 - slope * tau;
    st->z[i][1] = q->b2 * u1 - q->a2 * y1;
    st->z[i][0] = q->b1 * u1 - q->a1 * y1 + q->b2 * u2 - q->a2 * y2;
    c -= slope * tau;
  }
}

int jk_butter_reset(const jk_butter *f, jk_butter_state *state, double x0) {
  if (!butter_valid(f) || !state) {
    return JK_E_ARG;
  }
  if (!isfinite(x0)) {
    return JK_E_NONFINITE;
  }
  memset(state, 0, sizeof *state);
  reset_line(f, state, x0, 0.0);
  return JK_OK;
}

double jk_butter_step(const jk_butter *f, jk_butter_state *state, double x) {
  int i;
  double u = x - state->offset;
  /* transposed direct form II, section by section */
  for (i = 0; i < f->nsec; i++) {
    const jk_biquad *q = &f->sec[i];
    double *z = state->z[i];
    double y = q->b0 * u + z[0];
    z[0] = q->b1 * u - q->a1 * y + z[1];
    z[1] = q->b2 * u - q->a2 * y;
    u = y;
  }
  return state->offset + u;
}

double jk_butter_delay(const jk_butter *f) {
  return 1.0 /
         (2.0 * f->sample_hz * tan(pi * f->cutoff_hz / f->sample_hz) * sin(pi / (2.0 * f->order)));
}

/* One pass over w (m), in place, forward (dir 1) or backward (dir -1),
 * started in the steady state of the line through the pass's first sample
 * and the sample pad further in. */
static void filter_pass(const jk_butter *f, double *w, int m, int pad, int dir) {
  jk_butter_state st;
  int i, first = dir > 0 ? 0 : m - 1;
  reset_line(f, &st, w[first], (w[first + dir * pad] - w[first]) / pad);
  for (i = 0; i < m; i++) {
    double *p = &w[first + dir * i];
    *p = jk_butter_step(f, &st, *p);
  }
}

int jk_filtfilt(const jk_butter *f, const double *x, int n, double *y, double *work) {
  int i, m, pad;
  if (!butter_valid(f) || !x || !y || !work) {
    return JK_E_ARG;
  }
  if (n < 2 || n > INT_MAX - 2 * JK_FILTFILT_MAX_PAD) {
    return JK_E_SIZE;
  }
  for (i = 0; i < n; i++) {
    if (!isfinite(x[i])) {
      return JK_E_NONFINITE;
    }
  }
  pad = 3 * (f->order + 1);
  if (pad > n - 1) {
    pad = n - 1;
  }
  m = n + 2 * pad;

  /* odd reflection about the end samples */
  memcpy(work + pad, x, (size_t)n * sizeof *x);
  for (i = 1; i <= pad; i++) {
    work[pad - i] = 2.0 * x[0] - x[i];
    work[pad + n - 1 + i] = 2.0 * x[n - 1] - x[n - 1 - i];
  }
  filter_pass(f, work, m, pad, 1);
  filter_pass(f, work, m, pad, -1);

  /* only finite results reach y (overflow of huge inputs) */
  for (i = 0; i < m; i++) {
    if (!isfinite(work[i])) {
      return JK_E_NONFINITE;
    }
  }
  memmove(y, work + pad, (size_t)n * sizeof *y);
  return JK_OK;
}

/* R(fc) of jk_residual_cutoff; y (n) and work as jk_filtfilt's. */
static int residual(const double *x, int n, double fs, int order, double fc, double *y,
                    double *work, double *r) {
  jk_butter f;
  double sum = 0.0;
  int i, rc;
  if (jk_butter_lowpass_zerolag(&f, order, fc, fs) != JK_OK) {
    return JK_E_ARG;
  }
  rc = jk_filtfilt(&f, x, n, y, work);
  if (rc != JK_OK) {
    return rc;
  }
  for (i = 0; i < n; i++) {
    double e = x[i] - y[i];
    sum += e * e;
  }
  *r = sqrt(sum / n);
  return isfinite(*r) ? JK_OK : JK_E_NONFINITE;
}

int jk_residual_cutoff(const double *x, int n, double sample_hz, int order, double max_hz,
                       double *work, jk_residual_fit *fit) {
  double hi, lo, fc[JK_RESIDUAL_FIT_POINTS], r[JK_RESIDUAL_FIT_POINTS];
  double mf = 0.0, mr = 0.0, sff = 0.0, sfr = 0.0, slope, a, rlo, rhi, below, above;
  double *y = work, *fwork = work + (n > 0 ? n : 0);
  int k, rc;
  if (!x || !work || !fit || order < 1 || order > JK_BUTTER_MAX_ORDER || !isfinite(sample_hz) ||
      sample_hz <= 0.0 || !isfinite(max_hz) || max_hz < 0.0) {
    return JK_E_ARG;
  }
  if (n < 3 || n > INT_MAX - 2 * JK_FILTFILT_MAX_PAD) {
    return JK_E_SIZE;
  }
  hi = 0.4 * sample_hz;
  if (max_hz > 0.0 && max_hz < hi) {
    hi = max_hz;
  }
  lo = hi / 1000.0;
  if (lo < JK_BUTTER_MIN_RATIO * sample_hz) {
    return JK_E_ARG;
  }

  /* the noise line, least squares over the upper half */
  for (k = 0; k < JK_RESIDUAL_FIT_POINTS; k++) {
    fc[k] = 0.5 * hi * (1.0 + (double)k / (JK_RESIDUAL_FIT_POINTS - 1));
    rc = residual(x, n, sample_hz, order, fc[k], y, fwork, &r[k]);
    if (rc != JK_OK) {
      return rc;
    }
    mf += fc[k] / JK_RESIDUAL_FIT_POINTS;
    mr += r[k] / JK_RESIDUAL_FIT_POINTS;
  }
  for (k = 0; k < JK_RESIDUAL_FIT_POINTS; k++) {
    sff += (fc[k] - mf) * (fc[k] - mf);
    sfr += (fc[k] - mf) * (r[k] - mr);
  }
  slope = sfr / sff;
  a = mr - slope * mf;
  if (a < 0.0) {
    a = 0.0;
  }

  /* the lowest cutoff whose residual is at most a: R falls with fc */
  rc = residual(x, n, sample_hz, order, lo, y, fwork, &rlo);
  if (rc != JK_OK) {
    return rc;
  }
  rhi = r[JK_RESIDUAL_FIT_POINTS - 1];
  if (rlo <= a) {
    below = above = lo;
  } else if (rhi > a) {
    below = above = hi;
  } else {
    below = lo; /* R(below) > a >= R(above) */
    above = hi;
    while (above - below > 1e-4 * above) {
      double mid = 0.5 * (below + above), rmid;
      rc = residual(x, n, sample_hz, order, mid, y, fwork, &rmid);
      if (rc != JK_OK) {
        return rc;
      }
      if (rmid > a) {
        below = mid;
      } else {
        above = mid;
      }
    }
  }
  fit->cutoff_hz = above;
  fit->noise_rms = a;
  fit->slope = slope;
  fit->fit_from_hz = fc[0];
  fit->fit_to_hz = fc[JK_RESIDUAL_FIT_POINTS - 1];
  return JK_OK;
}

static int check_series(const double *t, const double *x, int n, const double *out) {
  int i;
  if (!t || !x || !out) {
    return JK_E_ARG;
  }
  if (n < 3) {
    return JK_E_SIZE;
  }
  for (i = 0; i < n; i++) {
    if (!isfinite(t[i]) || !isfinite(x[i])) {
      return JK_E_NONFINITE;
    }
  }
  for (i = 1; i < n; i++) {
    if (!(t[i] > t[i - 1])) {
      return JK_E_ARG;
    }
  }
  return JK_OK;
}

/* Overflow from tiny steps is reported, never returned as Inf. */
static int check_result(const double *out, int n) {
  int i;
  for (i = 0; i < n; i++) {
    if (!isfinite(out[i])) {
      return JK_E_ARG;
    }
  }
  return JK_OK;
}

/* Derivative of the parabola through samples i, i+1, i+2 at
 * t[i] + off, where off is given in units of the two steps:
 * off = e1 h1 + e2 h2 (h1 = t[i+1] - t[i], h2 = t[i+2] - t[i+1]).
 * p'(t) = d1 + f012 (2 t - t[i] - t[i+1]) with divided differences. */
static double parabola_slope(const double *t, const double *x, int i, double e1, double e2) {
  double h1 = t[i + 1] - t[i], h2 = t[i + 2] - t[i + 1];
  double d1 = (x[i + 1] - x[i]) / h1, d2 = (x[i + 2] - x[i + 1]) / h2;
  double f012 = (d2 - d1) / (h1 + h2);
  return d1 + f012 * ((2.0 * e1 - 1.0) * h1 + 2.0 * e2 * h2);
}

int jk_diff(const double *t, const double *x, int n, double *dx) {
  int i, rc = check_series(t, x, n, dx);
  if (rc) {
    return rc;
  }
  dx[0] = parabola_slope(t, x, 0, 0.0, 0.0);
  for (i = 1; i < n - 1; i++) {
    dx[i] = parabola_slope(t, x, i - 1, 1.0, 0.0);
  }
  dx[n - 1] = parabola_slope(t, x, n - 3, 1.0, 1.0);
  return check_result(dx, n);
}

/* Second derivative of the parabola through samples i, i+1, i+2. */
static double parabola_curv(const double *t, const double *x, int i) {
  double h1 = t[i + 1] - t[i], h2 = t[i + 2] - t[i + 1];
  return 2.0 * ((x[i + 2] - x[i + 1]) / h2 - (x[i + 1] - x[i]) / h1) / (h1 + h2);
}

/* Second derivative of the cubic through samples i .. i+3 at sample i + at:
 * p''(t) = 2 f012 + 2 f0123 ((t - t0) + (t - t1) + (t - t2)). */
static double cubic_curv(const double *t, const double *x, int i, int at) {
  double c012 = parabola_curv(t, x, i), c123 = parabola_curv(t, x, i + 1);
  double f0123 = 0.5 * (c123 - c012) / (t[i + 3] - t[i]);
  double ta = t[i + at];
  double s = (ta - t[i]) + (ta - t[i + 1]) + (ta - t[i + 2]);
  return c012 + 2.0 * f0123 * s;
}

int jk_diff2(const double *t, const double *x, int n, double *ddx) {
  int i, rc = check_series(t, x, n, ddx);
  if (rc) {
    return rc;
  }
  for (i = 1; i < n - 1; i++) {
    ddx[i] = parabola_curv(t, x, i - 1);
  }
  if (n >= 4) {
    ddx[0] = cubic_curv(t, x, 0, 0);
    ddx[n - 1] = cubic_curv(t, x, n - 4, 3);
  } else {
    ddx[0] = ddx[2] = ddx[1];
  }
  return check_result(ddx, n);
}

int jk_causal_diff_reset(jk_causal_diff *d, double h, double x0) {
  if (!d || !isfinite(h) || !(h > 0.0)) {
    return JK_E_ARG;
  }
  if (!isfinite(x0)) {
    return JK_E_NONFINITE;
  }
  d->h = h;
  d->x1 = x0;
  d->x2 = x0;
  return JK_OK;
}

double jk_causal_diff_step(jk_causal_diff *d, double x) {
  /* 1.5 x - 2 x1 + 0.5 x2 written with differences: exact 0 for a constant
   * and no cancellation of a large offset */
  double dx = (1.5 * (x - d->x1) - 0.5 * (d->x1 - d->x2)) / d->h;
  d->x2 = d->x1;
  d->x1 = x;
  return dx;
}

int jk_causal_vdiff_reset(jk_causal_vdiff *d, double x0) {
  if (!d) {
    return JK_E_ARG;
  }
  if (!isfinite(x0)) {
    return JK_E_NONFINITE;
  }
  d->x1 = x0;
  d->x2 = x0;
  d->h2 = 0.0;
  return JK_OK;
}

double jk_causal_vdiff_step(jk_causal_vdiff *d, double dt, double x) {
  double h2 = d->h2 > 0.0 ? d->h2 : dt;
  double s1 = (x - d->x1) / dt, s2 = (d->x1 - d->x2) / h2;
  double dx = s1 + dt * (s1 - s2) / (dt + h2);
  d->x2 = d->x1;
  d->x1 = x;
  d->h2 = dt;
  return dx;
}
