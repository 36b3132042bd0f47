// URDF adapter: urdf::ModelInterface -> jk_model. See
// include/joint_kinetics/urdf_model.h for the mapping.
#include "joint_kinetics/urdf_model.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

namespace jk {
namespace {

struct BuilderDeleter {
  void operator()(jk_builder *b) const { jk_builder_destroy(b); }
};
using BuilderPtr = std::unique_ptr<jk_builder, BuilderDeleter>;

std::string quoted(const std::string &s) { return "'" + s + "'"; }

// Row-major rotation of a urdfdom quaternion (urdfdom stores rpy as one).
// URDF rpy is fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), and
// urdfdom's setFromRPY builds exactly that quaternion.
void rotation_matrix(const urdf::Rotation &r, const std::string &where,
                     double R[9]) {
  const double n = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
  if (!std::isfinite(n) || n == 0.0)
    throw UrdfError(where + ": rotation is not a valid quaternion");
  const double x = r.x / n, y = r.y / n, z = r.z / n, w = r.w / n;
  R[0] = 1 - 2 * (y * y + z * z);
  R[1] = 2 * (x * y - z * w);
  R[2] = 2 * (x * z + y * w);
  R[3] = 2 * (x * y + z * w);
  R[4] = 1 - 2 * (x * x + z * z);
  R[5] = 2 * (y * z - x * w);
  R[6] = 2 * (x * z - y * w);
  R[7] = 2 * (y * z + x * w);
  R[8] = 1 - 2 * (x * x + y * y);
}

// Mass, com and inertia (about the com, link axes) of a link's <inertial>.
void fill_inertial(const urdf::Link &link, jk_link_def &def) {
  if (!link.inertial) return;  // massless: the default def has zero mass
  const urdf::Inertial &in = *link.inertial;
  def.mass = in.mass;
  def.com[0] = in.origin.position.x;
  def.com[1] = in.origin.position.y;
  def.com[2] = in.origin.position.z;
  double R[9];
  rotation_matrix(in.origin.rotation, "link " + quoted(link.name) + ": <inertial> origin",
                  R);
  const double I[9] = {in.ixx, in.ixy, in.ixz,  //
                       in.ixy, in.iyy, in.iyz,  //
                       in.ixz, in.iyz, in.izz};
  // I_link = R I R^T: the tensor is given in the inertial frame
  double RI[9], IL[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      RI[3 * i + j] = R[3 * i] * I[j] + R[3 * i + 1] * I[3 + j] + R[3 * i + 2] * I[6 + j];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      IL[3 * i + j] = RI[3 * i] * R[3 * j] + RI[3 * i + 1] * R[3 * j + 1] +
                      RI[3 * i + 2] * R[3 * j + 2];
  // symmetrise against rounding: the builder checks the tensor as given
  def.inertia[0] = IL[0];
  def.inertia[1] = IL[4];
  def.inertia[2] = IL[8];
  def.inertia[3] = 0.5 * (IL[1] + IL[3]);
  def.inertia[4] = 0.5 * (IL[2] + IL[6]);
  def.inertia[5] = 0.5 * (IL[5] + IL[7]);
}

jk_joint_type joint_type(const urdf::Joint &j, const std::string &where) {
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return JK_JOINT_REVOLUTE;
    case urdf::Joint::PRISMATIC: return JK_JOINT_PRISMATIC;
    case urdf::Joint::FIXED: return JK_JOINT_FIXED;
    case urdf::Joint::FLOATING: return JK_JOINT_FLOATING;
    case urdf::Joint::PLANAR: return JK_JOINT_PLANAR;
    default: throw UrdfError(where + ": unknown joint type");
  }
}

jk_joint_type base_joint_type(const UrdfOptions &opts) {
  if (opts.base_joint == "fixed") return JK_JOINT_FIXED;
  if (opts.base_joint == "floating") return JK_JOINT_FLOATING;
  if (opts.base_joint == "planar") return JK_JOINT_PLANAR;
  throw UrdfError("base_joint " + quoted(opts.base_joint) +
                  " is not one of 'fixed', 'floating', 'planar'");
}

// "joint 'knee' (link 'shank')": how messages name a joint and its child.
std::string joint_where(const urdf::Joint &j) {
  return "joint " + quoted(j.name) + " (link " + quoted(j.child_link_name) + ")";
}

// Definition of a non-root link from the joint that attaches it.
jk_link_def child_def(const urdf::Joint &j, const urdf::Link &link, int parent,
                      const std::string &where) {
  if (j.mimic)
    throw UrdfError(where + ": mimic joints are not supported (following " +
                    quoted(j.mimic->joint_name) +
                    "): folding a mimic into its master would change the "
                    "generalized coordinates; remove <mimic> to treat the "
                    "joint as independent");
  jk_link_def def = jk_default_link_def();
  def.name = link.name.c_str();
  def.parent = parent;
  def.joint_name = j.name.c_str();
  def.joint_type = joint_type(j, where);
  const urdf::Pose &o = j.parent_to_joint_origin_transform;
  def.joint_pos[0] = o.position.x;
  def.joint_pos[1] = o.position.y;
  def.joint_pos[2] = o.position.z;
  rotation_matrix(o.rotation, where + ": <origin>", def.joint_rot);
  // fixed and floating joints have no axis (urdfdom leaves it zero)
  if (def.joint_type != JK_JOINT_FIXED && def.joint_type != JK_JOINT_FLOATING) {
    def.axis[0] = j.axis.x;
    def.axis[1] = j.axis.y;
    def.axis[2] = j.axis.z;
  }
  fill_inertial(link, def);
  return def;
}

// Link index in the builder, or throw with the builder's message.
int add_link(jk_builder *b, const jk_link_def &def, const std::string &where) {
  const int index = jk_builder_add_link(b, &def);
  if (index < 0) throw UrdfError(where + ": " + jk_builder_error(b));
  return index;
}

// Collects urdfdom's error messages during one parse (urdfdom reports through
// console_bridge and returns NULL); other levels go to the previous handler.
// console_bridge's handler is process-global: do not parse concurrently with
// other console_bridge users.
class ParseErrors : public console_bridge::OutputHandler {
 public:
  ParseErrors() : previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~ParseErrors() override { console_bridge::useOutputHandler(previous_); }
  ParseErrors(const ParseErrors &) = delete;
  ParseErrors &operator=(const ParseErrors &) = delete;

  void log(const std::string &text, console_bridge::LogLevel level,
           const char *filename, int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    } else if (previous_) {
      previous_->log(text, level, filename, line);
    }
  }
  const std::string &text() const { return text_; }

 private:
  console_bridge::OutputHandler *previous_;
  std::string text_;
};

// Parse or throw; `where` prefixes the message (file name or "URDF").
urdf::ModelInterfaceSharedPtr parse(const std::string &xml,
                                    const std::string &where) {
  ParseErrors errors;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception &e) {
    throw UrdfError(where + ": " + e.what());
  }
  if (!model)
    throw UrdfError(where + ": " +
                    (errors.text().empty() ? "urdfdom could not parse the URDF"
                                           : errors.text()));
  return model;
}

}  // namespace

ModelPtr model_from_urdf(const urdf::ModelInterface &urdf,
                         const UrdfOptions &opts) {
  const urdf::LinkConstSharedPtr root = urdf.getRoot();
  if (!root) throw UrdfError("URDF " + quoted(urdf.getName()) + " has no root link");
  BuilderPtr b(jk_builder_create());
  if (!b) throw UrdfError("out of memory creating the model builder");

  jk_link_def def = jk_default_link_def();
  def.name = root->name.c_str();
  def.parent = -1;
  def.joint_type = base_joint_type(opts);
  for (int k = 0; k < 3; k++) def.axis[k] = opts.planar_normal[k];
  fill_inertial(*root, def);
  const int root_index = add_link(b.get(), def, "root link " + quoted(root->name));

  // depth-first preorder, so parents come before children and every subtree
  // is contiguous; a link is added when popped. `seen` guards hand-built
  // models whose links form a cycle or share a child.
  struct Pending {
    urdf::JointConstSharedPtr joint;
    urdf::LinkConstSharedPtr link;
    int parent;
  };
  std::vector<Pending> stack;
  std::set<std::string> seen{root->name};
  const auto push_children = [&](const urdf::Link &link, int index) {
    // reversed, so that the first child is popped first
    for (auto it = link.child_joints.rbegin(); it != link.child_joints.rend(); ++it) {
      const urdf::LinkConstSharedPtr child = urdf.getLink((*it)->child_link_name);
      const std::string where = joint_where(**it);
      if (!child) throw UrdfError(where + ": unknown child link");
      if (!seen.insert(child->name).second)
        throw UrdfError(where + ": link is reached twice (the links do not form a tree)");
      stack.push_back({*it, child, index});
    }
  };
  push_children(*root, root_index);
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    const std::string where = joint_where(*p.joint);
    push_children(*p.link, add_link(b.get(), child_def(*p.joint, *p.link, p.parent, where), where));
  }

  jk_model *m = jk_builder_finish(b.get());
  if (!m) throw UrdfError("URDF " + quoted(urdf.getName()) + ": " + jk_builder_error(b.get()));
  return ModelPtr(m);
}

ModelPtr model_from_urdf_string(const std::string &xml, const UrdfOptions &opts) {
  return model_from_urdf(*parse(xml, "URDF"), opts);
}

ModelPtr model_from_urdf_file(const std::string &path, const UrdfOptions &opts) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path + ": cannot open file");
  std::ostringstream xml;
  xml << in.rdbuf();
  if (in.bad()) throw UrdfError(path + ": read error");
  const urdf::ModelInterfaceSharedPtr urdf = parse(xml.str(), path);
  try {
    return model_from_urdf(*urdf, opts);
  } catch (const UrdfError &e) {
    throw UrdfError(path + ": " + e.what());
  }
}

int joint_dof(const jk_model &m, const std::string &joint) {
  const int b = jk_model_joint(&m, joint.c_str());
  if (b <= 0)
    throw UrdfError("unknown joint " + quoted(joint) +
                    ": no moving joint has this name (fixed joints have no coordinate)");
  if (m.body_nv[b] != 1)
    throw UrdfError("joint " + quoted(joint) + " has " + std::to_string(m.body_nv[b]) +
                    " velocity coordinates, not one");
  return m.body_dofadr[b];
}

std::vector<int> joint_dofs(const jk_model &m, const std::vector<std::string> &joints) {
  std::vector<int> dofs;
  dofs.reserve(joints.size());
  for (const std::string &j : joints) dofs.push_back(joint_dof(m, j));
  return dofs;
}

int link_index(const jk_model &m, const std::string &link) {
  const int l = jk_model_link(&m, link.c_str());
  if (l < 0) throw UrdfError("unknown link " + quoted(link));
  return l;
}

}  // namespace jk
