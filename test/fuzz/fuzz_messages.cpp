// fuzz_messages: serialized ROS messages, as roscpp receives them, into a
// KineticsPipeline (urdf/arm7.urdf).
// Input: byte 0 picks the configuration (bit 0 low-pass 10 Hz, bit 1 stale
// "skip", bit 2 publish_induced, bit 3 sample_rate_hz 100 (else estimated),
// bit 4 wrench_wait 20 ms on ROS time); then records
//   kind (1 byte), length (2 bytes little-endian), that many payload bytes
// kind & 3: 0 or 3 sensor_msgs/JointState, 1 geometry_msgs/WrenchStamped of
// input 0 (link "hand", frame normally "hand"), 2 of input 1 (link
// "upper_arm", frame normally the tf frame "plate", R = I, p = 0 for a
// frame that is not a link); (kind >> 2) & 3: ROS now = the stamp, the
// previous now, the stamp + 1 ms, or 0; kind & 0x40: poll(now) afterwards.
// The payload is deserialized with ros::serialization (a short or
// inconsistent payload is dropped, as roscpp would). Length fields larger
// than the bytes left are refused before deserializing: roscpp's
// deserializer resizes a vector to its length field before it reads the
// elements (an out-of-memory in ros::serialization, not in this package).
// Invariants: every output the sink gets is finite (pipeline_common.h); no
// exception escapes the pipeline.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include <ros/serialization.h>

#include "pipeline_common.h"

namespace {

// A cursor over a serialized message, checking length fields.
struct Scan {
  const uint8_t *p;
  size_t left;
  bool u32(uint32_t *v) {
    if (left < 4) return false;
    *v = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    p += 4;
    left -= 4;
    return true;
  }
  bool skip(size_t n) {
    if (left < n) return false;
    p += n;
    left -= n;
    return true;
  }
  bool str() {
    uint32_t n;
    return u32(&n) && skip(n);
  }
  bool array(size_t elem) {  // fixed-size elements
    uint32_t n;
    return u32(&n) && n <= left / elem && skip(size_t(n) * elem);
  }
  bool strings() {
    uint32_t n;
    if (!u32(&n) || n > left / 4) return false;
    for (uint32_t i = 0; i < n; i++)
      if (!str()) return false;
    return true;
  }
  bool header() { return skip(12) && str(); }
};

bool sane_joint_state(const uint8_t *p, size_t n) {
  Scan s{p, n};
  return s.header() && s.strings() && s.array(8) && s.array(8) && s.array(8);
}
bool sane_wrench(const uint8_t *p, size_t n) {
  Scan s{p, n};
  return s.header() && s.skip(48);
}

template <class M>
bool deserialize(const uint8_t *p, size_t n, M *m) {
  try {
    ros::serialization::IStream in(const_cast<uint8_t *>(p), static_cast<uint32_t>(n));
    ros::serialization::deserialize(in, *m);
    return true;
  } catch (const ros::serialization::StreamOverrunException &) {
    return false;
  } catch (const ros::Exception &) {  // e.g. a stamp out of ros::Time's range
    return false;
  }
}

const double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
const double kOrigin[3] = {0, 0, 0};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  jk_fuzz::silence_console_bridge();
  jk_fuzz::arm_model();  // reads the file once, up front
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const uint8_t sel = data[0];
  jk::PipelineConfig cfg;
  cfg.cutoff_hz = sel & 1 ? 10.0 : 0.0;
  cfg.stale_skip = sel & 2;
  cfg.publish_induced = sel & 4;
  cfg.sample_rate_hz = sel & 8 ? 100.0 : 0.0;
  cfg.wrench_wait = sel & 16 ? 0.02 : 0.0;
  cfg.wrenches = {{"hand_wrench", "hand"}, {"plate_wrench", "upper_arm"}};
  jk_fuzz::CheckingSink sink;
  jk::KineticsPipeline p(jk_fuzz::arm_model(), cfg, &sink);
  sink.p = &p;
  ros::Time last_now(1.0);
  size_t i = 1;
  long outputs = 0;
  while (i + 3 <= size) {
    const uint8_t kind = data[i];
    size_t len = size_t(data[i + 1]) | size_t(data[i + 2]) << 8;
    i += 3;
    if (len > size - i) len = size - i;
    const uint8_t *payload = data + i;
    i += len;
    const int what = kind & 3;
    sensor_msgs::JointState js;
    geometry_msgs::WrenchStamped w;
    ros::Time stamp;
    if (what == 1 || what == 2) {
      if (!sane_wrench(payload, len) || !deserialize(payload, len, &w)) continue;
      stamp = w.header.stamp;
    } else {
      if (!sane_joint_state(payload, len) || !deserialize(payload, len, &js)) continue;
      stamp = js.header.stamp;
    }
    ros::Time now;
    switch ((kind >> 2) & 3) {
      case 0: now = stamp; break;
      case 1: now = last_now; break;
      case 2: now = stamp.toSec() < 4e9 ? stamp + ros::Duration(0.001) : stamp; break;
      default: now = ros::Time(); break;
    }
    try {
      if (what == 1 || what == 2) {
        const bool link = p.is_link(w.header.frame_id);
        p.on_wrench(what - 1, w, now, link ? nullptr : kIdentity, link ? nullptr : kOrigin);
      } else {
        p.on_joint_state(js, now);
      }
      if (kind & 0x40) p.poll(now);
    } catch (const std::exception &e) {
      JK_FUZZ_CHECK(false, "exception from the pipeline: %s", e.what());
    }
    if (!now.isZero()) last_now = now;
    JK_FUZZ_CHECK(p.outputs() >= outputs, "outputs() went down");
    outputs = p.outputs();
    JK_FUZZ_CHECK(sink.n == outputs, "sink got %ld outputs, outputs() says %ld", sink.n, outputs);
  }
  return 0;
}
