// fuzz_bag: the bytes are one bag file.
// 1. jk::bag::read_trial (src/tools/bag_input.h) on urdf/leg3.urdf with
//    /joint_states and the wrench topic /force_plate/wrench on the foot:
//    either a Trial whose tables are consistent (columns as long as the
//    stamps, every number finite, the states' time strictly increasing from
//    0, a wrench table per topic with its ten columns), or a csv::Error
//    whose what() starts with the bag's path and is one line.
// 2. jk_analyze's whole run on it (test/fuzz/jk_analyze_main.cpp) with
//    --out, filtered, and with --out and --out-bag, --no-filter: exit status
//    0 or 1 (1 whenever read_trial refused the bag); on 1 no output exists;
//    on 0 the CSV reads back with 16 columns and one row per joint state,
//    and the output bag exists.
// Seeds: test/fuzz/make_bag_seeds.py.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "bag_input.h"
#include "csv.h"
#include "fuzz_common.h"
#include "joint_kinetics/urdf_model.h"

int jk_analyze_main(int argc, char **argv);

namespace {

std::string g_dir, g_input, g_out, g_out_bag, g_leg;
jk::ModelPtr g_model;

void cleanup() {
  for (const std::string &p : {g_input, g_out, g_out_bag}) std::remove(p.c_str());
  rmdir(g_dir.c_str());
}

void check_table(const jk::csv::Table &t, size_t columns) {
  JK_FUZZ_CHECK(t.names.size() == columns && t.columns.size() == columns, "%zu columns",
                t.columns.size());
  for (const std::vector<double> &c : t.columns) {
    JK_FUZZ_CHECK(c.size() == t.rows(), "ragged table");
    JK_FUZZ_CHECK(jk_fuzz::all_finite(c), "non-finite number accepted");
  }
  JK_FUZZ_CHECK(t.names[0] == "time", "first column %s", t.names[0].c_str());
}

// Returns the number of joint states, or -1 if the bag was refused.
long read_directly() {
  try {
    const jk::bag::Trial trial = jk::bag::read_trial(
        g_input, *g_model, "joint_states", {{"force_plate/wrench", "foot"}}, "",
        [](const std::string &) {});
    const jk::csv::Table &s = trial.states;
    JK_FUZZ_CHECK(s.names.size() == 4 || s.names.size() == 7, "%zu states columns", s.names.size());
    check_table(s, s.names.size());
    JK_FUZZ_CHECK(s.rows() == trial.stamps.size() && s.rows() > 0, "%zu rows, %zu stamps", s.rows(),
                  trial.stamps.size());
    JK_FUZZ_CHECK(s.columns[0][0] == 0.0, "time does not start at 0");
    for (size_t r = 1; r < s.rows(); r++)
      JK_FUZZ_CHECK(s.columns[0][r] > s.columns[0][r - 1], "time not increasing at row %zu", r);
    JK_FUZZ_CHECK(trial.wrenches.size() == 1, "%zu wrench tables", trial.wrenches.size());
    check_table(trial.wrenches[0], 10);
    return static_cast<long>(s.rows());
  } catch (const jk::csv::Error &e) {
    const std::string what = e.what();
    JK_FUZZ_CHECK(what.rfind(g_input, 0) == 0, "error does not name the bag: %s", what.c_str());
    return -1;
  }
}

// out_bag: also --out-bag (one run of the two: with and without it)
void run_analyze(bool filter, bool out_bag, long states) {
  std::vector<std::string> args = {"jk_analyze", "--urdf", g_leg, "--bag", g_input, "--wrench",
                                   "force_plate/wrench=foot", "--gravity", "0,-9.81,0",
                                   "--out", g_out};
  if (out_bag) args.insert(args.end(), {"--out-bag", g_out_bag});
  if (!filter) args.push_back("--no-filter");
  std::vector<char *> argv;
  for (std::string &a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  std::remove(g_out.c_str());
  std::remove(g_out_bag.c_str());
  const int rc = jk_analyze_main(static_cast<int>(args.size()), argv.data());
  JK_FUZZ_CHECK(rc == 0 || rc == 1, "jk_analyze exit status %d", rc);
  if (states < 0) JK_FUZZ_CHECK(rc == 1, "a bag read_trial refused was analysed");
  if (rc != 0) {
    JK_FUZZ_CHECK(access(g_out.c_str(), F_OK) != 0, "a failed run left its --out file");
    JK_FUZZ_CHECK(access(g_out_bag.c_str(), F_OK) != 0, "a failed run left its --out-bag file");
    return;
  }
  JK_FUZZ_CHECK(!out_bag || access(g_out_bag.c_str(), F_OK) == 0, "no --out-bag file");
  jk::csv::Table out;
  try {
    out = jk::csv::read(g_out);
  } catch (const jk::csv::Error &e) {
    JK_FUZZ_CHECK(false, "jk_analyze output does not read back: %s", e.what());
  }
  check_table(out, 16);
  JK_FUZZ_CHECK(static_cast<long>(out.rows()) == states, "%zu output rows for %ld states", out.rows(),
                states);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
  jk_fuzz::silence_console_bridge();
  g_dir = jk_fuzz::temp_dir("fuzz_bag");
  g_input = g_dir + "/input.bag";
  g_out = g_dir + "/out.csv";
  g_out_bag = g_dir + "/out.bag";
  g_leg = std::string(JK_SOURCE_DIR) + "/urdf/leg3.urdf";
  g_model = jk::model_from_urdf_file(g_leg);
  const double gravity[3] = {0, -9.81, 0};
  jk_model_set_gravity(g_model.get(), gravity);
  std::atexit(cleanup);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  jk_fuzz::write_file(g_input, data, size);
  const long states = read_directly();
  run_analyze(true, false, states);
  run_analyze(false, true, states);
  return 0;
}
