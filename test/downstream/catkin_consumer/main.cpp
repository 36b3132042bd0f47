// Downstream catkin package: the installed urdf/two_link.urdf through the
// URDF adapter, the static gravity torques by jk_rnea, against the closed
// form of the planar two-link arm (the primer's section 3.1, qd = qdd = 0):
//   tau1 = g (m1 r1 + m2 l1) cos(q1) + g m2 r2 cos(q1 + q2)
//   tau2 = g m2 r2 cos(q1 + q2)
// with two_link.urdf's m1 = 7.0 kg, r1 = 0.17 m, l1 = 0.40 m, m2 = 3.0 kg,
// r2 = 0.18 m and gravity (0, -9.81, 0). Exit status 0 when both agree to 1e-12.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"

int main() {
  const std::string urdf = std::string(JK_SHARE_DIR) + "/urdf/two_link.urdf";
  try {
    jk::ModelPtr m = jk::model_from_urdf_file(urdf);
    const double g = 9.81, gravity[3] = {0.0, -g, 0.0};
    if (jk_model_set_gravity(m.get(), gravity) != JK_OK || m->nv != 2) {
      std::fprintf(stderr, "catkin_consumer: unexpected model from %s\n", urdf.c_str());
      return 1;
    }
    jk::DataPtr d(jk_data_create(m.get()));
    const double q[2] = {0.3, -0.7}, zero[2] = {0.0, 0.0};
    double tau[2];
    if (!d || jk_rnea(m.get(), d.get(), q, zero, zero, nullptr, tau) != JK_OK) {
      std::fprintf(stderr, "catkin_consumer: jk_rnea failed: %s\n", d ? d->error : "no data");
      return 1;
    }
    const double m1 = 7.0, r1 = 0.17, l1 = 0.40, m2 = 3.0, r2 = 0.18;
    const double tau2 = g * m2 * r2 * std::cos(q[0] + q[1]);
    const double tau1 = g * (m1 * r1 + m2 * l1) * std::cos(q[0]) + tau2;
    const double err = std::fmax(std::fabs(tau[0] - tau1), std::fabs(tau[1] - tau2));
    std::printf("catkin_consumer: %s, q = (%g, %g): tau = (%.15g, %.15g) N m, closed form (%.15g, %.15g), |error| %.2g\n",
                urdf.c_str(), q[0], q[1], tau[0], tau[1], tau1, tau2, err);
    return err <= 1e-12 ? 0 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "catkin_consumer: %s\n", e.what());
    return 1;
  }
}
