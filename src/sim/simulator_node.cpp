// jk_simulator: forward dynamics of robot_description (fixed base) with the
// core's ABA and RK4 (simulation.h), stepped on a steady wall-clock timer at
// ~rate_hz, stamped exactly t0 + k / rate_hz (ROS time at the first step).
// Every parameter is documented in config/sim_leg3.yaml.
//
// Per step k, before advancing the state from t_k to t_k+1, it publishes
//   force_plate/wrench (geometry_msgs/WrenchStamped, frame force_plate_frame):
//       the ground's wrench on the contact link at the state of t_k, about the
//       plate origin in plate axes (only with a contact_link);
//   joint_states (name, position, velocity at t_k);
//   true_efforts (the same plus effort: what is applied over [t_k, t_k+1)),
//   with an exoskeleton (device_joints) also true_device_efforts and
//   true_human_efforts (the same, effort: the device's and the human's
//   parts; they sum to true_efforts),
// and once the static transform root link -> force_plate_frame on /tf_static.
// With a base_trajectory (a walking pelvis: the root link translates in
// world_frame along the file's Fourier series, simulation.h) it also
// publishes world_frame -> root link on /tf at every step's stamp, and the
// plate's static transform is world_frame -> force_plate_frame (the ground
// and the plate stay in the world).
//
// Efforts come from the built-in tracking controller (controller:
// trajectory) or from effort_command (controller: topic; sensor_msgs/
// JointState with every independent joint named once and finite efforts,
// held until replaced). A command that is missing, older than
// command_timeout (wall clock) or rejected (unknown or missing joint,
// non-finite effort) is replaced by ZERO effort, with a warning at most
// once a second: the model then moves passively under gravity and contact,
// it is never driven by a stale or broken command.
//
// Exoskeleton (device_joints set; jk::sim::Exoskeleton): device efforts
// commanded on device_command (sensor_msgs/JointState, effort by name, some
// of device_joints; the others 0), clamped to +-device_max_effort, added to
// the human's efforts (the controller's above); a command rejected or older
// than device_command_timeout (wall clock) gives zero device effort. With
// human_adapts the human lowers its efforts by the device's torque of the
// last step (jk::sim::Exoskeleton::relieve), keeping the total its controller
// asks for; without, the device is a disturbance to the human's controller.
//
// Mimic joints (URDF <mimic>; simulation.h says what the simulation does
// with them): every joint is published, followers at the coupling of their
// masters. The trajectory controller commands the independent joints only
// (followers get 0; their kp, kd, trajectory rows and initial_positions are
// ignored, and need not be given); effort_command must name every
// independent joint, and may name followers, whose efforts are applied as
// given (a follower not named gets 0). true_efforts reports the effort
// applied at each joint, as given: the master's coordinate feels the folded
// generalized force tau_master + sum of multiplier * tau_follower
// (jk_mimic_fold), which is what joint_kinetics_node's inverse dynamics
// report at the master (with the trajectory controller, whose followers get
// 0, the master's true effort itself). Adapter warnings (URDF problems that
// do not stop the model) go to ROS_WARN.
//
// Allocation: the simulation step and the filling of the preallocated
// messages allocate nothing; roscpp's publish serialises each message into a
// buffer of its own, which it allocates.
#include <ros/ros.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "joint_kinetics/wrench_msg.h"
#include "simulation.h"

namespace {

using jk::sim::ConfigError;
using jk::sim::Vec3;

constexpr uint32_t kQueue = 1000;  // 1 s at 1 kHz
constexpr int kMaxCatchUp = 50;    // steps per timer callback after a stall
constexpr double kDrain = 0.5;     // s between the last step and the exit

double number(const XmlRpc::XmlRpcValue &v, const std::string &what) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw ConfigError(what + ": not a number");
}

Vec3 vec3(const XmlRpc::XmlRpcValue &v, const std::string &what) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != 3)
    throw ConfigError(what + ": must be a list of 3 numbers");
  return {{number(v[0], what + "[0]"), number(v[1], what + "[1]"), number(v[2], what + "[2]")}};
}

Vec3 param_vec3(const ros::NodeHandle &pnh, const std::string &name, const Vec3 &def) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return def;
  return vec3(v, pnh.resolveName(name));
}

double param_double(const ros::NodeHandle &pnh, const std::string &name, double def) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return def;
  return number(v, pnh.resolveName(name));
}

// {joint: value} for every velocity coordinate of m, in model order
std::vector<double> per_joint(const ros::NodeHandle &pnh, const std::string &name, const jk_model &m,
                              const std::vector<std::string> &joints, bool required) {
  const std::string full = pnh.resolveName(name);
  XmlRpc::XmlRpcValue v;
  std::vector<double> out(m.nv, 0.0);
  if (!pnh.getParam(name, v)) {
    if (required) throw ConfigError(full + ": not set (a map {joint: value} for every joint)");
    return out;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct) throw ConfigError(full + ": must be a map {joint: value}");
  for (auto it = v.begin(); it != v.end(); ++it) {
    try {
      out[jk::joint_dof(m, it->first)] = number(it->second, full + "/" + it->first);
    } catch (const jk::UrdfError &e) {
      throw ConfigError(full + ": " + e.what());
    }
  }
  if (required)
    for (const std::string &j : joints)
      if (!v.hasMember(j)) throw ConfigError(full + ": no value for joint " + j);
  return out;
}

std::string read_robot_description(const ros::NodeHandle &nh) {
  std::string key, xml;
  if (!nh.searchParam("robot_description", key) || !nh.getParam(key, xml) || xml.empty())
    throw std::runtime_error("parameter robot_description is not set or empty");
  return xml;
}

class SimulatorNode {
 public:
  SimulatorNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
    jk::ModelPtr model;
    jk::UrdfOptions opts;
    opts.warn = [](const std::string &w) { ROS_WARN("jk_simulator: robot_description: %s", w.c_str()); };
    try {
      model = jk::model_from_urdf_string(read_robot_description(nh_), opts);
    } catch (const jk::UrdfError &e) {
      throw std::runtime_error(std::string("robot_description: ") + e.what());
    }
    const jk_model &m = *model;
    if (m.nq != m.nv) throw ConfigError("robot_description: only 1-dof joints are simulated (nq != nv)");
    for (int k = 0; k < m.nv; k++) {
      names_.push_back(m.body_jntname[m.dof_body[k]]);
      follower_.push_back(m.body_mimic[m.dof_body[k]] >= 0);
      if (!follower_.back()) independent_.push_back(names_.back());
    }
    root_ = m.link_name[m.body_link[0]];

    rate_ = param_double(pnh_, "rate_hz", 1000.0);
    if (!std::isfinite(rate_) || rate_ <= 0) throw ConfigError(pnh_.resolveName("rate_hz") + ": must be finite and > 0");
    jk::sim::SimConfig cfg;
    cfg.dt = 1.0 / rate_;
    XmlRpc::XmlRpcValue sub;
    if (pnh_.getParam("substeps", sub)) {
      if (sub.getType() != XmlRpc::XmlRpcValue::TypeInt)
        throw ConfigError(pnh_.resolveName("substeps") + ": must be an integer >= 1");
      cfg.substeps = static_cast<int>(sub);  // Simulation checks >= 1
    }
    cfg.gravity = param_vec3(pnh_, "gravity", cfg.gravity);
    jk::sim::ContactConfig &c = cfg.contact;
    pnh_.param("contact_link", c.link, c.link);
    if (!c.link.empty()) {
      XmlRpc::XmlRpcValue pts;
      const std::string full = pnh_.resolveName("contact_points");
      if (!pnh_.getParam("contact_points", pts) || pts.getType() != XmlRpc::XmlRpcValue::TypeArray)
        throw ConfigError(full + ": must be a list of [x, y, z] points in contact_link's frame");
      for (int i = 0; i < pts.size(); i++) c.points.push_back(vec3(pts[i], full + "[" + std::to_string(i) + "]"));
      c.ground_point = param_vec3(pnh_, "ground_point", c.ground_point);
      c.ground_normal = param_vec3(pnh_, "ground_normal", c.ground_normal);
      c.ground_velocity = param_vec3(pnh_, "ground_velocity", c.ground_velocity);
      c.stiffness = param_double(pnh_, "stiffness", c.stiffness);
      c.damping = param_double(pnh_, "damping", c.damping);
      c.friction = param_double(pnh_, "friction", c.friction);
      c.slip_velocity = param_double(pnh_, "slip_velocity", c.slip_velocity);
    }
    std::string base_file;
    pnh_.param("base_trajectory", base_file, std::string());
    if (!base_file.empty()) cfg.base_path = jk::sim::Trajectory::load_path(base_file);
    pnh_.param("world_frame", world_frame_, std::string("world"));
    if (cfg.base_path && (world_frame_.empty() || world_frame_ == root_))
      throw ConfigError(pnh_.resolveName("world_frame") + ": must be a new frame name, not empty or the root (a base_trajectory is set)");
    pnh_.param("force_plate_frame", plate_frame_, std::string("force_plate"));
    if (plate_frame_.empty() || plate_frame_ == root_ || (cfg.base_path && plate_frame_ == world_frame_))
      throw ConfigError(pnh_.resolveName("force_plate_frame") + ": must be a new frame name, not empty, the root or the world_frame");
    duration_ = param_double(pnh_, "duration", 0.0);
    if (!std::isfinite(duration_) || duration_ < 0) throw ConfigError(pnh_.resolveName("duration") + ": must be >= 0 s");
    start_delay_ = param_double(pnh_, "start_delay", 0.0);
    if (!std::isfinite(start_delay_) || start_delay_ < 0)
      throw ConfigError(pnh_.resolveName("start_delay") + ": must be >= 0 s");

    std::string controller;
    pnh_.param("controller", controller, std::string("trajectory"));
    std::vector<double> q0 = per_joint(pnh_, "initial_positions", m, names_, false), qd0(m.nv, 0.0);
    if (controller == "trajectory") {
      std::string path;
      if (!pnh_.getParam("trajectory", path)) throw ConfigError(pnh_.resolveName("trajectory") + ": not set (a file path)");
      jk::sim::Trajectory traj = jk::sim::Trajectory::load(path, m);
      traj.eval(0.0, q0.data(), qd0.data(), nullptr);  // start on the trajectory
      // gains for the independent joints (a follower's is ignored)
      ctrl_.reset(new jk::sim::TrackingController(m, traj, per_joint(pnh_, "kp", m, independent_, true),
                                                   per_joint(pnh_, "kd", m, independent_, true)));
    } else if (controller == "topic") {
      command_timeout_ = param_double(pnh_, "command_timeout", 0.05);
      if (!std::isfinite(command_timeout_) || command_timeout_ <= 0)
        throw ConfigError(pnh_.resolveName("command_timeout") + ": must be > 0 s");
      command_.assign(m.nv, 0.0);
      seen_.assign(m.nv, 0);
      command_sub_ = nh_.subscribe("effort_command", 10, &SimulatorNode::command_cb, this,
                                   ros::TransportHints().tcpNoDelay());
    } else {
      throw ConfigError(pnh_.resolveName("controller") + ": must be \"trajectory\" or \"topic\" (got \"" + controller + "\")");
    }
    std::vector<std::string> device_joints;
    XmlRpc::XmlRpcValue dj;
    if (pnh_.getParam("device_joints", dj)) {
      const std::string full = pnh_.resolveName("device_joints");
      if (dj.getType() != XmlRpc::XmlRpcValue::TypeArray) throw ConfigError(full + ": must be a list of joint names");
      for (int i = 0; i < dj.size(); i++) {
        if (dj[i].getType() != XmlRpc::XmlRpcValue::TypeString)
          throw ConfigError(full + "[" + std::to_string(i) + "]: not a joint name (string)");
        device_joints.push_back(static_cast<std::string>(dj[i]));
      }
    }
    if (!device_joints.empty()) {
      try {
        exo_.reset(new jk::sim::Exoskeleton(m, device_joints, param_double(pnh_, "device_max_effort", 50.0),
                                            param_double(pnh_, "device_command_timeout", 0.05)));
      } catch (const ConfigError &e) {
        throw ConfigError(pnh_.resolveName("") + "/" + e.what());
      }
      device_sub_ = nh_.subscribe("device_command", 10, &SimulatorNode::device_cb, this,
                                  ros::TransportHints().tcpNoDelay());
      pnh_.param("human_adapts", human_adapts_, human_adapts_);
    }
    try {
      sim_.reset(new jk::sim::Simulation(std::move(model), cfg));
    } catch (const ConfigError &e) {
      throw ConfigError(pnh_.resolveName("") + "/" + e.what());
    }
    sim_->set_state(q0.data(), qd0.data());  // followers from their masters
    tau_.assign(sim_->model().nv, 0.0);
    total_.assign(sim_->model().nv, 0.0);

    for (sensor_msgs::JointState *msg : {&states_msg_, &truth_msg_, &device_msg_, &human_msg_}) {
      msg->name = names_;
      msg->position.resize(names_.size());
      msg->velocity.resize(names_.size());
    }
    for (sensor_msgs::JointState *msg : {&truth_msg_, &device_msg_, &human_msg_}) msg->effort.resize(names_.size());
    wrench_msg_.header.frame_id = plate_frame_;
    if (cfg.base_path) {
      base_msg_.transforms.resize(1);
      base_msg_.transforms[0].header.frame_id = world_frame_;
      base_msg_.transforms[0].child_frame_id = root_;
      base_msg_.transforms[0].transform.rotation.w = 1.0;  // the root does not turn
      base_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", kQueue);
    }

    states_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", kQueue);
    truth_pub_ = nh_.advertise<sensor_msgs::JointState>("true_efforts", kQueue);
    if (exo_) {
      device_pub_ = nh_.advertise<sensor_msgs::JointState>("true_device_efforts", kQueue);
      human_pub_ = nh_.advertise<sensor_msgs::JointState>("true_human_efforts", kQueue);
    }
    if (sim_->has_contact()) {
      wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("force_plate/wrench", kQueue);
      broadcast_plate();
    }
    total_steps_ = duration_ > 0 ? std::lround(duration_ * rate_) : 0;
    ROS_INFO("jk_simulator: %d joints (%d following another by <mimic>), %g Hz x %d sub-steps, controller %s, "
             "contact %s%s, exoskeleton at %zu joints, base %s%s, duration %g s",
             sim_->model().nv, sim_->model().nmimic, rate_, cfg.substeps, controller.c_str(),
             c.link.empty() ? "off" : "on link ", c.link.c_str(), device_joints.size(),
             cfg.base_path ? "moving in " : "fixed", cfg.base_path ? world_frame_.c_str() : "", duration_);
    timer_ = nh_.createSteadyTimer(ros::WallDuration(1.0 / rate_), &SimulatorNode::tick, this, false, false);
    start_timer_ = nh_.createSteadyTimer(ros::WallDuration(std::max(start_delay_, 1e-3)), &SimulatorNode::begin,
                                         this, true);
  }

 private:
  void broadcast_plate() {
    geometry_msgs::TransformStamped T;
    T.header.stamp = ros::Time::now();
    T.header.frame_id = sim_->config().base_path ? world_frame_ : root_;
    T.child_frame_id = plate_frame_;
    const Vec3 &o = sim_->plate_origin();
    T.transform.translation.x = o[0];
    T.transform.translation.y = o[1];
    T.transform.translation.z = o[2];
    const auto &R = sim_->plate_rotation();
    tf2::Quaternion qt;
    tf2::Matrix3x3(R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]).getRotation(qt);
    T.transform.rotation.x = qt.x();
    T.transform.rotation.y = qt.y();
    T.transform.rotation.z = qt.z();
    T.transform.rotation.w = qt.w();
    tf_static_.sendTransform(T);
  }

  void begin(const ros::SteadyTimerEvent &) {
    t0_ = ros::Time::now();
    start_ = ros::SteadyTime::now();
    timer_.start();
  }

  void command_cb(const sensor_msgs::JointState::ConstPtr &msg) {
    // followers not named: 0
    std::string problem =
        jk::sim::efforts_by_name(sim_->model(), msg->name, msg->effort, nullptr, command_.data(), seen_.data());
    for (int k = 0; problem.empty() && k < sim_->model().nv; k++)
      if (!seen_[k] && !follower_[k]) problem = "no effort for joint '" + names_[k] + "'";
    if (!problem.empty()) {
      ROS_WARN_THROTTLE(1.0, "jk_simulator: effort_command rejected (%s); the previous command is held until "
                        "command_timeout, then zero effort", problem.c_str());
      return;
    }
    command_tau_ = command_;
    command_time_ = ros::SteadyTime::now();
    have_command_ = true;
  }

  void device_cb(const sensor_msgs::JointState::ConstPtr &msg) {
    const std::string problem = exo_->command(msg->name, msg->effort, ros::SteadyTime::now().toSec());
    if (!problem.empty())
      ROS_WARN_THROTTLE(1.0, "jk_simulator: device_command rejected (%s); the previous command is held until "
                        "device_command_timeout, then zero device effort", problem.c_str());
  }

  // the human's efforts (tau_), then the total applied (total_): the human's
  // plus the exoskeleton's
  void efforts() {
    human_efforts();
    if (exo_ && human_adapts_) exo_->relieve(tau_.data());  // by the last step's device torque
    if (exo_)
      exo_->apply(tau_.data(), ros::SteadyTime::now().toSec(), total_.data());
    else
      total_ = tau_;
  }

  void human_efforts() {
    if (ctrl_) {
      const int rc = ctrl_->effort(sim_->time(), sim_->q(), sim_->qd(), tau_.data());
      if (rc != JK_OK) {
        ROS_FATAL("jk_simulator: controller failed at t = %.6f s: %s (%s)", sim_->time(), jk_strerror(rc),
                  ctrl_->error());
        failed_ = true;
        ros::shutdown();
      }
      return;
    }
    if (have_command_ && (ros::SteadyTime::now() - command_time_).toSec() <= command_timeout_) {
      tau_ = command_tau_;
      return;
    }
    std::fill(tau_.begin(), tau_.end(), 0.0);
    ROS_WARN_THROTTLE(1.0, "jk_simulator: no valid effort_command within %g s: applying zero effort",
                      command_timeout_);
  }

  void publish(long k) {
    const ros::Time stamp = t0_ + ros::Duration().fromNSec(std::llround(k * 1e9 / rate_));
    const int n = sim_->model().nv;
    if (sim_->has_contact()) {
      const auto &w = sim_->plate_wrench();
      wrench_msg_.header.stamp = stamp;
      jk::wrench_to_msg(w.data(), wrench_msg_.wrench);
      wrench_pub_.publish(wrench_msg_);
    }
    states_msg_.header.stamp = truth_msg_.header.stamp = stamp;
    device_msg_.header.stamp = human_msg_.header.stamp = stamp;
    for (int j = 0; j < n; j++) {
      states_msg_.position[j] = truth_msg_.position[j] = device_msg_.position[j] = human_msg_.position[j] = sim_->q()[j];
      states_msg_.velocity[j] = truth_msg_.velocity[j] = device_msg_.velocity[j] = human_msg_.velocity[j] = sim_->qd()[j];
      truth_msg_.effort[j] = total_[j];  // as applied at joint j (header: the fold)
      human_msg_.effort[j] = tau_[j];
      device_msg_.effort[j] = exo_ ? exo_->last_effort()[j] : 0.0;  // what apply() added
    }
    if (sim_->config().base_path) {
      geometry_msgs::TransformStamped &T = base_msg_.transforms[0];
      const Vec3 &p = sim_->base_position();  // at the state's time, t_k
      T.header.stamp = stamp;
      T.transform.translation.x = p[0];
      T.transform.translation.y = p[1];
      T.transform.translation.z = p[2];
      base_pub_.publish(base_msg_);
    }
    states_pub_.publish(states_msg_);
    truth_pub_.publish(truth_msg_);
    if (exo_) {
      device_pub_.publish(device_msg_);
      human_pub_.publish(human_msg_);
    }
  }

  void tick(const ros::SteadyTimerEvent &) {
    // the steps due by now (step k is due at start + k / rate); after a stall
    // at most kMaxCatchUp per call, and the schedule moves on rather than
    // racing to catch up (the stamps stay t0 + k / rate regardless)
    const double elapsed = (ros::SteadyTime::now() - start_).toSec();
    long due = static_cast<long>(std::floor((elapsed + 1e-9) * rate_)) + 1;
    if (due - k_ > kMaxCatchUp) {
      ROS_WARN_THROTTLE(1.0, "jk_simulator: %ld steps behind the wall clock; slowing down", due - k_);
      start_ += ros::WallDuration((due - k_ - kMaxCatchUp) / rate_);
      due = k_ + kMaxCatchUp;
    }
    for (; k_ < due && !failed_; k_++) {
      if (total_steps_ > 0 && k_ >= total_steps_) {
        ROS_INFO("jk_simulator: %g s simulated (%ld steps), exiting", duration_, total_steps_);
        timer_.stop();
        // shut down a little later, so that the last messages still queued
        // for sending reach the subscribers
        exit_timer_ = nh_.createSteadyTimer(ros::WallDuration(kDrain), [](const ros::SteadyTimerEvent &) { ros::shutdown(); },
                                            true);
        return;
      }
      efforts();
      if (failed_) return;
      publish(k_);
      const int rc = sim_->step(total_.data());
      if (rc != JK_OK) {
        ROS_FATAL("jk_simulator: step failed at t = %.6f s: %s (%s)", sim_->time(), jk_strerror(rc), sim_->error());
        failed_ = true;
        ros::shutdown();
        return;
      }
    }
  }

 public:
  bool failed() const { return failed_; }

 private:
  ros::NodeHandle nh_, pnh_;
  std::vector<std::string> names_, independent_;  // every joint; those not following another
  std::vector<char> follower_;                     // per velocity coordinate: a mimic follower
  std::string root_, plate_frame_, world_frame_;
  double rate_ = 1000.0, duration_ = 0.0, start_delay_ = 0.0, command_timeout_ = 0.05;
  std::unique_ptr<jk::sim::Simulation> sim_;
  std::unique_ptr<jk::sim::TrackingController> ctrl_;
  std::unique_ptr<jk::sim::Exoskeleton> exo_;
  bool human_adapts_ = false;  // the human relieves itself by the device torque (~human_adapts)
  std::vector<double> tau_, total_, command_, command_tau_;  // tau_: the human's; total_: + the device's
  std::vector<char> seen_;
  bool have_command_ = false, failed_ = false;
  ros::SteadyTime command_time_, start_;
  ros::Time t0_;
  long k_ = 0, total_steps_ = 0;
  sensor_msgs::JointState states_msg_, truth_msg_, device_msg_, human_msg_;
  geometry_msgs::WrenchStamped wrench_msg_;
  tf2_msgs::TFMessage base_msg_;  // world_frame -> root, with a base_trajectory
  ros::Publisher states_pub_, truth_pub_, wrench_pub_, device_pub_, human_pub_, base_pub_;
  ros::Subscriber command_sub_, device_sub_;
  tf2_ros::StaticTransformBroadcaster tf_static_;
  ros::SteadyTimer timer_, start_timer_, exit_timer_;
};

}  // namespace

int main(int argc, char **argv) {
  ros::init(argc, argv, "jk_simulator");
  // handles outliving the node: the last handle's destruction shuts ROS down,
  // and with it the logging of an error thrown by the constructor
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<SimulatorNode> node;
  try {
    node.reset(new SimulatorNode(nh, pnh));
  } catch (const std::exception &e) {
    ROS_FATAL("jk_simulator: %s", e.what());
    return 1;
  }
  ros::spin();
  return node->failed() ? 1 : 0;
}
