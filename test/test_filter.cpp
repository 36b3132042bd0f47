// src/core/filter.c (include/jk/filter.h). Oracles: the analytic
// Butterworth magnitude, the analytic DC group delay, H(e^jw) evaluated here
// from the coefficients with std::complex, closed-form derivatives of
// polynomials and sin, Winter's published correction factor.
#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "jk/filter.h"

namespace {

using cplx = std::complex<double>;
const double kPi = 3.14159265358979323846;
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// cutoff / sample rate ratios from 6 Hz at 1.2 kHz to near Nyquist
const double kCutoffRatios[] = {0.005, 0.02, 0.1, 0.25, 0.45};

// H(e^{j 2 pi f/fs}) from the sections
cplx response(const jk_butter &f, double freq_hz) {
  cplx zi = std::polar(1.0, -2.0 * kPi * freq_hz / f.sample_hz);
  cplx h = 1.0;
  for (int i = 0; i < f.nsec; i++) {
    const jk_biquad &q = f.sec[i];
    h *= (q.b0 + zi * (q.b1 + zi * q.b2)) / (1.0 + zi * (q.a1 + zi * q.a2));
  }
  return h;
}

// the analytic digital Butterworth magnitude
double butter_mag(double freq_hz, double cutoff_hz, double fs, int order) {
  double r = std::tan(kPi * freq_hz / fs) / std::tan(kPi * cutoff_hz / fs);
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2.0 * order));
}

// poles: roots of z^2 + a1 z + a2 (z + a1 for a first-order section)
std::vector<cplx> poles(const jk_butter &f) {
  std::vector<cplx> p;
  for (int i = 0; i < f.nsec; i++) {
    const jk_biquad &q = f.sec[i];
    if (q.a2 == 0.0 && q.b2 == 0.0) {
      p.push_back(-q.a1);
    } else {
      cplx s = std::sqrt(cplx(q.a1 * q.a1 - 4.0 * q.a2));
      p.push_back(0.5 * (-q.a1 + s));
      p.push_back(0.5 * (-q.a1 - s));
    }
  }
  return p;
}

// samples after which the slowest pole has decayed below 1e-13, so a start-up
// transient (input amplitude times residues, << 1e3) is below 1e-10
int settle_samples(const jk_butter &f) {
  double r = 0.0;
  for (cplx p : poles(f)) {
    r = std::max(r, std::abs(p));
  }
  return static_cast<int>(std::ceil(std::log(1e-13) / std::log(r)));
}

jk_butter design(int order, double cutoff_hz, double fs, bool zerolag = false) {
  jk_butter f;
  int rc = zerolag ? jk_butter_lowpass_zerolag(&f, order, cutoff_hz, fs)
                   : jk_butter_lowpass(&f, order, cutoff_hz, fs);
  EXPECT_EQ(rc, JK_OK) << "order " << order << " cutoff " << cutoff_hz;
  return f;
}

std::vector<double> filtfilt(const jk_butter &f, const std::vector<double> &x) {
  std::vector<double> y(x.size()), work(JK_FILTFILT_WORK(x.size()));
  EXPECT_EQ(jk_filtfilt(&f, x.data(), static_cast<int>(x.size()), y.data(),
                        work.data()),
            JK_OK);
  return y;
}

// Magnitude at 197 frequencies, orders 1..16, five cutoffs. Tolerance 1e-9
// relative: coefficient rounding (1e-16) is amplified by at most ~1/omega^2
// (~1e3 at the lowest cutoff) per section near DC and by 1/cos^2(w/2) near
// Nyquist (~1e3 at 0.49 fs), leaving >100x margin; a wrong pole angle or a
// missing prewarp gives errors of 1e-3 and more.
TEST(ButterDesign, MagnitudeMatchesAnalyticButterworth) {
  const double fs = 1000.0;
  for (int order = 1; order <= JK_BUTTER_MAX_ORDER; order++) {
    for (double ratio : kCutoffRatios) {
      jk_butter f = design(order, ratio * fs, fs);
      EXPECT_EQ(f.order, order);
      EXPECT_EQ(f.nsec, (order + 1) / 2);
      EXPECT_NEAR(f.cutoff_hz, ratio * fs, 1e-12 * fs);
      for (int k = 1; k <= 197; k++) {
        double freq = 0.49 * fs * k / 197.0;
        double want = butter_mag(freq, ratio * fs, fs, order);
        double got = std::abs(response(f, freq));
        EXPECT_NEAR(got / want, 1.0, 1e-9)
            << "order " << order << " fc/fs " << ratio << " f " << freq;
      }
      EXPECT_NEAR(std::abs(response(f, ratio * fs)), std::sqrt(0.5), 1e-12);
    }
  }
}

// DC gain 1 to 1e-10 (rounding ~1e-16 / omega^2 per section, <1e-11 here) and
// every pole strictly inside the unit circle.
TEST(ButterDesign, UnitDcGainAndStablePoles) {
  for (int order = 1; order <= JK_BUTTER_MAX_ORDER; order++) {
    for (double ratio : kCutoffRatios) {
      jk_butter f = design(order, ratio * 200.0, 200.0);
      cplx dc = response(f, 0.0);
      EXPECT_NEAR(dc.real(), 1.0, 1e-10);
      EXPECT_EQ(dc.imag(), 0.0);
      std::vector<cplx> p = poles(f);
      EXPECT_EQ(static_cast<int>(p.size()), order);
      for (cplx z : p) {
        EXPECT_LT(std::abs(z), 1.0) << "order " << order << " fc/fs " << ratio;
      }
    }
  }
}

TEST(ButterDesign, RejectsBadArguments) {
  struct Case {
    int order;
    double fc, fs;
  } bad[] = {{0, 10, 100},   {17, 10, 100},  {-1, 10, 100}, {2, 0, 100},
             {2, -1, 100},   {2, 50, 100},   {2, 60, 100},  {2, kNan, 100},
             {2, kInf, 100}, {2, 10, kNan},  {2, 10, kInf}, {2, 10, 0},
             {2, 10, -100},  {2, -10, -100}, {4, 0.99e-6, 1.0}};
  for (bool zerolag : {false, true}) {
    for (const Case &c : bad) {
      jk_butter f, before;
      std::memset(&f, 0x5a, sizeof f);
      before = f;
      int rc = zerolag ? jk_butter_lowpass_zerolag(&f, c.order, c.fc, c.fs)
                       : jk_butter_lowpass(&f, c.order, c.fc, c.fs);
      EXPECT_EQ(rc, JK_E_ARG) << c.order << " " << c.fc << " " << c.fs;
      EXPECT_EQ(std::memcmp(&f, &before, sizeof f), 0) << "changed on error";
    }
    EXPECT_EQ(zerolag ? jk_butter_lowpass_zerolag(nullptr, 2, 10, 100)
                      : jk_butter_lowpass(nullptr, 2, 10, 100),
              JK_E_ARG);
  }
}

// The lowest accepted cutoff still gives a stable filter with DC gain 1 and
// the -3 dB point in place (to 1e-4: rounding ~1e-16 (fs/fc)^2 ~ 1e-5).
TEST(ButterDesign, LowestCutoffStillAccurate) {
  for (int order : {1, 2, 16}) {
    jk_butter f = design(order, JK_BUTTER_MIN_RATIO, 1.0);
    for (cplx z : poles(f)) {
      EXPECT_LT(std::abs(z), 1.0) << "order " << order;
    }
    EXPECT_NEAR(std::abs(response(f, 0.0)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(response(f, JK_BUTTER_MIN_RATIO)), std::sqrt(0.5), 1e-4);
  }
}

// Winter (2009) sec. 3.4.4: a second-order filter run twice needs its cutoff
// corrected by 0.802 (published to three digits, hence 5e-4).
TEST(ButterZeroLag, WinterCorrectionForSecondOrder) {
  const double fs = 100.0, fc = 6.0;
  jk_butter f = design(2, fc, fs, true);
  double c = std::tan(kPi * fc / fs) / std::tan(kPi * f.cutoff_hz / fs);
  EXPECT_NEAR(c, 0.802, 5e-4);
}

// The forward-backward magnitude |H|^2 is 1/sqrt(2) at the stated cutoff for
// every order (same rounding argument as the magnitude test).
TEST(ButterZeroLag, CombinedResponseIsMinus3dBAtCutoff) {
  const double fs = 1000.0;
  for (int order = 1; order <= JK_BUTTER_MAX_ORDER; order++) {
    for (double ratio : kCutoffRatios) {
      jk_butter f = design(order, ratio * fs, fs, true);
      EXPECT_GT(f.cutoff_hz, ratio * fs);
      EXPECT_LT(f.cutoff_hz, 0.5 * fs);
      EXPECT_NEAR(std::norm(response(f, ratio * fs)), std::sqrt(0.5), 1e-9)
          << "order " << order << " fc/fs " << ratio;
    }
  }
}

// After the start-up transient the causal filter's output to a sinusoid is
// |H| sin(w k + arg H), H from the coefficients. Tolerance 1e-9: the transient
// is below 1e-10 after settle_samples, rounding is ~1e-13.
TEST(ButterCausal, SinusoidMatchesFrequencyResponse) {
  const double fs = 500.0;
  for (int order : {1, 2, 3, 4, 8, 16}) {
    for (double ratio : {0.02, 0.1, 0.3}) {
      jk_butter f = design(order, ratio * fs, fs);
      int settle = settle_samples(f);
      for (double rel : {0.3, 1.0, 1.4}) {
        double freq = rel * ratio * fs;
        double w = 2.0 * kPi * freq / fs;
        cplx h = response(f, freq);
        jk_butter_state st;
        ASSERT_EQ(jk_butter_reset(&f, &st, 0.0), JK_OK);
        for (int k = 0; k < settle + 300; k++) {
          double y = jk_butter_step(&f, &st, std::sin(w * k));
          if (k >= settle) {
            ASSERT_NEAR(y, std::abs(h) * std::sin(w * k + std::arg(h)), 1e-9)
                << "order " << order << " fc/fs " << ratio << " f/fc " << rel;
          }
        }
      }
    }
  }
}

// The documented lag: a ramp comes out shifted by
// 1 / (2 tan(pi fc/fs) sin(pi / (2 order))) samples (the analog prototype's
// DC group delay sum 1/(omega sin) over its poles, halved by the bilinear map).
TEST(ButterCausal, RampLagsByDocumentedGroupDelay) {
  const double fs = 1000.0;
  for (int order = 1; order <= JK_BUTTER_MAX_ORDER; order++) {
    for (double ratio : {0.006, 0.05, 0.2}) {
      jk_butter f = design(order, ratio * fs, fs);
      double tau = 1.0 / (2.0 * std::tan(kPi * ratio) *
                          std::sin(kPi / (2.0 * order)));
      EXPECT_NEAR(jk_butter_delay(&f) * fs, tau, 1e-12 * tau);
      int settle = settle_samples(f);
      jk_butter_state st;
      ASSERT_EQ(jk_butter_reset(&f, &st, 0.0), JK_OK);
      double y = 0.0;
      int k;
      for (k = 0; k <= settle; k++) {
        y = jk_butter_step(&f, &st, 0.01 * k);
      }
      // slope 0.01 per sample: y = 0.01 (k - tau); transient < 1e-10 * tau
      EXPECT_NEAR((k - 1) - y / 0.01, tau, 1e-7 * tau)
          << "order " << order << " fc/fs " << ratio;
    }
  }
}

TEST(ButterCausal, ResetGivesExactSteadyState) {
  for (int order : {1, 2, 5, 16}) {
    jk_butter f = design(order, 6.0, 1000.0);
    for (double x0 : {0.0, 1.2345e3, -7.1e-3, 3.0e8, -2.5}) {
      jk_butter_state st;
      ASSERT_EQ(jk_butter_reset(&f, &st, x0), JK_OK);
      for (int k = 0; k < 2000; k++) {
        ASSERT_EQ(jk_butter_step(&f, &st, x0), x0) << "order " << order;
      }
    }
  }
}

TEST(ButterCausal, ResetRejectsBadArguments) {
  jk_butter f = design(2, 6.0, 100.0);
  jk_butter_state st, before;
  ASSERT_EQ(jk_butter_reset(&f, &st, 1.0), JK_OK);
  before = st;
  EXPECT_EQ(jk_butter_reset(&f, &st, kNan), JK_E_NONFINITE);
  EXPECT_EQ(jk_butter_reset(&f, &st, -kInf), JK_E_NONFINITE);
  EXPECT_EQ(std::memcmp(&st, &before, sizeof st), 0) << "changed on error";
  EXPECT_EQ(jk_butter_reset(nullptr, &st, 1.0), JK_E_ARG);
  EXPECT_EQ(jk_butter_reset(&f, nullptr, 1.0), JK_E_ARG);
  jk_butter undesigned;
  std::memset(&undesigned, 0, sizeof undesigned);
  EXPECT_EQ(jk_butter_reset(&undesigned, &st, 1.0), JK_E_ARG);
}

// Zero phase: in the interior (edge transients decayed, < 1e-10) a sinusoid
// comes out in phase with amplitude |H|^2 of the analytic formula. Tolerance
// 1e-9 as for the causal sinusoid.
TEST(FiltFilt, ZeroPhaseAndSquaredMagnitude) {
  const double fs = 1000.0;
  for (int order : {1, 2, 4, 8}) {
    for (double ratio : {0.02, 0.1}) {
      for (bool zerolag : {false, true}) {
        jk_butter f = design(order, ratio * fs, fs, zerolag);
        int settle = settle_samples(f);
        int n = 2 * settle + 400;
        for (double rel : {0.5, 1.0, 1.3}) {
          double w = 2.0 * kPi * rel * ratio;
          std::vector<double> x(n);
          for (int k = 0; k < n; k++) {
            x[k] = std::sin(w * k + 0.3);
          }
          std::vector<double> y = filtfilt(f, x);
          double g = butter_mag(rel * ratio * fs, f.cutoff_hz, fs, order);
          if (zerolag && rel == 1.0) {
            EXPECT_NEAR(g * g, std::sqrt(0.5), 1e-12);
          }
          for (int k = settle; k < n - settle; k++) {
            ASSERT_NEAR(y[k], g * g * x[k], 1e-9)
                << "order " << order << " fc/fs " << ratio << " f/fc " << rel
                << " k " << k;
          }
        }
      }
    }
  }
}

// A constant comes out exactly; a straight line to rounding, including at
// the edges and for n too short for the full padding. The filter state holds
// values of the size of the lag offset slope * tau (tau the group delay in
// samples); their rounding, amplified by the recursion, was seen up to
// 8e-12 slope * tau, hence 5e-11 slope * tau plus 1e-14 |x| for the samples
// themselves. The low cutoffs make tau (up to ~3000 samples) far longer than
// the padding, so a constant steady-state start (scipy's) would leave edge
// errors of order slope * tau, 1e10 times the tolerance.
TEST(FiltFilt, ConstantAndLinePassUnchanged) {
  const double fs = 1000.0, slope = -2.25 / fs;  // per sample
  for (int order : {1, 2, 4, 16}) {
    for (double fc : {0.5, 6.0, 100.0, 400.0}) {
      jk_butter f = design(order, fc, fs, true);
      double tau = 1.0 / (2.0 * std::tan(kPi * f.cutoff_hz / fs) *
                          std::sin(kPi / (2.0 * order)));
      for (int n : {2, 3, 7, 60, 2000}) {
        std::vector<double> c(n, -4.75), line(n);
        EXPECT_EQ(filtfilt(f, c), c);
        for (int k = 0; k < n; k++) {
          line[k] = 3.5 + slope * k;
        }
        std::vector<double> y = filtfilt(f, line);
        for (int k = 0; k < n; k++) {
          ASSERT_NEAR(y[k], line[k], 5e-11 * std::abs(slope) * tau + 1e-14 * 3.5)
              << "order " << order << " fc " << fc << " n " << n << " k " << k;
        }
      }
    }
  }
}

TEST(FiltFilt, OutputMayAliasInput) {
  jk_butter f = design(3, 8.0, 200.0, true);
  std::vector<double> x(300);
  for (size_t k = 0; k < x.size(); k++) {
    x[k] = std::sin(0.05 * k) + 0.3 * std::cos(1.9 * k);
  }
  std::vector<double> y = filtfilt(f, x);
  std::vector<double> work(JK_FILTFILT_WORK(x.size()));
  ASSERT_EQ(jk_filtfilt(&f, x.data(), static_cast<int>(x.size()), x.data(),
                        work.data()),
            JK_OK);
  EXPECT_EQ(x, y);
}

// jk_filtfilt writes no more than JK_FILTFILT_WORK(n) doubles of work.
TEST(FiltFilt, StaysWithinDocumentedWork) {
  jk_butter f = design(JK_BUTTER_MAX_ORDER, 5.0, 100.0);
  for (int n : {2, 40, 500}) {
    std::vector<double> x(n, 1.0), y(n);
    std::vector<double> work(JK_FILTFILT_WORK(n) + 64, 12345.0);
    ASSERT_EQ(jk_filtfilt(&f, x.data(), n, y.data(), work.data()), JK_OK);
    for (size_t i = JK_FILTFILT_WORK(n); i < work.size(); i++) {
      ASSERT_EQ(work[i], 12345.0) << "n " << n << " wrote work[" << i << "]";
    }
  }
}

TEST(FiltFilt, RejectsBadInputLeavingOutputUnchanged) {
  jk_butter f = design(2, 6.0, 100.0, true);
  std::vector<double> x(50, 1.0), y(50, 7.0), work(JK_FILTFILT_WORK(50));
  const std::vector<double> y0 = y;
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 0, y.data(), work.data()), JK_E_SIZE);
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 1, y.data(), work.data()), JK_E_SIZE);
  EXPECT_EQ(jk_filtfilt(&f, x.data(), -5, y.data(), work.data()), JK_E_SIZE);
  EXPECT_EQ(jk_filtfilt(&f, x.data(), INT_MAX - 10, y.data(), work.data()),
            JK_E_SIZE);
  EXPECT_EQ(jk_filtfilt(nullptr, x.data(), 50, y.data(), work.data()), JK_E_ARG);
  EXPECT_EQ(jk_filtfilt(&f, nullptr, 50, y.data(), work.data()), JK_E_ARG);
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 50, nullptr, work.data()), JK_E_ARG);
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 50, y.data(), nullptr), JK_E_ARG);
  jk_butter undesigned;
  std::memset(&undesigned, 0, sizeof undesigned);
  EXPECT_EQ(jk_filtfilt(&undesigned, x.data(), 50, y.data(), work.data()),
            JK_E_ARG);
  x[17] = kNan;
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 50, y.data(), work.data()), JK_E_NONFINITE);
  x[17] = kInf;
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 50, y.data(), work.data()), JK_E_NONFINITE);
  // finite but overflowing: the reflection 2 x[0] - x[1] is -3e308
  for (size_t k = 0; k < x.size(); k++) {
    x[k] = k % 2 ? 1e308 : -1e308;
  }
  EXPECT_EQ(jk_filtfilt(&f, x.data(), 50, y.data(), work.data()), JK_E_NONFINITE);
  EXPECT_EQ(y, y0) << "y written on error";
}

// Residual analysis (Winter 2009, sec. 3.4.4.3). The oracle is what the
// method is for: the cutoff it picks from the noisy signal alone should
// recover the clean signal about as well as the best cutoff found with the
// clean signal known.
struct Residual {
  jk_residual_fit fit;
  int rc;
};
Residual residual_cutoff(const std::vector<double> &x, double fs, double max_hz = 0.0,
                         int order = 2) {
  std::vector<double> work(JK_RESIDUAL_WORK(x.size()));
  Residual r{};
  r.rc = jk_residual_cutoff(x.data(), static_cast<int>(x.size()), fs, order, max_hz, work.data(),
                            &r.fit);
  return r;
}

// Gait-like content (harmonics of a 1 Hz stride up to 6 Hz, amplitudes
// falling with frequency) plus white Gaussian noise of standard deviation
// sigma, fixed seed.
std::vector<double> gait_signal(double fs, double seconds, double sigma,
                                std::vector<double> *clean) {
  const int n = static_cast<int>(fs * seconds);
  std::mt19937 rng(20261218);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(n);
  clean->assign(n, 0.0);
  for (int i = 0; i < n; i++) {
    const double t = i / fs;
    for (int h = 1; h <= 6; h++) {
      (*clean)[i] += 0.5 / (h * h) * std::sin(2.0 * kPi * h * t + 0.7 * h);
    }
    x[i] = (*clean)[i] + noise(rng);
  }
  return x;
}

double rms_error(const std::vector<double> &a, const std::vector<double> &b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); i++) {
    s += (a[i] - b[i]) * (a[i] - b[i]);
  }
  return std::sqrt(s / a.size());
}

// At 100 Hz (optical motion capture) and 1 kHz, noise from 0.1 % to 10 % of
// the signal's rms (~0.36): the chosen cutoff's error against the clean
// signal is within 1.4x of the best of a fine grid of cutoffs (measured 1.13
// to 1.30: the method is a heuristic that leans to smoothing, and Winter
// states it as a compromise; a fixed 6 Hz is off by up to 48x over this
// range), and the intercept estimates the noise's rms within 15 % (measured
// 0.96 to 1.00).
TEST(ResidualCutoff, RecoversTheCleanSignalAboutAsWellAsTheBestCutoff) {
  for (double fs : {100.0, 1000.0}) {
    for (double sigma : {0.0004, 0.004, 0.04}) {
      std::vector<double> clean;
      const std::vector<double> x = gait_signal(fs, 10.0, sigma, &clean);
      const Residual r = residual_cutoff(x, fs);
      ASSERT_EQ(r.rc, JK_OK);
      const double got = rms_error(filtfilt(design(2, r.fit.cutoff_hz, fs, true), x), clean);
      double best = std::numeric_limits<double>::infinity(), best_fc = 0.0;
      for (double fc = 1.0; fc < 0.4 * fs; fc *= 1.05) {
        const double e = rms_error(filtfilt(design(2, fc, fs, true), x), clean);
        if (e < best) best = e, best_fc = fc;
      }
      EXPECT_LE(got, 1.4 * best) << fs << " Hz, sigma " << sigma << ": cutoff "
                                 << r.fit.cutoff_hz << " Hz, best " << best_fc << " Hz";
      EXPECT_GT(r.fit.noise_rms, 0.85 * sigma) << fs << " Hz, sigma " << sigma;
      EXPECT_LT(r.fit.noise_rms, 1.15 * sigma) << fs << " Hz, sigma " << sigma;
      EXPECT_LT(r.fit.slope, 0.0);
      EXPECT_EQ(r.fit.fit_from_hz, 0.2 * fs);
      EXPECT_EQ(r.fit.fit_to_hz, 0.4 * fs);
    }
  }
}

// More noise, lower cutoff; the same signal scaled keeps its cutoff (the
// method has no unit).
TEST(ResidualCutoff, FallsWithNoiseAndIgnoresScale) {
  double last = std::numeric_limits<double>::infinity();
  for (double sigma : {0.0001, 0.001, 0.01, 0.1}) {
    std::vector<double> clean;
    std::vector<double> x = gait_signal(200.0, 10.0, sigma, &clean);
    const Residual r = residual_cutoff(x, 200.0);
    ASSERT_EQ(r.rc, JK_OK);
    EXPECT_LT(r.fit.cutoff_hz, last) << sigma;
    last = r.fit.cutoff_hz;
    for (double &v : x) v *= 1000.0;
    const Residual scaled = residual_cutoff(x, 200.0);
    ASSERT_EQ(scaled.rc, JK_OK);
    EXPECT_NEAR(scaled.fit.cutoff_hz, r.fit.cutoff_hz, 1e-3 * r.fit.cutoff_hz) << sigma;
    EXPECT_NEAR(scaled.fit.noise_rms, 1000.0 * r.fit.noise_rms, 1e-9 * scaled.fit.noise_rms);
  }
}

// Nothing to remove: a constant passes every filter unchanged (residual 0
// to rounding), so the lowest cutoff of the range is as good as any and is
// what comes back. Pure noise has no signal to keep: a cutoff near the
// bottom, within 5 % of the 40 Hz top (2000 samples: the intercept's
// sampling error of ~2 % moves the crossing by about that; measured 0.22 Hz).
// max_hz bounds the search.
TEST(ResidualCutoff, EdgesOfTheRange) {
  const std::vector<double> constant(500, 2.5);
  Residual r = residual_cutoff(constant, 100.0);
  ASSERT_EQ(r.rc, JK_OK);
  EXPECT_EQ(r.fit.cutoff_hz, 0.04);
  EXPECT_LT(r.fit.noise_rms, 1e-12);
  std::vector<double> noise(2000);
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (double &v : noise) v = nd(rng);
  r = residual_cutoff(noise, 100.0);
  ASSERT_EQ(r.rc, JK_OK);
  EXPECT_LT(r.fit.cutoff_hz, 0.05 * 40.0);
  EXPECT_NEAR(r.fit.noise_rms, 1.0, 0.05);
  std::vector<double> clean;
  const std::vector<double> x = gait_signal(1000.0, 5.0, 0.001, &clean);
  r = residual_cutoff(x, 1000.0, 50.0);
  ASSERT_EQ(r.rc, JK_OK);
  EXPECT_LE(r.fit.cutoff_hz, 50.0);
  EXPECT_EQ(r.fit.fit_to_hz, 50.0);
  EXPECT_EQ(r.fit.fit_from_hz, 25.0);
  // a limit above 0.4 fs changes nothing
  const Residual unlimited = residual_cutoff(x, 1000.0), high = residual_cutoff(x, 1000.0, 450.0);
  EXPECT_EQ(std::memcmp(&unlimited.fit, &high.fit, sizeof high.fit), 0);
}

TEST(ResidualCutoff, RejectsBadArgumentsLeavingTheFitUnchanged) {
  std::vector<double> x(100, 1.0), work(JK_RESIDUAL_WORK(100));
  jk_residual_fit fit, before;
  std::memset(&fit, 0x5a, sizeof fit);
  before = fit;
  EXPECT_EQ(jk_residual_cutoff(nullptr, 100, 100.0, 2, 0.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, 0.0, nullptr, &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, 0.0, work.data(), nullptr), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 0, 0.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 17, 0.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 0.0, 2, 0.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, kNan, 2, 0.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, -1.0, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, kInf, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, 1e-4, work.data(), &fit), JK_E_ARG);
  EXPECT_EQ(jk_residual_cutoff(x.data(), 2, 100.0, 2, 0.0, work.data(), &fit), JK_E_SIZE);
  EXPECT_EQ(jk_residual_cutoff(x.data(), INT_MAX - 10, 100.0, 2, 0.0, work.data(), &fit),
            JK_E_SIZE);
  x[50] = kNan;
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, 0.0, work.data(), &fit), JK_E_NONFINITE);
  x[50] = kInf;
  EXPECT_EQ(jk_residual_cutoff(x.data(), 100, 100.0, 2, 0.0, work.data(), &fit), JK_E_NONFINITE);
  EXPECT_EQ(std::memcmp(&fit, &before, sizeof fit), 0) << "fit written on error";
}

// Time grids: uniform, irregular (steps varying by +-50 % sample to sample)
// and smoothly non-uniform (t = u + 0.2 sin u, u uniform).
std::vector<double> grid(int kind, int n, double h) {
  std::vector<double> t(n);
  for (int i = 0; i < n; i++) {
    double u = 0.1 + h * i;
    if (kind == 0) {
      t[i] = u;
    } else if (kind == 1) {
      t[i] = (i == 0) ? 0.1 : t[i - 1] + h * (1.0 + 0.5 * std::sin(7.3 * i));
    } else {
      t[i] = u + 0.2 * std::sin(u);
    }
  }
  return t;
}

double max_abs_err(const std::vector<double> &got, const std::vector<double> &want,
                   int from, int to) {
  double e = 0.0;
  for (int i = from; i < to; i++) {
    e = std::max(e, std::abs(got[i] - want[i]));
  }
  return e;
}

// Quadratics are differentiated exactly (rounding only: ~1e-16 |x| / h^2
// relative to x'' = 3.4 is ~1e-11, hence 1e-9), for every grid and n >= 3.
TEST(Diff, ExactForQuadratics) {
  for (int kind = 0; kind < 3; kind++) {
    for (int n : {3, 4, 5, 50}) {
      std::vector<double> t = grid(kind, n, 0.01), x(n), dx(n), ddx(n);
      for (int i = 0; i < n; i++) {
        x[i] = 2.0 - 3.0 * t[i] + 1.7 * t[i] * t[i];
      }
      ASSERT_EQ(jk_diff(t.data(), x.data(), n, dx.data()), JK_OK);
      ASSERT_EQ(jk_diff2(t.data(), x.data(), n, ddx.data()), JK_OK);
      for (int i = 0; i < n; i++) {
        double want = -3.0 + 3.4 * t[i];
        EXPECT_NEAR(dx[i], want, 1e-9 * std::abs(want))
            << "grid " << kind << " n " << n << " i " << i;
        EXPECT_NEAR(ddx[i], 3.4, 1e-9 * 3.4)
            << "grid " << kind << " n " << n << " i " << i;
      }
    }
  }
}

// The four-point end formula of jk_diff2 is exact for cubics on any grid
// (rounding ~1e-16 |x| / h^3 * h ~ 1e-10 relative to x'' ~ 5).
TEST(Diff, SecondDerivativeEndsExactForCubics) {
  for (int kind = 0; kind < 3; kind++) {
    const int n = 30;
    std::vector<double> t = grid(kind, n, 0.02), x(n), ddx(n);
    for (int i = 0; i < n; i++) {
      x[i] = 1.0 + t[i] * (0.5 + t[i] * (-2.0 + 4.0 * t[i]));
    }
    ASSERT_EQ(jk_diff2(t.data(), x.data(), n, ddx.data()), JK_OK);
    for (int i : {0, n - 1}) {
      double want = -4.0 + 24.0 * t[i];
      EXPECT_NEAR(ddx[i], want, 1e-8 * std::abs(want)) << "grid " << kind
                                                       << " i " << i;
    }
  }
}

// Second order: halving the step divides the error by ~4 (accepted 3.5..4.5:
// with 3h <= 0.075 the next error term moves the ratio by < 0.3), separately
// for the interior and for the end samples, on uniform and smooth grids.
TEST(Diff, SecondOrderConvergenceOnSine) {
  for (int kind : {0, 2}) {
    double prev[4] = {0, 0, 0, 0};
    for (int level = 0; level < 4; level++) {
      int n = 80 * (1 << level) + 1;
      std::vector<double> t = grid(kind, n, 2.0 / (n - 1)), x(n), dx(n), ddx(n),
                          d1(n), d2(n);
      for (int i = 0; i < n; i++) {
        x[i] = std::sin(3.0 * t[i]);
        d1[i] = 3.0 * std::cos(3.0 * t[i]);
        d2[i] = -9.0 * x[i];
      }
      ASSERT_EQ(jk_diff(t.data(), x.data(), n, dx.data()), JK_OK);
      ASSERT_EQ(jk_diff2(t.data(), x.data(), n, ddx.data()), JK_OK);
      double err[4] = {
          max_abs_err(dx, d1, 1, n - 1),
          std::max(std::abs(dx[0] - d1[0]), std::abs(dx[n - 1] - d1[n - 1])),
          max_abs_err(ddx, d2, 1, n - 1),
          std::max(std::abs(ddx[0] - d2[0]), std::abs(ddx[n - 1] - d2[n - 1]))};
      for (int j = 0; j < 4; j++) {
        if (level > 0) {
          EXPECT_NEAR(prev[j] / err[j], 4.0, 0.5)
              << "grid " << kind << " quantity " << j << " level " << level;
        }
        prev[j] = err[j];
      }
    }
  }
}

TEST(Diff, RejectsBadInput) {
  std::vector<double> t = {0.0, 0.1, 0.2, 0.3}, x = {1, 2, 3, 4}, out(4, 9.0);
  for (auto fn : {jk_diff, jk_diff2}) {
    EXPECT_EQ(fn(t.data(), x.data(), 2, out.data()), JK_E_SIZE);
    EXPECT_EQ(fn(t.data(), x.data(), 0, out.data()), JK_E_SIZE);
    EXPECT_EQ(fn(t.data(), x.data(), -1, out.data()), JK_E_SIZE);
    EXPECT_EQ(fn(nullptr, x.data(), 4, out.data()), JK_E_ARG);
    EXPECT_EQ(fn(t.data(), nullptr, 4, out.data()), JK_E_ARG);
    EXPECT_EQ(fn(t.data(), x.data(), 4, nullptr), JK_E_ARG);
    for (double bad_t2 : {0.1, 0.05, -1.0}) {  // repeated, decreasing
      std::vector<double> tb = t;
      tb[2] = bad_t2;
      EXPECT_EQ(fn(tb.data(), x.data(), 4, out.data()), JK_E_ARG) << bad_t2;
    }
    std::vector<double> tn = t, xn = x;
    tn[1] = kNan;
    EXPECT_EQ(fn(tn.data(), x.data(), 4, out.data()), JK_E_NONFINITE);
    xn[3] = -kInf;
    EXPECT_EQ(fn(t.data(), xn.data(), 4, out.data()), JK_E_NONFINITE);
    // steps of 1e-320 s: the derivative overflows, reported, not returned
    std::vector<double> tiny = {0.0, 1e-320, 2e-320, 3e-320};
    EXPECT_EQ(fn(tiny.data(), x.data(), 4, out.data()), JK_E_ARG);
  }
}

// From the third sample on the estimate is exact for quadratics at the newest
// sample (rounding ~1e-16 |x| / h ~ 1e-12 relative).
TEST(CausalDiff, ExactForQuadraticsAtNewestSample) {
  const double h = 1e-3;
  auto x = [](double t) { return 0.4 + 1.5 * t - 7.0 * t * t; };
  jk_causal_diff d;
  ASSERT_EQ(jk_causal_diff_reset(&d, h, x(0.0)), JK_OK);
  for (int k = 1; k < 500; k++) {
    double dx = jk_causal_diff_step(&d, x(k * h));
    if (k >= 3) {
      double want = 1.5 - 14.0 * k * h;
      ASSERT_NEAR(dx, want, 1e-9 * std::max(1.0, std::abs(want))) << k;
    }
  }
}

TEST(CausalDiff, ResetStartsWithoutSpike) {
  jk_causal_diff d;
  ASSERT_EQ(jk_causal_diff_reset(&d, 0.01, 123.456), JK_OK);
  for (int k = 0; k < 10; k++) {
    EXPECT_EQ(jk_causal_diff_step(&d, 123.456), 0.0);
  }
}

// The documented response to e^{jwk}: gain (w/h)(1 + w^2/3), phase lag w^3/4.
// The next terms (found by series expansion) are -0.12 w^4 and -0.13 w^5, so
// the tolerances are 0.2 w^4 and 0.2 w^5.
TEST(CausalDiff, DocumentedGainAndDelay) {
  const double h = 0.002;
  for (double w : {0.02, 0.063, 0.2, 0.4}) {
    jk_causal_diff dc, ds;
    ASSERT_EQ(jk_causal_diff_reset(&dc, h, 1.0), JK_OK);
    ASSERT_EQ(jk_causal_diff_reset(&ds, h, 0.0), JK_OK);
    cplx out;
    const int k_end = 5;
    for (int k = 1; k <= k_end; k++) {
      out = cplx(jk_causal_diff_step(&dc, std::cos(w * k)),
                 jk_causal_diff_step(&ds, std::sin(w * k)));
    }
    cplx H = out * std::polar(1.0, -w * k_end);  // FIR: steady after 2 samples
    EXPECT_NEAR(std::abs(H) * h / w, 1.0 + w * w / 3.0, 0.2 * std::pow(w, 4));
    EXPECT_NEAR(kPi / 2 - std::arg(H), std::pow(w, 3) / 4.0, 0.2 * std::pow(w, 5));
  }
}

// Documented white-noise gain 2.55 / h: the impulse response's energy.
TEST(CausalDiff, DocumentedNoiseGain) {
  const double h = 0.01;
  jk_causal_diff d;
  ASSERT_EQ(jk_causal_diff_reset(&d, h, 0.0), JK_OK);
  double energy = 0.0;
  for (int k = 0; k < 6; k++) {
    double dx = jk_causal_diff_step(&d, k == 0 ? 1.0 : 0.0);
    energy += dx * dx;
  }
  EXPECT_NEAR(std::sqrt(energy) * h, 2.55, 0.005);
}

TEST(CausalDiff, ResetRejectsBadArguments) {
  jk_causal_diff d = {0.5, 1.0, 2.0}, before = d;
  EXPECT_EQ(jk_causal_diff_reset(&d, 0.0, 1.0), JK_E_ARG);
  EXPECT_EQ(jk_causal_diff_reset(&d, -0.1, 1.0), JK_E_ARG);
  EXPECT_EQ(jk_causal_diff_reset(&d, kNan, 1.0), JK_E_ARG);
  EXPECT_EQ(jk_causal_diff_reset(&d, kInf, 1.0), JK_E_ARG);
  EXPECT_EQ(jk_causal_diff_reset(&d, 0.1, kNan), JK_E_NONFINITE);
  EXPECT_EQ(std::memcmp(&d, &before, sizeof d), 0) << "changed on error";
  EXPECT_EQ(jk_causal_diff_reset(nullptr, 0.1, 1.0), JK_E_ARG);
}

// Steps drawn from 0.05 h .. 3 h (bursts and gaps of a jittery network
// stream). Oracle: the analytic derivative. From the second step after the
// reset all three samples are real, so a quadratic is differentiated exactly
// (rounding: ~1e-16 |x| / min step ~ 1e-11 relative here).
TEST(CausalVDiff, ExactForQuadraticsWithAnySteps) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> step(0.05e-3, 3e-3);
  auto x = [](double t) { return 0.4 + 1.5 * t - 7.0 * t * t; };
  double t = 0.0;
  jk_causal_vdiff d;
  ASSERT_EQ(jk_causal_vdiff_reset(&d, x(t)), JK_OK);
  for (int k = 1; k < 500; k++) {
    const double dt = step(rng);
    t += dt;
    const double dx = jk_causal_vdiff_step(&d, dt, x(t));
    if (k >= 2) {
      ASSERT_NEAR(dx, 1.5 - 14.0 * t, 1e-9) << k;
    }
  }
}

// For a cubic the estimate is low by exactly x''' h1 (h1 + h2) / 6 (the
// documented term is the whole error: the fourth derivative is 0); rounding
// 1e-9 of the derivative, which is ~3 at t ~ 1.
TEST(CausalVDiff, CubicErrorIsDocumented) {
  auto x = [](double t) { return 0.5 * t * t * t; };  // x''' = 3
  const double steps[] = {0.01, 0.03, 0.002, 0.02, 0.05, 0.001};
  double t = 1.0, h2 = 0.0;
  jk_causal_vdiff d;
  ASSERT_EQ(jk_causal_vdiff_reset(&d, x(t)), JK_OK);
  for (int k = 0; k < 6; k++) {
    const double h1 = steps[k];
    t += h1;
    const double dx = jk_causal_vdiff_step(&d, h1, x(t));
    if (k >= 1) {
      EXPECT_NEAR(1.5 * t * t - dx, 3.0 * h1 * (h1 + h2) / 6.0, 1e-9) << k;
    }
    h2 = h1;
  }
}

// Uniform steps: the jk_causal_diff formula, written differently (rounding).
TEST(CausalVDiff, UniformStepsMatchFixedStepDifferentiator) {
  const double h = 0.004;
  jk_causal_diff u;
  jk_causal_vdiff v;
  ASSERT_EQ(jk_causal_diff_reset(&u, h, 0.3), JK_OK);
  ASSERT_EQ(jk_causal_vdiff_reset(&v, 0.3), JK_OK);
  for (int k = 1; k < 200; k++) {
    const double x = 0.3 + std::sin(0.05 * k) + 0.1 * std::cos(1.3 * k);
    const double a = jk_causal_diff_step(&u, x), b = jk_causal_vdiff_step(&v, h, x);
    ASSERT_NEAR(a, b, 1e-12 * std::max(1.0, std::abs(a))) << k;
  }
}

TEST(CausalVDiff, ResetStartsWithoutSpikeAndRejectsBadArguments) {
  jk_causal_vdiff d;
  ASSERT_EQ(jk_causal_vdiff_reset(&d, 123.456), JK_OK);
  for (double dt : {0.01, 0.003, 0.02}) {
    EXPECT_EQ(jk_causal_vdiff_step(&d, dt, 123.456), 0.0);
  }
  jk_causal_vdiff before = d;
  EXPECT_EQ(jk_causal_vdiff_reset(&d, kNan), JK_E_NONFINITE);
  EXPECT_EQ(jk_causal_vdiff_reset(&d, kInf), JK_E_NONFINITE);
  EXPECT_EQ(std::memcmp(&d, &before, sizeof d), 0) << "changed on error";
  EXPECT_EQ(jk_causal_vdiff_reset(nullptr, 1.0), JK_E_ARG);
}

}  // namespace
