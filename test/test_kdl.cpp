// Orocos KDL as an independent oracle (the machinery: kdl_compare.h, with the
// tolerance): random URDF trees and chains, built by our adapter and by
// kdl_parser from the same XML, must give the same RNEA efforts
// (TreeIdSolver_RNE, with external wrenches), and for chains the same M, G, C
// (ChainDynParam) and forward dynamics (ChainFdSolver_RNE).
#include "kdl_compare.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <kdl/treeidsolver_recursive_newton_euler.hpp>

namespace {

namespace kdl = jkt::kdl;

class RandomTree : public ::testing::TestWithParam<int> {};

TEST_P(RandomTree, RneaMatchesTreeIdSolver) { kdl::check_random_tree(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Kdl, RandomTree, ::testing::Range(0, kdl::kTrees));

class RandomChain : public ::testing::TestWithParam<int> {};

TEST_P(RandomChain, MassGravityCoriolisForwardDynamicsMatchKdl) {
  kdl::check_random_chain(GetParam(), kdl::kAll);
}
INSTANTIATE_TEST_SUITE_P(Kdl, RandomChain, ::testing::Range(0, kdl::kChains));

// The bundled models (DESIGN.md "Models in urdf/"), at a few random states.
class BundledModel : public ::testing::TestWithParam<const char *> {};

TEST_P(BundledModel, MatchesKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/urdf/" + GetParam() + ".urdf", 77, kdl::kAll);
}
INSTANTIATE_TEST_SUITE_P(Kdl, BundledModel, ::testing::ValuesIn(kdl::kBundledModels));

// Models of the shapes real robot descriptions have (test/urdf/: mimic
// joints, dummy root inertia, welded sensor links); KDL ignores <mimic> and
// sees every joint, as our tree algorithms do.
class CategoryModel : public ::testing::TestWithParam<const char *> {};

TEST_P(CategoryModel, MatchesKdl) {
  kdl::check_model_file(std::string(JK_SOURCE_DIR) + "/test/urdf/" + GetParam() + ".urdf", 78, kdl::kAll);
}
INSTANTIATE_TEST_SUITE_P(Kdl, CategoryModel, ::testing::ValuesIn(kdl::kCategoryModels));

// Real robot descriptions, when JK_URDF_DIRS names folders of them
// (colon-separated; scripts/check_real_urdfs.sh): each loads or is refused
// with a message, and each that loads and that KDL can represent (no
// floating or planar joint) agrees with KDL at 5 random states. Skipped
// without the variable: those files are other people's and not bundled.
TEST(RealRobots, LoadOrAreRefusedAndMatchKdl) {
  const char *dirs = std::getenv("JK_URDF_DIRS");
  if (!dirs || !*dirs) GTEST_SKIP() << "JK_URDF_DIRS not set";
  std::vector<std::string> files;
  std::stringstream list(dirs);
  for (std::string dir; std::getline(list, dir, ':');) {
    const std::string cmd = "ls -1 '" + dir + "'/*.urdf 2>/dev/null";
    FILE *ls = popen(cmd.c_str(), "r");
    ASSERT_NE(ls, nullptr);
    char line[4096];
    while (std::fgets(line, sizeof line, ls)) {
      std::string f(line);
      f.erase(f.find_last_not_of("\n") + 1);
      files.push_back(f);
    }
    pclose(ls);
  }
  ASSERT_FALSE(files.empty()) << "no .urdf in " << dirs;
  int loaded = 0, refused = 0, compared = 0, mimic = 0;
  for (const std::string &f : files) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string xml = ss.str();
    jk::ModelPtr m;
    jk::UrdfOptions opts;
    opts.warn = [](const std::string &) {};
    try {
      m = jk::model_from_urdf_string(xml, opts);
    } catch (const jk::UrdfError &e) {
      refused++;
      std::printf("refused  %s: %s\n", f.c_str(), e.what());
      continue;
    }
    loaded++;
    mimic += m->nmimic > 0;
    bool multi = false;
    for (int b = 1; b < m->nbody; b++) multi |= m->body_nv[b] != 1;
    if (multi) {
      std::printf("loaded   %s: nv %d (floating/planar joint: KDL cannot represent it)\n", f.c_str(), m->nv);
      continue;
    }
    kdl::Case c;
    c.urdf = xml;
    c.label = f;
    c.model = std::move(m);
    for (int l = 0; l < c.model->nlink; l++) c.links.push_back(c.model->link_name[l]);
    c.data.reset(jk_data_create(c.model.get()));
    c.kdl.reset(new jk::KdlModel(c.model.get(), jk::kdl_tree_from_urdf_string(c.urdf)));
    kdl::Random r(79);
    for (int i = 0; i < 5; i++) kdl::check_tree(c, r);
    compared++;
    std::printf("compared %s: nv %d, %d mimic\n", f.c_str(), c.model->nv, c.model->nmimic);
  }
  std::printf("real robots: %zu files, %d loaded (%d with mimic joints), %d refused, %d compared with KDL\n",
              files.size(), loaded, mimic, refused, compared);
}

// Axes a rounding away from a coordinate axis (an iCub hand has
// (-1.3e-8, -1.0000003, 0)): normalised, one component is exactly -1 while
// another is 1.3e-8. The core once took such an axis for -y and dropped the
// 1.3e-8, which moved efforts by ~3e-8 relative with rotational inertias
// large against m r^2; KDL keeps it.
TEST(KdlConvention, AxisJustOffACoordinateAxis) {
  std::string body;
  const char *axes[] = {"-1.2968763121522752e-08 -1.0000002970337007 0.0",
                        "1.0000003237804127 -2.554693537237517e-07 6.571824259405435e-08",
                        "0 1e-9 1"};
  for (int i = 0; i < 3; i++) {
    const std::string l = "l" + std::to_string(i + 1), p = "l" + std::to_string(i);
    body += "<link name=\"" + l + "\"><inertial><origin xyz=\"0.012 0.006 -0.002\"/><mass value=\"0.01\"/>"
            "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
            "<joint name=\"j" + std::to_string(i + 1) + "\" type=\"continuous\"><parent link=\"" + p +
            "\"/><child link=\"" + l + "\"/><origin xyz=\"0.02 0.01 0\" rpy=\"0.3 0.1 0\"/><axis xyz=\"" +
            axes[i] + "\"/></joint>";
  }
  const std::string urdf = "<robot name=\"axes\"><link name=\"l0\"/>" + body + "</robot>";
  kdl::Case c;
  kdl::build_case(urdf, urdf, c);
  if (HasFatalFailure()) return;
  for (int b = 1; b < c.model->nbody; b++) EXPECT_EQ(c.model->body_axis_code[b], 0) << b;
  kdl::Random r(80);
  for (int i = 0; i < 5; i++) {
    kdl::check_tree(c, r);
    kdl::check_chain(c, r, i % 2);
  }
}

// The f_ext sign the whole comparison rests on, against a hand computation:
// one link on a z revolute joint at rest, no gravity, a force F along +y
// applied ON the link at x = r. It turns the link positively about z with
// moment r F, so the effort that holds it still is -r F.
TEST(KdlConvention, ExternalWrenchActsOnTheSegment) {
  const std::string urdf =
      "<robot name=\"one\"><link name=\"base\"/><link name=\"arm\"><inertial>"
      "<mass value=\"2\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link><joint name=\"j\" type=\"continuous\"><parent "
      "link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/></joint></robot>";
  const double r = 0.7, F = 3.0;
  KDL::Tree tree = jk::kdl_tree_from_urdf_string(urdf);
  KDL::TreeIdSolver_RNE solver(tree, KDL::Vector::Zero());
  KDL::JntArray zero(1), tau(1);
  KDL::WrenchMap f;
  f["arm"] = KDL::Wrench(KDL::Vector(0, F, 0), KDL::Vector(r, 0, 0) * KDL::Vector(0, F, 0));
  ASSERT_EQ(solver.CartToJnt(zero, zero, zero, f, tau), 0);
  EXPECT_NEAR(tau(0), -r * F, 1e-15);

  jk::ModelPtr m = jk::model_from_urdf_string(urdf);
  const double g0[3] = {0, 0, 0};
  ASSERT_EQ(jk_model_set_gravity(m.get(), g0), JK_OK);
  jk::DataPtr d(jk_data_create(m.get()));
  std::vector<double> fext(6 * m->nbody, 0.0), z(1, 0.0), t(1);
  fext[6 * 1 + 2] = r * F;  // [n; f] about the body origin
  fext[6 * 1 + 4] = F;
  ASSERT_EQ(jk_rnea(m.get(), d.get(), z.data(), z.data(), z.data(), fext.data(), t.data()),
            JK_OK);
  EXPECT_NEAR(t[0], -r * F, 1e-15);
}

}  // namespace
