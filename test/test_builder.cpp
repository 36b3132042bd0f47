// src/core/builder.c (and the error texts of errors.c): jk_builder_*, the
// model a list of link definitions becomes. Oracles: each bad link refused
// with its code and a message naming the link, joint or argument; the root
// rules; fixed joints welded into their parent body (mass, centre of mass and
// inertia by the parallel-axis theorem, computed by hand); the inertia
// checked per body after welding, never for the world body (refused when it
// breaks the mathematics, a warning when only physically impossible) and
// repaired on request (by hand); mimic definitions refused by the joints'
// names (cycles, unknown or fixed masters, a joint mimicking itself).
#include "jk_test_util.h"

#include <algorithm>
#include <functional>
#include <limits>

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

struct BuilderCase {
  const char *what;
  std::function<void(jk_link_def &)> spoil;  // applied to the second link
  int code;
  const char *mentions;
};

// A builder holding link "base" (the root); *arm is the second link's
// valid definition (revolute joint "elbow"), for the caller to spoil.
jk_builder *base_and_arm(jk_link_def *arm) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  EXPECT_EQ(jk_builder_add_link(b, &root), 0);
  *arm = jk_default_link_def();
  arm->name = "arm";
  arm->parent = 0;
  arm->joint_name = "elbow";
  arm->joint_type = JK_JOINT_REVOLUTE;
  arm->mass = 1;
  arm->inertia[0] = arm->inertia[1] = arm->inertia[2] = 0.1;
  return b;
}

TEST(Builder, RejectsEachBadLink) {
  const BuilderCase cases[] = {
      {"empty name", [](jk_link_def &d) { d.name = ""; }, JK_E_NAME, "empty name"},
      {"duplicate link", [](jk_link_def &d) { d.name = "base"; }, JK_E_NAME, "'base'"},
      {"duplicate joint", [](jk_link_def &d) { d.joint_name = "base_root"; }, JK_E_NAME, "'base_root'"},
      {"no joint name", [](jk_link_def &d) { d.joint_name = nullptr; }, JK_E_NAME, "'arm'"},
      {"second root", [](jk_link_def &d) { d.parent = -1; }, JK_E_TOPOLOGY, "second root"},
      {"parent later", [](jk_link_def &d) { d.parent = 5; }, JK_E_TOPOLOGY, "parent index 5"},
      {"bad type", [](jk_link_def &d) { d.joint_type = (jk_joint_type)42; }, JK_E_JOINT, "'elbow'"},
      {"NaN origin", [](jk_link_def &d) { d.joint_pos[1] = kNaN; }, JK_E_NONFINITE, "joint origin"},
      {"Inf mass", [](jk_link_def &d) { d.mass = kInf; }, JK_E_NONFINITE, "mass"},
      {"NaN inertia", [](jk_link_def &d) { d.inertia[4] = kNaN; }, JK_E_NONFINITE, "inertia"},
      {"NaN com", [](jk_link_def &d) { d.com[0] = kNaN; }, JK_E_NONFINITE, "centre of mass"},
      {"skewed rotation", [](jk_link_def &d) { d.joint_rot[1] = 0.1; }, JK_E_ROTATION, "'elbow'"},
      {"reflection", [](jk_link_def &d) { d.joint_rot[8] = -1; }, JK_E_ROTATION, "'elbow'"},
      {"zero axis", [](jk_link_def &d) { d.axis[0] = d.axis[1] = d.axis[2] = 0; }, JK_E_AXIS, "'elbow'"},
      {"negative mass", [](jk_link_def &d) { d.mass = -1; }, JK_E_MASS, "'arm'"},
  };
  for (const auto &c : cases) {
    jk_link_def d;
    jk_builder *b = base_and_arm(&d);
    c.spoil(d);
    EXPECT_EQ(jk_builder_add_link(b, &d), c.code) << c.what;
    EXPECT_NE(std::string(jk_builder_error(b)).find(c.mentions), std::string::npos)
        << c.what << ": " << jk_builder_error(b);
    EXPECT_STRNE(jk_strerror(c.code), "unknown error");
    jk_builder_destroy(b);
  }
}

// The inertia is checked per body after welding (jk_builder_finish), never
// for the world body: what breaks the mathematics is refused, what is only
// physically impossible is warned about, and repair_inertia repairs both.
struct BodyCase {
  const char *what;
  std::function<void(jk_link_def &)> spoil;  // applied to link "arm"
  bool refused;
  const char *mentions;  // in the error, or in the warnings ("" = none)
};

// base_and_arm with the arm spoiled, finished
jk_model *finish_arm(const std::function<void(jk_link_def &)> &spoil, int repair,
                     std::string *error, std::string *warnings) {
  jk_link_def d;
  jk_builder *b = base_and_arm(&d);
  jk_builder_set_repair_inertia(b, repair);
  spoil(d);
  EXPECT_EQ(jk_builder_add_link(b, &d), 1);
  jk_model *m = jk_builder_finish(b);
  *error = jk_builder_error(b);
  *warnings = jk_builder_warnings(b);
  jk_builder_destroy(b);
  return m;
}

TEST(Builder, ChecksEachBodyInertia) {
  const BodyCase cases[] = {
      {"negative inertia", [](jk_link_def &d) { d.inertia[0] = -0.1; }, true, "link 'arm'"},
      {"indefinite products", [](jk_link_def &d) { d.inertia[3] = 0.5; }, true, "positive semi-definite"},
      {"overflow", [](jk_link_def &d) { d.mass = 1e300; d.com[0] = 1e200; }, true, "overflows"},
      {"triangle", [](jk_link_def &d) { d.inertia[2] = 0.5; }, false, "triangle inequality"},
      {"valid", [](jk_link_def &) {}, false, ""},
  };
  for (const auto &c : cases) {
    std::string error, warnings;
    jk_model *m = finish_arm(c.spoil, 0, &error, &warnings);
    EXPECT_EQ(m == nullptr, c.refused) << c.what;
    const std::string &text = c.refused ? error : warnings;
    if (*c.mentions)
      EXPECT_NE(text.find(c.mentions), std::string::npos) << c.what << ": " << text;
    else
      EXPECT_EQ(text, "") << c.what;
    if (!c.refused) {
      EXPECT_NE(warnings.find(*c.mentions ? "'arm'" : ""), std::string::npos);
    }
    jk_model_destroy(m);
  }
  EXPECT_STRNE(jk_strerror(JK_E_INERTIA), "unknown error");
}

// repair_inertia: the rotational inertia about the com becomes trace / 3
// times the identity (here com = (0.2, 0, 0), mass 2: body inertia about the
// origin = mean 1 + 2 (|c|^2 1 - c c^T), by hand), and says so.
TEST(Builder, RepairsInertiaOnRequest) {
  struct Case {
    const char *what;
    double I[6];
    double mean;
  };
  const Case cases[] = {{"triangle", {0.1, 0.1, 0.5, 0, 0, 0}, 0.7 / 3},
                        {"negative", {-0.1, 0.1, 0.1, 0, 0, 0}, 0.1 / 3},
                        {"negative trace", {-0.3, 0.1, 0.1, 0, 0, 0}, 0.0}};
  for (const Case &c : cases) {
    std::string error, warnings;
    jk_model *m = finish_arm(
        [&](jk_link_def &d) {
          d.mass = 2;
          d.com[0] = 0.2;
          std::copy(c.I, c.I + 6, d.inertia);
        },
        1, &error, &warnings);
    ASSERT_NE(m, nullptr) << c.what << ": " << error;
    EXPECT_NE(warnings.find("repaired to"), std::string::npos) << c.what << ": " << warnings;
    EXPECT_NE(warnings.find("link 'arm'"), std::string::npos) << warnings;
    const double expect[6] = {c.mean, c.mean + 2 * 0.04, c.mean + 2 * 0.04, 0, 0, 0};
    for (int k = 0; k < 6; k++) EXPECT_NEAR(m->body_inertia[6 + k], expect[k], 1e-15) << c.what << k;
    jk_model_destroy(m);
  }
}

// Only the welded composite matters: a link that is impossible alone (a
// sensor's rounded-off numbers) welded into a heavy body passes, and so does
// a dummy inertia on the root link of a fixed base (body 0, the world),
// which is checked when that link moves (floating base).
TEST(Builder, ChecksCompositesNotLinks) {
  for (jk_joint_type base : {JK_JOINT_FIXED, JK_JOINT_FLOATING}) {
    jk_builder *b = jk_builder_create();
    jk_link_def root = jk_default_link_def();
    root.name = "base";
    root.joint_type = base;
    root.mass = 1e-6;  // principal moments 0, 3e-6, 0: breaks the triangle inequality
    root.inertia[1] = 3e-6;
    ASSERT_EQ(jk_builder_add_link(b, &root), 0);
    jk_link_def arm = jk_default_link_def();
    arm.name = "arm";
    arm.parent = 0;
    arm.joint_name = "elbow";
    arm.joint_type = JK_JOINT_REVOLUTE;
    arm.mass = 5;
    arm.inertia[0] = arm.inertia[1] = arm.inertia[2] = 0.1;
    ASSERT_EQ(jk_builder_add_link(b, &arm), 1);
    jk_link_def imu = jk_default_link_def();
    imu.name = "imu";
    imu.parent = 1;
    imu.joint_name = "imu_weld";
    imu.mass = 0.01;
    imu.inertia[0] = -1e-7;  // not positive semi-definite alone
    imu.joint_pos[0] = 0.1;
    ASSERT_EQ(jk_builder_add_link(b, &imu), 2);
    jk_model *m = jk_builder_finish(b);
    ASSERT_NE(m, nullptr) << jk_builder_error(b);
    const std::string w = jk_builder_warnings(b);
    if (base == JK_JOINT_FIXED) {
      EXPECT_EQ(w, "");
    } else {
      EXPECT_NE(w.find("link 'base'"), std::string::npos) << w;
      EXPECT_NE(w.find("triangle"), std::string::npos) << w;
      EXPECT_EQ(w.find("'arm'"), std::string::npos) << w;
    }
    jk_model_destroy(m);
    jk_builder_destroy(b);
  }
}

TEST(Builder, RootRules) {
  jk_builder *b = jk_builder_create();
  EXPECT_EQ(jk_builder_finish(b), nullptr);
  EXPECT_NE(std::string(jk_builder_error(b)).find("no links"), std::string::npos);
  jk_link_def d = jk_default_link_def();
  d.name = "base";
  d.parent = 2;
  EXPECT_EQ(jk_builder_add_link(b, &d), JK_E_TOPOLOGY);
  d.parent = -1;
  d.joint_type = JK_JOINT_REVOLUTE;
  EXPECT_EQ(jk_builder_add_link(b, &d), JK_E_JOINT);
  EXPECT_EQ(jk_builder_add_link(b, nullptr), JK_E_ARG);
  double g[3] = {0, kNaN, 0};
  EXPECT_EQ(jk_builder_set_gravity(b, g), JK_E_NONFINITE);
  jk_builder_destroy(b);
}

// A link welded by a fixed joint adds its mass and inertia to its parent
// body (parallel-axis theorem, computed here by hand) and stays a frame.
TEST(Builder, FixedJointWeldsMassIntoParent) {
  jk_builder *b = jk_builder_create();
  jk_link_def root = jk_default_link_def();
  root.name = "base";
  jk_builder_add_link(b, &root);
  jk_link_def a = jk_default_link_def();
  a.name = "arm";
  a.parent = 0;
  a.joint_name = "shoulder";
  a.joint_type = JK_JOINT_REVOLUTE;
  a.mass = 2;
  a.com[0] = 0.1;
  a.inertia[0] = a.inertia[1] = a.inertia[2] = 0.01;
  ASSERT_EQ(jk_builder_add_link(b, &a), 1);
  jk_link_def t = jk_default_link_def();
  t.name = "tool";
  t.parent = 1;
  t.joint_name = "tool_mount";
  t.joint_type = JK_JOINT_FIXED;
  t.joint_pos[1] = 0.3;
  // rotated 90 degrees about z
  double Rz[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  for (int k = 0; k < 9; k++) t.joint_rot[k] = Rz[k];
  t.mass = 1;
  t.com[0] = 0.2;  // in tool frame: (0, 0.3 + 0.2, 0) in arm frame
  t.inertia[0] = 0.02;
  t.inertia[1] = 0.03;
  t.inertia[2] = 0.04;
  ASSERT_EQ(jk_builder_add_link(b, &t), 2);
  jk_model *m = jk_builder_finish(b);
  ASSERT_NE(m, nullptr) << jk_builder_error(b);
  jk_builder_destroy(b);
  EXPECT_EQ(m->nbody, 2);
  EXPECT_EQ(m->nlink, 3);
  EXPECT_EQ(m->link_body[2], 1);
  EXPECT_DOUBLE_EQ(m->body_mass[1], 3);
  // mass * com: 2 (0.1, 0, 0) + 1 (0, 0.5, 0)
  EXPECT_NEAR(m->body_mcom[3], 0.2, 1e-15);
  EXPECT_NEAR(m->body_mcom[4], 0.5, 1e-15);
  // inertia about the arm origin: arm: Ic + m (|c|^2 1 - c c^T); tool: the
  // rotated central inertia diag(0.03, 0.02, 0.04) + 1 * S((0, 0.5, 0))
  const double *I = m->body_inertia + 6;
  EXPECT_NEAR(I[0], 0.01 + 0 + 0.03 + 0.25, 1e-14);
  EXPECT_NEAR(I[1], 0.01 + 2 * 0.01 + 0.02 + 0, 1e-14);
  EXPECT_NEAR(I[2], 0.01 + 2 * 0.01 + 0.04 + 0.25, 1e-14);
  EXPECT_NEAR(I[3], 0, 1e-14);
  // the tool frame sits at (0, 0.3, 0) rotated by Rz in the arm's body
  EXPECT_NEAR(m->link_pos[3 * 2 + 1], 0.3, 1e-15);
  EXPECT_NEAR(m->link_rot[9 * 2 + 1], -1, 1e-15);
  jk_model_destroy(m);
}

// A builder holding base -j1- a -j2- b -j3- c, j3 of type `last`, the others
// of type `type`.
jk_builder *chain3(jk_joint_type type, jk_joint_type last, const char *j3) {
  jk_builder *b = jk_builder_create();
  jk_link_def l = jk_default_link_def();
  l.name = "base";
  jk_builder_add_link(b, &l);
  const char *names[] = {"a", "b", "c"}, *joints[] = {"j1", "j2", j3};
  for (int i = 0; i < 3; i++) {
    l = jk_default_link_def();
    l.name = names[i];
    l.parent = i;
    l.joint_name = joints[i];
    l.joint_type = i == 2 ? last : type;
    l.mass = 1;
    l.inertia[0] = l.inertia[1] = l.inertia[2] = 0.1;
    EXPECT_GE(jk_builder_add_link(b, &l), 0) << jk_builder_error(b);
  }
  return b;
}

TEST(Builder, MimicErrorsNameTheJoints) {
  struct Case {
    const char *joint, *master;
    double mult;
    int code_at_set;  // JK_OK: the error comes from finish
    const char *mentions;
  };
  const Case cases[] = {
      {"j2", "nope", 1, JK_OK, "'nope' is not a joint"},
      {"j2", "weld", 1, JK_OK, "'weld' is a fixed joint"},
      {"j2", "j2", 1, JK_E_JOINT, "mimics itself"},
      {"j2", "j1", NAN, JK_E_NONFINITE, "not finite"},
      {"", "j1", 1, JK_E_NAME, "empty"},
  };
  for (const Case &c : cases) {
    jk_builder *b = chain3(JK_JOINT_REVOLUTE, JK_JOINT_FIXED, "weld");
    EXPECT_EQ(jk_builder_set_mimic(b, c.joint, c.master, c.mult, 0), c.code_at_set) << c.mentions;
    if (c.code_at_set == JK_OK) {
      EXPECT_EQ(jk_builder_finish(b), nullptr) << c.mentions;
    }
    EXPECT_NE(std::string(jk_builder_error(b)).find(c.mentions), std::string::npos)
        << c.mentions << ": " << jk_builder_error(b);
    jk_builder_destroy(b);
  }
  // a cycle, and a second definition for one joint
  jk_builder *b = chain3(JK_JOINT_PRISMATIC, JK_JOINT_PRISMATIC, "j3");
  ASSERT_EQ(jk_builder_set_mimic(b, "j1", "j2", 1, 0), JK_OK);
  ASSERT_EQ(jk_builder_set_mimic(b, "j2", "j3", 1, 0), JK_OK);
  ASSERT_EQ(jk_builder_set_mimic(b, "j3", "j1", 1, 0), JK_OK);
  EXPECT_EQ(jk_builder_set_mimic(b, "j3", "j2", 1, 0), JK_E_NAME);
  EXPECT_EQ(jk_builder_finish(b), nullptr);
  EXPECT_NE(std::string(jk_builder_error(b)).find("cycle"), std::string::npos) << jk_builder_error(b);
  jk_builder_destroy(b);
}

}  // namespace
