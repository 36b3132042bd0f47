// jk_analyze --params: the node's parameter file (config/kinetics.yaml's
// format), so that one file configures the live node and the offline
// analysis alike. What offline analysis takes from it:
//   external_wrenches  [{topic, link}, ...]: the wrench topics of a bag
//   gravity            [gx, gy, gz] m/s^2, world frame
//   cutoff_hz          the zero-lag low-pass cutoff; 0 = no filtering
//   filter_order       the Butterworth order of each pass (forward, backward)
//   mimic_tolerance    as --mimic-tolerance
//   world_frame        "" (fixed base) or the frame the root link moves in
//                      (a moving base: its pose from the bag's tf)
// The node's other parameters shape its live stream (sample_rate_hz,
// wrench_max_age, each input's max_age, stale_wrench, wrench_wait,
// watchdog_timeout, publish_induced, marker_scale): they have no offline
// meaning, and a value other than the node's default gets one warning
// naming them. Keys the node does not have get a warning too.
#ifndef JK_TOOLS_NODE_PARAMS_H
#define JK_TOOLS_NODE_PARAMS_H

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "bag_input.h"

namespace jk {

struct NodeParams {
  bool have_wrenches = false;
  std::vector<bag::WrenchTopic> wrenches;
  bool have_gravity = false;
  std::array<double, 3> gravity{{0.0, 0.0, 0.0}};
  bool have_cutoff = false;
  double cutoff_hz = 0.0;  // 0: no filtering
  bool have_filter_order = false;
  int filter_order = 0;
  bool have_mimic_tolerance = false;
  double mimic_tolerance = 0.0;
  bool have_world_frame = false;
  std::string world_frame;  // "": fixed base
};

// Reads and checks the file. Throws csv::Error "FILE:LINE:COLUMN: message"
// (a YAML syntax error, a value of the wrong type or out of range). warn receives the warnings described above.
NodeParams read_node_params(const std::string &path,
                            const std::function<void(const std::string &)> &warn);

}  // namespace jk

#endif
