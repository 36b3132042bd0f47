#include "rostest_util.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace jkr {

std::string robot_description() {
  std::string xml;
  if (!ros::param::get("robot_description", xml))
    throw std::runtime_error("the test needs robot_description on the parameter server");
  return xml;
}

std::vector<WrenchInput> wrench_inputs(const std::string &node) {
  XmlRpc::XmlRpcValue list;
  std::vector<WrenchInput> out;
  if (!ros::param::get(node + "/external_wrenches", list)) return out;
  for (int i = 0; i < list.size(); i++)
    out.push_back({static_cast<std::string>(list[i]["topic"]),
                   static_cast<std::string>(list[i]["link"])});
  return out;
}

Reference::Reference(const std::string &urdf)
    : model_(jk::model_from_urdf_string(urdf)), data_(jk_data_create(model_.get())) {
  if (!data_) throw std::runtime_error("jk_data_create failed");
  char buf[256];
  for (int k = 0; k < model_->nv; k++) {
    jk_model_dof_name(model_.get(), k, buf, sizeof buf);
    joints_.push_back(buf);
  }
}

Reference::~Reference() { jk_data_destroy(data_); }

std::vector<double> Reference::efforts(const std::vector<double> &q,
                                       const std::vector<double> &qd,
                                       const std::vector<double> &qdd,
                                       const std::vector<double> &fext) const {
  std::vector<double> tau(model_->nv);
  int rc = jk_rnea(model_.get(), data_, q.data(), qd.data(), qdd.data(),
                   fext.empty() ? nullptr : fext.data(), tau.data());
  if (rc != JK_OK) throw std::runtime_error(std::string("jk_rnea: ") + data_->error);
  return tau;
}

void Reference::add_wrench(int on_link, const double R[9], const double p[3], const double n[3],
                           const double f[3], std::vector<double> &fext) const {
  double fw[3], nw[3], fb[6];
  for (int i = 0; i < 3; i++) {
    fw[i] = R[3 * i] * f[0] + R[3 * i + 1] * f[1] + R[3 * i + 2] * f[2];
    nw[i] = R[3 * i] * n[0] + R[3 * i + 1] * n[1] + R[3 * i + 2] * n[2];
  }
  // [n; f] about p = the force f acting through p plus the free moment n
  const int body = model_->link_body[on_link];
  if (jk_wrench_world(model_.get(), data_, body, fw, p, nw, fb) != JK_OK)
    throw std::runtime_error(std::string("jk_wrench_world: ") + data_->error);
  for (int i = 0; i < 6; i++) fext[6 * body + i] += fb[i];
}

void Reference::link_pose(const std::vector<double> &q, int link, double R[9], double p[3]) const {
  if (jk_kinematics(model_.get(), data_, q.data()) != JK_OK)
    throw std::runtime_error(std::string("jk_kinematics: ") + data_->error);
  jk_link_pose(model_.get(), data_, link, R, p);
}

sensor_msgs::JointState joint_state(const std::vector<std::string> &names,
                                    const std::vector<double> &q,
                                    const std::vector<double> &qd, const ros::Time &stamp) {
  sensor_msgs::JointState m;
  m.header.stamp = stamp;
  m.name = names;
  m.position = q;
  m.velocity = qd;
  return m;
}

geometry_msgs::WrenchStamped wrench(const std::string &frame, const ros::Time &stamp,
                                    const double n[3], const double f[3]) {
  geometry_msgs::WrenchStamped w;
  w.header.stamp = stamp;
  w.header.frame_id = frame;
  const double nf[6] = {n[0], n[1], n[2], f[0], f[1], f[2]};
  jk::wrench_to_msg(nf, w.wrench);
  return w;
}

void rpy_matrix(double roll, double pitch, double yaw, double R[9]) {
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch),
               sp = std::sin(pitch), cy = std::cos(yaw), sy = std::sin(yaw);
  const double M[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                       sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                       -sp,     cp * sr,                cp * cr};
  std::copy(M, M + 9, R);
}

bool finite(const sensor_msgs::JointState &m) {
  auto ok = [](const std::vector<double> &v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  return ok(m.position) && ok(m.velocity) && ok(m.effort);
}

void expect_efforts(const sensor_msgs::JointState &out, const Reference &ref,
                    const std::vector<double> &expected, double rel, const std::string &what) {
  ASSERT_EQ(out.name, ref.joints()) << what << ": output joint names (model order)";
  ASSERT_EQ(out.effort.size(), expected.size()) << what;
  EXPECT_TRUE(finite(out)) << what << ": non-finite value published";
  double scale = 1.0;
  for (double e : expected) scale = std::max(scale, std::fabs(e));
  for (size_t j = 0; j < expected.size(); j++)
    EXPECT_LE(std::fabs(out.effort[j] - expected[j]), rel * scale)
        << what << ": joint " << out.name[j] << " effort " << out.effort[j] << ", expected "
        << expected[j] << " (tolerance " << rel << " x " << scale << ")";
}

void expect_next_output(const Inbox<sensor_msgs::JointState> &efforts, size_t before,
                        const ros::Time &t, const Reference &ref,
                        const std::vector<double> &expected, double rel, const std::string &what,
                        double timeout) {
  const long i = efforts.wait_stamp(t, timeout);
  ASSERT_GE(i, 0) << what << ": no joint_efforts stamped " << t << " within " << timeout << " s";
  const std::vector<sensor_msgs::JointState> out = efforts.messages();
  for (size_t k = 0; k < out.size(); k++)
    EXPECT_TRUE(finite(out[k])) << "joint_efforts output " << k << " holds NaN or Inf";
  EXPECT_EQ(i, static_cast<long>(before))
      << what << ": " << i - static_cast<long>(before) << " unexpected output(s) before it";
  expect_efforts(out[i], ref, expected, rel, what);
}

Rig::Rig()
    : ref(robot_description()), states(nh, "joint_states"), efforts(nh, "joint_efforts"),
      t_(ros::Time::now()) {}

const diagnostic_msgs::DiagnosticStatus *kinetics_status(const diagnostic_msgs::DiagnosticArray &a) {
  for (const auto &s : a.status) {
    const std::string suffix = ": kinetics";
    if (s.name.size() >= suffix.size() && s.name.compare(s.name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return &s;
  }
  return nullptr;
}

std::string status_value(const diagnostic_msgs::DiagnosticStatus &s, const std::string &key) {
  for (const auto &kv : s.values)
    if (kv.key == key) return kv.value;
  return "";
}

std::vector<double> fixed_random(unsigned seed, int n, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double &x : v) x = u(rng);
  return v;
}

}  // namespace jkr
