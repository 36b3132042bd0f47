#include "moving_base.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace jk {
namespace base {
namespace {

// The estimator's QUAT_NORM_TOL (src/core/estimator.c): far above the
// rounding of any real source, so only a wrong column or a zero fails.
constexpr double kQuatNormTolerance = 1e-3;
constexpr double kPi = 3.14159265358979323846;

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string list(const std::vector<std::string> &v) {
  std::string s;
  for (const std::string &x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace

Root find_root(const jk_model &m, const std::string &urdf) {
  Root r;
  for (int b = 1; b < m.nbody; b++) {
    const int type = m.body_jnttype[b];
    if (type != JK_JOINT_FLOATING && type != JK_JOINT_PLANAR) continue;
    if (b != 1 || m.body_parent[b] != 0)
      throw std::runtime_error(urdf + ": joint '" + m.body_jntname[b] + "' is " +
                               (type == JK_JOINT_FLOATING ? "floating" : "planar") +
                               " inside the tree: jk_analyze takes a floating or planar joint "
                               "only as the root joint (between the world and the moving tree)");
    r.body = b;
    r.type = type;
    r.joint = m.body_jntname[b];
    if (type == JK_JOINT_FLOATING) {
      r.q_suffix = {"x", "y", "z", "qx", "qy", "qz", "qw"};
      r.v_suffix = {"wx", "wy", "wz", "vx", "vy", "vz"};
    } else {
      r.q_suffix = r.v_suffix = {"x", "y", "theta"};
    }
  }
  return r;
}

int coordinate(const Root &r, const std::string &key, bool velocity) {
  if (!r.body || key.compare(0, r.joint.size(), r.joint) != 0) return -1;
  const std::vector<std::string> &suffix = velocity ? r.v_suffix : r.q_suffix;
  const std::string what = "joint '" + r.joint + "' is " +
                           (r.type == JK_JOINT_FLOATING ? "floating" : "planar") +
                           ": its columns end in :" + list(suffix);
  if (key.size() == r.joint.size()) throw std::invalid_argument(what);
  if (key[r.joint.size()] != ':') return -1;  // another joint whose name starts alike
  const std::string c = key.substr(r.joint.size() + 1);
  for (std::size_t k = 0; k < suffix.size(); k++)
    if (suffix[k] == c) return static_cast<int>(k);
  throw std::invalid_argument("unknown component \"" + c + "\": " + what);
}

void make_continuous(const csv::Table &t, const Root &r, const std::vector<int> &col,
                     std::vector<std::vector<double>> *q) {
  if (r.type == JK_JOINT_PLANAR) return unwrap(&(*q)[2]);
  if (r.type != JK_JOINT_FLOATING) return;
  double prev[4] = {0, 0, 0, 1};
  for (std::size_t row = 0; row < t.rows(); row++) {
    double u[4];
    for (int c = 0; c < 4; c++) u[c] = (*q)[3 + c][row];
    const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
    if (!(std::fabs(n - 1.0) <= kQuatNormTolerance))
      t.fail_cell(row, col[6],
                  "quaternion (qx, qy, qz, qw) = (" + num(u[0]) + ", " + num(u[1]) + ", " +
                      num(u[2]) + ", " + num(u[3]) + ") of joint '" + r.joint + "' has norm " +
                      num(n) + ", not 1 (within 1e-3): not a rotation (a wrong column?)");
    // the nearer of u and -u to the previous row's: one rotation, no jump
    const double dot = u[0] * prev[0] + u[1] * prev[1] + u[2] * prev[2] + u[3] * prev[3];
    const double s = (dot < 0 ? -1.0 : 1.0) / n;
    for (int c = 0; c < 4; c++) (*q)[3 + c][row] = prev[c] = s * u[c];
  }
}

void renormalise(const Root &r, std::vector<std::vector<double>> *q) {
  if (r.type != JK_JOINT_FLOATING) return;
  for (std::size_t row = 0; row < (*q)[3].size(); row++) {
    double n2 = 0;
    for (int c = 3; c < 7; c++) n2 += (*q)[c][row] * (*q)[c][row];
    const double n = std::sqrt(n2);
    for (int c = 3; c < 7; c++) (*q)[c][row] /= n;
  }
}

void rates(const Root &r, const std::vector<std::vector<double>> &q,
           const std::vector<std::vector<double>> &dq, const std::vector<std::vector<double>> &ddq,
           std::vector<std::vector<double>> *qd, std::vector<std::vector<double>> *qdd) {
  if (r.type != JK_JOINT_FLOATING) {
    if (qd) *qd = dq;
    if (qdd) *qdd = ddq;
    return;
  }
  const std::size_t n = q[0].size();
  if (qd) qd->assign(6, std::vector<double>(n));
  if (qdd) qdd->assign(6, std::vector<double>(n));
  for (std::size_t row = 0; row < n; row++) {
    double x[7], dx[7], ddx[7], v[6], a[6];
    for (int c = 0; c < 7; c++) x[c] = q[c][row], dx[c] = dq[c][row], ddx[c] = ddq[c][row];
    jk_floating_rates(x, dx, ddx, v, a);
    for (int c = 0; c < 6; c++) {
      if (qd) (*qd)[c][row] = v[c];
      if (qdd) (*qdd)[c][row] = a[c];
    }
  }
}

void unwrap(std::vector<double> *angle) {
  std::vector<double> &x = *angle;
  double offset = 0, prev_raw = x.empty() ? 0 : x[0];
  for (std::size_t i = 1; i < x.size(); i++) {
    const double raw = x[i];
    const double next = offset - 2 * kPi * std::round((raw - prev_raw) / (2 * kPi));
    // absurd angles (near DBL_MAX) are left as they are: never made non-finite
    offset = std::isfinite(next) && std::isfinite(raw + next) ? next : 0.0;
    prev_raw = raw;
    x[i] = raw + offset;
  }
}

}  // namespace base
}  // namespace jk
