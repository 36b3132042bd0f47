#include "latency_probe.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <boost/make_shared.hpp>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <urdf/model.h>

#include "jk/estimator.h"

namespace jk {

namespace {

// Moving joints in depth-first order from the root, with the middle of their
// range and an amplitude that stays inside it (continuous joints: 0 +- 1 rad).
struct Joint {
  std::string name;
  double mid, amp;
};

void collect(const urdf::Model &model, const urdf::LinkConstSharedPtr &link, std::vector<Joint> &out) {
  for (const auto &j : link->child_joints) {
    if (j->type != urdf::Joint::FIXED && j->type != urdf::Joint::FLOATING && j->type != urdf::Joint::PLANAR) {
      Joint J{j->name, 0.0, 1.0};
      if (j->type != urdf::Joint::CONTINUOUS && j->limits && j->limits->upper > j->limits->lower) {
        J.mid = 0.5 * (j->limits->upper + j->limits->lower);
        J.amp = 0.4 * (j->limits->upper - j->limits->lower);
      }
      out.push_back(J);
    }
    collect(model, model.getLink(j->child_link_name), out);
  }
}

// Published samples, appended by the publishing thread and matched by the
// subscriber thread: slots up to `count` are complete (release/acquire).
struct Record {
  std::vector<ros::Time> stamp;
  std::vector<double> latency;  // s, NaN until received
  std::atomic<long> count{0};
  std::atomic<long> first_measured{-1};  // index of the first counted sample
  std::atomic<long> any_received{0}, duplicates{0}, unknown{0};
};

void on_output(Record &rec, const sensor_msgs::JointState::ConstPtr &msg) {
  const ros::WallTime now = ros::WallTime::now();
  rec.any_received++;
  const long first = rec.first_measured.load(std::memory_order_acquire);
  const long n = rec.count.load(std::memory_order_acquire);
  const auto end = rec.stamp.begin() + n;
  const auto it = std::lower_bound(rec.stamp.begin(), end, msg->header.stamp);
  if (it == end || *it != msg->header.stamp) {
    rec.unknown++;
    return;
  }
  const long i = it - rec.stamp.begin();
  if (first < 0 || i < first) return;  // warm-up
  if (!std::isnan(rec.latency[i])) {
    rec.duplicates++;
    return;
  }
  rec.latency[i] = 1e-9 * static_cast<double>(static_cast<int64_t>(now.toNSec()) -
                                              static_cast<int64_t>(msg->header.stamp.toNSec()));
}

bool fail(std::string *result, const std::string &why) {
  *result = why;
  return false;
}

}  // namespace

bool measure_latency(ros::NodeHandle &nh, const LatencyOptions &opt, const std::atomic<bool> &stop,
                     const std::function<void(const std::string &)> &note, std::string *result) {
  const auto running = [&stop] { return ros::ok() && !stop; };
  if (ros::Time::isSimTime()) return fail(result, "use_sim_time is set; latencies need the system clock");
  urdf::Model model;
  if (!model.initParam("robot_description") || !model.getRoot())
    return fail(result, "robot_description is missing or not a valid URDF");
  std::vector<Joint> joints;
  collect(model, model.getRoot(), joints);
  if (joints.empty()) return fail(result, "robot_description has no moving joints");
  const int nj = static_cast<int>(joints.size());

  // room for warm-up (at most 10 s waiting + warmup), duration, and slack
  const long capacity = static_cast<long>(std::ceil(opt.rate * (opt.warmup + opt.duration + 11))) + 16;
  Record rec;
  rec.stamp.resize(capacity);
  rec.latency.assign(capacity, NAN);

  // queues hold 2 s: neither end of the measurement is what drops
  const uint32_t queue = static_cast<uint32_t>(std::ceil(2 * opt.rate)) + 16;
  ros::Publisher pub = nh.advertise<sensor_msgs::JointState>("joint_states", queue);
  std::vector<ros::Publisher> wrench_pubs;
  for (size_t i = 0; i < opt.wrench_links.size(); i++)
    wrench_pubs.push_back(nh.advertise<geometry_msgs::WrenchStamped>("wrench_" + std::to_string(i), queue));
  ros::Subscriber sub = nh.subscribe<sensor_msgs::JointState>(
      "joint_efforts", queue, [&rec](const sensor_msgs::JointState::ConstPtr &m) { on_output(rec, m); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  const ros::SteadyTime t_wait = ros::SteadyTime::now();
  while (pub.getNumSubscribers() == 0) {
    if (!running()) return fail(result, "stopped");
    if ((ros::SteadyTime::now() - t_wait).toSec() > 10)
      return fail(result, "nothing subscribed to " + pub.getTopic() + " within 10 s");
    ros::WallDuration(0.01).sleep();
  }

  const ros::WallDuration period(1.0 / opt.rate);
  const ros::SteadyTime t0 = ros::SteadyTime::now();
  ros::SteadyTime next = t0, measure_start, measure_end;
  enum { kWaiting, kWarmup, kMeasuring } phase = kWaiting;
  long sent = 0, resyncs = 0;
  for (;;) {
    if (!running()) return fail(result, "stopped");
    const ros::SteadyTime now = ros::SteadyTime::now();
    if (phase == kWaiting && rec.any_received > 0) {
      phase = kWarmup;
      measure_start = now + ros::WallDuration(opt.warmup);
    } else if (phase == kWaiting && (now - t0).toSec() > 10) {
      return fail(result, "no message on " + sub.getTopic() + " within 10 s of publishing " + pub.getTopic());
    } else if (phase == kWarmup && now >= measure_start) {
      phase = kMeasuring;
      rec.first_measured.store(rec.count.load(), std::memory_order_release);
      measure_end = now + ros::WallDuration(opt.duration);
    } else if (phase == kMeasuring && now >= measure_end) {
      break;
    }
    if (rec.count.load() >= capacity)  // the sizing above excludes it; never overrun
      return fail(result, "record full after " + std::to_string(capacity) + " samples");

    // each sample a message of its own: a receiver in this process holds
    // the pointer itself
    auto js = boost::make_shared<sensor_msgs::JointState>();
    js->name.resize(nj);
    js->position.resize(nj);
    js->velocity.resize(nj);
    // 0.5 Hz, 0.6 Hz, ... per joint; phases apart so that no two are alike
    const double t = (now - t0).toSec();
    for (int k = 0; k < nj; k++) {
      const double w = 2 * M_PI * (0.5 + 0.1 * k), ph = 0.7 * k;
      js->name[k] = joints[k].name;
      js->position[k] = joints[k].mid + joints[k].amp * std::sin(w * t + ph);
      js->velocity[k] = joints[k].amp * w * std::cos(w * t + ph);
    }
    // strictly increasing stamps, so that a stamp names one sample
    const long n = rec.count.load(std::memory_order_relaxed);
    ros::Time stamp = ros::Time::now();
    if (n > 0 && stamp <= rec.stamp[n - 1]) stamp = rec.stamp[n - 1] + ros::Duration(0, 1);
    js->header.stamp = stamp;
    rec.stamp[n] = stamp;
    rec.count.store(n + 1, std::memory_order_release);
    for (size_t i = 0; i < wrench_pubs.size(); i++) {  // a slowly turning load, a few N
      auto w = boost::make_shared<geometry_msgs::WrenchStamped>();
      w->header.stamp = stamp;
      w->header.frame_id = opt.wrench_links[i];
      w->wrench.force.x = 5.0 * std::cos(t + static_cast<double>(i));
      w->wrench.force.y = 5.0 * std::sin(t + static_cast<double>(i));
      w->wrench.force.z = -10.0;
      w->wrench.torque.z = 0.2 * std::sin(2 * t);
      wrench_pubs[i].publish(w);
    }
    pub.publish(js);
    if (phase == kMeasuring) sent++;

    next += period;
    const ros::SteadyTime after = ros::SteadyTime::now();
    if (after > next + period) {
      next = after;
      resyncs++;
    } else if (next > after) {
      (next - after).sleep();
    }
  }
  const long first = rec.first_measured.load(), last = rec.count.load();

  // drain: wait until `drain` s pass without a new message
  for (long seen = -1; seen != rec.any_received.load();) {
    seen = rec.any_received.load();
    ros::WallDuration(opt.drain).sleep();
  }
  sub.shutdown();  // no callback may touch rec after this returns

  std::vector<double> lat;
  lat.reserve(last - first);
  for (long i = first; i < last; i++)
    if (!std::isnan(rec.latency[i])) lat.push_back(rec.latency[i]);
  if (!opt.samples.empty()) {
    FILE *f = std::fopen(opt.samples.c_str(), "w");
    bool ok = f != nullptr;
    for (size_t i = 0; ok && i < lat.size(); i++) ok = std::fprintf(f, "%.1f\n", 1e6 * lat[i]) > 0;
    if (f != nullptr && std::fclose(f) != 0) ok = false;
    if (!ok) return fail(result, "cannot write samples file " + opt.samples);
  }
  const long received = static_cast<long>(lat.size());
  // our own hold-ups left gaps in the stamps; one of more than the node's
  // JK_EST_BREAK_INTERVALS periods is a timing break to it, and it withholds
  // that state's output and the next (velocities measured): expected lost.
  // 9.5 periods: the node judges by its estimate of the period
  long breaks = 0;
  for (long i = std::max(first, 1L); i < last; i++)
    if ((rec.stamp[i] - rec.stamp[i - 1]).toSec() > (JK_EST_BREAK_INTERVALS - 0.5) / opt.rate) breaks++;
  std::sort(lat.begin(), lat.end());
  auto rank = [&lat](double p) -> double {
    if (lat.empty()) return NAN;
    const long r = static_cast<long>(std::ceil(p * static_cast<double>(lat.size())));
    return 1e6 * lat[std::max(0L, r - 1)];
  };
  char line[256];
  if (resyncs > 0) {
    std::snprintf(line, sizeof line, "%s %g Hz: schedule restarted %ld times after hold-ups", opt.target.c_str(),
                  opt.rate, resyncs);
    note(line);
  }
  if (rec.duplicates > 0 || rec.unknown > 0) {
    std::snprintf(line, sizeof line, "%s: %ld duplicate and %ld unknown stamps received", opt.target.c_str(),
                  rec.duplicates.load(), rec.unknown.load());
    note(line);
  }
  std::snprintf(line, sizeof line, "%s %g %.1f %.1f %.1f %ld %ld %ld %ld", opt.target.c_str(), opt.rate,
                rank(0.5), rank(0.99), lat.empty() ? NAN : 1e6 * lat.back(), sent, received, sent - received, breaks);
  *result = line;
  return true;
}

}  // namespace jk
