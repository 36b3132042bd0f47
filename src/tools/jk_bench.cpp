// jk_bench [MODEL.urdf ...]: nanoseconds per call of the core algorithms and
// of Orocos KDL's nearest equivalents on the same models, in the same run.
//
// stdout: one line per algorithm and model, "<algorithm> <model> <ns_per_call>"
// (model = file stem), nothing else; notes go to stderr. Without arguments the
// bundled models in JK_URDF_DIR that exist are run.
//
// Method: NSTATE fixed random states (fixed seed), called in turn; a warm-up
// that also sizes a batch to >= 10 ms; the median over NBATCH timed batches
// (std::chrono::steady_clock) divided by the batch size. Input conversion to
// KDL types happens before timing. Every call's status is checked.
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
// Models with floating or planar joints have no KDL counterpart: their kdl_*
// lines are left out (with a note on stderr).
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

struct Model {
  std::string name;  // file stem
  std::string path;
  jk::ModelPtr m;
  std::unique_ptr<jk::KdlModel> kdl;  // null: KDL cannot represent the model
};

std::string stem(const std::string &path) {
  size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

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
  return md;
}

void line(const std::string &algo, const Model &md, double ns) {
  std::printf("%s %s %.1f\n", algo.c_str(), md.name.c_str(), ns);
  std::fflush(stdout);
}

void bench(const Model &md) {
  const jk_model *m = md.m.get();
  const int nq = m->nq, nv = m->nv, nb = m->nbody;
  std::unique_ptr<jk_data, DataDeleter> dp(jk_data_create(m));
  if (!dp) throw std::runtime_error(md.name + ": cannot allocate jk_data");
  jk_data *d = dp.get();

  // fixed random states: q = neutral (+) random v, so multi-dof joints work too
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> q0(nq), v(nv), q(NSTATE * nq), qd(NSTATE * nv), qdd(NSTATE * nv),
      tau(NSTATE * nv), fext(NSTATE * 6 * nb, 0.0);
  jk_model_neutral(m, q0.data());
  const int wbody = nb - 1;  // the wrench acts on the last (a distal) body
  for (int s = 0; s < NSTATE; s++) {
    for (double &x : v) x = u(rng);
    jk_integrate_q(m, q0.data(), v.data(), 1.0, &q[s * nq]);
    for (int k = 0; k < nv; k++) {
      qd[s * nv + k] = 2 * u(rng);
      qdd[s * nv + k] = 5 * u(rng);
      tau[s * nv + k] = 10 * u(rng);
    }
    for (int c = 0; c < 6; c++) fext[(s * nb + wbody) * 6 + c] = 20 * u(rng);
  }
  auto Q = [&](long i) { return &q[(i % NSTATE) * nq]; };
  auto V = [&](const std::vector<double> &x, long i) { return &x[(i % NSTATE) * nv]; };
  auto F = [&](long i) { return &fext[(i % NSTATE) * 6 * nb]; };
  std::vector<double> out(nv * (nv + 3));

  line("rnea", md, ns_per_call("rnea", [&](long i) {
         return jk_rnea(m, d, Q(i), V(qd, i), V(qdd, i), F(i), out.data());
       }));
  line("crba", md, ns_per_call("crba", [&](long i) { return jk_crba(m, d, Q(i)); }));
  line("aba", md, ns_per_call("aba", [&](long i) {
         return jk_aba(m, d, Q(i), V(qd, i), V(tau, i), F(i), out.data());
       }));
  line("gravity", md,
       ns_per_call("gravity", [&](long i) { return jk_gravity(m, d, Q(i), out.data()); }));
  line("induced", md, ns_per_call("induced", [&](long i) {
         return jk_induced(m, d, Q(i), V(qd, i), V(tau, i), 1, &wbody, F(i) + 6 * wbody,
                           out.data());
       }));

  if (!md.kdl) return;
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
