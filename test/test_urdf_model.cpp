// The URDF adapter (src/adapter/urdf_model.cpp) on the bundled models and on
// small inline URDFs. Oracles: urdfdom's own view of the same file (counts,
// masses, tree), hand computations (parallel-axis theorem, rotated tensors)
// and elementary rotation matrices.
#include <gtest/gtest.h>

#include <array>
#include <clocale>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <urdf_parser/urdf_parser.h>

#include "joint_kinetics/urdf_model.h"

namespace {

// Rounding in rotations and sums of a few products of O(1) numbers.
constexpr double kTol = 1e-12;

std::string urdf_path(const std::string &name) {
  return std::string(JK_SOURCE_DIR) + "/urdf/" + name;
}

std::string robot(const std::string &body) {
  return "<?xml version=\"1.0\"?><robot name=\"t\">" + body + "</robot>";
}

// <inertial> with mass (kg), origin and the tensor I = {ixx, iyy, izz, ixy,
// ixz, iyz} (kg m^2, inertial frame).
std::string inertial(double mass, const char *xyz, const char *rpy, const std::array<double, 6> &I) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<inertial><origin xyz=\"%s\" rpy=\"%s\"/><mass value=\"%.17g\"/>"
                "<inertia ixx=\"%.17g\" iyy=\"%.17g\" izz=\"%.17g\" ixy=\"%.17g\" "
                "ixz=\"%.17g\" iyz=\"%.17g\"/></inertial>",
                xyz, rpy, mass, I[0], I[1], I[2], I[3], I[4], I[5]);
  return buf;
}

std::string joint(const std::string &name, const std::string &type, const std::string &parent,
                  const std::string &child, const std::string &extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + extra + "</joint>";
}

std::string link(const std::string &name, const std::string &inner = "") {
  return "<link name=\"" + name + "\">" + inner + "</link>";
}

// A valid one-joint model around a child link body and joint extras.
std::string one_joint(const std::string &child_inertial, const std::string &type = "revolute",
                      const std::string &extra = "<axis xyz=\"0 0 1\"/>") {
  return robot(link("base") + link("arm", child_inertial) +
               joint("j1", type, "base", "arm",
                     extra + (type == "revolute" || type == "prismatic"
                                  ? "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
                                  : "")));
}

const std::string kRodInertial = inertial(2, "0.3 0 0", "0 0 0", {0.015, 0.02, 0.03, 0, 0, 0});

// The error thrown by f, which must be a jk::UrdfError holding every needle.
void expect_error(const std::function<void()> &f, const std::vector<std::string> &needles) {
  try {
    f();
    ADD_FAILURE() << "no jk::UrdfError thrown";
  } catch (const jk::UrdfError &e) {
    const std::string msg = e.what();
    for (const std::string &n : needles)
      EXPECT_NE(msg.find(n), std::string::npos) << "\"" << n << "\" not in: " << msg;
  }
}

// R = Rz(yaw) Ry(pitch) Rx(roll), from the elementary rotations.
void rpy_matrix(double r, double p, double y, double R[9]) {
  const double X[9] = {1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r)};
  const double Y[9] = {std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p)};
  const double Z[9] = {std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1};
  double ZY[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      ZY[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) ZY[3 * i + j] += Z[3 * i + k] * Y[3 * k + j];
    }
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      R[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) R[3 * i + j] += ZY[3 * i + k] * X[3 * k + j];
    }
}

// ---------------------------------------------------------------- bundled

// Counts, total mass and tree shape of each bundled model against urdfdom's
// own parse of the same file.
TEST(UrdfModel, BundledModelsMatchUrdfdom) {
  const std::map<int, std::pair<int, int>> dims = {
      {urdf::Joint::REVOLUTE, {1, 1}}, {urdf::Joint::CONTINUOUS, {1, 1}},
      {urdf::Joint::PRISMATIC, {1, 1}}, {urdf::Joint::PLANAR, {3, 3}},
      {urdf::Joint::FLOATING, {7, 6}}, {urdf::Joint::FIXED, {0, 0}}};
  for (const char *file :
       {"two_link.urdf", "leg3.urdf", "arm7.urdf", "lower_limb.urdf", "humanoid30.urdf"}) {
    SCOPED_TRACE(file);
    const urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(urdf_path(file));
    ASSERT_TRUE(u) << "cannot parse " << urdf_path(file);
    const jk::ModelPtr m = jk::model_from_urdf_file(urdf_path(file));
    int nbody = 1, nq = 0, nv = 0;
    for (const auto &[name, j] : u->joints_) {
      if (j->type == urdf::Joint::FIXED) continue;
      nbody++;
      nq += dims.at(j->type).first;
      nv += dims.at(j->type).second;
      // each moving joint is a body whose parent body holds the URDF parent link
      const int b = jk_model_joint(m.get(), name.c_str());
      ASSERT_GT(b, 0) << name;
      EXPECT_LT(m->body_parent[b], b) << name;  // topological order
      EXPECT_EQ(m->body_parent[b],
                m->link_body[jk::link_index(*m, j->parent_link_name)])
          << name;
      EXPECT_EQ(m->link_body[jk::link_index(*m, j->child_link_name)], b) << name;
    }
    EXPECT_EQ(m->nbody, nbody);
    EXPECT_EQ(m->nq, nq);
    EXPECT_EQ(m->nv, nv);
    EXPECT_EQ(m->nlink, static_cast<int>(u->links_.size()));
    double mass = 0, model_mass = 0;
    for (const auto &[name, l] : u->links_)
      if (l->inertial) mass += l->inertial->mass;
    for (int b = 0; b < m->nbody; b++) model_mass += m->body_mass[b];
    EXPECT_NEAR(model_mass, mass, kTol * mass);
  }
}

TEST(UrdfModel, FloatingAndPlanarBase) {
  jk::UrdfOptions opts;
  opts.base_joint = "floating";
  jk::ModelPtr m = jk::model_from_urdf_file(urdf_path("two_link.urdf"), opts);
  EXPECT_EQ(m->nbody, 4);
  EXPECT_EQ(m->nq, 7 + 2);
  EXPECT_EQ(m->nv, 6 + 2);
  EXPECT_EQ(m->body_jnttype[1], JK_JOINT_FLOATING);
  EXPECT_STREQ(m->body_jntname[1], "base_root");
  EXPECT_EQ(m->link_body[jk::link_index(*m, "base")], 1);

  opts.base_joint = "planar";
  opts.planar_normal = {{0, 0, 2}};
  m = jk::model_from_urdf_file(urdf_path("two_link.urdf"), opts);
  EXPECT_EQ(m->nq, 3 + 2);
  EXPECT_EQ(m->nv, 3 + 2);
  EXPECT_EQ(m->body_jnttype[1], JK_JOINT_PLANAR);
  EXPECT_NEAR(m->body_axis[3 * 1 + 2], 1.0, kTol);  // normalised
  expect_error([&] { jk::joint_dof(*m, "base_root"); }, {"base_root", "3 velocity coordinates"});

  opts.base_joint = "wobbly";
  expect_error([&] { jk::model_from_urdf_file(urdf_path("two_link.urdf"), opts); },
               {"two_link.urdf", "wobbly", "fixed"});
}

// ---------------------------------------------------------------- mapping

TEST(UrdfModel, JointTypesAndCounts) {
  const std::string xml = robot(
      link("base") + link("a", kRodInertial) + link("b", kRodInertial) + link("c", kRodInertial) +
      link("d") + joint("rev", "revolute", "base", "a", "<axis xyz=\"0 0 2\"/><limit effort=\"1\" velocity=\"1\"/>") +
      joint("cont", "continuous", "a", "b", "<axis xyz=\"1 0 0\"/>") +
      joint("pri", "prismatic", "b", "c", "<axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") +
      joint("fix", "fixed", "c", "d"));
  const jk::ModelPtr m = jk::model_from_urdf_string(xml);
  EXPECT_EQ(m->nbody, 4);
  EXPECT_EQ(m->nq, 3);
  EXPECT_EQ(m->nv, 3);
  EXPECT_EQ(m->nlink, 5);
  const int rev = jk_model_joint(m.get(), "rev"), cont = jk_model_joint(m.get(), "cont"),
            pri = jk_model_joint(m.get(), "pri");
  EXPECT_EQ(m->body_jnttype[rev], JK_JOINT_REVOLUTE);
  EXPECT_EQ(m->body_jnttype[cont], JK_JOINT_REVOLUTE);
  EXPECT_EQ(m->body_jnttype[pri], JK_JOINT_PRISMATIC);
  EXPECT_EQ(jk_model_joint(m.get(), "fix"), -1);  // welded away
  EXPECT_NEAR(m->body_axis[3 * rev + 2], 1.0, kTol);
  EXPECT_NEAR(m->body_axis[3 * cont + 0], 1.0, kTol);
  EXPECT_NEAR(m->body_axis[3 * pri + 1], 1.0, kTol);
  // depth-first preorder along the chain
  EXPECT_EQ(rev, 1);
  EXPECT_EQ(cont, 2);
  EXPECT_EQ(pri, 3);
  EXPECT_EQ(m->link_body[jk::link_index(*m, "d")], pri);
}

TEST(UrdfModel, JointOriginIsFixedAxisRollPitchYaw) {
  const double r = 0.3, p = -0.5, y = 1.2;
  char origin[128];
  std::snprintf(origin, sizeof origin, "<origin xyz=\"0.1 -0.2 0.3\" rpy=\"%.17g %.17g %.17g\"/>", r,
                p, y);
  const jk::ModelPtr m =
      jk::model_from_urdf_string(one_joint(kRodInertial, "revolute", origin + std::string("<axis xyz=\"0 0 1\"/>")));
  double R[9];
  rpy_matrix(r, p, y, R);
  for (int k = 0; k < 9; k++) EXPECT_NEAR(m->body_rot[9 + k], R[k], kTol) << k;
  EXPECT_NEAR(m->body_pos[3 + 0], 0.1, kTol);
  EXPECT_NEAR(m->body_pos[3 + 1], -0.2, kTol);
  EXPECT_NEAR(m->body_pos[3 + 2], 0.3, kTol);
}

// A link's own inertia rotated by its <inertial> rpy: I_link = R I R^T, for
// 90 degree rotations whose effect is a permutation with signs, by hand.
TEST(UrdfModel, InertialRpyRotatesInertia) {
  struct Case {
    const char *rpy;
    double expect[6];  // xx yy zz xy xz yz, link axes
  };
  // inertial frame: ixx .01 iyy .02 izz .025 ixy .001
  const Case cases[] = {
      {"0 0 0", {0.01, 0.02, 0.025, 0.001, 0, 0}},
      // yaw 90: x_link = -y_in, y_link = x_in: xx<->yy, xy -> -xy
      {"0 0 1.5707963267948966", {0.02, 0.01, 0.025, -0.001, 0, 0}},
      // roll 90: y_link = -z_in, z_link = y_in: yy<->zz, xy -> xz
      {"1.5707963267948966 0 0", {0.01, 0.025, 0.02, 0, 0.001, 0}},
  };
  for (const Case &c : cases) {
    SCOPED_TRACE(c.rpy);
    const jk::ModelPtr m = jk::model_from_urdf_string(
        one_joint(inertial(1.5, "0 0 0", c.rpy, {0.01, 0.02, 0.025, 0.001, 0, 0})));
    for (int k = 0; k < 6; k++) EXPECT_NEAR(m->body_inertia[6 + k], c.expect[k], kTol) << k;
    EXPECT_NEAR(m->body_mass[1], 1.5, 0);
  }
}

// A fixed joint welds the child link into the parent body: mass, first
// moment and inertia about the body origin (parallel-axis theorem), by hand.
TEST(UrdfModel, FixedJointWeldsMassAndInertia) {
  const std::string xml = robot(
      link("base") + link("A", inertial(2, "0.3 0 0", "0 0 0", {0.015, 0.02, 0.03, 0, 0, 0})) +
      link("B", inertial(1, "0.1 0 0", "0 0 0", {0.004, 0.005, 0.006, 0, 0, 0})) +
      joint("j1", "continuous", "base", "A", "<axis xyz=\"0 0 1\"/>") +
      joint("weld", "fixed", "A", "B",
            "<origin xyz=\"0.1 0.2 0\" rpy=\"0 0 1.5707963267948966\"/>"));
  const jk::ModelPtr m = jk::model_from_urdf_string(xml);
  ASSERT_EQ(m->nbody, 2);
  // B's com in A: (0.1, 0.2, 0) + Rz(90) (0.1, 0, 0) = (0.1, 0.3, 0)
  EXPECT_NEAR(m->body_mass[1], 3.0, kTol);
  EXPECT_NEAR(m->body_mcom[3 + 0], 2 * 0.3 + 1 * 0.1, kTol);
  EXPECT_NEAR(m->body_mcom[3 + 1], 1 * 0.3, kTol);
  EXPECT_NEAR(m->body_mcom[3 + 2], 0.0, kTol);
  // A about its origin: diag(.015, .02, .03) + 2 diag(0, .09, .09)
  // B: Rz(90) swaps xx, yy: diag(.005, .004, .006); + 1 (|c|^2 1 - c c^T),
  //    c = (.1, .3, 0): xx .09, yy .01, zz .1, xy -.03
  const double expect[6] = {0.015 + 0.005 + 0.09, 0.2 + 0.004 + 0.01, 0.21 + 0.006 + 0.1,
                            -0.03, 0, 0};
  for (int k = 0; k < 6; k++) EXPECT_NEAR(m->body_inertia[6 + k], expect[k], kTol) << k;
  // B stays available as a frame of body 1
  const int b = jk::link_index(*m, "B");
  EXPECT_EQ(m->link_body[b], 1);
  EXPECT_NEAR(m->link_pos[3 * b + 0], 0.1, kTol);
  EXPECT_NEAR(m->link_pos[3 * b + 1], 0.2, kTol);
  EXPECT_NEAR(m->link_rot[9 * b + 1], -1.0, kTol);  // Rz(90) row 0: (0, -1, 0)
}

TEST(UrdfModel, LinkWithoutInertialIsMassless) {
  const jk::ModelPtr m = jk::model_from_urdf_string(one_joint(""));
  EXPECT_EQ(m->body_mass[1], 0.0);
  for (int k = 0; k < 6; k++) EXPECT_EQ(m->body_inertia[6 + k], 0.0);
}

// ---------------------------------------------------------------- errors

// <mimic>: the follower keeps its coordinate and follows its master with
// urdfdom's multiplier and offset (defaults 1 and 0).
TEST(UrdfModel, MimicJointFollowsItsMaster) {
  const std::string xml = robot(
      link("base") + link("a", kRodInertial) + link("b", kRodInertial) + link("c", kRodInertial) +
      joint("master", "continuous", "base", "a", "<axis xyz=\"0 0 1\"/>") +
      joint("follower", "continuous", "a", "b",
            "<axis xyz=\"0 0 1\"/><mimic joint=\"master\" multiplier=\"2\" offset=\"0.5\"/>") +
      joint("plain", "prismatic", "base", "c",
            "<axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
            "<mimic joint=\"master\"/>"));
  const jk::ModelPtr m = jk::model_from_urdf_string(xml);
  EXPECT_EQ(m->nv, 3);
  EXPECT_EQ(m->nmimic, 2);
  const int master = jk_model_joint(m.get(), "master"), follower = jk_model_joint(m.get(), "follower"),
            plain = jk_model_joint(m.get(), "plain");
  EXPECT_EQ(m->body_mimic[master], -1);
  EXPECT_EQ(m->body_mimic[follower], master);
  EXPECT_EQ(m->body_mimic_mult[follower], 2.0);
  EXPECT_EQ(m->body_mimic_offset[follower], 0.5);
  EXPECT_EQ(m->body_mimic[plain], master);
  EXPECT_EQ(m->body_mimic_mult[plain], 1.0);
  EXPECT_EQ(m->body_mimic_offset[plain], 0.0);
  // a master that is no moving joint
  expect_error([] {
    jk::model_from_urdf_string(robot(link("base") + link("a", kRodInertial) +
                                     joint("j", "continuous", "base", "a",
                                           "<axis xyz=\"0 0 1\"/><mimic joint=\"ghost\"/>")));
  }, {"'ghost'", "not a joint"});
}

// Every number urdfdom reads for links and joints, spoiled in every way a
// file can: the error names the link or joint, the element and attribute,
// and the value. Each must be refused, including the <inertial> values that
// urdfdom itself reports and then replaces by 0.
TEST(UrdfModel, EveryBadNumberIsRefusedAndNamed) {
  struct Site {
    const char *key;  // placeholder in the template
    const char *owner, *element_attr;
  };
  const Site sites[] = {
      {"IOX", "link 'arm'", "<origin xyz="},       {"IOR", "link 'arm'", "<origin rpy="},
      {"MASS", "link 'arm'", "<mass value="},      {"IXX", "link 'arm'", "<inertia ixx="},
      {"IZZ", "link 'arm'", "<inertia izz="},      {"IYZ", "link 'arm'", "<inertia iyz="},
      {"JOX", "joint 'j1'", "<origin xyz="},       {"JOR", "joint 'j1'", "<origin rpy="},
      {"AX", "joint 'j1'", "<axis xyz="},          {"LL", "joint 'j1'", "<limit lower="},
      {"LU", "joint 'j1'", "<limit upper="},       {"EF", "joint 'j1'", "<limit effort="},
      {"VEL", "joint 'j1'", "<limit velocity="},   {"DAMP", "joint 'j1'", "<dynamics damping="},
      {"FRIC", "joint 'j1'", "<dynamics friction="}, {"MULT", "joint 'j2'", "<mimic multiplier="},
      {"MOFF", "joint 'j2'", "<mimic offset="},    {"KV", "joint 'j1'", "<safety_controller k_velocity="},
      {"CAL", "joint 'j1'", "<calibration rising="}};
  const char *bad[] = {"nan", "NaN", "inf", "-inf", "1e999", "0x10", "0,5", "1.5.2", "abc"};
  const std::string tmpl =
      "<robot name='t'><link name='base'/><link name='arm'><inertial><origin xyz='IOX 0 0' "
      "rpy='IOR 0 0'/><mass value='MASS'/><inertia ixx='IXX' iyy='0.2' izz='IZZ' ixy='0' ixz='0' "
      "iyz='IYZ'/></inertial></link><link name='hand'/>"
      "<joint name='j1' type='revolute'><parent link='base'/><child link='arm'/><origin xyz='JOX 0 0' "
      "rpy='JOR 0 0'/><axis xyz='AX 0 1'/><limit lower='LL' upper='LU' effort='EF' velocity='VEL'/>"
      "<dynamics damping='DAMP' friction='FRIC'/><safety_controller k_velocity='KV' "
      "soft_lower_limit='0' soft_upper_limit='0' k_position='0'/><calibration rising='CAL'/></joint>"
      "<joint name='j2' type='revolute'><parent link='arm'/><child link='hand'/><axis xyz='0 0 1'/>"
      "<limit effort='1' velocity='1'/><mimic joint='j1' multiplier='MULT' offset='MOFF'/></joint>"
      "</robot>";
  const auto fill = [&](const std::string &key, const std::string &value) {
    std::string x = tmpl;
    for (const Site &s : sites) {
      const std::string v = key == s.key ? value : "0.1";
      for (size_t p; (p = x.find(s.key)) != std::string::npos;) x.replace(p, std::strlen(s.key), v);
    }
    return x;
  };
  EXPECT_NO_THROW(jk::model_from_urdf_string(fill("", "")));  // the template itself is good
  for (const Site &s : sites) {
    for (const char *b : bad) {
      SCOPED_TRACE(std::string(s.key) + " = '" + b + "'");
      expect_error([&] { jk::model_from_urdf_string(fill(s.key, b)); },
                   {"URDF", s.owner, s.element_attr, std::string("'") + b + "'"});
    }
    // empty: too few numbers (a vector) or no number at all
    SCOPED_TRACE(std::string(s.key) + " empty");
    expect_error([&] { jk::model_from_urdf_string(fill(s.key, "")); }, {"URDF", s.owner, s.element_attr});
  }
}

// A host program that set a decimal-comma locale (LC_NUMERIC de_DE) changes
// nothing: "0.5" is still read as 0.5, and "2,5" is still refused.
TEST(UrdfModel, NumbersIgnoreTheProcessLocale) {
  const jk::ModelPtr before = jk::model_from_urdf_file(urdf_path("leg3.urdf"));
  const char *old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr)
      << "locale de_DE.UTF-8 missing (scripts/deps.sh generates it)";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.1f", 0.5);
  EXPECT_STREQ(buf, "0,5");  // the locale is really in effect
  const jk::ModelPtr after = jk::model_from_urdf_file(urdf_path("leg3.urdf"));
  std::string xml = one_joint(kRodInertial);
  xml.replace(xml.find("value=\"2\""), 9, "value=\"2,5\"");
  expect_error([&] { jk::model_from_urdf_string(xml); }, {"link 'arm'", "<mass value=", "'2,5'"});
  std::setlocale(LC_ALL, saved.c_str());
  ASSERT_EQ(before->nbody, after->nbody);
  for (int i = 0; i < before->nbody; i++) {
    EXPECT_EQ(before->body_mass[i], after->body_mass[i]);
    for (int k = 0; k < 6; k++) EXPECT_EQ(before->body_inertia[6 * i + k], after->body_inertia[6 * i + k]);
    for (int k = 0; k < 3; k++) EXPECT_EQ(before->body_pos[3 * i + k], after->body_pos[3 * i + k]);
  }
}

TEST(UrdfModel, BuilderErrorsNameLinkAndJoint) {
  expect_error([] { jk::model_from_urdf_string(one_joint(inertial(-1, "0 0 0", "0 0 0", {1, 1, 1, 0, 0, 0}))); },
               {"joint 'j1'", "link 'arm'", "negative mass"});
  expect_error([] { jk::model_from_urdf_string(one_joint(inertial(1, "0 0 0", "0 0 0", {-1, 1, 1, 0, 0, 0}))); },
               {"link 'arm'", "positive semi-definite", "repair_inertia"});
  expect_error([] { jk::model_from_urdf_string(one_joint(kRodInertial, "revolute", "<axis xyz=\"0 0 0\"/>")); },
               {"joint 'j1'", "axis"});
}

// Physically impossible but well-defined (triangle inequality): a warning
// through UrdfOptions::warn naming the URDF and the link, and the model; the
// repair option says what it changed.
TEST(UrdfModel, ImpossibleInertiaWarnsOrIsRepaired) {
  const std::string xml = one_joint(inertial(1, "0 0 0", "0 0 0", {1, 1, 5, 0, 0, 0}));
  std::vector<std::string> warnings;
  jk::UrdfOptions opts;
  opts.warn = [&](const std::string &w) { warnings.push_back(w); };
  jk::ModelPtr m = jk::model_from_urdf_string(xml, opts);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("URDF 't'"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("link 'arm'"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("triangle inequality"), std::string::npos) << warnings[0];
  EXPECT_EQ(m->body_inertia[6 + 2], 5.0);  // kept as given
  warnings.clear();
  opts.repair_inertia = true;
  m = jk::model_from_urdf_string(xml, opts);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("repaired to 2.33333 2.33333 2.33333"), std::string::npos) << warnings[0];
  EXPECT_NEAR(m->body_inertia[6 + 2], 7.0 / 3, kTol);
  // a not positive semi-definite one is repaired too instead of refused
  warnings.clear();
  m = jk::model_from_urdf_string(one_joint(inertial(1, "0 0 0", "0 0 0", {-1, 1, 1, 0, 0, 0})), opts);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("not positive semi-definite"), std::string::npos) << warnings[0];
}

TEST(UrdfModel, ParseErrorsCarryUrdfdomMessage) {
  // unknown parent: urdfdom names the link and the joint
  expect_error([] {
    jk::model_from_urdf_string(robot(link("base") + link("arm") + joint("j1", "continuous", "ghost", "arm")));
  }, {"URDF", "ghost", "j1"});
  // unknown type string: urdfdom names the joint and the type
  expect_error([] { jk::model_from_urdf_string(one_joint(kRodInertial, "twisty", "")); },
               {"j1", "twisty"});
  expect_error([] { jk::model_from_urdf_string("this is not xml"); }, {"URDF"});
  expect_error([] { jk::model_from_urdf_file("/nonexistent/x.urdf"); },
               {"/nonexistent/x.urdf", "cannot open"});
}

// A ModelInterface built or edited in code can hold states the XML parser
// never produces.
TEST(UrdfModel, HandBuiltModelErrors) {
  urdf::ModelInterfaceSharedPtr u = urdf::parseURDF(one_joint(kRodInertial));
  ASSERT_TRUE(u);
  u->joints_.at("j1")->type = urdf::Joint::UNKNOWN;
  expect_error([&] { jk::model_from_urdf(*u); }, {"joint 'j1'", "unknown joint type"});
  u->joints_.at("j1")->type = urdf::Joint::REVOLUTE;
  u->joints_.at("j1")->parent_to_joint_origin_transform.rotation = urdf::Rotation(0, 0, 0, 0);
  expect_error([&] { jk::model_from_urdf(*u); }, {"joint 'j1'", "quaternion"});
  u->root_link_.reset();
  expect_error([&] { jk::model_from_urdf(*u); }, {"no root link"});
}

TEST(UrdfModel, NameLookups) {
  const std::string xml = robot(
      link("base") + link("a", kRodInertial) + link("b", kRodInertial) + link("tip") +
      joint("j1", "continuous", "base", "a", "<axis xyz=\"0 0 1\"/>") +
      joint("j2", "continuous", "a", "b", "<axis xyz=\"0 0 1\"/>") +
      joint("tip_joint", "fixed", "b", "tip"));
  const jk::ModelPtr m = jk::model_from_urdf_string(xml);
  EXPECT_EQ(jk::joint_dof(*m, "j1"), 0);
  EXPECT_EQ(jk::joint_dof(*m, "j2"), 1);
  EXPECT_EQ(jk::joint_dofs(*m, {"j2", "j1"}), (std::vector<int>{1, 0}));
  expect_error([&] { jk::joint_dof(*m, "tip_joint"); }, {"tip_joint", "fixed joints"});
  expect_error([&] { jk::joint_dofs(*m, {"j1", "nope"}); }, {"unknown joint 'nope'"});
  expect_error([&] { jk::joint_dof(*m, ""); }, {"unknown joint ''"});
  EXPECT_EQ(m->link_body[jk::link_index(*m, "tip")], jk_model_joint(m.get(), "j2"));
  expect_error([&] { jk::link_index(*m, "hand"); }, {"unknown link 'hand'"});
}

}  // namespace
