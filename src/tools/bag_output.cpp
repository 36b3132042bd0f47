#include "bag_output.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "bag_writer.h"

#include "joint_kinetics/kinetics_msg.h"
#include "joint_kinetics/wrench_msg.h"

namespace jk {
namespace bag {

KineticsMessages::KineticsMessages(const jk_model &m) {
  std::vector<std::string> names;
  for (int k = 0; k < m.nv; k++) {
    const int b = m.dof_body[k];
    if (m.body_nv[b] != 1) continue;  // a moving base's root: base_residual
    body_.push_back(b);
    names.emplace_back(m.body_jntname[b]);
  }
  // a floating root (its own, or world_frame's): the node's base_residual
  moving_base = m.nbody > 1 && m.body_jnttype[1] == JK_JOINT_FLOATING;
  if (moving_base) base_residual.header.frame_id = m.link_name[m.body_link[1]];
  const std::size_t n = names.size();
  size_kinetics_msgs(names, efforts, powers, kinetics);
  reactions.resize(n);
  for (std::size_t k = 0; k < n; k++) {
    // the joint frame of a URDF joint is its child link's frame
    reactions[k].header.frame_id = m.link_name[m.body_link[body_[k]]];
    reaction_topics.push_back("/reaction_wrenches/" + names[k]);
  }
}

void KineticsMessages::fill(const jk_model &m, const jk_data &d, const Efforts &e,
                            const ros::Time &stamp) {
  efforts.header.stamp = powers.header.stamp = kinetics.header.stamp = stamp;
  for (std::size_t k = 0; k < body_.size(); k++) {
    const int b = body_[k];
    set_kinetics_msgs(k, m.body_qadr[b], m.body_dofadr[b], e, efforts, powers, kinetics);
    reactions[k].header.stamp = stamp;
    wrench_to_msg(&d.f[6 * b], reactions[k].wrench);
  }
  if (!moving_base) return;
  // the floating joint's efforts [n; f] (S = identity): root frame, about its origin
  base_residual.header.stamp = stamp;
  wrench_to_msg(e.tau, base_residual.wrench);
}

namespace {

// A new empty file beside path with the permissions of a new file (mkstemp
// makes it 0600); its name.
std::string temp_beside(const std::string &path) {
  std::string tmp = path + ".XXXXXX";
  const int fd = mkstemp(&tmp[0]);
  if (fd < 0) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  const mode_t mask = umask(0);
  umask(mask);
  const bool ok = fchmod(fd, 0666 & ~mask) == 0;
  const int err = errno;
  close(fd);
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot create: " + std::strerror(err));
  }
  return tmp;
}

}  // namespace

KineticsBagWriter::KineticsBagWriter(const std::string &path, const jk_model &m,
                                     std::vector<ros::Time> stamps)
    : path_(path), tmp_(temp_beside(path)), stamps_(std::move(stamps)), msgs_(m) {
  try {
    bag_.reset(new BagWriter(tmp_));
  } catch (const std::exception &) {
    std::remove(tmp_.c_str());
    throw;
  }
}

KineticsBagWriter::~KineticsBagWriter() {
  if (committed_) return;
  bag_.reset();
  std::remove(tmp_.c_str());
}

void KineticsBagWriter::write(std::size_t row, const jk_model &m, const jk_data &d,
                              const Efforts &e) {
  const ros::Time &t = stamps_.at(row);
  msgs_.fill(m, d, e, t);
  bag_->write("/joint_efforts", t, msgs_.efforts);
  bag_->write("/joint_powers", t, msgs_.powers);
  bag_->write("/joint_kinetics", t, msgs_.kinetics);
  for (std::size_t k = 0; k < msgs_.reactions.size(); k++)
    bag_->write(msgs_.reaction_topics[k], t, msgs_.reactions[k]);
  if (msgs_.moving_base) bag_->write("/base_residual", t, msgs_.base_residual);
}

void KineticsBagWriter::commit() {
  bag_->close();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(path_ + ": write error: " + std::strerror(errno));
  committed_ = true;
}

}  // namespace bag
}  // namespace jk
