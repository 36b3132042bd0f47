// geometry_msgs/Wrench <-> the C core's spatial force [n; f]: six doubles,
// moment (N m) then force (N) (include/jk/model.h). The frame the wrench is
// expressed in and the point it is taken about are the caller's business.
// Shared by the node, the simulator and the tests.
#ifndef JOINT_KINETICS_WRENCH_MSG_H
#define JOINT_KINETICS_WRENCH_MSG_H

#include <geometry_msgs/Wrench.h>

namespace jk {

inline void wrench_to_msg(const double nf[6], geometry_msgs::Wrench &w) {
  w.torque.x = nf[0];
  w.torque.y = nf[1];
  w.torque.z = nf[2];
  w.force.x = nf[3];
  w.force.y = nf[4];
  w.force.z = nf[5];
}

inline void wrench_from_msg(const geometry_msgs::Wrench &w, double nf[6]) {
  nf[0] = w.torque.x;
  nf[1] = w.torque.y;
  nf[2] = w.torque.z;
  nf[3] = w.force.x;
  nf[4] = w.force.y;
  nf[5] = w.force.z;
}

}  // namespace jk

#endif
