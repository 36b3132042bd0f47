// jk_analyze's moving base: a model whose root joint (the one joint between
// the world and the root of the moving tree) is URDF floating or planar.
// Its CSV columns are "q:<joint>:<c>" with c in x y z qx qy qz qw (floating)
// or x y theta (planar); "qd:", "qdd:", "tau:", "power:" use wx wy wz vx vy
// vz (floating: the core's body-frame [omega; v], include/jk/model.h) or
// x y theta (planar: the time derivatives of q). The root's efforts are the
// residual wrench (DESIGN.md, "jk_analyze on bags, moving bases").
//
// What makes its positions fit for filtering and differencing (offline, the
// node's estimator does the same causally): a quaternion is checked,
// normalised and kept sign-continuous (q and -q are one rotation; a filter
// across a sign flip would pass through zero), a planar theta (like every
// revolute angle, see unwrap) is unwrapped. After filtering the quaternion
// is put back on the unit sphere, and the floating joint's qd and qdd come
// from the derivatives of the pose coordinates by the core's
// jk_floating_rates, never from differences of quaternion components.
#ifndef JK_TOOLS_MOVING_BASE_H
#define JK_TOOLS_MOVING_BASE_H

#include <string>
#include <vector>

#include "csv.h"
#include "jk/model.h"

namespace jk {
namespace base {

struct Root {
  int body = 0;  // the root joint's body (1), or 0: a fixed base, no root joint
  int type = JK_JOINT_FIXED;
  std::string joint;                  // the URDF joint name
  std::vector<std::string> q_suffix;  // (nq) x y z qx qy qz qw, or x y theta
  std::vector<std::string> v_suffix;  // (nv) wx wy wz vx vy vz, or x y theta
  int nq() const { return static_cast<int>(q_suffix.size()); }
  int nv() const { return static_cast<int>(v_suffix.size()); }
};

// The model's multi-dof root joint (body 1 when its joint is floating or
// planar), or a Root with body 0. Throws std::runtime_error naming `urdf`
// and the joint for a floating or planar joint anywhere else in the tree.
Root find_root(const jk_model &m, const std::string &urdf);

// The coordinate index named by key = "<joint>:<c>" (position suffixes if
// !velocity), -1 if key is not about the root joint. A key naming the root
// joint with no or an unknown suffix throws std::invalid_argument saying
// which suffixes exist.
int coordinate(const Root &r, const std::string &key, bool velocity);

// Makes the root's positions as read (q[c][row], one per q coordinate, read
// from column col[c] of t) continuous: a floating joint's quaternion checked
// (norm within 1e-3 of 1, the estimator's tolerance, else a located error
// naming the row and its qw cell), normalised and made sign-continuous with
// the previous row; a planar theta unwrapped.
void make_continuous(const csv::Table &t, const Root &r, const std::vector<int> &col,
                     std::vector<std::vector<double>> *q);

// After filtering: each row's quaternion back onto the unit sphere (the
// filtered one is near unit, as its input is). No-op unless floating.
void renormalise(const Root &r, std::vector<std::vector<double>> *q);

// Velocity and acceleration coordinates of the root (qd, qdd: [nv][row])
// from the positions used and their first and second time derivatives
// (each [nq][row]). Planar: the derivatives themselves; floating: by
// jk_floating_rates. Writes only the given outputs (either may be NULL).
void rates(const Root &r, const std::vector<std::vector<double>> &q,
           const std::vector<std::vector<double>> &dq, const std::vector<std::vector<double>> &ddq,
           std::vector<std::vector<double>> *qd, std::vector<std::vector<double>> *qdd);

// Removes the jumps of 2 pi (a sample-to-sample change beyond pi is taken as
// a wrap, as numpy.unwrap does) so that a low-pass never sees a branch cut.
void unwrap(std::vector<double> *angle);

}  // namespace base
}  // namespace jk

#endif
