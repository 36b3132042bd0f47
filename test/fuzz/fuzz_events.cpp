// fuzz_events: an event stream against a KineticsPipeline (urdf/arm7.urdf,
// two wrench inputs), decoded with FuzzedDataProvider: the configuration
// (low-pass or none, given or estimated rate, wrench_wait, stale policy,
// max ages), then events: joint states with a stamp increment (regular,
// jittered, 0, negative, huge) and transport delay, wrench samples of either
// input (dropouts are the samples not sent) in a link, a tf or an unknown
// frame, poll(), ROS time jumping back, reset(), the fake SteadyClock
// advancing, bursts of regular samples.
// Invariants, after every event: every output finite (pipeline_common.h);
// outputs(), drops(), stale(i) and every count(r) never decrease; the sink
// got exactly the outputs() counted; no more outputs than joint states; the
// sample interval and the delay finite and >= 0; no exception; no heap
// allocation inside on_joint_state / on_wrench / poll once the joint names
// are resolved and unchanged (counted with the sanitizer's malloc hooks:
// ASan owns malloc, so test/alloc_counter.h cannot be used here).
// At the end: reset(), then regular joint states at 100 Hz with matching
// wrenches must produce outputs again within kRecoverSamples (no stall).
#include <sanitizer/allocator_interface.h>
#include <sanitizer/common_interface_defs.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include "pipeline_common.h"

namespace {

// ---- allocation counting through the sanitizer allocator's hooks
bool g_counting = false;
long g_allocs = 0;
bool g_debug = false;  // JK_FUZZ_DEBUG=1: print the stack of each counted allocation
void malloc_hook(const volatile void *, size_t n) {
  if (!g_counting) return;
  g_allocs++;
  if (g_debug) {
    g_counting = false;
    std::fprintf(stderr, "heap allocation of %zu bytes in a warm pipeline call:\n", n);
    __sanitizer_print_stack_trace();
    g_counting = true;
  }
}
void free_hook(const volatile void *) {}

struct FakeClock : jk::SteadyClock {
  double t = 100.0;
  double steady_seconds() override { return t; }
};

constexpr int kRecoverSamples = 48;  // 16 warm-up intervals + margin
constexpr int64_t kSec = 1000000000;
constexpr int64_t kMaxNs = 4200000000LL * kSec;  // below ros::Time's 2^32 s

ros::Time from_ns(int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(std::min(std::max<int64_t>(ns, 0), kMaxNs)));
  return t;
}

const double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
const double kPlatePos[3] = {0.1, -0.2, -0.9};

double pick_double(FuzzedDataProvider &fdp, double regular) {
  switch (fdp.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return fdp.ConsumeFloatingPoint<double>();  // anything, NaN and Inf included
    case 1: return fdp.ConsumeFloatingPointInRange<double>(-1e3, 1e3);
    case 2: return std::numeric_limits<double>::quiet_NaN();
    case 3: return 1e300;
    default: return regular;
  }
}

struct Harness {
  FakeClock clock;
  jk_fuzz::CheckingSink sink;
  std::unique_ptr<jk::KineticsPipeline> p;
  sensor_msgs::JointState js, js_other;
  geometry_msgs::WrenchStamped w;
  int64_t stamp = 1000 * kSec, now = 1000 * kSec;  // ns
  long joint_states = 0;
  bool warm = false;  // names resolved on the canonical list, unchanged since
  long outputs = 0, drops = 0, stale[2] = {0, 0};
  long counts[static_cast<int>(jk::Reason::kCount)] = {};

  explicit Harness(const jk::PipelineConfig &cfg) {
    p.reset(new jk::KineticsPipeline(jk_fuzz::arm_model(), cfg, &sink, nullptr, &clock));
    sink.p = p.get();
    js.name = jk_fuzz::arm_joints();
    js.position.assign(js.name.size(), 0.0);
    js.velocity.reserve(js.name.size());
    w.header.frame_id.reserve(32);
  }

  template <class F>
  void call(bool count_allocs, F f) {
    g_allocs = 0;
    g_counting = count_allocs;
    try {
      f();
    } catch (const std::exception &e) {
      g_counting = false;
      JK_FUZZ_CHECK(false, "exception from the pipeline: %s", e.what());
    }
    g_counting = false;
    JK_FUZZ_CHECK(g_allocs == 0, "%ld heap allocations in a warm pipeline call (%s)", g_allocs,
                  p->message());
    check();
  }

  void check() {
    JK_FUZZ_CHECK(p->outputs() >= outputs, "outputs() went down");
    JK_FUZZ_CHECK(p->drops() >= drops, "drops() went down");
    outputs = p->outputs();
    drops = p->drops();
    for (int i = 0; i < 2; i++) {
      JK_FUZZ_CHECK(p->stale(i) >= stale[i], "stale(%d) went down", i);
      stale[i] = p->stale(i);
    }
    for (int r = 0; r < static_cast<int>(jk::Reason::kCount); r++) {
      const long c = p->count(static_cast<jk::Reason>(r));
      JK_FUZZ_CHECK(c >= counts[r], "count(%s) went down", jk::reason_name(static_cast<jk::Reason>(r)));
      counts[r] = c;
    }
    JK_FUZZ_CHECK(sink.n == outputs, "the sink got %ld outputs, outputs() is %ld", sink.n, outputs);
    // buffers stay bounded (and, with the allocation count above, never grow)
    JK_FUZZ_CHECK(p->held() >= 0 && p->held() <= jk::KineticsPipeline::kHeldCapacity, "%d held",
                  p->held());
    for (int i = 0; i < 2; i++)
      JK_FUZZ_CHECK(p->wrench_samples(i) >= 0 &&
                        p->wrench_samples(i) <= jk::KineticsPipeline::kWrenchCapacity,
                    "input %d keeps %d samples", i, p->wrench_samples(i));
    JK_FUZZ_CHECK(outputs <= joint_states, "%ld outputs from %ld joint states", outputs, joint_states);
    JK_FUZZ_CHECK(std::isfinite(p->sample_interval()) && p->sample_interval() >= 0,
                  "sample_interval() %g", p->sample_interval());
    JK_FUZZ_CHECK(std::isfinite(p->delay_seconds()) && p->delay_seconds() >= 0, "delay_seconds() %g",
                  p->delay_seconds());
  }

  void joint_state(const sensor_msgs::JointState &m, bool canonical) {
    const bool count = warm && canonical;
    joint_states++;
    jk::Reason r = jk::Reason::kNone;
    call(count, [&] { r = p->on_joint_state(m, from_ns(now)); });
    using R = jk::Reason;
    if (g_debug)
      std::fprintf(stderr, "joint state %ld (%s names, warm %d): %s %s\n", joint_states,
                   canonical ? "canonical" : "other", warm, jk::reason_name(r), p->message());
    if (!canonical)
      warm = false;
    else if (r != R::kNoClock && r != R::kZeroStamp && r != R::kEmptyPosition &&
             r != R::kLengthMismatch && r != R::kClockJump)  // a jump hides the outcome
      warm = true;
  }

  void regular_joint_state(double t) {
    for (size_t k = 0; k < js.position.size(); k++)
      js.position[k] = 0.3 * std::sin(2.0 * t + static_cast<double>(k));
    js.velocity.clear();
    js.header.stamp = from_ns(stamp);
    joint_state(js, true);
  }

  void wrench(int input, int64_t at, int frame, const double v[6]) {
    w.header.stamp = from_ns(at);
    static const char *const kFrames[4] = {"hand", "plate", "upper_arm", ""};
    w.header.frame_id = input == 0 && frame == 1 ? "hand" : kFrames[frame];
    w.wrench.torque.x = v[0];
    w.wrench.torque.y = v[1];
    w.wrench.torque.z = v[2];
    w.wrench.force.x = v[3];
    w.wrench.force.y = v[4];
    w.wrench.force.z = v[5];
    const bool link = p->is_link(w.header.frame_id);
    const bool tf_known = frame != 3;  // "": no tf either
    call(warm, [&] {
      p->on_wrench(input, w, from_ns(now), link || !tf_known ? nullptr : kIdentity,
                   link || !tf_known ? nullptr : kPlatePos);
    });
  }

  void poll() { call(warm, [&] { p->poll(from_ns(now)); }); }
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  jk_fuzz::silence_console_bridge();
  jk_fuzz::arm_model();
  __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook);
  g_debug = std::getenv("JK_FUZZ_DEBUG") != nullptr;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  FuzzedDataProvider fdp(data, size);
  jk::PipelineConfig cfg;
  const double cutoffs[3] = {0.0, 6.0, 20.0};
  cfg.cutoff_hz = cutoffs[fdp.ConsumeIntegralInRange<int>(0, 2)];
  cfg.filter_order = 1 << fdp.ConsumeIntegralInRange<int>(0, 2);
  cfg.sample_rate_hz = fdp.ConsumeBool() ? 100.0 : 0.0;
  const double waits[3] = {0.0, 0.005, 0.05};
  cfg.wrench_wait = waits[fdp.ConsumeIntegralInRange<int>(0, 2)];
  cfg.stale_skip = fdp.ConsumeBool();
  cfg.publish_induced = fdp.ConsumeBool();
  const double ages[3] = {0.0, 0.01, 0.2};
  cfg.wrenches = {{"hand_wrench", "hand", ages[fdp.ConsumeIntegralInRange<int>(0, 2)]},
                  {"plate_wrench", "upper_arm", ages[fdp.ConsumeIntegralInRange<int>(0, 2)]}};
  Harness h(cfg);
  h.js_other.name = jk_fuzz::arm_joints();

  const double regular_w[6] = {0.3, -0.2, 0.1, 5.0, -3.0, 12.0};
  int events = 0;
  while (fdp.remaining_bytes() > 0 && events++ < 1000) {
    switch (fdp.ConsumeIntegralInRange<int>(0, 9)) {
      case 0:
      case 1: {  // joint state
        int64_t step = 10 * 1000000;  // 10 ms
        switch (fdp.ConsumeIntegralInRange<int>(0, 7)) {
          case 0: step = 0; break;
          case 1: step = -fdp.ConsumeIntegralInRange<int64_t>(1, 100 * kSec); break;
          case 2: step = fdp.ConsumeIntegralInRange<int64_t>(1, 4000000000LL * kSec); break;
          case 3: step = fdp.ConsumeIntegralInRange<int64_t>(1, 200 * 1000000); break;  // jitter
          default: break;
        }
        h.stamp = std::min(std::max<int64_t>(h.stamp + step, 0), kMaxNs);
        const int64_t delay = fdp.ConsumeIntegralInRange<int64_t>(0, 5 * 1000000);
        h.now = std::max(h.now, std::min(h.stamp + delay, kMaxNs));
        h.clock.t += fdp.ConsumeIntegralInRange<int>(0, 20) * 1e-3;
        const int shape = fdp.ConsumeIntegralInRange<int>(0, 9);
        if (shape == 0) {  // another name list (extra, missing, duplicate or few names)
          sensor_msgs::JointState &o = h.js_other;
          o.name = jk_fuzz::arm_joints();
          switch (fdp.ConsumeIntegralInRange<int>(0, 3)) {
            case 0: o.name.push_back("gripper"); break;
            case 1: o.name.pop_back(); break;
            case 2: o.name[1] = o.name[0]; break;
            default: std::reverse(o.name.begin(), o.name.end()); break;
          }
          o.position.assign(o.name.size(), 0.1);
          o.velocity.clear();
          o.header.stamp = from_ns(h.stamp);
          h.joint_state(o, false);
        } else {
          const double t = static_cast<double>(h.stamp) * 1e-9;
          for (size_t k = 0; k < h.js.position.size(); k++)
            h.js.position[k] = shape == 1 ? pick_double(fdp, 0.0)
                                          : 0.3 * std::sin(2.0 * t + static_cast<double>(k));
          h.js.velocity.clear();
          if (shape == 2)
            for (size_t k = 0; k < h.js.position.size(); k++)
              h.js.velocity.push_back(pick_double(fdp, 0.6 * std::cos(2.0 * t + static_cast<double>(k))));
          if (shape == 3) h.js.velocity.push_back(1.0);  // wrong length
          h.js.header.stamp = from_ns(h.stamp);
          h.joint_state(h.js, true);
        }
        break;
      }
      case 2:
      case 3: {  // wrench sample near the last joint state's stamp
        const int input = fdp.ConsumeIntegralInRange<int>(0, 1);
        const int64_t off = fdp.ConsumeIntegralInRange<int64_t>(-30 * 1000000, 30 * 1000000);
        const int frame = fdp.ConsumeIntegralInRange<int>(0, 3) == 0
                              ? fdp.ConsumeIntegralInRange<int>(2, 3)
                              : (input == 0 ? 0 : 1);
        double v[6];
        for (int c = 0; c < 6; c++) v[c] = pick_double(fdp, regular_w[c]);
        h.now = std::max(h.now, std::min(h.stamp + std::max<int64_t>(off, 0), kMaxNs));
        h.wrench(input, std::min(std::max<int64_t>(h.stamp + off, 0), kMaxNs), frame, v);
        break;
      }
      case 4:  // poll, ROS time and the steady clock moving on
        h.now = std::min(h.now + fdp.ConsumeIntegralInRange<int64_t>(0, 100 * 1000000), kMaxNs);
        h.clock.t += fdp.ConsumeIntegralInRange<int>(0, 100) * 1e-3;
        h.poll();
        break;
      case 5:  // ROS time jumps back (a bag looping, a simulator restart)
        h.now = std::max<int64_t>(h.now - fdp.ConsumeIntegralInRange<int64_t>(1, 1000 * kSec), 0);
        h.stamp = std::min(h.stamp, h.now);
        break;
      case 6:
        h.call(false, [&] { h.p->reset(); });
        break;
      case 7:  // the steady clock alone
        h.clock.t += fdp.ConsumeIntegralInRange<int>(0, 1000) * 1e-3;
        break;
      default: {  // a burst of regular samples: wrenches (maybe late, maybe missing), then the state
        const int n = fdp.ConsumeIntegralInRange<int>(1, 20);
        const bool late = fdp.ConsumeBool();
        const int missing = fdp.ConsumeIntegralInRange<int>(-1, 1);
        for (int k = 0; k < n; k++) {
          h.stamp = std::min(h.stamp + 10 * 1000000, kMaxNs);
          h.now = std::max(h.now, h.stamp);
          h.clock.t += 0.01;
          if (!late)
            for (int in = 0; in < 2; in++)
              if (in != missing) h.wrench(in, h.stamp, in, regular_w);
          h.regular_joint_state(static_cast<double>(h.stamp) * 1e-9);
          if (late)
            for (int in = 0; in < 2; in++)
              if (in != missing) h.wrench(in, h.stamp, in, regular_w);
          h.poll();
        }
        break;
      }
    }
  }

  // no stall: after a reset, a regular stream produces outputs again
  h.call(false, [&] { h.p->reset(); });
  // room ahead of the stamps, else ROS time jumps back
  if (h.stamp > kMaxNs - 10 * kSec) h.stamp -= 2000000000LL * kSec;
  h.now = std::max(h.now, h.stamp);
  const long before = h.p->outputs();
  int k = 0;
  for (; k < kRecoverSamples && h.p->outputs() == before; k++) {
    h.stamp += 10 * 1000000;
    h.now = h.stamp;
    h.clock.t += 0.01;
    for (int in = 0; in < 2; in++) h.wrench(in, h.stamp, in, regular_w);
    h.regular_joint_state(static_cast<double>(h.stamp) * 1e-9);
    h.poll();
    if (std::getenv("JK_FUZZ_DEBUG"))
      std::fprintf(stderr, "recovery %d: stamp %.9f outputs %ld: %s\n", k, h.js.header.stamp.toSec(),
                   h.p->outputs(), h.p->message());
  }
  JK_FUZZ_CHECK(h.p->outputs() > before,
                "no output after a reset and %d regular samples (last: %s; cutoff %g, rate %g, "
                "wait %g, skip %d)",
                kRecoverSamples, h.p->message(), cfg.cutoff_hz, cfg.sample_rate_hz, cfg.wrench_wait,
                cfg.stale_skip);
  return 0;
}
