// jk_bench [MODEL.urdf ...]: nanoseconds per call of the core algorithms and
// of Orocos KDL's and MuJoCo's nearest equivalents on the same models, in the
// same run.
//
// stdout: one line per algorithm and model, "<algorithm> <model> <ns_per_call>"
// (model = file stem), nothing else; notes go to stderr. Without arguments the
// bundled models in JK_URDF_DIR that exist are run.
//
// Method: NSTATE fixed random states (fixed seed), called in turn; a warm-up
// that also sizes a batch to >= 10 ms; the median over NBATCH timed batches
// (std::chrono::steady_clock) divided by the batch size. Input conversion to
// KDL types happens before timing. Every call's status is checked. All three
// libraries get the same states (MuJoCo's in its own coordinate order, mapped
// by joint name, copied into mjData inside the timed call: 3 short memcpys).
//
// Lines:
//   rnea        jk_rnea, one external wrench on the last body
//   crba        jk_crba (mass matrix only, no factorisation)
//   aba         jk_aba, same wrench
//   gravity     jk_gravity
//   induced     jk_induced, one wrench (nv + 3 columns)
//   kdl_rnea    TreeIdSolver_RNE::CartToJnt, the same wrench as a one-entry
//               WrenchMap
//   kdl_crba    chains: ChainDynParam::JntToMass. Trees (KDL has no tree mass
//               matrix): nv TreeIdSolver_RNE calls with unit accelerations,
//               zero velocity and zero gravity, one column each
//   kdl_gravity chains: ChainDynParam::JntToGravity; trees: TreeIdSolver_RNE
//               with zero velocity and acceleration (what JntToGravity does
//               with its chain solver)
//   kdl_aba     chains only: ChainFdSolver_RNE::CartToJnt (M by ChainDynParam,
//               bias by ChainIdSolver_RNE, dense LDL^T solve), same wrench;
//               KDL has no tree forward dynamics
//   mj_rnea     MuJoCo 2.2.2 (Debian libmujoco-dev), from q, qd, qdd to
//               inverse dynamics: copy to d->qpos, qvel, qacc; mj_kinematics,
//               mj_comPos, mj_comVel, mj_rne(m, d, 1, tau). No external
//               wrench (mj_rne takes none; MuJoCo adds xfrc_applied later, in
//               mj_fwdAcceleration), so one term fewer than rnea
//   mj_crba     copy q; mj_kinematics, mj_comPos, mj_crb (mass matrix in
//               MuJoCo's sparse qM, no factorisation)
//   mj_fd       complete unconstrained forward dynamics from q, qd, tau:
//               copy q, qd; mj_kinematics, mj_comPos, mj_comVel,
//               mj_rne(m, d, 0, qfrc_bias) (Coriolis + gravity), mj_crb,
//               mj_factorM, qacc = M^-1 (tau - bias) by mju_sub + mj_solveM.
//               No external wrench (aba has one), no passive forces, no
//               contacts or constraints
// Models with floating or planar joints have no KDL counterpart: their kdl_*
// lines are left out (with a note on stderr); nor MuJoCo lines (not mapped).
//
// MuJoCo model: mj_loadXML on a copy of the SAME URDF in a temporary file,
// with every <visual> and <collision> element removed (MuJoCo would try to
// load their meshes, package:// paths fail, and mj_kinematics would also pose
// the geoms) and any <mujoco> element replaced by
//   <mujoco><compiler fusestatic="true" discardvisual="true"
//     inertiafromgeom="false" balanceinertia="false"/></mujoco>
// fusestatic (MuJoCo's URDF default) welds fixed-joint links into their
// parent, as our core does; inertiafromgeom="false": inertias from
// <inertial> only. MuJoCo refuses massless moving bodies (lower_limb's
// massless intermediate hip links); for such a model only, the compiler also
// gets boundmass="1e-14" boundinertia="1e-14" (a note says so), which lifts
// those bodies (and the massless fixed frames) to 1e-14 kg, kg m^2. Gravity
// is set to ours. MuJoCo lines need the same nq, nv and the same 1-dof
// joints found by name (mj_name2id(mjOBJ_JOINT); m->jnt_qposadr,
// m->jnt_dofadr), zero armature; otherwise they are left out with a note.
//
// Check, once per model before timing, on all states with fext = 0: stderr
// gets the max relative difference (max |mj - ours| / max |ours| per state,
// the worst state) of mj_rnea vs jk_rnea, mj_crba vs jk_crba and mj_fd vs
// jk_aba. Above 1e-9 the model is loaded again with fusestatic="false" and
// checked too (not timed): fusing re-diagonalises the combined inertia with
// MuJoCo 2.2's mju_eig3, whose absolute off-diagonal tolerance (1e-12
// kg m^2) shows as ~1e-10 relative on small links, and more in fd (arm7,
// chain30). A warning follows only if the unfused model differs too.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>

#ifdef JK_HAVE_MUJOCO
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

#include <mujoco/mujoco.h>
#include <tinyxml2.h>
#endif

#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"
#include "kdl_model.h"

namespace {

constexpr int NSTATE = 16;        // states cycled through
constexpr int NBATCH = 7;         // timed batches; the median is reported
constexpr double BATCH_S = 0.01;  // minimum batch duration

struct DataDeleter {
  void operator()(jk_data *d) const { jk_data_destroy(d); }
};

// Median ns per call of call(i) (i = call counter), which returns 0 on
// success; throws naming `what` if any call fails.
template <class F>
double ns_per_call(const std::string &what, F &&call) {
  using clock = std::chrono::steady_clock;
  long bad = 0;
  // warm-up, doubling the batch until it lasts BATCH_S
  long n = 1;
  for (;;) {
    auto t0 = clock::now();
    for (long i = 0; i < n; i++) bad |= call(i);
    if (std::chrono::duration<double>(clock::now() - t0).count() >= BATCH_S) break;
    n *= 2;
  }
  std::vector<double> ns;
  for (int b = 0; b < NBATCH; b++) {
    auto t0 = clock::now();
    for (long i = 0; i < n; i++) bad |= call(i);
    ns.push_back(std::chrono::duration<double, std::nano>(clock::now() - t0).count() / n);
  }
  if (bad) throw std::runtime_error(what + ": a call failed");
  std::nth_element(ns.begin(), ns.begin() + NBATCH / 2, ns.end());
  return ns[NBATCH / 2];
}

#ifdef JK_HAVE_MUJOCO
struct MjModelDeleter {
  void operator()(mjModel *m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData *d) const { mj_deleteData(d); }
};

// MuJoCo's copy of a model and where our coordinates are in its vectors
struct MjModel {
  std::unique_ptr<mjModel, MjModelDeleter> m;
  std::vector<int> qadr;    // (nq) our position coordinate k -> MuJoCo qpos index
  std::vector<int> dofadr;  // (nv) our velocity coordinate k -> MuJoCo dof
};
#endif

struct Model {
  std::string name;  // file stem
  std::string path;
  jk::ModelPtr m;
  std::unique_ptr<jk::KdlModel> kdl;  // null: KDL cannot represent the model
#ifdef JK_HAVE_MUJOCO
  std::unique_ptr<MjModel> mj;  // null: no MuJoCo lines (a note says why)
#endif
};

std::string stem(const std::string &path) {
  size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

#ifdef JK_HAVE_MUJOCO
// The URDF text MuJoCo gets (see the top of the file): no <visual> or
// <collision>, our <mujoco><compiler/></mujoco> instead of any given.
std::string mujoco_urdf(const std::string &path, bool fuse, bool bound) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
    throw std::runtime_error("cannot parse " + path);
  tinyxml2::XMLElement *robot = doc.RootElement();
  if (!robot || std::strcmp(robot->Name(), "robot") != 0)
    throw std::runtime_error(path + ": no <robot> root element");
  std::vector<tinyxml2::XMLElement *> drop;
  for (auto *e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Name(), "mujoco") == 0) drop.push_back(e);
    if (std::strcmp(e->Name(), "link") != 0) continue;
    for (auto *c = e->FirstChildElement(); c; c = c->NextSiblingElement())
      if (std::strcmp(c->Name(), "visual") == 0 || std::strcmp(c->Name(), "collision") == 0)
        drop.push_back(c);
  }
  for (auto *e : drop) e->Parent()->DeleteChild(e);
  tinyxml2::XMLElement *mj = doc.NewElement("mujoco");
  tinyxml2::XMLElement *compiler = doc.NewElement("compiler");
  compiler->SetAttribute("fusestatic", fuse ? "true" : "false");
  compiler->SetAttribute("discardvisual", "true");
  compiler->SetAttribute("inertiafromgeom", "false");
  compiler->SetAttribute("balanceinertia", "false");
  if (bound) {
    compiler->SetAttribute("boundmass", "1e-14");
    compiler->SetAttribute("boundinertia", "1e-14");
  }
  mj->InsertEndChild(compiler);
  robot->InsertFirstChild(mj);
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return out.CStr();
}

// MuJoCo's model of md (fusestatic as given), or null after a note on stderr
// saying why not.
std::unique_ptr<MjModel> load_mujoco(const Model &md, bool fuse) {
  auto note = [&](const std::string &why) {
    std::fprintf(stderr, "jk_bench: %s: no MuJoCo lines: %s\n", md.name.c_str(), why.c_str());
    return nullptr;
  };
  const jk_model *m = md.m.get();
  mjModel *raw = nullptr;
  char err[1000] = "";
  // without the mass bounds first; with them if MuJoCo needs them
  for (int bound = 0; bound < 2 && !raw; bound++) {
    if (bound && !std::strstr(err, "mass and inertia of moving bodies")) break;
    std::string xml;
    try {
      xml = mujoco_urdf(md.path, fuse, bound);
    } catch (const std::runtime_error &e) {
      return note(e.what());
    }
    const char *tmpdir = std::getenv("TMPDIR");
    std::string tmpl = std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/jk_bench_XXXXXX";
    std::vector<char> tmp(tmpl.begin(), tmpl.end());
    tmp.push_back('\0');
    int fd = mkstemp(tmp.data());
    if (fd < 0) return note("cannot create a temporary file " + tmpl);
    bool written = write(fd, xml.data(), xml.size()) == (ssize_t)xml.size();
    close(fd);
    err[0] = '\0';
    raw = written ? mj_loadXML(tmp.data(), nullptr, err, sizeof err) : nullptr;
    unlink(tmp.data());
    if (!written) return note("cannot write a temporary file");
    if (raw && bound && fuse)
      std::fprintf(stderr,
                   "jk_bench: %s: MuJoCo refuses massless moving bodies: loaded with "
                   "boundmass = boundinertia = 1e-14\n",
                   md.name.c_str());
  }
  if (!raw) return note(std::string("mj_loadXML: ") + err);
  if (err[0] && fuse)
    std::fprintf(stderr, "jk_bench: %s: mj_loadXML warning: %s\n", md.name.c_str(), err);
  std::unique_ptr<MjModel> mj(new MjModel);
  mj->m.reset(raw);
  if (raw->nq != m->nq || raw->nv != m->nv)
    return note("MuJoCo has nq " + std::to_string(raw->nq) + ", nv " + std::to_string(raw->nv) +
                ", ours nq " + std::to_string(m->nq) + ", nv " + std::to_string(m->nv));
  mj->qadr.assign(m->nq, -1);
  mj->dofadr.assign(m->nv, -1);
  int njoint = 0;
  for (int b = 1; b < m->nbody; b++) {
    const int type = m->body_jnttype[b];
    if (type == JK_JOINT_FIXED) continue;
    const char *name = m->body_jntname[b];
    if (type != JK_JOINT_REVOLUTE && type != JK_JOINT_PRISMATIC)
      return note(std::string("joint ") + name + " is floating or planar (not mapped)");
    int id = mj_name2id(raw, mjOBJ_JOINT, name);
    if (id < 0) return note(std::string("MuJoCo has no joint ") + name);
    if (raw->jnt_type[id] != (type == JK_JOINT_REVOLUTE ? mjJNT_HINGE : mjJNT_SLIDE))
      return note(std::string("joint ") + name + " has another type in MuJoCo");
    mj->qadr[m->body_qadr[b]] = raw->jnt_qposadr[id];
    mj->dofadr[m->body_dofadr[b]] = raw->jnt_dofadr[id];
    njoint++;
  }
  if (njoint != raw->njnt)
    return note("MuJoCo has " + std::to_string(raw->njnt) + " joints, ours " +
                std::to_string(njoint));
  for (int k = 0; k < raw->nv; k++)
    if (raw->dof_armature[k] != 0) return note("MuJoCo has nonzero armature");
  for (int c = 0; c < 3; c++) raw->opt.gravity[c] = m->gravity[c];
  return mj;
}
#endif

Model load(const std::string &path) {
  Model md;
  md.path = path;
  md.name = stem(path);
  md.m = jk::model_from_urdf_file(path);
  try {
    md.kdl.reset(new jk::KdlModel(md.m.get(), jk::kdl_tree_from_urdf_file(path)));
  } catch (const std::runtime_error &e) {
    std::fprintf(stderr, "jk_bench: %s: no KDL lines: %s\n", md.name.c_str(), e.what());
  }
#ifdef JK_HAVE_MUJOCO
  md.mj = load_mujoco(md, true);
#endif
  return md;
}

void line(const std::string &algo, const Model &md, double ns) {
  std::printf("%s %s %.1f\n", algo.c_str(), md.name.c_str(), ns);
  std::fflush(stdout);
}

// The fixed random states, in our coordinates
struct States {
  int nq, nv, nb;
  int wbody;  // the wrench acts on the last (a distal) body
  std::vector<double> q, qd, qdd, tau, fext;
};

States make_states(const jk_model *m) {
  const int nq = m->nq, nv = m->nv, nb = m->nbody;
  States S{nq, nv, nb, nb - 1, {}, {}, {}, {}, {}};
  // fixed random states: q = neutral (+) random v, so multi-dof joints work too
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> q0(nq), v(nv);
  S.q.resize(NSTATE * nq);
  S.qd.resize(NSTATE * nv);
  S.qdd.resize(NSTATE * nv);
  S.tau.resize(NSTATE * nv);
  S.fext.assign(NSTATE * 6 * nb, 0.0);
  jk_model_neutral(m, q0.data());
  for (int s = 0; s < NSTATE; s++) {
    for (double &x : v) x = u(rng);
    jk_integrate_q(m, q0.data(), v.data(), 1.0, &S.q[s * nq]);
    for (int k = 0; k < nv; k++) {
      S.qd[s * nv + k] = 2 * u(rng);
      S.qdd[s * nv + k] = 5 * u(rng);
      S.tau[s * nv + k] = 10 * u(rng);
    }
    for (int c = 0; c < 6; c++) S.fext[(s * nb + S.wbody) * 6 + c] = 20 * u(rng);
  }
  return S;
}

void bench_kdl(const Model &md, const States &S) {
  const jk_model *m = md.m.get();
  const int nq = S.nq, nv = S.nv, nb = S.nb;
  const std::vector<double> &q = S.q, &qd = S.qd, &qdd = S.qdd, &tau = S.tau, &fext = S.fext;
  const jk::KdlModel &k = *md.kdl;
  const unsigned nj = k.nj();
  const KDL::Vector g(m->gravity[0], m->gravity[1], m->gravity[2]);
  std::vector<KDL::JntArray> kq, kqd, kqdd;
  std::vector<KDL::WrenchMap> kf;
  for (int s = 0; s < NSTATE; s++) {
    kq.push_back(k.to_tree(&q[s * nq]));
    kqd.push_back(k.to_tree(&qd[s * nv]));
    kqdd.push_back(k.to_tree(&qdd[s * nv]));
    kf.push_back(k.to_wrench_map(&fext[s * 6 * nb]));
  }
  KDL::JntArray kout(nj), zero(nj);
  KDL::TreeIdSolver_RNE rne(k.tree(), g);
  line("kdl_rnea", md, ns_per_call("kdl_rnea", [&](long i) {
         long s = i % NSTATE;
         return rne.CartToJnt(kq[s], kqd[s], kqdd[s], kf[s], kout);
       }));

  if (k.is_chain()) {
    // the chain's joint order may differ from the tree's
    std::vector<KDL::JntArray> cq, cqd, ctau;
    std::vector<KDL::Wrenches> cf;
    for (int s = 0; s < NSTATE; s++) {
      cq.push_back(k.to_chain(&q[s * nq]));
      cqd.push_back(k.to_chain(&qd[s * nv]));
      ctau.push_back(k.to_chain(&tau[s * nv]));
      cf.push_back(k.to_chain_wrenches(&fext[s * 6 * nb]));
    }
    KDL::ChainDynParam dyn(k.chain(), g);
    KDL::ChainFdSolver_RNE fd(k.chain(), g);
    KDL::JntSpaceInertiaMatrix H(nj);
    line("kdl_crba", md, ns_per_call("kdl_crba", [&](long i) {
           return dyn.JntToMass(cq[i % NSTATE], H);
         }));
    line("kdl_gravity", md, ns_per_call("kdl_gravity", [&](long i) {
           return dyn.JntToGravity(cq[i % NSTATE], kout);
         }));
    line("kdl_aba", md, ns_per_call("kdl_aba", [&](long i) {
           long s = i % NSTATE;
           return fd.CartToJnt(cq[s], cqd[s], ctau[s], cf[s], kout);
         }));
    return;
  }

  std::fprintf(stderr,
               "jk_bench: %s is a tree: kdl_crba = %u TreeIdSolver_RNE calls, kdl_gravity = "
               "one TreeIdSolver_RNE call, no kdl_aba (KDL has no tree solvers for these)\n",
               md.name.c_str(), nj);
  KDL::TreeIdSolver_RNE rne0(k.tree(), KDL::Vector::Zero());
  const KDL::WrenchMap none;
  KDL::JntArray unit(nj);
  line("kdl_crba", md, ns_per_call("kdl_crba", [&](long i) {
         const KDL::JntArray &qs = kq[i % NSTATE];
         int rc = 0;
         for (unsigned j = 0; j < nj; j++) {
           unit(j) = 1.0;
           rc |= rne0.CartToJnt(qs, zero, unit, none, kout);  // column j of M
           unit(j) = 0.0;
         }
         return rc;
       }));
  line("kdl_gravity", md, ns_per_call("kdl_gravity", [&](long i) {
         return rne.CartToJnt(kq[i % NSTATE], zero, zero, none, kout);
       }));
}

#ifdef JK_HAVE_MUJOCO
// max |a[map[k]] - b[k]| / max |b[k]| over k < n (absolute if b = 0)
double rel_diff(const double *a, const std::vector<int> &map, const double *b, int n) {
  double e = 0, s = 0;
  for (int k = 0; k < n; k++) {
    e = std::max(e, std::fabs(a[map[k]] - b[k]));
    s = std::max(s, std::fabs(b[k]));
  }
  return s > 0 ? e / s : e;
}

// The timed MuJoCo calls on the states S, in MuJoCo's coordinate order
class MjRun {
 public:
  MjRun(const MjModel &mj, const States &S)
      : mm_(mj.m.get()), d_(mj_makeData(mm_)), nq_(S.nq), nv_(S.nv), q_(NSTATE * nq_),
        qd_(NSTATE * nv_), qdd_(NSTATE * nv_), tau_(NSTATE * nv_), out_(nv_), rhs_(nv_) {
    if (!d_) throw std::runtime_error("cannot allocate mjData");
    for (int s = 0; s < NSTATE; s++) {
      for (int k = 0; k < nq_; k++) q_[s * nq_ + mj.qadr[k]] = S.q[s * nq_ + k];
      for (int k = 0; k < nv_; k++) {
        const int j = s * nv_ + mj.dofadr[k];
        qd_[j] = S.qd[s * nv_ + k];
        qdd_[j] = S.qdd[s * nv_ + k];
        tau_[j] = S.tau[s * nv_ + k];
      }
    }
  }
  // mj_rnea: tau in out()
  int rnea(long i) {
    const long s = i % NSTATE;
    mjData *d = d_.get();
    mju_copy(d->qpos, &q_[s * nq_], nq_);
    mju_copy(d->qvel, &qd_[s * nv_], nv_);
    mju_copy(d->qacc, &qdd_[s * nv_], nv_);
    mj_kinematics(mm_, d);
    mj_comPos(mm_, d);
    mj_comVel(mm_, d);
    mj_rne(mm_, d, 1, out_.data());
    return 0;
  }
  // mj_crba: M in data()->qM
  int crba(long i) {
    mjData *d = d_.get();
    mju_copy(d->qpos, &q_[(i % NSTATE) * nq_], nq_);
    mj_kinematics(mm_, d);
    mj_comPos(mm_, d);
    mj_crb(mm_, d);
    return 0;
  }
  // mj_fd: qdd in data()->qacc
  int fd(long i) {
    const long s = i % NSTATE;
    mjData *d = d_.get();
    mju_copy(d->qpos, &q_[s * nq_], nq_);
    mju_copy(d->qvel, &qd_[s * nv_], nv_);
    mj_kinematics(mm_, d);
    mj_comPos(mm_, d);
    mj_comVel(mm_, d);
    mj_rne(mm_, d, 0, d->qfrc_bias);
    mj_crb(mm_, d);
    mj_factorM(mm_, d);
    mju_sub(rhs_.data(), &tau_[s * nv_], d->qfrc_bias, nv_);
    mj_solveM(mm_, d, d->qacc, rhs_.data(), 1);
    return 0;
  }
  const double *out() const { return out_.data(); }
  mjData *data() { return d_.get(); }
  // throws if MuJoCo raised any warning so far
  void check_warnings(const std::string &what) const {
    for (int w = 0; w < mjNWARNING; w++)
      if (d_->warning[w].number)
        throw std::runtime_error(what + ": MuJoCo warning " + std::to_string(w));
  }

 private:
  const mjModel *mm_;
  std::unique_ptr<mjData, MjDataDeleter> d_;
  int nq_, nv_;
  std::vector<double> q_, qd_, qdd_, tau_, out_, rhs_;
};

struct MjDiff {
  double rnea = 0, crba = 0, fd = 0;  // max relative differences
  double max() const { return std::max({rnea, crba, fd}); }
};

// MuJoCo vs ours on all states, fext = 0 (fd: not with mimic joints)
MjDiff compare(const Model &md, const MjModel &mj, const States &S, jk_data *jd) {
  const jk_model *m = md.m.get();
  const int nq = S.nq, nv = S.nv;
  MjRun run(mj, S);
  const std::vector<double> nofext(6 * S.nb, 0.0);
  std::vector<double> ref(nv), M(nv * nv);
  std::vector<int> Mmap(nv * nv);
  for (int i = 0; i < nv; i++)
    for (int j = 0; j < nv; j++) Mmap[i * nv + j] = mj.dofadr[i] * nv + mj.dofadr[j];
  MjDiff e;
  for (int s = 0; s < NSTATE; s++) {
    const double *q = &S.q[s * nq], *qd = &S.qd[s * nv];
    if (jk_rnea(m, jd, q, qd, &S.qdd[s * nv], nofext.data(), ref.data()))
      throw std::runtime_error(md.name + ": jk_rnea failed in the MuJoCo check");
    run.rnea(s);
    e.rnea = std::max(e.rnea, rel_diff(run.out(), mj.dofadr, ref.data(), nv));
    if (jk_crba(m, jd, q)) throw std::runtime_error(md.name + ": jk_crba failed");
    run.crba(s);
    mj_fullM(mj.m.get(), M.data(), run.data()->qM);
    e.crba = std::max(e.crba, rel_diff(M.data(), Mmap, jd->M, nv * nv));
    if (m->nmimic) continue;  // jk_aba solves the coupled dynamics then
    if (jk_aba(m, jd, q, qd, &S.tau[s * nv], nofext.data(), ref.data()))
      throw std::runtime_error(md.name + ": jk_aba failed in the MuJoCo check");
    run.fd(s);
    e.fd = std::max(e.fd, rel_diff(run.data()->qacc, mj.dofadr, ref.data(), nv));
  }
  run.check_warnings(md.name + ": MuJoCo check");
  return e;
}

void print_diff(const Model &md, const char *what, const MjDiff &e) {
  std::fprintf(stderr,
               "jk_bench: %s: %s vs ours, max relative difference over %d states: rnea %.2g, "
               "crba %.2g, fd %.2g%s\n",
               md.name.c_str(), what, NSTATE, e.rnea, e.crba, e.fd,
               md.m->nmimic ? " (fd not compared: mimic joints)" : "");
}

void bench_mj(const Model &md, const States &S, jk_data *jd) {
  const MjDiff e = compare(md, *md.mj, S, jd);
  print_diff(md, "MuJoCo", e);
  if (e.max() > 1e-9) {
    // fusestatic re-diagonalises each fused inertia (mju_eig3, absolute
    // tolerance 1e-12): is that the difference?
    std::unique_ptr<MjModel> unfused = load_mujoco(md, false);
    MjDiff eu;
    if (unfused) {
      eu = compare(md, *unfused, S, jd);
      print_diff(md, "MuJoCo with fusestatic=\"false\" (not timed)", eu);
    }
    if (!unfused || eu.max() > 1e-9)
      std::fprintf(stderr, "jk_bench: %s: WARNING: MuJoCo's model differs from ours\n",
                   md.name.c_str());
  }

  MjRun run(*md.mj, S);
  line("mj_rnea", md, ns_per_call("mj_rnea", [&](long i) { return run.rnea(i); }));
  line("mj_crba", md, ns_per_call("mj_crba", [&](long i) { return run.crba(i); }));
  line("mj_fd", md, ns_per_call("mj_fd", [&](long i) { return run.fd(i); }));
  run.check_warnings(md.name + ": MuJoCo timing");
}
#endif

void bench(const Model &md) {
  const jk_model *m = md.m.get();
  const int nq = m->nq, nv = m->nv, nb = m->nbody;
  std::unique_ptr<jk_data, DataDeleter> dp(jk_data_create(m));
  if (!dp) throw std::runtime_error(md.name + ": cannot allocate jk_data");
  jk_data *d = dp.get();

  const States S = make_states(m);
  const int wbody = S.wbody;
  auto Q = [&](long i) { return &S.q[(i % NSTATE) * nq]; };
  auto V = [&](const std::vector<double> &x, long i) { return &x[(i % NSTATE) * nv]; };
  auto F = [&](long i) { return &S.fext[(i % NSTATE) * 6 * nb]; };
  std::vector<double> out(nv * (nv + 3));

  line("rnea", md, ns_per_call("rnea", [&](long i) {
         return jk_rnea(m, d, Q(i), V(S.qd, i), V(S.qdd, i), F(i), out.data());
       }));
  line("crba", md, ns_per_call("crba", [&](long i) { return jk_crba(m, d, Q(i)); }));
  line("aba", md, ns_per_call("aba", [&](long i) {
         return jk_aba(m, d, Q(i), V(S.qd, i), V(S.tau, i), F(i), out.data());
       }));
  line("gravity", md,
       ns_per_call("gravity", [&](long i) { return jk_gravity(m, d, Q(i), out.data()); }));
  line("induced", md, ns_per_call("induced", [&](long i) {
         return jk_induced(m, d, Q(i), V(S.qd, i), V(S.tau, i), 1, &wbody, F(i) + 6 * wbody,
                           out.data());
       }));

  if (md.kdl) bench_kdl(md, S);
#ifdef JK_HAVE_MUJOCO
  if (md.mj) bench_mj(md, S, d);
#endif
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<std::string> paths(argv + 1, argv + argc);
  if (paths.empty()) {
    for (const char *name : {"two_link", "leg3", "arm7", "lower_limb", "humanoid30"}) {
      std::string p = std::string(JK_URDF_DIR) + "/" + name + ".urdf";
      if (std::FILE *f = std::fopen(p.c_str(), "r")) {
        std::fclose(f);
        paths.push_back(p);
      }
    }
    if (paths.empty()) {
      std::fprintf(stderr, "jk_bench: no bundled models found in %s\n", JK_URDF_DIR);
      return 1;
    }
  }
#ifdef JK_HAVE_MUJOCO
  std::fprintf(stderr, "jk_bench: MuJoCo %d.%d.%d\n", mj_version() / 100, mj_version() / 10 % 10,
               mj_version() % 10);
#else
  std::fprintf(stderr, "jk_bench: built without MuJoCo (libmujoco-dev): no mj_* lines\n");
#endif
  try {
    // load everything first so that bad input leaves stdout empty
    std::vector<Model> models;
    for (const std::string &p : paths) models.push_back(load(p));
    for (const Model &md : models) bench(md);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "jk_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
