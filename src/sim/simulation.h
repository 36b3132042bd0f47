// Forward-dynamics simulation of a jk_model (ROS-free, C++17 on the C core):
// the state, the ground contact, the bundled trajectory and the tracking
// controller that jk_simulator (simulator_node.cpp) runs at a fixed rate.
//
// Frames and units: SI. Joint vectors are in the model's velocity coordinate
// order (jk_model_dof_name). Without a base path the world frame is body 0 of
// the model (the URDF root link frame for a fixed base). With one
// (SimConfig::base_path, a walking pelvis) the root link translates in the
// world: its origin is at p_b(t), its axes stay parallel to the world's.
// Gravity, the ground and the force plate are then given in the world.
//
// Moving base. The state is integrated in the root frame, which translates
// without turning, so the only fictitious force is -m a_b(t) on every body: a
// uniform field, which adds to gravity. The model's gravity is therefore set
// to the effective g - a_b(t): at each sub-step's midpoint while stepping
// (held over the sub-step like the contact), and at time() between steps, so
// that whoever computes dynamics on the same model at the current time (the
// tracking controller's feed-forward) works in the moving frame as well.
// Contact uses world positions and velocities: the root's p_b and v_b added
// to the points' root-frame ones. A turning base (pelvis tilt) would add
// velocity-dependent terms and is not simulated.
//
// Time stepping. One step of dt holds the joint efforts tau constant over
// [t, t + dt) (a zero-order hold, what a digital controller applies). The
// step is split into `substeps` classical RK4 steps (jk_rk4, which takes the
// external wrench constant over its step, in body coordinates); the contact
// wrench of each sub-step is evaluated at the sub-step's start velocity and
// at its predicted midpoint position q + qd h/2, and held over it.
// Why sub-steps: holding a spring-damper force over a step h is explicit
// Euler on the contact: the held spring of a normal mode w = sqrt(k / m) adds
// energy by ~(w h)^2 / 4 per step, and the regularised friction (slope
// mu f_n / v_s on an effective mass m) is stable only for
// h mu f_n / (v_s m) < 2. For leg3's foot (m ~ 1 to 4 kg) at k = 3e4 N/m,
// f_n ~ 800 N, mu = 0.8, v_s = 0.1 m/s, h = 1 ms gives w h ~ 0.17 and a
// friction factor up to 6 (unstable); 10 sub-steps of 0.1 ms give w h ~
// 0.017 and <= 0.6. Why the midpoint position: a wrench held in body
// coordinates turns with the body over the sub-step, and the spring force
// lags the penetration; evaluated at the midpoint, both errors are second
// order in h instead of first. The velocity is not extrapolated: an
// extrapolated velocity makes the stiff friction mode unstable.
//
// Contact model. Points fixed in one link touch a ground plane (a point and a
// unit normal n in the world). A point at world position x with velocity v
// relative to the ground (the ground may move tangentially at
// ground_velocity: a treadmill belt) has penetration d = (g - x).n and
// penetration rate d' = -v.n. Its force, applied at x, is
//   normal:     f_n = max(0, k d + c d') for d > 0, else 0 (pushes, never pulls)
//   tangential: f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2),  v_t = v - (v.n) n,
// a Coulomb friction regularised below the slip velocity v_s (viscous there,
// so that sticking needs no state and stays stable at the step size).
//
// Force plate. The total contact wrench is reported like a force plate: the
// force the ground applies to the contact link and its moment about the
// plate origin (the ground point g), in plate axes: z = n, x = the world x
// axis projected on the plane (the world y axis if x is within 0.1 rad of n),
// y = z cross x. The points are where they are (slightly below the plane when
// penetrating), so the moment is exactly that of the forces applied to the
// link.
//
// Mimic joints (URDF <mimic>, include/jk/model.h body_mimic). Every moving
// joint keeps its coordinate in q, qd and tau; a follower's position is
// multiplier * q_master + offset, its velocity (and acceleration) multiplier
// times the master's; the independent joints are the generalized coordinates.
// - State: every state the simulation holds satisfies the couplings. The
//   constructor and set_state overwrite the followers' entries of q and qd
//   from their masters (jk_mimic_q, jk_mimic_v): a follower's own initial
//   value is ignored. jk_rk4 keeps the couplings up to rounding; step()
//   re-imposes them exactly after every sub-step (simulation.cpp says why).
// - Efforts: tau acts at every joint as given. An effort at a follower acts
//   on its master by virtual work, as through a real linkage: the master's
//   coordinate feels the folded generalized force
//     Q_master = tau_master + sum over its followers of multiplier * tau_follower
//   (jk_mimic_fold; jk_aba folds it). So tau at a follower alone moves the
//   system exactly as multiplier * tau at its master alone would.
// - The tracking controller commands the independent joints only: followers
//   get 0, their gains and their reference rows are ignored (the desired
//   state is made consistent with the couplings from the masters'
//   references), and the inverse-dynamics feed-forward is folded onto the
//   masters (TrackingController below). Its efforts are therefore their own
//   folded generalized forces.
// - Inverse dynamics of a simulated mimic motion, as the kinetics node
//   reports it (full-tree RNEA, then jk_mimic_fold), gives at each master the
//   folded applied effort, Q_master above; at a follower it gives what the
//   follower's joint transmits about its axis (the linkage's constraint
//   effort), not the effort applied there.
//
// Nothing allocates after construction.
#ifndef JK_SIM_SIMULATION_H
#define JK_SIM_SIMULATION_H

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"

namespace jk {
namespace sim {

// Bad configuration; the message starts with the parameter's name.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

using Vec3 = std::array<double, 3>;

struct ContactConfig {
  // Link carrying the contact points; "" = no contact.
  std::string link;
  // Points in that link's frame (m); at least one when link is set.
  std::vector<Vec3> points;
  // Ground plane: a point on it and its normal (any length > 0, pointing out
  // of the ground), world frame (m).
  Vec3 ground_point{{0.0, 0.0, 0.0}};
  Vec3 ground_normal{{0.0, 0.0, 1.0}};
  // Tangential velocity of the ground surface (treadmill belt), world (m/s);
  // its normal component must be 0.
  Vec3 ground_velocity{{0.0, 0.0, 0.0}};
  double stiffness = 3e4;      // k per point, N/m, >= 0
  double damping = 300.0;      // c per point, N s/m, >= 0
  double friction = 0.8;       // mu, >= 0
  double slip_velocity = 0.1;  // v_s, m/s, > 0
};

// The bundled periodic trajectory: per joint a truncated Fourier series
//   q(t) = c0 + sum_k c_k cos(2 pi k t / T) + s_k sin(2 pi k t / T)  (rad or m)
// (file format: data/leg3_walk_fourier.csv, scripts/make_sim_trajectory.py).
class Trajectory {
 public:
  // Reads the CSV and maps its rows to the model's velocity coordinates: every
  // independent coordinate must have a row (1-dof joints only, so nq = nv).
  // A mimic follower's row is optional (read and checked like the others, but
  // TrackingController ignores it: its reference follows the master's); a
  // missing one is the constant 0. Throws
  // ConfigError("trajectory FILE:LINE: ...").
  static Trajectory load(const std::string &path, const jk_model &m);
  // A base path (SimConfig::base_path) in the same format, rows named x, y
  // and z (m, world axes; the header's first word is "axis"); a missing row
  // is the constant 0. Throws ConfigError("base_trajectory FILE:LINE: ...").
  static Trajectory load_path(const std::string &path);
  // Direct construction: coef[dof] = {c0, c1, s1, c2, s2, ...}, period T (s).
  Trajectory(double period, std::vector<std::vector<double>> coef);

  double period() const { return period_; }
  int size() const { return static_cast<int>(coef_.size()); }
  // Position, velocity and acceleration at t (s); any array may be NULL.
  void eval(double t, double *q, double *qd, double *qdd) const;

 private:
  double period_;
  std::vector<std::vector<double>> coef_;
};

struct SimConfig {
  double dt = 1e-3;  // step, s, > 0
  int substeps = 10; // RK4 sub-steps per step, >= 1 (see the header)
  Vec3 gravity{{0.0, 0.0, -9.81}};  // world frame, m/s^2
  ContactConfig contact;
  // The root link's origin in the world over time, rows x, y, z (m; the
  // header's moving base); none: the root is the world.
  std::optional<Trajectory> base_path;
};

// A model, its state (q, qd) at time t = steps * dt, and the contact.
class Simulation {
 public:
  // Takes the model (any jk_model; its gravity is overwritten by cfg's, less
  // the base path's acceleration: header).
  // The state starts at the neutral configuration at rest (followers of
  // mimic joints at their offsets: the coupling of the masters' zeros).
  // Throws ConfigError.
  Simulation(ModelPtr model, const SimConfig &cfg);
  ~Simulation();
  Simulation(const Simulation &) = delete;
  Simulation &operator=(const Simulation &) = delete;

  const jk_model &model() const { return *model_; }
  const SimConfig &config() const { return cfg_; }

  // Sets q (nq) and qd (nv); throws ConfigError("initial state: ...") on NaN
  // or Inf. The followers of mimic joints are then set from their masters
  // (their given entries are ignored). Does not change the time.
  void set_state(const double *q, const double *qd);
  // Advances by dt with tau (nv, N*m or N) held. Returns JK_OK, or the core's
  // error code (non-finite tau, singular inertia); then the state is unchanged
  // and error() says why. Allocation-free. An effort at a mimic follower acts
  // on its master by virtual work (header); tau is applied as given, at every
  // joint.
  int step(const double *tau);

  const double *q() const { return q_.data(); }
  const double *qd() const { return qd_.data(); }
  long steps() const { return steps_; }
  double time() const { return steps_ * cfg_.dt; }
  const char *error() const { return data_->error; }

  // Contact at the current state: the plate wrench [moment; force] (N*m, N),
  // about the plate origin in plate axes (the force the ground applies to the
  // contact link); zero without contact.
  const std::array<double, 6> &plate_wrench() const { return plate_; }
  // The plate frame in the world: rotation (row-major, plate axes in world
  // columns) and origin.
  const std::array<double, 9> &plate_rotation() const { return plate_R_; }
  const Vec3 &plate_origin() const { return cfg_.contact.ground_point; }
  bool has_contact() const { return contact_link_ >= 0; }
  // The root link's origin in the world at t (s), and its velocity and
  // acceleration (m, m/s, m/s^2; any may be NULL); zero without a base path.
  void base_motion(double t, double *p, double *v, double *a) const;
  // The root link's origin in the world at time() (m; zero without a base path).
  const Vec3 &base_position() const { return base_p_; }

 private:
  // Contact forces at state (q, qd), the base where frame_at put it, into
  // fext (nbody x 6, body coords) and the plate wrench (6); either may be
  // NULL. Uses data_ (poses).
  void contact(const double *q, const double *qd, double *fext, double *plate) const;
  // The moving frame at time t: the base's position and velocity (base_p_,
  // base_v_, for contact) and the model's gravity, the effective g - a_b(t)
  // of the header; one evaluation of the path for both
  void frame_at(double t);

  ModelPtr model_;
  SimConfig cfg_;
  jk_data *data_ = nullptr;
  int contact_link_ = -1;
  Vec3 normal_{{0, 0, 1}};  // unit
  std::vector<Vec3> body_points_;  // contact points in the contact body's frame
  std::vector<double> q_, qd_, q_tmp_, qd_tmp_, fext_;
  std::vector<double> q_mid_;  // predicted sub-step midpoint position
  std::array<double, 9> plate_R_{};
  std::array<double, 6> plate_{};
  Vec3 base_p_{{0, 0, 0}}, base_v_{{0, 0, 0}};  // the base at frame_at's time (zero: no path)
  long steps_ = 0;
};

// Joint-space tracking: inverse-dynamics feed-forward at the desired state
// plus PD feedback,
//   tau = RNEA(q_d, qd_d, qdd_d) + kp (q_d - q) + kd (qd_d - qd),
// without the contact wrench (the controller does not know the ground, so the
// PD terms and the ground share the load in stance). RNEA runs under the
// model's gravity as it is at the call: on a Simulation's model with a base
// path, the effective gravity of the moving frame at the simulation's time.
// With mimic joints: the desired state is the trajectory's, with the
// followers' entries replaced by the couplings of their masters' references
// (jk_mimic_q, jk_mimic_v; a follower's own row is ignored); the
// feed-forward is the full-tree RNEA folded onto the masters (jk_mimic_fold:
// the generalized force of each independent coordinate, exactly what the
// constrained dynamics need for qdd_d); PD acts on the independent joints;
// every follower's effort is 0 (its kp and kd are ignored). Applied as
// given, these efforts are their own folded generalized forces.
class TrackingController {
 public:
  // kp (N*m/rad), kd (N*m s/rad) per velocity coordinate, finite and >= 0
  // (a mimic follower's entries are ignored); the model is only read and must
  // outlive the controller. Throws ConfigError.
  TrackingController(const jk_model &m, Trajectory traj, std::vector<double> kp,
                     std::vector<double> kd);
  ~TrackingController();
  TrackingController(const TrackingController &) = delete;
  TrackingController &operator=(const TrackingController &) = delete;

  // Effort at time t (s) and state (q, qd) into tau (nv). JK_OK or the core's
  // code. Allocation-free.
  int effort(double t, const double *q, const double *qd, double *tau);
  const Trajectory &trajectory() const { return traj_; }
  // Message of the last failed effort() ("" if none).
  const char *error() const { return data_->error; }

 private:
  const jk_model &m_;
  jk_data *data_;
  Trajectory traj_;
  std::vector<double> kp_, kd_, qdes_, qddes_, qdddes_;
};

// Efforts given by joint name (a sensor_msgs/JointState command) into model
// order: out (nv) gets each named joint's effort, 0 elsewhere; named[k] is 1
// for each coordinate named. Each name must be a 1-dof joint of m, named
// once, with a finite effort, and (allowed non-NULL, per velocity
// coordinate) allowed. Returns "" or the problem with the joint it concerns
// ("unknown joint 'x'", ...); out and named are then unspecified.
// Allocation-free for a name list that fits (the problem text allocates).
std::string efforts_by_name(const jk_model &m, const std::vector<std::string> &names,
                            const std::vector<double> &effort, const char *allowed, double *out,
                            char *named);

// An exoskeleton: ideal torque (force) sources at chosen joints, applied on
// top of the human's efforts (the total applied is human + device). A command
// names some of its joints (the others get 0), is clamped to +-max_effort
// (an actuator's limit; counted) and held until replaced, and is dropped to 0
// once older than timeout: a lost command never leaves a torque applied.
class Exoskeleton {
 public:
  // joints: 1-dof joints of m, each once, at least one; max_effort (N*m or
  // N) and timeout (s) finite and > 0. The model is only read and must
  // outlive the exoskeleton. Throws ConfigError naming the parameter.
  Exoskeleton(const jk_model &m, const std::vector<std::string> &joints, double max_effort, double timeout);

  // A command received at time now (s, a monotonic clock): "" if taken, else
  // the problem (a joint without an actuator, unknown, named twice,
  // non-finite, lengths differ); the previous command then stays until it
  // times out.
  std::string command(const std::vector<std::string> &names, const std::vector<double> &effort, double now);
  // The device efforts at time now (nv, model order; 0 at joints without an
  // actuator, and everywhere once the command is older than timeout).
  const std::vector<double> &effort(double now);
  // The total applied at time now: human (nv) + effort(now), into total (nv).
  void apply(const double *human, double now, double *total);
  // The device efforts of the last effort() or apply() (nv).
  const std::vector<double> &last_effort() const { return out_; }
  // A human who adapts to the device: lowers its efforts human (nv) by the
  // device efforts of the last effort() or apply(), the torque it felt over
  // the last step, so that human + device stays what its own controller
  // asks for (up to the device's change over one step). Without this the
  // human's controller meets the device as a disturbance (a tracking
  // controller then gives the torque back only through its tracking error,
  // and a foot on the ground passes it into the ground).
  void relieve(double *human) const;

  const std::vector<std::string> &joints() const { return joints_; }
  bool driven(int dof) const { return driven_[dof] != 0; }
  long saturated() const { return saturated_; }  // commanded values clamped so far

 private:
  const jk_model &m_;
  std::vector<std::string> joints_;
  std::vector<char> driven_, named_;
  double max_effort_, timeout_;
  std::vector<double> command_, parsed_, out_;
  double command_time_ = 0;
  bool have_command_ = false;
  long saturated_ = 0;
};

}  // namespace sim
}  // namespace jk

#endif
