// The node's processing, without ROS communication: joint states and wrench
// samples in, preallocated output messages filled out (the robot_state_publisher
// split: this class has no subscribers, publishers or tf; KineticsNode feeds it).
//
// Per joint state (every moving joint one-dof; the base fixed, or moving: below):
//   validate -> positions through the causal low-pass (optional) -> velocities
//   (JointState.velocity when present, same length and finite, through the same
//   low-pass; else the causal differentiator of the filtered positions) ->
//   accelerations (causal differentiator of the velocities) -> each wrench
//   input aligned at the stamp, in the world frame (the root link, or
//   world_frame with a moving base) about its origin, through the same
//   low-pass -> inverse dynamics, its split, reaction
//   wrenches, powers, induced accelerations, markers.
//
// Timing and delay. The nominal sample interval h is 1 / sample_rate_hz, or
// (when that is 0) the median of the first kRateWindow (16) intervals after
// every reset (start, clock jump back, watchdog): a median ignores the bursts
// and pauses of a jittery stream (up to 7 of the 16). Jitter never restarts
// anything; only a real break does: an interval longer than kBreakIntervals
// (10) h restarts the chains (filters at rest at the current sample, the
// first output after it with zero derivatives unless measured), counted as
// kTimingBreak. An interval above 2 h counts round(dt / h) - 1 dropped joint
// states (a sample at most h / 2 off its slot is never a drop).
// Derivatives. Without low-pass the differentiator (jk_causal_vdiff) takes
// the actual stamp differences: exact for motion up to quadratic in time
// whatever the jitter, and it needs no h, so during the rate estimate (the
// warm-up) every sample is published like any other. The low-pass
// (cutoff_hz > 0) is a fixed-rate Butterworth designed for h: it treats the
// samples as uniformly spaced, so its output lives on the uniform grid and is
// differentiated with the uniform step h (differentiating it with the actual
// steps would turn each stamp error e into a velocity error of ~qd e / h).
// The effect of jitter on the filtered path is that of the time errors e_k of
// the samples against the uniform grid: a position error qd e_k at the input,
// which the low-pass attenuates like noise (white jitter keeps the fraction
// sqrt(2 ENBW h) of its rms, ENBW = 1.11 fc for order 2: 0.12 at 6 Hz and
// 1 kHz), and output stamps off by e_k. With the low-pass and
// an estimated rate nothing is published during the warm-up (16 intervals:
// 16 ms at 1 kHz, 0.16 s at 100 Hz): the filter cannot run before its rate
// is known; its samples are kept and replayed through the designed filter, so
// the first output already has the filter's full history.
// The differentiator has no delay for signals up to quadratic in time. The
// low-pass delays positions, velocities and wrenches alike by its
// low-frequency group delay
//   delay = h / (2 tan(pi fc h) sin(pi / (2 order)))  seconds
// (37.5 ms for 6 Hz, order 2, at 1 kHz; delay_seconds() returns it). The
// outputs are therefore stamped input stamp - delay: the time the values refer
// to. Without low-pass the delay is 0 and the stamp is the input stamp.
//
// Wrench alignment. Each input keeps the last kWrenchCapacity samples. At a
// joint-state stamp t, samples within the input's max_age (its own, else
// wrench_max_age) of t are candidates: the
// two that bracket t are interpolated linearly (if both are in the same frame),
// otherwise the nearest candidate is taken as it is. No candidate = stale:
// "zero" treats the input as no contact, "skip" publishes nothing for that
// joint state. With wrench_wait > 0 a joint state for which some input has no
// sample at or after t yet is held (FIFO of kHeldCapacity) until every input
// has one or it has waited wrench_wait since its arrival, on the SteadyClock
// and in ROS time both. The wait bounds transport delay (another connection,
// the publisher's scheduling), which passes on the steady clock: ROS time may
// run fast (a bag player catching up after a stall) or jump, and on ROS time
// alone held joint states would expire while their wrench is a wall-clock
// millisecond away. ROS time standing still (a paused player or simulator)
// pauses the wrench's producer too, so the wait does not expire then either.
// Without a clock (nullptr: deterministic replay with no transport, the
// tests) the wait is on ROS time alone.
//
// Moving base (PipelineConfig::world_frame set). The model has a floating
// root joint (UrdfOptions base_joint "floating"): q = [x y z qx qy qz qw] of
// the root link in world_frame, then the joints; velocities [omega; v] of the
// root in root coordinates (v = velocity of the root origin), then the joints
// (include/jk/model.h). The pose of each joint state comes from a
// BasePoseSource at its stamp (the node: tf2, without waiting). It goes through
// the joints' chain: the quaternion made sign-continuous with the previous
// one, position and quaternion through the same low-pass (the quaternion
// renormalised after it), each coordinate through the same causal
// differentiator; then omega = 2 vec(conj(quat) * dquat/dt) and v = R^T dp/dt,
// and the accelerations are the differentiator applied to those body-frame
// coordinates, which is the core's floating-joint qdd (the spatial
// acceleration of the root in root coordinates is d/dt of its velocity
// coordinates). The six efforts of the floating joint are base_residual():
// the wrench the world would have to apply to the root link (about its
// origin, root coordinates) to make the measured motion and wrenches
// consistent -- zero for exact data, since nothing holds a free body. The
// induced accelerations (publish_induced) split the full tau, residual
// included: rows are the joints, and the extra source "base_residual" is the
// acceleration the six residual efforts cause together (the sum of
// jk_induced's six base columns), so each row still sums to the acceleration
// used. Without a pose at the stamp (tf has none yet) the joint state waits
// like one waiting for wrenches (wrench_wait), then is rejected (kNoBasePose).
//
// Nothing non-finite is published: besides NaN and Inf in the inputs, a
// sample any of whose outputs is not finite (finite inputs can overflow) is
// rejected (kNonFinite), and the chains restart from rest at the next sample
// (the low-pass would otherwise carry the overflowing values for long).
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
#include "jk/filter.h"
#include "joint_kinetics/urdf_model.h"

namespace jk {

struct WrenchInputConfig {
  std::string topic;    // the WrenchStamped topic (names the induced-acceleration source)
  std::string link;     // URDF link the wrench acts on (by the environment)
  double max_age = 0.0; // s: this input's wrench_max_age; 0 = PipelineConfig::wrench_max_age
};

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
};

// Why a message was not used, or what happened to the stream.
enum class Reason {
  kNone = 0,
  kNoClock,        // ROS time is 0 (use_sim_time and /clock not running yet)
  kZeroStamp,      // header.stamp is 0
  kEmptyPosition,  // JointState.position is empty
  kLengthMismatch, // len(name) != len(position)
  kDuplicateName,  // a joint name appears twice
  kMissingJoint,   // a moving URDF joint is not in the message
  kNonFinite,      // NaN or Inf in a value that is used
  kDuplicateStamp, // same stamp as the previous message of that input
  kOutOfOrder,     // stamp earlier than the previous message of that input
  kEmptyFrame,     // wrench header.frame_id is empty
  kUnknownFrame,   // wrench frame is neither a URDF link nor transformable by tf
  kStaleWrench,    // an input had no sample within its max_age (policy "skip")
  kFilterDesign,   // cutoff_hz / filter_order impossible at the sample rate
  kClockJump,      // ROS time went back: everything restarted (not a rejection)
  kTimingBreak,    // interval > kBreakIntervals h: restart (not a rejection)
  kHeldOverflow,   // held-joint-state queue full: oldest released early
  kExtraNames,     // names not in the URDF, ignored (once per name list)
  kBadVelocity,    // velocity non-finite or of another length: differentiated instead
  kNoBasePose,     // moving base: no root pose at the stamp (within wrench_wait)
  kBadBasePose,    // moving base: quaternion not of unit norm
  kMimicMismatch,  // a mimic joint's position is not multiplier * master + offset
  kCount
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
  static constexpr int kWrenchCapacity = 512;  // samples per input: 0.5 s at 1 kHz
  static constexpr int kHeldCapacity = 64;     // joint states waiting for wrenches
  static constexpr int kRateWindow = 16;       // intervals whose median is h (estimated)
  static constexpr int kBreakIntervals = 10;   // a longer interval (in h) restarts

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
  double max_age(int input) const { return inputs_[input].max_age; }

  // One sample of wrench input `input` (index into cfg.wrenches). If its
  // frame_id is not a URDF link, R (row-major 3x3) and p give the frame's pose
  // in world_frame() at the sample's stamp (from tf); NULL if tf could
  // not provide it (-> kUnknownFrame). May release held joint states.
  Reason on_wrench(int input, const geometry_msgs::WrenchStamped &w,
                   const ros::Time &now, const double *R, const double *p);

  // Releases held joint states whose wait has expired at ROS time now and
  // the clock's time (call periodically when wrench_wait > 0).
  void poll(const ros::Time &now);

  // Drops every held sample and history; the next joint state starts afresh.
  void reset();

  // Message of the last non-kNone return ("" before any).
  const char *message() const { return msg_; }
  long count(Reason r) const { return counts_[static_cast<int>(r)]; }
  long outputs() const { return outputs_; }
  long drops() const { return drops_; }          // joint states missing in timing breaks
  long stale(int input) const { return inputs_[input].stale; }
  // fill of the fixed-size buffers: joint states waiting for wrenches (at
  // most kHeldCapacity) and the samples kept of an input (kWrenchCapacity)
  int held() const { return held_size_; }
  int wrench_samples(int input) const { return inputs_[input].size; }
  double delay_seconds() const { return delay_; }
  double sample_interval() const { return h_; }  // s, 0 until known (warm-up)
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
  // Names of the moving joints in output order (model order).
  const std::vector<std::string> &joint_names() const { return names_; }
  // What the configuration accepts but a user should hear about (a wrench
  // input on a link welded to the fixed world, which loads no joint), once.
  const std::vector<std::string> &warnings() const { return warnings_; }

 private:
  struct WrenchSample {
    ros::Time stamp;
    int link;      // URDF link of the frame, or -1: already world [n_O; f]
    double w[6];   // [moment; force]
  };
  struct WrenchInput {
    int link = -1;  // link it acts on
    int body = -1;
    double max_age = 0.0;            // s, resolved (> 0)
    std::vector<WrenchSample> ring;  // kWrenchCapacity
    int head = 0, size = 0;          // newest at (head - 1)
    long stale = 0;
    jk_butter_state filt[6];
    bool filt_ready = false;
  };
  struct Held {
    ros::Time stamp, arrival;  // arrival: ROS time
    double arrival_steady;     // s, SteadyClock (0 without one)
    bool has_qd;
    bool has_pose;  // moving base: the pose is in the slot's q
  };

  Reason reject(Reason r, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
  bool clock_jumped(const ros::Time &now);
  Reason jump_reported(Reason r, bool jumped);
  Reason accept_joint_state(const sensor_msgs::JointState &js, const ros::Time &now);
  Reason accept_wrench(int input, const geometry_msgs::WrenchStamped &w, const ros::Time &now,
                       const double *R, const double *p);
  bool names_changed(const sensor_msgs::JointState &js) const;
  Reason resolve_names(const sensor_msgs::JointState &js);
  bool inputs_ready(const ros::Time &t) const;
  Reason take_pose(int slot);
  void base_velocity();
  double steady_now() const;
  Reason release(const ros::Time &now, double steady, bool force_one);
  Reason process(int slot);
  Reason compute(const ros::Time &t, const double *q_raw);
  bool outputs_finite() const;
  void fill(const ros::Time &stamp);
  bool align(int input, const ros::Time &t, double w_world[6]);
  void to_world(const WrenchSample &s, double w_world[6]) const;
  void restart();
  bool design(double h);
  Reason estimate_rate();
  void start_chains(const double *q, const double *qd, bool has_qd);
  void step_chains(double dt, const double *q, const double *qd, bool has_qd);
  void follow_masters();

  ModelPtr model_;
  jk_data *data_ = nullptr;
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
  bool resolved_ = false;

  // timing and filters
  ros::Time last_stamp_, last_now_;
  double jump_ = 0.0;  // s, the last clock jump back
  bool have_last_ = false;
  int nsamples_ = 0;  // since the last (re)start
  double h_ = 0.0, delay_ = 0.0;
  bool filter_on_ = false;
  jk_butter bw_{};
  std::vector<jk_butter_state> fq_, fv_;  // per q coordinate / per joint: low-pass
  std::vector<jk_causal_vdiff> dq_, dv_;  // per q coordinate: dq/dt; per v coordinate: qdd
  std::array<double, 4> prev_quat_{{0.0, 0.0, 0.0, 1.0}};  // last base quaternion taken
  char why_[256] = "";  // the pose source's reason
  bool prev_has_qd_ = false;
  ros::Time prev_t_;  // stamp of the previous processed sample
  std::array<double, kRateWindow> intervals_{};  // warm-up: intervals so far
  int nintervals_ = 0;
  // warm-up with low-pass: the samples since the reset, replayed once h is known
  std::vector<double> warm_q_, warm_qd_;  // (kRateWindow + 1) x nq, x nv
  std::vector<char> warm_has_qd_;

  // held joint states (ring of kHeldCapacity), values in model order
  std::vector<Held> held_;
  std::vector<double> held_q_, held_qd_;  // kHeldCapacity x nq, x nv
  int held_head_ = 0, held_size_ = 0;

  std::vector<WrenchInput> inputs_;

  // work arrays (model sized)
  std::vector<double> q_, rate_;  // nq: positions used, their time derivatives
  std::vector<double> qd_, qdd_, tau_, grav_, cor_, ext_, inert_, fext_, wf_, induced_out_, power_;
  std::vector<int> induced_col_;  // per published source but base_residual: its jk_induced column
  std::vector<double> wworld_;  // per input [n_O; f] in the world, about its origin
  std::vector<int> wbody_;      // per loading input (body > 0): its body
  std::vector<int> winput_;     // per loading input: its index in cfg.wrenches

  // outputs
  sensor_msgs::JointState efforts_;
  joint_kinetics::JointPowers powers_;
  joint_kinetics::JointKinetics kinetics_;
  joint_kinetics::InducedAccelerations induced_;
  std::vector<geometry_msgs::WrenchStamped> reactions_;
  visualization_msgs::MarkerArray markers_;
  geometry_msgs::WrenchStamped base_residual_;

  long counts_[static_cast<int>(Reason::kCount)] = {};
  long outputs_ = 0, drops_ = 0;
  char msg_[512] = "";
};

}  // namespace jk

#endif
