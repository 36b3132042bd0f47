// src/core/rotation.c: jk_quat_to_rot and jk_floating_rates. Oracle: the
// rigid-body motion of test/base_motion.h, whose rotation, body-frame
// velocity [omega; v] and its derivative are derived by hand there; the
// quaternion's own derivatives here by the chain rule on its closed form.
#include <gtest/gtest.h>

#include "base_motion.h"
#include "jk/model.h"

namespace {

// The motion's pose coordinates q = [p; u] and their first and second
// derivatives. u = qz(a) qx(b) = (ca sb, sa sb, sa cb, ca cb) with the half
// angles ca = cos(a/2), ...: each component a product f(a/2) g(b/2).
void pose_rates(const jkt::BaseMotion &bm, double s, double q[7], double dq[7], double ddq[7]) {
  const jkt::BaseMotion::State x = bm.at(s);
  for (int i = 0; i < 3; i++) q[i] = x.p[i], dq[i] = x.pd[i], ddq[i] = x.pdd[i];
  const double ha = 0.5 * (bm.a0 + bm.a1 * s + 0.5 * bm.a2 * s * s), dha = 0.5 * (bm.a1 + bm.a2 * s),
               ddha = 0.5 * bm.a2;
  const double hb = 0.5 * (bm.b0 + bm.b1 * s + 0.5 * bm.b2 * s * s), dhb = 0.5 * (bm.b1 + bm.b2 * s),
               ddhb = 0.5 * bm.b2;
  // value, first and second derivative of cos and sin of a half angle h(s)
  struct D {
    double v, d, dd;
  };
  const auto cosd = [](double h, double dh, double ddh) {
    return D{std::cos(h), -std::sin(h) * dh, -std::cos(h) * dh * dh - std::sin(h) * ddh};
  };
  const auto sind = [](double h, double dh, double ddh) {
    return D{std::sin(h), std::cos(h) * dh, -std::sin(h) * dh * dh + std::cos(h) * ddh};
  };
  const D ca = cosd(ha, dha, ddha), sa = sind(ha, dha, ddha);
  const D cb = cosd(hb, dhb, ddhb), sb = sind(hb, dhb, ddhb);
  const D f[4][2] = {{ca, sb}, {sa, sb}, {sa, cb}, {ca, cb}};
  for (int c = 0; c < 4; c++) {
    const D &g = f[c][0], &h = f[c][1];
    q[3 + c] = g.v * h.v;
    dq[3 + c] = g.d * h.v + g.v * h.d;
    ddq[3 + c] = g.dd * h.v + 2 * g.d * h.d + g.v * h.dd;
  }
  for (int c = 0; c < 4; c++) EXPECT_NEAR(q[3 + c], x.quat[c], 1e-15);  // the same quaternion
}

TEST(Rotation, QuaternionToRotationIsTheMotionsRotation) {
  const jkt::BaseMotion bm;
  for (double s : {0.0, 0.37, 1.2, 2.9}) {
    const jkt::BaseMotion::State x = bm.at(s);
    double R[9];
    jk_quat_to_rot(R, x.quat);
    for (int i = 0; i < 9; i++) EXPECT_NEAR(R[i], x.R[i], 1e-15) << "s " << s << " entry " << i;
  }
}

// Exact for exact derivatives: the only error is rounding (values of order
// 1 to 10: 1e-13 is a few hundred ulp).
TEST(Rotation, FloatingRatesAreTheBodyTwistAndItsDerivative) {
  const jkt::BaseMotion bm;
  for (double s : {0.0, 0.37, 1.2, 2.9}) {
    const jkt::BaseMotion::State x = bm.at(s);
    double q[7], dq[7], ddq[7], v[6], a[6];
    pose_rates(bm, s, q, dq, ddq);
    jk_floating_rates(q, dq, ddq, v, a);
    for (int i = 0; i < 3; i++) {
      EXPECT_NEAR(v[i], x.w[i], 1e-13) << "omega " << i << " at s " << s;
      EXPECT_NEAR(v[3 + i], x.v[i], 1e-13) << "v " << i << " at s " << s;
      EXPECT_NEAR(a[i], x.wd[i], 1e-13) << "d omega/dt " << i << " at s " << s;
      EXPECT_NEAR(a[3 + i], x.vd[i], 1e-13) << "dv/dt " << i << " at s " << s;
    }
    // without ddq: the velocity alone, a untouched
    double v2[6], a2[6] = {7, 7, 7, 7, 7, 7};
    jk_floating_rates(q, dq, nullptr, v2, a2);
    for (int i = 0; i < 6; i++) EXPECT_EQ(v2[i], v[i]);
    for (double y : a2) EXPECT_EQ(y, 7);
  }
}

}  // namespace
