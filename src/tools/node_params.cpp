#include "node_params.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

namespace jk {
namespace {

// "FILE:LINE:COLUMN" of a node (yaml-cpp counts from 0).
std::string where(const std::string &path, const YAML::Mark &mark) {
  if (mark.line < 0) return path;
  return path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

[[noreturn]] void fail(const std::string &path, const YAML::Node &n, const std::string &what) {
  throw csv::Error(where(path, n.Mark()), what);
}

double number(const std::string &path, const YAML::Node &n, const std::string &key) {
  double x = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x))
    fail(path, n, key + ": must be a finite number");
  return x;
}

std::string text(const std::string &path, const YAML::Node &n, const std::string &key) {
  if (!n.IsScalar()) fail(path, n, key + ": must be a string");
  return n.Scalar();
}

// The node's live-only parameters and their defaults (config/kinetics.yaml).
struct LiveOnly {
  const char *key;
  const char *default_value;  // as the yaml scalar reads; nullptr: compare numbers
  double default_number;
};
const LiveOnly kLiveOnly[] = {
    {"sample_rate_hz", nullptr, 0.0},   {"wrench_max_age", nullptr, 0.05},
    {"stale_wrench", "skip", 0.0},      {"wrench_wait", nullptr, 0.0},
    {"watchdog_timeout", nullptr, 0.2}, {"publish_induced", "false", 0.0},
    {"marker_scale", nullptr, 0.01},    {"master_restart", "exit", 0.0},
    {"device_source", "none", 0.0},     {"device_joints", "[]", 0.0},
    {"device_max_age", nullptr, 0.0},
};

bool is_default(const LiveOnly &p, const YAML::Node &n) {
  // "[]": an empty list
  if (p.default_value && std::string(p.default_value) == "[]") return n.IsSequence() && n.size() == 0;
  if (!n.IsScalar()) return false;
  if (p.default_value) return n.Scalar() == p.default_value;
  double x = 0;
  return YAML::convert<double>::decode(n, x) && x == p.default_number;
}

}  // namespace

NodeParams read_node_params(const std::string &path,
                            const std::function<void(const std::string &)> &warn) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw csv::Error(path, "cannot open");
  } catch (const YAML::Exception &e) {
    throw csv::Error(where(path, e.mark), e.msg);
  }
  NodeParams p;
  if (root.IsNull()) return p;  // an empty file: nothing set
  if (!root.IsMap()) fail(path, root, "must be a map of the node's parameters (config/kinetics.yaml)");
  std::vector<std::string> live, unknown;
  for (const auto &kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node &v = kv.second;
    if (key == "external_wrenches") {
      if (!v.IsSequence() && !v.IsNull())
        fail(path, v, "external_wrenches: must be a list of {topic: ..., link: ...}");
      p.have_wrenches = true;
      for (std::size_t i = 0; i < v.size(); i++) {
        const YAML::Node e = v[i];
        const std::string at = "external_wrenches[" + std::to_string(i) + "]";
        if (!e.IsMap() || !e["topic"] || !e["link"])
          fail(path, e, at + ": must be {topic: STRING, link: STRING[, max_age: SECONDS]}");
        for (const auto &f : e) {
          const std::string field = f.first.as<std::string>();
          if (field == "max_age") {
            if (number(path, f.second, at + ".max_age") != 0.0) live.push_back(at + ".max_age");
          } else if (field != "topic" && field != "link") {
            fail(path, f.first, at + ": unknown field '" + field + "' (topic, link, max_age)");
          }
        }
        p.wrenches.push_back({text(path, e["topic"], at + ".topic"), text(path, e["link"], at + ".link")});
        if (p.wrenches.back().topic.empty()) fail(path, e["topic"], at + ".topic: empty");
      }
    } else if (key == "gravity") {
      if (!v.IsSequence() || v.size() != 3) fail(path, v, "gravity: must be [gx, gy, gz] (m/s^2)");
      for (int i = 0; i < 3; i++) p.gravity[i] = number(path, v[i], "gravity");
      p.have_gravity = true;
    } else if (key == "cutoff_hz") {
      p.cutoff_hz = number(path, v, key);
      if (p.cutoff_hz < 0) fail(path, v, "cutoff_hz: must be >= 0 (0: no filtering)");
      p.have_cutoff = true;
    } else if (key == "filter_order") {
      const double x = number(path, v, key);
      if (x != std::floor(x) || x < 1 || x > 16) fail(path, v, "filter_order: must be an integer 1..16");
      p.filter_order = static_cast<int>(x);
      p.have_filter_order = true;
    } else if (key == "mimic_tolerance") {
      p.mimic_tolerance = number(path, v, key);
      if (p.mimic_tolerance < 0) fail(path, v, "mimic_tolerance: must be >= 0");
      p.have_mimic_tolerance = true;
    } else if (key == "world_frame") {
      p.world_frame = text(path, v, key);
      p.have_world_frame = true;
    } else {
      const LiveOnly *l = nullptr;
      for (const LiveOnly &c : kLiveOnly)
        if (key == c.key) l = &c;
      if (!l) unknown.push_back(key);
      else if (!is_default(*l, v)) live.push_back(key);
    }
  }
  const auto list = [](const std::vector<std::string> &v) {
    std::string s;
    for (const std::string &x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (!live.empty())
    warn(path + ": ignored offline (they shape the node's live stream): " + list(live));
  if (!unknown.empty())
    warn(path + ": not parameters of joint_kinetics_node, ignored: " + list(unknown));
  return p;
}

}  // namespace jk
