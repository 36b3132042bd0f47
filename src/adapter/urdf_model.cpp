// URDF adapter: urdf::ModelInterface -> jk_model. See
// include/joint_kinetics/urdf_model.h for the mapping.
#include "joint_kinetics/urdf_model.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <utility>

#include <console_bridge/console.h>
#include <tinyxml2.h>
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
  const double q[4] = {r.x, r.y, r.z, r.w};
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!std::isfinite(n) || n == 0.0)
    throw UrdfError(where + ": rotation is not a valid quaternion");
  jk_quat_to_rot(R, q);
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
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      messages_.push_back(text);
    else if (previous_)
      previous_->log(text, level, filename, line);
  }
  const std::vector<std::string> &messages() const { return messages_; }

 private:
  console_bridge::OutputHandler *previous_;
  std::vector<std::string> messages_;
};

bool starts_with(const std::string &s, const char *prefix) {
  return s.compare(0, std::strlen(prefix), prefix) == 0;
}

// urdfdom 3.0.1 ignores what its link and top-level material parsers return:
// it logs an error and goes on. A bad <inertial> leaves the link's inertial
// zeroed, which changes the dynamics: an error. A bad <visual> or <collision>
// (each logged as its details, then "Could not parse visual element for
// Link [x]") or top-level <material> only loses geometry or colour, which no
// computation here uses: a warning. Splits urdfdom's errors so.
void split_parse_errors(const std::vector<std::string> &messages, std::string *errors,
                        std::vector<std::string> *warnings) {
  std::string pending;
  const auto append = [](std::string *to, const std::string &what) {
    if (!to->empty()) *to += "; ";
    *to += what;
  };
  bool pending_material_only = true;
  for (const std::string &m : messages) {
    append(&pending, m);
    pending_material_only &= starts_with(m, "Material") || starts_with(m, "Visual material");
    if (starts_with(m, "Could not parse visual element") ||
        starts_with(m, "Could not parse collision element")) {
      warnings->push_back(pending + " (ignored: geometry does not enter the dynamics)");
      pending.clear();
      pending_material_only = true;
    } else if (starts_with(m, "Could not parse")) {
      append(errors, pending);
      pending.clear();
      pending_material_only = true;
    }
  }
  if (pending.empty()) return;
  if (pending_material_only)
    warnings->push_back(pending + " (ignored: materials do not enter the dynamics)");
  else
    append(errors, pending);
}

// Every number of the elements that carry dynamics or joint data, checked
// before urdfdom sees the XML, so that a bad one is named exactly: its link
// or joint, element and attribute. std::from_chars reads the C locale's
// format whatever the process locale (a host that set LC_NUMERIC to a decimal
// comma changes nothing), and the whole token must be a finite number.
struct NumericAttrs {
  const char *element;
  std::vector<const char *> attrs;
  int components;  // numbers per attribute: 3 for xyz / rpy, else 1
};

void check_number_attrs(const tinyxml2::XMLElement &owner, const std::string &owner_where,
                        const char *element, const NumericAttrs &spec) {
  for (const tinyxml2::XMLElement *e = owner.FirstChildElement(element); e;
       e = e->NextSiblingElement(element))
    for (const char *attr : spec.attrs) {
      const char *value = e->Attribute(attr);
      if (!value) continue;
      const std::string where = owner_where + ": <" + element + " " + attr + "=\"" + value + "\">";
      std::vector<std::string> tokens;
      std::istringstream in{std::string(value)};
      for (std::string t; in >> t;) tokens.push_back(t);
      if (static_cast<int>(tokens.size()) != spec.components)
        throw UrdfError(where + ": " + std::to_string(tokens.size()) + " numbers, not " +
                        std::to_string(spec.components));
      for (const std::string &t : tokens) {
        // from_chars takes no '+' sign, which XML Schema's double allows
        const char *first = t.data() + (t.size() > 1 && t[0] == '+' && t[1] != '-' ? 1 : 0);
        double x = 0.0;
        const auto [end, ec] = std::from_chars(first, t.data() + t.size(), x);
        if (ec == std::errc::result_out_of_range)
          throw UrdfError(where + ": '" + t + "' overflows a double");
        if (ec != std::errc() || end != t.data() + t.size())
          throw UrdfError(where + ": '" + t + "' is not a number");
        if (!std::isfinite(x)) throw UrdfError(where + ": '" + t + "' is not finite");
      }
    }
}

void check_numbers(const std::string &xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) return;  // urdfdom says why
  const tinyxml2::XMLElement *robot = doc.FirstChildElement("robot");
  if (!robot) return;
  const NumericAttrs origin{"origin", {"xyz", "rpy"}, 3};
  for (const tinyxml2::XMLElement *l = robot->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link")) {
    const std::string where = "link " + quoted(l->Attribute("name") ? l->Attribute("name") : "");
    for (const tinyxml2::XMLElement *in = l->FirstChildElement("inertial"); in;
         in = in->NextSiblingElement("inertial")) {
      const std::string w = where + ": <inertial>";
      check_number_attrs(*in, w, "origin", origin);
      check_number_attrs(*in, w, "mass", {"mass", {"value"}, 1});
      check_number_attrs(*in, w, "inertia",
                         {"inertia", {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}, 1});
    }
  }
  const NumericAttrs joint_elements[] = {
      origin,
      {"axis", {"xyz"}, 3},
      {"limit", {"lower", "upper", "effort", "velocity"}, 1},
      {"dynamics", {"damping", "friction"}, 1},
      {"mimic", {"multiplier", "offset"}, 1},
      {"safety_controller", {"soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"}, 1},
      {"calibration", {"rising", "falling"}, 1}};
  for (const tinyxml2::XMLElement *j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const std::string where = "joint " + quoted(j->Attribute("name") ? j->Attribute("name") : "");
    for (const NumericAttrs &spec : joint_elements) check_number_attrs(*j, where, spec.element, spec);
  }
}

// Warnings go to opts.warn, else stderr.
void warn(const UrdfOptions &opts, const std::string &line) {
  if (opts.warn)
    opts.warn(line);
  else
    std::cerr << "joint_kinetics: warning: " << line << "\n";
}

// Parse or throw; `where` prefixes the message (file name or "URDF"). Every
// error urdfdom reports fails the parse (split_parse_errors), also where
// urdfdom itself returns a model.
urdf::ModelInterfaceSharedPtr parse(const std::string &xml, const std::string &where,
                                    const UrdfOptions &opts) {
  try {
    check_numbers(xml);
  } catch (const UrdfError &e) {
    throw UrdfError(where + ": " + e.what());
  }
  ParseErrors log;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception &e) {
    throw UrdfError(where + ": " + e.what());
  }
  std::string errors;
  std::vector<std::string> warnings;
  split_parse_errors(log.messages(), &errors, &warnings);
  if (!model && errors.empty())
    errors = warnings.empty() ? "urdfdom could not parse the URDF" : warnings.front();
  if (!model || !errors.empty()) throw UrdfError(where + ": " + errors);
  for (const std::string &w : warnings) warn(opts, where + ": " + w);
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

  for (const auto &[name, joint] : urdf.joints_) {
    if (!joint->mimic) continue;
    if (joint->type == urdf::Joint::FIXED) {  // nothing to follow with
      warn(opts, "URDF " + quoted(urdf.getName()) + ": " + joint_where(*joint) +
                     ": <mimic> on a fixed joint ignored");
      continue;
    }
    if (jk_builder_set_mimic(b.get(), name.c_str(), joint->mimic->joint_name.c_str(),
                             joint->mimic->multiplier, joint->mimic->offset) != JK_OK)
      throw UrdfError(joint_where(*joint) + ": " + jk_builder_error(b.get()));
  }
  jk_builder_set_repair_inertia(b.get(), opts.repair_inertia);

  jk_model *m = jk_builder_finish(b.get());
  if (!m) throw UrdfError("URDF " + quoted(urdf.getName()) + ": " + jk_builder_error(b.get()));
  ModelPtr model(m);
  std::istringstream warnings(jk_builder_warnings(b.get()));
  for (std::string line; std::getline(warnings, line);)
    warn(opts, "URDF " + quoted(urdf.getName()) + ": " + line);
  return model;
}

ModelPtr model_from_urdf_string(const std::string &xml, const UrdfOptions &opts) {
  return model_from_urdf(*parse(xml, "URDF", opts), opts);
}

ModelPtr model_from_urdf_file(const std::string &path, const UrdfOptions &opts) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path + ": cannot open file");
  std::ostringstream xml;
  xml << in.rdbuf();
  if (in.bad()) throw UrdfError(path + ": read error");
  const urdf::ModelInterfaceSharedPtr urdf = parse(xml.str(), path, opts);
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
