// The node's processing, without ROS communication: joint states and wrench
// samples in, preallocated output messages filled out (the robot_state_publisher
// split: this class has no subscribers, publishers or tf; KineticsNode feeds it).
//
// A thin adapter of messages to the C estimator (include/jk/estimator.h),
// which does all the processing and documents it: validation, held-sample
// alignment of wrenches to joint states (max_age, interpolation, stale policy,
// wrench_wait on the SteadyClock and ROS time both), the causal low-pass and
// differentiator chains, the rate estimate with its warm-up replay, restarts
// (clock jump, timing break, non-finite), the moving base, the effort split,
// reactions, powers and induced accelerations. What is left here is what a
// message has and a C array has not:
// - joint names: resolved to model order once per name list (kDuplicateName,
//   kMissingJoint, kExtraNames; a mimic joint may be absent, it follows its
//   master), lengths checked (kEmptyPosition, kLengthMismatch; a velocity
//   list of another length is differentiated, kBadVelocity), and frames by
//   name (kEmptyFrame; kUnknownFrame: neither a URDF link nor given a pose
//   from tf). These message-level checks come before the estimator sees the
//   message, so such a message does not detect a clock jump (the next one does).
// - ros::Time stamps as int64 nanoseconds (exact differences at any value);
//   ROS time 0 (no clock) is kNoClock.
// - the outputs as messages: sensor_msgs/JointState efforts, JointPowers,
//   JointKinetics (the split), InducedAccelerations (rows the joints, columns
//   "effort:<joint>", "gravity", "velocity", "wrench:<topic>" and, with a
//   moving base, "base_residual": the sum of the six base columns, so each
//   row still sums to the acceleration used), reaction wrenches and markers,
//   stamped input stamp - the low-pass delay.
//
// Moving base (PipelineConfig::world_frame set). The model has a floating
// root joint (UrdfOptions base_joint "floating"): q = [x y z qx qy qz qw] of
// the root link in world_frame, then the joints. The pose of each joint state
// comes from a BasePoseSource at its stamp (the node: tf2, without waiting);
// without one the joint state waits like one waiting for wrenches
// (wrench_wait), then is rejected (kNoBasePose). base_residual() is the
// floating joint's six efforts: zero for exact data.
//
// No heap allocation in on_joint_state / on_wrench / poll once the joint name
// list has been resolved (the first message, or a changed name list).
#ifndef JOINT_KINETICS_KINETICS_PIPELINE_H
#define JOINT_KINETICS_KINETICS_PIPELINE_H

#include <array>
#include <string>
#include <vector>

#include <geometry_msgs/WrenchStamped.h>
#include <joint_kinetics/InducedAccelerations.h>
#include <joint_kinetics/JointKinetics.h>
#include <joint_kinetics/JointPowers.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>
#include <visualization_msgs/MarkerArray.h>

#include "jk/dynamics.h"
#include "jk/estimator.h"
#include "jk/filter.h"
#include "joint_kinetics/urdf_model.h"

namespace jk {

struct WrenchInputConfig {
  std::string topic;    // the WrenchStamped topic (names the induced-acceleration source)
  std::string link;     // URDF link the wrench acts on (by the environment)
  double max_age = 0.0; // s: this input's wrench_max_age; 0 = PipelineConfig::wrench_max_age
};

// Where the device efforts (what an exoskeleton's actuators apply to the
// joints) come from: nowhere (no biological outputs), their own JointState
// stream (on_device), or the effort field of the joint states themselves.
enum class DeviceSource { kNone, kTopic, kJointStates };

struct PipelineConfig {
  std::array<double, 3> gravity{{0.0, 0.0, -9.81}};  // world frame, m/s^2
  // "" = fixed base: the root link frame is the world. Otherwise the world
  // frame of a moving base (a tf frame, not a URDF link), e.g. "world".
  std::string world_frame;
  double cutoff_hz = 0.0;       // causal Butterworth cutoff; 0 = no low-pass
  int filter_order = 2;         // 1..JK_BUTTER_MAX_ORDER
  double sample_rate_hz = 0.0;  // 0 = median of the first kRateWindow intervals
  double wrench_max_age = 0.05; // s: candidates lie within this of the stamp (per input: max_age)
  bool stale_skip = true;       // stale wrench: true "skip" (the default), false "zero"
  double wrench_wait = 0.0;     // s a joint state may wait for wrenches (steady clock and ROS time)
  bool publish_induced = false; // fill InducedAccelerations (moving base: + "base_residual")
  double marker_scale = 0.01;   // marker length per unit effort, m/(N*m) (m/N)
  // rad or m: a mimic joint's position in joint_states, when given, may
  // differ this much from multiplier * master + offset (drivers publish it
  // computed from the master and rounded)
  double mimic_tolerance = 1e-4;
  std::vector<WrenchInputConfig> wrenches;
  DeviceSource device = DeviceSource::kNone;
  std::vector<std::string> device_joints;  // the joints the device drives; empty = every moving joint
  double device_max_age = 0.0;             // s: as a wrench input's max_age; 0 = wrench_max_age
};

// Why a message was not used, or what happened to the stream.
enum class Reason {
  kNone = JK_EST_NONE,
  kNoClock = JK_EST_NO_CLOCK,                // ROS time is 0 (use_sim_time and /clock not running yet)
  kZeroStamp = JK_EST_ZERO_STAMP,            // header.stamp is 0
  kEmptyPosition = JK_EST_EMPTY_POSITION,    // JointState.position is empty
  kLengthMismatch = JK_EST_LENGTH_MISMATCH,  // len(name) != len(position)
  kDuplicateName = JK_EST_DUPLICATE_NAME,    // a joint name appears twice
  kMissingJoint = JK_EST_MISSING_JOINT,      // a moving URDF joint is not in the message
  kNonFinite = JK_EST_NON_FINITE,            // NaN or Inf in a value that is used
  kDuplicateStamp = JK_EST_DUPLICATE_STAMP,  // same stamp as the previous message of that input
  kOutOfOrder = JK_EST_OUT_OF_ORDER,         // stamp earlier than the previous message of that input
  kEmptyFrame = JK_EST_EMPTY_FRAME,          // wrench header.frame_id is empty
  kUnknownFrame = JK_EST_UNKNOWN_FRAME,      // wrench frame is neither a URDF link nor transformable by tf
  kStaleWrench = JK_EST_STALE_WRENCH,        // an input had no sample within its max_age (policy "skip")
  kFilterDesign = JK_EST_FILTER_DESIGN,      // cutoff_hz / filter_order impossible at the sample rate
  kClockJump = JK_EST_CLOCK_JUMP,            // ROS time went back: everything restarted (not a rejection)
  kTimingBreak = JK_EST_TIMING_BREAK,        // interval > kBreakIntervals h: restart, not published (an event)
  kHeldOverflow = JK_EST_HELD_OVERFLOW,      // held-joint-state queue full: oldest released early
  kExtraNames = JK_EST_EXTRA_NAMES,          // names not in the URDF, ignored (once per name list)
  kBadVelocity = JK_EST_BAD_VELOCITY,        // velocity non-finite or of another length: differentiated instead
  kNoBasePose = JK_EST_NO_BASE_POSE,         // moving base: no root pose at the stamp (within wrench_wait)
  kBadBasePose = JK_EST_BAD_BASE_POSE,       // moving base: quaternion not of unit norm
  kMimicMismatch = JK_EST_MIMIC_MISMATCH,    // a mimic joint's position is not multiplier * master + offset
  kStaleDevice = JK_EST_STALE_DEVICE,        // no device effort sample within device_max_age (stale_skip as wrenches)
  kNoDevice = JK_EST_NO_DEVICE,              // device efforts given, but no device configured
  kInputGap = JK_EST_INPUT_GAP,              // an input's samples around the stamp were lost: not interpolated across
  kRestarting = JK_EST_RESTARTING,           // after a timing break, until the derivatives refill: not published
  kBeforeJump = JK_EST_BEFORE_JUMP,          // sent before a clock jump back, came after the new timeline began
  kCount = JK_EST_REASON_COUNT
};
const char *reason_name(Reason r);

// a - b in seconds, as ros::Duration::toSec would give, for any two stamps:
// ros::Time's own difference throws when they are more than 2^31 s apart,
// and message stamps are whatever a header says.
double seconds_between(const ros::Time &a, const ros::Time &b);

// Receives every computed sample (the node publishes, the tests inspect).
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void on_output() = 0;
};

// Moving base: the root link's pose in the world frame at a stamp.
class BasePoseSource {
 public:
  virtual ~BasePoseSource() = default;
  // p: root origin in the world (m); quat: root orientation (x y z w), root
  // axes in the world (unit norm; the pipeline checks and renormalises). Returns
  // false if there is none (yet) at t, with the reason in why (NUL-terminated,
  // at most len bytes). Called from on_joint_state / on_wrench / poll; it
  // should not block.
  virtual bool base_pose(const ros::Time &t, double p[3], double quat[4], char *why,
                         size_t len) = 0;
};

// The clock wrench_wait is measured on besides ROS time (the node:
// std::chrono::steady_clock; the tests fake it).
class SteadyClock {
 public:
  virtual ~SteadyClock() = default;
  // Seconds from any fixed origin, never decreasing, unaffected by ROS time
  // (sim time, playback rate, pauses, jumps). Called from on_joint_state /
  // on_wrench / poll; it should not block.
  virtual double steady_seconds() = 0;
};

class KineticsPipeline {
 public:
  static constexpr int kWrenchCapacity = JK_EST_WRENCH_CAPACITY;  // samples per input
  static constexpr int kHeldCapacity = JK_EST_HELD_CAPACITY;      // joint states waiting for wrenches
  static constexpr int kRateWindow = JK_EST_RATE_WINDOW;          // intervals whose median is h (estimated)
  static constexpr int kBreakIntervals = JK_EST_BREAK_INTERVALS;  // a longer interval (in h) restarts

  // Takes ownership of the model: fixed base when cfg.world_frame is empty,
  // else a floating root joint and a pose source `base` (not owned, outlives
  // the pipeline); every other moving joint one-dof. `clock` (not owned,
  // outlives the pipeline; nullptr: ROS time alone) times wrench_wait.
  // Throws UrdfError (unknown wrench link, unsupported joint) or
  // std::invalid_argument (a parameter out of range), naming it.
  KineticsPipeline(ModelPtr model, const PipelineConfig &cfg, OutputSink *sink,
                   BasePoseSource *base = nullptr, SteadyClock *clock = nullptr);
  ~KineticsPipeline();
  KineticsPipeline(const KineticsPipeline &) = delete;
  KineticsPipeline &operator=(const KineticsPipeline &) = delete;

  // One joint state received at ROS time now. Returns the reason it was
  // rejected, or an event (kClockJump, kTimingBreak, kExtraNames,
  // kHeldOverflow, kBadVelocity) with the sample still used, or kNone. A
  // clock jump back (reset first) is returned in preference to the sample's
  // own outcome, which is counted as usual. Zero or more outputs
  // are delivered to the sink before it returns.
  Reason on_joint_state(const sensor_msgs::JointState &js, const ros::Time &now);

  // Is frame a URDF link (then on_wrench resolves it with the model)?
  bool is_link(const std::string &frame) const;
  // The max_age in effect for wrench input `input` (s).
  double max_age(int input) const { return jk_estimator_max_age(est_, input); }

  // One sample of wrench input `input` (index into cfg.wrenches). If its
  // frame_id is not a URDF link, R (row-major 3x3) and p give the frame's pose
  // in world_frame() at the sample's stamp (from tf); NULL if tf could
  // not provide it (-> kUnknownFrame). May release held joint states.
  Reason on_wrench(int input, const geometry_msgs::WrenchStamped &w,
                   const ros::Time &now, const double *R, const double *p);

  // One sample of the device efforts (DeviceSource::kTopic): effort by joint
  // name (N m or N, what the actuators apply; names not device joints are
  // ignored), with its own stamp, aligned to the joint states as a wrench
  // is. With DeviceSource::kJointStates the joint state's own effort field
  // is the device's (same stamp) and this is not called. May release held
  // joint states.
  Reason on_device(const sensor_msgs::JointState &d, const ros::Time &now);

  // Releases held joint states whose wait has expired at ROS time now and
  // the clock's time (call periodically when wrench_wait > 0).
  void poll(const ros::Time &now);
  // Releases every held joint state now, waited or not: each is published
  // with what has arrived, or withheld and counted (stale). Returns the
  // last reason.
  Reason flush() { return static_cast<Reason>(jk_estimator_flush(est_)); }

  // Drops every held sample and history; the next joint state starts afresh.
  void reset();

  // Message of the last non-kNone return ("" before any).
  const char *message() const { return jk_estimator_message(est_); }
  long count(Reason r) const { return jk_estimator_count(est_, static_cast<int>(r)); }
  long outputs() const { return jk_estimator_outputs(est_); }
  // joint states missing in stamp gaps, or held and dropped by a reset
  long drops() const { return jk_estimator_drops(est_); }
  long stale(int input) const { return jk_estimator_stale(est_, input); }
  // samples missing from input's stream: intervals above 1.5 of its own
  // (the median of its first kRateWindow), round(dt / interval) - 1 each
  long lost(int input) const { return jk_estimator_lost(est_, input); }
  long device_stale() const { return jk_estimator_device_stale(est_); }
  bool has_device() const { return cfg_.device != DeviceSource::kNone; }
  // the joints the device drives (model order)
  const std::vector<std::string> &device_joints() const { return dev_names_; }
  // fill of the fixed-size buffers: joint states waiting for wrenches (at
  // most kHeldCapacity) and the samples kept of an input (kWrenchCapacity)
  int held() const { return jk_estimator_held(est_); }
  int wrench_samples(int input) const { return jk_estimator_wrench_samples(est_, input); }
  double delay_seconds() const { return jk_estimator_delay(est_); }
  double sample_interval() const { return jk_estimator_interval(est_); }  // s, 0 until known (warm-up)
  // The stamp of the last joint state the derivatives went through (output
  // or not); 0 (ros::Time()) if none since the last reset or restart.
  ros::Time last_state_stamp() const;
  const jk_model &model() const { return *model_; }
  // The URDF root link.
  const char *root_frame() const { return model_->link_name[root_link_]; }
  // The frame of gravity and of tf-frame wrenches: the root link (fixed base)
  // or cfg.world_frame (moving base).
  const char *world_frame() const { return floating_ ? cfg_.world_frame.c_str() : root_frame(); }
  bool moving_base() const { return floating_; }

  // The outputs of the last sample (valid inside OutputSink::on_output and
  // until the next call).
  const sensor_msgs::JointState &efforts() const { return efforts_; }
  const joint_kinetics::JointPowers &powers() const { return powers_; }
  const joint_kinetics::JointKinetics &kinetics() const { return kinetics_; }
  const joint_kinetics::InducedAccelerations &induced() const { return induced_; }
  const std::vector<geometry_msgs::WrenchStamped> &reactions() const { return reactions_; }
  const visualization_msgs::MarkerArray &markers() const { return markers_; }
  // Moving base only: the floating joint's efforts, in the root link frame
  // about its origin (N m, N).
  const geometry_msgs::WrenchStamped &base_residual() const { return base_residual_; }
  // With a device: efforts() less the device's (every moving joint; the
  // undriven ones equal efforts()), and their powers.
  const sensor_msgs::JointState &biological_efforts() const { return bio_efforts_; }
  const joint_kinetics::JointPowers &biological_powers() const { return bio_powers_; }
  // The estimator's output of the last sample (model order, nv vectors;
  // include/jk/estimator.h), valid as the messages above are.
  const jk_est_output &output() const { return *jk_estimator_output(est_); }
  // Names of the moving joints in output order (model order).
  const std::vector<std::string> &joint_names() const { return names_; }
  // What the configuration accepts but a user should hear about (a wrench
  // input on a link welded to the fixed world, which loads no joint), once.
  const std::vector<std::string> &warnings() const { return warnings_; }

 private:
  Reason note(Reason r, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
  Reason accept_joint_state(const sensor_msgs::JointState &js, const ros::Time &now);
  Reason check_unique(const char *what, const std::vector<std::string> &names);
  Reason resolve_names(const sensor_msgs::JointState &js);
  // d's efforts at the message indices `index` of the device joints into dev_
  Reason device_efforts(const char *what, const sensor_msgs::JointState &d, const std::vector<int> &index);
  int64_t steady_ns() const;
  void fill(const jk_est_output &out);
  static int base_pose_thunk(void *self, int64_t t, double p[3], double quat[4], char *why, size_t len);
  static void output_thunk(void *self, const jk_est_output *out);

  ModelPtr model_;
  jk_estimator *est_ = nullptr;
  PipelineConfig cfg_;
  OutputSink *sink_;
  BasePoseSource *base_;
  SteadyClock *clock_;
  bool floating_;
  int root_link_;
  int nq_, nv_;                         // model coordinates
  int nj_;                              // output joints (the moving URDF joints)
  std::vector<std::string> names_;      // moving joints, model order
  std::vector<int> body_of_;            // per output joint: body index
  std::vector<int> jq_, jv_;            // per output joint: position / velocity index
  std::vector<int> master_;             // per output joint: its master's output index, -1 independent
  std::vector<std::string> warnings_;

  // name resolution: current message layout
  std::vector<std::string> msg_names_;  // the name list last resolved
  std::vector<int> msg_index_;          // per output joint: index in the message
  std::vector<unsigned char> measured_; // per body: a mimic joint given in the message
  bool resolved_ = false;
  std::vector<double> q_, qd_;          // one message's values in model order (nq, nv)
  std::vector<int> induced_col_;        // per published source but base_residual: its column
  // device: its joints, their velocity indices and their index in the last
  // device message layout (DeviceSource::kTopic) or the joint states'
  std::vector<std::string> dev_names_, dev_msg_names_;
  std::vector<int> dev_jv_, dev_msg_index_, dev_js_index_;  // (device joints)
  bool dev_resolved_ = false;
  std::vector<double> dev_;             // one device sample in model order (nv)

  // outputs
  sensor_msgs::JointState efforts_;
  joint_kinetics::JointPowers powers_;
  joint_kinetics::JointKinetics kinetics_;
  joint_kinetics::InducedAccelerations induced_;
  std::vector<geometry_msgs::WrenchStamped> reactions_;
  visualization_msgs::MarkerArray markers_;
  geometry_msgs::WrenchStamped base_residual_;
  sensor_msgs::JointState bio_efforts_;
  joint_kinetics::JointPowers bio_powers_;
};

}  // namespace jk

#endif
