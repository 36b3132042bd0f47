/* Orocos KDL's view of a URDF model beside ours: loading a KDL::Tree with
 * kdl_parser and converting joint vectors, mass matrices and external wrenches
 * between KDL's conventions and the C core's. Shared by the tests' KDL
 * comparisons (test/kdl_compare.h: KDL as an independent oracle) and jk_bench
 * (KDL timed side by side). Test/tool code: it allocates freely and reports
 * errors by throwing std::runtime_error.
 *
 * KDL conventions, read from orocos_kdl 1.5.1 and kdl_parser 1.14 sources:
 * - kdl_parser makes one KDL::Segment per non-root URDF link, named after the
 *   link; the segment frame (its "tip" frame at pose(q)) is the URDF link
 *   frame, and its RigidBodyInertia is about the link origin in link axes.
 *   Fixed joints stay segments with Joint::None (we weld them into bodies);
 *   floating and planar joints become Joint::None too (with a warning), so
 *   KDL cannot represent models that have them.
 * - The root segment is the URDF root link (our world body 0); KDL ignores its
 *   inertia.
 * - Joint order: the tree's joints are numbered by q_nr (order of addSegment,
 *   a depth-first walk of the URDF); a chain's joints by their position along
 *   the chain. Neither need match our velocity coordinates; map by joint name.
 * - KDL::Wrench is (force, torque), the torque about the segment frame origin,
 *   both in segment-frame coordinates. Our spatial force is [n; f] about the
 *   body origin in body coordinates.
 * - f_ext sign: TreeIdSolver_RNE::rne_step computes the net force on each
 *   segment as f = I a + v x* (I v) - f_ext (ChainIdSolver_RNE and hence
 *   ChainFdSolver_RNE the same), i.e. f_ext is the wrench applied ON the
 *   segment BY the environment -- the same sense as our fext. test_rnea checks
 *   this on a one-link case with a hand-computed effort.
 * - Gravity: a Vector given to the solver constructors, acting in the root
 *   frame (entered as the base acceleration -g, as in our core).
 */
#ifndef JK_TOOLS_KDL_MODEL_H
#define JK_TOOLS_KDL_MODEL_H

#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainidsolver.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver.hpp>

#include "jk/model.h"

namespace jk {

/* KDL tree of a URDF document / file. Throws std::runtime_error naming the
 * file (or "URDF string") when kdl_parser rejects it. */
KDL::Tree kdl_tree_from_urdf_string(const std::string &xml);
KDL::Tree kdl_tree_from_urdf_file(const std::string &path);

/* The KDL wrench on link `link` (a segment, link frame, about the link origin)
 * equivalent to the spatial force f_body [n; f] acting on the link's body
 * m->link_body[link], in body coordinates about the body origin. */
KDL::Wrench kdl_wrench_on_link(const jk_model *m, int link, const double f_body[6]);

/* Inverse of kdl_wrench_on_link: the body-frame spatial force of a KDL wrench
 * acting on link `link`. */
void kdl_wrench_to_body(const jk_model *m, int link, const KDL::Wrench &w, double f_body[6]);

/* A KDL tree (and its chain, if it is one) matched joint by joint to our model.
 * Holds the tree and chain at a fixed address, as KDL's solvers keep
 * references to them: create once, do not copy. */
class KdlModel {
public:
  /* m must describe the same URDF as tree and outlive this object. Throws if
   * a joint cannot be matched: our multi-dof joints (floating, planar) have no
   * KDL equivalent, or names/types disagree. */
  KdlModel(const jk_model *m, KDL::Tree tree);
  KdlModel(const KdlModel &) = delete;
  KdlModel &operator=(const KdlModel &) = delete;

  const jk_model *model() const { return m_; }
  const KDL::Tree &tree() const { return tree_; }
  unsigned int nj() const { return tree_.getNrOfJoints(); }

  /* joint-space vectors: ours (nv, our dof order) <-> KDL tree order (q_nr).
   * Positions too: with only 1-dof joints our q and qd share their indices. */
  KDL::JntArray to_tree(const double *x) const;
  void from_tree(const KDL::JntArray &a, double *x) const;

  /* external forces: ours (nbody x 6, ON each body, body coords about its
   * origin; row 0 ignored) -> KDL's per-segment map, each body's force put on
   * the segment of its frame link m->body_link[b]; zero rows are left out, as
   * KDL looks every entry up by name */
  KDL::WrenchMap to_wrench_map(const double *fext) const;

  /* True when the KDL tree is a single chain (every segment has at most one
   * child), so KDL's chain solvers (ChainDynParam, ChainFdSolver_RNE) apply. */
  bool is_chain() const { return is_chain_; }
  /* the chain from the root to the only leaf; precondition is_chain() */
  const KDL::Chain &chain() const { return chain_; }
  KDL::JntArray to_chain(const double *x) const;
  void from_chain(const KDL::JntArray &a, double *x) const;
  /* our M (nv x nv, row-major, our dof order) from KDL's chain-ordered H */
  void mass_from_chain(const KDL::JntSpaceInertiaMatrix &H, double *M) const;
  /* as to_wrench_map, as KDL's chain vector (one wrench per chain segment) */
  KDL::Wrenches to_chain_wrenches(const double *fext) const;

private:
  const jk_model *m_;
  KDL::Tree tree_;
  KDL::Chain chain_;
  bool is_chain_ = false;
  std::vector<int> tree_dof_;   // (nj) our velocity coordinate of KDL q_nr
  std::vector<int> chain_dof_;  // (nj) our velocity coordinate of chain joint
  std::vector<int> chain_body_; // (chain segments) body whose force the segment
                                // carries, or -1 (not a body's frame link)
};

} // namespace jk

#endif
