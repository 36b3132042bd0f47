// jk_latency --target NAME --rate HZ [--duration S] [--warmup S] [--drain S] [--samples FILE]
//            [--wrench LINK ...]:
// end-to-end latency through a node that subscribes `joint_states` and
// republishes each sample on `joint_efforts` with the input's header.stamp
// (joint_kinetics_node with cutoff_hz 0, or topic_tools relay: the floor).
// scripts/bench_latency.sh runs it against both.
//
// stdout: one line, "<target> <rate_hz> median_us p99_us max_us sent received lost
// breaks" (NAME is only the label; breaks: our own hold-ups after which the
// node withholds 2 outputs, latency_probe.h). --samples FILE also writes every received
// sample's latency (us, one per line, in publish order) so that a caller can
// pool several runs. --wrench LINK (repeatable) also publishes, before each
// joint state and with its stamp, a geometry_msgs/WrenchStamped in LINK's
// frame on `wrench_<i>` (i = 0, 1, ... in the order given): the load of a
// node with wrench inputs (scripts/soak.sh). Notes and errors go to stderr; exit status 1 when
// nothing subscribes to joint_states or nothing comes back (10 s each) or
// FILE cannot be written, 2 for a bad command line.
//
// Method: latency_probe.h (shared with the LatencyProbe nodelet).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include "latency_probe.h"

namespace {

[[noreturn]] void usage(const char *what) {
  std::fprintf(stderr,
               "jk_latency: %s\nusage: jk_latency --target NAME --rate HZ [--duration S] [--warmup S] "
               "[--drain S] [--samples FILE] [--wrench LINK ...]\n",
               what);
  std::exit(2);
}

jk::LatencyOptions parse(int argc, char **argv) {
  jk::LatencyOptions o;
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

}  // namespace

int main(int argc, char **argv) {
  ros::init(argc, argv, "jk_latency", ros::init_options::AnonymousName);
  const jk::LatencyOptions opt = parse(argc, argv);
  // its own queue and thread: the subscription is served while this thread
  // publishes on schedule
  ros::NodeHandle nh;
  ros::CallbackQueue queue;
  nh.setCallbackQueue(&queue);
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();
  const std::atomic<bool> stop{false};
  std::string result;
  const bool ok = jk::measure_latency(
      nh, opt, stop, [](const std::string &n) { std::fprintf(stderr, "jk_latency: %s\n", n.c_str()); }, &result);
  spinner.stop();
  if (!ok) {
    std::fprintf(stderr, "jk_latency: %s\n", result.c_str());
    return 1;
  }
  std::printf("%s\n", result.c_str());
  return 0;
}
