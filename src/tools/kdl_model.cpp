#include "kdl_model.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <kdl_parser/kdl_parser.hpp>

namespace jk {

KDL::Tree kdl_tree_from_urdf_string(const std::string &xml) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(xml, tree))
    throw std::runtime_error("kdl_parser could not build a KDL tree from the URDF string");
  return tree;
}

KDL::Tree kdl_tree_from_urdf_file(const std::string &path) {
  // read it ourselves: treeFromFile does not tell a missing file from bad XML
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(ss.str(), tree))
    throw std::runtime_error(path + ": kdl_parser could not build a KDL tree from this URDF");
  return tree;
}

// the link frame in its body frame: x_body = R x_link + p
KDL::Wrench kdl_wrench_on_link(const jk_model *m, int link, const double f_body[6]) {
  const double *R = m->link_rot + 9 * link, *p = m->link_pos + 3 * link;
  // moment about the link origin: n - p x f, then both rotated by R^T
  const double *n = f_body, *f = f_body + 3;
  double nl[3] = {n[0] - (p[1] * f[2] - p[2] * f[1]), n[1] - (p[2] * f[0] - p[0] * f[2]),
                  n[2] - (p[0] * f[1] - p[1] * f[0])};
  KDL::Wrench w;
  for (int i = 0; i < 3; i++) {
    w.torque(i) = R[i] * nl[0] + R[3 + i] * nl[1] + R[6 + i] * nl[2];
    w.force(i) = R[i] * f[0] + R[3 + i] * f[1] + R[6 + i] * f[2];
  }
  return w;
}

void kdl_wrench_to_body(const jk_model *m, int link, const KDL::Wrench &w, double f_body[6]) {
  const double *R = m->link_rot + 9 * link, *p = m->link_pos + 3 * link;
  double n[3], f[3];
  for (int i = 0; i < 3; i++) {
    n[i] = R[3 * i] * w.torque(0) + R[3 * i + 1] * w.torque(1) + R[3 * i + 2] * w.torque(2);
    f[i] = R[3 * i] * w.force(0) + R[3 * i + 1] * w.force(1) + R[3 * i + 2] * w.force(2);
  }
  // moment about the body origin: n + p x f
  f_body[0] = n[0] + p[1] * f[2] - p[2] * f[1];
  f_body[1] = n[1] + p[2] * f[0] - p[0] * f[2];
  f_body[2] = n[2] + p[0] * f[1] - p[1] * f[0];
  f_body[3] = f[0];
  f_body[4] = f[1];
  f_body[5] = f[2];
}

/* our velocity coordinate of a KDL joint, checked for name and kind */
static int dof_of_kdl_joint(const jk_model *m, const KDL::Joint &j) {
  const std::string &name = j.getName();
  int b = jk_model_joint(m, name.c_str());
  if (b <= 0)
    throw std::runtime_error("KDL joint '" + name + "' is not a moving joint of our model");
  bool kdl_rot = j.getType() == KDL::Joint::RotAxis || j.getType() == KDL::Joint::RotX ||
                 j.getType() == KDL::Joint::RotY || j.getType() == KDL::Joint::RotZ;
  int want = kdl_rot ? JK_JOINT_REVOLUTE : JK_JOINT_PRISMATIC;
  if (m->body_jnttype[b] != want)
    throw std::runtime_error("joint '" + name + "' is " + j.getTypeName() +
                             " in KDL but not the same kind in our model");
  return m->body_dofadr[b];
}

KdlModel::KdlModel(const jk_model *m, KDL::Tree tree) : m_(m), tree_(std::move(tree)) {
  // every velocity coordinate must be a 1-dof joint KDL also has
  for (int b = 1; b < m->nbody; b++) {
    int t = m->body_jnttype[b];
    if (t == JK_JOINT_FLOATING || t == JK_JOINT_PLANAR)
      throw std::runtime_error(std::string("joint '") + m->body_jntname[b] +
                               "' is floating or planar: KDL has no such joint");
  }
  if (static_cast<int>(tree_.getNrOfJoints()) != m->nv)
    throw std::runtime_error("KDL tree has " + std::to_string(tree_.getNrOfJoints()) +
                             " joints, our model " + std::to_string(m->nv) + " dofs");

  tree_dof_.assign(m->nv, -1);
  std::vector<bool> seen(m->nv, false);
  is_chain_ = true;
  std::string leaf = tree_.getRootSegment()->first;
  for (const auto &el : tree_.getSegments()) {
    const KDL::Segment &seg = GetTreeElementSegment(el.second);
    if (GetTreeElementChildren(el.second).size() > 1)
      is_chain_ = false;
    if (GetTreeElementChildren(el.second).empty())
      leaf = el.first;
    if (seg.getJoint().getType() == KDL::Joint::None)
      continue;
    int k = dof_of_kdl_joint(m, seg.getJoint());
    if (seen[k])
      throw std::runtime_error("joint '" + seg.getJoint().getName() + "' appears twice in KDL");
    seen[k] = true;
    tree_dof_[GetTreeElementQNr(el.second)] = k;
  }

  if (!is_chain_)
    return;
  if (!tree_.getChain(tree_.getRootSegment()->first, leaf, chain_))
    throw std::runtime_error("KDL could not extract the chain to '" + leaf + "'");
  for (unsigned int i = 0; i < chain_.getNrOfSegments(); i++) {
    const KDL::Segment &seg = chain_.getSegment(i);
    if (seg.getJoint().getType() != KDL::Joint::None)
      chain_dof_.push_back(dof_of_kdl_joint(m, seg.getJoint()));
    int link = jk_model_link(m, seg.getName().c_str());
    if (link < 0)
      throw std::runtime_error("KDL segment '" + seg.getName() + "' is not a link of our model");
    int b = m->link_body[link];
    chain_body_.push_back(b > 0 && m->body_link[b] == link ? b : -1);
  }
}

KDL::JntArray KdlModel::to_tree(const double *x) const {
  KDL::JntArray a(nj());
  for (unsigned int i = 0; i < nj(); i++)
    a(i) = x[tree_dof_[i]];
  return a;
}

void KdlModel::from_tree(const KDL::JntArray &a, double *x) const {
  for (unsigned int i = 0; i < nj(); i++)
    x[tree_dof_[i]] = a(i);
}

KDL::WrenchMap KdlModel::to_wrench_map(const double *fext) const {
  KDL::WrenchMap w;
  for (int b = 1; b < m_->nbody; b++) {
    const double *f = fext + 6 * b;
    if (f[0] == 0 && f[1] == 0 && f[2] == 0 && f[3] == 0 && f[4] == 0 && f[5] == 0)
      continue;
    int link = m_->body_link[b];
    w[m_->link_name[link]] = kdl_wrench_on_link(m_, link, f);
  }
  return w;
}

KDL::JntArray KdlModel::to_chain(const double *x) const {
  KDL::JntArray a(nj());
  for (unsigned int i = 0; i < nj(); i++)
    a(i) = x[chain_dof_[i]];
  return a;
}

void KdlModel::from_chain(const KDL::JntArray &a, double *x) const {
  for (unsigned int i = 0; i < nj(); i++)
    x[chain_dof_[i]] = a(i);
}

void KdlModel::mass_from_chain(const KDL::JntSpaceInertiaMatrix &H, double *M) const {
  int nv = m_->nv;
  for (int i = 0; i < nv; i++)
    for (int j = 0; j < nv; j++)
      M[chain_dof_[i] * nv + chain_dof_[j]] = H(i, j);
}

KDL::Wrenches KdlModel::to_chain_wrenches(const double *fext) const {
  KDL::Wrenches w(chain_body_.size(), KDL::Wrench::Zero());
  for (size_t i = 0; i < chain_body_.size(); i++) {
    int b = chain_body_[i];
    if (b > 0)
      w[i] = kdl_wrench_on_link(m_, m_->body_link[b], fext + 6 * b);
  }
  return w;
}

} // namespace jk
