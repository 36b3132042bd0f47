#include "kinetics_node.h"

#include <cstdio>
#include <stdexcept>
#include <string>

#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

namespace jk {

namespace {

// Outputs: 1 s of 1 kHz may queue per subscriber before roscpp drops the oldest.
constexpr uint32_t kQueue = 1000;
// Inputs: what may queue while the callback thread is held up (a burst from a
// bag, a scheduling hiccup) before roscpp drops the oldest, silently: 0.2 s of
// a 10 kHz force plate played at 5x (50 kHz), 2 s of 5 kHz joint states. At
// most a few MB, and only while the node is behind.
constexpr uint32_t kInputQueue = 10000;

std::string read_robot_description(const ros::NodeHandle &nh) {
  std::string key, xml;
  // a nodelet at the top level has the namespace "", from which the
  // master's search finds nothing
  const std::string ns = nh.getNamespace().empty() ? "/" : nh.getNamespace();
  if (!ros::param::search(ns, "robot_description", key))
    throw std::runtime_error("parameter robot_description is not set (searched up from namespace '" + ns + "')");
  if (!nh.getParam(key, xml)) throw std::runtime_error("parameter " + key + " is not a string");
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::runtime_error("parameter " + key + " is empty");
  return xml;
}

double number(const XmlRpc::XmlRpcValue &v, const std::string &what) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw std::invalid_argument(what + ": not a number");
}

std::vector<WrenchInputConfig> read_wrench_inputs(const ros::NodeHandle &pnh) {
  std::vector<WrenchInputConfig> out;
  XmlRpc::XmlRpcValue list;
  if (!pnh.getParam("external_wrenches", list)) return out;
  const std::string where = pnh.resolveName("external_wrenches");
  if (list.getType() != XmlRpc::XmlRpcValue::TypeArray)
    throw std::invalid_argument(where + ": must be a list of {topic: ..., link: ...}");
  for (int i = 0; i < list.size(); i++) {
    XmlRpc::XmlRpcValue &e = list[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (e.getType() != XmlRpc::XmlRpcValue::TypeStruct || !e.hasMember("topic") || !e.hasMember("link") ||
        e["topic"].getType() != XmlRpc::XmlRpcValue::TypeString ||
        e["link"].getType() != XmlRpc::XmlRpcValue::TypeString)
      throw std::invalid_argument(at + ": must be {topic: STRING, link: STRING[, max_age: SECONDS]}");
    out.push_back({static_cast<std::string>(e["topic"]), static_cast<std::string>(e["link"])});
    if (out.back().topic.empty()) throw std::invalid_argument(at + ": empty topic");
    if (e.hasMember("max_age")) out.back().max_age = number(e["max_age"], at + ".max_age");
  }
  return out;
}

PipelineConfig read_config(const ros::NodeHandle &pnh) {
  PipelineConfig c;
  c.wrenches = read_wrench_inputs(pnh);
  XmlRpc::XmlRpcValue g;
  if (pnh.getParam("gravity", g)) {
    const std::string where = pnh.resolveName("gravity");
    if (g.getType() != XmlRpc::XmlRpcValue::TypeArray || g.size() != 3)
      throw std::invalid_argument(where + ": must be [gx, gy, gz] (m/s^2)");
    for (int i = 0; i < 3; i++) c.gravity[i] = number(g[i], where);
  }
  pnh.param("cutoff_hz", c.cutoff_hz, c.cutoff_hz);
  pnh.param("filter_order", c.filter_order, c.filter_order);
  pnh.param("sample_rate_hz", c.sample_rate_hz, c.sample_rate_hz);
  pnh.param("wrench_max_age", c.wrench_max_age, c.wrench_max_age);
  std::string stale = "skip";
  pnh.param("stale_wrench", stale, stale);
  if (stale != "zero" && stale != "skip")
    throw std::invalid_argument(pnh.resolveName("stale_wrench") + ": '" + stale + "', must be zero or skip");
  c.stale_skip = stale == "skip";
  pnh.param("wrench_wait", c.wrench_wait, c.wrench_wait);
  pnh.param("publish_induced", c.publish_induced, c.publish_induced);
  pnh.param("marker_scale", c.marker_scale, c.marker_scale);
  pnh.param("world_frame", c.world_frame, c.world_frame);
  pnh.param("mimic_tolerance", c.mimic_tolerance, c.mimic_tolerance);
  std::string device = "none";
  pnh.param("device_source", device, device);
  if (device != "none" && device != "topic" && device != "joint_states")
    throw std::invalid_argument(pnh.resolveName("device_source") + ": '" + device +
                                "', must be none, topic or joint_states");
  c.device = device == "topic" ? DeviceSource::kTopic
                               : device == "joint_states" ? DeviceSource::kJointStates : DeviceSource::kNone;
  XmlRpc::XmlRpcValue joints;
  if (pnh.getParam("device_joints", joints)) {
    const std::string where = pnh.resolveName("device_joints");
    if (joints.getType() != XmlRpc::XmlRpcValue::TypeArray)
      throw std::invalid_argument(where + ": must be a list of joint names");
    for (int i = 0; i < joints.size(); i++) {
      if (joints[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        throw std::invalid_argument(where + "[" + std::to_string(i) + "]: not a joint name (string)");
      c.device_joints.push_back(static_cast<std::string>(joints[i]));
    }
  }
  pnh.param("device_max_age", c.device_max_age, c.device_max_age);
  return c;
}

// The master's /run_id, without waiting for an unreachable master (which
// ros::param::get would, and then hold up the watch thread's exit).
bool master_run_id(std::string *id) {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  request[1] = std::string("/run_id");
  if (!ros::master::execute("getParam", request, response, payload, false)) return false;
  if (payload.getType() != XmlRpc::XmlRpcValue::TypeString) return false;
  *id = static_cast<std::string>(payload);
  return true;
}

// not a rejected message: the sample was used (a stale wrench only under
// stale_wrench "zero"; it is counted per input besides)
bool is_event(Reason r, bool stale_skip) {
  return r == Reason::kClockJump || r == Reason::kTimingBreak || r == Reason::kExtraNames ||
         r == Reason::kHeldOverflow || r == Reason::kBadVelocity ||
         ((r == Reason::kStaleWrench || r == Reason::kStaleDevice) && !stale_skip);
}

}  // namespace

KineticsNode::KineticsNode(ros::NodeHandle nh, ros::NodeHandle pnh, Host host)
    : nh_(nh),
      pnh_(pnh),
      cfg_(read_config(pnh)),
      tf_listener_(tf_),
      // named by the private namespace: the node's name, or the nodelet's
      // (not its manager's)
      updater_(nh, pnh, pnh.getNamespace()),
      host_(host) {
  pnh_.param("watchdog_timeout", watchdog_timeout_, watchdog_timeout_);
  if (!(watchdog_timeout_ > 0))
    throw std::invalid_argument(pnh_.resolveName("watchdog_timeout") + ": must be > 0 s");
  std::string on_restart = "exit";
  pnh_.param("master_restart", on_restart, on_restart);
  if (on_restart != "exit" && on_restart != "keep")
    throw std::invalid_argument(pnh_.resolveName("master_restart") + ": '" + on_restart + "', must be exit or keep");
  exit_on_master_restart_ = on_restart == "exit";
  ModelPtr model;
  UrdfOptions opts;
  if (!cfg_.world_frame.empty()) opts.base_joint = "floating";  // the root moves in world_frame
  opts.warn = [](const std::string &w) { ROS_WARN("robot_description: %s", w.c_str()); };
  try {
    model = model_from_urdf_string(read_robot_description(nh_), opts);
  } catch (const UrdfError &e) {
    throw std::runtime_error(std::string("robot_description: ") + e.what());
  }
  pipeline_.reset(new KineticsPipeline(std::move(model), cfg_, this, this, this));
  for (const std::string &w : pipeline_->warnings()) ROS_WARN("%s", w.c_str());

  efforts_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_efforts", kQueue);
  powers_pub_ = nh_.advertise<joint_kinetics::JointPowers>("joint_powers", kQueue);
  kinetics_pub_ = nh_.advertise<joint_kinetics::JointKinetics>("joint_kinetics", kQueue);
  if (cfg_.publish_induced)
    induced_pub_ = nh_.advertise<joint_kinetics::InducedAccelerations>("induced_accelerations", kQueue);
  for (const auto &name : pipeline_->joint_names())
    reaction_pubs_.push_back(nh_.advertise<geometry_msgs::WrenchStamped>("reaction_wrenches/" + name, kQueue));
  out_.reactions.resize(reaction_pubs_.size());
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("kinetics_markers", kQueue);
  if (pipeline_->moving_base())
    residual_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("base_residual", kQueue);
  if (pipeline_->has_device()) {
    bio_efforts_pub_ = nh_.advertise<sensor_msgs::JointState>("biological_efforts", kQueue);
    bio_powers_pub_ = nh_.advertise<joint_kinetics::JointPowers>("biological_powers", kQueue);
  }

  const auto hints = ros::TransportHints().tcpNoDelay();
  js_sub_ = nh_.subscribe("joint_states", kInputQueue, &KineticsNode::joint_state_cb, this, hints);
  wrench_count_.assign(cfg_.wrenches.size(), 0);
  wrench_total_.assign(cfg_.wrenches.size(), 0);
  pending_.resize(cfg_.wrenches.size());
  for (size_t i = 0; i < cfg_.wrenches.size(); i++)
    wrench_subs_.push_back(nh_.subscribe<geometry_msgs::WrenchStamped>(
        cfg_.wrenches[i].topic, kInputQueue,
        [this, i](const geometry_msgs::WrenchStamped::ConstPtr &m) { wrench_cb(static_cast<int>(i), m); },
        ros::VoidConstPtr(), hints));
  if (cfg_.device == DeviceSource::kTopic)
    device_sub_ = nh_.subscribe("device_efforts", kInputQueue, &KineticsNode::device_cb, this, hints);

  updater_.setHardwareID("none");
  updater_.add("kinetics", this, &KineticsNode::diagnose);
  start_ = last_output_ = last_diag_ = Clock::now();
  watchdog_timer_ = nh_.createSteadyTimer(ros::WallDuration(watchdog_timeout_ / 4), &KineticsNode::watchdog_cb, this);
  if (cfg_.wrench_wait > 0)
    poll_timer_ = nh_.createSteadyTimer(
        ros::WallDuration(std::max(cfg_.wrench_wait / 4, 1e-3)),
        [this](const ros::SteadyTimerEvent &) {
          const ros::Time now = ros::Time::now();
          release_all_pending(now);
          pipeline_->poll(now);
        });
  master_watch_ = std::thread(&KineticsNode::watch_master, this);
  master_timer_ = nh_.createSteadyTimer(ros::WallDuration(0.5), [this](const ros::SteadyTimerEvent &) {
    if (master_new_ && !master_reported_) master_restarted();
  });
  ROS_INFO("joint_kinetics_node: %zu joints, %zu wrench inputs, cutoff %g Hz, root link '%s', %s base%s%s%s",
           pipeline_->joint_names().size(), cfg_.wrenches.size(), cfg_.cutoff_hz, pipeline_->root_frame(),
           pipeline_->moving_base() ? "moving" : "fixed", pipeline_->moving_base() ? " in " : "",
           pipeline_->moving_base() ? pipeline_->world_frame() : "",
           cfg_.device == DeviceSource::kTopic          ? ", device efforts from device_efforts"
           : cfg_.device == DeviceSource::kJointStates ? ", device efforts from the joint_states effort field"
                                                       : "");
}

KineticsNode::~KineticsNode() {
  {
    std::lock_guard<std::mutex> lock(master_mutex_);
    stopping_ = true;
  }
  master_cv_.notify_all();
  if (master_watch_.joinable()) master_watch_.join();
}

void KineticsNode::watch_master() {
  // /run_id is set by roscore (roslaunch) for each master; without it, a
  // master that was unreachable and answers again counts as a new one
  std::string run_id;
  bool had_id = master_run_id(&run_id), lost = false;
  std::unique_lock<std::mutex> lock(master_mutex_);
  while (!stopping_ && !master_new_) {
    master_cv_.wait_for(lock, std::chrono::seconds(1));
    if (stopping_) break;
    lock.unlock();
    std::string id, change;
    if (!ros::master::check()) {
      lost = true;
    } else if (had_id) {
      // the same /run_id after a lost link: the same master
      if (master_run_id(&id) && id != run_id) change = "its /run_id changed from " + run_id + " to " + id;
    } else if (lost) {
      change = "it was unreachable and answers again";
    }
    lock.lock();
    if (!change.empty()) {
      master_change_ = change;
      master_new_ = true;
    }
  }
}

void KineticsNode::master_restarted() {
  std::string change;
  {
    std::lock_guard<std::mutex> lock(master_mutex_);
    change = master_change_;
  }
  master_reported_ = true;
  // roscpp registers topics once: the new master does not know this node,
  // and new subscribers or publishers cannot find it (connections made
  // before go on working)
  if (exit_on_master_restart_ && host_ == Host::kProcess) {
    ROS_FATAL("joint_kinetics_node: the ROS master restarted (%s): this node's registrations are lost; exiting "
              "(status 1) so that it can be started again (~master_restart: keep would go on serving the "
              "connections made before)",
              change.c_str());
    exit_requested_ = true;
    ros::requestShutdown();
    return;
  }
  ROS_ERROR("joint_kinetics_node: the ROS master restarted (%s): this node's registrations are lost; the "
            "connections made before are still served, but new subscribers and publishers cannot find it: "
            "restart the %s",
            change.c_str(), host_ == Host::kNodelet ? "nodelet manager" : "node");
  updater_.force_update();
}

void KineticsNode::report(Reason r) {
  if (r == Reason::kNone) return;
  const Clock::time_point now = Clock::now();
  Clock::time_point &last = last_warn_[static_cast<int>(r)];
  // each kind of problem at most once a second; each clock jump always
  if (r != Reason::kClockJump && now - last < std::chrono::seconds(1)) return;
  last = now;
  if (r == Reason::kFilterDesign)
    ROS_ERROR("%s", pipeline_->message());
  else
    ROS_WARN("%s", pipeline_->message());
  // diagnostic_updater publishes when ROS time reaches its next slot, which a
  // jump back has moved into the future: publish now, which also resets it
  if (r == Reason::kClockJump) updater_.force_update();
}

void KineticsNode::joint_state_cb(const sensor_msgs::JointState::ConstPtr &msg) {
  cb_start_ = Clock::now();
  js_count_++;
  js_total_++;
  if (reset_pending_) {
    reset_pending_ = false;
    // after the watchdog: a stream that was held up (a stalled player or
    // transport), or whose states went on through the derivatives without
    // an output (its wrenches lost: a bag played too fast), goes on where
    // its last state was, its stamps continuing, so that its derivatives
    // stay right; anything else (a new stream, or one that sent only
    // invalid joint states meanwhile) starts afresh (at rest, the rate
    // estimated again). Nothing to forget when no state has gone through
    // since the last reset (the start-up trip: the wrenches stored so far
    // are this stream's first), or when a clock jump since the trip has
    // restarted everything already (a looping bag's new lap, whose first
    // wrenches are stored by now).
    const ros::Time last = pipeline_->last_state_stamp();
    const double h = pipeline_->sample_interval();
    const double dt = seconds_between(msg->header.stamp, last);
    const bool jumped = pipeline_->count(Reason::kClockJump) > jumps_at_trip_;
    const bool continues = h > 0 && dt > 0 && dt <= KineticsPipeline::kBreakIntervals * h;
    if (!jumped && !last.isZero() && !continues) pipeline_->reset();
  }
  const ros::Time now = ros::Time::now();
  // wrenches whose frame tf has placed meanwhile go first: this state may need them
  release_all_pending(now);
  report(pipeline_->on_joint_state(*msg, now));
}

void KineticsNode::device_cb(const sensor_msgs::JointState::ConstPtr &msg) {
  cb_start_ = Clock::now();
  device_count_++;
  device_total_++;
  report(pipeline_->on_device(*msg, ros::Time::now()));
}

void KineticsNode::wrench_cb(int input, const geometry_msgs::WrenchStamped::ConstPtr &msg) {
  cb_start_ = Clock::now();
  wrench_count_[input]++;
  wrench_total_[input]++;
  const ros::Time now = ros::Time::now();
  release_pending(input, now, &msg->header.stamp);
  PendingWrenches &w = pending_[input];
  if (w.size == 0 && try_wrench(input, *msg, now, false)) return;
  if (w.size == w.ring.size()) {  // the oldest can wait no longer
    try_wrench(input, w.front(), now, true);
    w.pop();
  }
  w.push(msg);
}

bool KineticsNode::frame_pose(int input, const geometry_msgs::WrenchStamped &m, double R[9], double p[3]) {
  // at the stamp (static frames succeed at any time), else the latest
  // transform if it is no older than the input's max_age; never waits
  const std::string root = pipeline_->world_frame();
  geometry_msgs::TransformStamped T;
  if (tf_.canTransform(root, m.header.frame_id, m.header.stamp)) {
    T = tf_.lookupTransform(root, m.header.frame_id, m.header.stamp);
  } else if (tf_.canTransform(root, m.header.frame_id, ros::Time(0))) {
    T = tf_.lookupTransform(root, m.header.frame_id, ros::Time(0));
    if (std::abs(seconds_between(m.header.stamp, T.header.stamp)) > pipeline_->max_age(input)) return false;
  } else {
    return false;
  }
  const auto &r = T.transform.rotation;
  const tf2::Matrix3x3 M(tf2::Quaternion(r.x, r.y, r.z, r.w));
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) R[3 * i + j] = M[i][j];
  p[0] = T.transform.translation.x;
  p[1] = T.transform.translation.y;
  p[2] = T.transform.translation.z;
  return true;
}

// m into the pipeline if its frame is a link (or empty: refused there) or
// tf can place it, or with force (then refused as an unknown frame); false
// if it must wait
bool KineticsNode::try_wrench(int input, const geometry_msgs::WrenchStamped &m, const ros::Time &now,
                              bool force) {
  const bool tf_frame = !m.header.frame_id.empty() && !pipeline_->is_link(m.header.frame_id);
  double R[9], p[3];
  if (tf_frame && frame_pose(input, m, R, p)) {
    report(pipeline_->on_wrench(input, m, now, R, p));
    return true;
  }
  if (tf_frame && !force) return false;
  report(pipeline_->on_wrench(input, m, now, nullptr, nullptr));
  return true;
}

// input's waiting messages that can go now, oldest first; with newest (the
// stamp of its latest message), those more than max_age older are refused
void KineticsNode::release_pending(int input, const ros::Time &now, const ros::Time *newest) {
  PendingWrenches &w = pending_[input];
  while (w.size > 0) {
    const bool expired = newest && seconds_between(*newest, w.front().header.stamp) > pipeline_->max_age(input);
    if (!try_wrench(input, w.front(), now, expired)) break;
    w.pop();
  }
}

// every input's waiting messages that tf can place by now
void KineticsNode::release_all_pending(const ros::Time &now) {
  for (size_t i = 0; i < pending_.size(); i++) release_pending(static_cast<int>(i), now, nullptr);
}

bool KineticsNode::base_pose(const ros::Time &t, double p[3], double quat[4], char *why, size_t len) {
  // at the stamp only: a pose from another time would corrupt the derivatives
  std::string err;
  const std::string world = pipeline_->world_frame(), root = pipeline_->root_frame();
  if (!tf_.canTransform(world, root, t, &err)) {
    std::snprintf(why, len, "tf: %s", err.c_str());
    return false;
  }
  geometry_msgs::TransformStamped T;
  try {
    T = tf_.lookupTransform(world, root, t);
  } catch (const tf2::TransformException &e) {  // the listener thread may have changed the buffer
    std::snprintf(why, len, "tf: %s", e.what());
    return false;
  }
  p[0] = T.transform.translation.x;
  p[1] = T.transform.translation.y;
  p[2] = T.transform.translation.z;
  quat[0] = T.transform.rotation.x;
  quat[1] = T.transform.rotation.y;
  quat[2] = T.transform.rotation.z;
  quat[3] = T.transform.rotation.w;
  return true;
}

double KineticsNode::steady_seconds() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

void KineticsNode::on_output() {
  if (listener_) listener_(*pipeline_);
  const Clock::time_point now = Clock::now();
  const double dt = std::chrono::duration<double>(now - cb_start_).count();
  compute_sum_ += dt;
  compute_max_ = std::max(compute_max_, dt);
  compute_n_++;
  size_t bin = 0;
  while (bin < kComputeBins.size() && 1e6 * dt > kComputeBins[bin]) bin++;
  compute_hist_[bin]++;
  if (tripped_) ROS_INFO("joint_kinetics_node: joint states valid again, publishing");
  tripped_ = false;
  last_output_ = now;
  // as shared pointers: receivers in this process (a nodelet manager) get
  // them without serialisation (message_pool.h)
  const KineticsPipeline &p = *pipeline_;
  efforts_pub_.publish(out_.efforts.copy(p.efforts()));
  powers_pub_.publish(out_.powers.copy(p.powers()));
  kinetics_pub_.publish(out_.kinetics.copy(p.kinetics()));
  if (cfg_.publish_induced) induced_pub_.publish(out_.induced.copy(p.induced()));
  for (size_t k = 0; k < reaction_pubs_.size(); k++) reaction_pubs_[k].publish(out_.reactions[k].copy(p.reactions()[k]));
  markers_pub_.publish(out_.markers.copy(p.markers()));
  if (p.moving_base()) residual_pub_.publish(out_.residual.copy(p.base_residual()));
  if (p.has_device()) {
    bio_efforts_pub_.publish(out_.bio_efforts.copy(p.biological_efforts()));
    bio_powers_pub_.publish(out_.bio_powers.copy(p.biological_powers()));
  }
}

void KineticsNode::watchdog_cb(const ros::SteadyTimerEvent &) {
  double idle = std::chrono::duration<double>(Clock::now() - last_output_).count();
  if (idle > watchdog_timeout_ && pipeline_->held() > 0) {
    // joint states still waiting for input that has not come all this time
    // (a played bag that has ended: ROS time stands still, so their wait
    // never expires): published with what there is, or withheld and counted
    cb_start_ = Clock::now();
    report(pipeline_->flush());
    idle = std::chrono::duration<double>(Clock::now() - last_output_).count();
  }
  if (!tripped_ && idle > watchdog_timeout_) {
    tripped_ = true;
    // decided when input resumes (joint_state_cb): a new stream restarts
    reset_pending_ = true;
    jumps_at_trip_ = pipeline_->count(Reason::kClockJump);
    if (pipeline_->outputs() > 0)
      ROS_ERROR("joint_kinetics_node: no valid joint state for %.3f s: stopped publishing", idle);
    else
      ROS_WARN("joint_kinetics_node: no valid joint state received yet");
    updater_.force_update();  // the ERROR now, not at the next diagnostics period
  }
  // the period in ROS time, and at least as often in steady time: ROS time
  // stands still when a bag has been played or the simulator pauses, and the
  // final counts must still be reported
  if (std::chrono::duration<double>(Clock::now() - last_diag_).count() >= updater_.getPeriod())
    updater_.force_update();
  else
    updater_.update();
}

void KineticsNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper &stat) {
  const KineticsPipeline &p = *pipeline_;
  const Clock::time_point now = Clock::now();
  const double span = std::chrono::duration<double>(now - last_diag_).count();
  last_diag_ = now;
  long rejected = 0;
  for (int r = 1; r < static_cast<int>(Reason::kCount); r++) {
    const Reason reason = static_cast<Reason>(r);
    if (!is_event(reason, cfg_.stale_skip)) rejected += p.count(reason);
    if (p.count(reason) > 0) stat.add(std::string("count: ") + reason_name(reason), p.count(reason));
  }
  long stale = 0;
  for (size_t i = 0; i < cfg_.wrenches.size(); i++) stale += p.stale(static_cast<int>(i));
  stale += p.device_stale();
  // joint states that got no output for want of input: missing from the
  // stream (stamp gaps; roscpp or a player dropped them), withheld after
  // such a gap of more than 10 intervals while the derivatives refill,
  // skipped for a stale input, for samples of an input lost around their
  // stamp, or for the base pose missing on tf
  const long lost = p.drops() + p.count(Reason::kTimingBreak) + p.count(Reason::kRestarting) +
                    (cfg_.stale_skip ? stale : 0) + p.count(Reason::kInputGap) + p.count(Reason::kNoBasePose);
  if (master_reported_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "the ROS master restarted: not registered with the new one (restart the node)");
  // before the watchdog: the loss is what a bag played too fast leaves,
  // and the watchdog trips once it has ended
  else if (lost > lost_at_diag_)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
                  "%ld joint states got no output since the last report (%ld in all): input lost or stale "
                  "(bag playback too fast? offline, jk_analyze --bag reads every message)",
                  lost - lost_at_diag_, lost);
  else if (tripped_)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "no valid joint state for more than %.3f s",
                  watchdog_timeout_);
  else if (p.count(Reason::kFilterDesign) > 0 && p.sample_interval() == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, p.message());
  else if (rejected > rejected_at_diag_)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%ld input messages rejected since the last report; last: %s",
                  rejected - rejected_at_diag_, p.message());
  else if (stale > stale_at_diag_)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN,
                  "%ld stale wrench or device samples since the last report (%s)", stale - stale_at_diag_,
                  cfg_.stale_skip ? "skipped" : "treated as no contact / no device effort");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing");
  stat.add("watchdog", tripped_ ? "tripped" : "ok");
  stat.addf("joint_states rate (Hz)", "%.1f", span > 0 ? js_count_ / span : 0.0);
  stat.add("joint_states received (total)", js_total_);
  for (size_t i = 0; i < cfg_.wrenches.size(); i++) {
    stat.addf(cfg_.wrenches[i].topic + " rate (Hz)", "%.1f", span > 0 ? wrench_count_[i] / span : 0.0);
    stat.add(cfg_.wrenches[i].topic + " received (total)", wrench_total_[i]);
    stat.add(cfg_.wrenches[i].topic + " lost samples (total)", p.lost(static_cast<int>(i)));
    stat.add(cfg_.wrenches[i].topic + " stale samples (total)", p.stale(static_cast<int>(i)));
    wrench_count_[i] = 0;
  }
  if (cfg_.device == DeviceSource::kTopic) {
    stat.addf("device_efforts rate (Hz)", "%.1f", span > 0 ? device_count_ / span : 0.0);
    stat.add("device_efforts received (total)", device_total_);
  }
  if (p.has_device()) stat.add("device stale samples (total)", p.device_stale());
  device_count_ = 0;
  stat.addf("output rate (Hz)", "%.1f", span > 0 ? (p.outputs() - outputs_at_diag_) / span : 0.0);
  stat.add("outputs (total)", p.outputs());
  stat.add("dropped joint states (total)", p.drops());
  stat.add("lost joint states (total)", lost);
  stat.add("rejected messages (total)", rejected);
  if (p.moving_base())
    stat.add("base pose rejections (total)", p.count(Reason::kNoBasePose) + p.count(Reason::kBadBasePose));
  stat.add("last problem", p.message());
  stat.addf("compute time mean (us)", "%.1f", compute_n_ ? 1e6 * compute_sum_ / compute_n_ : 0.0);
  stat.addf("compute time max (us)", "%.1f", 1e6 * compute_max_);
  std::string hist;  // "<=5: n, <=10: n, ..., >1000: n"
  for (size_t b = 0; b <= kComputeBins.size(); b++) {
    char bin[48];
    std::snprintf(bin, sizeof bin, "%s%s%g: %ld", b ? ", " : "", b < kComputeBins.size() ? "<=" : ">",
                  kComputeBins[b < kComputeBins.size() ? b : b - 1], compute_hist_[b]);
    hist += bin;
  }
  stat.add("compute time histogram (us, total)", hist);
  stat.addf("sample interval (s)", "%.6f", p.sample_interval());
  stat.addf("filter delay (s)", "%.6f", p.delay_seconds());
  js_count_ = 0;
  rejected_at_diag_ = rejected;
  stale_at_diag_ = stale;
  lost_at_diag_ = lost;
  outputs_at_diag_ = p.outputs();
  compute_sum_ = compute_max_ = 0;
  compute_n_ = 0;
}

}  // namespace jk
