// URDF adapter: urdfdom's urdf::ModelInterface -> jk_model (C++17, no ROS
// topics). Shared by the node, the offline tools and the tests.
//
// Mapping (URDF -> include/jk/model.h):
// - links are visited depth first from the root, so every parent is added to
//   the builder before its children; the root link is body 0 (the world) when
//   UrdfOptions::base_joint is "fixed", otherwise it is moved by a floating or
//   planar joint from the world;
// - joint <origin xyz rpy> -> joint_pos / joint_rot, with URDF's fixed-axis
//   roll-pitch-yaw R = Rz(yaw) Ry(pitch) Rx(roll);
// - revolute and continuous -> JK_JOINT_REVOLUTE (limits are not dynamics and
//   are ignored), prismatic, fixed, floating, planar (axis = plane normal);
// - <inertial>: origin xyz -> com, mass, and the inertia tensor given in the
//   inertial frame rotated into the link frame, I_link = R I R^T; a link
//   without <inertial> is massless;
// - fixed joints weld their child link into the parent body (done by the
//   core builder; the link stays available as a frame).
//
// - <mimic joint multiplier offset> -> jk_builder_set_mimic: the joint
//   follows its master; every joint keeps its coordinate in the model, and
//   the independent ones are the generalized coordinates (include/jk/model.h,
//   body_mimic);
// - the inertia is checked per body after welding, never for the fixed
//   world body (include/jk/model.h, jk_builder_finish);
// - every error urdfdom reports fails the parse, also where urdfdom itself
//   would return a model with the value zeroed (a bad <inertial> number).
#ifndef JOINT_KINETICS_URDF_MODEL_H
#define JOINT_KINETICS_URDF_MODEL_H

#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <urdf_model/model.h>

#include "jk/model.h"

namespace jk {

// Any problem turning a URDF into a model, or resolving a name in it. The
// message names the file, link or joint and says what is wrong.
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct UrdfOptions {
  // How the root link attaches to the world: "fixed" (the root link frame is
  // the world frame), "floating" (nq 7, nv 6) or "planar".
  std::string base_joint = "fixed";
  // Plane normal of a planar base, in the world frame (any length > 0).
  std::array<double, 3> planar_normal{{0.0, 0.0, 1.0}};
  // Replace an impossible body inertia (not positive semi-definite, or
  // breaking the triangle inequality) by the isotropic one of the same trace,
  // with a warning saying what changed (jk_builder_set_repair_inertia).
  bool repair_inertia = false;
  // Receives each warning (physically impossible inertia, repairs), naming
  // the URDF and the links. Empty: written to stderr.
  std::function<void(const std::string &)> warn;
};

struct ModelDeleter {
  void operator()(jk_model *m) const { jk_model_destroy(m); }
};
using ModelPtr = std::unique_ptr<jk_model, ModelDeleter>;
struct DataDeleter {
  void operator()(jk_data *d) const { jk_data_destroy(d); }
};
using DataPtr = std::unique_ptr<jk_data, DataDeleter>;

// Builds the model. Gravity is the core default (0, 0, -9.81) m/s^2 in the
// world frame; change it with jk_model_set_gravity. Throws UrdfError.
ModelPtr model_from_urdf(const urdf::ModelInterface &urdf,
                         const UrdfOptions &opts = UrdfOptions());
// Parses URDF XML first; a parse failure carries urdfdom's own message.
ModelPtr model_from_urdf_string(const std::string &xml,
                                const UrdfOptions &opts = UrdfOptions());
// Reads and parses a URDF file; messages start with the file name.
ModelPtr model_from_urdf_file(const std::string &path,
                              const UrdfOptions &opts = UrdfOptions());

// Setup-time name lookups (string compares), each throwing UrdfError that
// names the unknown name.
// Velocity coordinate index of a one-dof joint (revolute or prismatic).
// Fixed joints have no coordinate (they are welded away) and multi-dof joints
// have several; both are reported as errors.
int joint_dof(const jk_model &m, const std::string &joint);
// joint_dof for each name, in order.
std::vector<int> joint_dofs(const jk_model &m,
                            const std::vector<std::string> &joints);
// Link index (0 .. nlink-1) of a URDF link, welded links included.
int link_index(const jk_model &m, const std::string &link);

}  // namespace jk

#endif
