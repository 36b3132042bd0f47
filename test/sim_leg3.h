// The simulated walking leg of config/sim_leg3.yaml for the tests that run
// the simulation library in process (test_simulation, test_assist_loop).
#pragma once

#include <string>

#include "simulation.h"

namespace jkt {

const std::string kLeg3 = std::string(JK_SOURCE_DIR) + "/urdf/leg3.urdf";
const std::string kWalk = std::string(JK_SOURCE_DIR) + "/data/leg3_walk_fourier.csv";
constexpr double kG = 9.81;

inline jk::ModelPtr leg3() { return jk::model_from_urdf_file(kLeg3); }

// leg3 with config/sim_leg3.yaml's contact (heel and ball of the foot on the
// sole, ground 0.90 m below the hip, belt at -1 m/s)
inline jk::sim::SimConfig leg3_contact() {
  jk::sim::SimConfig c;
  c.gravity = {{0, -kG, 0}};
  c.contact.link = "foot";
  c.contact.points = {{{-0.04, -0.06825, 0}}, {{0.17, -0.06825, 0}}};
  c.contact.ground_point = {{0, -0.90, 0}};
  c.contact.ground_normal = {{0, 1, 0}};
  c.contact.ground_velocity = {{-1.0, 0, 0}};
  return c;
}

}  // namespace jkt
