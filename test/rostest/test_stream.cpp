// rostest case b (rostest_stream_velocity.test, rostest_stream_position.test):
// a 1 kHz stream of a known motion of arm7,
//   q_j(t) = c_j + A_j sin(w_j t + phi_j),
// published with its exact velocities (private parameter ~with_velocity true)
// or positions only. The published efforts must match the truth
// tau(q, qd, qdd) of the C core at the analytic state within a tolerance
// derived from the node's differentiator; the published velocities and
// accelerations (joint_kinetics topic) are checked the same way.
//
// Where the tolerance comes from. Without low-pass (cutoff_hz 0) the node
// differentiates with the causal three-point differentiator of jk/filter.h,
//   D x_k = (1.5 x_k - 2 x_{k-1} + 0.5 x_{k-2}) / h,
// velocities from positions (when not given) and accelerations from the
// velocities. On a sinusoid of angular frequency w it multiplies by
//   H(w) = (1.5 - 2 e^{-iwh} + 0.5 e^{-2iwh}) / h  instead of  iw
// (no delay for polynomials up to degree 2; for a sinusoid a gain w^2 h^2/3
// high and a phase lag of w^3 h^3 / 4 rad), so once its two-sample memory
// has filled (the first outputs after a start are skipped) the error
// amplitudes are exactly
//   velocity given:  e_qd = 0,               e_qdd = |H(w) - iw| A w
//   positions only:  e_qd = |H(w) - iw| A,   e_qdd = |H(w)^2 + w^2| A.
// (At 1.4 Hz, w h = 0.009: e_qdd is 3e-5 of qdd with velocities given and
// 5e-5 without; a lag of one sample would be w h, ~200 times larger.) The
// effort error is then bounded per joint j by
//   sum_k |M_jk| e_qdd_k + sum_k |dC_j/dqd_k| e_qd_k,
// M from jk_crba and dC/dqd by central differences of jk_coriolis (exact for
// C quadratic in qd). The test allows 1.25 times this bound (the neglected
// second-order Coriolis term, e_qd^2 times the Christoffel symbols, is
// e_qd / 2 qd ~ 1e-5 of the first-order one) plus 1e-9 relative rounding.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <joint_kinetics/JointKinetics.h>

#include "rostest_util.h"

namespace {

constexpr double kHz = 1000.0;
constexpr int kSamples = 1200;  // compared after the first output (1.2 s)
constexpr int kSettle = 10;     // outputs skipped after the first one received
constexpr double kMargin = 1.25;

struct Motion {
  std::vector<double> c, A, w, phi;
  explicit Motion(int n) : c(jkr::fixed_random(11, n, 0.8)), A(n), w(n), phi(n) {
    for (int j = 0; j < n; j++) {
      A[j] = 0.3 + 0.05 * j;
      w[j] = 2 * M_PI * (0.5 + 0.15 * j);  // 0.5 .. 1.4 Hz
      phi[j] = 0.7 * j;
    }
  }
  // analytic q, qd, qdd at t (s)
  void at(double t, std::vector<double> &q, std::vector<double> &qd, std::vector<double> &qdd) const {
    for (size_t j = 0; j < A.size(); j++) {
      const double s = std::sin(w[j] * t + phi[j]), co = std::cos(w[j] * t + phi[j]);
      q[j] = c[j] + A[j] * s;
      qd[j] = A[j] * w[j] * co;
      qdd[j] = -A[j] * w[j] * w[j] * s;
    }
  }
};

// error amplitudes of the node's velocities and accelerations (header comment)
void derivative_errors(const Motion &mo, bool with_velocity, std::vector<double> &e_qd,
                       std::vector<double> &e_qdd) {
  const double h = 1.0 / kHz;
  const std::complex<double> I(0, 1);
  for (size_t j = 0; j < mo.A.size(); j++) {
    const double w = mo.w[j];
    const std::complex<double> H = (1.5 - 2.0 * std::exp(-I * w * h) + 0.5 * std::exp(-2.0 * I * w * h)) / h;
    e_qd[j] = with_velocity ? 0.0 : std::abs(H - I * w) * mo.A[j];
    e_qdd[j] = with_velocity ? std::abs(H - I * w) * mo.A[j] * w : std::abs(H * H + w * w) * mo.A[j];
  }
}

// per-joint effort tolerance at (q, qd): kMargin x the linear error bound
std::vector<double> effort_bound(const jkr::Reference &ref, const std::vector<double> &q,
                                 const std::vector<double> &qd, const std::vector<double> &e_qd,
                                 const std::vector<double> &e_qdd) {
  const int n = ref.nv();
  EXPECT_EQ(jk_crba(ref.model(), ref.data(), q.data()), JK_OK);
  std::vector<double> M(ref.data()->M, ref.data()->M + n * n), bound(n, 0.0), cp(n), cm(n);
  for (int j = 0; j < n; j++)
    for (int k = 0; k < n; k++) bound[j] += std::fabs(M[j * n + k]) * e_qdd[k];
  const double eps = 1e-3;
  for (int k = 0; k < n; k++) {
    if (e_qd[k] == 0) continue;
    std::vector<double> up = qd, down = qd;
    up[k] += eps;
    down[k] -= eps;
    EXPECT_EQ(jk_coriolis(ref.model(), ref.data(), q.data(), up.data(), cp.data()), JK_OK);
    EXPECT_EQ(jk_coriolis(ref.model(), ref.data(), q.data(), down.data(), cm.data()), JK_OK);
    for (int j = 0; j < n; j++) bound[j] += std::fabs((cp[j] - cm[j]) / (2 * eps)) * e_qd[k];
  }
  for (double &b : bound) b *= kMargin;
  return bound;
}

TEST(Stream, KnownMotionAt1kHz) {
  bool with_velocity = false;
  ASSERT_TRUE(ros::param::get("~with_velocity", with_velocity)) << "the .test sets ~with_velocity";
  jkr::Rig rig;
  const jkr::Reference &ref = rig.ref;
  const int n = ref.nv();
  const Motion mo(n);
  std::vector<double> e_qd(n), e_qdd(n);
  derivative_errors(mo, with_velocity, e_qd, e_qdd);

  jkr::Inbox<sensor_msgs::JointState> &efforts = rig.efforts;
  jkr::Inbox<joint_kinetics::JointKinetics> kinetics(rig.nh, "joint_kinetics");
  ASSERT_TRUE(rig.connect(20.0)) << "the node did not subscribe to joint_states";

  // stream until kSamples samples after the first output we receive (our
  // subscription may connect after the node's first outputs); exact stamps
  // exact stamps: integer nanoseconds
  const ros::Time t0 = rig.next_stamp(0.0);
  auto stamp = [&](long k) { return t0 + ros::Duration().fromNSec(k * 1000000LL); };
  std::vector<double> q(n), qd(n), qdd(n);
  ros::WallRate rate(kHz);
  long k = 0, stop = -1;
  for (; stop < 0 || k <= stop; k++) {
    if (stop < 0 && efforts.size() > 0) stop = k + kSamples;
    ASSERT_LT(k, 20 * static_cast<long>(kHz)) << "no joint_efforts after 20 s of streaming";
    mo.at(k / kHz, q, qd, qdd);
    rig.states.publish(jkr::joint_state(ref.joints(), q, with_velocity ? qd : std::vector<double>(), stamp(k)));
    rate.sleep();
  }
  const ros::Time last = stamp(k - 1);
  ASSERT_GE(efforts.wait_stamp(last, 10.0), 0) << "no joint_efforts for the last sample";
  ASSERT_GE(kinetics.wait_stamp(last, 10.0), 0) << "no joint_kinetics for the last sample";

  const std::vector<sensor_msgs::JointState> out = efforts.messages();
  const std::vector<joint_kinetics::JointKinetics> kin = kinetics.messages();
  auto index = [&](const ros::Time &t) { return std::lround((t - t0).toSec() * kHz); };
  const long first = index(out.front().header.stamp);
  // violations per quantity: the count and the first one (not thousands of lines)
  std::map<std::string, long> violations;
  std::map<std::string, std::string> first_violation;
  auto check = [&](const std::string &what, long s, int j, double value, double truth, double allowed) {
    if (std::fabs(value - truth) <= allowed) return;
    if (violations[what]++ == 0) {
      std::ostringstream os;
      os.precision(10);
      os << "input " << s << " joint " << ref.joints()[j] << ": " << what << " " << value
         << ", truth " << truth << ", tolerance " << allowed;
      first_violation[what] = os.str();
    }
  };
  double worst = 0;  // largest effort error / tolerance
  long compared = 0;
  for (size_t i = 0; i < out.size(); i++) {
    const long s = index(out[i].header.stamp);
    ASSERT_EQ(out[i].header.stamp, stamp(s)) << "output stamp is not an input stamp";
    if (i > 0) {
      ASSERT_EQ(s, index(out[i - 1].header.stamp) + 1) << "outputs missing before input " << s;
    }
    if (s < first + kSettle) continue;
    mo.at(s / kHz, q, qd, qdd);
    const std::vector<double> truth = ref.efforts(q, qd, qdd);
    const std::vector<double> tol = effort_bound(ref, q, qd, e_qd, e_qdd);
    double scale = 1;
    for (double x : truth) scale = std::max(scale, std::fabs(x));
    ASSERT_EQ(out[i].name, ref.joints());
    ASSERT_EQ(out[i].effort.size(), static_cast<size_t>(n));
    ASSERT_EQ(out[i].position.size(), static_cast<size_t>(n));
    ASSERT_EQ(out[i].velocity.size(), static_cast<size_t>(n));
    for (int j = 0; j < n; j++) {
      const double allowed = tol[j] + 1e-9 * scale;
      worst = std::max(worst, std::fabs(out[i].effort[j] - truth[j]) / allowed);
      check("effort", s, j, out[i].effort[j], truth[j], allowed);
      check("position", s, j, out[i].position[j], q[j], 0.0);
      check("velocity", s, j, out[i].velocity[j], qd[j], kMargin * e_qd[j] + 1e-12);
    }
    compared++;
  }
  for (const joint_kinetics::JointKinetics &m : kin) {
    const long s = index(m.header.stamp);
    if (s < first + kSettle) continue;
    mo.at(s / kHz, q, qd, qdd);
    ASSERT_EQ(m.acceleration.size(), static_cast<size_t>(n));
    for (int j = 0; j < n; j++) check("acceleration", s, j, m.acceleration[j], qdd[j], kMargin * e_qdd[j] + 1e-9);
  }
  for (const auto &v : violations)
    ADD_FAILURE() << v.second << " " << v.first << " values out of tolerance; first: "
                  << first_violation[v.first];
  EXPECT_GE(compared, kSamples - kSettle);
  std::printf("%ld outputs compared; worst effort error %.3f of its tolerance\n", compared, worst);
}

}  // namespace
