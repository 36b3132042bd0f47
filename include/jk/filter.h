/* joint_kinetics C core: signal processing for measured joint data.
 *
 * - Butterworth low-pass filters of order 1..16, designed by the bilinear
 *   transform with frequency prewarping and realised as cascaded second-order
 *   sections (one first-order section for odd orders): a direct high-order
 *   polynomial loses all accuracy at the low cutoff/sample ratios typical of
 *   motion capture (6 Hz at 1 kHz), sections keep it.
 * - Causal filtering sample by sample for real time (jk_butter_step), and
 *   zero-lag forward-backward filtering of recorded arrays (jk_filtfilt).
 * - Differentiation of recorded signals with non-uniform time stamps
 *   (jk_diff, jk_diff2) and causal differentiators for real time, for a
 *   fixed (jk_causal_diff) and for a varying step (jk_causal_vdiff).
 *
 * Units: frequencies in Hz, times in s; signals in any unit, derivatives in
 * that unit per s (per s^2). Nothing here allocates: filters and states are
 * fixed-size structs the caller owns (zero-initialise or design/reset them),
 * jk_filtfilt takes a caller-provided work buffer. Functions return JK_OK or a
 * negative JK_E code from jk/model.h (no jk_data here, hence no message; each
 * code's meaning is listed per function). The array functions never return
 * NaN or Inf in their outputs: such a case is reported as an error instead;
 * the real-time step functions do no checks (validate samples first).
 */
#ifndef JK_FILTER_H
#define JK_FILTER_H

#include <stddef.h>

#include "jk/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JK_BUTTER_MAX_ORDER 16
#define JK_BUTTER_MAX_SECTIONS ((JK_BUTTER_MAX_ORDER + 1) / 2)
/* Lowest cutoff / sample rate accepted (0.001 Hz at 1 kHz): the rounded
 * coefficients of pole pairs this close to z = 1 misrepresent the response
 * by ~1e-16 (fs / fc)^2, 1e-5 here and growing 100x per decade below. */
#define JK_BUTTER_MIN_RATIO 1e-6

/* One section: H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
 * A first-order section has b2 = a2 = 0. */
typedef struct jk_biquad {
  double b0, b1, b2, a1, a2;
} jk_biquad;

/* A designed low-pass filter: H(z) = product of sec[0 .. nsec-1]. Each section
 * has unit gain at DC. Read-only after design. */
typedef struct jk_butter {
  int order;                             /* 1..JK_BUTTER_MAX_ORDER */
  int nsec;                              /* (order + 1) / 2 */
  double sample_hz;                      /* sampling rate fs, Hz */
  double cutoff_hz;                      /* -3 dB frequency of ONE pass of this filter, Hz (for a
                                            zero-lag design this is the corrected, higher one) */
  jk_biquad sec[JK_BUTTER_MAX_SECTIONS]; /* first-order section first (odd
                         orders), then pole pairs from most to least damped */
} jk_butter;

/* Designs the digital Butterworth low-pass of the given order whose -3 dB
 * point is cutoff_hz at sampling rate sample_hz:
 *   |H(e^{j 2 pi f / fs})|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^(2 order)).
 * Returns JK_OK, or JK_E_ARG if f is NULL, order is outside
 * 1..JK_BUTTER_MAX_ORDER, sample_hz is not finite and > 0, or cutoff_hz is not
 * finite, >= JK_BUTTER_MIN_RATIO sample_hz and < sample_hz / 2 (Nyquist).
 * *f is unchanged on error. */
int jk_butter_lowpass(jk_butter *f, int order, double cutoff_hz, double sample_hz);

/* Designs the filter to be run forward and backward (jk_filtfilt) so that the
 * COMBINED zero-lag response is -3 dB at cutoff_hz, which is what
 * biomechanists mean by "a 6 Hz zero-lag Butterworth" (Winter 2009,
 * "Biomechanics and Motor Control of Human Movement", 4th ed., sec. 3.4.4).
 * Two passes square the magnitude, so one pass is designed with the higher
 * cutoff fc' given by
 *   tan(pi fc'/fs) = tan(pi fc/fs) / (sqrt(2) - 1)^(1 / (2 order)),
 * which makes |H(fc)|^2 = 1/sqrt(2). For order 2 the factor (sqrt(2) - 1)^(1/4)
 * = 0.802 is Winter's correction; this is its generalisation to any order,
 * exact for the digital filter (the tangent is the bilinear prewarping).
 * f->cutoff_hz holds fc'. Same arguments and errors as jk_butter_lowpass. */
int jk_butter_lowpass_zerolag(jk_butter *f, int order, double cutoff_hz, double sample_hz);

/* Per-channel state of a causal filter: the signal relative to an offset
 * (which makes a constant input pass exactly) and two transposed direct-form
 * II registers per section. One state per channel; use it only with the
 * filter it was reset for. A zero-initialised state is a filter at rest at 0. */
typedef struct jk_butter_state {
  double offset;
  double z[JK_BUTTER_MAX_SECTIONS][2];
} jk_butter_state;

/* Sets state to the steady state of the constant input x0, so that filtering
 * starts without a transient; a constant input x0 then comes out exactly x0.
 * Returns JK_OK, JK_E_ARG if f or state is NULL or f is not a designed filter,
 * JK_E_NONFINITE if x0 is NaN or Inf (state unchanged). */
int jk_butter_reset(const jk_butter *f, jk_butter_state *state, double x0);

/* Filters one sample x (finite) and returns the output for that sample.
 * Causal, so it lags: at low frequency by the group delay
 *   1 / (2 tan(pi fc/fs) sin(pi / (2 order))) samples
 * (fc = f->cutoff_hz; about 1 / (2 pi fc sin(pi / (2 order))) s, 37.5 ms for
 * a 6 Hz second-order filter); a ramp comes out shifted by that much.
 * Real time safe: no checks, no allocation, O(order). A NaN or Inf x enters
 * the state, which then stays non-finite until jk_butter_reset: validate x
 * first. */
double jk_butter_step(const jk_butter *f, jk_butter_state *state, double x);

/* The low-frequency group delay of the causal filter f in seconds,
 *   1 / (2 fs tan(pi fc/fs) sin(pi / (2 order))),
 * the lag of jk_butter_step above (fs = f->sample_hz, fc = f->cutoff_hz).
 * f must be designed. */
double jk_butter_delay(const jk_butter *f);

/* Edge padding of jk_filtfilt for the largest order, and the work size. */
#define JK_FILTFILT_MAX_PAD (3 * (JK_BUTTER_MAX_ORDER + 1))
/* Doubles of work that jk_filtfilt needs for n samples (any order). */
#define JK_FILTFILT_WORK(n) ((size_t)(n) + 2 * (size_t)JK_FILTFILT_MAX_PAD)

/* Zero-lag filtering of the uniformly sampled array x (n samples): f is run
 * forward, then backward over the result, so the phase cancels and the
 * magnitude response is |H|^2 (design f with jk_butter_lowpass_zerolag to get
 * the stated -3 dB cutoff).
 * Edges as in scipy.signal.filtfilt: x is extended at both ends by odd
 * reflection about its end samples (x[-k] = 2 x[0] - x[k]) by
 * padlen = 3 (order + 1) samples, clipped to n - 1, and each pass starts in
 * the steady state of its input. Where scipy takes the steady state of a
 * constant, this takes that of the straight line through the first and last
 * sample of the padding, so that a signal still moving at the edge (a joint
 * angle mid-swing) starts without a transient too; for a constant both agree.
 * A constant comes out exactly, a straight line unchanged to rounding.
 * y (n) may be x itself (or overlap it in any way); work (JK_FILTFILT_WORK(n)
 * doubles) must overlap neither. Signals stored column by column (one
 * contiguous array per channel, as jk_analyze keeps CSV columns) are filtered
 * with one call per column; interleaved data must be gathered first.
 * Returns JK_OK; JK_E_ARG if a pointer is NULL or f is not a designed filter;
 * JK_E_SIZE if n < 2 or n + 2 JK_FILTFILT_MAX_PAD exceeds INT_MAX;
 * JK_E_NONFINITE if x holds NaN or Inf, or values so large (near DBL_MAX)
 * that filtering overflows. On error y is unchanged. */
int jk_filtfilt(const jk_butter *f, const double *x, int n, double *y, double *work);

/* Winter's residual analysis (D. A. Winter, "Biomechanics and Motor Control
 * of Human Movement", 4th ed., 2009, sec. 3.4.4.3): the cutoff of a zero-lag
 * low-pass that takes out about as much as the signal's noise and no more.
 * The residual of a cutoff fc is the rms difference between the signal and
 * its jk_filtfilt at fc (designed with jk_butter_lowpass_zerolag),
 *   R(fc) = sqrt(mean((x - filtfilt_fc(x))^2)),
 * which falls as fc rises. Where fc is above the signal's own content, what
 * the filter removes is noise, and R falls along a straight line; its
 * intercept at 0 Hz estimates the noise's rms. The chosen cutoff is the
 * lowest fc whose residual is no more than that intercept: below it the
 * filter starts to remove signal. */
typedef struct jk_residual_fit {
  double cutoff_hz;   /* the chosen cutoff, Hz */
  double noise_rms;   /* intercept of the noise line, signal unit (>= 0) */
  double slope;       /* of the noise line, signal unit per Hz */
  double fit_from_hz; /* the noise region the line was fitted over, Hz */
  double fit_to_hz;
} jk_residual_fit;

/* Points of the noise line's least-squares fit, spread evenly over
 * [max_hz / 2, max_hz]. */
#define JK_RESIDUAL_FIT_POINTS 10
/* Doubles of work that jk_residual_cutoff needs for n samples. */
#define JK_RESIDUAL_WORK(n) ((size_t)(n) + JK_FILTFILT_WORK(n))

/* The residual-analysis cutoff of the uniformly sampled signal x (n >= 3
 * samples at sample_hz), for zero-lag filters of `order` (each pass, as
 * jk_butter_lowpass_zerolag). The search runs over
 * [max_hz / 1000, max_hz], max_hz = 0.4 sample_hz unless a lower limit > 0 is
 * given (e.g. the rate of another signal that must be filtered alike); the
 * noise line is fitted over its upper half, which therefore must hold only
 * noise: with a few hundred Hz of sampling this holds for human motion
 * (content below ~15 Hz). The cutoff is bisected to 1e-4 of itself. A
 * residual already at or below the intercept at max_hz / 1000 (a signal with
 * no noise and nothing to remove, e.g. a constant or a line) gives that lowest
 * cutoff; pure noise gives one near it (within a few % of max_hz: the
 * intercept's sampling error moves the crossing on a residual that is flat
 * there); one still above it at max_hz (a noise line that
 * rises: not noise) gives max_hz. About 30 jk_filtfilt calls.
 * work (JK_RESIDUAL_WORK(n) doubles) must not overlap x.
 * Returns JK_OK; JK_E_ARG if a pointer is NULL, order is outside
 * 1..JK_BUTTER_MAX_ORDER, sample_hz is not finite and > 0 or max_hz is not
 * finite or negative, or the search range is too low for a filter design
 * (max_hz / 1000 below JK_BUTTER_MIN_RATIO sample_hz); JK_E_SIZE if n < 3 or
 * too large for jk_filtfilt; JK_E_NONFINITE if x holds NaN or Inf or
 * filtering it overflows. *fit is unchanged on error. */
int jk_residual_cutoff(const double *x, int n, double sample_hz, int order, double max_hz,
                       double *work, jk_residual_fit *fit);

/* First derivative dx (n) of samples x (n) at strictly increasing times t (n),
 * second-order accurate for any spacing: inside, the slope at t[i] of the
 * parabola through samples i-1, i, i+1,
 *   dx[i] = (h+ (x[i] - x[i-1]) / h- + h- (x[i+1] - x[i]) / h+) / (h- + h+),
 * h- = t[i] - t[i-1], h+ = t[i+1] - t[i] (the central difference when
 * uniform); at each end the slope at the end sample of the parabola through
 * the three end samples ((-1.5, 2, -0.5) / h when uniform). Exact for
 * quadratics.
 * Keep t small in magnitude (time since the start, not ROS epoch stamps:
 * at 1.7e9 s the spacing itself is only known to ~2e-7 s).
 * Returns JK_OK; JK_E_ARG if a pointer is NULL, t is not strictly increasing,
 * or the steps are so small that the derivative overflows; JK_E_SIZE if n < 3;
 * JK_E_NONFINITE if t or x holds NaN or Inf. dx must not overlap t or x; on
 * error its contents are unspecified (t and x are never modified). */
int jk_diff(const double *t, const double *x, int n, double *dx);

/* Second derivative ddx (n) of x (n) at strictly increasing times t (n).
 * Inside, the parabola's second derivative
 *   ddx[i] = 2 ((x[i+1] - x[i]) / h+ - (x[i] - x[i-1]) / h-) / (h+ + h-):
 * second-order accurate for uniform or smoothly varying spacing (the error
 * has a term (h+ - h-) x'''/3, first order for irregular spacing).
 * At each end (n >= 4) the second derivative at the end sample of the cubic
 * through the four end samples ((2, -5, 4, -1) / h^2 when uniform), second
 * order like the interior; with n = 3 the ends take the parabola's constant
 * value (first order). Exact for quadratics. Same preconditions, errors and
 * advice as jk_diff. */
int jk_diff2(const double *t, const double *x, int n, double *ddx);

/* Causal differentiator for a signal sampled at a fixed interval h:
 *   dx_k = (1.5 x_k - 2 x_{k-1} + 0.5 x_{k-2}) / h,
 * the slope at the newest sample of the parabola through the last three.
 * Delay: none for polynomials up to degree 2 (exact at the newest sample).
 * For a sinusoid of w rad/sample the response is
 * j w (1 + w^2/3 + ...) e^{-j w^3/4 + ...}: the gain is w^2/3 high and the
 * phase lags by w^3/4 rad, an effective delay of w^2/4 samples (10 Hz at
 * 1 kHz: w = 0.063, 0.1 % delay of a sample, 0.13 % gain).
 * Noise: white noise of standard deviation s on x gives
 * sqrt(1.5^2 + 2^2 + 0.5^2) s / h = 2.55 s / h on dx (the central difference
 * gives 0.71 s / h but lags one sample); the gain at Nyquist is 4 / h, so
 * low-pass x first (jk_butter_step). */
typedef struct jk_causal_diff {
  double h;  /* sample interval, s */
  double x1; /* previous sample x_{k-1} */
  double x2; /* the one before, x_{k-2} */
} jk_causal_diff;

/* Sets the interval h (s, finite, > 0) and the history to a signal that has
 * been constant at x0, so the first derivatives carry no start-up spike.
 * Returns JK_OK, JK_E_ARG if d is NULL or h is not finite and > 0,
 * JK_E_NONFINITE if x0 is NaN or Inf (d unchanged on error). */
int jk_causal_diff_reset(jk_causal_diff *d, double h, double x0);

/* Takes the newest sample x (finite) and returns the derivative estimate at
 * it (unit of x per s). Real time safe, no checks. */
double jk_causal_diff_step(jk_causal_diff *d, double x);

/* Causal differentiator for samples at any spacing (jittered stamps): the
 * slope at the newest sample of the parabola through the last three,
 *   dx_k = s1 + h1 (s1 - s2) / (h1 + h2),
 *   s1 = (x_k - x_{k-1}) / h1,  s2 = (x_{k-1} - x_{k-2}) / h2,
 * h1, h2 the last two steps. Exact for quadratics whatever the steps; on a
 * smooth signal the estimate is low by x''' h1 (h1 + h2) / 6 + higher order
 * (exactly that for a cubic); for uniform steps h it is the jk_causal_diff
 * formula, low by h^2 x'''/3. Steps are passed as differences (s, computed exactly from
 * integer stamps) so that large absolute times lose no precision. */
typedef struct jk_causal_vdiff {
  double x1; /* previous sample x_{k-1} */
  double x2; /* the one before, x_{k-2} */
  double h2; /* step from x_{k-2} to x_{k-1}, s; 0 right after a reset */
} jk_causal_vdiff;

/* Sets the history to a signal that has been constant at x0, so the first
 * derivatives carry no start-up spike; a constant history has no spacing, so
 * the first step after a reset takes h2 = h1 (the uniform formula).
 * Returns JK_OK, JK_E_ARG if d is NULL, JK_E_NONFINITE if x0 is NaN or Inf
 * (d unchanged on error). */
int jk_causal_vdiff_reset(jk_causal_vdiff *d, double x0);

/* Takes the newest sample x (finite), dt (s, finite, > 0) after the previous
 * one, and returns the derivative estimate at it (unit of x per s). Real time
 * safe, no checks. */
double jk_causal_vdiff_step(jk_causal_vdiff *d, double dt, double x);

#ifdef __cplusplus
}
#endif
#endif
