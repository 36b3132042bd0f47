// ROS side of joint_kinetics_node: parameters, robot_description,
// subscriptions, tf2, publishing, diagnostics and the watchdog around a
// KineticsPipeline (which does all the computing). Topics and parameters:
// config/kinetics.yaml and the README. Takes its NodeHandles so the same class
// can back a nodelet. Single-threaded: every callback runs in ros::spin().
#ifndef JOINT_KINETICS_KINETICS_NODE_H
#define JOINT_KINETICS_KINETICS_NODE_H

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "kinetics_pipeline.h"
#include "message_pool.h"

namespace jk {

class KineticsNode : public OutputSink, public BasePoseSource, public SteadyClock {
 public:
  // The process the node lives in: its own (it may end it), or a nodelet
  // manager's (which it must not end).
  enum class Host { kProcess, kNodelet };

  // Reads everything once. Throws std::exception naming what is wrong: a
  // missing, empty or invalid robot_description, or a bad parameter.
  KineticsNode(ros::NodeHandle nh, ros::NodeHandle pnh, Host host = Host::kProcess);
  ~KineticsNode() override;

  // true once the node has asked its process to end (ros::requestShutdown)
  // because the ROS master restarted and ~master_restart is "exit": the
  // executable's exit status is then 1.
  bool exit_requested() const { return exit_requested_; }

  void on_output() override;
  // Called with the pipeline at every output, before the node publishes it
  // (jk_assist's controller acts on the biological efforts there, in
  // process). Set it before spinning.
  void set_output_listener(std::function<void(const KineticsPipeline &)> listener) {
    listener_ = std::move(listener);
  }
  const KineticsPipeline &pipeline() const { return *pipeline_; }
  // Moving base: the root link's pose in ~world_frame from tf2 at t, never
  // waiting (tf's own message when it has none).
  bool base_pose(const ros::Time &t, double p[3], double quat[4], char *why, size_t len) override;
  // std::chrono::steady_clock in s: wrench_wait bounds transport delay, which
  // passes on the wall clock whatever ROS time does (playback, sim time).
  double steady_seconds() override;

 private:
  void joint_state_cb(const sensor_msgs::JointState::ConstPtr &msg);
  void wrench_cb(int input, const geometry_msgs::WrenchStamped::ConstPtr &msg);
  bool frame_pose(int input, const geometry_msgs::WrenchStamped &m, double R[9], double p[3]);
  bool try_wrench(int input, const geometry_msgs::WrenchStamped &m, const ros::Time &now, bool force);
  void release_pending(int input, const ros::Time &now, const ros::Time *newest);
  void release_all_pending(const ros::Time &now);
  void device_cb(const sensor_msgs::JointState::ConstPtr &msg);
  void watchdog_cb(const ros::SteadyTimerEvent &);
  void watch_master();
  void master_restarted();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper &stat);
  void report(Reason r);

  using Clock = std::chrono::steady_clock;
  ros::NodeHandle nh_, pnh_;
  PipelineConfig cfg_;
  double watchdog_timeout_ = 0.2;
  std::unique_ptr<KineticsPipeline> pipeline_;
  std::function<void(const KineticsPipeline &)> listener_;

  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber js_sub_;
  std::vector<ros::Subscriber> wrench_subs_;
  ros::Subscriber device_sub_;
  ros::Publisher efforts_pub_, powers_pub_, kinetics_pub_, induced_pub_, markers_pub_, residual_pub_;
  ros::Publisher bio_efforts_pub_, bio_powers_pub_;
  std::vector<ros::Publisher> reaction_pubs_;
  struct OutgoingMessages {
    MessagePool<sensor_msgs::JointState> efforts;
    MessagePool<joint_kinetics::JointPowers> powers;
    MessagePool<joint_kinetics::JointKinetics> kinetics;
    MessagePool<joint_kinetics::InducedAccelerations> induced;
    std::vector<MessagePool<geometry_msgs::WrenchStamped>> reactions;  // per reaction_pubs_
    MessagePool<visualization_msgs::MarkerArray> markers;
    MessagePool<geometry_msgs::WrenchStamped> residual;
    MessagePool<sensor_msgs::JointState> bio_efforts;
    MessagePool<joint_kinetics::JointPowers> bio_powers;
  } out_;
  diagnostic_updater::Updater updater_;
  ros::SteadyTimer watchdog_timer_, poll_timer_;

  // watchdog and statistics (since the last diagnostics update unless "total")
  Clock::time_point start_, last_output_, cb_start_, last_diag_;
  bool tripped_ = false;
  bool reset_pending_ = false;  // the watchdog tripped: restart unless the stream goes on
  long jumps_at_trip_ = 0;      // the pipeline's clock jumps when it tripped
  long js_count_ = 0, outputs_at_diag_ = 0, rejected_at_diag_ = 0, stale_at_diag_ = 0, lost_at_diag_ = 0;
  std::vector<long> wrench_count_, wrench_total_;
  // Per wrench input, its messages in a tf frame that tf cannot place yet
  // (a plate whose /tf_static comes after its first wrenches), in arrival
  // order, tried again before each later message and joint state; refused
  // (unknown frame) once a message more than the input's max_age newer has
  // come, or when kPendingWrenches wait.
  static constexpr size_t kPendingWrenches = 1024;  // 0.1 s of a 10 kHz plate
  struct PendingWrenches {
    using Ptr = geometry_msgs::WrenchStamped::ConstPtr;
    std::vector<Ptr> ring = std::vector<Ptr>(kPendingWrenches);
    size_t head = 0, size = 0;
    const geometry_msgs::WrenchStamped &front() const { return *ring[head]; }
    void pop() {
      ring[head].reset();
      head = (head + 1) % ring.size();
      size--;
    }
    void push(const Ptr &m) { ring[(head + size++) % ring.size()] = m; }
  };
  std::vector<PendingWrenches> pending_;
  long device_count_ = 0, js_total_ = 0, device_total_ = 0;
  double compute_sum_ = 0, compute_max_ = 0;  // s
  long compute_n_ = 0;
  // compute times since the start, by upper bound kComputeBins[b] (us; the
  // last bin is everything above)
  static constexpr std::array<double, 8> kComputeBins{{5, 10, 20, 50, 100, 200, 500, 1000}};
  std::array<long, kComputeBins.size() + 1> compute_hist_{};
  std::array<Clock::time_point, static_cast<int>(Reason::kCount)> last_warn_{};

  // The ROS master: a new one (another /run_id, or back after being
  // unreachable) has none of this node's registrations. Polled by a thread of
  // its own (its XML-RPC calls must not hold up the callbacks), acted on in the
  // callback thread (master_timer_).
  Host host_;
  bool exit_on_master_restart_ = true;
  std::thread master_watch_;
  ros::SteadyTimer master_timer_;
  std::mutex master_mutex_;
  std::condition_variable master_cv_;
  bool stopping_ = false;               // guarded by master_mutex_
  std::atomic<bool> master_new_{false};  // set by the watch thread
  std::string master_change_;           // what it saw, guarded by master_mutex_
  bool master_reported_ = false, exit_requested_ = false;
};

}  // namespace jk

#endif
