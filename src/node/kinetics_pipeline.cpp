#include "kinetics_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "joint_kinetics/wrench_msg.h"

namespace jk {

namespace {

const char *const kReasonNames[] = {
    "none",           "no clock",       "zero stamp",     "empty position",
    "length mismatch", "duplicate name", "missing joint",  "non-finite value",
    "duplicate stamp", "out-of-order stamp", "empty frame_id", "unknown frame_id",
    "stale wrench",   "filter design",  "clock jump back", "timing break",
    "held queue overflow", "extra joint names", "unusable velocity", "no base pose",
    "bad base pose",  "mimic mismatch"};
static_assert(sizeof(kReasonNames) / sizeof(kReasonNames[0]) ==
                  static_cast<size_t>(Reason::kCount),
              "one name per reason");

void require(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument(what);
}

bool finite3(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

// out = a x b (output first, as the core's jk3_cross)
void cross(double out[3], const double a[3], const double b[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// Relative deviation of a quaternion's norm from 1 beyond which it is not
// taken for a rotation (a field order mix-up, an uninitialised pose): far above
// the rounding of any real source (tf2 itself refuses |norm^2 - 1| > 1e-5).
constexpr double kQuatNormTol = 1e-3;

}  // namespace

const char *reason_name(Reason r) { return kReasonNames[static_cast<int>(r)]; }

double seconds_between(const ros::Time &a, const ros::Time &b) {
  // both below 2^32 s: the unsigned difference read as signed is exact
  const int64_t d = static_cast<int64_t>(a.toNSec() - b.toNSec());
  int64_t sec = d / 1000000000, nsec = d % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    sec--;
  }
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

KineticsPipeline::KineticsPipeline(ModelPtr model, const PipelineConfig &cfg, OutputSink *sink,
                                   BasePoseSource *base, SteadyClock *clock)
    : model_(std::move(model)), cfg_(cfg), sink_(sink), base_(base), clock_(clock),
      floating_(!cfg.world_frame.empty()) {
  const jk_model *m = model_.get();
  require(m != nullptr, "no model");
  nq_ = m->nq;
  nv_ = m->nv;
  if (floating_) {
    require(m->nbody > 1 && m->body_parent[1] == 0 && m->body_jnttype[1] == JK_JOINT_FLOATING,
            "world_frame '" + cfg.world_frame + "': the model needs a floating root joint");
    require(base != nullptr, "world_frame '" + cfg.world_frame + "': no base pose source");
    require(jk_model_link(m, cfg.world_frame.c_str()) < 0,
            "world_frame '" + cfg.world_frame + "' is a URDF link: it must be the frame the robot moves in");
  }
  const int first = floating_ ? 2 : 1;  // the first body moved by a URDF joint
  root_link_ = m->body_link[first - 1];
  for (int b = first; b < m->nbody; b++)
    if (m->body_nv[b] != 1)
      throw UrdfError("joint '" + std::string(m->body_jntname[b]) +
                      "': floating and planar joints are not supported by the node (only a floating base, "
                      "with world_frame)");
  nj_ = floating_ ? nv_ - 6 : nv_;
  require(nj_ > 0, "robot_description has no moving joint");
  require(finite3(cfg.gravity[0], cfg.gravity[1], cfg.gravity[2]), "gravity: not finite");
  require(std::isfinite(cfg.cutoff_hz) && cfg.cutoff_hz >= 0, "cutoff_hz: must be >= 0");
  require(cfg.filter_order >= 1 && cfg.filter_order <= JK_BUTTER_MAX_ORDER,
          "filter_order: must be 1.." + std::to_string(JK_BUTTER_MAX_ORDER));
  require(std::isfinite(cfg.sample_rate_hz) && cfg.sample_rate_hz >= 0,
          "sample_rate_hz: must be >= 0");
  require(std::isfinite(cfg.wrench_max_age) && cfg.wrench_max_age > 0,
          "wrench_max_age: must be > 0");
  require(std::isfinite(cfg.wrench_wait) && cfg.wrench_wait >= 0, "wrench_wait: must be >= 0");
  require(std::isfinite(cfg.marker_scale) && cfg.marker_scale >= 0, "marker_scale: must be >= 0");
  require(std::isfinite(cfg.mimic_tolerance) && cfg.mimic_tolerance >= 0, "mimic_tolerance: must be >= 0");
  jk_model_set_gravity(model_.get(), cfg.gravity.data());
  filter_on_ = cfg.cutoff_hz > 0;
  if (cfg.sample_rate_hz > 0) {
    h_ = 1.0 / cfg.sample_rate_hz;
    require(design(h_), "cutoff_hz " + std::to_string(cfg.cutoff_hz) +
                            ": needs 1e-6 sample_rate_hz <= cutoff_hz < sample_rate_hz / 2");
  }
  // outputs name the moving joints in velocity-coordinate order (after the base's)
  for (int k = 0; k < nj_; k++) {
    const int b = m->dof_body[nv_ - nj_ + k];
    names_.emplace_back(m->body_jntname[b]);
    body_of_.push_back(b);
    jq_.push_back(m->body_qadr[b]);
    jv_.push_back(m->body_dofadr[b]);
  }
  for (int k = 0; k < nj_; k++) {
    const int mb = m->body_mimic[body_of_[k]];
    master_.push_back(mb < 0 ? -1 : static_cast<int>(std::find(body_of_.begin(), body_of_.end(), mb) -
                                                      body_of_.begin()));
  }
  msg_index_.assign(nj_, -1);

  const int nw = static_cast<int>(cfg.wrenches.size());
  inputs_.resize(nw);
  for (int i = 0; i < nw; i++) {
    WrenchInput &in = inputs_[i];
    in.link = link_index(*m, cfg.wrenches[i].link);
    in.body = m->link_body[in.link];
    const double age = cfg.wrenches[i].max_age;
    require(std::isfinite(age) && age >= 0,
            "external_wrenches[" + std::to_string(i) + "]: max_age must be >= 0 (0: wrench_max_age)");
    in.max_age = age > 0 ? age : cfg.wrench_max_age;
    in.ring.resize(kWrenchCapacity);
    if (in.body == 0) {  // only with a fixed base: received and aligned, but loads nothing
      warnings_.push_back("external_wrenches[" + std::to_string(i) + "] ('" + cfg.wrenches[i].topic +
                          "'): link '" + cfg.wrenches[i].link +
                          "' is welded to the fixed world (the root link's body): a wrench on it "
                          "loads no joint and is ignored");
      continue;
    }
    winput_.push_back(i);
    wbody_.push_back(in.body);
  }
  const int nload = static_cast<int>(wbody_.size());

  held_.resize(kHeldCapacity);
  held_q_.resize(kHeldCapacity * nq_);
  held_qd_.resize(kHeldCapacity * nv_);
  fq_.resize(nq_);
  fv_.resize(nj_);
  dq_.resize(nq_);
  dv_.resize(nv_);
  warm_q_.assign((kRateWindow + 1) * nq_, 0.0);
  warm_qd_.assign((kRateWindow + 1) * nv_, 0.0);
  warm_has_qd_.assign(kRateWindow + 1, 0);
  q_.assign(nq_, 0.0);
  rate_.assign(nq_, 0.0);
  for (auto *v : {&qd_, &qdd_, &tau_, &grav_, &cor_, &ext_, &inert_, &power_}) v->assign(nv_, 0.0);
  fext_.assign(6 * m->nbody, 0.0);
  wf_.assign(6 * nload, 0.0);
  wworld_.assign(6 * nw, 0.0);
  induced_out_.assign(nv_ * (nv_ + 2 + nload), 0.0);  // jk_induced's columns

  // preallocated messages: names and frames set once, values sized once
  efforts_.name = names_;
  efforts_.position.assign(nj_, 0.0);
  efforts_.velocity.assign(nj_, 0.0);
  efforts_.effort.assign(nj_, 0.0);
  powers_.name = names_;
  powers_.power.assign(nj_, 0.0);
  kinetics_.name = names_;
  for (auto *v : {&kinetics_.position, &kinetics_.velocity, &kinetics_.acceleration,
                  &kinetics_.effort, &kinetics_.effort_inertial, &kinetics_.effort_velocity,
                  &kinetics_.effort_gravity, &kinetics_.effort_external, &kinetics_.power})
    v->assign(nj_, 0.0);
  if (cfg.publish_induced) {
    // published sources and the jk_induced column each one is (base_residual:
    // the sum of the six base columns, handled in fill())
    induced_.name = names_;
    for (int k = 0; k < nj_; k++) {
      induced_.source.push_back("effort:" + names_[k]);
      induced_col_.push_back(jv_[k]);
    }
    induced_.source.push_back("gravity");
    induced_col_.push_back(nv_);
    induced_.source.push_back("velocity");
    induced_col_.push_back(nv_ + 1);
    for (int i = 0; i < nw; i++) {  // -1: an input that loads no joint causes nothing
      induced_.source.push_back("wrench:" + cfg.wrenches[i].topic);
      const auto l = std::find(winput_.begin(), winput_.end(), i) - winput_.begin();
      induced_col_.push_back(l < nload ? nv_ + 2 + static_cast<int>(l) : -1);
    }
    if (floating_) induced_.source.push_back("base_residual");
    induced_.acceleration.assign(nj_ * induced_.source.size(), 0.0);
  }
  base_residual_.header.frame_id = root_frame();
  reactions_.resize(nj_);
  markers_.markers.resize(nj_);
  for (int k = 0; k < nj_; k++) {
    const int b = body_of_[k];
    // the joint frame of a URDF joint is its child link's frame
    const std::string child = m->link_name[m->body_link[b]];
    reactions_[k].header.frame_id = child;
    visualization_msgs::Marker &mk = markers_.markers[k];
    mk.header.frame_id = child;
    mk.ns = "joint_moments";
    mk.id = k;
    mk.type = visualization_msgs::Marker::ARROW;
    mk.action = visualization_msgs::Marker::ADD;
    mk.pose.orientation.w = 1.0;
    mk.scale.x = 0.01;  // shaft diameter (m)
    mk.scale.y = 0.02;  // head diameter
    mk.scale.z = 0.02;  // head length
    mk.color.a = 1.0;
    mk.points.resize(2);
  }
  // last: nothing may throw after it (the destructor does not run for a
  // constructor that throws, so jk_data would leak)
  data_ = jk_data_create(m);
  if (!data_) throw std::bad_alloc();
  restart();
}

KineticsPipeline::~KineticsPipeline() { jk_data_destroy(data_); }

Reason KineticsPipeline::reject(Reason r, const char *fmt, ...) {
  counts_[static_cast<int>(r)]++;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(msg_, sizeof msg_, fmt, ap);
  va_end(ap);
  return r;
}

bool KineticsPipeline::design(double h) {
  if (!filter_on_) {
    delay_ = 0.0;
    return true;
  }
  if (jk_butter_lowpass(&bw_, cfg_.filter_order, cfg_.cutoff_hz, 1.0 / h) != JK_OK) return false;
  // low-frequency group delay of the causal Butterworth (include/jk/filter.h)
  delay_ = h / (2.0 * std::tan(M_PI * cfg_.cutoff_hz * h) *
                std::sin(M_PI / (2.0 * cfg_.filter_order)));
  return true;
}

void KineticsPipeline::restart() {
  nsamples_ = 0;
  for (auto &in : inputs_) in.filt_ready = false;
}

void KineticsPipeline::reset() {
  held_head_ = held_size_ = 0;
  for (auto &in : inputs_) in.head = in.size = 0;
  have_last_ = false;
  restart();
  // a new stream, perhaps at another rate: estimate again
  if (cfg_.sample_rate_hz == 0) {
    h_ = delay_ = 0.0;
    nintervals_ = 0;
  }
}

bool KineticsPipeline::is_link(const std::string &frame) const {
  return jk_model_link(model_.get(), frame.c_str()) >= 0;
}

bool KineticsPipeline::names_changed(const sensor_msgs::JointState &js) const {
  if (js.name.size() != msg_names_.size()) return true;
  for (size_t i = 0; i < js.name.size(); i++)
    if (js.name[i] != msg_names_[i]) return true;
  return false;
}

Reason KineticsPipeline::resolve_names(const sensor_msgs::JointState &js) {
  resolved_ = false;
  const size_t n = js.name.size();
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++)
      if (js.name[i] == js.name[j])
        return reject(Reason::kDuplicateName, "joint_states: joint name '%s' appears twice (at %zu and %zu)",
                      js.name[i].c_str(), i, j);
  for (int k = 0; k < nj_; k++) {
    msg_index_[k] = -1;
    for (size_t i = 0; i < n; i++)
      if (js.name[i] == names_[k]) msg_index_[k] = static_cast<int>(i);
    if (msg_index_[k] < 0 && master_[k] < 0)  // a mimic joint follows its master
      return reject(Reason::kMissingJoint, "joint_states: moving URDF joint '%s' is missing",
                    names_[k].c_str());
  }
  msg_names_ = js.name;
  resolved_ = true;
  std::string extra;
  for (const auto &name : js.name) {
    bool known = false;
    for (const auto &mine : names_) known = known || name == mine;
    if (!known) extra += (extra.empty() ? "" : ", ") + name;
  }
  if (!extra.empty())
    return reject(Reason::kExtraNames, "joint_states: ignoring names not moving joints of the URDF: %s",
                  extra.c_str());
  return Reason::kNone;
}

bool KineticsPipeline::clock_jumped(const ros::Time &now) {
  const bool back = !last_now_.isZero() && now < last_now_;
  if (back) {
    jump_ = seconds_between(last_now_, now);
    reset();
  }
  last_now_ = now;
  return back;
}

// A jump is reported last (message and return value) so that the sample's own
// outcome, counted as usual, cannot hide the once-per-jump warning.
Reason KineticsPipeline::jump_reported(Reason r, bool jumped) {
  if (!jumped) return r;
  return reject(Reason::kClockJump, "ROS time jumped back by %.6f s: filters and alignment restarted", jump_);
}

Reason KineticsPipeline::on_joint_state(const sensor_msgs::JointState &js, const ros::Time &now) {
  if (now.isZero())
    return reject(Reason::kNoClock, "joint_states: ROS time is 0 (use_sim_time without /clock?): waiting");
  const bool jumped = clock_jumped(now);
  return jump_reported(accept_joint_state(js, now), jumped);
}

Reason KineticsPipeline::accept_joint_state(const sensor_msgs::JointState &js, const ros::Time &now) {
  Reason event = Reason::kNone;
  if (js.header.stamp.isZero()) return reject(Reason::kZeroStamp, "joint_states: header.stamp is 0");
  if (js.position.empty()) return reject(Reason::kEmptyPosition, "joint_states: position is empty");
  if (js.name.size() != js.position.size())
    return reject(Reason::kLengthMismatch, "joint_states: %zu names but %zu positions", js.name.size(),
                  js.position.size());
  if (!resolved_ || names_changed(js)) {
    Reason r = resolve_names(js);
    if (r != Reason::kNone && r != Reason::kExtraNames) return r;
    if (r == Reason::kExtraNames) event = r;
  }
  const double steady = steady_now();
  if (held_size_ == kHeldCapacity) {
    release(now, steady, true);
    event = reject(Reason::kHeldOverflow, "joint_states: %d held for wrenches, oldest released early",
                   kHeldCapacity);
  }
  const int slot = (held_head_ + held_size_) % kHeldCapacity;
  double *q = &held_q_[slot * nq_], *qd = &held_qd_[slot * nv_];
  for (int k = 0; k < nj_; k++) {
    if (msg_index_[k] < 0) continue;  // a mimic joint not in the message
    const double x = q[jq_[k]] = js.position[msg_index_[k]];
    if (!std::isfinite(x))
      return reject(Reason::kNonFinite, "joint_states: position of '%s' is %g", names_[k].c_str(), x);
  }
  // mimic joints: what is given is checked, what is used follows the master
  const jk_model *m = model_.get();
  for (int k = 0; k < nj_; k++) {
    if (master_[k] < 0 || msg_index_[k] < 0) continue;
    const int b = body_of_[k];
    const double expect = m->body_mimic_mult[b] * q[jq_[master_[k]]] + m->body_mimic_offset[b];
    if (!(std::abs(q[jq_[k]] - expect) <= cfg_.mimic_tolerance))
      return reject(Reason::kMimicMismatch,
                    "joint_states: mimic joint '%s' at %.9g, but %.9g * '%s' (%.9g) + %.9g = %.9g "
                    "(mimic_tolerance %g)",
                    names_[k].c_str(), q[jq_[k]], m->body_mimic_mult[b], names_[master_[k]].c_str(),
                    q[jq_[master_[k]]], m->body_mimic_offset[b], expect, cfg_.mimic_tolerance);
  }
  jk_mimic_q(m, q);
  if (have_last_ && js.header.stamp <= last_stamp_)
    return js.header.stamp == last_stamp_
               ? reject(Reason::kDuplicateStamp, "joint_states: stamp %.9f repeats the previous one",
                        js.header.stamp.toSec())
               : reject(Reason::kOutOfOrder, "joint_states: stamp %.9f is %.6f s before the previous one",
                        js.header.stamp.toSec(), seconds_between(last_stamp_, js.header.stamp));
  // velocity: used when present, of the names' length and finite; otherwise
  // differentiated, which is not a rejection but is made visible
  bool has_qd = !js.velocity.empty();
  if (has_qd && js.velocity.size() != js.name.size()) {
    has_qd = false;
    event = reject(Reason::kBadVelocity, "joint_states: %zu velocities for %zu names: velocities differentiated",
                   js.velocity.size(), js.name.size());
  }
  for (int k = 0; k < nj_ && has_qd; k++) {
    if (master_[k] >= 0) continue;  // follows the master's (below)
    const double v = qd[jv_[k]] = js.velocity[msg_index_[k]];
    if (!std::isfinite(v)) {
      has_qd = false;
      event = reject(Reason::kBadVelocity, "joint_states: velocity of '%s' is %g: velocities differentiated",
                     names_[k].c_str(), v);
    }
  }
  if (has_qd) jk_mimic_v(m, qd);
  have_last_ = true;
  last_stamp_ = js.header.stamp;
  held_[slot] = Held{js.header.stamp, now, steady, has_qd, false};
  held_size_++;
  const Reason r = release(now, steady, false);
  return r != Reason::kNone ? r : event;
}

bool KineticsPipeline::inputs_ready(const ros::Time &t) const {
  for (const auto &in : inputs_)
    if (in.size == 0 || in.ring[(in.head - 1 + kWrenchCapacity) % kWrenchCapacity].stamp < t)
      return false;
  return true;
}

// Fills the base pose into the slot's q: checked, renormalised, and made
// sign-continuous with the previous one taken (q and -q are the same rotation;
// the low-pass and the differentiator need the nearer one). kNone when done;
// kNoBasePose when the source has none (yet; not counted, why_ says why);
// otherwise the pose is bad and rejected (counted).
Reason KineticsPipeline::take_pose(int slot) {
  const ros::Time &t = held_[slot].stamp;
  double *x = &held_q_[slot * nq_];
  why_[0] = 0;
  if (!base_->base_pose(t, x, x + 3, why_, sizeof why_)) return Reason::kNoBasePose;
  static const char *const kComp[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  for (int c = 0; c < 7; c++)
    if (!std::isfinite(x[c]))
      return reject(Reason::kNonFinite, "base pose of '%s' in '%s' at %.9f: %s is %g", root_frame(),
                    world_frame(), t.toSec(), kComp[c], x[c]);
  double *u = x + 3;
  const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
  if (!(std::abs(n - 1.0) <= kQuatNormTol))
    return reject(Reason::kBadBasePose,
                  "base pose of '%s' in '%s' at %.9f: quaternion (%g, %g, %g, %g) has norm %g, not 1",
                  root_frame(), world_frame(), t.toSec(), u[0], u[1], u[2], u[3], n);
  const double dot = u[0] * prev_quat_[0] + u[1] * prev_quat_[1] + u[2] * prev_quat_[2] + u[3] * prev_quat_[3];
  const double s = (dot < 0 ? -1.0 : 1.0) / n;
  for (int c = 0; c < 4; c++) prev_quat_[c] = u[c] *= s;
  return Reason::kNone;
}

double KineticsPipeline::steady_now() const { return clock_ ? clock_->steady_seconds() : 0.0; }

Reason KineticsPipeline::release(const ros::Time &now, double steady, bool force_one) {
  Reason last = Reason::kNone;
  while (held_size_ > 0) {
    Held &h = held_[held_head_];
    // on both clocks (the header says why)
    const bool expired = seconds_between(now, h.arrival) >= cfg_.wrench_wait &&
                         (!clock_ || steady - h.arrival_steady >= cfg_.wrench_wait);
    const Reason pose = !floating_ || h.has_pose ? Reason::kNone : take_pose(held_head_);
    h.has_pose = pose == Reason::kNone;
    // a bad pose is dropped at once; a missing one may still come
    const bool wait = pose == Reason::kNoBasePose || (h.has_pose && !inputs_ready(h.stamp));
    if (!force_one && !expired && wait) break;
    Reason r = pose;
    if (h.has_pose)
      r = process(held_head_);
    else if (pose == Reason::kNoBasePose)
      r = reject(Reason::kNoBasePose,
                 "joint_states at %.9f: no pose of root link '%s' in world_frame '%s' (%s): not used",
                 h.stamp.toSec(), root_frame(), world_frame(), why_);
    held_head_ = (held_head_ + 1) % kHeldCapacity;
    held_size_--;
    if (r != Reason::kNone) last = r;
    if (force_one) break;
  }
  return last;
}

void KineticsPipeline::poll(const ros::Time &now) {
  if (!now.isZero() && now >= last_now_) release(now, steady_now(), false);
}

Reason KineticsPipeline::estimate_rate() {
  // median of the first kRateWindow intervals (even count: the middle two)
  std::array<double, kRateWindow> v = intervals_;
  const int mid = kRateWindow / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  h_ = 0.5 * (lower + upper);
  if (design(h_)) return Reason::kNone;
  const double rate = 1.0 / h_;
  h_ = 0.0;
  nintervals_ = 0;
  nsamples_ = 0;
  return reject(Reason::kFilterDesign,
                "cutoff_hz %g with filter_order %d is impossible at the estimated %.3f Hz "
                "(needs cutoff < rate / 2): set sample_rate_hz or cutoff_hz; estimating again",
                cfg_.cutoff_hz, cfg_.filter_order, rate);
}

void KineticsPipeline::start_chains(const double *q, const double *qd, bool has_qd) {
  // at rest at this sample: zero derivatives unless measured
  std::copy(q, q + nq_, q_.begin());  // the held q keeps the couplings already
  std::fill(qd_.begin(), qd_.end(), 0.0);
  std::fill(qdd_.begin(), qdd_.end(), 0.0);
  for (int k = 0; k < nj_ && has_qd; k++) {
    qd_[jv_[k]] = qd[jv_[k]];
    if (filter_on_) jk_butter_reset(&bw_, &fv_[k], qd_[jv_[k]]);
  }
  for (int c = 0; c < nq_; c++) {
    if (filter_on_) jk_butter_reset(&bw_, &fq_[c], q_[c]);
    jk_causal_vdiff_reset(&dq_[c], q_[c]);
  }
  for (int i = 0; i < nv_; i++) jk_causal_vdiff_reset(&dv_[i], qd_[i]);
  prev_has_qd_ = has_qd;
}

// Mimic joints: their chains see inputs that follow the masters', so their
// outputs do too up to rounding; set exactly, the tree dynamics see a motion
// that keeps every coupling.
void KineticsPipeline::follow_masters() {
  const jk_model *m = model_.get();
  jk_mimic_q(m, q_.data());
  jk_mimic_v(m, qd_.data());
  jk_mimic_v(m, qdd_.data());
}

// The root's body-frame velocity [omega; v] (qd_[0..5]) from the rates of its
// pose coordinates: omega = 2 vec(conj(u) du/dt), v = R^T dp/dt.
void KineticsPipeline::base_velocity() {
  const double *u = &q_[3], *du = &rate_[3], *dp = &rate_[0];
  double c[3], t[3];
  cross(c, u, du);
  for (int e = 0; e < 3; e++) qd_[e] = 2.0 * (u[3] * du[e] - du[3] * u[e] - c[e]);
  // R^T dp = dp - 2 w (u x dp) + 2 u x (u x dp), u the vector part, w the scalar
  cross(c, u, dp);
  cross(t, u, c);
  for (int e = 0; e < 3; e++) qd_[3 + e] = dp[e] - 2.0 * u[3] * c[e] + 2.0 * t[e];
}

void KineticsPipeline::step_chains(double dt, const double *q, const double *qd, bool has_qd) {
  for (int c = 0; c < nq_; c++) q_[c] = filter_on_ ? jk_butter_step(&bw_, &fq_[c], q[c]) : q[c];
  if (floating_ && filter_on_) {
    // the filtered quaternion is near unit (its input is): back onto the sphere
    double *u = &q_[3];
    const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
    for (int c = 0; c < 4; c++) u[c] /= n;
  }
  for (int c = 0; c < nq_; c++) rate_[c] = jk_causal_vdiff_step(&dq_[c], dt, q_[c]);
  for (int k = 0; k < nj_; k++) {
    const int iv = jv_[k];
    double v = rate_[jq_[k]];
    if (has_qd) {
      if (filter_on_ && !prev_has_qd_) jk_butter_reset(&bw_, &fv_[k], qd[iv]);
      v = filter_on_ ? jk_butter_step(&bw_, &fv_[k], qd[iv]) : qd[iv];
    }
    qd_[iv] = v;
  }
  if (floating_) base_velocity();
  for (int i = 0; i < nv_; i++) qdd_[i] = jk_causal_vdiff_step(&dv_[i], dt, qd_[i]);
  prev_has_qd_ = has_qd;
  follow_masters();
}

Reason KineticsPipeline::process(int slot) {
  const Held &h = held_[slot];
  const double *q = &held_q_[slot * nq_], *qd = &held_qd_[slot * nv_];
  Reason event = Reason::kNone;
  double dt = 0.0;  // s since the previous sample (exact: integer nanoseconds)
  if (nsamples_ > 0) {
    dt = seconds_between(h.stamp, prev_t_);
    const long missing = h_ > 0 && dt > 2.0 * h_ ? std::lround(dt / h_) - 1 : 0;
    drops_ += missing;
    if (h_ > 0 && dt > kBreakIntervals * h_) {
      event = reject(Reason::kTimingBreak,
                     "joint_states: %.6f s since the previous one (%ld missing at %.6f s): "
                     "derivatives restart from rest", dt, missing, h_);
      restart();
    } else if (h_ == 0) {
      intervals_[nintervals_++] = dt;  // h_ == 0: fewer than kRateWindow so far
    }
  }
  prev_t_ = h.stamp;
  if (h_ == 0 && filter_on_) {
    // warm-up with low-pass: keep the sample; at the last one design and replay
    const int i = nsamples_++;
    std::copy(q, q + nq_, &warm_q_[i * nq_]);
    std::copy(qd, qd + nv_, &warm_qd_[i * nv_]);
    warm_has_qd_[i] = h.has_qd;
    if (nintervals_ < kRateWindow) return event;
    const Reason r = estimate_rate();
    if (r != Reason::kNone) return r;
    start_chains(&warm_q_[0], &warm_qd_[0], warm_has_qd_[0]);
    for (int j = 1; j <= i; j++) step_chains(h_, &warm_q_[j * nq_], &warm_qd_[j * nv_], warm_has_qd_[j]);
  } else {
    // the low-pass output lives on its uniform grid (header comment)
    if (nsamples_ == 0)
      start_chains(q, qd, h.has_qd);
    else
      step_chains(filter_on_ ? h_ : dt, q, qd, h.has_qd);
    nsamples_++;
    if (h_ == 0 && nintervals_ == kRateWindow) estimate_rate();  // no low-pass: cannot fail
  }
  const Reason r = compute(h.stamp, q);
  return r != Reason::kNone ? r : event;
}

void KineticsPipeline::to_world(const WrenchSample &s, double w[6]) const {
  if (s.link < 0) {
    for (int c = 0; c < 6; c++) w[c] = s.w[c];
    return;
  }
  double R[9], p[3];
  jk_link_pose(model_.get(), data_, s.link, R, p);
  jk_wrench_to_parent(R, p, s.w, w);
}

bool KineticsPipeline::align(int input, const ros::Time &t, double w[6]) {
  const WrenchInput &in = inputs_[input];
  // newest first: a = newest sample at or before t, b = the one after it
  int a = -1, b = -1;
  for (int n = 0; n < in.size; n++) {
    const int idx = (in.head - 1 - n + 2 * kWrenchCapacity) % kWrenchCapacity;
    if (in.ring[idx].stamp <= t) {
      a = idx;
      break;
    }
    b = idx;
  }
  const double max_age = in.max_age;
  const double da = a >= 0 ? seconds_between(t, in.ring[a].stamp) : INFINITY;
  const double db = b >= 0 ? seconds_between(in.ring[b].stamp, t) : INFINITY;
  const bool a_ok = da <= max_age, b_ok = db <= max_age;
  if (!a_ok && !b_ok) return false;
  if (a_ok && b_ok && in.ring[a].link == in.ring[b].link) {
    const double s = da / (da + db);
    WrenchSample x = in.ring[a];
    for (int c = 0; c < 6; c++) x.w[c] += s * (in.ring[b].w[c] - in.ring[a].w[c]);
    to_world(x, w);
  } else {
    to_world(in.ring[a_ok && (!b_ok || da <= db) ? a : b], w);
  }
  return true;
}

Reason KineticsPipeline::compute(const ros::Time &t, const double *q_raw) {
  const jk_model *m = model_.get();
  const int nw = static_cast<int>(inputs_.size());
  Reason event = Reason::kNone;
  bool skip = false;
  if (nw > 0) {
    // link-frame wrenches are resolved at the sample's own (raw) positions
    jk_kinematics(m, data_, q_raw);
    for (int i = 0; i < nw; i++) {
      WrenchInput &in = inputs_[i];
      double *w = &wworld_[6 * i];
      if (!align(i, t, w)) {
        in.stale++;
        event = reject(Reason::kStaleWrench,
                       "wrench '%s': no sample within max_age %.3f s of stamp %.9f: %s",
                       cfg_.wrenches[i].topic.c_str(), in.max_age, t.toSec(),
                       cfg_.stale_skip ? "nothing published" : "treated as no contact");
        if (cfg_.stale_skip) {
          in.filt_ready = false;
          skip = true;
          continue;
        }
        for (int c = 0; c < 6; c++) w[c] = 0.0;
      }
      if (filter_on_) {
        if (!in.filt_ready)
          for (int c = 0; c < 6; c++) jk_butter_reset(&bw_, &in.filt[c], w[c]);
        in.filt_ready = true;
        for (int c = 0; c < 6; c++) w[c] = jk_butter_step(&bw_, &in.filt[c], w[c]);
      }
    }
  }
  if (skip) return event;

  // external forces in body coordinates at the positions used
  std::fill(fext_.begin(), fext_.end(), 0.0);
  if (nw > 0) {
    if (filter_on_) jk_kinematics(m, data_, q_.data());
    const double origin[3] = {0.0, 0.0, 0.0};
    for (size_t l = 0; l < winput_.size(); l++) {  // inputs on welded-to-world links load nothing
      const double *w = &wworld_[6 * winput_[l]];
      double *f = &wf_[6 * l];
      jk_wrench_world(m, data_, wbody_[l], w + 3, origin, w, f);
      for (int c = 0; c < 6; c++) fext_[6 * wbody_[l] + c] += f[c];
    }
  }

  // the effort and its split (data_->f: the joint reactions, which no later
  // call changes), then the induced accelerations of this sample's tau (all
  // of it: with a moving base its six base entries are the residual; the
  // tree's efforts: jk_induced folds mimic joints' onto their masters itself)
  int rc = jk_effort_split(m, data_, q_.data(), qd_.data(), qdd_.data(), fext_.data(), tau_.data(),
                           inert_.data(), cor_.data(), grav_.data(), ext_.data());
  if (rc == JK_OK && cfg_.publish_induced)
    rc = jk_induced(m, data_, q_.data(), qd_.data(), tau_.data(), static_cast<int>(wbody_.size()),
                    wbody_.data(), wf_.data(), induced_out_.data());
  // mimic joints: each master's efforts become its coordinate's generalized
  // forces (a follower keeps its own); the split folds alike, and still sums
  if (rc == JK_OK)
    for (auto *v : {&tau_, &inert_, &cor_, &grav_, &ext_}) jk_mimic_fold(m, v->data());
  if (rc == JK_OK) jk_joint_power(m, tau_.data(), qd_.data(), power_.data());
  if (rc != JK_OK || !outputs_finite()) {
    // the filters and differentiators hold the values that overflowed (an
    // IIR keeps them for long): the next sample starts the chains afresh
    restart();
    return reject(Reason::kNonFinite, "joint_states at %.9f: dynamics failed (%s): nothing published",
                  t.toSec(), rc == JK_OK ? "non-finite result" : data_->error);
  }

  // values refer to the stamp minus the low-pass delay
  fill(t.toSec() > delay_ ? t - ros::Duration(delay_) : t);
  outputs_++;
  if (sink_) sink_->on_output();
  return event;
}

// Every value fill() publishes, before it does: finite inputs can still
// overflow (a velocity of 1e110 rad/s gives efforts of ~1e220 and powers of inf).
bool KineticsPipeline::outputs_finite() const {
  auto ok = [](const std::vector<double> &v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (!ok(q_) || !ok(qd_) || !ok(qdd_) || !ok(tau_) || !ok(inert_) || !ok(cor_) || !ok(grav_) ||
      !ok(ext_) || !ok(power_))
    return false;
  for (int k = 0; k < nj_; k++)
    for (int c = 0; c < 6; c++)
      if (!std::isfinite(data_->f[6 * body_of_[k] + c])) return false;
  if (cfg_.publish_induced && !ok(induced_out_)) return false;
  for (int k = 0; k < nj_; k++)
    if (!std::isfinite(tau_[jv_[k]] * cfg_.marker_scale)) return false;  // arrow length
  return true;
}

void KineticsPipeline::fill(const ros::Time &stamp) {
  const jk_model *m = model_.get();
  efforts_.header.stamp = powers_.header.stamp = kinetics_.header.stamp = stamp;
  for (int k = 0; k < nj_; k++) {
    const int iv = jv_[k];
    efforts_.position[k] = kinetics_.position[k] = q_[jq_[k]];
    efforts_.velocity[k] = kinetics_.velocity[k] = qd_[iv];
    efforts_.effort[k] = kinetics_.effort[k] = tau_[iv];
    kinetics_.acceleration[k] = qdd_[iv];
    kinetics_.effort_inertial[k] = inert_[iv];
    kinetics_.effort_velocity[k] = cor_[iv];
    kinetics_.effort_gravity[k] = grav_[iv];
    kinetics_.effort_external[k] = ext_[iv];
    powers_.power[k] = kinetics_.power[k] = power_[iv];

    const int b = body_of_[k];
    const double *f = &data_->f[6 * b];
    geometry_msgs::WrenchStamped &r = reactions_[k];
    r.header.stamp = stamp;
    wrench_to_msg(f, r.wrench);

    // arrow along +-axis, length |effort| * scale; red generation, blue absorption
    visualization_msgs::Marker &mk = markers_.markers[k];
    mk.header.stamp = stamp;
    const double *axis = &m->body_axis[3 * b];
    const double len = tau_[iv] * cfg_.marker_scale;
    mk.points[1].x = axis[0] * len;
    mk.points[1].y = axis[1] * len;
    mk.points[1].z = axis[2] * len;
    const bool gen = power_[iv] > 0, abs = power_[iv] < 0;
    mk.color.r = gen ? 1.0f : (abs ? 0.0f : 0.5f);
    mk.color.g = gen || abs ? 0.0f : 0.5f;
    mk.color.b = abs ? 1.0f : (gen ? 0.0f : 0.5f);
  }
  if (floating_) {
    // the floating joint's efforts [n; f] (S = identity): root frame, about its origin
    geometry_msgs::WrenchStamped &r = base_residual_;
    r.header.stamp = stamp;
    wrench_to_msg(tau_.data(), r.wrench);
  }
  if (cfg_.publish_induced) {
    induced_.header.stamp = stamp;
    const size_t nsrc = induced_.source.size(), ncol = induced_col_.size();
    // core: column-major nv x (nv + 2 + nw); message: row-major, joint rows only
    for (int k = 0; k < nj_; k++) {
      const int i = jv_[k];
      double *row = &induced_.acceleration[k * nsrc];
      for (size_t j = 0; j < ncol; j++)
        row[j] = induced_col_[j] < 0 ? 0.0 : induced_out_[induced_col_[j] * nv_ + i];
      if (floating_) {
        // base_residual: what the six residual efforts cause together (M^-1
        // is linear, so their columns add up to M^-1 [residual; 0])
        double s = 0.0;
        for (int c = 0; c < 6; c++) s += induced_out_[c * nv_ + i];
        row[ncol] = s;
      }
    }
  }
}

Reason KineticsPipeline::on_wrench(int input, const geometry_msgs::WrenchStamped &w, const ros::Time &now,
                                   const double *R, const double *p) {
  if (now.isZero())
    return reject(Reason::kNoClock, "wrench '%s': ROS time is 0 (use_sim_time without /clock?): waiting",
                  cfg_.wrenches[input].topic.c_str());
  const bool jumped = clock_jumped(now);
  return jump_reported(accept_wrench(input, w, now, R, p), jumped);
}

Reason KineticsPipeline::accept_wrench(int input, const geometry_msgs::WrenchStamped &w, const ros::Time &now,
                                       const double *R, const double *p) {
  WrenchInput &in = inputs_[input];
  const char *topic = cfg_.wrenches[input].topic.c_str();
  const ros::Time &t = w.header.stamp;
  if (t.isZero()) return reject(Reason::kZeroStamp, "wrench '%s': header.stamp is 0", topic);
  if (w.header.frame_id.empty()) return reject(Reason::kEmptyFrame, "wrench '%s': header.frame_id is empty", topic);
  double raw[6];
  wrench_from_msg(w.wrench, raw);
  static const char *const kComp[6] = {"torque.x", "torque.y", "torque.z", "force.x", "force.y", "force.z"};
  for (int c = 0; c < 6; c++)
    if (!std::isfinite(raw[c])) return reject(Reason::kNonFinite, "wrench '%s': %s is %g", topic, kComp[c], raw[c]);
  const int link = jk_model_link(model_.get(), w.header.frame_id.c_str());
  if (link < 0 && (!R || !p))
    return reject(Reason::kUnknownFrame,
                  "wrench '%s': frame_id '%s' is neither a URDF link nor transformable by tf to '%s' at %.9f",
                  topic, w.header.frame_id.c_str(), world_frame(), t.toSec());
  if (in.size > 0) {
    const ros::Time &newest = in.ring[(in.head - 1 + kWrenchCapacity) % kWrenchCapacity].stamp;
    if (t <= newest)
      return t == newest ? reject(Reason::kDuplicateStamp, "wrench '%s': stamp %.9f repeats the previous one", topic,
                                  t.toSec())
                         : reject(Reason::kOutOfOrder, "wrench '%s': stamp %.9f is %.6f s before the previous one",
                                  topic, t.toSec(), seconds_between(newest, t));
  }
  WrenchSample &s = in.ring[in.head];
  s.stamp = t;
  s.link = link;
  if (link >= 0)
    for (int c = 0; c < 6; c++) s.w[c] = raw[c];
  else
    jk_wrench_to_parent(R, p, raw, s.w);
  in.head = (in.head + 1) % kWrenchCapacity;
  if (in.size < kWrenchCapacity) in.size++;
  return release(now, steady_now(), false);
}

}  // namespace jk
