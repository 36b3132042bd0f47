// jk_analyze --bag: a recorded trial read from a ROS bag with the rosbag API
// (never played back), into the very tables the CSV path reads from
// STATES.csv and WRENCHES.csv, so that the analysis after it is the CSV
// path's, unchanged.
//
// Time base: header stamps (never record times), as seconds since the first
// joint state's stamp (computed from integer nanoseconds: a stamp of ~1.8e9 s
// as a double would carry ~0.2 us of rounding into every time step).
//
// Everything is validated here, and every error names the topic and, where
// there is one, the message's stamp: one line, "BAG: TOPIC at stamp
// SEC.NSEC: what is wrong". The tables' row_where says the same for errors
// the analysis finds later (non-uniform sampling, a mimic follower off its
// master, a joint state outside a wrench's time range).
#ifndef JK_TOOLS_BAG_INPUT_H
#define JK_TOOLS_BAG_INPUT_H

#include <functional>
#include <string>
#include <vector>

#include <ros/time.h>

#include "csv.h"
#include "jk/model.h"

namespace jk {
namespace bag {

// A WrenchStamped topic and the URDF link its wrench acts on (by the
// environment), as an entry of the node's ~external_wrenches.
struct WrenchTopic {
  std::string topic;
  std::string link;
};

// "force_plate/wrench" -> "/force_plate/wrench": a relative name resolved in
// the global namespace, where rosbag record stores topics of a node run
// without a namespace.
std::string global_topic(const std::string &name);

struct Trial {
  ros::Time t0;  // stamp of the first joint state: time 0 of every table
  // time (s since t0), q:<joint> for every moving joint the messages name
  // (followers: when the first message names them), and qd:<joint> for the
  // same joints when every message carries velocities. Model joints only:
  // other names are ignored (one warning).
  csv::Table states;
  std::vector<ros::Time> stamps;  // per states row: the message's header stamp
  // one table per requested topic, in request order, at the wrench's own
  // stamps, unfiltered: time, then fx: fy: fz: px: py: pz: mx: my: mz:<link>
  // in the world frame (the root link), the moment about the world origin
  // (p = 0). A frame_id that is a URDF link is resolved with the model's
  // kinematics at the raw joint positions interpolated linearly at the
  // wrench's stamp (such samples outside the joint states' time span are
  // dropped, with a warning); any other frame from the bag's /tf and
  // /tf_static at the stamp (static transforms at any time).
  std::vector<csv::Table> wrenches;
  // The joint states before the first or after the last sample of some
  // wrench topic (topics of a recording start a few ms apart) are left out of
  // states and stamps, with a warning: a wrench is never extrapolated.
};

// Reads the trial from the bag at path. m: the model (every moving joint
// one-dof, but with world_frame a floating or planar root joint);
// joint_states: the JointState topic; wrenches: the WrenchStamped topics.
// world_frame "" is a fixed base; otherwise (a moving base: the node's
// ~world_frame, or the URDF's root link above its own root joint) the root
// joint's coordinates at each joint state's stamp come from the pose of its
// child link in world_frame in the bag's tf, as the columns q:<root
// joint>:x y z qx qy qz qw (floating) or x y theta (planar) of states, and
// tf-frame wrenches are looked up in world_frame. Throws csv::Error (one line, as above) for a file
// that is no readable, indexed ROS bag, a missing topic or one of another
// type, a message without a usable stamp, stamps that repeat or go back,
// non-finite values, a moving joint missing from some or every message, a
// wrench frame_id that is empty or neither a link nor in tf at its stamp, a
// base pose missing from tf at a joint state's stamp.
// warn receives warnings (ignored names, dropped samples).
Trial read_trial(const std::string &path, const jk_model &m, const std::string &joint_states,
                 const std::vector<WrenchTopic> &wrenches, const std::string &world_frame,
                 const std::function<void(const std::string &)> &warn);

}  // namespace bag
}  // namespace jk

#endif
