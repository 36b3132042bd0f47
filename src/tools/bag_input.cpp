#include "bag_input.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>

#include <console_bridge/console.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "bag_check.h"
#include "jk/dynamics.h"
#include "joint_kinetics/wrench_msg.h"
#include "moving_base.h"

namespace jk {
namespace bag {

std::string global_topic(const std::string &name) {
  return !name.empty() && name[0] == '/' ? name : "/" + name;
}

namespace {

// "1797107741.200648376": exact, as the header holds it.
std::string stamp_text(const ros::Time &t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%u.%09u", t.sec, t.nsec);
  return buf;
}

// "BAG: TOPIC at stamp SEC.NSEC", where a message is.
std::string at_stamp(const std::string &where_topic, const ros::Time &t) {
  return where_topic + " at stamp " + stamp_text(t);
}

// a - b in seconds from integer nanoseconds (either order, any two stamps):
// the quotient of two exact doubles, correctly rounded, so that 0.07 s is
// the double a CSV file's "0.07" reads as.
double seconds(const ros::Time &a, const ros::Time &b) {
  const int64_t d = static_cast<int64_t>(a.toNSec()) - static_cast<int64_t>(b.toNSec());
  return static_cast<double>(d) / 1e9;
}

[[noreturn]] void fail(const std::string &where, const std::string &what) {
  throw csv::Error(where, what);
}

// rosbag could not read the file (cut short, a corrupt chunk).
[[noreturn]] void unreadable(const std::string &where, const std::string &path,
                             const std::exception &e) {
  fail(where, std::string("cannot read the bag: ") + e.what() + " (if it was cut short, \"rosbag reindex " +
                  path + "\" recovers the messages before the cut)");
}

// One open bag and the messages of its topics, each deserialized into a
// message object reused from one message to the next (no allocation per
// message once the vectors and strings have their size).
class Reader {
  // rosbag (an index entry with an invalid time: skipped) and tf2 (bad
  // transforms: not stored, so a lookup that needs one fails with tf2's
  // reason) log on the console: the one line of an error is ours. Only
  // while a bag is read (the first member: restored however the reader
  // ends): the URDF adapter needs urdfdom's messages.
  struct QuietConsole {
    console_bridge::LogLevel saved = console_bridge::getLogLevel();
    QuietConsole() { console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE); }
    ~QuietConsole() { console_bridge::setLogLevel(saved); }
  } quiet_;

 public:
  explicit Reader(const std::string &path) : path_(path) {
    // what rosbag says of a file that is no bag ("Error reading version
    // line") is not what is wrong
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
    char magic[10] = "";
    const std::size_t got = std::fread(magic, 1, 9, f);
    std::fclose(f);
    if (got < 9 || std::strncmp(magic, "#ROSBAG V", 9) != 0)
      fail(path, "not a ROS bag (a bag file starts with \"#ROSBAG V2.0\")");
    const std::string bad = check_layout(path);
    if (!bad.empty()) unreadable(path, path, std::runtime_error(bad));
    try {
      bag_.open(path, rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException &) {
      fail(path, "the bag has no index (a recording that did not end cleanly, or a copy cut "
                 "short): rebuild it with \"rosbag reindex " + path +
                     "\" (keeps the original as .orig.bag), then run again");
    } catch (const rosbag::BagFormatException &e) {
      fail(path, std::string("not a readable ROS bag (format 2.0): ") + e.what());
    } catch (const rosbag::BagException &e) {
      unreadable(path, path, e);
    }
  }

  const std::string &path() const { return path_; }

  // The messages of topic, which must exist with type T (throws naming it).
  template <class T>
  std::unique_ptr<rosbag::View> view(const std::string &topic, bool required) {
    std::unique_ptr<rosbag::View> v;
    try {
      // a recorder given relative names stores them so ("joint_states"):
      // the same topic as "/joint_states" for the node in the root namespace
      std::vector<std::string> names{topic};
      if (topic.size() > 1 && topic[0] == '/') names.push_back(topic.substr(1));
      v.reset(new rosbag::View(bag_, rosbag::TopicQuery(names)));
    } catch (const rosbag::BagException &e) {
      unreadable(path_ + ": " + topic, path_, e);
    }
    if (v->size() == 0) {
      if (!required) return v;
      std::set<std::string> topics;
      rosbag::View all(bag_);
      for (const rosbag::ConnectionInfo *c : all.getConnections()) topics.insert(c->topic);
      std::string list;
      for (const std::string &t : topics) list += (list.empty() ? "" : ", ") + t;
      fail(path_ + ": " + topic,
           "no messages on this topic in the bag (its topics: " + (list.empty() ? "none" : list) +
               ")");
    }
    const std::string type = ros::message_traits::DataType<T>::value();
    const std::string md5 = ros::message_traits::MD5Sum<T>::value();
    for (const rosbag::ConnectionInfo *c : v->getConnections())
      if (c->datatype != type || (c->md5sum != md5 && c->md5sum != "*"))
        fail(path_ + ": " + topic, "messages of type " + c->datatype + " (md5 " + c->md5sum +
                                       "), expected " + type + " (md5 " + md5 + ")");
    return v;
  }

  // Deserializes m into msg (throws naming topic on a corrupt message).
  template <class T>
  void read(const rosbag::MessageInstance &m, T *msg) {
    try {
      // into the buffer as it is (rosbag parses the record header for
      // size() as for write(): once is enough unless the message is larger)
      if (buf_.empty()) buf_.resize(kBuffer);
      uint32_t size;
      try {
        ros::serialization::OStream out(buf_.data(), static_cast<uint32_t>(buf_.size()));
        m.write(out);
        size = static_cast<uint32_t>(out.getData() - buf_.data());
      } catch (const ros::serialization::StreamOverrunException &) {
        size = m.size();
        buf_.resize(size);
        ros::serialization::OStream out(buf_.data(), size);
        m.write(out);
      }
      if (!lengths_fit<T>(buf_.data(), size))
        fail(path_ + ": " + m.getTopic(), "a message recorded at " + stamp_text(m.getTime()) +
                                              " is corrupt: its length fields exceed its " +
                                              std::to_string(size) + " bytes");
      ros::serialization::IStream in(buf_.data(), size);
      ros::serialization::deserialize(in, *msg);
    } catch (const ros::Exception &e) {  // rosbag's and the deserializer's
      fail(path_ + ": " + m.getTopic(),
           std::string("cannot read a message recorded at ") + stamp_text(m.getTime()) + ": " +
               e.what());
    }
  }

  rosbag::Bag bag_;

 private:
  static constexpr std::size_t kBuffer = 1 << 16;
  std::string path_;
  std::vector<uint8_t> buf_;
};

// Iterates a view, turning rosbag's exceptions (a corrupt chunk) into one
// located line.
template <class F>
void for_each(Reader &r, rosbag::View &v, const std::string &topic, F f) {
  try {
    for (const rosbag::MessageInstance &m : v) f(m);
  } catch (const rosbag::BagException &e) {
    unreadable(r.path() + ": " + topic, r.path(), e);
  }
}

// Stamps of one topic, strictly increasing, non-zero.
void check_stamp(const std::string &where_topic, const ros::Time &t, const ros::Time *prev) {
  if (t.isZero()) fail(at_stamp(where_topic, t), "header.stamp is 0 (stamps are the time base)");
  if (!prev) return;
  if (t == *prev)
    fail(at_stamp(where_topic, t), "duplicate stamp: the previous message has the same header.stamp");
  if (t < *prev)
    fail(at_stamp(where_topic, t), "time goes backwards: header.stamp is " + std::to_string(seconds(*prev, t)) +
                    " s before the previous message's " + stamp_text(*prev));
}

// The moving joints the table has columns for: model order; per joint its
// body, whether it follows a master (<mimic>), and its position index.
struct JointColumn {
  std::string name;
  int body;
  bool follower;
};

// (a moving base's floating root has no column: its pose comes from tf)
std::vector<JointColumn> model_joints(const jk_model &m) {
  std::vector<JointColumn> j;
  for (int b = 1; b < m.nbody; b++)
    if (m.body_nv[b] == 1) j.push_back({m.body_jntname[b], b, m.body_mimic[b] >= 0});
  return j;
}

// The states table and the raw positions in model coordinates per row.
struct States {
  ros::Time t0;
  std::vector<ros::Time> stamps;
  std::vector<int> used;                         // joints with a column, index into joints
  std::vector<std::vector<double>> q, qd;        // [used joint][row]
  bool have_qd = false;
  // a moving base: the root's pose x y z qx qy qz qw at each stamp, from tf
  // (quaternions sign-continuous, so that rows interpolate); empty if fixed
  std::vector<std::vector<double>> base;  // [7][row]
};

States read_states(Reader &r, const std::vector<JointColumn> &joints,
                   const std::string &topic, const std::function<void(const std::string &)> &warn) {
  States s;
  std::unique_ptr<rosbag::View> v = r.view<sensor_msgs::JointState>(topic, true);
  const std::string where_topic = r.path() + ": " + topic;
  sensor_msgs::JointState js;
  std::vector<std::string> names;   // the name list last resolved
  std::vector<int> index;           // per joint: index in the message, -1 absent
  std::vector<int> column(joints.size(), -1);  // per joint: its column in s.used, -1 none
  std::set<std::string> ignored;
  // a moving joint absent from a message: the first such stamp, per joint
  std::vector<ros::Time> missing_at(joints.size());
  std::vector<char> seen(joints.size(), 0), missing(joints.size(), 0);
  std::size_t velocity_rows = 0, rows = 0;
  bool broken = false;  // a joint missing somewhere: only names are checked on
  // whole columns at once: no copies as they grow, no memory beyond them
  const std::size_t messages = v->size();
  s.stamps.reserve(messages);
  for_each(r, *v, topic, [&](const rosbag::MessageInstance &mi) {
    r.read(mi, &js);
    const ros::Time t = js.header.stamp;
    // composed only for an error: the message's place
    const auto where = [&] { return at_stamp(where_topic, t); };
    check_stamp(where_topic, t, s.stamps.empty() ? nullptr : &s.stamps.back());
    if (js.name.size() != js.position.size())
      fail(where(), std::to_string(js.name.size()) + " names but " +
                      std::to_string(js.position.size()) + " positions");
    if (js.name != names) {
      for (std::size_t i = 0; i < js.name.size(); i++)
        for (std::size_t k = i + 1; k < js.name.size(); k++)
          if (js.name[i] == js.name[k]) fail(where(), "joint name '" + js.name[i] + "' appears twice");
      names = js.name;
      index.assign(joints.size(), -1);
      for (std::size_t i = 0; i < names.size(); i++) {
        const auto j = std::find_if(joints.begin(), joints.end(),
                                    [&](const JointColumn &c) { return c.name == names[i]; });
        if (j == joints.end()) ignored.insert(names[i]);
        else index[j - joints.begin()] = static_cast<int>(i);
      }
    }
    if (s.stamps.empty()) {
      s.t0 = t;
      for (std::size_t j = 0; j < joints.size(); j++)
        if (!joints[j].follower || index[j] >= 0) {
          column[j] = static_cast<int>(s.used.size());
          s.used.push_back(static_cast<int>(j));
        }
      s.q.resize(s.used.size());
      s.qd.resize(s.used.size());
      for (std::size_t u = 0; u < s.used.size(); u++) {
        s.q[u].reserve(messages);
        s.qd[u].reserve(messages);
      }
    }
    s.stamps.push_back(t);
    rows++;
    for (std::size_t j = 0; j < joints.size(); j++) {
      if (index[j] >= 0) seen[j] = 1;
      if (index[j] < 0 && column[j] >= 0 && !missing[j]) {
        missing[j] = 1;
        missing_at[j] = t;
        broken = true;
      }
    }
    if (broken) return;
    const bool has_qd = js.velocity.size() == js.name.size();
    velocity_rows += has_qd;
    for (std::size_t u = 0; u < s.used.size(); u++) {
      const int j = s.used[u], i = index[j];
      const double x = js.position[i];
      if (!std::isfinite(x))
        fail(where(), "position of joint '" + joints[j].name + "' is " + std::to_string(x));
      s.q[u].push_back(x);
      if (!has_qd) continue;
      const double xd = js.velocity[i];
      if (!std::isfinite(xd))
        fail(where(), "velocity of joint '" + joints[j].name + "' is " + std::to_string(xd));
      s.qd[u].push_back(xd);
    }
  });
  for (std::size_t j = 0; j < joints.size(); j++) {
    if (!missing[j]) continue;
    if (!seen[j])
      fail(where_topic, "moving joint '" + joints[j].name + "' of the model is in none of the " +
                            std::to_string(rows) + " messages (every moving joint " +
                            (joints[j].follower ? "named in the first message" : "that follows no other (<mimic>)") +
                            " needs a position in every message)");
    fail(at_stamp(where_topic, missing_at[j]),
         "moving joint '" + joints[j].name + "' is missing from this message (it is in others: " +
             "every message must name every moving joint)");
  }
  if (!ignored.empty()) {
    std::string list;
    for (const std::string &n : ignored) list += (list.empty() ? "" : ", ") + n;
    warn(where_topic + ": ignoring names that are not moving joints of the model: " + list);
  }
  s.have_qd = velocity_rows == rows;
  if (!s.have_qd && velocity_rows > 0)
    warn(where_topic + ": only " + std::to_string(velocity_rows) + " of " + std::to_string(rows) +
         " messages carry velocities: all velocities are differentiated from the positions "
         "instead");
  if (!s.have_qd)
    for (auto &c : s.qd) c.clear();
  return s;
}

// The bag's /tf and /tf_static in a tf2 buffer that keeps all of it.
class BagTf {
 public:
  BagTf(Reader &r) {
    std::vector<geometry_msgs::TransformStamped> dynamic, statics;
    ros::Time lo = ros::TIME_MAX, hi = ros::TIME_MIN;
    for (const char *topic : {"/tf", "/tf_static"}) {
      std::unique_ptr<rosbag::View> v = r.view<tf2_msgs::TFMessage>(topic, false);
      tf2_msgs::TFMessage msg;
      for_each(r, *v, topic, [&](const rosbag::MessageInstance &mi) {
        r.read(mi, &msg);
        for (const geometry_msgs::TransformStamped &t : msg.transforms) {
          (topic[3] == '_' ? statics : dynamic).push_back(t);
          lo = std::min(lo, t.header.stamp);
          hi = std::max(hi, t.header.stamp);
        }
      });
    }
    // every transform kept: the whole span, plus a margin
    const double span = dynamic.empty() ? 0.0 : seconds(hi, lo);
    buffer_.reset(new tf2::BufferCore(ros::Duration(std::min(span + 1.0, 2e9))));
    for (const auto &t : statics) buffer_->setTransform(t, "bag", true);
    for (const auto &t : dynamic) buffer_->setTransform(t, "bag", false);
    static_only_ = dynamic.empty();
  }

  // Pose of frame in target at t: p and the quaternion x y z w as tf2 has
  // it; or false with tf2's reason (a non-finite transform too).
  bool pose_quat(const std::string &target, const std::string &frame, const ros::Time &t,
                 double p[3], double quat[4], std::string *why) {
    geometry_msgs::TransformStamped T;
    try {
      T = buffer_->lookupTransform(target, frame, t);
    } catch (const tf2::TransformException &e) {
      *why = e.what();
      return false;
    }
    const auto &q = T.transform.rotation;
    const auto &x = T.transform.translation;
    const double v[7] = {x.x, x.y, x.z, q.x, q.y, q.z, q.w};
    for (double c : v)
      if (!std::isfinite(c)) return *why = "the transform is not finite", false;
    std::copy(v, v + 3, p);
    std::copy(v + 3, v + 7, quat);
    return true;
  }

  // The same as R (row-major, frame axes in target) and p.
  bool pose(const std::string &target, const std::string &frame, const ros::Time &t, double R[9],
            double p[3], std::string *why) {
    // static transforms alone: the same pose at every stamp, looked up once
    if (static_only_ && frame == cached_frame_ && target == cached_target_) {
      std::copy(cached_, cached_ + 9, R);
      std::copy(cached_ + 9, cached_ + 12, p);
      return true;
    }
    double quat[4];
    if (!pose_quat(target, frame, t, p, quat, why)) return false;
    const tf2::Matrix3x3 M(tf2::Quaternion(quat[0], quat[1], quat[2], quat[3]));
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) R[3 * i + j] = M[i][j];
    cached_frame_ = frame;
    cached_target_ = target;
    std::copy(R, R + 9, cached_);
    std::copy(p, p + 3, cached_ + 9);
    return true;
  }

 private:
  std::unique_ptr<tf2::BufferCore> buffer_;
  bool static_only_ = false;
  std::string cached_frame_, cached_target_;  // the last lookup, and its R, p
  double cached_[12];
};

// The raw positions in model coordinates at a time inside the joint
// states' span, linearly interpolated (times increasing from call to call).
class PositionsAt {
 public:
  PositionsAt(const jk_model &m, const std::vector<JointColumn> &joints, const States &s)
      : m_(m), joints_(joints), s_(s), q_(m.nq, 0.0) {
    jk_model_neutral(&m, q_.data());
    time_.reserve(s.stamps.size());
    for (const ros::Time &t : s.stamps) time_.push_back(seconds(t, s.t0));
  }
  bool inside(double t) const { return t >= time_.front() && t <= time_.back(); }
  const double *at(double t) {
    const std::size_t n = time_.size();
    while (seg_ + 2 < n && time_[seg_ + 1] < t) seg_++;
    const std::size_t b = std::min(seg_ + 1, n - 1);
    const double w = b == seg_ ? 0.0 : (t - time_[seg_]) / (time_[b] - time_[seg_]);
    for (std::size_t u = 0; u < s_.used.size(); u++) {
      const JointColumn &j = joints_[s_.used[u]];
      if (j.follower) continue;  // computed from the master below
      const std::vector<double> &x = s_.q[u];
      q_[m_.body_qadr[j.body]] = (1 - w) * x[seg_] + w * x[b];
    }
    // a moving base's pose (the root's coordinates come first): the
    // quaternion's chord, which jk_kinematics normalises
    for (std::size_t c = 0; c < s_.base.size(); c++)
      q_[c] = (1 - w) * s_.base[c][seg_] + w * s_.base[c][b];
    jk_mimic_q(&m_, q_.data());
    return q_.data();
  }

 private:
  const jk_model &m_;
  const std::vector<JointColumn> &joints_;
  const States &s_;
  std::vector<double> q_, time_;
  std::size_t seg_ = 0;
};

// Messages about table t's rows name the topic and the row's stamp.
void locate_rows(csv::Table *t, const std::vector<ros::Time> &stamps) {
  auto shared = std::make_shared<std::vector<ros::Time>>(stamps);
  const std::string where_topic = t->file;
  t->row_where = [shared, where_topic](std::size_t row) { return at_stamp(where_topic, shared->at(row)); };
}

// target: the analysis' world frame in tf (the root link of a fixed base,
// world_frame for a moving one).
csv::Table read_wrench(Reader &r, const jk_model &m, const WrenchTopic &w, const States &s,
                       PositionsAt *positions, std::unique_ptr<BagTf> *tf,
                       const std::string &target,
                       const std::function<void(const std::string &)> &warn) {
  const std::string where_topic = r.path() + ": " + w.topic;
  const int link = jk_model_link(&m, w.link.c_str());
  if (link < 0) fail(where_topic, "link '" + w.link + "' (the link the wrench acts on) is not a link of the model");
  std::unique_ptr<rosbag::View> v = r.view<geometry_msgs::WrenchStamped>(w.topic, true);
  std::unique_ptr<jk_data, void (*)(jk_data *)> d(jk_data_create(&m), jk_data_destroy);
  if (!d) throw std::bad_alloc();
  csv::Table t;
  t.file = where_topic;
  t.names.push_back("time");
  for (const char *c : {"fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz"})
    t.names.push_back(std::string(c) + ":" + w.link);
  t.columns.resize(t.names.size());
  for (std::vector<double> &c : t.columns) c.reserve(v->size());
  std::vector<ros::Time> stamps;
  stamps.reserve(v->size());
  geometry_msgs::WrenchStamped msg;
  std::string frame;  // the frame last resolved, and its link (-1: tf)
  int frame_link = -1;
  std::size_t dropped = 0;
  const ros::Time *prev = nullptr;
  ros::Time last;
  for_each(r, *v, w.topic, [&](const rosbag::MessageInstance &mi) {
    r.read(mi, &msg);
    const ros::Time st = msg.header.stamp;
    const auto where = [&] { return at_stamp(where_topic, st); };
    check_stamp(where_topic, st, prev);
    last = st;
    prev = &last;
    double raw[6];
    wrench_from_msg(msg.wrench, raw);
    static const char *const kField[6] = {"torque.x", "torque.y", "torque.z",
                                          "force.x",  "force.y",  "force.z"};
    for (int c = 0; c < 6; c++)
      if (!std::isfinite(raw[c]))
        fail(where(), std::string("wrench.") + kField[c] + " is " + std::to_string(raw[c]));
    if (msg.header.frame_id.empty())
      fail(where(), "header.frame_id is empty (it names the frame the wrench is expressed in and "
                  "about whose origin)");
    if (msg.header.frame_id != frame) {
      frame = msg.header.frame_id;
      frame_link = jk_model_link(&m, frame.c_str());
    }
    const double time = seconds(st, s.t0);
    double R[9], p[3], world[6];
    if (frame_link >= 0) {
      if (!positions->inside(time)) {
        dropped++;
        return;
      }
      if (jk_kinematics(&m, d.get(), positions->at(time)) != JK_OK)
        fail(where(), std::string("kinematics: ") + d->error);
      jk_link_pose(&m, d.get(), frame_link, R, p);
    } else {
      if (!*tf) tf->reset(new BagTf(r));
      std::string why;
      if (!(*tf)->pose(target, frame, st, R, p, &why))
        fail(where(), "frame_id '" + frame + "' is neither a link of the model nor in the bag's tf "
                    "(/tf, /tf_static) relative to " +
                        (m.body_link[0] < 0 ? "world_frame '" : "the root link '") + target +
                        "' at this stamp: " + why);
    }
    jk_wrench_to_parent(R, p, raw, world);
    const double row[10] = {time, world[3], world[4], world[5], 0, 0, 0,
                            world[0], world[1], world[2]};
    for (int c = 0; c < 10; c++) t.columns[c].push_back(row[c]);
    stamps.push_back(st);
  });
  if (dropped > 0)
    warn(where_topic + ": " + std::to_string(dropped) + " of " + std::to_string(v->size()) +
         " messages lie outside the joint states' time span and are not used (their frame is "
         "a link, placed by the joint positions at their stamp)");
  locate_rows(&t, stamps);
  return t;
}

// A moving base: the root joint's coordinates at every joint state's stamp,
// from the pose of its child link in world_frame, looked up as the node's
// moving base does (the exact stamp, tf2 interpolating between its samples,
// never extrapolating), into s->base. world_frame is the frame of the root
// joint's parent: the joint's origin in it is taken out (the floating joint
// that --world-frame adds has none). A floating joint gives x y z qx qy qz
// qw, quaternions made sign-continuous here only so that PositionsAt can
// interpolate them (the analysis checks and normalises them as CSV input);
// a planar one x y theta, theta unwrapped, the pose's out-of-plane part
// ignored with a warning when it exceeds 1e-6 (m, rad).
void read_base_pose(BagTf &tf, const jk_model &m, const std::string &world_frame,
                    const std::string &where_topic, States *s,
                    const std::function<void(const std::string &)> &warn) {
  const std::string root = m.link_name[m.body_link[1]];
  const bool planar = m.body_jnttype[1] == JK_JOINT_PLANAR;
  const double *R0 = m.body_rot + 9, *p0 = m.body_pos + 3;
  static const double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const bool at_origin = std::equal(R0, R0 + 9, kIdentity) && p0[0] == 0 && p0[1] == 0 && p0[2] == 0;
  const tf2::Transform origin_inverse =
      tf2::Transform(tf2::Matrix3x3(R0[0], R0[1], R0[2], R0[3], R0[4], R0[5], R0[6], R0[7], R0[8]),
                     tf2::Vector3(p0[0], p0[1], p0[2]))
          .inverse();
  const tf2::Vector3 u1(m.body_plane[6], m.body_plane[7], m.body_plane[8]),
      u2(m.body_plane[9], m.body_plane[10], m.body_plane[11]),
      axis(m.body_axis[3], m.body_axis[4], m.body_axis[5]);
  s->base.assign(planar ? 3 : 7, std::vector<double>(s->stamps.size()));
  // world_frame's own floating joint has no link above it; a URDF's root joint does
  const std::string frame_name =
      m.body_link[0] < 0 ? "world_frame '" + world_frame + "'"
                         : "'" + world_frame + "' (the URDF's root link, above joint '" +
                               m.body_jntname[1] + "')";
  double prev[4] = {0, 0, 0, 1}, off_plane = 0, tilt = 0;
  for (std::size_t row = 0; row < s->stamps.size(); row++) {
    double x[7];
    std::string why;
    if (!tf.pose_quat(world_frame, root, s->stamps[row], x, x + 3, &why))
      fail(at_stamp(where_topic, s->stamps[row]),
           "no base pose: the bag's tf (/tf, /tf_static) has no transform of the root link '" +
               root + "' in " + frame_name + " at this stamp: " + why);
    // as a transform only where needed: the floating joint world_frame
    // adds has no origin, and its x is used as it is
    tf2::Transform T;
    if (!at_origin || planar) {
      T.setRotation(tf2::Quaternion(x[3], x[4], x[5], x[6]));
      T.setOrigin(tf2::Vector3(x[0], x[1], x[2]));
    }
    if (!at_origin) {
      T = origin_inverse * T;
      const tf2::Quaternion u = T.getRotation();
      const tf2::Vector3 &o = T.getOrigin();
      const double y[7] = {o.x(), o.y(), o.z(), u.x(), u.y(), u.z(), u.w()};
      std::copy(y, y + 7, x);
    }
    if (planar) {
      const tf2::Vector3 p = T.getOrigin(), r1 = T.getBasis() * u1;
      double theta = std::atan2(r1.dot(u2), r1.dot(u1));
      if (row > 0) theta += 2 * M_PI * std::round((s->base[2][row - 1] - theta) / (2 * M_PI));
      const double v[3] = {p.dot(u1), p.dot(u2), theta};
      for (int c = 0; c < 3; c++) s->base[c][row] = v[c];
      off_plane = std::max(off_plane, std::fabs(p.dot(axis)));
      tilt = std::max(tilt, (T.getBasis() * axis - axis).length());
      continue;
    }
    const double dot = x[3] * prev[0] + x[4] * prev[1] + x[5] * prev[2] + x[6] * prev[3];
    for (int c = 0; c < 7; c++) s->base[c][row] = c >= 3 && dot < 0 ? -x[c] : x[c];
    for (int c = 0; c < 4; c++) prev[c] = s->base[3 + c][row];
  }
  if (off_plane > 1e-6 || tilt > 1e-6)
    warn(where_topic + ": the pose of the root link '" + root + "' in '" + world_frame +
         "' leaves the plane of the planar joint '" + m.body_jntname[1] + "' (up to " +
         std::to_string(off_plane) + " m along its axis, its axis tilted by up to " +
         std::to_string(tilt) + " rad): only its in-plane part (x, y, theta) is used");
}

// Recorders subscribe to each topic on its own, so the topics of a bag start
// and end a few ms apart: the joint states before the first sample (or
// after the last) of some wrench topic cannot be analysed (a wrench is
// interpolated, never extrapolated) and are dropped, with a warning naming
// the topic and the count. No common span at all is an error.
void trim_to_wrenches(Trial *trial, const std::function<void(const std::string &)> &warn) {
  csv::Table &t = trial->states;
  const std::vector<double> &time = t.columns[0];
  double lo = -INFINITY, hi = INFINITY;
  std::string lo_topic, hi_topic;
  for (const csv::Table &w : trial->wrenches) {
    if (w.columns[0].empty()) continue;  // no samples: the analysis says so
    if (w.columns[0].front() > lo) lo = w.columns[0].front(), lo_topic = w.file;
    if (w.columns[0].back() < hi) hi = w.columns[0].back(), hi_topic = w.file;
  }
  const std::size_t n = time.size();
  std::size_t first = 0, end = n;
  while (first < n && time[first] < lo) first++;
  while (end > first && time[end - 1] > hi) end--;
  if (first == 0 && end == n) return;
  if (first == end)
    fail(t.file, "no joint state lies within the time span of every wrench topic (" + lo_topic +
                     " starts after " + hi_topic + " ends, or all joint states are outside)");
  if (first > 0)
    warn(t.file + ": the first " + std::to_string(first) + " joint states (before the first sample of " +
         lo_topic + ") are not analysed: a wrench is interpolated, never extrapolated");
  if (end < n)
    warn(t.file + ": the last " + std::to_string(n - end) + " joint states (after the last sample of " +
         hi_topic + ") are not analysed: a wrench is interpolated, never extrapolated");
  for (std::vector<double> &c : t.columns) c = std::vector<double>(c.begin() + first, c.begin() + end);
  trial->stamps = std::vector<ros::Time>(trial->stamps.begin() + first, trial->stamps.begin() + end);
  locate_rows(&t, trial->stamps);
}

}  // namespace

Trial read_trial(const std::string &path, const jk_model &m, const std::string &joint_states,
                 const std::vector<WrenchTopic> &wrenches, const std::string &world_frame,
                 const std::function<void(const std::string &)> &warn) {
  Reader r(path);
  const std::vector<JointColumn> joints = model_joints(m);
  const std::string js_topic = global_topic(joint_states);
  States s = read_states(r, joints, js_topic, warn);
  std::unique_ptr<BagTf> tf;
  if (!world_frame.empty()) {
    tf.reset(new BagTf(r));
    read_base_pose(*tf, m, world_frame, path + ": " + js_topic, &s, warn);
  }
  Trial trial;
  trial.t0 = s.t0;
  trial.stamps = s.stamps;
  csv::Table &t = trial.states;
  t.file = path + ": " + js_topic;
  t.names.push_back("time");
  t.columns.emplace_back();
  t.columns[0].reserve(s.stamps.size());
  for (const ros::Time &st : s.stamps) t.columns[0].push_back(seconds(st, s.t0));
  for (std::size_t u = 0; u < s.used.size(); u++) {
    t.names.push_back("q:" + joints[s.used[u]].name);
    t.columns.push_back(s.q[u]);
  }
  if (s.have_qd)
    for (std::size_t u = 0; u < s.used.size(); u++) {
      t.names.push_back("qd:" + joints[s.used[u]].name);
      t.columns.push_back(s.qd[u]);
    }
  // the root's columns, as STATES.csv names them (m's root joint is one
  // find_root takes: the caller has checked it)
  const base::Root root = s.base.empty() ? base::Root() : base::find_root(m, path);
  for (std::size_t c = 0; c < s.base.size(); c++) {
    t.names.push_back("q:" + root.joint + ":" + root.q_suffix[c]);
    t.columns.push_back(s.base[c]);
  }
  locate_rows(&t, s.stamps);
  PositionsAt positions(m, joints, s);
  const std::string world = world_frame.empty() ? m.link_name[m.body_link[0]] : world_frame;
  for (const WrenchTopic &w : wrenches)
    trial.wrenches.push_back(
        read_wrench(r, m, {global_topic(w.topic), w.link}, s, &positions, &tf, world, warn));
  trim_to_wrenches(&trial, warn);
  return trial;
}

}  // namespace bag
}  // namespace jk
