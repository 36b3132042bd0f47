#include "simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace jk {
namespace sim {

namespace {

bool finite3(const Vec3 &v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3 &a, const Vec3 &b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
Vec3 unit(const Vec3 &v) {
  const double n = std::sqrt(dot(v, v));
  return {{v[0] / n, v[1] / n, v[2] / n}};
}
std::string str(const Vec3 &v) {
  std::ostringstream os;
  os << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
  return os.str();
}

// finite and >= 0 (> 0 when strict)
void check_scalar(const char *name, double v, bool strict, const char *unit) {
  if (!std::isfinite(v) || v < 0 || (strict && v == 0)) {
    std::ostringstream os;
    os << name << ": must be finite and " << (strict ? "> 0" : ">= 0") << " " << unit << " (got " << v << ")";
    throw ConfigError(os.str());
  }
}

// period > 0 and per joint c0 plus pairs (c_k, s_k), all finite
void check_series(double period, const std::vector<std::vector<double>> &coef, const std::string &where) {
  if (!std::isfinite(period) || period <= 0)
    throw ConfigError(where + "period must be finite and > 0 s (got " + std::to_string(period) + ")");
  for (size_t j = 0; j < coef.size(); j++) {
    if (coef[j].empty() || coef[j].size() % 2 == 0)
      throw ConfigError(where + "joint " + std::to_string(j) + " needs c0 and pairs (c_k, s_k)");
    for (double c : coef[j])
      if (!std::isfinite(c)) throw ConfigError(where + "joint " + std::to_string(j) + " has a non-finite coefficient");
  }
}

}  // namespace

Simulation::Simulation(ModelPtr model, const SimConfig &cfg) : model_(std::move(model)), cfg_(cfg) {
  if (!model_) throw ConfigError("model: null");
  check_scalar("dt", cfg_.dt, true, "s");
  if (cfg_.substeps < 1) throw ConfigError("substeps: must be >= 1 (got " + std::to_string(cfg_.substeps) + ")");
  if (!finite3(cfg_.gravity)) throw ConfigError("gravity: not finite " + str(cfg_.gravity));
  if (jk_model_set_gravity(model_.get(), cfg_.gravity.data()) != JK_OK)
    throw ConfigError("gravity: rejected by the model " + str(cfg_.gravity));
  if (cfg_.base_path && cfg_.base_path->size() != 3)
    throw ConfigError("base_trajectory: needs the 3 rows x, y, z (got " + std::to_string(cfg_.base_path->size()) + ")");
  const ContactConfig &c = cfg_.contact;
  if (!c.link.empty()) {
    try {
      contact_link_ = link_index(*model_, c.link);
    } catch (const UrdfError &e) {
      throw ConfigError(std::string("contact_link: ") + e.what());
    }
    if (c.points.empty()) throw ConfigError("contact_points: empty (contact_link '" + c.link + "' is set)");
    for (size_t i = 0; i < c.points.size(); i++)
      if (!finite3(c.points[i]))
        throw ConfigError("contact_points[" + std::to_string(i) + "]: not finite " + str(c.points[i]));
    if (!finite3(c.ground_point)) throw ConfigError("ground_point: not finite " + str(c.ground_point));
    if (!finite3(c.ground_normal) || dot(c.ground_normal, c.ground_normal) == 0)
      throw ConfigError("ground_normal: must be finite and non-zero " + str(c.ground_normal));
    normal_ = unit(c.ground_normal);
    if (!finite3(c.ground_velocity)) throw ConfigError("ground_velocity: not finite " + str(c.ground_velocity));
    const double vn = dot(c.ground_velocity, normal_);
    if (std::fabs(vn) > 1e-12 * (1 + std::sqrt(dot(c.ground_velocity, c.ground_velocity))))
      throw ConfigError("ground_velocity: must be tangential to the ground, normal component " + std::to_string(vn) + " m/s");
    check_scalar("stiffness", c.stiffness, false, "N/m");
    check_scalar("damping", c.damping, false, "N s/m");
    check_scalar("friction", c.friction, false, "");
    check_scalar("slip_velocity", c.slip_velocity, true, "m/s");
    // points in the body frame: x_body = R_link x_link + p_link
    const double *R = model_->link_rot + 9 * contact_link_, *p = model_->link_pos + 3 * contact_link_;
    for (const Vec3 &x : c.points) {
      Vec3 b;
      for (int i = 0; i < 3; i++) b[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2] + p[i];
      body_points_.push_back(b);
    }
    // plate axes: z = n, x = world x on the plane (world y if x is near n)
    Vec3 ax{{1, 0, 0}};
    if (std::fabs(dot(ax, normal_)) > std::cos(0.1)) ax = {{0, 1, 0}};
    const double a = dot(ax, normal_);
    const Vec3 x = unit({{ax[0] - a * normal_[0], ax[1] - a * normal_[1], ax[2] - a * normal_[2]}});
    const Vec3 y = cross(normal_, x);
    for (int i = 0; i < 3; i++) {
      plate_R_[3 * i] = x[i];
      plate_R_[3 * i + 1] = y[i];
      plate_R_[3 * i + 2] = normal_[i];
    }
  } else {
    plate_R_ = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  }
  data_ = jk_data_create(model_.get());
  if (!data_) throw ConfigError("model: out of memory for its data");
  q_.resize(model_->nq);
  qd_.assign(model_->nv, 0.0);
  q_tmp_.resize(model_->nq);
  qd_tmp_.resize(model_->nv);
  fext_.assign(6 * model_->nbody, 0.0);
  q_mid_.resize(model_->nq);
  jk_model_neutral(model_.get(), q_.data());
  jk_mimic_q(model_.get(), q_.data());  // followers at their offsets
  frame_at(0.0);
  contact(q_.data(), qd_.data(), nullptr, plate_.data());
}

Simulation::~Simulation() { jk_data_destroy(data_); }

void Simulation::set_state(const double *q, const double *qd) {
  for (int i = 0; i < model_->nq; i++)
    if (!std::isfinite(q[i])) throw ConfigError("initial state: q[" + std::to_string(i) + "] is not finite");
  for (int i = 0; i < model_->nv; i++)
    if (!std::isfinite(qd[i])) throw ConfigError("initial state: qd[" + std::to_string(i) + "] is not finite");
  std::copy(q, q + model_->nq, q_.begin());
  std::copy(qd, qd + model_->nv, qd_.begin());
  // the state must satisfy the mimic couplings (jk_aba / jk_rk4 assume it):
  // the followers' entries follow their masters
  jk_mimic_q(model_.get(), q_.data());
  jk_mimic_v(model_.get(), qd_.data());
  contact(q_.data(), qd_.data(), nullptr, plate_.data());
}

void Simulation::base_motion(double t, double *p, double *v, double *a) const {
  if (cfg_.base_path) {
    cfg_.base_path->eval(t, p, v, a);
    return;
  }
  for (double *x : {p, v, a})
    if (x) std::fill(x, x + 3, 0.0);
}

void Simulation::frame_at(double t) {
  if (!cfg_.base_path) return;  // the constructor's gravity stays, the base at 0
  double a[3], g[3];
  cfg_.base_path->eval(t, base_p_.data(), base_v_.data(), a);
  for (int i = 0; i < 3; i++) g[i] = cfg_.gravity[i] - a[i];
  jk_model_set_gravity(model_.get(), g);  // finite: checked series, finite t
}

void Simulation::contact(const double *q, const double *qd, double *fext, double *plate) const {
  if (plate) std::fill(plate, plate + 6, 0.0);
  if (fext) std::fill(fext, fext + 6 * model_->nbody, 0.0);
  if (contact_link_ < 0) return;
  // world poses and body velocities (d->v, body coords [omega; v_origin])
  jk_energy(model_.get(), data_, q, qd, nullptr, nullptr);
  const ContactConfig &c = cfg_.contact;
  const int body = model_->link_body[contact_link_];
  const double *R = data_->xrot + 9 * body, *p = data_->xpos + 3 * body, *v = data_->v + 6 * body;
  const Vec3 &pb = base_p_, &vb = base_v_;  // the root in the world (header)
  Vec3 F_sum{{0, 0, 0}}, N_sum{{0, 0, 0}};
  for (const Vec3 &b : body_points_) {
    // velocity of the point in body coords, then both into the world
    const Vec3 w{{v[0], v[1], v[2]}}, vo{{v[3], v[4], v[5]}};
    const Vec3 wb = cross(w, b);
    const Vec3 vpt{{vo[0] + wb[0], vo[1] + wb[1], vo[2] + wb[2]}};
    Vec3 x, vel;  // in the world
    for (int i = 0; i < 3; i++) {
      x[i] = R[3 * i] * b[0] + R[3 * i + 1] * b[1] + R[3 * i + 2] * b[2] + p[i] + pb[i];
      vel[i] = R[3 * i] * vpt[0] + R[3 * i + 1] * vpt[1] + R[3 * i + 2] * vpt[2] + vb[i] - c.ground_velocity[i];
    }
    const Vec3 gx{{c.ground_point[0] - x[0], c.ground_point[1] - x[1], c.ground_point[2] - x[2]}};
    const double d = dot(gx, normal_);
    if (d <= 0) continue;
    const double vn = dot(vel, normal_);
    const double fn = std::max(0.0, c.stiffness * d - c.damping * vn);
    if (fn == 0) continue;
    const Vec3 vt{{vel[0] - vn * normal_[0], vel[1] - vn * normal_[1], vel[2] - vn * normal_[2]}};
    const double s = -c.friction * fn / std::sqrt(dot(vt, vt) + c.slip_velocity * c.slip_velocity);
    const Vec3 F{{fn * normal_[0] + s * vt[0], fn * normal_[1] + s * vt[1], fn * normal_[2] + s * vt[2]}};
    if (fext) {
      double fb[6];
      const double xr[3] = {x[0] - pb[0], x[1] - pb[1], x[2] - pb[2]};  // in the root frame
      jk_wrench_world(model_.get(), data_, body, F.data(), xr, nullptr, fb);
      for (int i = 0; i < 6; i++) fext[6 * body + i] += fb[i];
    }
    const Vec3 r{{x[0] - c.ground_point[0], x[1] - c.ground_point[1], x[2] - c.ground_point[2]}};
    const Vec3 n = cross(r, F);
    for (int i = 0; i < 3; i++) {
      F_sum[i] += F[i];
      N_sum[i] += n[i];
    }
  }
  if (!plate) return;
  // into plate axes: R^T (columns of plate_R_ are the plate axes)
  for (int i = 0; i < 3; i++) {
    plate[i] = plate_R_[i] * N_sum[0] + plate_R_[3 + i] * N_sum[1] + plate_R_[6 + i] * N_sum[2];
    plate[3 + i] = plate_R_[i] * F_sum[0] + plate_R_[3 + i] * F_sum[1] + plate_R_[6 + i] * F_sum[2];
  }
}

int Simulation::step(const double *tau) {
  const double h = cfg_.dt / cfg_.substeps;
  std::copy(q_.begin(), q_.end(), q_tmp_.begin());
  std::copy(qd_.begin(), qd_.end(), qd_tmp_.begin());
  const double t = time();
  for (int s = 0; s < cfg_.substeps; s++) {
    const double t_mid = t + (s + 0.5) * h;
    frame_at(t_mid);  // the moving base's fictitious force, held like the contact
    if (contact_link_ >= 0) {
      // the contact held over the sub-step is evaluated at the sub-step's
      // start velocity and its predicted midpoint position q + qd h/2
      // (header)
      jk_integrate_q(model_.get(), q_tmp_.data(), qd_tmp_.data(), 0.5 * h, q_mid_.data());
      jk_mimic_q(model_.get(), q_mid_.data());  // mimic couplings exact, as below
      contact(q_mid_.data(), qd_tmp_.data(), fext_.data(), nullptr);
    }
    const int rc = jk_rk4(model_.get(), data_, q_tmp_.data(), qd_tmp_.data(), tau,
                          contact_link_ >= 0 ? fext_.data() : nullptr, h, q_tmp_.data(), qd_tmp_.data());
    if (rc != JK_OK) {
      frame_at(t);
      return rc;
    }
    // Mimic couplings. Each RK4 stage's velocity and acceleration satisfy
    // them (the state does, and jk_aba's constrained qdd = G (...) does), and
    // RK4 combines the stages linearly, so q_out and qd_out satisfy them too
    // -- but only up to rounding: the follower's entry is summed from its
    // own stages, not computed as multiplier * master + offset. Left alone,
    // that rounding would random-walk over the steps, and jk_aba would get a
    // state slightly off the couplings it assumes; re-imposing them after
    // every sub-step keeps them exact (a no-op without mimic joints).
    jk_mimic_q(model_.get(), q_tmp_.data());
    jk_mimic_v(model_.get(), qd_tmp_.data());
  }
  for (double x : qd_tmp_)
    if (!std::isfinite(x)) {
      std::snprintf(data_->error, sizeof data_->error, "the state became non-finite (unstable step)");
      frame_at(t);
      return JK_E_NONFINITE;
    }
  q_.swap(q_tmp_);
  qd_.swap(qd_tmp_);
  steps_++;
  frame_at(time());
  contact(q_.data(), qd_.data(), nullptr, plate_.data());
  return JK_OK;
}

// ---------------------------------------------------------------- trajectory

Trajectory::Trajectory(double period, std::vector<std::vector<double>> coef)
    : period_(period), coef_(std::move(coef)) {
  check_series(period_, coef_, "trajectory: ");
}

namespace {

// The series file's rows "NAME,period,c0,c1,s1,..." under the header
// "FIRST,period,c0,...": slot(NAME) gives the row's index in coef (throwing
// std::exception with the reason for an unknown name), seen[index] which rows
// came. Returns the common period; "what PATH:LINE: " starts each error.
template <class Slot>
double read_series(const std::string &path, const std::string &what, const std::string &first, Slot slot,
                   std::vector<std::vector<double>> &coef, std::vector<bool> &seen) {
  std::ifstream in(path);
  if (!in) throw ConfigError(what + " " + path + ": cannot open");
  double period = 0;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    lineno++;
    const std::string where = what + " " + path + ":" + std::to_string(lineno) + ": ";
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (!header) {
      if (cells.size() < 3 || cells[0] != first || cells[1] != "period" || cells[2] != "c0")
        throw ConfigError(where + "expected the header " + first + ",period,c0,...");
      header = true;
      continue;
    }
    size_t row_slot;
    try {
      row_slot = slot(cells[0]);
    } catch (const std::exception &e) {
      throw ConfigError(where + e.what());
    }
    if (seen[row_slot]) throw ConfigError(where + "second row for " + first + " " + cells[0]);
    seen[row_slot] = true;
    std::vector<double> row;
    for (size_t i = 1; i < cells.size(); i++) {
      size_t used = 0;
      double v = 0;
      try {
        v = std::stod(cells[i], &used);
      } catch (const std::exception &) {
        used = 0;
      }
      if (used == 0 || used != cells[i].size() || !std::isfinite(v))
        throw ConfigError(where + "column " + std::to_string(i + 1) + " is not a finite number: '" + cells[i] + "'");
      row.push_back(v);
    }
    if (row.size() < 2 || row.size() % 2 != 0)
      throw ConfigError(where + "expected period, c0 and pairs c_k,s_k");
    if (period != 0 && row[0] != period) throw ConfigError(where + "period differs from the rows above");
    period = row[0];
    coef[row_slot].assign(row.begin() + 1, row.end());
  }
  if (!header) throw ConfigError(what + " " + path + ": no header line");
  return period;
}

}  // namespace

Trajectory Trajectory::load(const std::string &path, const jk_model &m) {
  if (m.nq != m.nv) throw ConfigError("trajectory " + path + ": the model has multi-dof joints (nq != nv)");
  std::vector<std::vector<double>> coef(m.nv);
  std::vector<bool> seen(m.nv, false);
  const double period = read_series(
      path, "trajectory", "joint", [&m](const std::string &name) { return static_cast<size_t>(joint_dof(m, name)); },
      coef, seen);
  for (int k = 0; k < m.nv; k++) {
    if (seen[k]) continue;
    // a mimic follower's reference follows its master's (TrackingController)
    if (m.body_mimic[m.dof_body[k]] >= 0) {
      coef[k] = {0.0};
      continue;
    }
    throw ConfigError("trajectory " + path + ": no row for joint " + m.body_jntname[m.dof_body[k]]);
  }
  check_series(period, coef, "trajectory " + path + ": ");
  return Trajectory(period, std::move(coef));
}

Trajectory Trajectory::load_path(const std::string &path) {
  std::vector<std::vector<double>> coef(3);
  std::vector<bool> seen(3, false);
  const double period = read_series(
      path, "base_trajectory", "axis",
      [](const std::string &name) -> size_t {
        if (name == "x" || name == "y" || name == "z") return static_cast<size_t>(name[0] - 'x');
        throw std::invalid_argument("unknown axis '" + name + "' (x, y or z)");
      },
      coef, seen);
  for (int k = 0; k < 3; k++)
    if (!seen[k]) coef[k] = {0.0};
  check_series(period, coef, "base_trajectory " + path + ": ");
  return Trajectory(period, std::move(coef));
}

void Trajectory::eval(double t, double *q, double *qd, double *qdd) const {
  const double w = 2 * M_PI / period_;
  // phase reduced to one period, so that long runs lose no precision
  const double ph = w * (t - period_ * std::floor(t / period_));
  for (size_t j = 0; j < coef_.size(); j++) {
    const std::vector<double> &c = coef_[j];
    double x = c[0], v = 0, a = 0;
    for (size_t k = 1; 2 * k < c.size(); k++) {
      const double wk = w * k, co = std::cos(k * ph), si = std::sin(k * ph);
      const double ck = c[2 * k - 1], sk = c[2 * k];
      x += ck * co + sk * si;
      v += wk * (-ck * si + sk * co);
      a -= wk * wk * (ck * co + sk * si);
    }
    if (q) q[j] = x;
    if (qd) qd[j] = v;
    if (qdd) qdd[j] = a;
  }
}

// ---------------------------------------------------------------- controller

TrackingController::TrackingController(const jk_model &m, Trajectory traj, std::vector<double> kp,
                                       std::vector<double> kd)
    : m_(m), data_(nullptr), traj_(std::move(traj)), kp_(std::move(kp)), kd_(std::move(kd)) {
  if (traj_.size() != m.nv)
    throw ConfigError("trajectory: " + std::to_string(traj_.size()) + " joints, the model has " + std::to_string(m.nv));
  if (static_cast<int>(kp_.size()) != m.nv) throw ConfigError("kp: needs one gain per joint");
  if (static_cast<int>(kd_.size()) != m.nv) throw ConfigError("kd: needs one gain per joint");
  for (int k = 0; k < m.nv; k++) {
    check_scalar("kp", kp_[k], false, "N*m/rad");
    check_scalar("kd", kd_[k], false, "N*m*s/rad");
  }
  data_ = jk_data_create(&m);
  if (!data_) throw ConfigError("model: out of memory for the controller's data");
  qdes_.resize(m.nv);
  qddes_.resize(m.nv);
  qdddes_.resize(m.nv);
}

TrackingController::~TrackingController() { jk_data_destroy(data_); }

int TrackingController::effort(double t, const double *q, const double *qd, double *tau) {
  traj_.eval(t, qdes_.data(), qddes_.data(), qdddes_.data());
  // mimic followers: the desired state follows the masters' references (a
  // follower's own row is ignored); the couplings are linear, so the
  // acceleration follows like the velocity
  jk_mimic_q(&m_, qdes_.data());
  jk_mimic_v(&m_, qddes_.data());
  jk_mimic_v(&m_, qdddes_.data());
  const int rc = jk_rnea(&m_, data_, qdes_.data(), qddes_.data(), qdddes_.data(), nullptr, tau);
  if (rc != JK_OK) return rc;
  // full-tree efforts -> the generalized force of each independent coordinate
  // at its master (a no-op without mimic joints); the followers' entries are
  // zeroed below, so applying tau as given puts exactly that force on each
  // independent coordinate
  jk_mimic_fold(&m_, tau);
  for (int k = 0; k < m_.nv; k++) {
    if (m_.nmimic && m_.body_mimic[m_.dof_body[k]] >= 0) {
      tau[k] = 0.0;  // followers are not commanded
      continue;
    }
    tau[k] += kp_[k] * (qdes_[k] - q[k]) + kd_[k] * (qddes_[k] - qd[k]);
  }
  return JK_OK;
}

// ------------------------------------------------------------ exoskeleton

std::string efforts_by_name(const jk_model &m, const std::vector<std::string> &names,
                            const std::vector<double> &effort, const char *allowed, double *out,
                            char *named) {
  std::fill(out, out + m.nv, 0.0);
  std::fill(named, named + m.nv, 0);
  if (effort.size() != names.size())
    return std::to_string(effort.size()) + " efforts for " + std::to_string(names.size()) + " names";
  for (size_t i = 0; i < names.size(); i++) {
    const int b = jk_model_joint(&m, names[i].c_str());
    if (b <= 0 || m.body_nv[b] != 1) return "unknown joint '" + names[i] + "'";
    const int k = m.body_dofadr[b];
    if (allowed && !allowed[k]) return "joint '" + names[i] + "' has no actuator";
    if (!std::isfinite(effort[i])) return "non-finite effort for joint '" + names[i] + "'";
    if (named[k]++) return "joint '" + names[i] + "' named twice";
    out[k] = effort[i];
  }
  return "";
}

Exoskeleton::Exoskeleton(const jk_model &m, const std::vector<std::string> &joints, double max_effort,
                         double timeout)
    : m_(m), joints_(joints), driven_(m.nv, 0), named_(m.nv, 0), max_effort_(max_effort), timeout_(timeout),
      command_(m.nv, 0.0), parsed_(m.nv, 0.0), out_(m.nv, 0.0) {
  if (joints_.empty()) throw ConfigError("device_joints: empty (an exoskeleton needs at least one joint)");
  for (const std::string &j : joints_) {
    int k;
    try {
      k = joint_dof(m, j);
    } catch (const UrdfError &e) {
      throw ConfigError(std::string("device_joints: ") + e.what());
    }
    if (driven_[k]++) throw ConfigError("device_joints: joint " + j + " named twice");
  }
  check_scalar("device_max_effort", max_effort_, true, "N*m or N");
  check_scalar("device_command_timeout", timeout_, true, "s");
}

std::string Exoskeleton::command(const std::vector<std::string> &names, const std::vector<double> &effort,
                                 double now) {
  const std::string problem = efforts_by_name(m_, names, effort, driven_.data(), parsed_.data(), named_.data());
  if (!problem.empty()) return problem;
  for (int k = 0; k < m_.nv; k++) {
    const double v = std::max(-max_effort_, std::min(max_effort_, parsed_[k]));
    saturated_ += v != parsed_[k];
    command_[k] = v;
  }
  command_time_ = now;
  have_command_ = true;
  return "";
}

const std::vector<double> &Exoskeleton::effort(double now) {
  const bool fresh = have_command_ && now - command_time_ <= timeout_;
  for (int k = 0; k < m_.nv; k++) out_[k] = fresh ? command_[k] : 0.0;
  return out_;
}

void Exoskeleton::apply(const double *human, double now, double *total) {
  const std::vector<double> &dev = effort(now);
  for (int k = 0; k < m_.nv; k++) total[k] = human[k] + dev[k];
}

void Exoskeleton::relieve(double *human) const {
  for (int k = 0; k < m_.nv; k++) human[k] -= out_[k];
}

}  // namespace sim
}  // namespace jk
