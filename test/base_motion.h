// A rigid-body motion with analytic derivatives, for the moving-base tests
// (test_kinetics_pipeline_base.cpp, rostest/test_moving_base.cpp), and the
// little 3-vector algebra they need.
#pragma once

#include <array>
#include <cmath>
#include <cstring>

namespace jkt {

using V3 = std::array<double, 3>;

inline V3 add(const V3 &a, const V3 &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 sub(const V3 &a, const V3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 scale(double s, const V3 &a) { return {s * a[0], s * a[1], s * a[2]}; }
inline V3 cross(const V3 &a, const V3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
// R (row-major) times a, and R^T a
inline V3 mul(const double R[9], const V3 &a) {
  return {R[0] * a[0] + R[1] * a[1] + R[2] * a[2], R[3] * a[0] + R[4] * a[1] + R[5] * a[2],
          R[6] * a[0] + R[7] * a[1] + R[8] * a[2]};
}
inline V3 mulT(const double R[9], const V3 &a) {
  return {R[0] * a[0] + R[3] * a[1] + R[6] * a[2], R[1] * a[0] + R[4] * a[1] + R[7] * a[2],
          R[2] * a[0] + R[5] * a[1] + R[8] * a[2]};
}

// The root's motion, analytic: p quadratic in s (the differentiator is exact
// for it), R = Rz(a(s)) Rx(b(s)) with a, b quadratic (two axes, so omega
// turns in the body). Derivatives by hand:
//   omega_b = R^T (a' z) + b' x = (b', a' sin b, a' cos b)
//   domega_b/dt = (b'', a'' sin b + a' b' cos b, a'' cos b - a' b' sin b)
//   v_b = R^T p',  dv_b/dt = R^T p'' - omega_b x v_b   (d/dt R^T = -[omega_b] R^T)
struct BaseMotion {
  V3 p0{{0.2, -0.1, 0.9}}, v0{{0.6, -0.4, 0.3}}, acc{{-1.2, 0.8, 2.0}};
  double a0 = 0.4, a1 = 1.1, a2 = -2.0;  // rad, rad/s, rad/s^2
  double b0 = -0.3, b1 = 0.7, b2 = 1.5;

  struct State {
    V3 p, pd, pdd;
    double R[9];
    double quat[4];  // x y z w
    V3 w, wd, v, vd;  // body coordinates
  };
  State at(double s) const {
    State x;
    for (int i = 0; i < 3; i++) {
      x.p[i] = p0[i] + v0[i] * s + 0.5 * acc[i] * s * s;
      x.pd[i] = v0[i] + acc[i] * s;
      x.pdd[i] = acc[i];
    }
    const double a = a0 + a1 * s + 0.5 * a2 * s * s, ad = a1 + a2 * s;
    const double b = b0 + b1 * s + 0.5 * b2 * s * s, bd = b1 + b2 * s;
    const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
    const double R[9] = {ca, -sa * cb, sa * sb, sa, ca * cb, -ca * sb, 0, sb, cb};
    std::memcpy(x.R, R, sizeof R);
    // qz(a) * qx(b)
    const double ha = 0.5 * a, hb = 0.5 * b;
    x.quat[0] = std::cos(ha) * std::sin(hb);
    x.quat[1] = std::sin(ha) * std::sin(hb);
    x.quat[2] = std::sin(ha) * std::cos(hb);
    x.quat[3] = std::cos(ha) * std::cos(hb);
    x.w = {bd, ad * sb, ad * cb};
    x.wd = {b2, a2 * sb + ad * bd * cb, a2 * cb - ad * bd * sb};
    x.v = mulT(x.R, x.pd);
    x.vd = sub(mulT(x.R, x.pdd), cross(x.w, x.v));
    return x;
  }
};

}  // namespace jkt
