// jk_analyze: offline inverse dynamics of a recorded trial from CSV files.
// The contract (columns, filtering, errors) is DESIGN.md "jk_analyze CSV
// contract"; --help states it for users.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bag_input.h"
#include "bag_output.h"
#include "atomic_write.h"
#include "csv.h"
#include "gait.h"
#include "jk/dynamics.h"
#include "jk/filter.h"
#include "parallel.h"
#include "joint_kinetics/urdf_model.h"
#include "moving_base.h"
#include "node_params.h"

namespace {

// Winter's typical cutoff for gait kinematics (Winter 2009, sec. 3.4.4).
constexpr double kDefaultCutoffHz = 6.0;
// Second order run forward and backward: the 4th-order zero-lag filter of
// the biomechanics literature.
constexpr int kFilterOrder = 2;
// Largest relative deviation of a time step from the median step that still
// counts as uniform sampling.
constexpr double kUniformTolerance = 0.01;
// State times this close (in wrench sample steps) beyond the wrench time
// range count as inside: rounding of times printed to CSV, not extrapolation.
constexpr double kRangeSlack = 1e-6;
// Largest deviation of a given follower (<mimic>) value from the one computed
// from its master that still counts as consistent: drivers and encoders
// publish followers computed from the master and rounded (a few digits).
constexpr double kDefaultMimicTolerance = 1e-4;

const char kHelp[] =
    "usage: jk_analyze --urdf MODEL.urdf --states STATES.csv [--wrenches WRENCHES.csv]\n"
    "                  [--gravity GX,GY,GZ] [--cutoff HZ|auto | --no-filter] [--out OUT.csv]\n"
    "                  [--params NODE.yaml] [--world-frame FRAME] [--mimic-tolerance X]\n"
    "                  [--repair-inertia]\n"
    "       jk_analyze --urdf MODEL.urdf --bag TRIAL.bag [--joint-states TOPIC]\n"
    "                  [--wrench TOPIC=LINK ...] [--params NODE.yaml] [--gravity GX,GY,GZ]\n"
    "                  [--cutoff HZ|auto | --no-filter] [--out OUT.csv] [--out-bag OUT.bag]\n"
    "                  [--world-frame FRAME] [--mimic-tolerance X] [--repair-inertia]\n"
    "                  [--gait LINK ... --report DIR [gait options]]\n"
    "                  [--conventions FILE.yaml] [--sto OUT.sto]\n"
    "\n"
    "Inverse dynamics of a recorded trial: joint efforts and powers per sample.\n"
    "\n"
    "MODEL.urdf   the model: its root link is fixed to the world (world frame =\n"
    "             root link frame), or moved by a floating or planar root joint\n"
    "             (a moving base: the joint from the root link to the moving tree).\n"
    "             Other joints: revolute, continuous, prismatic; fixed joints are\n"
    "             welded (no column). A joint with <mimic> (a follower) moves with\n"
    "             its master: q = multiplier * q_master + offset, qd and qdd\n"
    "             multiplier times the master's.\n"
    "STATES.csv   header row, then one row per sample, columns in any order:\n"
    "             time (s, strictly increasing); q:<joint> for every moving joint\n"
    "             (rad or m; optional for a follower, see below); optional\n"
    "             qd:<joint> and qdd:<joint>. Given qd/qdd are used as they are;\n"
    "             missing ones are differentiated from the (filtered) positions\n"
    "             (second-order differences, any spacing).\n"
    "             Followers' q:, qd:, qdd: are optional; when given they are only\n"
    "             checked against the values computed from the master's columns as\n"
    "             read (a follower's qd: or qdd: needs the master's), and the\n"
    "             computed values are used.\n"
    "             A floating root joint J has q:J:x q:J:y q:J:z (m) q:J:qx q:J:qy\n"
    "             q:J:qz q:J:qw (unit quaternion, norm within 1e-3; either sign),\n"
    "             and optional qd:J:<c> and qdd:J:<c>, c in wx wy wz vx vy vz (the\n"
    "             child's body-frame [omega; v], all six or none); a planar one\n"
    "             q:J:x q:J:y q:J:theta, qd:, qdd: alike. Missing ones come from the\n"
    "             pose's derivatives (omega = 2 vec(conj(u) du/dt), v = R^T dp/dt).\n"
    "             Quaternions are normalised and made sign-continuous, angles (theta,\n"
    "             revolute q) unwrapped, before filtering.\n"
    "WRENCHES.csv optional; time (s, its own sampling), then per loaded link\n"
    "             fx:<link> fy:<link> fz:<link> (N, required), px: py: pz: (point of\n"
    "             application, m; default the link frame origin at that sample) and\n"
    "             mx: my: mz: (free moment, N m; each defaults to 0). World frame;\n"
    "             force and moment act ON the link. Values are interpolated\n"
    "             linearly at the state times; a state time outside the wrench\n"
    "             time range is an error (no extrapolation).\n"
    "--bag        instead of the CSV files: a ROS bag, read with the rosbag API\n"
    "             (never played back). Header stamps are the time base: output\n"
    "             time is s since the first joint state's stamp. The same analysis\n"
    "             as for CSV files follows: the joint states are STATES.csv's\n"
    "             q:<joint> (JointState.velocity, when every message has it, its\n"
    "             qd:<joint>); each wrench topic a WRENCHES.csv at its own stamps.\n"
    "             A URDF's own floating or planar root joint: its coordinates from\n"
    "             the pose of its child link in the URDF's root link in the bag's tf.\n"
    "--joint-states TOPIC\n"
    "             the sensor_msgs/JointState topic (default /joint_states).\n"
    "--wrench TOPIC=LINK\n"
    "             (repeatable) geometry_msgs/WrenchStamped acting ON LINK, as the\n"
    "             node's ~external_wrenches: header.frame_id is the frame it is\n"
    "             expressed in and about whose origin; a URDF link (placed by the\n"
    "             joint positions interpolated at the wrench's stamp; samples\n"
    "             outside the joint states' span are dropped, with a warning) or a\n"
    "             frame of the bag's /tf, /tf_static at the stamp. A relative TOPIC\n"
    "             is in the global namespace.\n"
    "--out-bag    also the node's output topics, stamped with the input stamps:\n"
    "             /joint_efforts, /joint_powers, /joint_kinetics (the effort split\n"
    "             into inertial, velocity, gravity, external), and\n"
    "             /reaction_wrenches/<joint> (child link frame). Written only when\n"
    "             complete, like --out; with --out-bag and no --out, no CSV.\n"
    "--params     the node's parameter file (config/kinetics.yaml format):\n"
    "             external_wrenches (as --wrench), gravity, cutoff_hz (0 = no\n"
    "             filtering), filter_order (of each pass), mimic_tolerance;\n"
    "             world_frame (as --world-frame). Live-only keys set to\n"
    "             other than the node's defaults, and unknown keys, are warned\n"
    "             about and ignored. Flags override the file; --wrench replaces its\n"
    "             list.\n"
    "--world-frame FRAME\n"
    "             a moving base, as the node's ~world_frame: the root link of the\n"
    "             (fixed-root) URDF moves in FRAME on a floating joint named\n"
    "             <root link>_root. With --bag its pose is looked up in the bag's\n"
    "             tf at each joint state's stamp (exact stamp; an error naming the\n"
    "             frame and stamp if tf has none), and tf-frame wrenches are\n"
    "             looked up in FRAME; with --states its columns are the floating\n"
    "             root's (above). The output then has its residual columns (and\n"
    "             --out-bag /base_residual).\n"
    "--gravity    world-frame gravity in m/s^2 (default 0,0,-9.81).\n"
    "--cutoff HZ  zero-lag Butterworth low-pass: a 2nd-order filter run forward and\n"
    "             backward, designed so the combined response is -3 dB at HZ\n"
    "             (Winter's correction). Default 6 Hz, Winter's typical value for\n"
    "             gait. Applied alike to the positions and to the wrenches (matched\n"
    "             filtering), each at its own sampling rate; a wrench is filtered as\n"
    "             its force and its moment about the world origin, so a centre of\n"
    "             pressure is never filtered directly. Needs uniform sampling: time\n"
    "             steps within 1% of the median step.\n"
    "--cutoff auto\n"
    "             choose the cutoff by Winter's residual analysis of each position\n"
    "             column (the lowest of theirs, for positions and wrenches alike),\n"
    "             said on stderr with each column's noise estimate.\n"
    "--no-filter  no filtering (then time steps may vary).\n"
    "--out        output file, written only when complete (default stdout).\n"
    "--mimic-tolerance X\n"
    "             largest |given - computed| of a follower's value (rad or m; the\n"
    "             same number in rad/s, m/s and per s^2 for qd:, qdd:) still taken\n"
    "             as consistent, else an error. Default 1e-4: encoders and drivers\n"
    "             publish followers computed from the master, rounded.\n"
    "--repair-inertia\n"
    "             replace a physically impossible body inertia (not positive\n"
    "             semi-definite, or breaking the triangle inequality) by the\n"
    "             isotropic one of the same trace, and say what changed on stderr;\n"
    "             without it a non-positive-semi-definite inertia is an error.\n"
    "\n"
    "Output CSV: time, tau:<joint> (N m or N; the effort the parent applies to the\n"
    "child about/along the URDF axis), power:<joint> (W, tau*qd, positive =\n"
    "generation), then the q:, qd:, qdd: used; 17 significant digits. A root\n"
    "joint J comes first, with its components (tau:J:wx ... tau:J:vz): its tau is\n"
    "the residual wrench, what the world would have to apply to the root link\n"
    "(root axes, about its origin) to make the motion and the wrenches\n"
    "consistent; ~0 on a consistent trial. Every\n"
    "moving joint has columns, followers too (their q, qd, qdd computed from the\n"
    "master). A master's tau is the generalized force of its coordinate: its own\n"
    "effort plus multiplier * each follower's (virtual work); a follower's tau is\n"
    "what its own joint transmits, so a follower's power is part of its master's\n"
    "(sum only the independent joints' powers for the total).\n"
    "\n"
    "Warnings (a wrench on a link fixed to the world, which loads no joint and is\n"
    "ignored; the model's impossible inertias, repairs, ignored URDF elements) go\n"
    "to stderr as \"jk_analyze: warning: ...\" lines. So does gravity parallel to\n"
    "every joint axis (it then changes no effort: a y-up model with the default\n"
    "z-down gravity).\n"
    "\n"
    "Exit status: 0 success, 1 bad data or model (one line on stderr naming file,\n"
    "line and column; for a bag the topic and the message's stamp), 2 bad command\n"
    "line. Nothing is written on failure (neither --out nor --out-bag).\n"
    "\n";

// A command-line problem: exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string urdf, states, wrenches, out;
  std::string bag, joint_states = "/joint_states", out_bag, params;
  std::string world_frame;  // --world-frame: "" fixed base, else the root's floating joint
  bool have_world_frame = false;
  std::vector<jk::bag::WrenchTopic> bag_wrenches;  // --wrench TOPIC=LINK, in order
  bool have_gravity = false;
  double gravity[3] = {0, 0, 0};
  bool have_cutoff = false;
  bool auto_cutoff = false;  // --cutoff auto: chosen by residual analysis
  double cutoff_hz = kDefaultCutoffHz;
  int filter_order = kFilterOrder;
  bool filter = true;
  bool have_mimic_tolerance = false;
  double mimic_tolerance = kDefaultMimicTolerance;
  bool repair_inertia = false;
  jk::gait::Options gait;  // --gait, --report, --conventions, --sto, ...
};

// One line, whatever the message holds, and a readable one: a run of more
// than kLongWord characters without a space (a 10 MB cell or column name
// quoted in the message) keeps its start and end and says how long it was.
constexpr std::size_t kLongWord = 120;
void report(const std::string &what) {
  std::string line;
  for (std::size_t at = 0; at < what.size();) {
    std::size_t end = what.find_first_of(" \n", at);
    if (end == std::string::npos) end = what.size();
    if (end - at > kLongWord)
      line += what.substr(at, 60) + "...(" + std::to_string(end - at) + " characters)..." +
              what.substr(end - 20, 20);
    else
      line.append(what, at, end - at);
    if (end < what.size()) line += ' ';  // newlines too: one line
    at = end + 1;
  }
  std::fprintf(stderr, "jk_analyze: %s\n", line.c_str());
}

void warn(const std::string &what) { report("warning: " + what); }

// A number for messages: short, but never rounded to a misleading value.
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// Comma-separated finite numbers, exactly `count` of them.
std::vector<double> parse_numbers(const std::string &opt, const std::string &text,
                                  std::size_t count) {
  std::vector<double> v;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = text.find(',', begin);
    const std::string cell = text.substr(begin, comma - begin);
    char *end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (cell.empty() || *end != '\0' || !std::isfinite(x))
      throw UsageError(opt + ": \"" + cell + "\" is not a finite number");
    v.push_back(x);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (v.size() != count)
    throw UsageError(opt + " takes " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(v.size()));
  return v;
}

// Do a and b name one file (or the same path)? False if either is empty.
bool same_file(const std::string &a, const std::string &b) {
  if (a.empty() || b.empty()) return false;
  if (a == b) return true;
  struct stat sa, sb;
  return stat(a.c_str(), &sa) == 0 && stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

void set_gait_option(Options *o, const std::string &arg, const std::string &value) {
  try {
    jk::gait::set_option(&o->gait, arg, value);
  } catch (const std::invalid_argument &e) {
    throw UsageError(e.what());
  }
}

// Returns false when --help was asked for.
bool parse_args(int argc, char **argv, Options *o) {
  const std::vector<std::string> valued{
      "--urdf", "--states", "--wrenches", "--gravity",  "--cutoff", "--out", "--mimic-tolerance",
      "--bag",  "--joint-states", "--wrench", "--params", "--out-bag", "--world-frame"};
  const std::vector<std::string> flags{"--no-filter", "--repair-inertia"};
  std::vector<std::string> seen;
  for (int i = 1; i < argc; i++) {
    std::string arg = argv[i], value;
    if (arg == "--help" || arg == "-h") return false;
    if (arg.compare(0, 2, "--") != 0) throw UsageError("unexpected argument \"" + arg + "\"");
    const std::size_t eq = arg.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = arg.substr(eq + 1);
      arg.resize(eq);
    }
    const bool gait = jk::gait::takes_value(arg) || jk::gait::is_flag(arg);
    const bool takes_value =
        std::find(valued.begin(), valued.end(), arg) != valued.end() || jk::gait::takes_value(arg);
    const bool is_flag =
        std::find(flags.begin(), flags.end(), arg) != flags.end() || jk::gait::is_flag(arg);
    if (!takes_value && !is_flag) throw UsageError("unknown option " + arg);
    // --wrench is repeatable (one per topic), and so are some gait options
    if (arg != "--wrench" && !jk::gait::repeatable(arg) && std::find(seen.begin(), seen.end(), arg) != seen.end())
      throw UsageError("option " + arg + " given twice");
    seen.push_back(arg);
    if (is_flag && inline_value) throw UsageError(arg + " takes no value");
    if (gait && is_flag) {
      set_gait_option(o, arg, "");
      continue;
    }
    if (is_flag) {
      if (arg == "--no-filter") o->filter = false;
      else o->repair_inertia = true;
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc || std::string(argv[i + 1]).compare(0, 2, "--") == 0)
        throw UsageError("option " + arg + " needs a value");
      value = argv[++i];
    }
    if (value.empty()) throw UsageError("option " + arg + " needs a non-empty value");
    if (gait) set_gait_option(o, arg, value);
    else if (arg == "--urdf") o->urdf = value;
    else if (arg == "--states") o->states = value;
    else if (arg == "--wrenches") o->wrenches = value;
    else if (arg == "--out") o->out = value;
    else if (arg == "--bag") o->bag = value;
    else if (arg == "--joint-states") o->joint_states = value;
    else if (arg == "--params") o->params = value;
    else if (arg == "--out-bag") o->out_bag = value;
    else if (arg == "--world-frame") o->world_frame = value, o->have_world_frame = true;
    else if (arg == "--wrench") {
      const std::size_t at = value.find('=');
      if (at == 0 || at == std::string::npos || at + 1 == value.size())
        throw UsageError("--wrench takes TOPIC=LINK, got \"" + value + "\"");
      const jk::bag::WrenchTopic w{jk::bag::global_topic(value.substr(0, at)), value.substr(at + 1)};
      for (const jk::bag::WrenchTopic &x : o->bag_wrenches)
        if (x.topic == w.topic) throw UsageError("--wrench: topic " + w.topic + " given twice");
      o->bag_wrenches.push_back(w);
    } else if (arg == "--gravity") {
      const std::vector<double> g = parse_numbers(arg, value, 3);
      std::copy(g.begin(), g.end(), o->gravity);
      o->have_gravity = true;
    } else if (arg == "--mimic-tolerance") {
      o->mimic_tolerance = parse_numbers(arg, value, 1)[0];
      if (!(o->mimic_tolerance >= 0)) throw UsageError("--mimic-tolerance must be >= 0");
      o->have_mimic_tolerance = true;
    } else {  // --cutoff
      o->have_cutoff = true;
      o->auto_cutoff = value == "auto";
      if (o->auto_cutoff) continue;
      o->cutoff_hz = parse_numbers(arg, value, 1)[0];
      if (!(o->cutoff_hz > 0)) throw UsageError("--cutoff must be > 0 Hz (or auto)");
    }
  }
  if (o->have_cutoff && !o->filter) throw UsageError("--cutoff and --no-filter exclude each other");
  if (o->urdf.empty()) throw UsageError("--urdf is required");
  if (o->bag.empty()) {
    if (o->states.empty()) throw UsageError("--states is required (or --bag)");
    for (const char *opt : {"--joint-states", "--wrench", "--out-bag"})
      if (std::find(seen.begin(), seen.end(), opt) != seen.end())
        throw UsageError(std::string(opt) + " needs --bag");
  } else {
    if (!o->states.empty() || !o->wrenches.empty())
      throw UsageError("--bag replaces --states and --wrenches: give one or the other");
    if (same_file(o->out_bag, o->bag) || same_file(o->out, o->bag))
      throw UsageError("the output would overwrite the input bag " + o->bag);
  }
  if (!o->out.empty() && same_file(o->out, o->out_bag))
    throw UsageError("--out and --out-bag name the same file");
  try {
    jk::gait::check_options(o->gait, !o->wrenches.empty() || !o->bag.empty());
  } catch (const std::invalid_argument &e) {
    throw UsageError(e.what());
  }
  return true;
}

// A moving joint of the model, in velocity-coordinate order. A follower
// (<mimic>) has q = mult * q_master + offset, master the index in the joint
// list of its independent master (the model composes chains of mimics).
struct Joint {
  std::string name;
  int qadr, dof;
  int master = -1;  // -1: independent
  double mult = 1, offset = 0;
};

std::vector<Joint> moving_joints(const jk_model &m, const std::string &urdf,
                                 const jk::base::Root &root) {
  std::vector<Joint> joints;
  const int first = root.body + 1;  // the first body of a 1-dof joint
  for (int b = first; b < m.nbody; b++) {
    if (m.body_nv[b] != 1)
      throw std::runtime_error(urdf + ": joint '" + m.body_jntname[b] + "' has " +
                               std::to_string(m.body_nv[b]) +
                               " coordinates: jk_analyze supports 1-dof joints (revolute, "
                               "continuous, prismatic) and a floating or planar root joint");
    joints.push_back({m.body_jntname[b], m.body_qadr[b], m.body_dofadr[b]});
  }
  // every body from `first` on is a moving joint, so joint j is body j + first
  for (std::size_t j = 0; j < joints.size(); j++) {
    const int b = static_cast<int>(j) + first;
    if (m.body_mimic[b] < 0) continue;
    joints[j].master = m.body_mimic[b] - first;
    joints[j].mult = m.body_mimic_mult[b];
    joints[j].offset = m.body_mimic_offset[b];
  }
  if (joints.empty() && !root.body)
    throw std::runtime_error(urdf + ": the model has no moving joints");
  return joints;
}

// "q:knee" -> ("q", "knee") if the prefix is one of `prefixes`.
bool split_name(const std::string &name, const std::vector<std::string> &prefixes,
                std::string *prefix, std::string *rest) {
  const std::size_t colon = name.find(':');
  if (colon == std::string::npos) return false;
  *prefix = name.substr(0, colon);
  *rest = name.substr(colon + 1);
  return std::find(prefixes.begin(), prefixes.end(), *prefix) != prefixes.end();
}

int time_column(const jk::csv::Table &t) {
  const int c = t.find("time");
  if (c < 0) t.fail_header_row("missing column \"time\"");
  return c;
}

// Median time step, after checking that time increases strictly, that there
// are at least min_rows rows (needed `for_what`) and, when filtering, that
// sampling is uniform.
double check_time(const jk::csv::Table &t, int tc, std::size_t min_rows, const char *for_what,
                  bool uniform) {
  const std::vector<double> &time = t.columns[tc];
  if (t.rows() < min_rows)
    t.fail_table(std::to_string(t.rows()) + " data rows, need at least " +
                             std::to_string(min_rows) + " " + for_what);
  std::vector<double> steps;
  for (std::size_t r = 1; r < time.size(); r++) {
    if (!(time[r] > time[r - 1]))
      t.fail_cell(r, tc, "time " + num(time[r]) + " s is not after the previous row's " +
                             num(time[r - 1]) + " s (time must increase strictly)");
    steps.push_back(time[r] - time[r - 1]);
  }
  if (steps.empty()) return 0;
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  if (uniform)
    for (std::size_t k = 0; k < steps.size(); k++)
      if (std::fabs(steps[k] - median) > kUniformTolerance * median)
        t.fail_cell(k + 1, tc,
                    "time step " + num(steps[k]) + " s differs from the median step " +
                        num(median) +
                        " s by more than 1%: filtering needs uniform sampling "
                        "(resample the data, or use --no-filter)");
  return median;
}

// Zero-lag low-pass of every listed column in place, at the file's rate.
void filter_columns(const jk::csv::Table &t, double step, double cutoff_hz, int order,
                    std::vector<std::vector<double>> *cols) {
  const double fs = 1.0 / step;
  jk_butter f;
  if (jk_butter_lowpass_zerolag(&f, order, cutoff_hz, fs) != JK_OK)
    t.fail_table("cutoff " + num(cutoff_hz) + " Hz is not below the Nyquist frequency " +
                 num(fs / 2) + " Hz of this " + (t.row_where ? "topic" : "file") + "'s sampling");
  // the columns are independent: a range of them on each core, each with
  // its work array (parallel.h: the first failure is the one reported)
  jk::for_each_range(cols->size(), 1, [&](std::size_t c0, std::size_t c1) {
    std::vector<double> work(JK_FILTFILT_WORK(t.rows()));
    for (std::size_t c = c0; c < c1; c++) {
      std::vector<double> &x = (*cols)[c];
      const int rc = jk_filtfilt(&f, x.data(), static_cast<int>(x.size()), x.data(), work.data());
      if (rc != JK_OK) t.fail_table(std::string("filtering failed: ") + jk_strerror(rc));
    }
  });
}

// The position columns of t as they are filtered: q:<joint> of a revolute
// joint unwrapped, a floating or planar root's coordinates made continuous
// (moving_base.h); the other columns empty. The residual analysis and
// read_states both see these: a wrap of 2 pi or a quaternion's sign flip is
// no signal.
std::vector<std::vector<double>> continuous_positions(const jk::csv::Table &t, const jk_model &m,
                                                      const jk::base::Root &root) {
  std::vector<std::vector<double>> x(t.names.size());
  for (std::size_t c = 0; c < t.names.size(); c++) {
    if (t.names[c].compare(0, 2, "q:") != 0) continue;
    x[c] = t.columns[c];
    const int b = jk_model_joint(&m, t.names[c].c_str() + 2);
    if (b > 0 && m.body_jnttype[b] == JK_JOINT_REVOLUTE) jk::base::unwrap(&x[c]);
  }
  std::vector<int> col;
  for (const std::string &c : root.q_suffix) col.push_back(t.find("q:" + root.joint + ":" + c));
  if (col.empty() || *std::min_element(col.begin(), col.end()) < 0) return x;  // (read_states says)
  std::vector<std::vector<double>> q;
  for (int c : col) q.push_back(std::move(x[c]));
  jk::base::make_continuous(t, root, col, &q);
  for (std::size_t k = 0; k < col.size(); k++) x[col[k]] = std::move(q[k]);
  return x;
}

// rms of x about its least-squares straight line (uniform samples)
double rms_about_line(const std::vector<double> &x) {
  const double n = static_cast<double>(x.size()), tm = (n - 1) / 2;
  double xm = 0, sxt = 0, stt = 0;
  for (double v : x) xm += v / n;
  for (std::size_t i = 0; i < x.size(); i++) {
    sxt += (static_cast<double>(i) - tm) * (x[i] - xm);
    stt += (static_cast<double>(i) - tm) * (static_cast<double>(i) - tm);
  }
  const double b = stt > 0 ? sxt / stt : 0;
  double ss = 0;
  for (std::size_t i = 0; i < x.size(); i++) {
    const double e = x[i] - xm - b * (static_cast<double>(i) - tm);
    ss += e * e;
  }
  return std::sqrt(ss / n);
}

// A position column whose motion is not above its noise -- a constant (a
// floating root's unused coordinates, a quaternion that never turns), a
// straight line, a joint at rest measured with noise: rms about its
// least-squares line at most this many times the analysis' noise estimate
// (pure noise gives ~1), plus 1e-12 of its size for rounding -- says nothing
// of where a signal ends: its residual lies on the noise floor from the
// lowest cutoff on, and as the lowest of the columns it would pull the
// cutoff down to the search's floor.
constexpr double kSignalOverNoise = 2.0;

// --cutoff auto: Winter's residual analysis (jk_residual_cutoff) of every
// position column (as continuous_positions gives it), and the lowest of
// their cutoffs for all of them and the wrenches; columns without motion
// above their noise (kSignalOverNoise) are analysed and reported but not
// used, and with none left the default cutoff is taken. Matched filtering
// needs one cutoff, and the moments need the accelerations, whose noise
// grows with the cutoff's 2.5th power while the analysis balances the
// positions' errors: of the columns' cutoffs the lowest errs on the side
// that matters for kinetics (measured in docs/jk_analyze.md: the highest
// doubled the hip's error). The search stays below 0.4 times the lowest
// sampling rate, so that the wrenches can take the cutoff too. Said on
// stderr, per column.
double residual_cutoff(const jk::csv::Table &states, const std::vector<jk::csv::Table> &wrenches,
                       int order, const jk_model &m, const jk::base::Root &root) {
  const int tc = time_column(states);
  const double step = check_time(states, tc, 3, "to choose a cutoff (--cutoff auto)", true);
  double max_hz = 0.4 / step;
  for (const jk::csv::Table &w : wrenches)
    max_hz = std::min(max_hz, 0.4 / check_time(w, time_column(w), 2, "to interpolate", true));
  std::vector<double> work(JK_RESIDUAL_WORK(states.rows()));
  const std::vector<std::vector<double>> q = continuous_positions(states, m, root);
  double chosen = std::numeric_limits<double>::infinity();
  std::string per_column;
  bool analysed = false;
  for (std::size_t c = 0; c < states.names.size(); c++) {
    if (states.names[c].compare(0, 2, "q:") != 0) continue;
    jk_residual_fit fit;
    const int rc = jk_residual_cutoff(q[c].data(), static_cast<int>(states.rows()),
                                      1.0 / step, order, max_hz, work.data(), &fit);
    if (rc != JK_OK)
      states.fail_header(c, std::string("--cutoff auto: residual analysis failed: ") +
                                jk_strerror(rc));
    analysed = true;
    double size = 0;
    for (double v : q[c]) size = std::max(size, std::fabs(v));
    const bool moves = rms_about_line(q[c]) > kSignalOverNoise * fit.noise_rms + 1e-12 * size;
    if (moves) chosen = std::min(chosen, fit.cutoff_hz);
    per_column += (per_column.empty() ? "" : ", ") + states.names[c] + " " +
                  num(fit.cutoff_hz) + " Hz (noise rms " + num(fit.noise_rms) +
                  (moves ? ")" : "; not used: no motion above its noise)");
  }
  if (!analysed) return kDefaultCutoffHz;  // read_states names the missing columns
  if (!std::isfinite(chosen)) {
    report("--cutoff auto: " + num(kDefaultCutoffHz) +
           " Hz, the default: no position column moves above its noise (residual analysis: " +
           per_column + ")");
    return kDefaultCutoffHz;
  }
  report("--cutoff auto: " + num(chosen) +
         " Hz, the lowest of the positions' residual-analysis cutoffs (Winter 2009, "
         "sec. 3.4.4.3; noise line fitted over " + num(max_hz / 2) + ".." + num(max_hz) +
         " Hz): " + per_column);
  return chosen;
}

// Positions, velocities and accelerations used, per joint, per sample.
struct Kinematics {
  std::vector<double> time;
  std::vector<std::vector<double>> q, qd, qdd;  // [joint][sample]
  // a floating or planar root joint: [coordinate][sample], nq / nv of it
  std::vector<std::vector<double>> root_q, root_qd, root_qdd;
};

// t: STATES.csv as read, or the bag reader's equivalent.
Kinematics read_states(const jk::csv::Table &t, const Options &o, const jk_model &m,
                       const std::vector<Joint> &joints, const jk::base::Root &root) {
  const int tc = time_column(t);
  // column of each (order, joint), -1 if absent; order 0 q, 1 qd, 2 qdd
  const std::vector<std::string> prefixes{"q", "qd", "qdd"};
  std::vector<std::array<int, 3>> col(joints.size(), {{-1, -1, -1}});
  // the root joint's: (order, coordinate)
  std::array<std::vector<int>, 3> root_col{std::vector<int>(root.nq(), -1),
                                           std::vector<int>(root.nv(), -1),
                                           std::vector<int>(root.nv(), -1)};
  for (std::size_t c = 0; c < t.names.size(); c++) {
    if (static_cast<int>(c) == tc) continue;
    std::string prefix, joint;
    if (!split_name(t.names[c], prefixes, &prefix, &joint))
      t.fail_header(c, "unknown column (expected time, q:<joint>, qd:<joint> or qdd:<joint>)");
    const std::size_t order = std::find(prefixes.begin(), prefixes.end(), prefix) - prefixes.begin();
    int coordinate;
    try {
      coordinate = jk::base::coordinate(root, joint, order > 0);
    } catch (const std::invalid_argument &e) {
      t.fail_header(c, e.what());
    }
    if (coordinate >= 0) {
      root_col[order][coordinate] = static_cast<int>(c);
      continue;
    }
    int dof;
    try {
      dof = jk::joint_dof(m, joint);
    } catch (const jk::UrdfError &e) {
      t.fail_header(c, std::string(e.what()) + " in " + o.urdf);
    }
    for (std::size_t j = 0; j < joints.size(); j++)
      if (joints[j].dof == dof) col[j][order] = static_cast<int>(c);
  }
  bool differentiate = false;
  for (std::size_t j = 0; j < joints.size(); j++) {
    if (joints[j].master >= 0) continue;  // computed from the master
    if (col[j][0] < 0)
      t.fail_header_row("missing column \"q:" + joints[j].name + "\" (every moving joint " +
                        (m.nmimic ? "that follows no other (<mimic>) " : "of the model ") +
                        "needs one)");
    differentiate = differentiate || col[j][1] < 0 || col[j][2] < 0;
  }
  // the root joint: every position coordinate; qd, qdd all or none
  const char *const order_name[3] = {"q", "qd", "qdd"};
  std::array<bool, 3> root_given{};
  for (int order = 0; order < 3 && root.body; order++) {
    const std::vector<int> &rc = root_col[order];
    root_given[order] = *std::max_element(rc.begin(), rc.end()) >= 0;
    if (order > 0 && !root_given[order]) continue;
    const std::vector<std::string> &suffix = order ? root.v_suffix : root.q_suffix;
    for (std::size_t c = 0; c < rc.size(); c++)
      if (rc[c] < 0)
        t.fail_header_row("missing column \"" + std::string(order_name[order]) + ":" +
                          root.joint + ":" + suffix[c] + "\" (the root joint '" + root.joint +
                          "' needs " + (order ? "all or none of its " : "all of its ") +
                          order_name[order] + " components)");
  }
  differentiate = differentiate || (root.body && !(root_given[1] && root_given[2]));
  // a follower's derivative is checked against its master's as given; a
  // differentiated (and filtered) one carries errors no tolerance can bound
  for (std::size_t j = 0; j < joints.size(); j++) {
    const Joint &f = joints[j];
    for (int order = 1; order < 3 && f.master >= 0; order++)
      if (col[j][order] >= 0 && col[f.master][order] < 0)
        t.fail_header(col[j][order],
                      "joint '" + f.name + "' follows '" + joints[f.master].name +
                          "' (<mimic>), whose " + order_name[order] +
                          " is not given: a follower's " + order_name[order] +
                          " can only be checked against its master's column " +
                          order_name[order] + ":" + joints[f.master].name +
                          " (give it, or drop this column)");
  }
  const double step =
      check_time(t, tc, differentiate ? 3 : 1, "to differentiate the positions", o.filter);

  // given follower values must match the ones computed from the master's
  // columns as read (before filtering): q = mult q_master + offset, its
  // derivatives mult times the master's
  for (std::size_t j = 0; j < joints.size(); j++) {
    const Joint &f = joints[j];
    if (f.master < 0) continue;
    for (int order = 0; order < 3; order++) {
      if (col[j][order] < 0) continue;
      const std::vector<double> &given = t.columns[col[j][order]];
      const std::vector<double> &master = t.columns[col[f.master][order]];
      for (std::size_t r = 0; r < t.rows(); r++) {
        const double expected = f.mult * master[r] + (order == 0 ? f.offset : 0.0);
        if (!(std::fabs(given[r] - expected) <= o.mimic_tolerance))
          t.fail_cell(r, col[j][order],
                      "joint '" + f.name + "' follows '" + joints[f.master].name +
                          "' (<mimic>: q = " + num(f.mult) + " q_master + " + num(f.offset) +
                          "): given " + num(given[r]) + ", expected " + num(expected) +
                          " from " + order_name[order] + ":" + joints[f.master].name + " = " +
                          num(master[r]) + " (difference " +
                          num(std::fabs(given[r] - expected)) + " > --mimic-tolerance " +
                          num(o.mimic_tolerance) + ")");
      }
    }
  }

  // the independent joints' values: as given, filtered, differentiated; the
  // followers' are then computed from them (below)
  Kinematics k;
  k.time = t.columns[tc];
  const std::size_t n = t.rows();
  std::vector<std::size_t> independent;
  std::vector<std::vector<double>> cont = continuous_positions(t, m, root), qi;
  for (std::size_t j = 0; j < joints.size(); j++)
    if (joints[j].master < 0) {
      independent.push_back(j);
      qi.push_back(std::move(cont[col[j][0]]));
    }
  // the root's pose coordinates, filtered with the joints
  for (int c : root_col[0]) qi.push_back(std::move(cont[c]));
  if (o.filter && n >= 2) filter_columns(t, step, o.cutoff_hz, o.filter_order, &qi);
  if (root.body) {
    k.root_q.assign(qi.end() - root.nq(), qi.end());
    qi.resize(qi.size() - root.nq());
    jk::base::renormalise(root, &k.root_q);
  }
  // the independent joints' columns are moved in, or assigned below; only
  // the followers' are filled here (a whole trial's worth each)
  k.q.resize(joints.size());
  k.qd.resize(joints.size());
  k.qdd.resize(joints.size());
  for (std::size_t j = 0; j < joints.size(); j++)
    if (joints[j].master >= 0) k.q[j] = k.qd[j] = k.qdd[j] = std::vector<double>(n, 0.0);
  for (std::size_t i = 0; i < independent.size(); i++) k.q[independent[i]] = std::move(qi[i]);
  // differentiate against time since the start (see jk_diff on precision)
  std::vector<double> t0(k.time);
  for (double &x : t0) x -= k.time[0];
  using Diff = int (*)(const double *, const double *, int, double *);
  const auto differentiated = [&](const std::vector<double> &x, Diff diff,
                                  const std::string &name) {
    std::vector<double> dx(n);
    const int rc = diff(t0.data(), x.data(), static_cast<int>(n), dx.data());
    if (rc != JK_OK) t.fail_table("differentiating q:" + name + " failed: " + jk_strerror(rc));
    return dx;
  };
  // a given column as it is, else the derivative of the position used
  const auto derivative = [&](std::size_t j, int column, Diff diff) {
    return column >= 0 ? t.columns[column] : differentiated(k.q[j], diff, joints[j].name);
  };
  for (std::size_t j : independent) {
    k.qd[j] = derivative(j, col[j][1], jk_diff);
    k.qdd[j] = derivative(j, col[j][2], jk_diff2);
  }
  // the root: given velocities as they are, else from the pose's derivatives
  for (int order = 1; order < 3 && root.body; order++) {
    std::vector<std::vector<double>> &x = order == 1 ? k.root_qd : k.root_qdd;
    for (int c : root_col[order])
      if (c >= 0) x.push_back(t.columns[c]);
  }
  if (root.body && !(root_given[1] && root_given[2])) {
    std::vector<std::vector<double>> dq, ddq;
    for (int c = 0; c < root.nq(); c++) {
      const std::string name = root.joint + ":" + root.q_suffix[c];
      dq.push_back(differentiated(k.root_q[c], jk_diff, name));
      ddq.push_back(differentiated(k.root_q[c], jk_diff2, name));
    }
    jk::base::rates(root, k.root_q, dq, ddq, root_given[1] ? nullptr : &k.root_qd,
                    root_given[2] ? nullptr : &k.root_qdd);
  }
  // followers exactly consistent with the values used for their masters,
  // by the core's own mapping
  if (m.nmimic > 0) {
    std::vector<double> q(m.nq), qd(m.nv), qdd(m.nv);
    for (std::size_t r = 0; r < n; r++) {
      for (std::size_t j : independent) {
        q[joints[j].qadr] = k.q[j][r];
        qd[joints[j].dof] = k.qd[j][r];
        qdd[joints[j].dof] = k.qdd[j][r];
      }
      jk_mimic_q(&m, q.data());
      jk_mimic_v(&m, qd.data());
      jk_mimic_v(&m, qdd.data());
      for (std::size_t j = 0; j < joints.size(); j++)
        if (joints[j].master >= 0) {
          k.q[j][r] = q[joints[j].qadr];
          k.qd[j][r] = qd[joints[j].dof];
          k.qdd[j][r] = qdd[joints[j].dof];
        }
    }
  }
  return k;
}

// The wrenches on one link: force and moment, world frame, (filtered) at
// the wrench samples. With a point of application the moment is about the
// world origin; without one it is the free moment, applied at the link origin.
struct LinkLoad {
  int link;
  bool about_origin;
  const std::vector<double> *time;        // the samples' (their table's column)
  std::array<std::vector<double>, 6> fm;  // [channel][sample] fx fy fz mx my mz

  // fm at state time ts (inside the samples' range), linear between the
  // samples around it. seg: the segment of an earlier ts, or 0; state
  // times increase, so it only moves forward, and any start gives the
  // segment a sweep from the first state gives.
  void at(double ts, std::size_t *seg, double out[6]) const {
    const std::vector<double> &tw = *time;
    while (*seg + 2 < tw.size() && tw[*seg + 1] < ts) ++*seg;
    const std::size_t s = *seg;
    const double w = std::min(1.0, std::max(0.0, (ts - tw[s]) / (tw[s + 1] - tw[s])));
    for (int a = 0; a < 6; a++) out[a] = (1 - w) * fm[a][s] + w * fm[a][s + 1];
  }
};

// t: WRENCHES.csv as read, or the bag reader's equivalent (it outlives the
// loads, which point to its time column); states: the table k was read
// from (for locating its rows in messages).
std::vector<LinkLoad> read_wrenches(const jk::csv::Table &t, const jk::csv::Table &states,
                                    const Options &o, const jk_model &m, const Kinematics &k) {
  const int tc = time_column(t);
  // slot order: fx fy fz px py pz mx my mz
  const std::vector<std::string> prefixes{"fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz"};
  std::vector<int> links;
  std::vector<std::array<int, 9>> col;
  for (std::size_t c = 0; c < t.names.size(); c++) {
    if (static_cast<int>(c) == tc) continue;
    std::string prefix, name;
    if (!split_name(t.names[c], prefixes, &prefix, &name))
      t.fail_header(c, "unknown column (expected time, or fx: fy: fz: px: py: pz: mx: my: mz: "
                       "followed by a link name)");
    int link;
    try {
      link = jk::link_index(m, name);
    } catch (const jk::UrdfError &e) {
      t.fail_header(c, std::string(e.what()) + " in " + o.urdf);
    }
    std::size_t l = std::find(links.begin(), links.end(), link) - links.begin();
    if (l == links.size()) {
      links.push_back(link);
      col.emplace_back();
      col.back().fill(-1);
    }
    col[l][std::find(prefixes.begin(), prefixes.end(), prefix) - prefixes.begin()] =
        static_cast<int>(c);
  }
  for (std::size_t l = 0; l < links.size(); l++) {
    const std::string name = m.link_name[links[l]];
    const bool any_point = col[l][3] >= 0 || col[l][4] >= 0 || col[l][5] >= 0;
    for (int s = 0; s < 6; s++)
      if (col[l][s] < 0 && (s < 3 || any_point))
        t.fail_header_row("missing column \"" + prefixes[s] + ":" + name + "\" (" +
                          (s < 3 ? "fx, fy, fz are required for every loaded link"
                                 : "a point of application needs px, py and pz") +
                          ")");
  }
  // a link welded to the world (the root, or fixed to it) takes its wrench
  // straight to the ground: said once per link, then left out (its columns
  // are still checked above and its cells were read as numbers)
  for (std::size_t l = 0; l < links.size();) {
    if (m.link_body[links[l]] != 0) {
      l++;
      continue;
    }
    const std::array<int, 9> &c = col[l];
    const int first = *std::min_element(c.begin(), c.begin() + 3);
    warn(t.header_where(first) + ": link '" + m.link_name[links[l]] +
         "' is fixed to the world (the model's root): a wrench on it loads no joint and is "
         "ignored");
    links.erase(links.begin() + l);
    col.erase(col.begin() + l);
  }
  const double step = check_time(t, tc, 2, "to interpolate", o.filter);

  // channels per link: force, and moment about the origin or free moment
  const std::size_t nw = t.rows();
  std::vector<std::vector<double>> ch(6 * links.size(), std::vector<double>(nw, 0.0));
  for (std::size_t l = 0; l < links.size(); l++) {
    const std::array<int, 9> &c = col[l];
    for (std::size_t r = 0; r < nw; r++) {
      const double F[3] = {t.columns[c[0]][r], t.columns[c[1]][r], t.columns[c[2]][r]};
      double M[3];
      for (int a = 0; a < 3; a++) M[a] = c[6 + a] >= 0 ? t.columns[c[6 + a]][r] : 0.0;
      if (c[3] >= 0) {
        const double p[3] = {t.columns[c[3]][r], t.columns[c[4]][r], t.columns[c[5]][r]};
        M[0] += p[1] * F[2] - p[2] * F[1];
        M[1] += p[2] * F[0] - p[0] * F[2];
        M[2] += p[0] * F[1] - p[1] * F[0];
      }
      for (int a = 0; a < 3; a++) {
        ch[6 * l + a][r] = F[a];
        ch[6 * l + 3 + a][r] = M[a];
      }
    }
  }
  if (o.filter) filter_columns(t, step, o.cutoff_hz, o.filter_order, &ch);

  // interpolated at the state times by the dynamics (LinkLoad::at), on
  // every core; here only whether every state time is inside
  const std::vector<double> &tw = t.columns[tc];
  const double slack = kRangeSlack * step;
  for (std::size_t r = 0; r < k.time.size(); r++) {
    const double ts = k.time[r];
    if (ts < tw.front() - slack || ts > tw.back() + slack)
      states.fail_row(r, "time " + num(ts) + " s is outside the time range [" + num(tw.front()) +
                             ", " + num(tw.back()) + "] s of " + t.file +
                             " (wrenches are interpolated, never extrapolated)");
  }
  std::vector<LinkLoad> loads(links.size());
  for (std::size_t l = 0; l < links.size(); l++) {
    loads[l].link = links[l];
    loads[l].about_origin = col[l][3] >= 0;
    loads[l].time = &tw;
    for (int a = 0; a < 6; a++) loads[l].fm[a] = std::move(ch[6 * l + a]);
  }
  return loads;
}

// Efforts and powers per joint and sample, written as output columns with
// k's, which are moved in; states: the table k was read from (for locating
// its rows). With a bag writer, also the node's messages of every sample
// (the effort split and the joint reactions besides).
jk::csv::Table inverse_dynamics(const jk_model &m, const std::vector<Joint> &joints,
                                const jk::base::Root &root, Kinematics k,
                                const std::vector<LinkLoad> &loads, const jk::csv::Table &states,
                                jk::bag::KineticsBagWriter *bag) {
  const std::size_t nj = joints.size(), n = k.time.size();
  jk::csv::Table out;
  out.names.push_back("time");
  // per prefix the root's coordinates (its q or v suffixes), then the joints
  const std::size_t nr = root.q_suffix.size(), nrv = root.v_suffix.size();
  std::vector<std::size_t> first;  // the prefix's first column
  for (const char *prefix : {"tau:", "power:", "q:", "qd:", "qdd:"}) {
    first.push_back(out.names.size());
    for (const std::string &c : std::string(prefix) == "q:" ? root.q_suffix : root.v_suffix)
      out.names.push_back(prefix + root.joint + ":" + c);
    for (const Joint &j : joints) out.names.push_back(prefix + j.name);
  }
  // only tau: and power: are new columns (fresh memory is costly: page
  // faults and the kernel's zero fill)
  out.columns.resize(out.names.size());
  for (std::size_t c = first[0]; c < first[2]; c++) out.columns[c].resize(n);
  // the samples are independent: a range of them on each core, each with
  // its own jk_data (parallel.h: the first failure is the one reported, as
  // with one thread). The bag's messages are written in order, by one thread.
  jk::for_each_range(n, bag ? n : 20000, [&](std::size_t r0, std::size_t r1) {
    std::unique_ptr<jk_data, void (*)(jk_data *)> d(jk_data_create(&m), jk_data_destroy);
    if (!d) throw std::runtime_error("out of memory creating the model data");
    std::vector<double> q(m.nq), qd(m.nv), qdd(m.nv), tau(m.nv), power(m.nv),
        fext(6 * m.nbody);
    // the effort split, only for the bag (jk_effort_split's tau is jk_rnea's)
    std::vector<double> inertial(m.nv), velocity(m.nv), gravity(m.nv), external(m.nv);
    double *const split[4] = {bag ? inertial.data() : nullptr, bag ? velocity.data() : nullptr,
                              bag ? gravity.data() : nullptr, bag ? external.data() : nullptr};
    std::vector<std::size_t> seg(loads.size(), 0);  // LinkLoad::at's
    for (std::size_t r = r0; r < r1; r++) {
      const auto fail = [&](const std::string &why) { states.fail_row(r, why); };
      // the root joint's coordinates come first in the model's vectors
      for (std::size_t c = 0; c < nr; c++) q[c] = k.root_q[c][r];
      for (std::size_t c = 0; c < nrv; c++) {
        qd[c] = k.root_qd[c][r];
        qdd[c] = k.root_qdd[c][r];
      }
      for (std::size_t j = 0; j < nj; j++) {
        q[joints[j].qadr] = k.q[j][r];
        qd[joints[j].dof] = k.qd[j][r];
        qdd[joints[j].dof] = k.qdd[j][r];
      }
      std::fill(fext.begin(), fext.end(), 0.0);
      if (!loads.empty() && jk_kinematics(&m, d.get(), q.data()) != JK_OK)
        fail(std::string("kinematics: ") + d->error);
      for (std::size_t l = 0; l < loads.size(); l++) {
        const LinkLoad &load = loads[l];
        const int body = m.link_body[load.link];
        double fm[6], point[3] = {0, 0, 0}, rot[9], f_body[6];
        load.at(k.time[r], &seg[l], fm);
        if (!load.about_origin) jk_link_pose(&m, d.get(), load.link, rot, point);
        const int rc = jk_wrench_world(&m, d.get(), body, fm, point, fm + 3, f_body);
        if (rc != JK_OK)
          fail(std::string("wrench on link '") + m.link_name[load.link] + "': " + jk_strerror(rc));
        for (int a = 0; a < 6; a++) fext[6 * body + a] += f_body[a];
      }
      if (jk_effort_split(&m, d.get(), q.data(), qd.data(), qdd.data(), fext.data(), tau.data(),
                          split[0], split[1], split[2], split[3]) != JK_OK)
        fail(std::string("inverse dynamics: ") + d->error);
      // a master's effort becomes its coordinate's generalized force (its own
      // plus multiplier * each follower's, virtual work); followers keep
      // what their joint transmits; the split folds alike. No-op without
      // mimic joints.
      jk_mimic_fold(&m, tau.data());
      for (double *part : split)
        if (part) jk_mimic_fold(&m, part);
      jk_joint_power(&m, tau.data(), qd.data(), power.data());
      // finite inputs can still overflow (values near DBL_MAX)
      bool finite = true;
      for (int i = 0; i < m.nv; i++) {
        finite = finite && std::isfinite(tau[i]) && std::isfinite(power[i]);
        for (const double *part : split) finite = finite && (!part || std::isfinite(part[i]));
      }
      for (int i = 6; bag && i < 6 * m.nbody; i++) finite = finite && std::isfinite(d->f[i]);
      if (!finite) fail("effort or power overflows (input values too large)");
      if (bag)
        bag->write(r, m, *d, {q.data(), qd.data(), qdd.data(), tau.data(), split[0], split[1],
                              split[2], split[3], power.data()});
      // the root's efforts first (its nv components), then the joints'
      for (std::size_t c = 0; c < nrv; c++) {
        out.columns[first[0] + c][r] = tau[c];
        out.columns[first[1] + c][r] = power[c];
      }
      for (std::size_t j = 0; j < nj; j++) {
        out.columns[first[0] + nrv + j][r] = tau[joints[j].dof];
        out.columns[first[1] + nrv + j][r] = power[joints[j].dof];
      }
    }
  });
  // the values used, as they are: the root's nq positions under q:, its nv
  // velocities under qd: and qdd:, then the joints'
  out.columns[0] = std::move(k.time);
  using Columns = std::vector<std::vector<double>>;
  Columns *const root_used[3] = {&k.root_q, &k.root_qd, &k.root_qdd};
  Columns *const used[3] = {&k.q, &k.qd, &k.qdd};
  for (int g = 0; g < 3; g++) {
    std::size_t c = first[2 + g];
    for (std::vector<double> &x : *root_used[g]) out.columns[c++] = std::move(x);
    for (std::vector<double> &x : *used[g]) out.columns[c++] = std::move(x);
  }
  return out;
}

// Writes to stdout, or to `path` only once complete (atomic_write.h).
void write_output(const jk::csv::Table &t, const std::string &path) {
  if (path.empty()) {
    if (!jk::csv::write(stdout, t))
      throw std::runtime_error(std::string("stdout: write error: ") + std::strerror(errno));
    return;
  }
  jk::write_atomic(path, [&](std::FILE *f) { return jk::csv::write(f, t); });
}

// --params: what the node's file sets, unless a flag says otherwise.
void apply_params(Options *o) {
  const jk::NodeParams p = jk::read_node_params(o->params, warn);
  if (p.have_wrenches && !p.wrenches.empty() && o->bag.empty())
    warn(o->params + ": external_wrenches apply to --bag only (WRENCHES.csv names its links): "
                     "ignored");
  if (p.have_wrenches && o->bag_wrenches.empty())
    for (const jk::bag::WrenchTopic &w : p.wrenches)
      o->bag_wrenches.push_back({jk::bag::global_topic(w.topic), w.link});
  if (p.have_gravity && !o->have_gravity) {
    std::copy(p.gravity.begin(), p.gravity.end(), o->gravity);
    o->have_gravity = true;
  }
  // the node's cutoff_hz 0 (its default) means no low-pass, offline too
  if (p.have_cutoff && !o->have_cutoff && o->filter) {
    if (p.cutoff_hz > 0) o->cutoff_hz = p.cutoff_hz;
    else o->filter = false;
  }
  if (p.have_filter_order) o->filter_order = p.filter_order;
  if (p.have_mimic_tolerance && !o->have_mimic_tolerance) o->mimic_tolerance = p.mimic_tolerance;
  if (p.have_world_frame && !o->have_world_frame) o->world_frame = p.world_frame;
}

// Both outputs or neither: the bag is complete (in its temporary file)
// before the CSV is renamed into place, and the CSV is removed again if the
// bag cannot be.
void write_outputs(const jk::csv::Table &out, const Options &o,
                   jk::bag::KineticsBagWriter *bag) {
  if (!bag) return write_output(out, o.out);
  // --out-bag alone writes no CSV (not a trial's worth of rows on stdout)
  if (!o.out.empty()) write_output(out, o.out);
  try {
    bag->commit();
  } catch (...) {
    if (!o.out.empty()) std::remove(o.out.c_str());
    throw;
  }
}

void run(Options o) {
  if (!o.params.empty()) apply_params(&o);
  jk::UrdfOptions uo;
  uo.repair_inertia = o.repair_inertia;
  uo.warn = warn;
  // a moving base as the node's: the root link on a floating joint
  if (!o.world_frame.empty()) uo.base_joint = "floating";
  jk::ModelPtr m;
  try {
    m = jk::model_from_urdf_file(o.urdf, uo);
  } catch (const jk::UrdfError &e) {
    // the core names its option; say which of ours sets it
    const std::string what = e.what();
    if (what.find("repair_inertia") == std::string::npos) throw;
    throw std::runtime_error(what + " (--repair-inertia)");
  }
  if (o.have_gravity) {
    const int rc = jk_model_set_gravity(m.get(), o.gravity);
    if (rc != JK_OK) throw std::runtime_error(std::string("--gravity: ") + jk_strerror(rc));
  }
  jk::base::Root root;
  try {
    root = jk::base::find_root(*m, o.urdf);
  } catch (const std::runtime_error &e) {
    if (o.world_frame.empty()) throw;
    throw std::runtime_error(std::string(e.what()) + " (world_frame gives the root link of a "
                             "fixed-root URDF a floating joint: this URDF has its own)");
  }
  const std::vector<Joint> joints = moving_joints(*m, o.urdf, root);
  // a bag's moving base comes from its tf: the pose of the root joint's
  // child in the joint's parent (a JointState carries no multi-dof joint),
  // world_frame for the floating joint it adds, else the URDF's root link
  const std::string base_frame =
      !o.world_frame.empty() ? o.world_frame : root.body ? m->link_name[m->body_link[0]] : "";
  // the inputs: STATES.csv and WRENCHES.csv, or the same tables from a bag
  jk::csv::Table states;
  std::vector<jk::csv::Table> wrenches;  // per file or topic
  std::unique_ptr<jk::bag::KineticsBagWriter> bag;
  if (o.bag.empty()) {
    states = jk::csv::read(o.states);
    if (!o.wrenches.empty()) wrenches.push_back(jk::csv::read(o.wrenches));
  } else {
    jk::bag::Trial trial = jk::bag::read_trial(o.bag, *m, o.joint_states, o.bag_wrenches,
                                                   base_frame, warn);
    states = std::move(trial.states);
    wrenches = std::move(trial.wrenches);
    if (!o.out_bag.empty())
      bag.reset(new jk::bag::KineticsBagWriter(o.out_bag, *m, std::move(trial.stamps)));
  }
  if (o.filter && o.auto_cutoff)
    o.cutoff_hz = residual_cutoff(states, wrenches, o.filter_order, *m, root);
  Kinematics k = read_states(states, o, *m, joints, root);
  std::vector<LinkLoad> loads;
  for (const jk::csv::Table &w : wrenches) {
    std::vector<LinkLoad> more = read_wrenches(w, states, o, *m, k);
    loads.insert(loads.end(), std::make_move_iterator(more.begin()),
                 std::make_move_iterator(more.end()));
  }
  const jk::csv::Table out =
      inverse_dynamics(*m, joints, root, std::move(k), loads, states, bag.get());
  jk::gait::check_gravity(*m, out, warn);
  // the raw wrenches: --gait detects events on the unfiltered signal
  jk::gait::write_reports(*m, out, wrenches, o.gait);
  write_outputs(out, o, bag.get());
}

}  // namespace

// No setlocale, ever: option numbers are read with strtod, which follows
// LC_NUMERIC only once a program calls setlocale (csv.h reads and writes
// without the locale); so they stay in the C locale ('.' decimal point)
// whatever LC_ALL says.
int main(int argc, char **argv) {
  Options o;
  try {
    if (!parse_args(argc, argv, &o)) {
      std::fputs(kHelp, stdout);
      std::fputs(jk::gait::kHelp, stdout);
      return 0;
    }
    run(o);
    return 0;
  } catch (const UsageError &e) {
    report(std::string(e.what()) + " (see jk_analyze --help)");
    return 2;
  } catch (const std::exception &e) {
    report(e.what());
    return 1;
  }
}
