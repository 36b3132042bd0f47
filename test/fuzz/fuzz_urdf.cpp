// fuzz_urdf: URDF XML -> jk::model_from_urdf_string -> one RNEA.
// Invariants: the only exception is jk::UrdfError; a model that loads has
// consistent sizes and computes: jk_rnea at the neutral configuration, zero
// velocity and acceleration, no wrenches returns JK_OK with every effort
// finite.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "jk/dynamics.h"
#include "joint_kinetics/urdf_model.h"

// urdfdom 3.0.1 leaks the links of a URDF whose joints form a loop (a
// shared_ptr cycle child -> parent -> child, parseURDF returns NULL):
// corpus loop.urdf. Not this package's code.
extern "C" const char *__lsan_default_suppressions() { return "leak:liburdfdom_model\n"; }

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  jk_fuzz::silence_console_bridge();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string xml(reinterpret_cast<const char *>(data), size);
  jk::UrdfOptions opts;
  opts.warn = [](const std::string &) {};
  // the last byte picks the options, so that every base and the repair run
  const unsigned sel = size ? data[size - 1] : 0;
  opts.repair_inertia = sel & 1;
  opts.base_joint = (sel >> 1) % 5 == 3 ? "floating" : (sel >> 1) % 5 == 4 ? "planar" : "fixed";
  jk::ModelPtr m;
  try {
    m = jk::model_from_urdf_string(xml, opts);
  } catch (const jk::UrdfError &) {
    return 0;  // expected: a bad URDF, named
  }
  JK_FUZZ_CHECK(m != nullptr, "model_from_urdf_string returned no model and threw nothing");
  JK_FUZZ_CHECK(m->nbody >= 1 && m->nq >= 0 && m->nv >= 0 && m->nv <= m->nq,
                "sizes nbody %d nq %d nv %d", m->nbody, m->nq, m->nv);
  jk_data *d = jk_data_create(m.get());
  JK_FUZZ_CHECK(d != nullptr, "jk_data_create failed for a model that loaded");
  // a model without coordinates (one link) passes empty vectors, whose
  // data() may be NULL (the core once did memset(NULL, 0, 0) on it:
  // regressions/urdf/zero_dof_memset_null.urdf)
  std::vector<double> q(m->nq), zero(m->nv, 0.0), tau(m->nv, -1.0);
  jk_model_neutral(m.get(), q.data());
  JK_FUZZ_CHECK(std::all_of(q.begin(), q.begin() + m->nq, [](double x) { return std::isfinite(x); }), "neutral configuration not finite");
  const int rc = jk_rnea(m.get(), d, q.data(), zero.data(), zero.data(), nullptr, tau.data());
  JK_FUZZ_CHECK(rc == JK_OK, "jk_rnea at the neutral configuration: %s (%s)", jk_strerror(rc),
                d->error);
  for (int i = 0; i < m->nv; i++)
    JK_FUZZ_CHECK(std::isfinite(tau[i]), "effort %d of %d is %g", i, m->nv, tau[i]);
  jk_data_destroy(d);
  return 0;
}
