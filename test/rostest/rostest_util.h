// Shared by the rostest programs (test/rostest/*.cpp): waiting on topics with
// condition variables (never sleep-polling), the model the node was given,
// reference efforts from the C core, JointState / WrenchStamped construction
// and comparison of the node's outputs.
//
// Threading: rostest_main.cpp runs one ros::AsyncSpinner thread, so the
// callbacks below run beside the gtest thread; every shared member is guarded
// by the object's mutex.
#pragma once

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>

#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"
#include "joint_kinetics/wrench_msg.h"

namespace jkr {

// Every message received on a topic, in arrival order. One publisher's
// messages arrive in the order it published them (one TCP connection), so
// "no output for stamp t before the output for a later stamp" is decidable.
template <class M>
class Inbox {
 public:
  Inbox(ros::NodeHandle &nh, const std::string &topic) {
    // a queue for several seconds at 1 kHz: the test must not drop what the
    // node published
    sub_ = nh.subscribe(topic, 10000, &Inbox::on_message, this, ros::TransportHints().tcpNoDelay());
  }
  Inbox(const Inbox &) = delete;
  Inbox &operator=(const Inbox &) = delete;

  // Waits up to timeout seconds (wall clock) until pred(all messages) holds.
  bool wait(const std::function<bool(const std::vector<M> &)> &pred, double timeout) const {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout), [&] { return pred(msgs_); });
  }
  // Waits until more than n messages have arrived.
  bool wait_more_than(size_t n, double timeout) const {
    return wait([n](const std::vector<M> &v) { return v.size() > n; }, timeout);
  }
  // Waits for a message stamped exactly t; index into messages() or -1.
  long wait_stamp(const ros::Time &t, double timeout) const {
    long found = -1;
    auto has = [&](const std::vector<M> &v) {
      for (size_t i = 0; i < v.size(); i++)
        if (v[i].header.stamp == t) {
          found = static_cast<long>(i);
          return true;
        }
      return false;
    };
    wait(has, timeout);
    return found;
  }
  std::vector<M> messages() const {
    std::lock_guard<std::mutex> lock(mu_);
    return msgs_;
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return msgs_.size();
  }

 private:
  void on_message(const boost::shared_ptr<const M> &m) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      msgs_.push_back(*m);
    }
    cv_.notify_all();
  }
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::vector<M> msgs_;
  ros::Subscriber sub_;
};

// A publisher that can wait until the node has subscribed to it, so that no
// message published afterwards is lost to a connection not yet made.
template <class M>
class Outbox {
 public:
  Outbox(ros::NodeHandle &nh, const std::string &topic) {
    ros::AdvertiseOptions ops;
    ops.init<M>(topic, 10000, [this](const ros::SingleSubscriberPublisher &) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        connected_++;
      }
      cv_.notify_all();
    });
    pub_ = nh.advertise(ops);
  }
  Outbox(const Outbox &) = delete;
  Outbox &operator=(const Outbox &) = delete;

  // Waits up to timeout s until at least one subscriber has connected.
  bool wait_subscriber(double timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout), [&] { return connected_ > 0; });
  }
  void publish(const M &m) const { pub_.publish(m); }
  std::string topic() const { return pub_.getTopic(); }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int connected_ = 0;
  ros::Publisher pub_;
};

// Calls send() and waits up to 50 ms for a new message on `in`, until `in`
// holds n messages or timeout seconds have passed; returns whether it does.
// Our subscription to a node's output may connect after the node's first
// outputs, so the first ones are provoked rather than awaited.
template <class M>
bool send_until(Inbox<M> &in, size_t n, const std::function<void()> &send, double timeout) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (in.size() < n && ros::WallTime::now() < deadline) {
    const size_t had = in.size();
    send();
    in.wait_more_than(had, 0.05);
  }
  return in.size() >= n;
}

// `robot_description` as the node reads it (the launch file loaded it).
std::string robot_description();

// One `~external_wrenches` entry of the node named node (e.g. "/joint_kinetics").
struct WrenchInput {
  std::string topic, link;
};
std::vector<WrenchInput> wrench_inputs(const std::string &node);

// The C core on the node's model: the reference the node must agree with.
class Reference {
 public:
  explicit Reference(const std::string &urdf);
  ~Reference();
  Reference(const Reference &) = delete;
  Reference &operator=(const Reference &) = delete;

  const jk_model *model() const { return model_.get(); }
  jk_data *data() const { return data_; }
  int nv() const { return model_->nv; }
  // moving joints in model (velocity coordinate) order: the node's output order
  const std::vector<std::string> &joints() const { return joints_; }
  int link(const std::string &name) const { return jk::link_index(*model_, name); }
  std::string root_link() const { return model_->link_name[model_->body_link[0]]; }

  // jk_rnea; fext (nbody x 6) may be empty (no external wrench).
  std::vector<double> efforts(const std::vector<double> &q, const std::vector<double> &qd,
                              const std::vector<double> &qdd,
                              const std::vector<double> &fext = {}) const;
  // An empty external force array (nbody x 6).
  std::vector<double> no_wrench() const { return std::vector<double>(6 * model_->nbody, 0.0); }
  // Adds to fext the wrench [n; f] acting on `on_link`, expressed in the frame
  // with world rotation R (row-major) and origin p, about that origin.
  // Needs jk_kinematics at the current q (world poses).
  void add_wrench(int on_link, const double R[9], const double p[3], const double n[3],
                  const double f[3], std::vector<double> &fext) const;
  // World pose of a link at q (runs jk_kinematics).
  void link_pose(const std::vector<double> &q, int link, double R[9], double p[3]) const;

 private:
  jk::ModelPtr model_;
  jk_data *data_;
  std::vector<std::string> joints_;
};

// A JointState with these names and values; velocity may be empty.
sensor_msgs::JointState joint_state(const std::vector<std::string> &names,
                                    const std::vector<double> &q,
                                    const std::vector<double> &qd, const ros::Time &stamp);

geometry_msgs::WrenchStamped wrench(const std::string &frame, const ros::Time &stamp,
                                    const double n[3], const double f[3]);

// Row-major rotation of URDF / tf fixed-axis roll, pitch, yaw.
void rpy_matrix(double roll, double pitch, double yaw, double R[9]);

// True when position, velocity and effort hold no NaN or Inf.
bool finite(const sensor_msgs::JointState &m);

// Checks an output of `joint_efforts` against expected efforts (model order):
// names equal to ref.joints(), all finite, and
// |effort - expected| <= rel * max(1, max |expected|) per joint.
void expect_efforts(const sensor_msgs::JointState &out, const Reference &ref,
                    const std::vector<double> &expected, double rel, const std::string &what);

// Waits up to timeout s for the output stamped t and checks that it is the
// first output after index `before` (so nothing was published for what was
// sent in between), that nothing published so far is non-finite, and its
// efforts against expected (expect_efforts, rel).
void expect_next_output(const Inbox<sensor_msgs::JointState> &efforts, size_t before,
                        const ros::Time &t, const Reference &ref,
                        const std::vector<double> &expected, double rel, const std::string &what,
                        double timeout = 5.0);

// What the single-node cases share: the node's model, a joint_states
// publisher the node has subscribed to, its joint_efforts, and stamps that
// advance from the start time.
class Rig {
 public:
  Rig();
  // Waits until the node has subscribed to joint_states; false on timeout.
  bool connect(double timeout) { return states.wait_subscriber(timeout); }
  // A stamp `step` seconds after the previous one (the first: after now).
  ros::Time next_stamp(double step) {
    t_ += ros::Duration(step);
    return t_;
  }

  ros::NodeHandle nh;
  Reference ref;
  Outbox<sensor_msgs::JointState> states;
  Inbox<sensor_msgs::JointState> efforts;

 private:
  ros::Time t_;
};

// The node's own status ("<node>: kinetics") in a /diagnostics message, or null.
const diagnostic_msgs::DiagnosticStatus *kinetics_status(const diagnostic_msgs::DiagnosticArray &a);
// The value of key in a status ("" when absent).
std::string status_value(const diagnostic_msgs::DiagnosticStatus &s, const std::string &key);

// Random values in [-scale, scale] from a fixed seed (reproducible poses).
std::vector<double> fixed_random(unsigned seed, int n, double scale);

}  // namespace jkr
