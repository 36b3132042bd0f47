// src/core/kinematics.c: jk_kinematics, jk_link_pose, jk_wrench_world,
// jk_wrench_link and the joint angles' jk_sincos. Oracles: glibc's sin and
// cos; a wrench stated in a link frame equals the same
// wrench stated in the world at the link's pose, on random trees with every
// joint type; joint axes a rounding away from a coordinate axis kept exactly
// (against Orocos KDL: every quantity of kdl_compare.h); bad inputs. (Every
// KDL comparison also checks jk_wrench_link against kdl_model's conversion:
// kdl_compare.cpp, random_wrenches.)
#include "jk_test_util.h"
#include "kdl_compare.h"
extern "C" {
#include "core.h"  // the internal jk_sincos
}

namespace {

// distance in units in the last place of want
double ulps(double got, double want) {
  double ulp = std::nextafter(std::fabs(want), INFINITY) - std::fabs(want);
  return std::fabs(got - want) / ulp;
}

// jk_sincos against glibc: random angles of a few turns and up to the
// 1e5 rad where the reduction hands over, angles within 1e-6 of multiples
// of pi/2 (where the reduction cancels most), and beyond 1e5, NaN and Inf,
// which go to libm itself. Within 3 ulp (measured 2: the rounding of the
// polynomials; glibc is itself within 1); every chunk length, because the
// vector loop and its remainder are different code.
TEST(Kinematics, SinCosWithinThreeUlpOfLibm) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int rep = 0; rep < 20000; rep++) {
    const int n = 1 + rep % 17;
    std::vector<double> x(n), s(n), c(n);
    for (int k = 0; k < n; k++) {
      const int kind = (rep + k) % 3;
      x[k] = kind == 0   ? 10.0 * u(rng)
             : kind == 1 ? 1e5 * u(rng)
                         : std::round(1000.0 * u(rng)) * (M_PI / 2) + 1e-6 * u(rng);
    }
    jk_sincos(x.data(), n, s.data(), c.data());
    for (int k = 0; k < n; k++) {
      worst = std::max({worst, ulps(s[k], std::sin(x[k])), ulps(c[k], std::cos(x[k]))});
      ASSERT_LE(ulps(s[k], std::sin(x[k])), 3.0) << x[k];
      ASSERT_LE(ulps(c[k], std::cos(x[k])), 3.0) << x[k];
    }
  }
  EXPECT_GT(worst, 0.0);  // not libm itself
  const double big[] = {1.00001e5, -3e7, 1e300, INFINITY, -INFINITY, NAN, 0.0, -0.0};
  double s[8], c[8];
  jk_sincos(big, 8, s, c);
  for (int k = 0; k < 3; k++) {
    EXPECT_EQ(s[k], std::sin(big[k])) << big[k];
    EXPECT_EQ(c[k], std::cos(big[k])) << big[k];
  }
  for (int k = 3; k < 6; k++) EXPECT_TRUE(std::isnan(s[k]) && std::isnan(c[k])) << big[k];
  EXPECT_EQ(s[6], 0.0);
  EXPECT_EQ(c[6], 1.0);
  EXPECT_EQ(s[7], 0.0);
  EXPECT_EQ(c[7], 1.0);
}

TEST(Kinematics, LinkAndWorldWrenchesAgree) {
  std::mt19937 rng(18);
  for (int trial = 0; trial < 50; trial++) {
    jkt::RandomCase c = jkt::make_case(rng, trial);
    ASSERT_EQ(jk_kinematics(c.m.get(), c.d.get(), c.q.data()), JK_OK);
    int link = std::uniform_int_distribution<int>(0, c.m->nlink - 1)(rng);
    int body = c.m->link_body[link];
    auto fl = jkt::random_vec(rng, 6, 10.0);
    double fb[6], R[9], p[3], fw[3], nw[3], fb2[6];
    ASSERT_EQ(jk_wrench_link(c.m.get(), link, fl.data(), fb), JK_OK);
    // the same wrench stated in the world: force and moment rotated, point
    // of application the link origin
    jk_link_pose(c.m.get(), c.d.get(), link, R, p);
    for (int i = 0; i < 3; i++) {
      nw[i] = R[3 * i] * fl[0] + R[3 * i + 1] * fl[1] + R[3 * i + 2] * fl[2];
      fw[i] = R[3 * i] * fl[3] + R[3 * i + 1] * fl[4] + R[3 * i + 2] * fl[5];
    }
    ASSERT_EQ(jk_wrench_world(c.m.get(), c.d.get(), body, fw, p, nw, fb2), JK_OK);
    for (int e = 0; e < 6; e++) EXPECT_NEAR(fb[e], fb2[e], 1e-12 * 100);
  }
}

// Axes a rounding away from a coordinate axis (an iCub hand has
// (-1.3e-8, -1.0000003, 0)): normalised, one component is exactly -1 while
// another is 1.3e-8. The core once took such an axis for -y and dropped the
// 1.3e-8, which moved efforts by ~3e-8 relative with rotational inertias
// large against m r^2; KDL keeps it.
TEST(KdlConvention, AxisJustOffACoordinateAxis) {
  namespace kdl = jkt::kdl;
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

TEST(Kinematics, RejectsBadInputs) {
  jkt::BadInputCase b;
  const jk_model *M = b.m.get();
  jk_data *D = b.d.get();
  // non-unit quaternion of the floating root
  auto bad_quat = b.q;
  bad_quat[3] += 0.5;
  b.expect(jk_kinematics(M, D, bad_quat.data()), JK_E_ARG, "quaternion");
  b.expect(jk_kinematics(M, D, nullptr), JK_E_ARG, "q is NULL");
  double wf[6] = {0};
  double f3[3] = {std::numeric_limits<double>::quiet_NaN(), 0, 0}, fb[6];
  EXPECT_EQ(jk_wrench_world(M, D, 1, f3, nullptr, nullptr, fb), JK_E_NONFINITE);
  EXPECT_EQ(jk_wrench_world(M, D, M->nbody, wf, nullptr, nullptr, fb), JK_E_ARG);
  EXPECT_EQ(jk_wrench_link(M, -1, wf, fb), JK_E_ARG);
}

}  // namespace
