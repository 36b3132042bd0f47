// jk_latency --target NAME --rate HZ [--duration S] [--warmup S] [--drain S] [--samples FILE]
//            [--wrench LINK ...]:
// end-to-end latency through a node that subscribes `joint_states` and
// republishes each sample on `joint_efforts` with the input's header.stamp
// (joint_kinetics_node with cutoff_hz 0, or topic_tools relay: the floor).
// scripts/bench_latency.sh runs it against both.
//
// stdout: one line, "<target> <rate_hz> median_us p99_us max_us sent received lost"
// (NAME is only the label). --samples FILE also writes every received
// sample's latency (us, one per line, in publish order) so that a caller can
// pool several runs. --wrench LINK (repeatable) also publishes, before each
// joint state and with its stamp, a geometry_msgs/WrenchStamped in LINK's
// frame on `wrench_<i>` (i = 0, 1, ... in the order given): the load of a
// node with wrench inputs (scripts/soak.sh). Notes and errors go to stderr; exit status 1 when
// nothing subscribes to joint_states or nothing comes back (10 s each) or
// FILE cannot be written, 2 for a bad command line.
//
// Method. sensor_msgs/JointState for the moving joints of robot_description
// (every joint a smooth sine inside its limits, with its exact velocity) is
// published on a steady-clock schedule (ros::SteadyTime), stamped
// ros::Time::now() at publish. The subscription (tcpNoDelay) runs in its own
// spinner thread and takes latency = wall time at the callback - header.stamp
// (both the system clock; use_sim_time must be off). A warm-up (after the
// first message comes back, so that every connection is up) is not counted;
// then every sample published during --duration is matched by its stamp; lost
// = published but not received after --drain s of silence. Percentiles are
// nearest rank. Rates a sleep cannot keep are not caught up in a burst: after
// a hold-up of more than one period the schedule restarts from now.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>
#include <urdf/model.h>

namespace {

struct Options {
  std::string target, samples;
  std::vector<std::string> wrench_links;
  double rate = 0, duration = 60, warmup = 2, drain = 1;
};

[[noreturn]] void usage(const char *what) {
  std::fprintf(stderr,
               "jk_latency: %s\nusage: jk_latency --target NAME --rate HZ [--duration S] [--warmup S] "
               "[--drain S] [--samples FILE] [--wrench LINK ...]\n",
               what);
  std::exit(2);
}

Options parse(int argc, char **argv) {
  Options o;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (i + 1 >= argc) usage(("missing value after " + key).c_str());
    const char *val = argv[i + 1];
    if (key == "--target") {
      o.target = val;
      continue;
    }
    if (key == "--samples") {
      o.samples = val;
      continue;
    }
    if (key == "--wrench") {
      o.wrench_links.push_back(val);
      continue;
    }
    char *end = nullptr;
    const double x = std::strtod(val, &end);
    if (end == val || *end != '\0' || !std::isfinite(x) || x < 0)
      usage((key + ": '" + val + "' is not a number >= 0").c_str());
    if (key == "--rate") o.rate = x;
    else if (key == "--duration") o.duration = x;
    else if (key == "--warmup") o.warmup = x;
    else if (key == "--drain") o.drain = x;
    else usage(("unknown option " + key).c_str());
  }
  if (o.target.empty()) usage("--target is required");
  if (!(o.rate > 0 && o.rate <= 100000)) usage("--rate must be in (0, 100000] Hz");
  if (!(o.duration > 0)) usage("--duration must be > 0 s");
  return o;
}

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

}  // namespace

int main(int argc, char **argv) {
  ros::init(argc, argv, "jk_latency", ros::init_options::AnonymousName);
  const Options opt = parse(argc, argv);
  ros::NodeHandle nh;
  if (ros::Time::isSimTime()) {
    std::fprintf(stderr, "jk_latency: use_sim_time is set; latencies need the system clock\n");
    return 1;
  }
  urdf::Model model;
  if (!model.initParam("robot_description") || !model.getRoot()) {
    std::fprintf(stderr, "jk_latency: robot_description is missing or not a valid URDF\n");
    return 1;
  }
  std::vector<Joint> joints;
  collect(model, model.getRoot(), joints);
  if (joints.empty()) {
    std::fprintf(stderr, "jk_latency: robot_description has no moving joints\n");
    return 1;
  }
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
  std::vector<geometry_msgs::WrenchStamped> wrenches(opt.wrench_links.size());
  for (size_t i = 0; i < opt.wrench_links.size(); i++) {
    wrench_pubs.push_back(nh.advertise<geometry_msgs::WrenchStamped>("wrench_" + std::to_string(i), queue));
    wrenches[i].header.frame_id = opt.wrench_links[i];
  }
  ros::Subscriber sub = nh.subscribe<sensor_msgs::JointState>(
      "joint_efforts", queue, [&rec](const sensor_msgs::JointState::ConstPtr &m) { on_output(rec, m); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::AsyncSpinner spinner(1);
  spinner.start();

  const ros::SteadyTime t_wait = ros::SteadyTime::now();
  while (pub.getNumSubscribers() == 0) {
    if (!ros::ok()) return 1;
    if ((ros::SteadyTime::now() - t_wait).toSec() > 10) {
      std::fprintf(stderr, "jk_latency: nothing subscribed to %s within 10 s\n", pub.getTopic().c_str());
      return 1;
    }
    ros::WallDuration(0.01).sleep();
  }

  sensor_msgs::JointState js;
  js.name.resize(nj);
  js.position.resize(nj);
  js.velocity.resize(nj);
  for (int k = 0; k < nj; k++) js.name[k] = joints[k].name;

  const ros::WallDuration period(1.0 / opt.rate);
  const ros::SteadyTime t0 = ros::SteadyTime::now();
  ros::SteadyTime next = t0, measure_start, measure_end;
  enum { kWaiting, kWarmup, kMeasuring } phase = kWaiting;
  long sent = 0, resyncs = 0;
  while (ros::ok()) {
    const ros::SteadyTime now = ros::SteadyTime::now();
    if (phase == kWaiting && rec.any_received > 0) {
      phase = kWarmup;
      measure_start = now + ros::WallDuration(opt.warmup);
    } else if (phase == kWaiting && (now - t0).toSec() > 10) {
      std::fprintf(stderr, "jk_latency: no message on %s within 10 s of publishing %s\n", sub.getTopic().c_str(),
                   pub.getTopic().c_str());
      return 1;
    } else if (phase == kWarmup && now >= measure_start) {
      phase = kMeasuring;
      rec.first_measured.store(rec.count.load(), std::memory_order_release);
      measure_end = now + ros::WallDuration(opt.duration);
    } else if (phase == kMeasuring && now >= measure_end) {
      break;
    }
    if (rec.count.load() >= capacity) {  // the sizing above excludes it; never overrun
      std::fprintf(stderr, "jk_latency: record full after %ld samples\n", capacity);
      return 1;
    }

    // 0.5 Hz, 0.3 Hz, ... per joint; phases apart so that no two are alike
    const double t = (now - t0).toSec();
    for (int k = 0; k < nj; k++) {
      const double w = 2 * M_PI * (0.5 + 0.1 * k), ph = 0.7 * k;
      js.position[k] = joints[k].mid + joints[k].amp * std::sin(w * t + ph);
      js.velocity[k] = joints[k].amp * w * std::cos(w * t + ph);
    }
    // strictly increasing stamps, so that a stamp names one sample
    const long n = rec.count.load(std::memory_order_relaxed);
    ros::Time stamp = ros::Time::now();
    if (n > 0 && stamp <= rec.stamp[n - 1]) stamp = rec.stamp[n - 1] + ros::Duration(0, 1);
    js.header.stamp = stamp;
    rec.stamp[n] = stamp;
    rec.count.store(n + 1, std::memory_order_release);
    for (size_t i = 0; i < wrenches.size(); i++) {  // a slowly turning load, a few N
      wrenches[i].header.stamp = stamp;
      wrenches[i].wrench.force.x = 5.0 * std::cos(t + static_cast<double>(i));
      wrenches[i].wrench.force.y = 5.0 * std::sin(t + static_cast<double>(i));
      wrenches[i].wrench.force.z = -10.0;
      wrenches[i].wrench.torque.z = 0.2 * std::sin(2 * t);
      wrench_pubs[i].publish(wrenches[i]);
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
  if (first < 0 || !ros::ok()) return 1;

  // drain: wait until --drain s pass without a new message
  for (long seen = -1; seen != rec.any_received.load();) {
    seen = rec.any_received.load();
    ros::WallDuration(opt.drain).sleep();
  }
  spinner.stop();

  std::vector<double> lat;
  lat.reserve(last - first);
  for (long i = first; i < last; i++)
    if (!std::isnan(rec.latency[i])) lat.push_back(rec.latency[i]);
  if (!opt.samples.empty()) {
    FILE *f = std::fopen(opt.samples.c_str(), "w");
    bool ok = f != nullptr;
    for (size_t i = 0; ok && i < lat.size(); i++) ok = std::fprintf(f, "%.1f\n", 1e6 * lat[i]) > 0;
    if (f != nullptr && std::fclose(f) != 0) ok = false;
    if (!ok) {
      std::fprintf(stderr, "jk_latency: cannot write --samples %s\n", opt.samples.c_str());
      return 1;
    }
  }
  const long received = static_cast<long>(lat.size());
  std::sort(lat.begin(), lat.end());
  auto rank = [&lat](double p) -> double {
    if (lat.empty()) return NAN;
    const long r = static_cast<long>(std::ceil(p * static_cast<double>(lat.size())));
    return 1e6 * lat[std::max(0L, r - 1)];
  };
  if (resyncs > 0)
    std::fprintf(stderr, "jk_latency: %s %g Hz: schedule restarted %ld times after hold-ups\n", opt.target.c_str(),
                 opt.rate, resyncs);
  if (rec.duplicates > 0 || rec.unknown > 0)
    std::fprintf(stderr, "jk_latency: %s: %ld duplicate and %ld unknown stamps received\n", opt.target.c_str(),
                 rec.duplicates.load(), rec.unknown.load());
  std::printf("%s %g %.1f %.1f %.1f %ld %ld %ld\n", opt.target.c_str(), opt.rate, rank(0.5), rank(0.99),
              lat.empty() ? NAN : 1e6 * lat.back(), sent, received, sent - received);
  return 0;
}
