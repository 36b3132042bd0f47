// jk_analyze --out-bag: the node's output topics, written to a bag from an
// offline analysis, so that rviz and rqt_bag replay them beside the recording.
//
// Per sample, stamped with the input joint state's header stamp (offline
// filtering is zero-lag: no delay to subtract, unlike the node), and recorded
// at that same time:
//   /joint_efforts              sensor_msgs/JointState: name, position,
//                               velocity, effort (the inverse-dynamics effort)
//   /joint_powers               joint_kinetics/JointPowers
//   /joint_kinetics             joint_kinetics/JointKinetics: q, qd, qdd used,
//                               effort and its split, power
//   /reaction_wrenches/<joint>  geometry_msgs/WrenchStamped: the spatial force
//                               the parent applies to the child across the
//                               joint, in the child link's frame, about its
//                               origin (frame_id = the child link)
//   /base_residual              (a moving base only) geometry_msgs/WrenchStamped:
//                               the residual wrench on the root link, its frame
// The same meaning as the node's topics (docs/node.md); the node's
// kinetics_markers and induced_accelerations are not written.
//
// The file is written by BagWriter (bag_writer.h: uncompressed chunks, one
// forward pass), in a fixed order, so two runs on the same input give the
// same bytes. It goes to a temporary file beside the
// destination that commit() renames over it; without commit() it is removed.
#ifndef JK_TOOLS_BAG_OUTPUT_H
#define JK_TOOLS_BAG_OUTPUT_H

#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/WrenchStamped.h>
#include <joint_kinetics/JointKinetics.h>
#include <joint_kinetics/JointPowers.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>

#include "jk/dynamics.h"

namespace jk {
namespace bag {

class BagWriter;

// One sample's inverse dynamics in model coordinates: q (nq); the rest (nv).
// Efforts are those of each coordinate (after jk_mimic_fold: a master's is
// the generalized force of its coordinate), in N m or N; power in W.
struct Efforts {
  const double *q, *qd, *qdd;
  const double *tau, *inertial, *velocity, *gravity, *external;
  const double *power;
};

// The node's output messages for one model, names and frames set once.
// fill() sets every value of one sample; d holds that sample's jk_rnea or
// jk_effort_split (its joint forces d->f give the reaction wrenches).
class KineticsMessages {
 public:
  explicit KineticsMessages(const jk_model &m);
  void fill(const jk_model &m, const jk_data &d, const Efforts &e, const ros::Time &stamp);

  sensor_msgs::JointState efforts;
  joint_kinetics::JointPowers powers;
  joint_kinetics::JointKinetics kinetics;
  std::vector<geometry_msgs::WrenchStamped> reactions;  // per moving joint
  std::vector<std::string> reaction_topics;             // "/reaction_wrenches/<joint>"
  // a moving base (the model's root on a floating joint, world_frame): its
  // residual wrench, as the node's base_residual; the messages above then
  // hold the one-dof joints only
  bool moving_base = false;
  geometry_msgs::WrenchStamped base_residual;

 private:
  std::vector<int> body_;  // per moving joint: its body
};

class KineticsBagWriter {
 public:
  // Opens a temporary file beside path (throws std::runtime_error naming
  // path if it cannot). stamps[row]: the stamp of states row `row`.
  KineticsBagWriter(const std::string &path, const jk_model &m, std::vector<ros::Time> stamps);
  ~KineticsBagWriter();
  KineticsBagWriter(const KineticsBagWriter &) = delete;
  KineticsBagWriter &operator=(const KineticsBagWriter &) = delete;

  // Writes the messages of states row `row` (rows in increasing order).
  void write(std::size_t row, const jk_model &m, const jk_data &d, const Efforts &e);
  // Closes the bag and renames it over the destination.
  void commit();

 private:
  std::string path_, tmp_;
  std::vector<ros::Time> stamps_;
  KineticsMessages msgs_;
  std::unique_ptr<BagWriter> bag_;
  bool committed_ = false;
};

}  // namespace bag
}  // namespace jk

#endif
