#include "kinetics_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "joint_kinetics/kinetics_msg.h"
#include "joint_kinetics/wrench_msg.h"

namespace jk {

namespace {

// the index of name in names, or -1
int index_in(const std::vector<std::string> &names, const std::string &name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

void require(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument(what);
}

int64_t nsec(const ros::Time &t) { return static_cast<int64_t>(t.toNSec()); }

}  // namespace

const char *reason_name(Reason r) { return jk_est_reason_name(static_cast<int>(r)); }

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
  jk_model *m = model_.get();
  require(m != nullptr, "no model");
  nq_ = m->nq;
  nv_ = m->nv;
  // what only the node's names can say (the rest: jk_estimator_create)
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
  require(std::isfinite(cfg.marker_scale) && cfg.marker_scale >= 0, "marker_scale: must be >= 0");
  nj_ = floating_ ? nv_ - 6 : nv_;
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
  measured_.assign(m->nbody, 1);
  q_.assign(nq_, 0.0);
  qd_.assign(nv_, 0.0);

  // the estimator's configuration: the node's parameters, wrench links by name
  const int nw = static_cast<int>(cfg.wrenches.size());
  std::vector<jk_est_wrench_input> inputs(nw);
  for (int i = 0; i < nw; i++) {
    inputs[i].name = cfg.wrenches[i].topic.c_str();
    inputs[i].link = link_index(*m, cfg.wrenches[i].link);
    inputs[i].max_age = cfg.wrenches[i].max_age;
    if (!floating_ && m->link_body[inputs[i].link] == 0)  // received and aligned, but loads nothing
      warnings_.push_back("external_wrenches[" + std::to_string(i) + "] ('" + cfg.wrenches[i].topic +
                          "'): link '" + cfg.wrenches[i].link +
                          "' is welded to the fixed world (the root link's body): a wrench on it "
                          "loads no joint and is ignored");
  }
  // the device's joints by name (moving URDF joints; none given: all of them)
  std::vector<int> dev_dofs;
  if (cfg.device != DeviceSource::kNone) {
    dev_names_ = cfg.device_joints.empty() ? names_ : cfg.device_joints;
    for (const std::string &name : dev_names_) {
      const int k = index_in(names_, name);
      require(k >= 0, "device_joints: '" + name + "' is not a moving joint of the URDF");
      dev_jv_.push_back(jv_[k]);
    }
    dev_dofs = dev_jv_;
    dev_msg_index_.assign(dev_names_.size(), -1);
    dev_js_index_.assign(dev_names_.size(), -1);
    dev_.assign(nv_, 0.0);
  }
  jk_est_config ec = jk_estimator_defaults();
  std::copy(cfg.gravity.begin(), cfg.gravity.end(), ec.gravity);
  ec.cutoff_hz = cfg.cutoff_hz;
  ec.filter_order = cfg.filter_order;
  ec.sample_rate_hz = cfg.sample_rate_hz;
  ec.wrench_max_age = cfg.wrench_max_age;
  ec.stale_skip = cfg.stale_skip;
  ec.wrench_wait = cfg.wrench_wait;
  ec.steady_clock = clock != nullptr;
  ec.mimic_tolerance = cfg.mimic_tolerance;
  ec.moving_base = floating_;
  ec.induced = cfg.publish_induced;
  ec.effort_scale = cfg.marker_scale;  // the arrow lengths are published too
  ec.state_name = "joint_states";
  ec.world_name = world_frame();
  ec.nwrench = nw;
  ec.external_wrenches = inputs.data();
  ec.base_pose = floating_ ? base_pose_thunk : nullptr;
  ec.base_pose_user = this;
  ec.on_output = output_thunk;
  ec.on_output_user = this;
  ec.ndevice = static_cast<int>(dev_dofs.size());  // duplicates: named by jk_estimator_create
  ec.device_dofs = dev_dofs.data();
  ec.device_max_age = cfg.device_max_age;
  ec.device_name = cfg.device == DeviceSource::kJointStates ? "joint_states" : "device_efforts";

  // preallocated messages: names and frames set once, values sized once
  size_kinetics_msgs(names_, efforts_, powers_, kinetics_);
  if (has_device()) {
    bio_efforts_ = efforts_;
    bio_powers_ = powers_;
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
  // constructor that throws, so the estimator would leak)
  char err[256];
  est_ = jk_estimator_create(m, &ec, err, sizeof err);
  if (!est_) throw std::invalid_argument(err);
  if (cfg.publish_induced) {
    // published sources and the estimator's column each one is (base_residual:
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
      induced_col_.push_back(jk_estimator_induced_column(est_, i));
    }
    if (floating_) induced_.source.push_back("base_residual");
    induced_.acceleration.assign(nj_ * induced_.source.size(), 0.0);
  }
}

KineticsPipeline::~KineticsPipeline() { jk_estimator_destroy(est_); }

Reason KineticsPipeline::note(Reason r, const char *fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return static_cast<Reason>(jk_estimator_note(est_, static_cast<int>(r), "%s", buf));
}

void KineticsPipeline::reset() { jk_estimator_reset(est_); }

bool KineticsPipeline::is_link(const std::string &frame) const {
  return jk_model_link(model_.get(), frame.c_str()) >= 0;
}

ros::Time KineticsPipeline::last_state_stamp() const {
  ros::Time stamp;
  stamp.fromNSec(static_cast<uint64_t>(jk_estimator_last_state(est_)));
  return stamp;
}

int64_t KineticsPipeline::steady_ns() const {
  return clock_ ? std::llround(clock_->steady_seconds() * 1e9) : 0;
}

int KineticsPipeline::base_pose_thunk(void *self, int64_t t, double p[3], double quat[4], char *why, size_t len) {
  auto *me = static_cast<KineticsPipeline *>(self);
  ros::Time stamp;
  stamp.fromNSec(static_cast<uint64_t>(t));
  return me->base_->base_pose(stamp, p, quat, why, len) ? 1 : 0;
}

void KineticsPipeline::output_thunk(void *self, const jk_est_output *out) {
  auto *me = static_cast<KineticsPipeline *>(self);
  me->fill(*out);
  if (me->sink_) me->sink_->on_output();
}

// a name that appears twice in a message (kDuplicateName), else kNone
Reason KineticsPipeline::check_unique(const char *what, const std::vector<std::string> &names) {
  for (size_t i = 0; i < names.size(); i++)
    for (size_t j = i + 1; j < names.size(); j++)
      if (names[i] == names[j])
        return note(Reason::kDuplicateName, "%s: joint name '%s' appears twice (at %zu and %zu)", what,
                    names[i].c_str(), i, j);
  return Reason::kNone;
}

Reason KineticsPipeline::resolve_names(const sensor_msgs::JointState &js) {
  resolved_ = false;
  const Reason dup = check_unique("joint_states", js.name);
  if (dup != Reason::kNone) return dup;
  for (int k = 0; k < nj_; k++) {
    msg_index_[k] = index_in(js.name, names_[k]);
    if (msg_index_[k] < 0 && master_[k] < 0)  // a mimic joint follows its master
      return note(Reason::kMissingJoint, "joint_states: moving URDF joint '%s' is missing",
                    names_[k].c_str());
  }
  msg_names_ = js.name;
  resolved_ = true;
  for (size_t d = 0; d < dev_names_.size(); d++) dev_js_index_[d] = index_in(js.name, dev_names_[d]);
  // mimic joints the message gives are checked against their masters
  for (int k = 0; k < nj_; k++) measured_[body_of_[k]] = msg_index_[k] >= 0;
  jk_estimator_set_measured(est_, measured_.data());
  std::string extra;
  for (const auto &name : js.name) {
    bool known = false;
    for (const auto &mine : names_) known = known || name == mine;
    if (!known) extra += (extra.empty() ? "" : ", ") + name;
  }
  if (!extra.empty())
    return note(Reason::kExtraNames, "joint_states: ignoring names not moving joints of the URDF: %s",
                  extra.c_str());
  return Reason::kNone;
}


Reason KineticsPipeline::on_joint_state(const sensor_msgs::JointState &js, const ros::Time &now) {
  if (now.isZero())
    return note(Reason::kNoClock, "joint_states: ROS time is 0 (use_sim_time without /clock?): waiting");
  return accept_joint_state(js, now);
}

Reason KineticsPipeline::accept_joint_state(const sensor_msgs::JointState &js, const ros::Time &now) {
  Reason event = Reason::kNone;
  if (js.header.stamp.isZero()) return note(Reason::kZeroStamp, "joint_states: header.stamp is 0");
  if (js.position.empty()) return note(Reason::kEmptyPosition, "joint_states: position is empty");
  if (js.name.size() != js.position.size())
    return note(Reason::kLengthMismatch, "joint_states: %zu names but %zu positions", js.name.size(),
                js.position.size());
  if (!resolved_ || js.name != msg_names_) {
    Reason r = resolve_names(js);
    if (r != Reason::kNone && r != Reason::kExtraNames) return r;
    if (r == Reason::kExtraNames) event = r;
  }
  // by name into model order (a mimic joint not in the message: the
  // estimator ignores its entry)
  for (int k = 0; k < nj_; k++)
    if (msg_index_[k] >= 0) q_[jq_[k]] = js.position[msg_index_[k]];
  // velocity: used when present, of the names' length (finite: the estimator);
  // otherwise differentiated, which is not a rejection but is made visible
  bool has_qd = !js.velocity.empty();
  if (has_qd && js.velocity.size() != js.name.size()) {
    has_qd = false;
    event = note(Reason::kBadVelocity, "joint_states: %zu velocities for %zu names: velocities differentiated",
                 js.velocity.size(), js.name.size());
  }
  for (int k = 0; k < nj_ && has_qd; k++)
    if (master_[k] < 0) qd_[jv_[k]] = js.velocity[msg_index_[k]];  // a follower's follows its master
  Reason r;
  if (cfg_.device == DeviceSource::kJointStates) {
    // the effort field is the device's, at the state's own stamp
    r = device_efforts("joint_states", js, dev_js_index_);
    if (r == Reason::kNone)
      r = static_cast<Reason>(jk_estimator_push_state_device(est_, nsec(now), steady_ns(), nsec(js.header.stamp),
                                                             q_.data(), has_qd ? qd_.data() : nullptr, dev_.data()));
  } else {
    r = static_cast<Reason>(jk_estimator_push_state(est_, nsec(now), steady_ns(), nsec(js.header.stamp), q_.data(),
                                                    has_qd ? qd_.data() : nullptr));
  }
  return r != Reason::kNone ? r : event;
}

Reason KineticsPipeline::device_efforts(const char *what, const sensor_msgs::JointState &d,
                                        const std::vector<int> &index) {
  if (d.effort.size() != d.name.size())
    return note(Reason::kLengthMismatch, "%s: %zu efforts for %zu names (the device efforts)", what, d.effort.size(),
                d.name.size());
  for (size_t k = 0; k < dev_names_.size(); k++) {
    if (index[k] < 0)
      return note(Reason::kMissingJoint, "%s: device joint '%s' is missing", what, dev_names_[k].c_str());
    dev_[dev_jv_[k]] = d.effort[index[k]];
  }
  return Reason::kNone;
}

Reason KineticsPipeline::on_device(const sensor_msgs::JointState &d, const ros::Time &now) {
  const char *what = "device_efforts";
  if (cfg_.device != DeviceSource::kTopic)
    return note(Reason::kNoDevice, "%s: the device efforts are not read from a topic: ignored", what);
  if (now.isZero()) return note(Reason::kNoClock, "%s: ROS time is 0 (use_sim_time without /clock?): waiting", what);
  if (d.header.stamp.isZero()) return note(Reason::kZeroStamp, "%s: header.stamp is 0", what);
  if (!dev_resolved_ || d.name != dev_msg_names_) {
    const Reason dup = check_unique(what, d.name);
    if (dup != Reason::kNone) return dup;
    for (size_t k = 0; k < dev_names_.size(); k++) dev_msg_index_[k] = index_in(d.name, dev_names_[k]);
    dev_msg_names_ = d.name;
    dev_resolved_ = true;
  }
  const Reason r = device_efforts(what, d, dev_msg_index_);
  if (r != Reason::kNone) return r;
  return static_cast<Reason>(
      jk_estimator_push_device(est_, nsec(now), steady_ns(), nsec(d.header.stamp), dev_.data()));
}

void KineticsPipeline::fill(const jk_est_output &out) {
  const jk_model *m = model_.get();
  ros::Time stamp;
  stamp.fromNSec(static_cast<uint64_t>(out.stamp));
  efforts_.header.stamp = powers_.header.stamp = kinetics_.header.stamp = stamp;
  bio_efforts_.header.stamp = bio_powers_.header.stamp = stamp;
  for (int k = 0; k < nj_; k++) {
    const int iv = jv_[k];
    set_kinetics_msgs(k, jq_[k], iv, out, efforts_, powers_, kinetics_);
    if (out.biological) {
      bio_efforts_.position[k] = efforts_.position[k];
      bio_efforts_.velocity[k] = efforts_.velocity[k];
      bio_efforts_.effort[k] = out.biological[iv];
      bio_powers_.power[k] = out.biological_power[iv];
    }

    const int b = body_of_[k];
    const double *f = &out.reaction[6 * b];
    geometry_msgs::WrenchStamped &r = reactions_[k];
    r.header.stamp = stamp;
    wrench_to_msg(f, r.wrench);

    // arrow along +-axis, length |effort| * scale; red generation, blue absorption
    visualization_msgs::Marker &mk = markers_.markers[k];
    mk.header.stamp = stamp;
    const double *axis = &m->body_axis[3 * b];
    const double len = out.tau[iv] * cfg_.marker_scale;
    mk.points[1].x = axis[0] * len;
    mk.points[1].y = axis[1] * len;
    mk.points[1].z = axis[2] * len;
    const bool gen = out.power[iv] > 0, abs = out.power[iv] < 0;
    mk.color.r = gen ? 1.0f : (abs ? 0.0f : 0.5f);
    mk.color.g = gen || abs ? 0.0f : 0.5f;
    mk.color.b = abs ? 1.0f : (gen ? 0.0f : 0.5f);
  }
  if (floating_) {
    // the floating joint's efforts [n; f] (S = identity): root frame, about its origin
    geometry_msgs::WrenchStamped &r = base_residual_;
    r.header.stamp = stamp;
    wrench_to_msg(out.tau, r.wrench);
  }
  if (cfg_.publish_induced) {
    induced_.header.stamp = stamp;
    const size_t nsrc = induced_.source.size(), ncol = induced_col_.size();
    // estimator: column-major nv x (nv + 2 + nw); message: row-major, joint rows only
    for (int k = 0; k < nj_; k++) {
      const int i = jv_[k];
      double *row = &induced_.acceleration[k * nsrc];
      for (size_t j = 0; j < ncol; j++)
        row[j] = induced_col_[j] < 0 ? 0.0 : out.induced[induced_col_[j] * nv_ + i];
      if (floating_) {
        // base_residual: what the six residual efforts cause together (M^-1
        // is linear, so their columns add up to M^-1 [residual; 0])
        double s = 0.0;
        for (int c = 0; c < 6; c++) s += out.induced[c * nv_ + i];
        row[ncol] = s;
      }
    }
  }
}

Reason KineticsPipeline::on_wrench(int input, const geometry_msgs::WrenchStamped &w, const ros::Time &now,
                                   const double *R, const double *p) {
  const char *topic = cfg_.wrenches[input].topic.c_str();
  if (now.isZero())
    return note(Reason::kNoClock, "wrench '%s': ROS time is 0 (use_sim_time without /clock?): waiting", topic);
  const ros::Time &t = w.header.stamp;
  if (t.isZero()) return note(Reason::kZeroStamp, "wrench '%s': header.stamp is 0", topic);
  if (w.header.frame_id.empty()) return note(Reason::kEmptyFrame, "wrench '%s': header.frame_id is empty", topic);
  const int link = jk_model_link(model_.get(), w.header.frame_id.c_str());
  if (link < 0 && (!R || !p))
    return note(Reason::kUnknownFrame,
                "wrench '%s': frame_id '%s' is neither a URDF link nor transformable by tf to '%s' at %.9f", topic,
                w.header.frame_id.c_str(), world_frame(), t.toSec());
  double raw[6];
  wrench_from_msg(w.wrench, raw);
  return static_cast<Reason>(
      jk_estimator_push_wrench(est_, nsec(now), steady_ns(), input, nsec(t), raw, link, R, p));
}

void KineticsPipeline::poll(const ros::Time &now) { jk_estimator_poll(est_, nsec(now), steady_ns()); }

}  // namespace jk
