#include "gait.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "atomic_write.h"
#include "conventions.h"
#include "jk/dynamics.h"
#include "sto.h"

namespace jk {
namespace gait {

const char kHelp[] =
    "Gait cycles (docs/jk_analyze.md \"Gait cycles\"; needs --wrenches):\n"
    "--gait LINK  (repeatable) find foot strikes and foot offs of the wrench on LINK:\n"
    "             where its raw (unfiltered) force along the world up axis (opposite\n"
    "             to --gravity) rises / falls through --threshold, linearly\n"
    "             interpolated between plate samples. A stride runs from a strike\n"
    "             to the next strike of the same link.\n"
    "--threshold N     force threshold, default 20 N.\n"
    "--hysteresis N    a crossing counts once the force goes N beyond the\n"
    "                  threshold (default 5 N: above a plate's noise).\n"
    "--min-stance S, --min-swing S\n"
    "                  shorter stances (swings) are chatter and removed, shortest\n"
    "                  first; default 0.1 s each (walking and running have 0.2 s\n"
    "                  and more).\n"
    "--points P        points per normalised stride, 0..100 %, default 101.\n"
    "--mass KG         report moments in N m/kg (N/kg), powers in W/kg, work in J/kg.\n"
    "--overload N      reject a stride in which the plate's force magnitude\n"
    "                  reaches N (the plate's range); default: no limit.\n"
    "--report DIR      (required with --gait) write DIR/events.csv, strides.csv,\n"
    "                  cycle.csv, summary.csv, units.csv, joints.csv and gait.png.\n"
    "                  Strides with a data gap (a time step over 1.5 times the\n"
    "                  median, states or plate) or an overload are rejected with\n"
    "                  their reason in strides.csv, never averaged.\n"
    "--no-plot         no gait.png (no Python or matplotlib needed).\n"
    "--conventions FILE.yaml\n"
    "                  per joint label, sign and moment sense (internal, the\n"
    "                  default, or external) for the report and the .sto file;\n"
    "                  --out stays in the URDF convention.\n"
    "--sto OUT.sto     also write the efforts as OpenSim inverse-dynamics storage\n"
    "                  (<joint>_moment / _force, SI, never mass-normalised).\n";

namespace {

// A time step larger than this multiple of the median step is a data gap
// (1.5: one lost sample makes a step of 2, jitter of clocks stays far below).
constexpr double kGapFactor = 1.5;
// |sin| of the angle under which a joint axis counts as parallel (or
// perpendicular) to gravity: rounding of axes written with 6 to 9 digits.
constexpr double kParallelTolerance = 1e-6;

const std::vector<std::string> kValued{
    "--gait", "--threshold", "--hysteresis", "--min-stance",  "--min-swing", "--points",
    "--mass", "--overload",  "--report",     "--conventions", "--sto"};

double positive_number(const std::string &name, const std::string &value, bool zero_ok) {
  char *end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(x) || x < 0 || (!zero_ok && x == 0))
    throw std::invalid_argument(name + ": \"" + value + "\" is not a " +
                                (zero_ok ? "finite number >= 0" : "finite number > 0"));
  return x;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// Names that go into report cells: no separator or quote.
void check_name(const std::string &what, const std::string &name) {
  if (name.find_first_of(",\"\r\n") != std::string::npos)
    throw std::runtime_error(what + " '" + name +
                             "' holds a comma, quote or line break: cannot be a CSV cell");
}

// A text CSV under construction: cells joined by ',', numbers with 17
// significant digits (exact round trip).
struct Text {
  std::string s;
  void cell(const std::string &c, bool first = false) {
    if (!first) s += ',';
    s += c;
  }
  void cell(double x, bool first = false) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    cell(std::string(buf), first);
  }
  void end() { s += '\n'; }
};

// Linear interpolation of column y at time u, t increasing, u inside.
double interp(const std::vector<double> &t, const std::vector<double> &y, double u) {
  std::size_t k = std::upper_bound(t.begin(), t.end(), u) - t.begin();
  k = std::min(std::max<std::size_t>(k, 1), t.size() - 1);
  const double w = (u - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - w) * y[k - 1] + w * y[k];
}

double median_step(const std::vector<double> &t) {
  std::vector<double> steps;
  for (std::size_t k = 1; k < t.size(); k++) steps.push_back(t[k] - t[k - 1]);
  if (steps.empty()) return 0;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return steps[steps.size() / 2];
}

// The first step of t over kGapFactor * median overlapping [s, e], as a
// reason, or "".
std::string find_gap(const std::vector<double> &t, double median, double s, double e,
                     const char *what) {
  std::size_t k = std::upper_bound(t.begin(), t.end(), s) - t.begin();
  for (k = std::max<std::size_t>(k, 1); k < t.size() && t[k - 1] < e; k++)
    if (t[k] - t[k - 1] > kGapFactor * median)
      return std::string(what) + " gap of " + num(t[k] - t[k - 1]) + " s after " + num(t[k - 1]) +
             " s (median step " + num(median) + " s)";
  return "";
}

// A stride's curve nodes over [s, e]: the interpolated ends and the samples
// strictly inside; the linear interpolant through them is "the curve".
struct Nodes {
  std::vector<double> t, y;
};

Nodes nodes(const std::vector<double> &t, const std::vector<double> &y, double s, double e) {
  Nodes n;
  n.t.push_back(s);
  n.y.push_back(interp(t, y, s));
  for (std::size_t k = std::upper_bound(t.begin(), t.end(), s) - t.begin();
       k < t.size() && t[k] < e; k++) {
    n.t.push_back(t[k]);
    n.y.push_back(y[k]);
  }
  n.t.push_back(e);
  n.y.push_back(interp(t, y, e));
  return n;
}

// Integral of the positive and of the negative part of the piecewise-linear
// curve through the nodes (the trapezoid rule, split at zero crossings).
void work(const Nodes &n, double *positive, double *negative) {
  *positive = *negative = 0;
  for (std::size_t k = 1; k < n.t.size(); k++) {
    const double a = n.y[k - 1], b = n.y[k], h = n.t[k] - n.t[k - 1];
    if ((a >= 0) == (b >= 0)) {
      (a >= 0 ? *positive : *negative) += 0.5 * (a + b) * h;
    } else {  // crossing at fraction a / (a - b) of the step
      const double x = a / (a - b) * h;
      (a >= 0 ? *positive : *negative) += 0.5 * a * x;
      (b >= 0 ? *positive : *negative) += 0.5 * b * (h - x);
    }
  }
}

struct Stride {
  double start, off, end;
  std::string reason;  // empty: accepted
};

struct LinkResult {
  std::string name;
  std::vector<Event> events;
  std::vector<Stride> strides;  // complete ones, accepted or rejected
  int incomplete = 0;
};

// Ancestor joints of link `link`, root first: the leg that carries it.
std::vector<std::string> chain(const jk_model &m, int link) {
  std::vector<std::string> joints;
  for (int b = m.link_body[link]; b > 0; b = m.body_parent[b]) joints.push_back(m.body_jntname[b]);
  std::reverse(joints.begin(), joints.end());
  return joints;
}

std::string lower(std::string s) {
  for (char &c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The python script that draws gait.png: $JK_PLOT_GAIT, else beside the
// executable (install space), else the source tree's scripts/ (devel space).
std::string plot_script() {
  if (const char *env = std::getenv("JK_PLOT_GAIT")) {
    if (access(env, R_OK) != 0)
      throw std::runtime_error(std::string("JK_PLOT_GAIT=") + env +
                               ": cannot read: " + std::strerror(errno));
    return env;
  }
  std::vector<std::string> candidates;
  char exe[4096];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len > 0) {
    std::string dir(exe, static_cast<std::size_t>(len));
    candidates.push_back(dir.substr(0, dir.rfind('/') + 1) + "plot_gait.py");
  }
  candidates.push_back(std::string(JK_SCRIPTS_DIR) + "/plot_gait.py");
  for (const std::string &c : candidates)
    if (access(c.c_str(), R_OK) == 0) return c;
  throw std::runtime_error("plot_gait.py not found (looked in " + candidates.front() +
                           (candidates.size() > 1 ? " and " + candidates.back() : "") +
                           "); set JK_PLOT_GAIT=PATH, or give --no-plot");
}

void run_plot(const std::string &dir) {
  const std::string script = plot_script();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // our stdout may carry the output CSV: the script's chatter goes to stderr
    dup2(2, 1);
    execl("/usr/bin/python3", "python3", script.c_str(), dir.c_str(), static_cast<char *>(nullptr));
    std::fprintf(stderr, "jk_analyze: /usr/bin/python3: %s\n", std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(script + " failed (" +
                             (WIFEXITED(status)
                                  ? "exit status " + std::to_string(WEXITSTATUS(status))
                                  : std::string("killed")) +
                             "): no report written (--no-plot writes it without gait.png)");
}

void write_file(const std::string &path, const std::string &text) {
  std::FILE *f = std::fopen(path.c_str(), "w");
  bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (f && std::fclose(f) != 0) ok = false;
  if (!ok) throw std::runtime_error(path + ": write error: " + std::strerror(errno));
}

// Removes a temporary report directory and its files (flat).
void remove_dir(const std::string &dir, const std::vector<std::string> &files) {
  for (const std::string &f : files) std::remove((dir + "/" + f).c_str());
  rmdir(dir.c_str());
}

// Writes `files` (name, content) into DIR: all in a temporary directory
// beside it first, gait.png drawn there, then moved into place.
void write_report(const std::string &dir,
                  const std::vector<std::pair<std::string, std::string>> &files, bool plot) {
  struct stat st;
  const bool exists = stat(dir.c_str(), &st) == 0;
  if (exists && !S_ISDIR(st.st_mode))
    throw std::runtime_error("--report " + dir + ": exists and is not a directory");
  std::string tmp =
      (dir.size() > 1 && dir.back() == '/' ? dir.substr(0, dir.size() - 1) : dir) + ".tmpXXXXXX";
  if (!mkdtemp(&tmp[0]))
    throw std::runtime_error("--report " + dir +
                             ": cannot create a directory beside it: " + std::strerror(errno));
  std::vector<std::string> names;
  for (const auto &f : files) names.push_back(f.first);
  if (plot) names.push_back("gait.png");
  try {
    for (const auto &f : files) write_file(tmp + "/" + f.first, f.second);
    if (plot) run_plot(tmp);
    if (!exists) {
      if (std::rename(tmp.c_str(), dir.c_str()) != 0)
        throw std::runtime_error("--report " + dir + ": " + std::strerror(errno));
      return;
    }
    // an earlier figure would no longer match the new tables
    if (!plot) std::remove((dir + "/gait.png").c_str());
    for (const std::string &n : names)
      if (std::rename((tmp + "/" + n).c_str(), (dir + "/" + n).c_str()) != 0)
        throw std::runtime_error("--report " + dir + "/" + n + ": " + std::strerror(errno));
    rmdir(tmp.c_str());
  } catch (...) {
    remove_dir(tmp, names);
    throw;
  }
}

// The one wrench table (of a file, or of a bag's topic) with the force on
// link `name`.
const csv::Table &wrench_of(const std::vector<csv::Table> &wrenches, const std::string &name) {
  const csv::Table *found = nullptr;
  for (const csv::Table &w : wrenches)
    if (w.find("fx:" + name) >= 0) {
      if (found)
        throw std::runtime_error("--gait " + name + ": wrenches on it come from both " +
                                 found->file + " and " + w.file +
                                 ": events need the one plate under that foot");
      found = &w;
    }
  if (!found)
    throw std::runtime_error("--gait " + name + ": " +
                             (wrenches.size() == 1 ? wrenches[0].file : std::string("the input")) +
                             " has no column fx:" + name + " (the gait link needs its wrench)");
  return *found;
}

// The raw force along `up` on link `name`, from its wrench table.
std::vector<double> normal_force(const csv::Table &w, const std::string &name, const double up[3]) {
  std::vector<double> f(w.rows(), 0.0);
  const char *axes[3] = {"fx:", "fy:", "fz:"};
  for (int a = 0; a < 3; a++) {
    const int c = w.find(axes[a] + name);
    if (c < 0)
      throw std::runtime_error("--gait " + name + ": " + w.file + " has no column " + axes[a] +
                               name + " (the gait link needs its wrench)");
    for (std::size_t r = 0; r < w.rows(); r++) f[r] += up[a] * w.columns[c][r];
  }
  return f;
}

// |F| of the wrench on link `name` per sample (its columns exist: normal_force
// checked them).
std::vector<double> force_magnitude(const csv::Table &w, const std::string &name) {
  std::vector<double> m(w.rows(), 0.0);
  for (const char *a : {"fx:", "fy:", "fz:"}) {
    const std::vector<double> &x = w.columns[w.find(a + name)];
    for (std::size_t r = 0; r < m.size(); r++) m[r] += x[r] * x[r];
  }
  for (double &v : m) v = std::sqrt(v);
  return m;
}

LinkResult strides_of(const csv::Table &analysis, const csv::Table &w, const std::string &name,
                      const double up[3], const Options &o) {
  LinkResult lr;
  lr.name = name;
  const int wt = w.find("time");
  if (wt < 0) throw std::runtime_error(w.file + ": no time column");
  const std::vector<double> &pt = w.columns[wt];
  const std::vector<double> &at = analysis.columns[0];
  lr.events = detect_events(pt, normal_force(w, name, up), o);
  const std::vector<double> mag = force_magnitude(w, name);
  const double states_step = median_step(at), plate_step = median_step(pt);
  std::vector<std::size_t> strikes;
  for (std::size_t k = 0; k < lr.events.size(); k++)
    if (lr.events[k].strike) strikes.push_back(k);
  // the data both tables cover: what lies outside a stride there is partial
  const double first = std::max(at.front(), pt.front()), last = std::min(at.back(), pt.back());
  if (strikes.empty() || lr.events[strikes.front()].time > first) lr.incomplete++;
  if (!strikes.empty() && lr.events[strikes.back()].time < last) lr.incomplete++;
  for (std::size_t i = 0; i + 1 < strikes.size(); i++) {
    Stride s;
    s.start = lr.events[strikes[i]].time;
    s.off = lr.events[strikes[i] + 1].time;  // events alternate
    s.end = lr.events[strikes[i + 1]].time;
    if (s.start < first || s.end > last) {
      lr.incomplete++;
      continue;
    }
    s.reason = find_gap(at, states_step, s.start, s.end, "states");
    if (s.reason.empty()) s.reason = find_gap(pt, plate_step, s.start, s.end, "plate");
    for (std::size_t r = std::lower_bound(pt.begin(), pt.end(), s.start) - pt.begin();
         s.reason.empty() && r < pt.size() && pt[r] <= s.end; r++)
      if (mag[r] >= o.overload)
        s.reason = "plate overload: force " + num(mag[r]) + " N at " + num(pt[r]) +
                   " s (--overload " + num(o.overload) + " N)";
    lr.strides.push_back(s);
  }
  return lr;
}

// The report's unit of an analysis column, normalised by mass when given.
std::string unit(const jk_model &m, const std::string &column, bool per_kg) {
  std::string prefix, key;
  split_column(column, &prefix, &key);
  const bool lin = is_translation(m, key);
  const std::string kg = per_kg ? "/kg" : "";
  if (prefix == "tau") return (lin ? "N" : "N m") + kg;
  if (prefix == "power") return "W" + kg;
  // a floating joint's quaternion components have no unit
  const std::size_t colon = key.rfind(':');
  const std::string c = colon == std::string::npos ? "" : key.substr(colon + 1);
  if (prefix == "q" && (c == "qx" || c == "qy" || c == "qz" || c == "qw")) return "1";
  if (prefix == "q") return lin ? "m" : "rad";
  if (prefix == "qd") return lin ? "m/s" : "rad/s";
  return lin ? "m/s^2" : "rad/s^2";
}

double mean(const std::vector<double> &x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// Sample standard deviation (n - 1); 0 for a single value.
double sd(const std::vector<double> &x) {
  if (x.size() < 2) return 0;
  const double mu = mean(x);
  double s = 0;
  for (double v : x) s += (v - mu) * (v - mu);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

// The strides of every --gait link; throws for a link without one to report.
std::vector<LinkResult> find_strides(const jk_model &m, const csv::Table &analysis,
                                     const std::vector<csv::Table> &wrenches, const Options &o) {
  const double *g = m.gravity;
  const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (!(gn > 0)) throw std::runtime_error("--gait: the up axis is -gravity, and gravity is zero");
  const double up[3] = {-g[0] / gn, -g[1] / gn, -g[2] / gn};
  std::vector<LinkResult> links;
  for (const std::string &name : o.links) {
    if (jk_model_link(&m, name.c_str()) < 0)
      throw std::runtime_error("--gait " + name + ": no such link in the model");
    check_name("link", name);
    links.push_back(strides_of(analysis, wrench_of(wrenches, name), name, up, o));
    const LinkResult &lr = links.back();
    const auto accepted = std::count_if(lr.strides.begin(), lr.strides.end(),
                                        [](const Stride &s) { return s.reason.empty(); });
    const auto strikes =
        std::count_if(lr.events.begin(), lr.events.end(), [](const Event &e) { return e.strike; });
    if (accepted == 0)
      throw std::runtime_error(
          "--gait " + name + ": no stride to report (" + std::to_string(strikes) +
          " foot strike(s) above --threshold " + num(o.threshold) + " N; " +
          std::to_string(lr.strides.size()) + " complete stride(s)" +
          (lr.strides.empty() ? "" : ", all rejected: " + lr.strides.front().reason) +
          "): no report written");
  }
  return links;
}

// Sagittal panel of each joint for one link's figure: the first joint of
// the link's leg (root to link) whose label or name says hip, knee, ankle.
std::vector<std::string> panels(const jk_model &m, const Conventions &conv,
                                const std::vector<std::string> &joints, const std::string &link) {
  const std::vector<std::string> leg = chain(m, jk_model_link(&m, link.c_str()));
  std::vector<std::string> panel(joints.size());
  for (const char *role : {"hip", "knee", "ankle"})
    for (const std::string &j : leg) {
      const std::size_t k = std::find(joints.begin(), joints.end(), j) - joints.begin();
      if (k == joints.size() || !panel[k].empty()) continue;
      if (lower(conv.of(j).label).find(role) != std::string::npos ||
          lower(j).find(role) != std::string::npos) {
        panel[k] = role;
        break;
      }
    }
  return panel;
}

// The report's tables, built from the strides (docs/jk_analyze.md "Files
// under DIR" describes every column).
struct Report {
  Text events, strides, cycle, summary, units, joints;

  Report(const jk_model &m, const csv::Table &analysis, const Conventions &conv,
         const std::vector<std::string> &joint_names, const std::vector<LinkResult> &links,
         const Options &o)
      : m_(m),
        a_(analysis),
        names_(joint_names),
        kg_(o.mass > 0),
        per_kg_(kg_ ? 1 / o.mass : 1),
        P_(static_cast<std::size_t>(o.points)) {
    // the curves: tau, power, q, qd columns; efforts and powers per kg
    for (std::size_t c = 1; c < a_.names.size(); c++) {
      std::string prefix, key;
      split_column(a_.names[c], &prefix, &key);
      if (prefix == "tau" || prefix == "power" || prefix == "q" || prefix == "qd") {
        curves_.push_back(c);
        scale_.push_back(prefix == "tau" || prefix == "power" ? per_kg_ : 1);
      }
    }
    headers(links);
    std::vector<std::vector<double>> cycle_cols;  // per link, per curve: mean, sd
    for (const LinkResult &lr : links) {
      for (const Event &e : lr.events) {
        events.cell(e.time, true), events.cell(lr.name), events.cell(e.strike ? "strike" : "off");
        events.end();
      }
      std::vector<std::vector<std::vector<double>>> norm(curves_.size());  // [curve][stride][k]
      std::vector<double> stance, duration;
      for (const Stride &s : lr.strides) {
        stride_row(lr.name, s);
        if (!s.reason.empty()) continue;
        stance.push_back(100 * (s.off - s.start) / (s.end - s.start));
        duration.push_back(s.end - s.start);
        for (std::size_t i = 0; i < curves_.size(); i++) norm[i].push_back(normalised(i, s));
      }
      for (const auto &per_stride : norm) {
        std::vector<double> mu(P_), sigma(P_), x(per_stride.size());
        for (std::size_t k = 0; k < P_; k++) {
          for (std::size_t s = 0; s < x.size(); s++) x[s] = per_stride[s][k];
          mu[k] = mean(x);
          sigma[k] = sd(x);
        }
        cycle_cols.push_back(mu);
        cycle_cols.push_back(sigma);
      }
      summary.cell(lr.name, true), summary.cell(std::to_string(stance.size()));
      summary.cell(std::to_string(lr.strides.size() - stance.size()));
      summary.cell(std::to_string(lr.incomplete)), summary.cell(mean(stance));
      summary.cell(sd(stance)), summary.cell(mean(duration)), summary.cell(sd(duration));
      summary.end();
      const std::vector<std::string> panel = panels(m_, conv, names_, lr.name);
      for (std::size_t k = 0; k < names_.size(); k++) {
        const JointConvention jc = conv.of(names_[k]);
        joints.cell(lr.name, true), joints.cell(names_[k]), joints.cell(jc.label);
        joints.cell(panel[k]), joints.cell(jc.sign);
        joints.cell(jc.external ? "external" : "internal"), joints.end();
      }
    }
    for (std::size_t k = 0; k < P_; k++) {
      cycle.cell(100.0 * static_cast<double>(k) / static_cast<double>(P_ - 1), true);
      for (const std::vector<double> &col : cycle_cols) cycle.cell(col[k]);
      cycle.end();
    }
  }

 private:
  void unit(const char *file, const std::string &column, const std::string &u) {
    units.cell(file, true), units.cell(column), units.cell(u), units.end();
  }

  // header rows of every table, and units.csv
  void headers(const std::vector<LinkResult> &links) {
    units.cell("file", true), units.cell("column"), units.cell("unit"), units.end();
    events.cell("time", true), events.cell("link"), events.cell("event"), events.end();
    unit("events.csv", "time", "s");
    const std::pair<const char *, const char *> stride_cols[] = {
        {"link", ""},      {"start", "s"},          {"off", "s"},   {"end", "s"},
        {"duration", "s"}, {"stance_percent", "%"}, {"status", ""}, {"reason", ""}};
    for (const auto &c : stride_cols) {
      strides.cell(c.first, c.first == stride_cols[0].first);
      if (*c.second) unit("strides.csv", c.first, c.second);
    }
    for (const std::string &j : names_) {
      for (const std::string q : {"tau", "power"})
        for (const std::string x : {"_max", "_min"}) {
          strides.cell(q + x + ":" + j),
              unit("strides.csv", q + x + ":" + j, report_unit(q + ":" + j));
          strides.cell(q + x + "_percent:" + j), unit("strides.csv", q + x + "_percent:" + j, "%");
        }
      for (const std::string x : {"work_positive:", "work_negative:"})
        strides.cell(x + j), unit("strides.csv", x + j, kg_ ? "J/kg" : "J");
    }
    strides.end();
    cycle.cell("percent", true);
    unit("cycle.csv", "percent", "%");
    for (const LinkResult &lr : links)
      for (std::size_t c : curves_)
        for (const char *stat : {"mean:", "sd:"}) {
          const std::string col = stat + a_.names[c] + (links.size() > 1 ? "@" + lr.name : "");
          cycle.cell(col);
          unit("cycle.csv", col, report_unit(a_.names[c]));
        }
    cycle.end();
    const std::pair<const char *, const char *> summary_cols[] = {{"link", ""},
                                                                  {"accepted", ""},
                                                                  {"rejected", ""},
                                                                  {"incomplete", ""},
                                                                  {"stance_percent_mean", "%"},
                                                                  {"stance_percent_sd", "%"},
                                                                  {"duration_mean", "s"},
                                                                  {"duration_sd", "s"}};
    for (const auto &c : summary_cols) {
      summary.cell(c.first, c.first == summary_cols[0].first);
      if (*c.second) unit("summary.csv", c.first, c.second);
    }
    summary.end();
    joints.cell("link", true), joints.cell("joint"), joints.cell("label"), joints.cell("panel");
    joints.cell("sign"), joints.cell("moment"), joints.end();
  }

  std::string report_unit(const std::string &column) const { return gait::unit(m_, column, kg_); }

  // one row of strides.csv: times, status, per joint peaks and work (also
  // for a rejected stride: the reason says why it is not averaged)
  void stride_row(const std::string &link, const Stride &s) {
    const double d = s.end - s.start;
    strides.cell(link, true), strides.cell(s.start), strides.cell(s.off), strides.cell(s.end);
    strides.cell(d), strides.cell(100 * (s.off - s.start) / d);
    strides.cell(s.reason.empty() ? "accepted" : "rejected"), strides.cell(s.reason);
    const std::vector<double> &at = a_.columns[0];
    for (const std::string &j : names_) {
      for (const char *q : {"tau:", "power:"}) {
        const Nodes n = nodes(at, a_.columns[a_.find(q + j)], s.start, s.end);
        for (auto it :
             {std::max_element(n.y.begin(), n.y.end()), std::min_element(n.y.begin(), n.y.end())}) {
          strides.cell(per_kg_ * *it);
          strides.cell(100 * (n.t[it - n.y.begin()] - s.start) / d);
        }
      }
      double pos, neg;
      work(nodes(at, a_.columns[a_.find("power:" + j)], s.start, s.end), &pos, &neg);
      strides.cell(per_kg_ * pos), strides.cell(per_kg_ * neg);
    }
    strides.end();
  }

  // curve i over stride s at P points, 0 to 100 %, linear in time
  std::vector<double> normalised(std::size_t i, const Stride &s) const {
    std::vector<double> y(P_);
    const double d = s.end - s.start;
    for (std::size_t k = 0; k < P_; k++) {
      // the last point is exactly the next strike
      const double u = k + 1 == P_ ? s.end : s.start + d * static_cast<double>(k) / (P_ - 1);
      y[k] = scale_[i] * interp(a_.columns[0], a_.columns[curves_[i]], u);
    }
    return y;
  }

  const jk_model &m_;
  const csv::Table &a_;
  const std::vector<std::string> &names_;
  const bool kg_;
  const double per_kg_;
  const std::size_t P_;
  std::vector<std::size_t> curves_;
  std::vector<double> scale_;
};

}  // namespace

bool takes_value(const std::string &name) {
  return std::find(kValued.begin(), kValued.end(), name) != kValued.end();
}

bool is_flag(const std::string &name) { return name == "--no-plot"; }

bool repeatable(const std::string &name) { return name == "--gait"; }

void set_option(Options *o, const std::string &name, const std::string &value) {
  if (name == "--gait") {
    if (std::find(o->links.begin(), o->links.end(), value) != o->links.end())
      throw std::invalid_argument("--gait " + value + " given twice");
    o->links.push_back(value);
  } else if (name == "--threshold") {
    o->threshold = positive_number(name, value, false);
  } else if (name == "--hysteresis") {
    o->hysteresis = positive_number(name, value, true);
  } else if (name == "--min-stance") {
    o->min_stance = positive_number(name, value, true);
  } else if (name == "--min-swing") {
    o->min_swing = positive_number(name, value, true);
  } else if (name == "--points") {
    char *end = nullptr;
    const long p = std::strtol(value.c_str(), &end, 10);
    if (*end != '\0' || p < 2 || p > 100000)
      throw std::invalid_argument("--points: \"" + value + "\" is not an integer in 2..100000");
    o->points = static_cast<int>(p);
  } else if (name == "--mass") {
    o->mass = positive_number(name, value, false);
  } else if (name == "--overload") {
    o->overload = positive_number(name, value, false);
  } else if (name == "--report") {
    o->report = value;
  } else if (name == "--conventions") {
    o->conventions = value;
  } else if (name == "--sto") {
    o->sto = value;
  } else if (name == "--no-plot") {
    o->plot = false;
  } else {
    throw std::invalid_argument("unknown option " + name);
  }
}

void check_options(const Options &o, bool have_wrenches) {
  if (o.links.empty()) {
    if (!o.report.empty()) throw std::invalid_argument("--report needs --gait LINK");
    // every option of a report, by whether it differs from its default
    const Options d;
    const std::pair<const char *, bool> report_only[] = {
        {"--threshold", o.threshold != d.threshold},
        {"--hysteresis", o.hysteresis != d.hysteresis},
        {"--min-stance", o.min_stance != d.min_stance},
        {"--min-swing", o.min_swing != d.min_swing},
        {"--points", o.points != d.points},
        {"--mass", o.mass != d.mass},
        {"--overload", o.overload != d.overload},
        {"--no-plot", o.plot != d.plot}};
    for (const auto &r : report_only)
      if (r.second) throw std::invalid_argument(std::string(r.first) + " needs --gait LINK");
    if (!o.conventions.empty() && o.sto.empty())
      throw std::invalid_argument("--conventions applies to --report and --sto: give one");
    return;
  }
  if (o.report.empty()) throw std::invalid_argument("--gait needs --report DIR");
  if (!have_wrenches) throw std::invalid_argument("--gait needs the wrenches (--wrenches)");
  if (o.hysteresis >= o.threshold)
    throw std::invalid_argument("--hysteresis must be below --threshold (" + num(o.threshold) +
                                " N)");
}

std::vector<Event> detect_events(const std::vector<double> &time, const std::vector<double> &force,
                                 const Options &o) {
  std::vector<Event> ev;
  if (time.empty()) return ev;
  const double thr = o.threshold;
  bool on = force[0] >= thr;
  double cross = 0;  // latest crossing towards the other state
  for (std::size_t k = 1; k < time.size(); k++) {
    const double f0 = force[k - 1], f1 = force[k];
    if ((f0 < thr) != (f1 < thr) && (f1 >= thr) != on)
      cross = time[k - 1] + (thr - f0) / (f1 - f0) * (time[k] - time[k - 1]);
    if (!on && f1 >= thr + o.hysteresis) {
      ev.push_back({cross, true});
      on = true;
    } else if (on && f1 < thr - o.hysteresis) {
      ev.push_back({cross, false});
      on = false;
    }
  }
  // chatter: the shortest too-short phase first, until none is left
  for (;;) {
    std::size_t worst = ev.size();
    double worst_excess = 0;
    for (std::size_t k = 0; k + 1 < ev.size(); k++) {
      const double d = ev[k + 1].time - ev[k].time;
      const double excess = (ev[k].strike ? o.min_stance : o.min_swing) - d;
      if (excess > worst_excess) {
        worst_excess = excess;
        worst = k;
      }
    }
    if (worst == ev.size()) break;
    ev.erase(ev.begin() + static_cast<std::ptrdiff_t>(worst),
             ev.begin() + static_cast<std::ptrdiff_t>(worst) + 2);
  }
  return ev;
}

void write_reports(const jk_model &m, const csv::Table &raw,
                   const std::vector<csv::Table> &wrenches, const Options &o) {
  if (o.links.empty() && o.sto.empty()) return;
  // the joints as the analysis names them (tau: columns, table order); a
  // moving base's root columns ("<joint>:<c>", the residual) are curves of
  // cycle.csv but no joint of the panels, peaks and conventions
  std::vector<std::string> joints;
  for (const std::string &n : raw.names) {
    std::string prefix, key;
    split_column(n, &prefix, &key);
    if (prefix == "tau" && key.find(':') == std::string::npos) joints.push_back(key);
  }
  const Conventions conv =
      o.conventions.empty() ? Conventions() : Conventions::load(o.conventions, joints);
  const csv::Table analysis = conv.apply(raw);
  if (!o.links.empty()) {
    for (const std::string &j : joints) check_name("joint", j);
    const std::vector<LinkResult> links = find_strides(m, analysis, wrenches, o);
    const Report r(m, analysis, conv, joints, links, o);
    write_report(o.report,
                 {{"events.csv", r.events.s},
                  {"strides.csv", r.strides.s},
                  {"cycle.csv", r.cycle.s},
                  {"summary.csv", r.summary.s},
                  {"units.csv", r.units.s},
                  {"joints.csv", r.joints.s}},
                 o.plot);
  }
  if (!o.sto.empty()) write_sto(o.sto, m, analysis);
}

void check_gravity(const jk_model &m, const csv::Table &analysis,
                   const std::function<void(const std::string &)> &warn) {
  const double *g = m.gravity;
  const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (!(gn > 0) || analysis.rows() == 0 || m.nbody < 2) return;
  std::vector<double> q(m.nq, 0.0);
  jk_model_neutral(&m, q.data());
  for (int b = 1; b < m.nbody; b++) {
    const int type = m.body_jnttype[b];
    if (type != JK_JOINT_REVOLUTE && type != JK_JOINT_PRISMATIC) return;
    const int c = analysis.find(std::string("q:") + m.body_jntname[b]);
    if (c >= 0) q[m.body_qadr[b]] = analysis.columns[c][0];
  }
  std::unique_ptr<jk_data, void (*)(jk_data *)> d(jk_data_create(&m), jk_data_destroy);
  if (!d || jk_kinematics(&m, d.get(), q.data()) != JK_OK) return;
  for (int b = 1; b < m.nbody; b++) {
    const double *R = d->xrot + 9 * b, *a = m.body_axis + 3 * b;
    double w[3];
    for (int i = 0; i < 3; i++)
      w[i] = (R[3 * i] * a[0] + R[3 * i + 1] * a[1] + R[3 * i + 2] * a[2]) / gn;
    const double dot = w[0] * g[0] + w[1] * g[1] + w[2] * g[2];
    const double cross = std::sqrt(std::max(0.0, 1 - dot * dot));  // |axis x g_unit|, axis unit
    if ((m.body_jnttype[b] == JK_JOINT_REVOLUTE ? cross : std::fabs(dot)) > kParallelTolerance)
      return;
  }
  warn("gravity (" + num(g[0]) + ", " + num(g[1]) + ", " + num(g[2]) +
       ") m/s^2 is parallel to every revolute joint axis (and perpendicular to every "
       "prismatic one) at the first sample, so it changes no effort: is the model's up axis "
       "another one? A planar model drawn in x-y with y up needs --gravity 0,-9.81,0");
}

}  // namespace gait
}  // namespace jk
