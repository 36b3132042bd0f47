// Shared by fuzz_messages and fuzz_events: the arm7 model, a sink that
// checks every output of a KineticsPipeline is finite and sized.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "kinetics_pipeline.h"

namespace jk_fuzz {

inline const std::vector<std::string> &arm_joints() {
  static const std::vector<std::string> j = {"shoulder_abduction", "shoulder_flexion",
                                             "shoulder_rotation",  "elbow_flexion",
                                             "forearm_pronation",  "wrist_flexion",
                                             "wrist_deviation"};
  return j;
}

// urdf/arm7.urdf read once; each pipeline gets its own model from it
inline jk::ModelPtr arm_model() {
  static const std::string xml = slurp(std::string(JK_SOURCE_DIR) + "/urdf/arm7.urdf");
  jk::UrdfOptions o;
  o.warn = [](const std::string &) {};
  return jk::model_from_urdf_string(xml, o);
}

inline bool finite(const std::vector<double> &v) { return all_finite(v); }
inline bool finite(const geometry_msgs::Wrench &w) {
  return std::isfinite(w.force.x) && std::isfinite(w.force.y) && std::isfinite(w.force.z) &&
         std::isfinite(w.torque.x) && std::isfinite(w.torque.y) && std::isfinite(w.torque.z);
}

// Every field of every output the sink receives is finite, of the joints'
// length; the stamps are not zero.
class CheckingSink : public jk::OutputSink {
 public:
  const jk::KineticsPipeline *p = nullptr;
  long n = 0;
  void on_output() override {
    n++;
    const size_t nj = p->joint_names().size();
    const sensor_msgs::JointState &e = p->efforts();
    JK_FUZZ_CHECK(e.name.size() == nj && e.effort.size() == nj, "efforts: %zu names, %zu efforts",
                  e.name.size(), e.effort.size());
    JK_FUZZ_CHECK(finite(e.position) && finite(e.velocity) && finite(e.effort), "efforts() not finite");
    JK_FUZZ_CHECK(p->powers().power.size() == nj && finite(p->powers().power), "powers() not finite");
    const joint_kinetics::JointKinetics &k = p->kinetics();
    for (const std::vector<double> *v :
         {&k.position, &k.velocity, &k.acceleration, &k.effort, &k.effort_inertial,
          &k.effort_velocity, &k.effort_gravity, &k.effort_external, &k.power}) {
      JK_FUZZ_CHECK(v->size() == nj, "kinetics(): a field of %zu for %zu joints", v->size(), nj);
      JK_FUZZ_CHECK(finite(*v), "kinetics() not finite");
    }
    for (const geometry_msgs::WrenchStamped &r : p->reactions())
      JK_FUZZ_CHECK(finite(r.wrench), "reactions() not finite (%s)", r.header.frame_id.c_str());
    JK_FUZZ_CHECK(finite(p->induced().acceleration), "induced() not finite");
    for (const visualization_msgs::Marker &m : p->markers().markers)
      for (const geometry_msgs::Point &pt : m.points)
        JK_FUZZ_CHECK(std::isfinite(pt.x) && std::isfinite(pt.y) && std::isfinite(pt.z),
                      "marker point not finite");
    JK_FUZZ_CHECK(!e.header.stamp.isZero(), "output stamped 0");
  }
};

}  // namespace jk_fuzz
